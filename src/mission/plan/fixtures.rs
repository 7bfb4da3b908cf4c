//! Plans the unit tests of the plan's parts start from, and the helpers they share.

use super::{MissionPlan, PlanError, PlanFormat, Segment, WaypointRef};
use crate::dive::PayloadPower;
use crate::vehicle::seaexplorer::SeaExplorer;

/// Nice → Calvi with its segments taken away: Calvi alone, launched off Nice.
pub(super) fn to_calvi_from_launch() -> MissionPlan {
    let mut plan = crate::mission::scenarios::nice_calvi();
    let nice = plan.waypoints.remove(0);
    plan.start = Some(nice.position());
    plan.segments.clear();
    plan
}

/// The error validating `plan` against the default SeaExplorer gives.
pub(super) fn refused(plan: &MissionPlan) -> PlanError {
    plan.validate(&SeaExplorer::default_config(), "test")
        .expect_err("the plan should be refused")
}

/// A segment flown with the Nice → Calvi profiles.
pub(super) fn segment(from: WaypointRef, to: WaypointRef) -> Segment {
    Segment {
        from,
        to,
        navigation_profile: "deep".into(),
        payload_profile: "science".into(),
    }
}

/// A waypoint by name.
pub(super) fn name(n: &str) -> WaypointRef {
    WaypointRef::Name(n.into())
}

/// Nice → Calvi with `sensors` as its payload profile's, in TOML.
pub(super) fn with_sensors(sensors: &str) -> Result<MissionPlan, PlanError> {
    let text = crate::mission::scenarios::NICE_CALVI_TOML;
    let line = "sensors = [\"FLBBCD\", \"GPCTD\", \"Legato\", \"Rinko\"]";
    assert!(text.contains(line));
    MissionPlan::parse(
        &text.replace(line, &format!("sensors = {sensors}")),
        PlanFormat::Toml,
        "zones.toml",
    )
}

/// The payload power of a plan with `sensors`, resolved.
pub(super) fn payload_of(sensors: &str) -> PayloadPower {
    with_sensors(sensors)
        .unwrap()
        .validate(&SeaExplorer::default_config(), "zones.toml")
        .unwrap()
        .payloads[0]
        .clone()
}

/// The error validating a plan with `sensors` gives.
pub(super) fn zone_error(sensors: &str) -> PlanError {
    let plan = with_sensors(sensors).unwrap();
    refused(&plan)
}

/// The GPCTD's power in the default SeaExplorer configuration, W.
pub(super) const GPCTD_W: f64 = 0.24;
