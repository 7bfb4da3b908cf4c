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
//!
//! This file holds the samples and the dive summary; the steady-glide windows, the dead
//! reckoning and the glides learned over recent dives each have a file of their own.

mod dead_reckoning;
mod logged_glides;
mod windows;

pub use dead_reckoning::{GLIDE_BIN_M, GlideBin};
pub use logged_glides::{LoggedGlide, LoggedGlides};
pub use windows::{GlideWindow, WindowOptions, steady_windows};

use super::{Phase, Vehicle};
use crate::geo::GeoPoint;
use crate::stats::median;
use dead_reckoning::dead_reckon;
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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use crate::vehicle::{GlideDirection, VerticalTarget};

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
