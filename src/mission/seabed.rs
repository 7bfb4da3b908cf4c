//! Waypoints against the seabed: a waypoint on land, or in water too shallow to fly its
//! segment's profile, is refused before flying. One rule for the CLI (its `--bathymetry`) and
//! the service (the bathymetry datasets that cover each waypoint, on creation of an amendment).

use super::plan::{PlanError, ResolvedPlan, START_WAYPOINT};
use crate::env::Bathymetry;
use crate::geo::GeoPoint;

/// The seabed at one point: its depth (m, positive down; zero or negative on land) and where
/// the number comes from, for the error.
#[derive(Debug, Clone, PartialEq)]
pub struct Sounding {
    pub depth_m: f64,
    pub source: String,
}

/// Checks every waypoint a segment flies from or to against `sounding_at` (given the index of
/// the resolved waypoint and its position). Returns the indices of the waypoints no sounding
/// covers (not checked: the caller says so); the error names `waypoints[i]` or `start`.
pub fn check_waypoint_soundings(
    resolved: &ResolvedPlan,
    origin: &str,
    mut sounding_at: impl FnMut(usize, GeoPoint) -> Option<Sounding>,
) -> Result<Vec<usize>, PlanError> {
    let mut unchecked = Vec::new();
    let mut seen = Vec::new();
    for seg in &resolved.segments {
        let profile = &resolved.cycle_plans[seg.navigation];
        let floor_m = profile.z_surface_m + profile.altimeter_safety_m;
        for i in [seg.from, seg.to] {
            if seen.contains(&(i, seg.navigation)) {
                continue;
            }
            seen.push((i, seg.navigation));
            let (p, _) = resolved.waypoints[i];
            let Some(s) = sounding_at(i, p) else {
                if !unchecked.contains(&i) {
                    unchecked.push(i);
                }
                continue;
            };
            let name = &resolved.waypoint_names[i];
            // The launch position is resolved as a waypoint after the plan's own.
            let field = if name == START_WAYPOINT && i + 1 == resolved.waypoints.len() {
                START_WAYPOINT.to_string()
            } else {
                format!("waypoints[{i}]")
            };
            let err = |message: String| PlanError {
                origin: origin.into(),
                field: field.clone(),
                message,
            };
            if s.depth_m <= 0.0 {
                return Err(err(format!(
                    "{name} at ({:.4}, {:.4}) is on land ({:.0} m above sea level in {})",
                    p.lat_deg, p.lon_deg, -s.depth_m, s.source
                )));
            }
            if s.depth_m < floor_m {
                return Err(err(format!(
                    "{name} is in {:.0} m of water ({}), shallower than the profile's surfacing \
                     depth plus altimeter safety ({floor_m:.0} m)",
                    s.depth_m, s.source
                )));
            }
        }
    }
    Ok(unchecked)
}

/// [`check_waypoint_soundings`] against one bathymetry.
pub fn check_waypoints_against(
    resolved: &ResolvedPlan,
    bathymetry: &dyn Bathymetry,
    origin: &str,
) -> Result<Vec<usize>, PlanError> {
    check_waypoint_soundings(resolved, origin, |_, p| {
        bathymetry.seabed_depth_m(p).map(|depth_m| Sounding {
            depth_m,
            source: bathymetry.describe(),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::analytic::FlatSeabed;
    use crate::vehicle::seaexplorer::SeaExplorer;

    fn resolved() -> ResolvedPlan {
        crate::mission::scenarios::nice_calvi()
            .validate(&SeaExplorer::default_config(), "t")
            .unwrap()
    }

    #[test]
    fn land_and_shallow_waypoints_are_refused_and_uncovered_ones_listed() {
        let r = resolved();
        assert_eq!(
            check_waypoints_against(&r, &FlatSeabed { depth_m: 2000.0 }, "t"),
            Ok(vec![])
        );
        let e = check_waypoints_against(&r, &FlatSeabed { depth_m: -50.0 }, "t").unwrap_err();
        assert_eq!(e.field, "waypoints[0]");
        assert!(e.message.contains("on land"), "{e}");
        let e = check_waypoints_against(&r, &FlatSeabed { depth_m: 5.0 }, "t").unwrap_err();
        assert!(e.message.contains("shallower"), "{e}");
        // Calvi (index 1) on land, Nice not covered.
        let e = check_waypoint_soundings(&r, "t", |i, _| {
            (i == 1).then(|| Sounding {
                depth_m: 0.0,
                source: "test".into(),
            })
        })
        .unwrap_err();
        assert_eq!(e.field, "waypoints[1]");
        let unchecked = check_waypoint_soundings(&r, "t", |i, _| {
            (i == 1).then(|| Sounding {
                depth_m: 900.0,
                source: "test".into(),
            })
        })
        .unwrap();
        assert_eq!(unchecked, vec![0]);
    }
}
