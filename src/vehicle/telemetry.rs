//! What a glider measured about one dive, in a form no vehicle's file format shows through.
//!
//! A vehicle's log reader (for the SeaExplorer, `seaexplorer::telemetry`) turns its files into
//! [`FlightSample`]s; [`MeasuredDive::from_samples`] summarises a dive the way the internal
//! model uses it:
//! - the timing of each phase (how long 110, 118, 115 really last, and how much depth the
//!   glider gains or loses in them);
//! - steady-glide windows (pitch, ballast, depth rate, depth, density) from which the model
//!   learns the glider's trim for this mission;
//! - the displacement through water, dead-reckoned from the logged headings with the speed the
//!   flight model gives for the logged pitch and depth rate, against which the GPS fix after
//!   the dive measures the current.

use super::{GlideDirection, Phase, Vehicle};
use crate::geo::GeoPoint;
use crate::stats::median;
use serde::{Deserialize, Serialize};

/// One logged sample of a dive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightSample {
    pub time_s: f64,
    /// `None` for states that are not a flight phase (set-up, aborts).
    pub phase: Option<Phase>,
    pub depth_m: f64,
    /// Signed, degrees, negative nose down.
    pub pitch_deg: Option<f64>,
    /// Degrees from true north.
    pub heading_deg: Option<f64>,
    /// Ballast (oil volume) position, cc.
    pub ballast_cc: Option<f64>,
    /// Ballast command, cc.
    pub ballast_command_cc: Option<f64>,
    pub roll_deg: Option<f64>,
}

/// One in-situ density from a payload's CTD.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DensitySample {
    pub time_s: f64,
    pub depth_m: f64,
    pub density_kg_m3: f64,
}

/// How long a phase lasted in one dive, and what it did to the depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseTiming {
    pub phase: Phase,
    pub start_s: f64,
    /// From the first sample in the phase to the first sample after it, s.
    pub duration_s: f64,
    pub start_depth_m: f64,
    /// Depth at the first sample after the phase less the depth at its start, m.
    pub depth_change_m: f64,
}

/// A stretch of steady glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GlideWindow {
    pub direction: GlideDirection,
    pub mid_time_s: f64,
    /// Median pitch magnitude, degrees.
    pub pitch_deg: f64,
    /// Median ballast position, cc.
    pub ballast_cc: f64,
    /// Depth rate from a straight-line fit of depth against time, m/s (magnitude).
    pub vertical_speed_mps: f64,
    /// Median depth, m.
    pub depth_m: f64,
    /// In-situ density, kg/m³, when a CTD sampled.
    pub density_kg_m3: Option<f64>,
    pub duration_s: f64,
    /// The net buoyancy the flight model needs for this pitch and depth rate, cc (signed,
    /// negative sinks), when the windows were cut with a vehicle.
    #[serde(default)]
    pub net_buoyancy_cc: Option<f64>,
    /// Median ballast command, cc, when the log has one.
    #[serde(default)]
    pub commanded_ballast_cc: Option<f64>,
}

/// How steady glides are cut out of a dive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowOptions {
    /// Skipped at both ends of a phase, while the glider settles after an inflection, s.
    pub edge_s: f64,
    /// Length of each window, s.
    pub window_s: f64,
    pub min_samples: usize,
    /// Shallower samples are skipped (surface effects, waves), m.
    pub min_depth_m: f64,
    /// Samples this close above the deepest point of the dive are skipped, m.
    pub bottom_margin_m: f64,
    /// Samples rolled more than this (turning) are skipped, degrees.
    pub max_roll_deg: f64,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            edge_s: 60.0,
            window_s: 180.0,
            min_samples: 5,
            min_depth_m: 15.0,
            bottom_margin_m: 10.0,
            max_roll_deg: 15.0,
        }
    }
}

/// Width of the depth bins glides are summed in, m.
pub const GLIDE_BIN_M: f64 = 10.0;

/// What a dive's steady glides did in one depth bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GlideBin {
    pub direction: GlideDirection,
    /// Bin index: depths from `bin · GLIDE_BIN_M` to the next bin.
    pub bin: u32,
    pub duration_s: f64,
    /// Depth covered, m (magnitude).
    pub depth_m: f64,
    /// Distance through water, m (the flight model's speed for the logged pitch and rate).
    pub horizontal_m: f64,
    /// The ballast commanded (or held, without a command in the log), cc.
    pub ballast_cc: f64,
}

/// A dive as the model uses it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredDive {
    /// The dive number (dives completed once it is over).
    pub dive: u32,
    /// First sample of the dive (its first inflection).
    pub start_s: f64,
    /// Last sample of the dive before the glider reaches the surface.
    pub end_s: f64,
    pub max_depth_m: f64,
    pub phases: Vec<PhaseTiming>,
    pub glides: Vec<GlideWindow>,
    /// Displacement through water over the dive, `[north, east]` m: the logged headings with
    /// the flight model's speed for the logged pitch and depth rate.
    pub through_water_m: Option<[f64; 2]>,
    /// Share of the steady-glide time the dead reckoning had heading and pitch for.
    pub dead_reckoning_coverage: f64,
    /// The steady glides by direction and depth bin.
    #[serde(default)]
    pub glide_bins: Vec<GlideBin>,
    /// Where the glider's own dead reckoning put it at the end of the dive, if it logs one.
    pub glider_dead_reckoned_end: Option<GeoPoint>,
    /// Battery voltage in quiet phases (steady glide), median, V.
    pub voltage_v: Option<f64>,
}

impl MeasuredDive {
    /// Summarises the samples of one dive (time order). `densities` are `(time, in-situ
    /// density)` from the payload's CTD, possibly empty. `None` when the samples hold no dive
    /// (no steady descent or ascent below `min_depth_m`).
    pub fn from_samples(
        dive: u32,
        samples: &[FlightSample],
        densities: &[(f64, f64)],
        vehicle: &dyn Vehicle,
        opts: &WindowOptions,
    ) -> Option<MeasuredDive> {
        let first = samples
            .iter()
            .position(|s| matches!(s.phase, Some(Phase::InflectDown | Phase::Descent)))?;
        let samples = &samples[first..];
        let max_depth_m = samples.iter().map(|s| s.depth_m).fold(0.0, f64::max);
        if max_depth_m < opts.min_depth_m {
            return None;
        }
        let phases = phase_timings(samples);
        if !phases
            .iter()
            .any(|p| matches!(p.phase, Phase::Descent | Phase::Ascent))
        {
            return None;
        }
        // The dive ends where the glider leaves the ascent for the surface.
        let end = samples
            .iter()
            .rposition(|s| matches!(s.phase, Some(Phase::Ascent | Phase::InflectUp)))
            .map_or(samples.len() - 1, |i| i);
        let dive_samples = &samples[..=end];
        let mut glides = steady_windows(dive_samples, densities, opts);
        for w in &mut glides {
            w.net_buoyancy_cc = vehicle
                .logged_glide_solution(w.pitch_deg, w.direction, w.vertical_speed_mps)
                .map(|s| s.ballast_cc);
        }
        let (through_water_m, coverage, glide_bins) = dead_reckon(dive_samples, vehicle);
        Some(MeasuredDive {
            dive,
            start_s: samples[0].time_s,
            end_s: dive_samples[dive_samples.len() - 1].time_s,
            max_depth_m,
            phases,
            glides,
            through_water_m,
            dead_reckoning_coverage: coverage,
            glide_bins,
            glider_dead_reckoned_end: None,
            voltage_v: None,
        })
    }

    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }

    /// Median duration of a phase in this dive, s.
    pub fn phase_duration_s(&self, phase: Phase) -> Option<f64> {
        let mut d: Vec<f64> = self
            .phases
            .iter()
            .filter(|p| p.phase == phase)
            .map(|p| p.duration_s)
            .collect();
        (!d.is_empty()).then(|| median(&mut d))
    }
}

/// Runs of one phase, timed from their first sample to the first sample after them (the last
/// run has no sample after it and is timed to its own last sample).
pub fn phase_timings(samples: &[FlightSample]) -> Vec<PhaseTiming> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        let phase = samples[i].phase;
        let mut j = i;
        while j < samples.len() && samples[j].phase == phase {
            j += 1;
        }
        if let Some(phase) = phase {
            let next = samples.get(j).unwrap_or(&samples[j - 1]);
            out.push(PhaseTiming {
                phase,
                start_s: samples[i].time_s,
                duration_s: next.time_s - samples[i].time_s,
                start_depth_m: samples[i].depth_m,
                depth_change_m: next.depth_m - samples[i].depth_m,
            });
        }
        i = j;
    }
    out
}

/// The steady-glide windows of a dive: in each steady descent (100) and ascent (117), skip the
/// settling time at both ends, shallow samples, samples near the bottom and turning samples,
/// and cut the rest into windows; in each, the depth rate is a straight-line fit.
pub fn steady_windows(
    samples: &[FlightSample],
    densities: &[(f64, f64)],
    opts: &WindowOptions,
) -> Vec<GlideWindow> {
    let max_depth_m = samples.iter().map(|s| s.depth_m).fold(0.0, f64::max);
    let mut out = Vec::new();
    let mut start = 0;
    while start < samples.len() {
        let phase = samples[start].phase;
        let mut end = start;
        while end < samples.len() && samples[end].phase == phase {
            end += 1;
        }
        let run = &samples[start..end];
        start = end;
        let direction = match phase {
            Some(Phase::Descent) => GlideDirection::Descent,
            Some(Phase::Ascent) => GlideDirection::Ascent,
            _ => continue,
        };
        let (t0, t1) = (
            run[0].time_s + opts.edge_s,
            run[run.len() - 1].time_s - opts.edge_s,
        );
        let usable: Vec<&FlightSample> = run
            .iter()
            .filter(|s| {
                s.time_s >= t0
                    && s.time_s <= t1
                    && s.depth_m >= opts.min_depth_m
                    && s.depth_m <= max_depth_m - opts.bottom_margin_m
                    && s.roll_deg.is_none_or(|r| r.abs() <= opts.max_roll_deg)
                    && s.pitch_deg.is_some()
                    && s.ballast_cc.is_some()
            })
            .collect();
        let mut i = 0;
        while i < usable.len() {
            let w_start = usable[i].time_s;
            let mut j = i;
            while j < usable.len() && usable[j].time_s < w_start + opts.window_s {
                j += 1;
            }
            let window = &usable[i..j];
            i = j;
            if window.len() < opts.min_samples {
                continue;
            }
            let duration_s = window[window.len() - 1].time_s - window[0].time_s;
            // Gaps (samples dropped for roll) would bias the fit: require a contiguous window.
            if duration_s < 0.6 * opts.window_s {
                continue;
            }
            let n = window.len() as f64;
            let mt = window.iter().map(|s| s.time_s).sum::<f64>() / n;
            let mz = window.iter().map(|s| s.depth_m).sum::<f64>() / n;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for s in window {
                sxy += (s.time_s - mt) * (s.depth_m - mz);
                sxx += (s.time_s - mt).powi(2);
            }
            let rate = sxy / sxx;
            // A window whose depth moves the wrong way is not a steady glide.
            if rate.is_nan() || rate * direction.depth_sign() <= 0.0 {
                continue;
            }
            let (a, b) = (window[0].time_s, window[window.len() - 1].time_s);
            let mut dens: Vec<f64> = densities
                .iter()
                .filter(|(t, _)| *t >= a && *t <= b)
                .map(|(_, d)| *d)
                .collect();
            let mut pitch: Vec<f64> = window
                .iter()
                .filter_map(|s| s.pitch_deg)
                .map(f64::abs)
                .collect();
            let mut ballast: Vec<f64> = window.iter().filter_map(|s| s.ballast_cc).collect();
            let mut command: Vec<f64> =
                window.iter().filter_map(|s| s.ballast_command_cc).collect();
            let mut depth: Vec<f64> = window.iter().map(|s| s.depth_m).collect();
            out.push(GlideWindow {
                direction,
                mid_time_s: mt,
                pitch_deg: median(&mut pitch),
                ballast_cc: median(&mut ballast),
                vertical_speed_mps: rate.abs(),
                depth_m: median(&mut depth),
                density_kg_m3: (!dens.is_empty()).then(|| median(&mut dens)),
                duration_s,
                net_buoyancy_cc: None,
                commanded_ballast_cc: (!command.is_empty()).then(|| median(&mut command)),
            });
        }
    }
    out
}

/// Dead reckoning through water over the steady glides: each interval between two samples of
/// the same steady phase moves along their mean heading at the horizontal speed the flight
/// model gives for their mean pitch and the local depth rate. Inflections and the surface
/// move nothing (the glider is nearly still through water while its oil moves). Returns the
/// displacement, the share of the steady time that had a heading and a pitch, and the glides
/// summed by direction and depth bin.
fn dead_reckon(
    samples: &[FlightSample],
    vehicle: &dyn Vehicle,
) -> (Option<[f64; 2]>, f64, Vec<GlideBin>) {
    let (mut north, mut east) = (0.0, 0.0);
    let (mut steady_s, mut covered_s) = (0.0, 0.0);
    // (direction, bin) → duration, depth, horizontal, ballast × duration
    let mut bins: std::collections::BTreeMap<(u8, u32), [f64; 4]> = Default::default();
    for i in 0..samples.len().saturating_sub(1) {
        let (a, b) = (&samples[i], &samples[i + 1]);
        let direction = match (a.phase, b.phase) {
            (Some(Phase::Descent), Some(Phase::Descent)) => GlideDirection::Descent,
            (Some(Phase::Ascent), Some(Phase::Ascent)) => GlideDirection::Ascent,
            _ => continue,
        };
        let dt = b.time_s - a.time_s;
        if !(dt > 0.0 && dt < 600.0) {
            continue;
        }
        steady_s += dt;
        // The depth rate over a wider stencil: depth is logged to 0.1 m every 10–20 s.
        let lo = &samples[i.saturating_sub(1)];
        let hi = &samples[(i + 2).min(samples.len() - 1)];
        let span = hi.time_s - lo.time_s;
        let w = if span > 0.0 {
            ((hi.depth_m - lo.depth_m) / span).abs()
        } else {
            0.0
        }
        .clamp(0.02, 1.0);
        let pitch = match (a.pitch_deg, b.pitch_deg) {
            (Some(pa), Some(pb)) => Some(0.5 * (pa.abs() + pb.abs())),
            _ => None,
        };
        let u = pitch.and_then(|p| {
            vehicle
                .logged_glide_solution(p, direction, w)
                .map(|s| s.horizontal_speed_mps)
        });
        let mid_depth = 0.5 * (a.depth_m + b.depth_m);
        if let (Some(u), Some(ballast)) = (u, a.ballast_command_cc.or(a.ballast_cc)) {
            let key = (
                (direction == GlideDirection::Ascent) as u8,
                (mid_depth.max(0.0) / GLIDE_BIN_M) as u32,
            );
            let e = bins.entry(key).or_insert([0.0; 4]);
            e[0] += dt;
            e[1] += (b.depth_m - a.depth_m).abs();
            e[2] += u * dt;
            e[3] += ballast * dt;
        }
        let (Some(u), Some(ha), Some(hb)) = (u, a.heading_deg, b.heading_deg) else {
            continue;
        };
        let (sa, ca) = ha.to_radians().sin_cos();
        let (sb, cb) = hb.to_radians().sin_cos();
        let heading = (sa + sb).atan2(ca + cb);
        north += u * dt * heading.cos();
        east += u * dt * heading.sin();
        covered_s += dt;
    }
    let glide_bins = bins
        .into_iter()
        .map(
            |((ascent, bin), [duration_s, depth_m, horizontal_m, ballast])| GlideBin {
                direction: if ascent == 1 {
                    GlideDirection::Ascent
                } else {
                    GlideDirection::Descent
                },
                bin,
                duration_s,
                depth_m,
                horizontal_m,
                ballast_cc: ballast / duration_s,
            },
        )
        .collect();
    if steady_s <= 0.0 {
        return (None, 0.0, glide_bins);
    }
    let coverage = covered_s / steady_s;
    if coverage < 0.5 {
        return (None, coverage, glide_bins);
    }
    // What was not covered moved like what was.
    (
        Some([north / coverage, east / coverage]),
        coverage,
        glide_bins,
    )
}

/// A glide as recent dives flew it at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedGlide {
    pub horizontal_mps: f64,
    pub vertical_mps: f64,
    /// The ballast it was flown at, cc.
    pub ballast_cc: f64,
}

/// How this glider really glides, by direction and depth, over its recent dives: pitch
/// changes with the net buoyancy (the moving mass holds its place), so that a SeaExplorer
/// descends at 24° near the surface and 15° at 700 m, and no steady-glide model at one pitch
/// reproduces that. A forecast at the same ballasts flies these speeds.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LoggedGlides {
    /// Per direction (descent, ascent), per depth bin: weighted duration, depth, horizontal
    /// distance and ballast × duration.
    pub descent: Vec<[f64; 4]>,
    pub ascent: Vec<[f64; 4]>,
    pub dives: u32,
}

/// A bin is used once it holds this much weighted glide time, s.
const MIN_BIN_S: f64 = 20.0;

impl LoggedGlides {
    /// Takes in a dive; earlier dives weigh `forgetting` times less each.
    pub fn add_dive(&mut self, dive: &MeasuredDive, forgetting: f64) {
        if dive.glide_bins.is_empty() {
            return;
        }
        for b in self.descent.iter_mut().chain(self.ascent.iter_mut()) {
            for v in b.iter_mut() {
                *v *= forgetting;
            }
        }
        for g in &dive.glide_bins {
            let table = match g.direction {
                GlideDirection::Descent => &mut self.descent,
                GlideDirection::Ascent => &mut self.ascent,
            };
            let i = g.bin as usize;
            if i >= 2000 {
                continue;
            }
            if table.len() <= i {
                table.resize(i + 1, [0.0; 4]);
            }
            let e = &mut table[i];
            e[0] += g.duration_s;
            e[1] += g.depth_m;
            e[2] += g.horizontal_m;
            e[3] += g.ballast_cc * g.duration_s;
        }
        self.dives += 1;
    }

    /// The glide at a depth: its own bin, or the nearest within two bins, if they hold enough.
    pub fn at(&self, direction: GlideDirection, depth_m: f64) -> Option<LoggedGlide> {
        let table = match direction {
            GlideDirection::Descent => &self.descent,
            GlideDirection::Ascent => &self.ascent,
        };
        let i = (depth_m.max(0.0) / GLIDE_BIN_M) as i64;
        for d in [0i64, -1, 1, -2, 2] {
            let Some(e) = usize::try_from(i + d).ok().and_then(|k| table.get(k)) else {
                continue;
            };
            if e[0] >= MIN_BIN_S && e[1] > 0.0 {
                return Some(LoggedGlide {
                    horizontal_mps: e[2] / e[0],
                    vertical_mps: e[1] / e[0],
                    ballast_cc: e[3] / e[0],
                });
            }
        }
        None
    }

    /// Deepest depth with a glide in this direction, m.
    pub fn deepest_m(&self, direction: GlideDirection) -> f64 {
        let table = match direction {
            GlideDirection::Descent => &self.descent,
            GlideDirection::Ascent => &self.ascent,
        };
        table
            .iter()
            .rposition(|e| e[0] >= MIN_BIN_S)
            .map_or(0.0, |i| (i + 1) as f64 * GLIDE_BIN_M)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::VerticalTarget;
    use crate::vehicle::seaexplorer::SeaExplorer;

    /// A dive logged every 10 s: 60 s of 110, a descent at `w` to 200 m, 60 s of 118, an ascent.
    fn dive(heading_deg: f64, w: f64) -> Vec<FlightSample> {
        let mut out = Vec::new();
        let mut t = 0.0;
        let mut push = |t: f64, phase, depth_m, pitch| {
            out.push(FlightSample {
                time_s: t,
                phase: Some(phase),
                depth_m,
                pitch_deg: Some(pitch),
                heading_deg: Some(heading_deg),
                ballast_cc: Some(if pitch < 0.0 { -300.0 } else { 300.0 }),
                ballast_command_cc: None,
                roll_deg: Some(0.0),
            })
        };
        for k in 0..6 {
            push(t, Phase::InflectDown, k as f64, -20.0);
            t += 10.0;
        }
        let mut z = 6.0;
        while z < 200.0 {
            push(t, Phase::Descent, z, -20.0);
            t += 10.0;
            z += 10.0 * w;
        }
        for _ in 0..6 {
            push(t, Phase::InflectUp, 200.0, 20.0);
            t += 10.0;
        }
        let mut z = 200.0;
        while z > 10.0 {
            push(t, Phase::Ascent, z, 20.0);
            t += 10.0;
            z -= 10.0 * w;
        }
        out
    }

    #[test]
    fn a_dive_is_timed_windowed_and_dead_reckoned() {
        let g = SeaExplorer::default_config();
        let samples = dive(90.0, 0.15);
        let d = MeasuredDive::from_samples(7, &samples, &[], &g, &WindowOptions::default())
            .expect("a dive");
        assert_eq!(d.dive, 7);
        assert!((d.phase_duration_s(Phase::InflectDown).unwrap() - 60.0).abs() < 1e-9);
        assert!((d.phase_duration_s(Phase::InflectUp).unwrap() - 60.0).abs() < 1e-9);
        assert!(d.glides.len() >= 4, "{:?}", d.glides);
        for w in &d.glides {
            assert!((w.vertical_speed_mps - 0.15).abs() < 1e-6, "{w:?}");
            assert_eq!(w.pitch_deg, 20.0);
        }
        // Eastward through water at the model's speed for 20° and 0.15 m/s.
        let u = g
            .steady_flight(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.15 },
            )
            .unwrap()
            .horizontal_speed_mps;
        let steady_s: f64 = d
            .phases
            .iter()
            .filter(|p| matches!(p.phase, Phase::Descent | Phase::Ascent))
            .map(|p| p.duration_s - 10.0)
            .sum();
        let [n, e] = d.through_water_m.unwrap();
        assert!(n.abs() < 1e-6 * e.abs(), "{n} {e}");
        assert!(
            (e - u * steady_s).abs() < 0.03 * e,
            "{e} vs {}",
            u * steady_s
        );
        assert_eq!(d.dead_reckoning_coverage, 1.0);
    }

    #[test]
    fn without_headings_there_is_no_dead_reckoning_and_a_surface_file_is_no_dive() {
        let g = SeaExplorer::default_config();
        let mut samples = dive(0.0, 0.2);
        for s in &mut samples {
            s.heading_deg = None;
        }
        let d =
            MeasuredDive::from_samples(1, &samples, &[], &g, &WindowOptions::default()).unwrap();
        assert!(d.through_water_m.is_none());
        let surface: Vec<FlightSample> = (0..30)
            .map(|i| FlightSample {
                time_s: i as f64 * 20.0,
                phase: Some(Phase::Surface),
                depth_m: 0.5,
                pitch_deg: None,
                heading_deg: None,
                ballast_cc: None,
                ballast_command_cc: None,
                roll_deg: None,
            })
            .collect();
        assert!(
            MeasuredDive::from_samples(2, &surface, &[], &g, &WindowOptions::default()).is_none()
        );
        assert!(MeasuredDive::from_samples(2, &[], &[], &g, &WindowOptions::default()).is_none());
    }
}
