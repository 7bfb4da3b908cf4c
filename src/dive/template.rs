//! A cycle flown once and reused: the fast cycle of ensembles and large fleets.
//!
//! In water deeper than the dive, a cycle's vertical motion, its speeds through water and its
//! energy do not depend on where the glider is or on the current: only its heading and the
//! current it drifts in do. So a cycle plan is flown once with the full step loop through still,
//! deep water ([`CycleTemplate::fly`]), and what later cycles need is kept:
//! - the through-water distance and energy along the cycle (for the turn, the threshold
//!   crossings and the totals);
//! - the cycle cut in a few stretches of time, each with how its time spreads over the current
//!   field's depth levels.
//!
//! A later cycle ([`fly_from_template`]) then costs one depth-mean current a stretch (a gridded
//! field answers it from its levels at once: `CurrentField::depth_mean_current`) instead of one
//! sample a step. The turn from the surface heading to the one commanded is the full loop's
//! (a turning radius, per metre through water) in closed form. Where the template would not
//! hold (a seabed that the dive could meet, the deadline or the empty battery within the
//! cycle), it answers `None` and the full cycle flies: `mission::CycleKernel` chooses.

use super::energy::EnergyThresholds;
use super::waypoint::WaypointWatch;
use super::{
    CycleCommand, CycleOutcome, CyclePlan, EnergyUsed, GliderState, PayloadPower, StepRecord,
    TimeStep, simulate_cycle,
};
use crate::env::analytic::DeepOcean;
use crate::env::density::WaterDensity;
use crate::env::{Current, CurrentField, DepthWeights, Environment};
use crate::geo::{GeoPoint, LocalFrame, PositionUpdate, heading_difference_deg, wrap_bearing_deg};
use crate::vehicle::{Activity, Phase, Vehicle};

/// Underwater stretches a cycle is cut into (the time at the surface is one more).
const UNDERWATER_STRETCHES: usize = 2;
/// Depth nodes for a field with no levels of its own, m apart.
const NODE_SPACING_M: f64 = 10.0;
/// The seabed must be this much deeper than the template needs, m.
const SEABED_MARGIN_M: f64 = 1.0;

/// One stretch of a cycle: offsets from the cycle's start, s; through-water distances, m.
#[derive(Debug, Clone, PartialEq)]
struct Stretch {
    start_s: f64,
    end_s: f64,
    /// The mean time of the stretch and the through-water distance flown by then.
    mean_s: f64,
    mean_m: f64,
    start_m: f64,
    end_m: f64,
    /// Fractions of the stretch's time at the nodes `first..first + weights.len()`.
    first: usize,
    weights: Vec<f64>,
    /// The stretch's speeds through water and how long each is held, (m/s, s): the distance
    /// over ground is their sum with the current, as the full loop sums its steps.
    speeds: Vec<(f64, f64)>,
}

/// Consecutive steps whose speeds through water differ by less than this are one speed, m/s.
const SAME_SPEED_MPS: f64 = 0.002;

/// A cycle plan flown once through still, deep water, for reuse.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleTemplate {
    nodes_m: Vec<f64>,
    stretches: Vec<Stretch>,
    duration_s: f64,
    through_water_m: f64,
    energy: EnergyUsed,
    /// At the end of each step: the offset from the start, s, the energy used, J, and the
    /// through-water distance, m.
    step_end_s: Vec<f64>,
    step_energy_j: Vec<f64>,
    step_distance_m: Vec<f64>,
    max_depth_m: f64,
    yos: u32,
    steps: u32,
    /// The shallowest seabed the template holds over, m.
    min_seabed_m: f64,
    /// What turning adds to the power, W, and over what distance the turn runs per radian.
    roll_w: f64,
    turning_radius_m: f64,
    deadband_deg: f64,
}

/// Still water that keeps a field's depth levels, so that the adaptive step lands where it
/// would in the field.
struct StillOnLevels<'a>(&'a [f64]);

impl CurrentField for StillOnLevels<'_> {
    fn current_at(&self, _: f64, _: f64, _: GeoPoint) -> Current {
        Current::ZERO
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.0
    }

    fn describe(&self) -> String {
        "still water".into()
    }
}

/// Where `depth_m` falls between `nodes`: the lower node and the upper one's weight, as a
/// gridded field's axis brackets it (held at the ends).
fn bracket(nodes: &[f64], depth_m: f64) -> (usize, f64) {
    let n = nodes.len();
    if n == 1 || depth_m <= nodes[0] {
        return (0, 0.0);
    }
    if depth_m >= nodes[n - 1] {
        return (n - 1, 0.0);
    }
    let lower = nodes.partition_point(|&v| v <= depth_m) - 1;
    let (a, b) = (nodes[lower], nodes[lower + 1]);
    (lower, (depth_m - a) / (b - a))
}

impl CycleTemplate {
    /// Flies `plan` once from `start` (its time and place set the water's density) through
    /// still water on `levels` (the current field's depth levels, empty for a continuous
    /// field) over no seabed.
    #[allow(clippy::too_many_arguments)] // each is a distinct input of the dive level
    pub fn fly(
        vehicle: &dyn Vehicle,
        density: &dyn WaterDensity,
        levels: &[f64],
        plan: &CyclePlan,
        payload: &PayloadPower,
        step: TimeStep,
        position_update: PositionUpdate,
        start: &GliderState,
    ) -> CycleTemplate {
        let still = StillOnLevels(levels);
        let env = Environment::new(&still, &DeepOcean).with_density(density);
        let mut state = GliderState {
            heading_deg: 0.0,
            energy: EnergyUsed::default(),
            distance_through_water_m: 0.0,
            distance_over_ground_m: 0.0,
            ..*start
        };
        let command = CycleCommand {
            dive: 1,
            desired_heading_deg: 0.0,
            target: None,
            energy_thresholds_j: [f64::INFINITY; 2],
            position_update,
            deadline_s: f64::INFINITY,
        };
        let mut records: Vec<StepRecord> = Vec::new();
        let outcome = simulate_cycle(
            vehicle,
            env,
            plan,
            payload,
            step,
            &command,
            &mut state,
            &mut records,
        );
        let t0 = start.time_s;
        let frame = LocalFrame::new(start.position);
        let max_depth_m = outcome.max_depth_m;
        let nodes_m: Vec<f64> = if levels.is_empty() {
            let n = (max_depth_m / NODE_SPACING_M).ceil() as usize + 2;
            (0..n).map(|i| i as f64 * NODE_SPACING_M).collect()
        } else {
            levels.to_vec()
        };

        let underwater_s = records
            .iter()
            .filter(|r| r.phase != Phase::Surface)
            .map(|r| r.time_s - t0)
            .fold(0.0, f64::max);
        let count = UNDERWATER_STRETCHES + 1;
        // Per stretch: duration, Σ dt·t, Σ dt·s, end time and distance, weights on every node,
        // speeds held.
        let mut acc = vec![
            (
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                vec![0.0; nodes_m.len()],
                Vec::<(f64, f64)>::new()
            );
            count
        ];
        let (mut step_end_s, mut step_energy_j, mut step_distance_m) = (
            Vec::with_capacity(records.len()),
            Vec::with_capacity(records.len()),
            Vec::with_capacity(records.len()),
        );
        let (mut time_s, mut depth_m, mut distance_m) = (t0, 0.0, 0.0);
        for r in &records {
            let dt = r.time_s - time_s;
            let d = frame.to_ned(r.position).0;
            let mid_t = time_s + 0.5 * dt - t0;
            let mid_m = 0.5 * (distance_m + d);
            let mid_depth = 0.5 * (depth_m + r.depth_m);
            let k = if r.phase == Phase::Surface {
                count - 1
            } else if underwater_s > 0.0 {
                ((mid_t / underwater_s * UNDERWATER_STRETCHES as f64) as usize)
                    .min(UNDERWATER_STRETCHES - 1)
            } else {
                0
            };
            let a = &mut acc[k];
            a.0 += dt;
            a.1 += dt * mid_t;
            a.2 += dt * mid_m;
            a.3 = r.time_s - t0;
            a.4 = d;
            let (lower, f) = bracket(&nodes_m, mid_depth);
            a.5[lower] += dt * (1.0 - f);
            if f > 0.0 {
                a.5[lower + 1] += dt * f;
            }
            if dt > 0.0 {
                let speed = (d - distance_m) / dt;
                match a.6.last_mut() {
                    Some((u, held)) if (*u - speed).abs() < SAME_SPEED_MPS => {
                        *u = (*u * *held + speed * dt) / (*held + dt);
                        *held += dt;
                    }
                    _ => a.6.push((speed, dt)),
                }
            }
            step_end_s.push(r.time_s - t0);
            step_energy_j.push(r.energy.total_j());
            step_distance_m.push(d);
            (time_s, depth_m, distance_m) = (r.time_s, r.depth_m, d);
        }
        let mut stretches = Vec::with_capacity(count);
        let (mut start_s, mut start_m) = (0.0, 0.0);
        for (duration, st, sm, end_s, end_m, weights, speeds) in acc {
            if duration <= 0.0 {
                continue;
            }
            let first = weights.iter().position(|&w| w > 0.0).unwrap_or(0);
            let last = weights.iter().rposition(|&w| w > 0.0).unwrap_or(0);
            stretches.push(Stretch {
                start_s,
                end_s,
                mean_s: st / duration,
                mean_m: sm / duration,
                start_m,
                end_m,
                first,
                weights: weights[first..=last].iter().map(|w| w / duration).collect(),
                speeds,
            });
            (start_s, start_m) = (end_s, end_m);
        }
        let turning = |turning: bool| {
            vehicle
                .navigation_power(&Activity {
                    phase: Phase::Descent,
                    depth_m: 0.5 * plan.z_bottom_m,
                    pumping: false,
                    turning,
                    altimeter_on: payload.altimeter_on,
                    radio_on: payload.radio_on,
                })
                .roll_w
        };
        let min_seabed_m = if payload.altimeter_on {
            (plan.z_bottom_m + plan.altimeter_safety_m).max(max_depth_m)
        } else {
            max_depth_m
        } + SEABED_MARGIN_M;
        CycleTemplate {
            nodes_m,
            stretches,
            duration_s: outcome.end_time_s - t0,
            through_water_m: distance_m,
            energy: state.energy,
            step_end_s,
            step_energy_j,
            step_distance_m,
            max_depth_m,
            yos: outcome.yos,
            steps: outcome.steps,
            min_seabed_m,
            roll_w: turning(true) - turning(false),
            turning_radius_m: vehicle.turning_radius_m(),
            deadband_deg: vehicle.heading_deadband_deg(),
        }
    }

    /// The time offset at which the through-water distance reaches `distance_m`, s.
    fn time_at_distance_s(&self, distance_m: f64) -> f64 {
        let d = &self.step_distance_m;
        let i = d.partition_point(|&x| x < distance_m);
        if i >= d.len() {
            return self.duration_s;
        }
        let (t1, d1) = (self.step_end_s[i], d[i]);
        let (t0, d0) = if i == 0 {
            (0.0, 0.0)
        } else {
            (self.step_end_s[i - 1], d[i - 1])
        };
        if d1 > d0 {
            t0 + (distance_m - d0) / (d1 - d0) * (t1 - t0)
        } else {
            t1
        }
    }

    /// When the energy used first reaches `level_j` from `used_before_j`, as an offset, s.
    fn time_at_energy_s(&self, used_before_j: f64, level_j: f64) -> Option<f64> {
        let mut thresholds = EnergyThresholds::new([level_j, f64::INFINITY]);
        let (mut t, mut e) = (0.0, used_before_j);
        for (&end_s, &used_j) in self.step_end_s.iter().zip(&self.step_energy_j) {
            let after = used_before_j + used_j;
            thresholds.step(e, after, t, end_s - t);
            if thresholds.crossed_s[0].is_some() {
                break;
            }
            (t, e) = (end_s, after);
        }
        thresholds.crossed_s[0]
    }
}

/// The through-water track of a cycle that starts on one heading and turns to another at a
/// turning radius (per metre through water, as the full loop turns), then flies straight.
struct TurnThenStraight {
    start_rad: f64,
    /// +1 turning clockwise, −1 anticlockwise, 0 not turning.
    sense: f64,
    turn_m: f64,
    radius_m: f64,
    end_rad: f64,
}

impl TurnThenStraight {
    fn new(from_deg: f64, to_deg: f64, radius_m: f64) -> Self {
        let delta = heading_difference_deg(from_deg, to_deg);
        let sense = if delta.abs() > 1e-9 {
            delta.signum()
        } else {
            0.0
        };
        Self {
            start_rad: from_deg.to_radians(),
            sense,
            turn_m: sense.abs() * radius_m * delta.abs().to_radians(),
            radius_m,
            end_rad: to_deg.to_radians(),
        }
    }

    /// The heading after `distance_m` through water, degrees.
    fn heading_deg(&self, distance_m: f64) -> f64 {
        if distance_m >= self.turn_m {
            return wrap_bearing_deg(self.end_rad.to_degrees());
        }
        wrap_bearing_deg((self.start_rad + self.sense * distance_m / self.radius_m).to_degrees())
    }

    /// North and east through water after `distance_m`, m.
    fn displacement_m(&self, distance_m: f64) -> (f64, f64) {
        let arc_m = distance_m.min(self.turn_m);
        let (mut north, mut east) = (0.0, 0.0);
        let mut heading = self.start_rad;
        if arc_m > 0.0 {
            heading = self.start_rad + self.sense * arc_m / self.radius_m;
            let r = self.sense * self.radius_m;
            north += r * (heading.sin() - self.start_rad.sin());
            east -= r * (heading.cos() - self.start_rad.cos());
        }
        if distance_m > arc_m {
            if arc_m >= self.turn_m && self.sense != 0.0 {
                heading = self.end_rad;
            }
            let straight_m = distance_m - arc_m;
            north += straight_m * heading.cos();
            east += straight_m * heading.sin();
        }
        (north, east)
    }
}

/// Flies one cycle from `template` as the full loop would from `state`, which it advances, or
/// `None` (leaving `state` as it was) where the template does not hold: a seabed the dive could
/// meet, the deadline or the empty battery within the cycle.
pub fn fly_from_template(
    template: &CycleTemplate,
    env: Environment<'_>,
    command: &CycleCommand,
    state: &mut GliderState,
) -> Option<CycleOutcome> {
    let t = template;
    let (t0, p0) = (state.time_s, state.position);
    let used_before_j = state.energy.total_j();
    if t.duration_s <= 0.0
        || t0 + t.duration_s > command.deadline_s
        || used_before_j + t.energy.total_j() >= command.energy_thresholds_j[1]
    {
        return None;
    }
    let deep_enough = |p: GeoPoint| {
        env.bathymetry
            .seabed_depth_m(p)
            .is_none_or(|d| d >= t.min_seabed_m)
    };
    let desired = wrap_bearing_deg(command.desired_heading_deg);
    let track = TurnThenStraight::new(state.heading_deg, desired, t.turning_radius_m);
    let at = |north_m: f64, east_m: f64| command.position_update.apply(p0, north_m, east_m);
    let mut watch = command.target.map(|target| WaypointWatch::new(target, p0));
    // The drift so far (north, east), m, and the last stretch's current, the guess for the next.
    let (mut drift_n, mut drift_e) = (0.0, 0.0);
    let mut guess = Current::ZERO;
    let (heading_n, heading_e) = {
        let h = desired.to_radians();
        (h.cos(), h.sin())
    };
    let mut over_ground_m = 0.0;
    let mut end = p0;
    for s in &t.stretches {
        let duration = s.end_s - s.start_s;
        let (wn, we) = track.displacement_m(s.mean_m);
        let lag_s = s.mean_s - s.start_s;
        let mid = at(
            wn + drift_n + guess.north_mps * lag_s,
            we + drift_e + guess.east_mps * lag_s,
        );
        if !deep_enough(mid) {
            return None;
        }
        let c = env.currents.depth_mean_current(
            t0 + s.mean_s,
            mid,
            &DepthWeights {
                nodes_m: &t.nodes_m,
                first: s.first,
                weights: &s.weights,
            },
        );
        drift_n += c.north_mps * duration;
        drift_e += c.east_mps * duration;
        guess = c;
        for &(u, held_s) in &s.speeds {
            let (vn, ve) = (u * heading_n + c.north_mps, u * heading_e + c.east_mps);
            over_ground_m += held_s * (vn * vn + ve * ve).sqrt();
        }
        let (en, ee) = track.displacement_m(s.end_m);
        end = at(en + drift_n, ee + drift_e);
        if !deep_enough(end) {
            return None;
        }
        if let Some(w) = &mut watch {
            // Along the stretch, time goes as the distance through water (the current's drift
            // is the smaller part), or evenly where the glider does not move through water.
            w.stretch(end, |f| {
                let (m0, m1) = (s.start_m, s.end_m);
                t0 + if m1 - m0 > 1.0 {
                    t.time_at_distance_s(m0 + f * (m1 - m0))
                } else {
                    s.start_s + f * duration
                }
            });
        }
    }
    if env.bathymetry.seabed_depth_m(end).is_some_and(|d| d <= 0.0) {
        return None;
    }

    // Turning costs roll power while the heading is off by more than the deadband.
    let roll_m = t.turning_radius_m
        * (heading_difference_deg(state.heading_deg, desired).abs() - t.deadband_deg)
            .max(0.0)
            .to_radians();
    let roll_j = if roll_m > 0.0 {
        t.roll_w * (t.time_at_distance_s(roll_m) - t.time_at_distance_s(0.0))
    } else {
        0.0
    };
    let (dr_n, dr_e) = track.displacement_m(t.through_water_m);
    let dead_reckoned = at(dr_n, dr_e);
    let critical_s = t
        .time_at_energy_s(used_before_j, command.energy_thresholds_j[0])
        .map(|offset_s| t0 + offset_s);

    let e = &t.energy;
    let used = &mut state.energy;
    used.hotel_j += e.hotel_j;
    used.buoyancy_j += e.buoyancy_j;
    used.moving_mass_j += e.moving_mass_j;
    used.roll_j += e.roll_j + roll_j;
    used.altimeter_j += e.altimeter_j;
    used.communication_j += e.communication_j;
    used.payload_j += e.payload_j;
    state.time_s = t0 + t.duration_s;
    state.position = end;
    state.heading_deg = track.heading_deg(t.through_water_m);
    state.distance_through_water_m += t.through_water_m;
    state.distance_over_ground_m += over_ground_m;

    let duration_s = t.duration_s;
    Some(CycleOutcome {
        start_time_s: t0,
        end_time_s: state.time_s,
        start_position: p0,
        end_position: end,
        dead_reckoned_end: dead_reckoned,
        current_estimate: Current {
            east_mps: drift_e / duration_s,
            north_mps: drift_n / duration_s,
        },
        mean_speed_through_water_mps: dr_n.hypot(dr_e) / duration_s,
        target_reached_s: watch.and_then(|w| w.reached_s),
        closest_approach_m: watch.map_or(f64::INFINITY, |w| w.closest_m),
        max_depth_m: t.max_depth_m,
        turned_on_seabed: false,
        grounded: false,
        threshold_crossed_s: [critical_s, None],
        truncated: false,
        steps: t.steps,
        yos: t.yos,
    })
}
