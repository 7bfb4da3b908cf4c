//! What the pilot should know about a forecast: the battery, a waypoint out of reach, a
//! mission too long, the seabed, and a current stronger than the glider over the next cycle.

use super::{ForecastInputs, ForecastStart, Steering, Warning};
use crate::env::Current;
use crate::mission::{MissionResult, ResolvedPlan, StopReason};
use crate::time::rfc3339;

/// What the pilot should know about this forecast.
pub(super) fn warnings(
    plan: &ResolvedPlan,
    inputs: &ForecastInputs<'_>,
    result: &MissionResult,
    from: &ForecastStart,
    steering: Option<&Steering>,
    steering_current: Current,
) -> Vec<Warning> {
    let m = &result.metrics;
    let mut warnings = Vec::new();
    if let Some(t) = m.critical_battery_time_s {
        if t <= m.end_time_s {
            warnings.push(Warning {
                code: "battery_low".into(),
                message: format!(
                    "the battery will cross {} % {} (at {}), before the end of the mission",
                    plan.limits.critical_battery_percent,
                    if t <= from.time_s {
                        "now"
                    } else {
                        "in the forecast"
                    },
                    rfc3339(t)
                ),
            });
        }
    }
    match &m.stop_reason {
        StopReason::BatteryEmpty => warnings.push(Warning {
            code: "battery_empty".into(),
            message: format!(
                "the battery runs out at {}, before the plan is complete",
                rfc3339(m.end_time_s)
            ),
        }),
        StopReason::WaypointUnreachable { waypoint, detail } => warnings.push(Warning {
            code: "waypoint_unreachable".into(),
            message: format!(
                "waypoint {waypoint} is unreachable against the mission's mean current: {detail}"
            ),
        }),
        StopReason::MaxDuration { days } => warnings.push(Warning {
            code: "mission_too_long".into(),
            message: format!("the plan does not finish within its {days}-day limit"),
        }),
        StopReason::Grounded { detail } => warnings.push(Warning {
            code: "grounded".into(),
            message: detail.clone(),
        }),
        _ => {}
    }
    if let Some(s) = steering.filter(|s| !s.solvable) {
        // One cycle's current (a tide at its peak) may defeat the glider without making the
        // waypoint unreachable: that is the forecast's long-term call above.
        warnings.push(Warning {
            code: "strong_current".into(),
            message: format!(
                "over the next cycle the current ({:.2} m/s towards {:.0}°) is stronger than the glider across the bearing {:.0}° to waypoint {}: it steers straight at it and will be set off its track",
                steering_current.speed_mps(),
                steering_current.direction_deg(),
                s.bearing_deg,
                plan.waypoint_names[s.target_index],
            ),
        });
    }
    let shallow = result.surfacings.iter().find_map(|r| {
        let bottom = plan
            .segments
            .get(r.segment)
            .map_or(0.0, |s| plan.cycle_plans[s.navigation].z_bottom_m);
        inputs
            .bathymetry
            .seabed_depth_m(r.position)
            .filter(|seabed| *seabed > 0.0 && *seabed < bottom)
            .map(|seabed| (r, seabed, bottom))
    });
    if let Some((r, seabed, bottom)) = shallow {
        warnings.push(Warning {
            code: "seabed_shallower_than_profile".into(),
            message: format!(
                "the seabed ({seabed:.0} m) is shallower than the profile's {bottom:.0} m near {:.4}, {:.4} (dive {}, {})",
                r.position.lat_deg,
                r.position.lon_deg,
                r.dive,
                rfc3339(r.time_s)
            ),
        });
    }
    warnings
}
