//! The cycle: the state machine that flies the legs one after another from the surface back to
//! it, stepping time with forward Euler, and turning, grounding, surfacing early or stopping
//! where the seabed, the battery or the mission's deadline say.

use super::energy::EnergyThresholds;
use super::kinematics::LegFlight;
use super::legs::{BottomTurn, Leg, LegKind, LegMotion, MIN_STEP_S, legs};
use super::stepping::{FIRST_GLIDE_STEP_M, StepBounds, adapted_glide_step_m, step_length};
use super::waypoint::WaypointWatch;
use super::{CyclePlan, GliderState, PayloadPower, StepRecord, StepSink, TimeStep};
use crate::env::{Current, Environment};
use crate::geo::{GeoPoint, LocalFrame, PositionUpdate, heading_difference_deg, wrap_bearing_deg};
use crate::vehicle::{Activity, Phase, Vehicle};
use serde::Serialize;

/// What the mission asks of one cycle.
#[derive(Debug, Clone, Copy)]
pub struct CycleCommand {
    pub dive: u32,
    /// Heading to steer, degrees.
    pub desired_heading_deg: f64,
    /// The waypoint being sought and its validation distance, m.
    pub target: Option<(GeoPoint, f64)>,
    /// Energy-used levels (J) whose first crossing time the cycle reports, e.g. the critical
    /// battery level and the empty battery.
    pub energy_thresholds_j: [f64; 2],
    pub position_update: PositionUpdate,
    /// The cycle stops here (Unix seconds) even mid-dive: the mission's maximum duration.
    pub deadline_s: f64,
}

/// What happened during one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleOutcome {
    pub start_time_s: f64,
    pub end_time_s: f64,
    pub start_position: GeoPoint,
    /// Position at the end of 116, where the next dive starts.
    pub end_position: GeoPoint,
    /// Where dead reckoning put the glider at the end of the cycle.
    pub dead_reckoned_end: GeoPoint,
    /// Mean current over the cycle: (real − dead-reckoned displacement) / cycle time.
    pub current_estimate: Current,
    /// Mean speed through water over the whole cycle (transitions and surface included), m/s.
    pub mean_speed_through_water_mps: f64,
    /// Time the real track first came within the target's validation distance.
    pub target_reached_s: Option<f64>,
    pub closest_approach_m: f64,
    pub max_depth_m: f64,
    /// The descent turned on the altimeter above the seabed rather than at z_bottom.
    pub turned_on_seabed: bool,
    /// The glider met the seabed (altimeter off, or water shallower than the surfacing depth).
    pub grounded: bool,
    pub threshold_crossed_s: [Option<f64>; 2],
    /// The cycle was cut short: the battery emptied or the deadline passed mid-dive.
    pub truncated: bool,
    pub steps: u32,
    pub yos: u32,
}

/// Runs one surfacing-to-surfacing cycle from `state`, which it advances.
#[allow(clippy::too_many_arguments)] // each is a distinct input of the dive level
pub fn simulate_cycle(
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    plan: &CyclePlan,
    payload: &PayloadPower,
    step: TimeStep,
    command: &CycleCommand,
    state: &mut GliderState,
    sink: &mut dyn StepSink,
) -> CycleOutcome {
    let levels = env.currents.depth_levels_m();
    let start = *state;
    let mut dead_reckoned = state.position;
    let mut depth_m = 0.0f64;
    let mut max_depth_m = 0.0f64;
    let mut turned_on_seabed = false;
    let mut grounded = false;
    let mut thresholds = EnergyThresholds::new(command.energy_thresholds_j);
    let mut waypoint = command
        .target
        .map(|target| WaypointWatch::new(target, state.position));
    let mut steps = 0u32;
    let mut yos = 0u32;
    let turn_rate_deg_per_m = (1.0 / vehicle.turning_radius_m()).to_degrees();
    let deadband_deg = vehicle.heading_deadband_deg();
    let desired = wrap_bearing_deg(command.desired_heading_deg);
    let mut truncated = false;
    // The last seabed lookup: the post-step altimeter check at a position serves the next
    // step's turn depth there.
    let mut seabed_cache: Option<(GeoPoint, Option<f64>)> = None;
    let mut seabed_at = |p: GeoPoint| match seabed_cache {
        Some((q, d)) if q == p => d,
        _ => {
            let d = env.bathymetry.seabed_depth_m(p);
            seabed_cache = Some((p, d));
            d
        }
    };
    // A bottom turn at or above z_top ends the multi-yo dive: the glider surfaces instead of
    // doing yos of no height.
    let mut shallow_turn = false;
    let mut surface_now = false;

    'legs: for leg in legs(plan) {
        if surface_now
            && matches!(
                leg.phase,
                Phase::InflectDown | Phase::Descent | Phase::InflectUp
            )
        {
            continue;
        }
        let leg = match leg.kind {
            LegKind::ToDepth { .. } if surface_now && leg.phase == Phase::Ascent => Leg {
                kind: LegKind::ToDepth {
                    depth_m: plan.z_surface_m,
                },
                ..leg
            },
            _ => leg,
        };
        let mut time_in_leg_s = 0.0;
        // Set when the altimeter ends the descent above a rising seabed.
        let mut bottom_reached = false;
        // The depth step of a glide at a ballast, adapted to how fast its speed changes.
        let mut glide_step_m = FIRST_GLIDE_STEP_M;
        // 115 rises from wherever the ascent handed over to the surface over the phase.
        let rise_mps = match leg.kind {
            LegKind::Timed { duration_s, .. } if duration_s > 0.0 => depth_m / duration_s,
            _ => 0.0,
        };
        let flight = LegFlight {
            leg,
            plan,
            vehicle,
            env,
            rise_mps,
        };
        // The bottom turn-around: the shallower of z_bottom and the seabed less the altimeter's
        // safety distance. Evaluated where the descent is, since the glider moves meanwhile.
        loop {
            let mut seabed_ahead = false;
            let target_depth_m = match leg.kind {
                LegKind::ToDepth { depth_m: z } if leg.phase == Phase::Descent => {
                    let turn = BottomTurn::at(
                        z,
                        seabed_at(state.position),
                        payload.altimeter_on.then_some(plan.altimeter_safety_m),
                        plan.z_surface_m,
                    );
                    turned_on_seabed |= turn.above_seabed;
                    grounded |= turn.too_shallow;
                    seabed_ahead = turn.seabed_ahead;
                    turn.depth_m
                }
                LegKind::ToDepth { depth_m: z } => z,
                _ => depth_m,
            };
            if grounded || bottom_reached {
                break;
            }
            if state.time_s >= command.deadline_s || thresholds.crossed_s[1].is_some() {
                truncated = true;
                break 'legs;
            }
            // The leg's speeds where the glider is now: (horizontal, vertical positive down).
            let (u_now, w_now) =
                flight.speeds_mps(depth_m, time_in_leg_s, state.time_s, state.position);
            let remaining_s = leg.time_left_s(time_in_leg_s, depth_m, target_depth_m, w_now);
            if remaining_s <= MIN_STEP_S {
                break;
            }
            let heading_error = heading_difference_deg(state.heading_deg, desired);
            let moving = u_now > 0.0;
            let turn_rate_deg_s = u_now * turn_rate_deg_per_m;
            let turning = moving && heading_error.abs() > 1e-9;
            let (mut dt, bound) = step_length(
                step,
                levels,
                &StepBounds {
                    remaining_s,
                    end_depth_m: matches!(leg.kind, LegKind::ToDepth { .. })
                        .then_some(target_depth_m),
                    depth_m,
                    vertical_mps: w_now,
                    glide_step_m: matches!(leg.motion, LegMotion::AtBallast { .. })
                        .then_some(glide_step_m),
                    // Both modes end a step where a turn ends: a step half turning and half
                    // straight would move along neither heading.
                    turn_s: (turning && turn_rate_deg_s > 0.0)
                        .then(|| (heading_error.abs() / turn_rate_deg_s).max(MIN_STEP_S)),
                },
            );
            let pumping = match leg.kind {
                LegKind::Timed { pump_s, .. } => leg.pumping && time_in_leg_s < pump_s - MIN_STEP_S,
                LegKind::ToDepth { .. } => false,
            };
            let (horizontal_mps, vertical_mps) = match leg.motion {
                LegMotion::Fixed | LegMotion::Rise => (u_now, w_now),
                LegMotion::Ramp(ramp) => {
                    // The exact mean over the step of a glide following a linear ballast ramp.
                    let rho = env
                        .density
                        .density_kg_m3(state.time_s, depth_m, state.position);
                    let w = plan.inflection_mean_vertical_mps(
                        &ramp,
                        (time_in_leg_s, time_in_leg_s + dt),
                        depth_m,
                        rho,
                    );
                    (0.0, w)
                }
                LegMotion::AtBallast { .. } => {
                    // The speeds at mid-step (a midpoint rule in depth), so that a glide whose
                    // speed changes with depth lands where it should; a step cut to land on a
                    // depth is sized again at that speed.
                    let (u, w) = flight.speeds_mps(
                        (depth_m + 0.5 * w_now * dt).max(0.0),
                        time_in_leg_s + 0.5 * dt,
                        state.time_s + 0.5 * dt,
                        state.position,
                    );
                    if let Some(b) = bound {
                        let resized = (b - depth_m) / w;
                        if resized.is_finite() && resized > MIN_STEP_S {
                            dt = resized;
                        }
                    }
                    glide_step_m = adapted_glide_step_m(glide_step_m, ((w - w_now) / w_now).abs());
                    (u, w)
                }
            };
            let mid_depth_m = (depth_m + 0.5 * vertical_mps * dt).max(0.0);

            // Heading: turn at V/R toward the desired heading, move along the mid-step heading.
            let turn_deg = if turning {
                heading_error.signum() * (turn_rate_deg_s * dt).min(heading_error.abs())
            } else {
                0.0
            };
            let mid_heading = (state.heading_deg + 0.5 * turn_deg).to_radians();
            let current =
                env.currents
                    .current_at(state.time_s + 0.5 * dt, mid_depth_m, state.position);
            let through_water_m = horizontal_mps * dt;
            let (dn_w, de_w) = (
                mid_heading.cos() * through_water_m,
                mid_heading.sin() * through_water_m,
            );
            let (dn, de) = (dn_w + current.north_mps * dt, de_w + current.east_mps * dt);
            state.position = command.position_update.apply(state.position, dn, de);
            dead_reckoned = command.position_update.apply(dead_reckoned, dn_w, de_w);
            state.heading_deg = wrap_bearing_deg(state.heading_deg + turn_deg);
            state.distance_through_water_m += through_water_m;
            state.distance_over_ground_m += dn.hypot(de);
            let depth_before_m = depth_m;
            depth_m = (depth_m + vertical_mps * dt).max(0.0);
            if let Some(b) = bound {
                // Landed on a level or the glide's end: no sliver of a step left to it.
                depth_m = b;
            }
            match leg.kind {
                LegKind::ToDepth { .. } => {
                    if (depth_m - target_depth_m) * w_now >= 0.0 {
                        depth_m = target_depth_m;
                        grounded |= seabed_ahead;
                    }
                }
                LegKind::Timed { .. } => {
                    // An inflection that still sinks stops on the seabed, not through it.
                    if vertical_mps > 0.0 {
                        if let Some(seabed) = seabed_at(state.position) {
                            depth_m = depth_m.min(seabed.max(depth_before_m));
                        }
                    }
                }
            }
            // The altimeter pings all along: over a slope rising under the glider, the turn
            // comes where the seabed less the safety distance is, seen from the new position.
            if leg.phase == Phase::Descent {
                if let Some(seabed) = seabed_at(state.position) {
                    if payload.altimeter_on {
                        let limit = seabed - plan.altimeter_safety_m;
                        if depth_m > limit {
                            depth_m = limit.max(depth_before_m);
                            turned_on_seabed = true;
                            bottom_reached = true;
                        }
                    } else if depth_m >= seabed {
                        // Blind to a seabed rising under it, the glider hits it.
                        depth_m = seabed.max(depth_before_m);
                        grounded = true;
                    }
                }
            }
            max_depth_m = max_depth_m.max(depth_m);

            let activity = Activity {
                phase: leg.phase,
                depth_m: mid_depth_m,
                pumping,
                turning: turning && heading_error.abs() > deadband_deg,
                altimeter_on: payload.altimeter_on,
                radio_on: payload.radio_on,
            };
            let nav = vehicle.navigation_power(&activity);
            let used_before_j = state.energy.total_j();
            state
                .energy
                .add(&nav, payload.sensors_w_at(leg.phase, mid_depth_m), dt);
            thresholds.step(used_before_j, state.energy.total_j(), state.time_s, dt);
            state.time_s += dt;
            time_in_leg_s += dt;
            steps += 1;

            if let Some(w) = &mut waypoint {
                w.step(state.position, state.time_s, dt);
            }
            sink.record(&StepRecord {
                time_s: state.time_s,
                dive: command.dive,
                phase: leg.phase,
                position: state.position,
                dead_reckoned,
                depth_m,
                desired_heading_deg: desired,
                heading_deg: state.heading_deg,
                current,
                energy: state.energy,
            });
        }
        if leg.phase == Phase::Descent
            && depth_m <= plan.z_top_m + 1.0
            && plan.yos_per_surfacing > 1
        {
            shallow_turn = true;
        }
        if leg.phase == Phase::InflectUp {
            yos += 1;
            surface_now |= shallow_turn;
        }
        if grounded && leg.phase == Phase::Descent {
            // Stuck on the seabed: the dive does not go on as planned.
            break;
        }
    }

    // The mean current over the cycle, from where the glider is against where it believes it is.
    let duration_s = state.time_s - start.time_s;
    let frame = LocalFrame::new(dead_reckoned);
    let (offset_n, offset_e) = frame.to_ned(state.position);
    let (dr_n, dr_e) = LocalFrame::new(start.position).to_ned(dead_reckoned);
    let current_estimate = if duration_s > 0.0 {
        Current {
            east_mps: offset_e / duration_s,
            north_mps: offset_n / duration_s,
        }
    } else {
        Current::ZERO
    };
    if let Some(seabed) = env.bathymetry.seabed_depth_m(state.position) {
        if seabed <= 0.0 {
            grounded = true;
        }
    }
    CycleOutcome {
        start_time_s: start.time_s,
        end_time_s: state.time_s,
        start_position: start.position,
        end_position: state.position,
        dead_reckoned_end: dead_reckoned,
        current_estimate,
        mean_speed_through_water_mps: if duration_s > 0.0 {
            dr_n.hypot(dr_e) / duration_s
        } else {
            0.0
        },
        target_reached_s: waypoint.and_then(|w| w.reached_s),
        closest_approach_m: waypoint.map_or(f64::INFINITY, |w| w.closest_m),
        max_depth_m,
        turned_on_seabed,
        grounded,
        threshold_crossed_s: thresholds.crossed_s,
        truncated,
        steps,
        yos,
    }
}

#[cfg(test)]
mod tests {
    use super::super::DiveTimer;
    use super::super::test_fixtures::{
        START_S, command, depth_at_end_of, fly, seaexplorer, start, vertical_speed_plan,
    };
    use super::*;
    use crate::env::analytic::{DeepOcean, FlatSeabed, UniformCurrent};

    #[test]
    fn a_glide_lasts_its_depth_over_its_vertical_speed() {
        let plan = vertical_speed_plan(&seaexplorer(), 500.0, 1);
        let still = UniformCurrent::new(0.0, 0.0);
        let (out, state, steps) = fly(&plan, &still, &DeepOcean, true, &command());
        let mut timer = DiveTimer::starting_at(START_S);
        for s in &steps {
            timer.record(s);
        }
        let (w_down, w_up) = (
            plan.descent.vertical_speed_mps,
            plan.ascent.vertical_speed_mps,
        );
        let descent_s = (500.0 - depth_at_end_of(&steps, Phase::InflectDown)) / w_down;
        assert!(
            (timer.phase_s(Phase::Descent) - descent_s).abs() < 1e-6,
            "{timer:?}"
        );
        let ascent_s = (depth_at_end_of(&steps, Phase::InflectUp) - 5.0) / w_up;
        assert!(
            (timer.phase_s(Phase::Ascent) - ascent_s).abs() < 1e-6,
            "{timer:?}"
        );
        // The timed phases last what the transitions say; 116 what the plan says.
        let t = plan.transitions;
        assert!((timer.phase_s(Phase::InflectDown) - t.inflect_down_at_surface_s).abs() < 1e-6);
        assert!((timer.phase_s(Phase::InflectUp) - t.inflect_up_s).abs() < 1e-6);
        assert!((timer.phase_s(Phase::Surface) - 600.0).abs() < 1e-6);
        // The cycle is the sum of its phases, ends at the surface and was flown whole.
        let total_s: f64 = Phase::ALL.iter().map(|&p| timer.phase_s(p)).sum();
        assert!((out.end_time_s - out.start_time_s - total_s).abs() < 1e-6);
        assert_eq!(state.time_s, out.end_time_s);
        assert!(steps.last().unwrap().depth_m < 1e-9);
        // The descent turns at the bottom, where 118 still sinks a little while it is heavy.
        assert_eq!(depth_at_end_of(&steps, Phase::Descent), 500.0);
        let deepest = steps.iter().map(|s| s.depth_m).fold(0.0, f64::max);
        assert!(out.max_depth_m == deepest && deepest > 500.0, "{deepest}");
        assert_eq!((out.yos, out.steps as usize), (1, steps.len()));
        assert!(!out.grounded && !out.turned_on_seabed && !out.truncated);
        // Heading east through still water: the glider is where it believes it is.
        assert!(out.current_estimate.east_mps.abs() < 1e-9);
        assert!(out.end_position.lon_deg > out.start_position.lon_deg);
        let drift_m = LocalFrame::new(out.dead_reckoned_end).distance_m(out.end_position);
        assert!(drift_m < 1e-6, "{drift_m}");
    }

    #[test]
    fn a_current_carries_the_real_track_from_the_dead_reckoned_one() {
        let plan = vertical_speed_plan(&seaexplorer(), 300.0, 1);
        let current = UniformCurrent::new(0.1, -0.05);
        let (out, state, _) = fly(&plan, &current, &DeepOcean, true, &command());
        assert!(
            (out.current_estimate.east_mps - 0.1).abs() < 1e-4,
            "{out:?}"
        );
        assert!(
            (out.current_estimate.north_mps + 0.05).abs() < 1e-4,
            "{out:?}"
        );
        let duration_s = out.end_time_s - out.start_time_s;
        let drift_m = LocalFrame::new(out.dead_reckoned_end).distance_m(out.end_position);
        assert!(
            (drift_m - 0.1f64.hypot(0.05) * duration_s).abs() < 0.5,
            "{drift_m}"
        );
        assert!(state.distance_over_ground_m > state.distance_through_water_m);
    }

    #[test]
    fn several_yos_turn_at_the_top_and_a_shallow_seabed_surfaces_after_one() {
        let plan = vertical_speed_plan(&seaexplorer(), 300.0, 3);
        let still = UniformCurrent::new(0.0, 0.0);
        let (out, _, steps) = fly(&plan, &still, &DeepOcean, true, &command());
        assert_eq!(out.yos, 3);
        // Between the yos the glider turns at z_top, 50 m.
        let top = steps
            .windows(2)
            .find(|w| w[0].phase == Phase::Ascent && w[1].phase == Phase::InflectDown)
            .unwrap();
        assert!((top[0].depth_m - 50.0).abs() < 1e-9, "{:?}", top[0]);
        // A seabed at 60 m: the altimeter turns the glider at 40 m, above z_top, so it does
        // no more yos of no height and surfaces.
        let seabed = FlatSeabed { depth_m: 60.0 };
        let (out, _, steps) = fly(&plan, &still, &seabed, true, &command());
        assert!(out.turned_on_seabed && !out.grounded, "{out:?}");
        assert_eq!(depth_at_end_of(&steps, Phase::Descent), 40.0);
        assert!(
            out.max_depth_m >= 40.0 && out.max_depth_m <= 60.0,
            "{out:?}"
        );
        assert_eq!(out.yos, 1);
    }

    #[test]
    fn without_an_altimeter_the_glider_meets_the_seabed() {
        let plan = vertical_speed_plan(&seaexplorer(), 300.0, 1);
        let still = UniformCurrent::new(0.0, 0.0);
        let seabed = FlatSeabed { depth_m: 150.0 };
        let (out, _, steps) = fly(&plan, &still, &seabed, false, &command());
        assert!(out.grounded && !out.turned_on_seabed, "{out:?}");
        assert!((out.max_depth_m - 150.0).abs() < 1e-9, "{out:?}");
        // Stuck on the seabed, the dive does not go on.
        assert!(steps.iter().all(|s| s.phase.is_diving()));
    }

    #[test]
    fn the_deadline_and_the_empty_battery_cut_a_cycle_short() {
        let plan = vertical_speed_plan(&seaexplorer(), 500.0, 1);
        let still = UniformCurrent::new(0.0, 0.0);
        let deadline = CycleCommand {
            deadline_s: START_S + 1000.0,
            ..command()
        };
        let (out, _, _) = fly(&plan, &still, &DeepOcean, true, &deadline);
        assert!(out.truncated, "{out:?}");
        assert!(out.end_time_s >= START_S + 1000.0 && out.end_time_s <= START_S + 1020.0);
        // A whole cycle's energy, then a level at a third of it and one at two thirds.
        let (whole, state, _) = fly(&plan, &still, &DeepOcean, true, &command());
        assert!(whole.threshold_crossed_s == [None, None] && !whole.truncated);
        let used_j = state.energy.total_j();
        let levels = CycleCommand {
            energy_thresholds_j: [used_j / 3.0, 2.0 * used_j / 3.0],
            ..command()
        };
        let (out, state, _) = fly(&plan, &still, &DeepOcean, true, &levels);
        let [low, empty] = out.threshold_crossed_s;
        let (low, empty) = (low.unwrap(), empty.unwrap());
        assert!(
            START_S < low && low < empty && empty <= out.end_time_s,
            "{out:?}"
        );
        // Empty, the cycle stops within a step of the crossing.
        assert!(out.truncated && out.end_time_s - empty <= 20.0, "{out:?}");
        assert!(state.energy.total_j() >= 2.0 * used_j / 3.0);
    }

    #[test]
    fn a_waypoint_on_the_track_is_reached_and_one_off_it_is_not() {
        let plan = vertical_speed_plan(&seaexplorer(), 300.0, 1);
        let still = UniformCurrent::new(0.0, 0.0);
        // Heading east at ~0.35 m/s for about an hour: 300 m east is on the way.
        let ahead = crate::geo::step_ned(start().position, 0.0, 300.0);
        let on_track = CycleCommand {
            target: Some((ahead, 50.0)),
            ..command()
        };
        let (out, _, _) = fly(&plan, &still, &DeepOcean, true, &on_track);
        let reached = out.target_reached_s.expect("reached");
        assert!(reached > START_S && out.closest_approach_m < 1.0, "{out:?}");
        let aside = crate::geo::step_ned(start().position, 2000.0, 300.0);
        let off_track = CycleCommand {
            target: Some((aside, 50.0)),
            ..command()
        };
        let (out, _, _) = fly(&plan, &still, &DeepOcean, true, &off_track);
        assert_eq!(out.target_reached_s, None);
        assert!((out.closest_approach_m - 2000.0).abs() < 1.0, "{out:?}");
        assert_eq!(
            fly(&plan, &still, &DeepOcean, true, &command())
                .0
                .closest_approach_m,
            f64::INFINITY
        );
    }
}
