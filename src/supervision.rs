//! The internal model of a glider in operation: what the supervision service believes about a
//! mission, updated at every surfacing, and the forecast it gives back.
//!
//! At a surfacing the model takes the real position, time and battery as the new initial state,
//! estimates the current over the last cycle from where the glider would have been without any
//! current (dead reckoning) against where the GPS put it, and compares the energy the glider
//! used with what the model predicted for that cycle. The ratio of the two, summed over the
//! cycles seen, is a per-mission consumption factor; the difference between the observed
//! current and the current field along the last cycle is added to the field. The rest of the
//! mission is then simulated with both corrections.
//!
//! Like the rest of the core this is pure: the same model state, fix, plan and environment give
//! the same forecast. The service stores the model state with every forecast, so any forecast
//! can be recomputed from what is stored.

use crate::dive::NoSteps;
use crate::env::analytic::UniformCurrent;
use crate::env::{Bathymetry, Current, CurrentField, CurrentWithOffset, Environment};
use crate::geo::{GeoPoint, LocalFrame, distance_and_bearing, ned_between, offset_ned};
use crate::mission::{
    MissionState, ResolvedPlan, StopReason, SurfacingReport, compensated_heading_deg, run_mission,
    run_mission_cycles,
};
use crate::vehicle::Vehicle;
use crate::vehicle::calibrated::ConsumptionScaled;
use serde::{Deserialize, Serialize};

/// Weight of the newest cycle in the smoothed current estimate: a current seen over one cycle
/// (a few kilometres, a few hours) says most about the next one, but fixes are noisy.
const CURRENT_SMOOTHING: f64 = 0.6;

/// The consumption factor is kept within this range: a glider using a fifth or five times
/// what its model predicts has a fault to look at, not a calibration to apply.
pub const FACTOR_RANGE: (f64, f64) = (0.2, 5.0);

/// A surfacing as the model uses it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fix {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    pub position: GeoPoint,
    /// Energy used since launch with a full pack, J.
    pub energy_used_j: f64,
    pub dive: u32,
    /// The segment the glider says it flies, if it says.
    pub segment: Option<usize>,
    /// Where the glider's own dead reckoning put it, if it says.
    pub dead_reckoned: Option<GeoPoint>,
    /// The glider's own current estimate, if it gives one.
    pub glider_current: Option<Current>,
    /// The heading the glider flew over the cycle that ended here, if it says (it may not have
    /// steered what the model told it).
    #[serde(default)]
    pub heading_deg: Option<f64>,
}

impl Fix {
    /// The launch of a plan: its start point and time, its initial charge, no dive yet.
    pub fn launch(plan: &ResolvedPlan) -> Fix {
        Fix {
            time_s: plan.start_time_s,
            position: plan.start,
            energy_used_j: plan.initial_energy_used_j,
            dive: 0,
            segment: None,
            dead_reckoned: None,
            glider_current: None,
            heading_deg: None,
        }
    }
}

/// What the model predicted for the cycle after a surfacing, kept until the next one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CyclePrediction {
    pub start_time_s: f64,
    pub start: GeoPoint,
    pub duration_s: f64,
    /// Mean velocity through water over the cycle (surface time included), m/s east/north.
    pub through_water: Current,
    /// Energy the uncorrected model uses over the cycle, J.
    pub energy_j: f64,
    /// The heading the model told the glider to steer, degrees.
    pub heading_deg: f64,
}

/// The observed against the predicted consumption, over the cycles seen.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyCalibration {
    pub observed_j: f64,
    pub predicted_j: f64,
    pub cycles: u32,
    ratio_sum: f64,
    ratio_sq_sum: f64,
}

impl EnergyCalibration {
    /// Observed over predicted consumption: 1 until the glider has reported using energy,
    /// then held within [`FACTOR_RANGE`] (battery readings are coarse: a percent of a 3 kWh
    /// pack is about 20 cycles' worth).
    pub fn factor(&self) -> f64 {
        if self.cycles == 0 || self.predicted_j <= 0.0 || self.observed_j <= 0.0 {
            1.0
        } else {
            (self.observed_j / self.predicted_j).clamp(FACTOR_RANGE.0, FACTOR_RANGE.1)
        }
    }

    /// Standard error of the factor from the spread of the per-cycle ratios (needs 2 cycles).
    pub fn factor_sigma(&self) -> Option<f64> {
        if self.cycles < 2 {
            return None;
        }
        let n = self.cycles as f64;
        let mean = self.ratio_sum / n;
        let variance = ((self.ratio_sq_sum / n - mean * mean) * n / (n - 1.0)).max(0.0);
        Some((variance / n).sqrt())
    }

    fn add(&mut self, observed_j: f64, predicted_j: f64) {
        // A battery reading going up is noise (or a fault), not negative consumption.
        if !(observed_j.is_finite()
            && observed_j >= 0.0
            && predicted_j.is_finite()
            && predicted_j > 0.0)
        {
            return;
        }
        self.observed_j += observed_j;
        self.predicted_j += predicted_j;
        self.cycles += 1;
        let r = observed_j / predicted_j;
        self.ratio_sum += r;
        self.ratio_sq_sum += r * r;
    }
}

/// The last cycle's track, where the observed current was felt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleTrack {
    pub start_time_s: f64,
    pub start: GeoPoint,
    pub end_time_s: f64,
    pub end: GeoPoint,
}

/// Where the current estimate came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurrentSource {
    /// The glider's dead-reckoned position against its GPS fix.
    GliderDeadReckoning,
    /// The model's dead reckoning of the last cycle against the GPS fix.
    ModelDeadReckoning,
    /// The glider's own estimate, taken as reported.
    GliderEstimate,
}

/// What the model believes about a mission between surfacings: plain data, stored with each
/// forecast.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelState {
    /// Segment being flown.
    pub segment: usize,
    pub last_fix: Option<Fix>,
    pub next_cycle: Option<CyclePrediction>,
    /// Smoothed mean current over the last cycles, m/s.
    pub observed_current: Option<Current>,
    pub current_source: Option<CurrentSource>,
    pub last_cycle: Option<CycleTrack>,
    pub energy: EnergyCalibration,
}

/// What one surfacing taught the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleObservation {
    /// Mean current over the cycle just ended, if it could be estimated.
    pub current: Option<Current>,
    pub source: Option<CurrentSource>,
    /// Energy the glider used over the cycle, and what the model predicted, J.
    pub energy_used_j: Option<f64>,
    pub energy_predicted_j: Option<f64>,
    pub waypoints_passed: usize,
}

impl ModelState {
    /// Takes in a fix newer than the last one and returns what it showed.
    pub fn assimilate(&mut self, plan: &ResolvedPlan, fix: &Fix) -> CycleObservation {
        let mut seen = CycleObservation {
            current: None,
            source: None,
            energy_used_j: None,
            energy_predicted_j: None,
            waypoints_passed: 0,
        };
        let previous = self.last_fix.filter(|p| fix.time_s > p.time_s);
        let segment_before = self.segment;
        match fix.segment {
            Some(s) => self.segment = s.min(plan.segments.len()),
            None => {
                let from = previous.map_or(fix.position, |p| p.position);
                while self.segment < plan.segments.len() {
                    let (target, radius_m) = plan.waypoints[plan.segments[self.segment].to];
                    if closest_approach_m(from, fix.position, target) <= radius_m {
                        self.segment += 1;
                    } else {
                        break;
                    }
                }
            }
        }
        seen.waypoints_passed = self.segment.saturating_sub(segment_before);

        if let Some(prev) = previous {
            let dt = fix.time_s - prev.time_s;
            let dead_reckoned = match (fix.dead_reckoned, self.next_cycle) {
                (Some(dr), _) => Some((dr, CurrentSource::GliderDeadReckoning)),
                (None, Some(pred)) if (pred.start_time_s - prev.time_s).abs() < 1.0 => {
                    // Turned onto the heading the glider says it flew, if it says.
                    let turn = fix
                        .heading_deg
                        .filter(|h| h.is_finite())
                        .map_or(0.0, |h| (h - pred.heading_deg).to_radians());
                    let (e, n) = (pred.through_water.east_mps, pred.through_water.north_mps);
                    let east = e * turn.cos() + n * turn.sin();
                    let north = -e * turn.sin() + n * turn.cos();
                    Some((
                        offset_ned(prev.position, north * dt, east * dt),
                        CurrentSource::ModelDeadReckoning,
                    ))
                }
                _ => None,
            };
            if let Some((dr, source)) = dead_reckoned {
                let (north_m, east_m) = ned_between(dr, fix.position);
                seen.current = Some(Current {
                    east_mps: east_m / dt,
                    north_mps: north_m / dt,
                });
                seen.source = Some(source);
            }
            if let Some(pred) = self.next_cycle.filter(|p| p.duration_s > 0.0) {
                let observed = fix.energy_used_j - prev.energy_used_j;
                // A cycle that ran longer or shorter than predicted used proportionally more.
                let predicted = pred.energy_j * dt / pred.duration_s;
                self.energy.add(observed, predicted);
                seen.energy_used_j = Some(observed);
                seen.energy_predicted_j = Some(predicted);
            }
            self.last_cycle = Some(CycleTrack {
                start_time_s: prev.time_s,
                start: prev.position,
                end_time_s: fix.time_s,
                end: fix.position,
            });
        }
        if seen.current.is_none() {
            if let Some(c) = fix.glider_current {
                seen.current = Some(c);
                seen.source = Some(CurrentSource::GliderEstimate);
            }
        }
        if let Some(c) = seen.current {
            self.observed_current = Some(match self.observed_current {
                Some(old) => Current {
                    east_mps: CURRENT_SMOOTHING * c.east_mps
                        + (1.0 - CURRENT_SMOOTHING) * old.east_mps,
                    north_mps: CURRENT_SMOOTHING * c.north_mps
                        + (1.0 - CURRENT_SMOOTHING) * old.north_mps,
                },
                None => c,
            });
            self.current_source = seen.source;
        }
        self.last_fix = Some(*fix);
        self.next_cycle = None;
        seen
    }
}

/// Smallest distance from `p` to the straight (local-plane) track from `a` to `b`, m.
fn closest_approach_m(a: GeoPoint, b: GeoPoint, p: GeoPoint) -> f64 {
    let frame = LocalFrame::new(a);
    let (bn, be) = frame.to_ned(b);
    let (pn, pe) = frame.to_ned(p);
    let len2 = bn * bn + be * be;
    let t = if len2 > 0.0 {
        ((pn * bn + pe * be) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (pn - t * bn).hypot(pe - t * be)
}

/// Mean of the field over a cycle's track and the profile's depths: what the dead reckoning of
/// that cycle would have seen had the field been right.
pub fn field_mean_over_cycle(
    field: &dyn CurrentField,
    track: &CycleTrack,
    depth_m: f64,
) -> Current {
    const ALONG: usize = 5;
    const DEPTHS: usize = 11;
    let (north_m, east_m) = ned_between(track.start, track.end);
    let (mut e, mut n) = (0.0, 0.0);
    for i in 0..ALONG {
        let f = (i as f64 + 0.5) / ALONG as f64;
        let p = offset_ned(track.start, north_m * f, east_m * f);
        let t = track.start_time_s + f * (track.end_time_s - track.start_time_s);
        for k in 0..DEPTHS {
            let z = depth_m * k as f64 / (DEPTHS - 1) as f64;
            let c = field.current_at(t, z, p);
            e += c.east_mps;
            n += c.north_mps;
        }
    }
    let count = (ALONG * DEPTHS) as f64;
    Current {
        east_mps: e / count,
        north_mps: n / count,
    }
}

/// A warning for the pilot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Warning {
    /// `battery_low`, `battery_empty`, `waypoint_unreachable`, `seabed_shallower_than_profile`,
    /// `mission_too_long`, `grounded` or `fix_rejected`.
    pub code: String,
    pub message: String,
}

/// The forecast of a waypoint still ahead.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WaypointForecast {
    pub index: usize,
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Arrival, seconds since the Unix epoch (`None`: not reached before the mission stops).
    pub arrival_time_s: Option<f64>,
    /// The same, RFC 3339.
    pub arrival_time: Option<String>,
    pub arrival_dive: Option<u32>,
    pub battery_left_percent: Option<f64>,
}

/// The heading to steer for the next cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Steering {
    pub target_index: usize,
    pub distance_to_target_m: f64,
    /// Great-circle bearing to the target, degrees true.
    pub bearing_deg: f64,
    /// The bearing plus the current compensation, degrees true.
    pub heading_deg: f64,
    /// The compensation alone (`heading − bearing`), degrees.
    pub compensation_deg: f64,
    /// `false` when the current is too strong for a compensated heading.
    pub solvable: bool,
}

/// The end of the mission as forecast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MissionEnd {
    pub time_s: f64,
    pub stop_reason: String,
    pub plan_complete: bool,
    pub dives: u32,
    pub energy_left_percent: f64,
    pub energy_left_wh: f64,
    pub distance_over_ground_km: f64,
}

/// Everything the model concluded from a surfacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forecast {
    pub start: Fix,
    pub steering: Option<Steering>,
    /// The current used to steer (smoothed over the last cycles), m/s.
    pub current_estimate: Option<Current>,
    pub current_source: Option<CurrentSource>,
    /// What the correction adds to the current field, m/s.
    pub field_correction: Current,
    pub energy_factor: f64,
    pub energy_factor_sigma: Option<f64>,
    pub energy_cycles: u32,
    pub waypoints: Vec<WaypointForecast>,
    pub end: MissionEnd,
    pub warnings: Vec<Warning>,
    /// Forecast surfacings: (time s, lat, lon, battery %).
    pub track: Vec<[f64; 4]>,
    /// The model state after this surfacing, with the prediction for the next cycle.
    pub model: ModelState,
}

/// Inputs of a forecast other than the model state.
pub struct ForecastInputs<'a> {
    pub plan: &'a ResolvedPlan,
    pub vehicle: &'a dyn Vehicle,
    pub currents: &'a dyn CurrentField,
    pub bathymetry: &'a dyn Bathymetry,
}

/// The forecast of the rest of the mission from the model's last fix.
pub fn forecast(inputs: &ForecastInputs<'_>, model: &ModelState) -> Result<Forecast, String> {
    let fix = model
        .last_fix
        .ok_or_else(|| "the model has no fix yet".to_string())?;
    let plan = inputs.plan;
    let factor = model.energy.factor();
    let scaled_plan = plan.with_payload_power_scaled(factor);
    let scaled_vehicle = ConsumptionScaled {
        inner: inputs.vehicle,
        factor,
    };
    let segment = model.segment.min(plan.segments.len());
    let profile_depth_m = plan
        .segments
        .get(segment)
        .map_or(0.0, |s| plan.cycle_plans[s.navigation].z_bottom_m);
    let correction = match (model.observed_current, model.last_cycle) {
        (Some(observed), Some(track)) => {
            let field = field_mean_over_cycle(inputs.currents, &track, profile_depth_m);
            Current {
                east_mps: observed.east_mps - field.east_mps,
                north_mps: observed.north_mps - field.north_mps,
            }
        }
        _ => Current::ZERO,
    };
    let corrected = CurrentWithOffset {
        field: inputs.currents,
        offset: correction,
    };
    // The glider dives again once its time at the surface is over; the core's cycle starts
    // with the dive and ends at the surface.
    let surface_time_s = plan
        .segments
        .get(segment)
        .map_or(0.0, |s| plan.cycle_plans[s.navigation].surface_time_s);
    let report = SurfacingReport {
        time_s: fix.time_s + surface_time_s,
        position: fix.position,
        energy_used_j: fix.energy_used_j,
        segment,
        dives: fix.dive,
        current_estimate: model.observed_current,
        yos: None,
        speed_through_water_mps: None,
    };
    let state = MissionState::from_surfacing(plan, &report)?;
    let result = run_mission(
        &scaled_plan,
        &scaled_vehicle,
        Environment::new(&corrected, inputs.bathymetry),
        state.clone(),
        &mut NoSteps,
    );

    // The next cycle without any current (through water) and with the uncorrected consumption:
    // what the next surfacing's dead reckoning and energy are compared with.
    let still = UniformCurrent(Current::ZERO);
    let one = run_mission_cycles(
        plan,
        inputs.vehicle,
        Environment::new(&still, inputs.bathymetry),
        state,
        &mut NoSteps,
        Some(1),
    );
    let mut next_model = model.clone();
    next_model.next_cycle = one.surfacings.first().map(|s| {
        // Arrival to arrival at the surface, as the glider's reports are timed.
        let duration_s = s.time_s - fix.time_s;
        let (north_m, east_m) = ned_between(fix.position, s.position);
        CyclePrediction {
            start_time_s: fix.time_s,
            start: fix.position,
            duration_s,
            through_water: Current {
                east_mps: east_m / duration_s,
                north_mps: north_m / duration_s,
            },
            energy_j: one.final_state.glider.energy.total_j() - fix.energy_used_j,
            heading_deg: s.commanded_heading_deg,
        }
    });

    let capacity_j = plan.battery_energy_j;
    let percent_left = |used_j: f64| 100.0 * (capacity_j - used_j) / capacity_j;
    let steering = plan.segments.get(segment).map(|s| {
        let (target, _) = plan.waypoints[s.to];
        let (distance_m, bearing_deg) = distance_and_bearing(fix.position, target);
        let cycle = &plan.cycle_plans[s.navigation];
        let speed = 0.5 * (cycle.descent.horizontal_speed_mps + cycle.ascent.horizontal_speed_mps);
        let compensate =
            plan.compensation.enabled && fix.dive.saturating_add(1) >= plan.compensation.from_dive;
        let heading = match (compensate, model.observed_current) {
            (true, Some(c)) => compensated_heading_deg(bearing_deg, c, speed),
            _ => Some(bearing_deg),
        };
        Steering {
            target_index: s.to,
            distance_to_target_m: distance_m,
            bearing_deg,
            heading_deg: heading.unwrap_or(bearing_deg),
            compensation_deg: heading
                .map_or(0.0, |h| crate::geo::heading_difference_deg(bearing_deg, h)),
            solvable: heading.is_some(),
        }
    });

    // The hits come in the order the remaining segments are flown (a waypoint may come back).
    let mut hits = result.final_state.waypoints_hit.iter();
    let waypoints = plan.segments[segment..]
        .iter()
        .map(|s| {
            let (p, _) = plan.waypoints[s.to];
            let hit = hits.next().filter(|h| h.waypoint == s.to);
            let battery = hit.and_then(|h| {
                result
                    .surfacings
                    .iter()
                    .find(|r| r.dive == h.dive)
                    .map(|r| r.energy_left_percent)
            });
            WaypointForecast {
                index: s.to,
                name: plan.waypoint_names[s.to].clone(),
                lat_deg: p.lat_deg,
                lon_deg: p.lon_deg,
                arrival_time_s: hit.map(|h| h.time_s),
                arrival_time: hit.map(|h| crate::report::rfc3339(h.time_s)),
                arrival_dive: hit.map(|h| h.dive),
                battery_left_percent: battery,
            }
        })
        .collect();

    let m = &result.metrics;
    let mut warnings = Vec::new();
    if let Some(t) = m.critical_battery_time_s {
        if t <= m.end_time_s {
            warnings.push(Warning {
                code: "battery_low".into(),
                message: format!(
                    "the battery will cross {} % {} (at {}), before the end of the mission",
                    plan.limits.critical_battery_percent,
                    if t <= fix.time_s {
                        "now"
                    } else {
                        "in the forecast"
                    },
                    crate::report::rfc3339(t)
                ),
            });
        }
    }
    match &m.stop_reason {
        StopReason::BatteryEmpty => warnings.push(Warning {
            code: "battery_empty".into(),
            message: format!(
                "the battery runs out at {}, before the plan is complete",
                crate::report::rfc3339(m.end_time_s)
            ),
        }),
        StopReason::WaypointUnreachable { waypoint, detail } => warnings.push(Warning {
            code: "waypoint_unreachable".into(),
            message: format!("waypoint {waypoint} is unreachable against the current: {detail}"),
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
        if !warnings.iter().any(|w| w.code == "waypoint_unreachable") {
            let c = model.observed_current.unwrap_or(Current::ZERO);
            warnings.push(Warning {
                code: "waypoint_unreachable".into(),
                message: format!(
                    "no heading holds the bearing {:.0}° to waypoint {} against the current of {:.2} m/s towards {:.0}°",
                    s.bearing_deg,
                    plan.waypoint_names[s.target_index],
                    c.speed_mps(),
                    c.direction_deg()
                ),
            });
        }
    }
    let mut shallow = None;
    for r in &result.surfacings {
        let bottom = plan
            .segments
            .get(r.segment)
            .map_or(0.0, |s| plan.cycle_plans[s.navigation].z_bottom_m);
        if let Some(seabed) = inputs.bathymetry.seabed_depth_m(r.position) {
            if seabed > 0.0 && seabed < bottom {
                shallow = Some((r, seabed, bottom));
                break;
            }
        }
    }
    if let Some((r, seabed, bottom)) = shallow {
        warnings.push(Warning {
            code: "seabed_shallower_than_profile".into(),
            message: format!(
                "the seabed ({seabed:.0} m) is shallower than the profile's {bottom:.0} m near {:.4}, {:.4} (dive {}, {})",
                r.position.lat_deg,
                r.position.lon_deg,
                r.dive,
                crate::report::rfc3339(r.time_s)
            ),
        });
    }

    let track = std::iter::once([
        fix.time_s,
        fix.position.lat_deg,
        fix.position.lon_deg,
        percent_left(fix.energy_used_j),
    ])
    .chain(result.surfacings.iter().map(|r| {
        [
            r.time_s,
            r.position.lat_deg,
            r.position.lon_deg,
            r.energy_left_percent,
        ]
    }))
    .collect();

    Ok(Forecast {
        start: fix,
        steering,
        current_estimate: model.observed_current,
        current_source: model.current_source,
        field_correction: correction,
        energy_factor: factor,
        energy_factor_sigma: model.energy.factor_sigma(),
        energy_cycles: model.energy.cycles,
        waypoints,
        end: MissionEnd {
            time_s: m.end_time_s,
            stop_reason: m.stop_reason.to_string(),
            plan_complete: matches!(m.stop_reason, StopReason::PlanComplete),
            dives: m.dives,
            energy_left_percent: m.energy_left_percent,
            energy_left_wh: m.energy_left_wh,
            distance_over_ground_km: m.distance_over_ground_km,
        },
        warnings,
        track,
        model: next_model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_approach_is_measured_along_the_track() {
        let a = GeoPoint::new(43.0, 7.0);
        let b = offset_ned(a, 0.0, 10_000.0);
        let p = offset_ned(a, 300.0, 5_000.0);
        // Within the few metres a geodesic and the local plane differ by over 10 km.
        assert!((closest_approach_m(a, b, p) - 300.0).abs() < 5.0);
        // Beyond the end, the distance to the end.
        let q = offset_ned(a, 0.0, 12_000.0);
        assert!((closest_approach_m(a, b, q) - 2_000.0).abs() < 5.0);
        // Before the start, the distance to the start.
        let r = offset_ned(a, 0.0, -700.0);
        assert!((closest_approach_m(a, b, r) - 700.0).abs() < 1.0);
    }

    #[test]
    fn energy_factor_is_the_ratio_of_sums_with_its_spread() {
        let mut e = EnergyCalibration::default();
        assert_eq!(e.factor(), 1.0);
        e.add(12.0, 10.0);
        assert!(e.factor_sigma().is_none());
        e.add(14.0, 10.0);
        assert!((e.factor() - 1.3).abs() < 1e-12);
        // Ratios 1.2 and 1.4: sample sd 0.1414, standard error 0.1.
        assert!((e.factor_sigma().unwrap() - 0.1).abs() < 1e-9);
        e.add(f64::NAN, 10.0);
        e.add(-5.0, 10.0);
        assert_eq!(e.cycles, 2);
        // Coarse readings: nothing seen used yet is no information, and extremes are held.
        let mut coarse = EnergyCalibration::default();
        coarse.add(0.0, 10.0);
        assert_eq!(coarse.factor(), 1.0);
        coarse.add(1e9, 10.0);
        assert_eq!(coarse.factor(), FACTOR_RANGE.1);
    }
}
