//! The dive level: one surfacing-to-surfacing cycle.
//!
//! A cycle runs the SeaExplorer phase machine 110 → 100 → 118 → 117 (repeated `sr` times
//! between the turn-around depths) → 115 → 116, moving two tracks with forward Euler in a local
//! north/east/down frame: the dead-reckoned track (what the glider believes: its own speed
//! through water along its heading) and the real track (plus the current). It integrates the
//! energy of every consumer at every step. The loop only asks the vehicle for flight, power and
//! turning, and the environment for current and seabed, so neither is known here in detail.
//!
//! One job a file: `plan` is what a cycle flies (solved once per segment), `legs` the phases
//! in order and their kinematics, `cycle` the state machine that flies them step by step and
//! `stepping` how long each step is; `energy` accounts for every consumer, `payload` gives the
//! sensors' power by phase and depth, `steps` the state and the records carried from step to
//! step, and `waypoint` the approach to the waypoint sought.

mod cycle;
mod energy;
mod kinematics;
mod legs;
mod payload;
mod plan;
mod stepping;
mod steps;
mod template;
#[cfg(test)]
mod test_fixtures;
mod waypoint;

pub use cycle::{CycleCommand, CycleOutcome, simulate_cycle};
pub use energy::EnergyUsed;
pub use payload::{PayloadBand, PayloadPower};
pub use plan::{CyclePlan, TimeStep};
pub use steps::{DiveTimer, GliderState, NoSteps, StepRecord, StepSink};
pub use template::{CycleTemplate, fly_from_template};
