//! The mission level: the plan, the resumable mission state, the loop that chains cycles and
//! segments, and the metrics a pilot decides on.
//!
//! At every surfacing the loop asks its [`guidance::Guidance`] for the heading (by default the
//! bearing to the target waypoint, corrected for the current felt during the last cycle,
//! `ΔH = asin(Vc sin β / Vx)`), draws the random heading the wind leaves the glider in, and
//! simulates the next cycle. A waypoint is hit when the real
//! track comes within its validation distance. The loop is pure: the same plan, vehicle,
//! environment and state give the same result, bit for bit.

pub mod amendments;
pub mod guidance;
pub mod plan;
pub mod seabed;
pub mod status;

pub use plan::{MissionPlan, PlanError, PlanFormat, ResolvedPlan};
pub use status::MissionStatus;

use crate::dive::{CycleCommand, CycleOutcome, EnergyUsed, GliderState, StepSink, simulate_cycle};
use crate::env::{Current, Environment};
use crate::geo::{
    GeoPoint, LocalFrame, distance_and_bearing, heading_difference_deg, wrap_bearing_deg,
};
use crate::vehicle::Vehicle;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// More dives than any glider mission makes (a year of 10-minute dives is 52 560).
pub const MAX_DIVES: u32 = 1_000_000;

/// Everything needed to continue a mission from a surfacing: plain data, saved and resumed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionState {
    pub glider: GliderState,
    /// Index of the segment being flown.
    pub segment: usize,
    /// Dives (surfacing cycles) completed.
    pub dives: u32,
    pub yos: u32,
    /// Mean current over the last cycle, from dead reckoning against the GPS fix.
    pub current_estimate: Option<Current>,
    /// Mean speed through water over the last cycle, m/s (what the heading correction uses).
    pub speed_through_water_estimate_mps: Option<f64>,
    /// Cycles in a row whose heading correction had no solution.
    pub unsolvable_cycles: u32,
    /// When the battery crossed the critical level, if it has.
    pub critical_battery_time_s: Option<f64>,
    pub waypoints_hit: Vec<WaypointHit>,
    pub steps: u64,
}

/// What a glider reports at a surfacing, enough to restart the simulation from its real state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfacingReport {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    pub position: GeoPoint,
    /// Energy used since launch (a full pack), J.
    pub energy_used_j: f64,
    /// Segment being flown (0-based).
    pub segment: usize,
    /// Dives completed.
    pub dives: u32,
    /// The current the glider (or the shore) estimated over the last cycle.
    pub current_estimate: Option<Current>,
    /// Yos completed, when known (otherwise one per dive is assumed).
    #[serde(default)]
    pub yos: Option<u32>,
    /// Mean speed through water over the last cycle, m/s, when known.
    #[serde(default)]
    pub speed_through_water_mps: Option<f64>,
}

impl MissionState {
    /// The state at a real surfacing: the mission goes on from where the glider is, with what
    /// it has used. Waypoints before `segment` count as done (`waypoints_hit` lists only those
    /// hit after the restart).
    pub fn from_surfacing(plan: &ResolvedPlan, report: &SurfacingReport) -> Result<Self, String> {
        if !report.time_s.is_finite() {
            return Err(format!("surfacing time {} is not a number", report.time_s));
        }
        if !report.position.is_valid() {
            return Err(format!(
                "surfacing position ({}, {}) is not a valid latitude/longitude",
                report.position.lat_deg, report.position.lon_deg
            ));
        }
        if !(report.energy_used_j.is_finite() && report.energy_used_j >= 0.0) {
            return Err(format!(
                "energy used {} J must be zero or positive",
                report.energy_used_j
            ));
        }
        if report.dives > MAX_DIVES {
            return Err(format!(
                "dive number {} is beyond any mission ({MAX_DIVES})",
                report.dives
            ));
        }
        if report.segment > plan.segments.len() {
            return Err(format!(
                "segment {} does not exist: the plan has {}",
                report.segment,
                plan.segments.len()
            ));
        }
        if let Some(c) = report.current_estimate {
            if !(c.east_mps.is_finite() && c.north_mps.is_finite()) {
                return Err("the current estimate is not a number".into());
            }
        }
        let mut state = Self::at_launch(plan);
        state.glider.time_s = report.time_s;
        state.glider.position = report.position;
        state.glider.energy = EnergyUsed {
            prior_j: report.energy_used_j,
            ..EnergyUsed::default()
        };
        state.segment = report.segment;
        state.dives = report.dives;
        state.yos = report.yos.unwrap_or(report.dives);
        state.current_estimate = report.current_estimate;
        state.speed_through_water_estimate_mps = report
            .speed_through_water_mps
            .filter(|s| s.is_finite() && *s > 0.0);
        Ok(state)
    }

    /// The state at launch.
    pub fn at_launch(plan: &ResolvedPlan) -> Self {
        Self {
            glider: GliderState {
                time_s: plan.start_time_s,
                position: plan.start,
                heading_deg: 0.0,
                energy: EnergyUsed {
                    prior_j: plan.initial_energy_used_j,
                    ..EnergyUsed::default()
                },
                distance_through_water_m: 0.0,
                distance_over_ground_m: 0.0,
            },
            segment: 0,
            dives: 0,
            yos: 0,
            current_estimate: None,
            speed_through_water_estimate_mps: None,
            unsolvable_cycles: 0,
            critical_battery_time_s: None,
            waypoints_hit: Vec::new(),
            steps: 0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointHit {
    pub waypoint: usize,
    pub name: String,
    pub time_s: f64,
    pub dive: u32,
}

/// Why a simulation stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    PlanComplete,
    CriticalBattery {
        percent: f64,
    },
    BatteryEmpty,
    MaxDuration {
        days: f64,
    },
    WaypointUnreachable {
        waypoint: String,
        detail: String,
    },
    Grounded {
        detail: String,
    },
    /// The caller asked for a number of cycles and they are done; the final state resumes it.
    Paused {
        after_dives: u32,
    },
    /// The run took the plan's step budget ([`ResolvedPlan::step_budget`]): it costs more than
    /// the caller allows (checked between cycles, so a run may overshoot by one cycle's steps).
    StepBudgetSpent {
        steps: u64,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::PlanComplete => write!(f, "plan complete"),
            StopReason::CriticalBattery { percent } => {
                write!(f, "battery at the critical level ({percent} %)")
            }
            StopReason::BatteryEmpty => write!(f, "battery empty"),
            StopReason::MaxDuration { days } => write!(f, "maximum duration reached ({days} days)"),
            StopReason::WaypointUnreachable { waypoint, detail } => {
                write!(f, "waypoint {waypoint} unreachable: {detail}")
            }
            StopReason::Grounded { detail } => write!(f, "grounded: {detail}"),
            StopReason::Paused { after_dives } => write!(f, "paused after dive {after_dives}"),
            StopReason::StepBudgetSpent { steps } => {
                write!(f, "step budget spent ({steps} steps)")
            }
        }
    }
}

/// One surfacing, as the glider would report it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfacingRecord {
    pub dive: u32,
    pub segment: usize,
    /// Arrival at the surface (end of the cycle's underwater part is `end_time_s − surface time`).
    pub time_s: f64,
    pub position: GeoPoint,
    pub dead_reckoned: GeoPoint,
    /// Bearing to the target when the dive started, degrees.
    pub bearing_deg: f64,
    /// Heading commanded (bearing plus compensation), degrees.
    pub commanded_heading_deg: f64,
    pub current_estimate: Current,
    pub energy_left_percent: f64,
    pub max_depth_m: f64,
    /// Distance from the segment's great-circle track at the surfacing, m (right positive).
    pub cross_track_m: f64,
}

/// What a pilot decides on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionMetrics {
    pub plan: String,
    pub stop_reason: StopReason,
    pub start_time_s: f64,
    pub end_time_s: f64,
    pub duration_days: f64,
    pub distance_through_water_km: f64,
    pub distance_over_ground_km: f64,
    pub dives: u32,
    pub yos: u32,
    pub waypoints_hit: usize,
    pub segments: usize,
    pub segments_completed: usize,
    pub battery_pack: String,
    pub battery_energy_wh: f64,
    pub energy_used: EnergyUsed,
    pub energy_left_wh: f64,
    pub energy_left_percent: f64,
    /// Seconds since the Unix epoch when the charge fell below the critical level.
    pub critical_battery_time_s: Option<f64>,
    pub critical_battery_percent: f64,
    pub mean_cross_track_m: f64,
    pub max_cross_track_m: f64,
    pub steps: u64,
}

/// A finished (or stopped) simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MissionResult {
    pub metrics: MissionMetrics,
    pub surfacings: Vec<SurfacingRecord>,
    pub final_state: MissionState,
}

/// Heading that holds `bearing_deg` against `current` at `speed_mps` through water:
/// `H = B − asin(Vc sin β / Vx)`, β the angle from the bearing to the current's direction.
/// `None` when the cross-current exceeds the glider's speed or it would make no headway.
pub fn compensated_heading_deg(bearing_deg: f64, current: Current, speed_mps: f64) -> Option<f64> {
    let vc = current.speed_mps();
    if vc == 0.0 {
        return Some(bearing_deg);
    }
    if speed_mps <= 0.0 {
        return None;
    }
    let beta = heading_difference_deg(bearing_deg, current.direction_deg()).to_radians();
    let cross = vc * beta.sin() / speed_mps;
    if cross.abs() > 1.0 {
        return None;
    }
    let correction = cross.asin();
    // Along-track ground speed must stay positive, or the glider drifts backwards.
    if speed_mps * correction.cos() + vc * beta.cos() <= 0.0 {
        return None;
    }
    Some(wrap_bearing_deg(bearing_deg - correction.to_degrees()))
}

/// The speed through water the heading correction divides by: the glide's horizontal speed,
/// or the last cycle's mean speed through water (the glide's before there is one).
pub fn compensation_speed_mps(
    kind: plan::CompensationSpeed,
    cycle: &crate::dive::CyclePlan,
    cycle_mean_mps: Option<f64>,
) -> f64 {
    let glide = 0.5 * (cycle.descent.horizontal_speed_mps + cycle.ascent.horizontal_speed_mps);
    match kind {
        plan::CompensationSpeed::Glide => glide,
        plan::CompensationSpeed::CycleMean => cycle_mean_mps.unwrap_or(glide),
    }
}

/// The random heading the glider is left in at the surface, derived from the seed and the dive
/// number alone so that a mission resumed at any surfacing draws the same sequence.
fn surface_heading_deg(seed: u64, dive: u32) -> f64 {
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed ^ (dive as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    rng.random_range(0.0..360.0)
}

fn cross_track_m(from: GeoPoint, to: GeoPoint, p: GeoPoint) -> f64 {
    let frame = LocalFrame::new(from);
    let (tn, te) = frame.to_ned(to);
    let (pn, pe) = frame.to_ned(p);
    let len = tn.hypot(te);
    if len == 0.0 {
        0.0
    } else {
        (pe * tn - pn * te) / len
    }
}

/// Runs a plan from `state` until it stops, sending every step to `sink`.
pub fn run_mission(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    state: MissionState,
    sink: &mut dyn StepSink,
) -> MissionResult {
    run_mission_cycles(plan, vehicle, env, state, sink, None)
}

/// Runs at most `max_cycles` more cycles (all, with `None`). A mission paused this way and
/// resumed from its `final_state` gives the same result as one run straight through.
pub fn run_mission_cycles(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    state: MissionState,
    sink: &mut dyn StepSink,
    max_cycles: Option<u32>,
) -> MissionResult {
    run_mission_guided(
        plan,
        vehicle,
        env,
        state,
        sink,
        max_cycles,
        &guidance::BearingWithCompensation,
    )
}

/// [`run_mission_cycles`] with the heading at each surfacing chosen by `guidance`.
pub fn run_mission_guided(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    mut state: MissionState,
    sink: &mut dyn StepSink,
    max_cycles: Option<u32>,
    guidance: &dyn guidance::Guidance,
) -> MissionResult {
    let mut cycles_left = max_cycles;
    let steps_at_start = state.steps;
    let capacity_j = plan.battery_energy_j;
    let critical_used_j = capacity_j * (1.0 - plan.limits.critical_battery_percent / 100.0);
    let end_limit_s = plan.start_time_s + plan.limits.max_duration_days * 86_400.0;
    let mut surfacings = Vec::new();
    let percent_left = |used_j: f64| 100.0 * (capacity_j - used_j) / capacity_j;

    let stop_reason = loop {
        let used_j = state.glider.energy.total_j();
        if state.critical_battery_time_s.is_none() && used_j >= critical_used_j {
            // Already below the critical level (a partly charged pack, a late restart).
            state.critical_battery_time_s = Some(state.glider.time_s);
        }
        if state.segment >= plan.segments.len() {
            break StopReason::PlanComplete;
        }
        if used_j >= capacity_j {
            break StopReason::BatteryEmpty;
        }
        if plan.limits.stop_at_critical_battery && used_j >= critical_used_j {
            break StopReason::CriticalBattery {
                percent: plan.limits.critical_battery_percent,
            };
        }
        if state.glider.time_s >= end_limit_s {
            break StopReason::MaxDuration {
                days: plan.limits.max_duration_days,
            };
        }
        let segment = plan.segments[state.segment];
        let (target, radius_m) = plan.waypoints[segment.to];
        if cycles_left == Some(0) {
            break StopReason::Paused {
                after_dives: state.dives,
            };
        }
        if plan
            .step_budget
            .is_some_and(|budget| state.steps - steps_at_start >= budget)
        {
            break StopReason::StepBudgetSpent {
                steps: state.steps - steps_at_start,
            };
        }
        let (distance_m, bearing_deg) = distance_and_bearing(state.glider.position, target);
        if distance_m <= radius_m {
            state.waypoints_hit.push(WaypointHit {
                waypoint: segment.to,
                name: plan.waypoint_names[segment.to].clone(),
                time_s: state.glider.time_s,
                dive: state.dives,
            });
            state.segment += 1;
            continue;
        }
        let cycle_plan = &plan.cycle_plans[segment.navigation];
        let dive = state.dives + 1;
        let decision = guidance.heading(&guidance::Surfacing {
            plan,
            segment: state.segment,
            dive,
            time_s: state.glider.time_s,
            position: state.glider.position,
            target,
            bearing_deg,
            current_estimate: state.current_estimate,
            speed_through_water_estimate_mps: state.speed_through_water_estimate_mps,
        });
        match &decision.cannot_hold_track {
            None => state.unsolvable_cycles = 0,
            Some(why) => {
                state.unsolvable_cycles += 1;
                if state.unsolvable_cycles >= plan.limits.unreachable_after_cycles {
                    break StopReason::WaypointUnreachable {
                        waypoint: plan.waypoint_names[segment.to].clone(),
                        detail: format!("{why} for {} cycles in a row", state.unsolvable_cycles),
                    };
                }
            }
        }
        let commanded = decision.heading_deg;
        state.glider.heading_deg = surface_heading_deg(plan.seed, dive);
        let command = CycleCommand {
            dive,
            desired_heading_deg: commanded,
            target: Some((target, radius_m)),
            energy_thresholds_j: [critical_used_j, capacity_j],
            position_update: plan.position_update,
            deadline_s: end_limit_s,
        };
        let outcome: CycleOutcome = simulate_cycle(
            vehicle,
            env,
            cycle_plan,
            &plan.payloads[segment.payload],
            plan.time_step,
            &command,
            &mut state.glider,
            sink,
        );
        state.dives = dive;
        cycles_left = cycles_left.map(|n| n.saturating_sub(1));
        state.yos += outcome.yos;
        state.steps += outcome.steps as u64;
        state.current_estimate = Some(outcome.current_estimate);
        state.speed_through_water_estimate_mps = Some(outcome.mean_speed_through_water_mps);
        if state.critical_battery_time_s.is_none() {
            state.critical_battery_time_s = outcome.threshold_crossed_s[0];
        }
        if outcome.grounded {
            break StopReason::Grounded {
                detail: format!(
                    "dive {dive} met water too shallow to fly the profile near ({:.4}°, {:.4}°)",
                    outcome.end_position.lat_deg, outcome.end_position.lon_deg
                ),
            };
        }
        if outcome.threshold_crossed_s[1].is_some() {
            // The battery died underwater: nothing after that time happened.
            break StopReason::BatteryEmpty;
        }
        if outcome.truncated {
            break StopReason::MaxDuration {
                days: plan.limits.max_duration_days,
            };
        }
        let (from, _) = plan.waypoints[segment.from];
        surfacings.push(SurfacingRecord {
            dive,
            segment: state.segment,
            time_s: outcome.end_time_s - cycle_plan.surface_time_s,
            position: outcome.end_position,
            dead_reckoned: outcome.dead_reckoned_end,
            bearing_deg,
            commanded_heading_deg: commanded,
            current_estimate: outcome.current_estimate,
            energy_left_percent: percent_left(state.glider.energy.total_j()),
            max_depth_m: outcome.max_depth_m,
            cross_track_m: cross_track_m(from, target, outcome.end_position),
        });
        if let Some(time_s) = outcome.target_reached_s {
            state.waypoints_hit.push(WaypointHit {
                waypoint: segment.to,
                name: plan.waypoint_names[segment.to].clone(),
                time_s,
                dive,
            });
            state.segment += 1;
        }
    };
    let metrics = metrics(plan, &state, &surfacings, stop_reason);
    MissionResult {
        metrics,
        surfacings,
        final_state: state,
    }
}

fn metrics(
    plan: &ResolvedPlan,
    state: &MissionState,
    surfacings: &[SurfacingRecord],
    stop_reason: StopReason,
) -> MissionMetrics {
    let g = &state.glider;
    let left_j = plan.battery_energy_j - g.energy.total_j();
    let cross: Vec<f64> = surfacings.iter().map(|s| s.cross_track_m.abs()).collect();
    MissionMetrics {
        plan: plan.name.clone(),
        stop_reason,
        start_time_s: plan.start_time_s,
        end_time_s: g.time_s,
        duration_days: (g.time_s - plan.start_time_s) / 86_400.0,
        distance_through_water_km: g.distance_through_water_m / 1000.0,
        distance_over_ground_km: g.distance_over_ground_m / 1000.0,
        dives: state.dives,
        yos: state.yos,
        waypoints_hit: state.waypoints_hit.len(),
        segments: plan.segments.len(),
        segments_completed: state.segment.min(plan.segments.len()),
        battery_pack: plan.battery_pack.clone(),
        battery_energy_wh: plan.battery_energy_j / 3600.0,
        energy_used: g.energy,
        energy_left_wh: left_j / 3600.0,
        energy_left_percent: 100.0 * left_j / plan.battery_energy_j,
        critical_battery_time_s: state.critical_battery_time_s,
        critical_battery_percent: plan.limits.critical_battery_percent,
        mean_cross_track_m: if cross.is_empty() {
            0.0
        } else {
            cross.iter().sum::<f64>() / cross.len() as f64
        },
        max_cross_track_m: cross.iter().cloned().fold(0.0, f64::max),
        steps: state.steps,
    }
}

/// Runs several missions in parallel, each with its own glider and state.
pub fn run_fleet(
    plans: &[ResolvedPlan],
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Vec<MissionResult> {
    use rayon::prelude::*;
    plans
        .par_iter()
        .map(|p| {
            run_mission(
                p,
                vehicle,
                env,
                MissionState::at_launch(p),
                &mut crate::dive::NoSteps,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensation_crabs_into_the_cross_current() {
        // Heading east across a northward current of a third of the speed: steer asin(1/3)
        // south of east (docs/models.md §4: −19.4712° counter-clockwise), i.e. 109.47° true.
        let c = Current {
            east_mps: 0.0,
            north_mps: 0.1,
        };
        let h = compensated_heading_deg(90.0, c, 0.3).unwrap();
        assert!((h - 109.4712).abs() < 1e-3, "{h}");
        assert!(
            compensated_heading_deg(
                90.0,
                Current {
                    east_mps: 0.0,
                    north_mps: 0.4
                },
                0.3
            )
            .is_none()
        );
        // A head current stronger than the glider: no headway.
        assert!(
            compensated_heading_deg(
                90.0,
                Current {
                    east_mps: -0.5,
                    north_mps: 0.0
                },
                0.3
            )
            .is_none()
        );
    }

    #[test]
    fn a_run_stops_when_its_step_budget_is_spent() {
        use crate::env::analytic::{DeepOcean, UniformCurrent};
        let vehicle = crate::vehicle::seaexplorer::SeaExplorer::default_config();
        let plan = crate::scenarios::nice_calvi()
            .validate(&vehicle, "test")
            .unwrap();
        let still = UniformCurrent(Current::ZERO);
        let run = |plan: &ResolvedPlan| {
            run_mission(
                plan,
                &vehicle,
                Environment::new(&still, &DeepOcean),
                MissionState::at_launch(plan),
                &mut crate::dive::NoSteps,
            )
        };
        let whole = run(&plan);
        assert_eq!(whole.metrics.stop_reason, StopReason::PlanComplete);
        let budget = whole.metrics.steps / 4;
        let cut = run(&plan.with_step_budget(budget));
        match cut.metrics.stop_reason {
            StopReason::StepBudgetSpent { steps } => {
                assert!(steps >= budget && steps < whole.metrics.steps, "{steps}")
            }
            other => panic!("expected the step budget to stop the run, got {other:?}"),
        }
        // A budget the run fits in changes nothing.
        assert_eq!(run(&plan.with_step_budget(whole.metrics.steps)), whole);
    }

    #[test]
    fn surface_headings_are_seeded() {
        assert_eq!(surface_heading_deg(7, 3), surface_heading_deg(7, 3));
        assert_ne!(surface_heading_deg(7, 3), surface_heading_deg(8, 3));
        assert!((0.0..360.0).contains(&surface_heading_deg(1, 1)));
    }
}
