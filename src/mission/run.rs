//! The mission loop: from a state, surfacing after surfacing, it asks the guidance for a
//! heading, draws the heading the wind leaves the glider in, simulates the next cycle, and
//! moves on to the next segment when a waypoint is hit, until a limit or the plan's end stops
//! it; and a fleet of such runs in parallel.

use super::guidance;
use super::kernel::{CycleKernel, FullCycles};
use super::outcome::metrics;
use super::{MissionResult, MissionState, ResolvedPlan, StopReason, SurfacingRecord, WaypointHit};
use crate::dive::{CycleCommand, CycleOutcome, StepSink};
use crate::env::Environment;
use crate::geo::{GeoPoint, LocalFrame, distance_and_bearing};
use crate::vehicle::Vehicle;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The random heading the glider is left in at the surface, derived from the seed and the dive
/// number alone so that a mission resumed at any surfacing draws the same sequence.
fn surface_heading_deg(seed: u64, dive: u32) -> f64 {
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed ^ (dive as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    rng.random_range(0.0..360.0)
}

/// The distance of `p` from the track from `from` to `to` in the local frame at `from`, m
/// (right positive).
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
    state: MissionState,
    sink: &mut dyn StepSink,
    max_cycles: Option<u32>,
    guidance: &dyn guidance::Guidance,
) -> MissionResult {
    run_mission_with(
        plan,
        vehicle,
        env,
        state,
        sink,
        max_cycles,
        guidance,
        &mut FullCycles,
    )
}

/// [`run_mission_guided`] with each cycle flown by `kernel`.
#[allow(clippy::too_many_arguments)] // each is a distinct input of the mission level
pub fn run_mission_with(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    mut state: MissionState,
    sink: &mut dyn StepSink,
    max_cycles: Option<u32>,
    guidance: &dyn guidance::Guidance,
    kernel: &mut dyn CycleKernel,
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
        let outcome: CycleOutcome = kernel.fly_cycle(
            plan,
            segment,
            vehicle,
            env,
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

/// Runs several missions in parallel, each with its own glider and state.
pub fn run_fleet(
    plans: &[ResolvedPlan],
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Vec<MissionResult> {
    fleet_with(plans, vehicle, env, || FullCycles)
}

/// [`run_fleet`] with every glider's cycles flown from templates ([`super::TemplateCycles`]):
/// within 1 % of the full loop and many times faster, for large fleets and ensembles.
pub fn run_fleet_from_templates(
    plans: &[ResolvedPlan],
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Vec<MissionResult> {
    fleet_with(plans, vehicle, env, super::TemplateCycles::new)
}

fn fleet_with<K: CycleKernel>(
    plans: &[ResolvedPlan],
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    kernel: impl Fn() -> K + Sync,
) -> Vec<MissionResult> {
    use rayon::prelude::*;
    plans
        .par_iter()
        .map(|p| {
            run_mission_with(
                p,
                vehicle,
                env,
                MissionState::at_launch(p),
                &mut crate::dive::NoSteps,
                None,
                &guidance::BearingWithCompensation,
                &mut kernel(),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Current;

    #[test]
    fn a_run_stops_when_its_step_budget_is_spent() {
        use crate::env::analytic::{DeepOcean, UniformCurrent};
        let vehicle = crate::vehicle::seaexplorer::SeaExplorer::default_config();
        let plan = crate::mission::scenarios::nice_calvi()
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
