//! The dive level: one surfacing-to-surfacing cycle.
//!
//! A cycle runs the SeaExplorer phase machine 110 → 100 → 118 → 117 (repeated `sr` times
//! between the turn-around depths) → 115 → 116, moving two tracks with forward Euler in a local
//! north/east/down frame: the dead-reckoned track (what the glider believes: its own speed
//! through water along its heading) and the real track (plus the current). It integrates the
//! energy of every consumer at every step. The loop only asks the vehicle for flight, power and
//! turning, and the environment for current and seabed, so neither is known here in detail.

use crate::env::{Current, Environment};
use crate::geo::{GeoPoint, LocalFrame, PositionUpdate, heading_difference_deg, wrap_bearing_deg};
use crate::vehicle::{
    Activity, BuoyancyTerms, FlightSolution, GlideDirection, GlideLaw, NavigationPower, Phase,
    TransitionDurations, Vehicle, VerticalTarget,
};
use serde::{Deserialize, Serialize};

/// How time is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TimeStep {
    /// A fixed step (the glider's own sampling is 20 s), shortened to land on phase boundaries
    /// and on the end of a turn.
    Fixed { step_s: f64 },
    /// Steps that land on the current field's depth levels, on phase boundaries and on the end
    /// of a turn, never longer than `max_step_s`.
    Adaptive { max_step_s: f64 },
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::Adaptive { max_step_s: 300.0 }
    }
}

impl TimeStep {
    pub fn validate(&self) -> Result<(), String> {
        let (name, v) = match *self {
            TimeStep::Fixed { step_s } => ("step_s", step_s),
            TimeStep::Adaptive { max_step_s } => ("max_step_s", max_step_s),
        };
        if v.is_finite() && (0.1..=3600.0).contains(&v) {
            Ok(())
        } else {
            Err(format!("'{name}' must be between 0.1 and 3600 s, got {v}"))
        }
    }
}

/// Everything one cycle of a flight profile needs, solved once per segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CyclePlan {
    /// The steady glides at the surface in water of the reference density.
    pub descent: FlightSolution,
    pub ascent: FlightSolution,
    /// What the profile holds: a vertical speed (the glides keep it at every depth) or a
    /// ballast (the glides follow the net buoyancy as the water grows denser).
    pub descent_target: VerticalTarget,
    pub ascent_target: VerticalTarget,
    /// The glider's buoyancy beyond its ballast, and how its glides follow net buoyancy.
    pub buoyancy: BuoyancyTerms,
    pub descent_law: GlideLaw,
    pub ascent_law: GlideLaw,
    /// How the glider sinks through its first inflection (steeper than its glide).
    pub first_inflection_law: GlideLaw,
    pub transitions: TransitionDurations,
    /// Top turn-around depth between yos of a multi-yo dive, m.
    pub z_top_m: f64,
    /// Bottom turn-around depth, m.
    pub z_bottom_m: f64,
    /// Depth at which the ascent hands over to surfacing (115), m.
    pub z_surface_m: f64,
    /// Yos per surfacing (sr).
    pub yos_per_surfacing: u32,
    pub surface_time_s: f64,
    /// Distance above the seabed at which the altimeter makes the glider turn, m.
    pub altimeter_safety_m: f64,
}

/// Payload power by navigation phase and depth, and which navigation devices the payload
/// profile turns on.
///
/// The sensors' watts per phase come in depth bands (sensors that acquire in depth zones draw
/// different powers at different depths): sorted by depth, each band from the previous band's
/// limit (exclusive; the surface for the first) down to its own (inclusive), the last one
/// unbounded. Built once when a plan is resolved; a payload without depth zones has one band,
/// which [`PayloadPower::sensors_w_at`] reads without a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PayloadPower {
    /// Never empty; the last band's limit is `f64::INFINITY`.
    bands: Vec<PayloadBand>,
    pub altimeter_on: bool,
    pub radio_on: bool,
}

/// The sensors' power in one depth band of a [`PayloadPower`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PayloadBand {
    /// Deepest depth of the band, m (inclusive); `f64::INFINITY` (serialised as `null`) for the
    /// last band.
    #[serde(serialize_with = "finite_or_null")]
    pub until_depth_m: f64,
    /// W, indexed like [`Phase::ALL`].
    pub sensors_w: [f64; 6],
}

fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_some(v)
    } else {
        s.serialize_none()
    }
}

impl PayloadPower {
    /// The same watts at every depth: one band.
    pub fn uniform(sensors_w: [f64; 6], altimeter_on: bool, radio_on: bool) -> Self {
        Self {
            bands: vec![PayloadBand {
                until_depth_m: f64::INFINITY,
                sensors_w,
            }],
            altimeter_on,
            radio_on,
        }
    }

    /// Watts by depth band, `(until_depth_m, W per phase)`, in any order: sorted, neighbours of
    /// the same watts merged. The deepest limit must be `f64::INFINITY` (the band beyond every
    /// zone), every limit a depth (not NaN), no limit given twice.
    pub fn banded(
        bands: impl IntoIterator<Item = (f64, [f64; 6])>,
        altimeter_on: bool,
        radio_on: bool,
    ) -> Result<Self, String> {
        let mut given: Vec<PayloadBand> = bands
            .into_iter()
            .map(|(until_depth_m, sensors_w)| PayloadBand {
                until_depth_m,
                sensors_w,
            })
            .collect();
        if let Some(b) = given.iter().find(|b| b.until_depth_m.is_nan()) {
            return Err(format!("a band's depth limit is not a number: {b:?}"));
        }
        given.sort_by(|a, b| a.until_depth_m.total_cmp(&b.until_depth_m));
        if let Some(w) = given
            .windows(2)
            .find(|w| w[0].until_depth_m == w[1].until_depth_m)
        {
            return Err(format!(
                "the depth limit {} m is given to two bands",
                w[0].until_depth_m
            ));
        }
        match given.last() {
            Some(last) if last.until_depth_m == f64::INFINITY => {}
            _ => return Err("the deepest band must be unbounded (f64::INFINITY)".into()),
        }
        // A band drawing what the next one draws adds nothing: it is absorbed by the next.
        let mut bands: Vec<PayloadBand> = Vec::with_capacity(given.len());
        for band in given.into_iter().rev() {
            match bands.last() {
                Some(deeper) if deeper.sensors_w == band.sensors_w => {}
                _ => bands.push(band),
            }
        }
        bands.reverse();
        Ok(Self {
            bands,
            altimeter_on,
            radio_on,
        })
    }

    /// The depth bands, shallowest first, the last unbounded.
    pub fn bands(&self) -> &[PayloadBand] {
        &self.bands
    }

    /// The sensors' power in a phase at a depth, W.
    pub fn sensors_w_at(&self, phase: Phase, depth_m: f64) -> f64 {
        let k = phase_index(phase);
        match self.bands.as_slice() {
            [only] => only.sensors_w[k],
            bands => bands
                .iter()
                .find(|b| depth_m <= b.until_depth_m)
                .or(bands.last())
                .map_or(0.0, |b| b.sensors_w[k]),
        }
    }

    /// The most the sensors draw in a phase at any depth, W (with one band, its power).
    pub fn sensors_w(&self, phase: Phase) -> f64 {
        let k = phase_index(phase);
        self.bands
            .iter()
            .map(|b| b.sensors_w[k])
            .fold(0.0, f64::max)
    }

    /// Every sensor power multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        let mut scaled = self.clone();
        for band in &mut scaled.bands {
            for w in &mut band.sensors_w {
                *w *= factor;
            }
        }
        scaled
    }
}

fn phase_index(phase: Phase) -> usize {
    Phase::ALL.iter().position(|&p| p == phase).unwrap_or(0)
}

/// Energy used so far, by consumer, J.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyUsed {
    /// Used before this simulation started: a partly charged pack, or what a resumed mission
    /// had already used.
    #[serde(default)]
    pub prior_j: f64,
    pub hotel_j: f64,
    pub buoyancy_j: f64,
    pub moving_mass_j: f64,
    pub roll_j: f64,
    pub altimeter_j: f64,
    pub communication_j: f64,
    pub payload_j: f64,
}

impl EnergyUsed {
    /// Everything the vehicle's own systems used.
    pub fn navigation_j(&self) -> f64 {
        self.hotel_j
            + self.buoyancy_j
            + self.moving_mass_j
            + self.roll_j
            + self.altimeter_j
            + self.communication_j
    }

    pub fn total_j(&self) -> f64 {
        self.prior_j + self.navigation_j() + self.payload_j
    }

    fn add(&mut self, nav: &NavigationPower, payload_w: f64, dt_s: f64) {
        self.hotel_j += nav.hotel_w * dt_s;
        self.buoyancy_j += nav.buoyancy_w * dt_s;
        self.moving_mass_j += nav.moving_mass_w * dt_s;
        self.roll_j += nav.roll_w * dt_s;
        self.altimeter_j += nav.altimeter_w * dt_s;
        self.communication_j += nav.communication_w * dt_s;
        self.payload_j += payload_w * dt_s;
    }
}

/// The glider's physical state between steps: plain data, saved and resumed by the mission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GliderState {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    /// Where the glider really is.
    pub position: GeoPoint,
    /// Heading, degrees clockwise from true north.
    pub heading_deg: f64,
    pub energy: EnergyUsed,
    pub distance_through_water_m: f64,
    pub distance_over_ground_m: f64,
}

/// One integration step, as logged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    /// End of the step, seconds since the Unix epoch.
    pub time_s: f64,
    pub dive: u32,
    pub phase: Phase,
    pub position: GeoPoint,
    pub dead_reckoned: GeoPoint,
    pub depth_m: f64,
    pub desired_heading_deg: f64,
    pub heading_deg: f64,
    pub current: Current,
    pub energy: EnergyUsed,
}

/// Where steps go: a log, or nowhere when only the results matter (planners, benchmarks).
pub trait StepSink {
    fn record(&mut self, step: &StepRecord);
}

/// Discards steps.
pub struct NoSteps;

impl StepSink for NoSteps {
    fn record(&mut self, _step: &StepRecord) {}
}

impl StepSink for Vec<StepRecord> {
    fn record(&mut self, step: &StepRecord) {
        self.push(*step);
    }
}

/// Times each phase of the first dive it sees, and how deep the dive goes: the shape of a
/// dive without keeping its steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiveTimer {
    /// Seconds spent in each phase, indexed like [`Phase::ALL`].
    pub phase_s: [f64; 6],
    /// Depth covered in the steady descent and ascent, m.
    pub descent_m: f64,
    pub ascent_m: f64,
    pub max_depth_m: f64,
    /// Time and depth of the last step seen, and its dive.
    #[serde(skip)]
    last: (f64, f64, Option<u32>),
}

impl DiveTimer {
    /// A timer for the dive that starts (at the surface) at `start_s`.
    pub fn starting_at(start_s: f64) -> Self {
        Self {
            phase_s: [0.0; 6],
            descent_m: 0.0,
            ascent_m: 0.0,
            max_depth_m: 0.0,
            last: (start_s, 0.0, None),
        }
    }

    pub fn phase_s(&self, phase: Phase) -> f64 {
        self.phase_s[phase_index(phase)]
    }

    /// Mean vertical speed of the steady descent, m/s.
    pub fn descent_mps(&self) -> Option<f64> {
        let t = self.phase_s(Phase::Descent);
        (t > 0.0).then(|| self.descent_m / t)
    }

    /// Mean vertical speed of the steady ascent, m/s.
    pub fn ascent_mps(&self) -> Option<f64> {
        let t = self.phase_s(Phase::Ascent);
        (t > 0.0).then(|| self.ascent_m / t)
    }

    /// From the first inflection to the surface (116 excluded), s.
    pub fn underwater_s(&self) -> f64 {
        self.phase_s.iter().sum::<f64>() - self.phase_s(Phase::Surface)
    }
}

impl StepSink for DiveTimer {
    fn record(&mut self, step: &StepRecord) {
        let (t0, z0, dive) = self.last;
        if dive.is_some_and(|d| d != step.dive) {
            return;
        }
        self.phase_s[phase_index(step.phase)] += step.time_s - t0;
        match step.phase {
            Phase::Descent => self.descent_m += (step.depth_m - z0).max(0.0),
            Phase::Ascent => self.ascent_m += (z0 - step.depth_m).max(0.0),
            _ => {}
        }
        self.max_depth_m = self.max_depth_m.max(step.depth_m);
        self.last = (step.time_s, step.depth_m, Some(step.dive));
    }
}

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

#[derive(Debug, Clone, Copy, PartialEq)]
enum LegKind {
    /// Lasts a time (110, 118, 115, 116), moving oil during the first `pump_s`.
    Timed { duration_s: f64, pump_s: f64 },
    /// Glides until a depth (100 to the bottom turn-around, 117 up to z_top or z_surface).
    ToDepth { depth_m: f64 },
}

/// How a leg's speeds are found at each step.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LegMotion {
    /// The leg's own speeds throughout (a vertical-speed profile, or the surface).
    Fixed,
    /// A steady glide at a ballast: the speeds follow the net buoyancy at each depth.
    AtBallast { ballast_cc: f64, law: GlideLaw },
    /// An inflection: the ballast moves from one setting to another while the oil is pumped
    /// (with the trim of the direction it leaves to that of the one it turns to); the glider
    /// sinks while it is heavy and rises while it is light, at the speed of the glide that net
    /// buoyancy gives, and makes no headway while its pitch changes. Net buoyancies at the
    /// surface (ballast plus trim), cc.
    Ramp(BallastRamp),
    /// 115: from the surfacing depth to the surface over the phase, gliding while it pumps.
    Rise,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Leg {
    phase: Phase,
    kind: LegKind,
    /// Horizontal speed through water, m/s.
    horizontal_mps: f64,
    /// Vertical speed, m/s, positive down.
    vertical_mps: f64,
    pumping: bool,
    motion: LegMotion,
}

/// An inflection's ballast ramp: net buoyancies at the surface (ballast plus trim) from and
/// to, cc, over the pumping time, s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BallastRamp {
    from_cc: f64,
    to_cc: f64,
    pump_s: f64,
    /// The first inflection at the surface (sinks along `first_inflection_law`).
    first: bool,
}

impl BallastRamp {
    /// The net buoyancy at the surface `t` s into the inflection, cc.
    fn net_at(&self, t: f64) -> f64 {
        if self.pump_s > 0.0 {
            self.from_cc + (self.to_cc - self.from_cc) * (t / self.pump_s).clamp(0.0, 1.0)
        } else {
            self.to_cc
        }
    }
}

/// Steps in depth of a glide at a ballast, m: its speed changes with the water's density (by
/// half over the first 200 m of a stratified ocean), so the step starts at 20 m and grows or
/// shrinks within these bounds as the speed changes more or less than it should over a step.
const BUOYANT_STEP_DEPTH_M: (f64, f64, f64) = (5.0, 20.0, 400.0);
/// The change of a glide's speed from a step's start to its middle that the midpoint rule
/// follows well: below the first the step doubles, above the second it halves.
const BUOYANT_STEP_CHANGE: (f64, f64) = (0.0025, 0.01);

/// Net buoyancy never taken closer to neutral than this in a glide that must go on, cc: a
/// glider trimmed nearly neutral still creeps rather than stopping the simulation.
const MIN_GLIDE_NET_CC: f64 = 5.0;

impl CyclePlan {
    /// The steady speeds of a glide at a ballast, at a depth and density: (horizontal,
    /// vertical signed positive down), m/s.
    fn glide_at_ballast(
        &self,
        descending: bool,
        ballast_cc: f64,
        law: &GlideLaw,
        depth_m: f64,
        density: f64,
    ) -> (f64, f64) {
        let direction = if descending {
            GlideDirection::Descent
        } else {
            GlideDirection::Ascent
        };
        let net = ballast_cc + self.buoyancy.offset_cc(direction, depth_m, density);
        let magnitude = if descending { -net } else { net }.max(MIN_GLIDE_NET_CC);
        let (u, w) = law.speeds_mps(magnitude);
        (u, if descending { w } else { -w })
    }

    /// The vertical speed (positive down) of an inflection at a net buoyancy at the surface
    /// (ballast plus trim): sinking while the net buoyancy is negative, rising while positive.
    fn inflection_vertical_mps(
        &self,
        surface_net_cc: f64,
        depth_m: f64,
        density: f64,
        first: bool,
    ) -> f64 {
        let net = surface_net_cc + self.buoyancy.depth_offset_cc(depth_m, density);
        let sink = if first {
            &self.first_inflection_law
        } else {
            &self.descent_law
        };
        if net < 0.0 {
            sink.speeds_mps(-net).1
        } else {
            -self.ascent_law.speeds_mps(net).1
        }
    }

    /// The mean vertical speed (positive down) over `[t0, t1]` s into an inflection whose
    /// net buoyancy at the surface (ballast plus trim) moves linearly from `from_cc` to
    /// `to_cc` in `pump_s`, then holds: the integral
    /// of `w = k √|net|` along the ramp, exactly (the water's density and the depth offset are
    /// held over the step). At the surface a buoyant glider floats instead of rising.
    fn inflection_mean_vertical_mps(
        &self,
        ramp: &BallastRamp,
        (t0, t1): (f64, f64),
        depth_m: f64,
        density: f64,
    ) -> f64 {
        let dt = t1 - t0;
        if dt <= 0.0 {
            return 0.0;
        }
        let offset = self.buoyancy.depth_offset_cc(depth_m, density);
        let floating = depth_m <= 0.0;
        let sink = if ramp.first {
            &self.first_inflection_law
        } else {
            &self.descent_law
        };
        let k_down = (sink.speed2_per_cc).sqrt() * sink.sin_glide;
        let k_up = (self.ascent_law.speed2_per_cc).sqrt() * self.ascent_law.sin_glide;
        // w(net) and its antiderivative in net.
        let w = |net: f64| {
            if net < 0.0 {
                k_down * (-net).sqrt()
            } else if floating {
                0.0
            } else {
                -k_up * net.sqrt()
            }
        };
        let g = |net: f64| {
            if net < 0.0 {
                -2.0 / 3.0 * k_down * (-net).powf(1.5)
            } else if floating {
                0.0
            } else {
                -2.0 / 3.0 * k_up * net.powf(1.5)
            }
        };
        let pump_s = ramp.pump_s.max(0.0);
        let rate = if pump_s > 0.0 {
            (ramp.to_cc - ramp.from_cc) / pump_s
        } else {
            0.0
        };
        // The pumping part of the step, then the part after it at the final ballast.
        let (p0, p1) = (t0.min(pump_s), t1.min(pump_s));
        let mut dz = 0.0;
        if p1 > p0 {
            let (n0, n1) = (ramp.net_at(p0) + offset, ramp.net_at(p1) + offset);
            dz += if rate.abs() > 1e-12 {
                (g(n1) - g(n0)) / rate
            } else {
                w(n0) * (p1 - p0)
            };
        }
        let held = t1 - t0.max(p1);
        if held > 0.0 {
            dz += w(ramp.to_cc + offset) * held;
        }
        dz / dt
    }

    /// This profile with another surface ballast: the first inflection and 115 move the oil
    /// from or to it, so their pumping lasts in proportion to the swing.
    pub fn with_surface_ballast(&self, surface_ballast_cc: f64) -> CyclePlan {
        let t = &self.transitions;
        let scale = |pump_s: f64, old_swing: f64, new_swing: f64| {
            if old_swing > 0.0 {
                pump_s * new_swing.max(0.0) / old_swing
            } else {
                pump_s
            }
        };
        let old = t.surface_ballast_cc;
        let down = scale(
            t.inflect_down_at_surface_pump_s,
            old - self.descent.ballast_cc,
            surface_ballast_cc - self.descent.ballast_cc,
        );
        let up = scale(
            t.surfacing_pump_s,
            old - self.ascent.ballast_cc,
            surface_ballast_cc - self.ascent.ballast_cc,
        );
        let transitions = TransitionDurations {
            inflect_down_at_surface_s: t.inflect_down_at_surface_s
                - t.inflect_down_at_surface_pump_s
                + down,
            inflect_down_at_surface_pump_s: down,
            surfacing_s: t.surfacing_s - t.surfacing_pump_s + up,
            surfacing_pump_s: up,
            surface_ballast_cc,
            ..*t
        };
        CyclePlan {
            transitions,
            ..*self
        }
    }

    /// This profile flown by a glider with other buoyancy terms (a trim learned at sea): the
    /// glides at a ballast change speed, the glides at a vertical speed need another ballast.
    pub fn with_buoyancy(&self, vehicle: &dyn Vehicle, terms: BuoyancyTerms) -> CyclePlan {
        let surface = |s: &FlightSolution, target: VerticalTarget, law: &GlideLaw| {
            let mut s = *s;
            match target {
                VerticalTarget::Ballast { cc } => {
                    let sign = -s.direction.depth_sign();
                    let net = ((cc + terms.trim_for(s.direction)) * sign).max(MIN_GLIDE_NET_CC);
                    let (u, w) = law.speeds_mps(net);
                    s.horizontal_speed_mps = u;
                    s.vertical_speed_mps = w;
                    s.speed_mps = u.hypot(w);
                }
                VerticalTarget::VerticalSpeed { .. } => {
                    s.ballast_cc +=
                        self.buoyancy.trim_for(s.direction) - terms.trim_for(s.direction);
                }
            }
            s
        };
        let descent = surface(&self.descent, self.descent_target, &self.descent_law);
        let ascent = surface(&self.ascent, self.ascent_target, &self.ascent_law);
        CyclePlan {
            descent,
            ascent,
            buoyancy: terms,
            transitions: vehicle.transitions(&descent, &ascent),
            ..*self
        }
    }
}

fn legs(plan: &CyclePlan) -> Vec<Leg> {
    let t = &plan.transitions;
    let (down, up) = (&plan.descent, &plan.ascent);
    let sr = plan.yos_per_surfacing.max(1);
    let mut legs = Vec::with_capacity(4 * sr as usize + 2);
    // Net buoyancies at the surface: the ballast with the trim of the glide it belongs to (the
    // surface setting belongs to the ascent it ends).
    let trim_down = plan.buoyancy.trim_for(GlideDirection::Descent);
    let trim_up = plan.buoyancy.trim_for(GlideDirection::Ascent);
    let glide = |target: VerticalTarget, law: GlideLaw| match target {
        VerticalTarget::Ballast { cc } => LegMotion::AtBallast {
            ballast_cc: cc,
            law,
        },
        VerticalTarget::VerticalSpeed { .. } => LegMotion::Fixed,
    };
    for yo in 0..sr {
        let (duration_s, pump_s, from_cc) = if yo == 0 {
            (
                t.inflect_down_at_surface_s,
                t.inflect_down_at_surface_pump_s,
                t.surface_ballast_cc,
            )
        } else {
            (
                t.inflect_down_at_top_s,
                t.inflect_down_at_top_pump_s,
                up.ballast_cc,
            )
        };
        legs.push(Leg {
            phase: Phase::InflectDown,
            kind: LegKind::Timed { duration_s, pump_s },
            horizontal_mps: 0.0,
            vertical_mps: 0.0,
            pumping: true,
            motion: LegMotion::Ramp(BallastRamp {
                from_cc: from_cc + trim_up,
                to_cc: down.ballast_cc + trim_down,
                pump_s,
                first: yo == 0,
            }),
        });
        legs.push(Leg {
            phase: Phase::Descent,
            kind: LegKind::ToDepth {
                depth_m: plan.z_bottom_m,
            },
            horizontal_mps: down.horizontal_speed_mps,
            vertical_mps: down.vertical_speed_mps,
            pumping: false,
            motion: glide(plan.descent_target, plan.descent_law),
        });
        legs.push(Leg {
            phase: Phase::InflectUp,
            kind: LegKind::Timed {
                duration_s: t.inflect_up_s,
                pump_s: t.inflect_up_pump_s,
            },
            horizontal_mps: 0.0,
            vertical_mps: 0.0,
            pumping: true,
            motion: LegMotion::Ramp(BallastRamp {
                from_cc: down.ballast_cc + trim_down,
                to_cc: up.ballast_cc + trim_up,
                pump_s: t.inflect_up_pump_s,
                first: false,
            }),
        });
        let top = if yo + 1 == sr {
            plan.z_surface_m
        } else {
            plan.z_top_m
        };
        legs.push(Leg {
            phase: Phase::Ascent,
            kind: LegKind::ToDepth { depth_m: top },
            horizontal_mps: up.horizontal_speed_mps,
            vertical_mps: -up.vertical_speed_mps,
            pumping: false,
            motion: glide(plan.ascent_target, plan.ascent_law),
        });
    }
    legs.push(Leg {
        phase: Phase::Surfacing,
        kind: LegKind::Timed {
            duration_s: t.surfacing_s.max(t.surfacing_pump_s),
            pump_s: t.surfacing_pump_s,
        },
        horizontal_mps: up.horizontal_speed_mps,
        vertical_mps: -up.vertical_speed_mps,
        pumping: true,
        motion: LegMotion::Rise,
    });
    legs.push(Leg {
        phase: Phase::Surface,
        kind: LegKind::Timed {
            duration_s: plan.surface_time_s,
            pump_s: 0.0,
        },
        horizontal_mps: 0.0,
        vertical_mps: 0.0,
        pumping: false,
        motion: LegMotion::Fixed,
    });
    legs
}

/// Steps shorter than this end the leg: guards against endless loops on rounding.
const MIN_STEP_S: f64 = 1e-6;

/// The next depth level strictly beyond `depth_m` in the direction of motion.
fn next_level_m(levels: &[f64], depth_m: f64, descending: bool) -> Option<f64> {
    const EPS: f64 = 1e-6;
    if descending {
        let i = levels.partition_point(|&z| z <= depth_m + EPS);
        levels.get(i).copied()
    } else {
        let i = levels.partition_point(|&z| z < depth_m - EPS);
        i.checked_sub(1).map(|i| levels[i])
    }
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
    let mut target_reached_s = None;
    let mut threshold_crossed_s = [None; 2];
    let target_frame = command.target.map(|(p, r)| (LocalFrame::new(p), r));
    let mut closest_approach_m =
        target_frame.map_or(f64::INFINITY, |(f, _)| f.distance_m(state.position));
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
    // Where the glider is in the target's frame, carried from step to step.
    let mut target_ned = target_frame.map_or((0.0, 0.0), |(f, _)| f.to_ned(state.position));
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
        let mut glide_step_m = BUOYANT_STEP_DEPTH_M.1;
        // 115 rises from wherever the ascent handed over to the surface over the phase.
        let rise_mps = match leg.kind {
            LegKind::Timed { duration_s, .. } if duration_s > 0.0 => depth_m / duration_s,
            _ => 0.0,
        };
        let descending = leg.phase == Phase::Descent;
        let motion = |depth: f64, in_leg_s: f64, time_s: f64, position: GeoPoint| -> (f64, f64) {
            match leg.motion {
                LegMotion::Fixed => (leg.horizontal_mps, leg.vertical_mps),
                LegMotion::AtBallast { ballast_cc, law } => {
                    let rho = env.density.density_kg_m3(time_s, depth, position);
                    let model = plan.glide_at_ballast(descending, ballast_cc, &law, depth, rho);
                    let direction = if descending {
                        GlideDirection::Descent
                    } else {
                        GlideDirection::Ascent
                    };
                    match vehicle.logged_glide(direction, depth) {
                        // As the glider flew it here, scaled by the model from the ballast it
                        // flew at to this one.
                        Some(g) => {
                            let at_logged =
                                plan.glide_at_ballast(descending, g.ballast_cc, &law, depth, rho);
                            let ratio =
                                |a: f64, b: f64| if b.abs() > 0.0 { (a / b).abs() } else { 1.0 };
                            (
                                g.horizontal_mps * ratio(model.0, at_logged.0),
                                g.vertical_mps * ratio(model.1, at_logged.1) * model.1.signum(),
                            )
                        }
                        None => model,
                    }
                }
                LegMotion::Ramp(ramp) => {
                    let rho = env.density.density_kg_m3(time_s, depth, position);
                    let w =
                        plan.inflection_vertical_mps(ramp.net_at(in_leg_s), depth, rho, ramp.first);
                    // Floating at the surface, it cannot rise further.
                    (0.0, if depth <= 0.0 { w.max(0.0) } else { w })
                }
                LegMotion::Rise => {
                    let pumping = match leg.kind {
                        LegKind::Timed { pump_s, .. } => in_leg_s < pump_s - MIN_STEP_S,
                        LegKind::ToDepth { .. } => false,
                    };
                    let u = if pumping { leg.horizontal_mps } else { 0.0 };
                    (u, if depth > 0.0 { -rise_mps } else { 0.0 })
                }
            }
        };
        // The bottom turn-around: the shallower of z_bottom and the seabed less the altimeter's
        // safety distance. Evaluated where the descent is, since the glider moves meanwhile.
        loop {
            let mut seabed_ahead = false;
            let target_depth_m = match leg.kind {
                LegKind::ToDepth { depth_m: z } if leg.phase == Phase::Descent => {
                    match seabed_at(state.position) {
                        Some(seabed) if payload.altimeter_on => {
                            let turn = seabed - plan.altimeter_safety_m;
                            if turn < z {
                                turned_on_seabed = true;
                                if turn < plan.z_surface_m {
                                    // Too shallow to dive safely here.
                                    grounded = true;
                                }
                            }
                            z.min(turn)
                        }
                        Some(seabed) if seabed < z => {
                            // No altimeter: the glider cannot see the seabed and meets it.
                            seabed_ahead = true;
                            seabed.max(0.0)
                        }
                        _ => z,
                    }
                }
                LegKind::ToDepth { depth_m: z } => z,
                _ => depth_m,
            };
            if grounded || bottom_reached {
                break;
            }
            if state.time_s >= command.deadline_s || threshold_crossed_s[1].is_some() {
                truncated = true;
                break 'legs;
            }
            // The leg's speeds where the glider is now: (horizontal, vertical positive down).
            let (u_now, w_now) = motion(depth_m, time_in_leg_s, state.time_s, state.position);
            // Time left in this leg before its boundary.
            let remaining_s = match leg.kind {
                LegKind::Timed { duration_s, pump_s } => {
                    let left_s = duration_s - time_in_leg_s;
                    let pump_left_s = pump_s - time_in_leg_s;
                    // Land on the end of pumping, then run on to the end of the phase.
                    if pump_left_s > MIN_STEP_S {
                        left_s.min(pump_left_s)
                    } else {
                        left_s
                    }
                }
                LegKind::ToDepth { .. } => {
                    let dz = target_depth_m - depth_m;
                    if dz * w_now <= 0.0 || w_now == 0.0 {
                        0.0
                    } else {
                        dz / w_now
                    }
                }
            };
            if remaining_s <= MIN_STEP_S {
                break;
            }
            let heading_error = heading_difference_deg(state.heading_deg, desired);
            let moving = u_now > 0.0;
            let turn_rate_deg_s = u_now * turn_rate_deg_per_m;
            let turning = moving && heading_error.abs() > 1e-9;
            let gliding = matches!(leg.kind, LegKind::ToDepth { .. });
            // The step, and the depth it was cut to land on (a level, or the glide's end).
            let cap_s = match step {
                TimeStep::Fixed { step_s } => step_s,
                TimeStep::Adaptive { max_step_s } => max_step_s,
            };
            let (mut dt, mut bound) = if remaining_s <= cap_s {
                (remaining_s, gliding.then_some(target_depth_m))
            } else {
                (cap_s, None)
            };
            if let (TimeStep::Adaptive { .. }, true) = (step, gliding && w_now != 0.0) {
                if let Some(level) = next_level_m(levels, depth_m, w_now > 0.0) {
                    let to_level = (level - depth_m) / w_now;
                    if to_level > MIN_STEP_S && to_level < dt {
                        dt = to_level;
                        bound = Some(level);
                    }
                }
            }
            // A glide whose speed follows the water's density takes steps short enough in depth
            // for the midpoint rule to follow it (the density changes fastest near the surface).
            if let (LegMotion::AtBallast { .. }, true) = (leg.motion, w_now != 0.0) {
                let dz_s = glide_step_m / w_now.abs();
                if dz_s < dt {
                    dt = dz_s;
                    bound = None;
                }
            }
            // Both modes end a step where a turn ends: a step half turning and half straight
            // would move along neither heading.
            if turning && turn_rate_deg_s > 0.0 {
                let turn_s = (heading_error.abs() / turn_rate_deg_s).max(MIN_STEP_S);
                if turn_s < dt {
                    dt = turn_s;
                    bound = None;
                }
            }
            dt = dt.max(MIN_STEP_S);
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
                    let (u, w) = motion(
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
                    let change = ((w - w_now) / w_now).abs();
                    if change < BUOYANT_STEP_CHANGE.0 {
                        glide_step_m = (2.0 * glide_step_m).min(BUOYANT_STEP_DEPTH_M.2);
                    } else if change > BUOYANT_STEP_CHANGE.1 {
                        glide_step_m = (0.5 * glide_step_m).max(BUOYANT_STEP_DEPTH_M.0);
                    }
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
            let used_after_j = state.energy.total_j();
            for (crossed, &level_j) in threshold_crossed_s
                .iter_mut()
                .zip(&command.energy_thresholds_j)
            {
                if crossed.is_none() && used_before_j < level_j && used_after_j >= level_j {
                    let fraction = (level_j - used_before_j) / (used_after_j - used_before_j);
                    *crossed = Some(state.time_s + fraction * dt);
                }
            }
            state.time_s += dt;
            time_in_leg_s += dt;
            steps += 1;

            if let Some((frame, radius_m)) = target_frame {
                // The closest point of the step's straight track to the waypoint, not just its
                // end: a small validation distance can be crossed within one step.
                let (an, ae) = target_ned;
                let (bn, be) = frame.to_ned(state.position);
                target_ned = (bn, be);
                let (sn, se) = (bn - an, be - ae);
                let len2 = sn * sn + se * se;
                let f = if len2 > 0.0 {
                    (-(an * sn + ae * se) / len2).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let d = (an + f * sn).hypot(ae + f * se);
                closest_approach_m = closest_approach_m.min(d);
                if target_reached_s.is_none() && d <= radius_m {
                    target_reached_s = Some(state.time_s - (1.0 - f) * dt);
                }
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
        target_reached_s,
        closest_approach_m,
        max_depth_m,
        turned_on_seabed,
        grounded,
        threshold_crossed_s,
        truncated,
        steps,
        yos,
    }
}
