//! Changes to a plan while it is flown: insert or skip a waypoint, switch profiles, add profiles.
//!
//! A pilot amends a mission from the service (`POST /v1/missions/{id}/amendments`), and a planner
//! may amend one the same way, so the rules live here as pure functions of the plan: only the
//! segments the glider has not started may change, and every refusal says which operation and
//! which of its fields is wrong ([`AmendmentError`]). Checking the amended plan against a vehicle
//! and the seabed is the caller's next step ([`crate::mission::MissionPlan::validate`],
//! [`crate::mission::seabed`]).

use super::plan::{MissionPlan, NavigationProfile, PayloadProfile, Segment, Waypoint, WaypointRef};
use serde::{Deserialize, Serialize};

/// One change to a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "snake_case", deny_unknown_fields)]
pub enum Amendment {
    /// A new waypoint before the target of `segment`: that segment now ends at it, and a new one
    /// goes on to the old target with the same profiles.
    InsertWaypoint { segment: usize, waypoint: Waypoint },
    /// Skips the target of `segment`: the glider heads straight for the one after it.
    SkipWaypoint { segment: usize },
    /// From `from_segment` on, fly these profiles (either or both).
    SetProfiles {
        from_segment: usize,
        navigation_profile: Option<String>,
        payload_profile: Option<String>,
    },
    /// Adds (or replaces, by name) a navigation profile.
    AddNavigationProfile { profile: NavigationProfile },
    /// Adds (or replaces, by name) a payload profile.
    AddPayloadProfile { profile: PayloadProfile },
}

/// Why an amendment was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AmendmentError {
    /// The operation refused (0-based), or `None` when the plan itself is at fault.
    pub operation: Option<usize>,
    /// The operation's field at fault (`segment`, `from_segment`, ...), or the plan's field.
    pub field: String,
    pub message: String,
}

impl AmendmentError {
    /// Where the error is, as a path into a request `{ "operations": [...] }` carrying the plan
    /// as `plan`: `operations[2].segment`, or `plan.waypoints`.
    pub fn path(&self) -> String {
        match self.operation {
            Some(i) => format!("operations[{i}].{}", self.field),
            None => format!("plan.{}", self.field),
        }
    }
}

impl std::fmt::Display for AmendmentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path(), self.message)
    }
}

impl std::error::Error for AmendmentError {}

/// The plan with `operations` applied in order. `flown` is the segment the glider is on: it and
/// the segments after it may change, those before it may not.
pub fn apply_amendments(
    plan: &MissionPlan,
    operations: &[Amendment],
    flown: usize,
) -> Result<MissionPlan, AmendmentError> {
    let mut plan = plan.clone();
    if plan.segments.is_empty() {
        // A plan that leaves its segments out flies the ones it implies: written out, they can
        // be amended like any others.
        plan.segments = plan.segments_to_fly("plan").map_err(|e| AmendmentError {
            operation: None,
            field: e.field,
            message: e.message,
        })?;
    }
    for (i, op) in operations.iter().enumerate() {
        apply_one(&mut plan, op, flown).map_err(|(field, message)| AmendmentError {
            operation: Some(i),
            field: field.to_string(),
            message,
        })?;
    }
    Ok(plan)
}

/// Applies one operation; on refusal, the field at fault and why.
fn apply_one(
    plan: &mut MissionPlan,
    op: &Amendment,
    flown: usize,
) -> Result<(), (&'static str, String)> {
    let changeable = |field: &'static str, k: usize, plan: &MissionPlan| {
        if k >= plan.segments.len() {
            Err((
                field,
                format!(
                    "segment {k} does not exist: the plan has {}",
                    plan.segments.len()
                ),
            ))
        } else if k < flown {
            Err((
                field,
                format!("segment {k} has already been flown (the glider is on segment {flown})"),
            ))
        } else {
            Ok(())
        }
    };
    match op {
        Amendment::InsertWaypoint { segment, waypoint } => {
            changeable("segment", *segment, plan)?;
            plan.waypoints.push(waypoint.clone());
            let new = WaypointRef::Index(plan.waypoints.len() - 1);
            let old = plan.segments[*segment].clone();
            plan.segments[*segment].to = new.clone();
            plan.segments
                .insert(segment + 1, Segment { from: new, ..old });
        }
        Amendment::SkipWaypoint { segment } => {
            changeable("segment", *segment, plan)?;
            if segment + 1 < plan.segments.len() {
                let next = plan.segments.remove(segment + 1);
                plan.segments[*segment].to = next.to;
            } else if plan.segments.len() > 1 {
                plan.segments.remove(*segment);
            } else {
                return Err((
                    "segment",
                    "cannot skip the only waypoint of the plan: end the mission instead".into(),
                ));
            }
        }
        Amendment::SetProfiles {
            from_segment,
            navigation_profile,
            payload_profile,
        } => {
            changeable("from_segment", *from_segment, plan)?;
            if navigation_profile.is_none() && payload_profile.is_none() {
                return Err((
                    "navigation_profile",
                    "give a navigation_profile, a payload_profile or both".into(),
                ));
            }
            for s in &mut plan.segments[*from_segment..] {
                if let Some(n) = navigation_profile {
                    s.navigation_profile = n.clone();
                }
                if let Some(p) = payload_profile {
                    s.payload_profile = p.clone();
                }
            }
        }
        Amendment::AddNavigationProfile { profile } => {
            plan.navigation_profiles.retain(|p| p.name != profile.name);
            plan.navigation_profiles.push(profile.clone());
        }
        Amendment::AddPayloadProfile { profile } => {
            plan.payload_profiles.retain(|p| p.name != profile.name);
            plan.payload_profiles.push(profile.clone());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::PlanFormat;

    /// Three waypoints flown as two segments from a launch position.
    fn plan() -> MissionPlan {
        MissionPlan::parse(
            r#"
name = "amend"
start_time = "2024-05-01T06:00:00Z"
battery_pack = "li-ion-standard"
start = { lat_deg = 43.60, lon_deg = 7.40 }
[[waypoints]]
name = "a"
lat_deg = 43.50
lon_deg = 7.60
validation_distance_m = 1000.0
[[waypoints]]
name = "b"
lat_deg = 43.30
lon_deg = 8.00
validation_distance_m = 1000.0
[[waypoints]]
name = "c"
lat_deg = 43.00
lon_deg = 8.50
validation_distance_m = 1000.0
[[navigation_profiles]]
name = "shallow"
vertical_speed_mps = 0.15
pitch_deg = 20.0
z_top_m = 10.0
z_bottom_m = 200.0
z_surface_m = 10.0
yos_per_surfacing = 1
surface_time_s = 600.0
[[payload_profiles]]
name = "science"
sensors = ["GPCTD"]
"#,
            PlanFormat::Toml,
            "test",
        )
        .expect("the test plan parses")
    }

    fn waypoint(name: &str) -> Waypoint {
        let mut w = plan().waypoints[0].clone();
        w.name = Some(name.into());
        w
    }

    fn ends(plan: &MissionPlan) -> Vec<String> {
        plan.segments
            .iter()
            .map(|s| match &s.to {
                WaypointRef::Index(i) => plan.waypoints[*i].name.clone().unwrap_or_default(),
                WaypointRef::Name(n) => n.clone(),
            })
            .collect()
    }

    #[test]
    fn implied_segments_are_written_out_before_amending() {
        let p = plan();
        assert!(p.segments.is_empty());
        let amended = apply_amendments(&p, &[], 0).unwrap();
        assert_eq!(ends(&amended), ["a", "b", "c"]);
    }

    #[test]
    fn an_inserted_waypoint_splits_its_segment() {
        let op = Amendment::InsertWaypoint {
            segment: 1,
            waypoint: waypoint("x"),
        };
        let amended = apply_amendments(&plan(), &[op], 1).unwrap();
        assert_eq!(ends(&amended), ["a", "x", "b", "c"]);
        assert_eq!(amended.waypoints.len(), 4);
        // The new segment goes on from the new waypoint with the old one's profiles.
        assert_eq!(amended.segments[2].from, WaypointRef::Index(3));
        assert_eq!(
            amended.segments[2].navigation_profile,
            amended.segments[1].navigation_profile
        );
    }

    #[test]
    fn a_skipped_waypoint_joins_its_segment_to_the_next() {
        let op = Amendment::SkipWaypoint { segment: 1 };
        let amended = apply_amendments(&plan(), &[op], 0).unwrap();
        assert_eq!(ends(&amended), ["a", "c"]);
        let last = Amendment::SkipWaypoint { segment: 2 };
        assert_eq!(
            ends(&apply_amendments(&plan(), &[last], 0).unwrap()),
            ["a", "b"]
        );
    }

    #[test]
    fn flown_and_missing_segments_are_refused_naming_the_operation() {
        let ops = [
            Amendment::SkipWaypoint { segment: 2 },
            Amendment::SkipWaypoint { segment: 0 },
        ];
        let e = apply_amendments(&plan(), &ops, 1).unwrap_err();
        assert_eq!(e.path(), "operations[1].segment");
        assert!(e.message.contains("already been flown"), "{e}");
        let e = apply_amendments(
            &plan(),
            &[Amendment::SetProfiles {
                from_segment: 7,
                navigation_profile: Some("deep".into()),
                payload_profile: None,
            }],
            0,
        )
        .unwrap_err();
        assert_eq!(e.path(), "operations[0].from_segment");
        assert!(e.message.contains("does not exist: the plan has 3"), "{e}");
    }

    #[test]
    fn the_only_waypoint_cannot_be_skipped() {
        let mut p = plan();
        p.waypoints.truncate(1);
        let e = apply_amendments(&p, &[Amendment::SkipWaypoint { segment: 0 }], 0).unwrap_err();
        assert!(e.message.contains("end the mission instead"), "{e}");
    }

    #[test]
    fn profiles_change_from_a_segment_on_and_replace_by_name() {
        let mut deep = plan().navigation_profiles[0].clone();
        deep.name = "deep".into();
        let ops = [
            Amendment::AddNavigationProfile {
                profile: deep.clone(),
            },
            Amendment::AddNavigationProfile { profile: deep },
            Amendment::SetProfiles {
                from_segment: 1,
                navigation_profile: Some("deep".into()),
                payload_profile: None,
            },
        ];
        let amended = apply_amendments(&plan(), &ops, 0).unwrap();
        let names: Vec<_> = amended
            .segments
            .iter()
            .map(|s| &s.navigation_profile)
            .collect();
        assert_ne!(names[0], "deep");
        assert_eq!(names[1], "deep");
        assert_eq!(names[2], "deep");
        let deep_profiles = amended
            .navigation_profiles
            .iter()
            .filter(|p| p.name == "deep")
            .count();
        assert_eq!(deep_profiles, 1);
        let e = apply_amendments(
            &plan(),
            &[Amendment::SetProfiles {
                from_segment: 0,
                navigation_profile: None,
                payload_profile: None,
            }],
            0,
        )
        .unwrap_err();
        assert_eq!(e.path(), "operations[0].navigation_profile");
    }

    #[test]
    fn a_plan_without_waypoints_is_the_plans_fault() {
        let mut p = plan();
        p.waypoints.clear();
        let e = apply_amendments(&p, &[], 0).unwrap_err();
        assert_eq!(e.operation, None);
        assert_eq!(e.path(), "plan.waypoints");
    }
}
