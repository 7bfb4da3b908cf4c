//! Where the forecast starts: the GPS fix, or, when a telemetry file logged the dive flown
//! after it, where that dive ended (dead-reckoned over its logged flight and the estimated
//! current), because that is where the glider is now, waiting for its heading.

use crate::env::CurrentField;
use crate::geo::{GeoPoint, ned_between, offset_ned};
use crate::mission::ResolvedPlan;
use crate::supervision::current::{CurrentFit, field_mean_over_cycle};
use crate::supervision::{CyclePrediction, Fix, closest_approach_m};
use crate::time::rfc3339;
use crate::vehicle::telemetry::MeasuredDive;

use super::ForecastStart;

/// The glider at its last fix, as the model estimates it.
pub(super) struct AtFix {
    pub fix: Fix,
    /// The segment it flies.
    pub segment: usize,
    /// Energy used since launch and its standard deviation, J.
    pub used_j: f64,
    pub used_sigma_j: f64,
}

/// The glider where the forecast starts.
pub(super) struct Start {
    pub from: ForecastStart,
    pub position: GeoPoint,
    pub segment: usize,
    /// Energy used since launch, J.
    pub used_j: f64,
}

/// Where the forecast starts: the fix, or the end of `dive_after_fix` when it ended after the
/// fix. `next_cycle` is the model's flight from the fix (for a dive logged without a track)
/// and `factor` the consumption factor its energy is scaled by.
pub(super) fn forecast_start(
    plan: &ResolvedPlan,
    currents: &dyn CurrentField,
    fit: &CurrentFit,
    at_fix: &AtFix,
    dive_after_fix: Option<&MeasuredDive>,
    next_cycle: Option<CyclePrediction>,
    factor: f64,
) -> Start {
    let AtFix {
        fix,
        segment: segment_at_fix,
        used_j: used_at_fix_j,
        used_sigma_j,
    } = *at_fix;
    let capacity_j = plan.battery_energy_j;
    let percent_left = |used_j: f64| 100.0 * (capacity_j - used_j) / capacity_j;
    let mut from = ForecastStart {
        time_s: fix.time_s,
        lat_deg: fix.position.lat_deg,
        lon_deg: fix.position.lon_deg,
        dive: fix.dive,
        estimated: false,
        source: "the GPS fix".into(),
        battery_percent: percent_left(used_at_fix_j),
        battery_sigma_percent: 100.0 * used_sigma_j / capacity_j,
    };
    let mut start_position = fix.position;
    let mut start_segment = segment_at_fix;
    let mut start_used_j = used_at_fix_j;
    if let Some(d) = dive_after_fix.filter(|d| d.end_s > fix.time_s + 60.0) {
        let surfacing_s = plan.segments.get(segment_at_fix).map_or(0.0, |s| {
            plan.cycle_plans[s.navigation].transitions.surfacing_s
        });
        let arrival_s = d.end_s + surfacing_s;
        let dt = arrival_s - fix.time_s;
        let (through_water, how) = match (d.glider_dead_reckoned_end, d.through_water_m, next_cycle)
        {
            (Some(dr), _, _) => (
                ned_between(fix.position, dr),
                "the glider's own dead reckoning",
            ),
            (None, Some([n, e]), _) => ((n, e), "its logged headings and pitches"),
            (None, None, Some(c)) => (
                (
                    c.through_water.north_mps * dt,
                    c.through_water.east_mps * dt,
                ),
                "the model's flight at the commanded heading",
            ),
            (None, None, None) => ((0.0, 0.0), "no flight (drift only)"),
        };
        let dead_reckoned = offset_ned(fix.position, through_water.0, through_water.1);
        let field = field_mean_over_cycle(
            currents,
            fix.time_s,
            fix.position,
            arrival_s,
            dead_reckoned,
            d.max_depth_m,
        );
        let drift = field + fit.residual_over(fix.time_s, arrival_s);
        start_position = offset_ned(dead_reckoned, drift.north_mps * dt, drift.east_mps * dt);
        if let Some(c) = next_cycle {
            start_used_j =
                (used_at_fix_j + factor * c.energy_j * dt / c.duration_s).min(capacity_j);
        }
        while start_segment < plan.segments.len() {
            let (target, radius_m) = plan.waypoints[plan.segments[start_segment].to];
            if closest_approach_m(fix.position, start_position, target) <= radius_m {
                start_segment += 1;
            } else {
                break;
            }
        }
        from = ForecastStart {
            time_s: arrival_s,
            lat_deg: start_position.lat_deg,
            lon_deg: start_position.lon_deg,
            dive: d.dive.max(fix.dive + 1),
            estimated: true,
            source: format!(
                "dead-reckoned from the fix at {} over dive {} as logged ({how}) and the estimated current ({:.2} m/s towards {:.0}°)",
                rfc3339(fix.time_s),
                d.dive,
                drift.speed_mps(),
                drift.direction_deg()
            ),
            battery_percent: percent_left(start_used_j),
            battery_sigma_percent: 100.0 * used_sigma_j / capacity_j,
        };
    }
    Start {
        from,
        position: start_position,
        segment: start_segment,
        used_j: start_used_j,
    }
}
