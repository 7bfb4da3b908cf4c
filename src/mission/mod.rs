//! The mission level: the plan, the resumable mission state, the loop that chains cycles and
//! segments, and the metrics a pilot decides on.
//!
//! At every surfacing the loop asks its [`guidance::Guidance`] for the heading (by default the
//! bearing to the target waypoint, corrected for the current felt during the last cycle,
//! `ΔH = asin(Vc sin β / Vx)`), draws the random heading the wind leaves the glider in, and
//! simulates the next cycle. A waypoint is hit when the real
//! track comes within its validation distance. The loop is pure: the same plan, vehicle,
//! environment and state give the same result, bit for bit.

//!
//! The parts: [`state`](MissionState) is where a mission is between cycles, `run` the loop,
//! `outcome` what a run records and returns, and `compensation` the heading correction for the
//! current; [`plan`] is what a mission flies, [`amendments`] how it changes in flight and
//! [`guidance`] how it steers.

pub mod amendments;
mod compensation;
pub mod guidance;
pub mod kernel;
mod outcome;
pub mod plan;
mod run;
pub mod scenarios;
pub mod seabed;
pub mod seaexplorer;
mod state;
pub mod status;

pub use compensation::{compensated_heading_deg, compensation_speed_mps};
pub use kernel::{CycleKernel, FullCycles, TemplateCycles};
pub use outcome::{MissionMetrics, MissionResult, StopReason, SurfacingRecord};
pub use plan::{MissionPlan, PlanError, PlanFormat, ResolvedPlan};
pub use run::{
    run_fleet, run_fleet_from_templates, run_mission, run_mission_cycles, run_mission_guided,
    run_mission_with,
};
pub use state::{MAX_DIVES, MissionState, SurfacingReport, WaypointHit};
pub use status::MissionStatus;
