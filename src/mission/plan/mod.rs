//! The mission plan: waypoints, flight and payload profiles, segments, battery and options.
//!
//! One schema, read from TOML or JSON (`examples/` has both). Parsing checks the shape;
//! [`MissionPlan::validate`] checks the meaning against a vehicle (every reference resolves,
//! every profile has a steady glide, the segments chain) and names the field that is wrong.
//!
//! A plan may start from its launch position rather than from a waypoint, so a single waypoint
//! ("go there") is a whole plan: a segment may say `from = "start"` (a reserved name meaning
//! the plan's `start`), and a plan without `segments` flies from its `start` through every
//! waypoint in order with its only navigation and payload profiles. Both are handled in
//! resolution: the [`ResolvedPlan`] then carries the launch position as one more waypoint at
//! the end of its lists, named `start`, so a [`ResolvedSegment`] is still a pair of indices.
//!
//! The parts, whose items are this module's: `schema`, the types as written (and `sensors`,
//! a payload profile's sensors), read by `parse`; `rules`, the checks of the plan's own fields;
//! `profile`, `payload` and `segments`, which resolve the navigation profiles, the payload
//! profiles and the route against a vehicle; and `resolved`, which puts them together into a
//! [`ResolvedPlan`].

mod parse;
mod payload;
mod profile;
mod resolved;
mod rules;
mod schema;
mod segments;
mod sensors;

#[cfg(test)]
mod fixtures;

pub use parse::{PlanError, PlanFormat};
pub use resolved::{ResolvedPlan, ResolvedSegment};
pub use rules::{
    MAX_ADAPTIVE_DURATION_DAYS, MAX_FIXED_STEP_DURATION_DAYS, MAX_PLAN_NAME_CHARS,
    MAX_VALIDATION_DISTANCE_M, MIN_FIXED_STEP_S, START_YEARS,
};
pub use schema::{
    CompensationSpeed, CurrentCompensation, Limits, MissionPlan, NavigationProfile, PayloadProfile,
    START_WAYPOINT, Segment, Waypoint, WaypointRef,
};
pub use sensors::{SensorUse, SensorZone};
