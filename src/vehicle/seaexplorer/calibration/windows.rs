//! The steady glide windows the fit runs on: cut out of each cycle's log, each with its
//! density from its own CTD samples or its mission's CTD profile.

use super::WindowOptions;
use super::density::{DensityProfile, ctd_depth_density, in_situ_density_kg_m3};
use crate::vehicle::flight::GlideDirection;
use crate::vehicle::seaexplorer::formats::{CtdSample, NavRecord};
use crate::vehicle::seaexplorer::telemetry::{HeadingReference, flight_samples};
use crate::vehicle::telemetry::steady_windows;
use serde::Serialize;

/// A steady glide window taken from a log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadySegment {
    pub mission: String,
    /// Cycle number (the log file's suffix).
    pub cycle: u32,
    pub direction: GlideDirection,
    /// Median pitch magnitude, degrees.
    pub pitch_deg: f64,
    /// Median ballast position, cc.
    pub ballast_cc: f64,
    /// Depth rate from a straight-line fit of depth against time, m/s (magnitude).
    pub vertical_speed_mps: f64,
    /// Median depth, m.
    pub depth_m: f64,
    /// In-situ density, kg/m³: the median of the window's own CTD samples, or its mission's
    /// CTD profile at its depth (see `density_source`).
    pub density_kg_m3: Option<f64>,
    pub density_source: DensitySource,
    pub duration_s: f64,
}

/// Where a window's density comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensitySource {
    /// The CTD sampled during the window: the median of its samples.
    Ctd,
    /// No CTD sample in the window: its mission's CTD profile at the window's depth.
    Profile,
    /// No density.
    None,
}

/// The steady glide windows of one cycle's log. `ctd` are the cycle's CTD samples (may be
/// empty), in time order.
pub fn steady_segments(
    records: &[NavRecord],
    ctd: &[CtdSample],
    mission: &str,
    cycle: u32,
    opts: &WindowOptions,
) -> Vec<SteadySegment> {
    let densities: Vec<(f64, f64)> = ctd
        .iter()
        .filter_map(|s| in_situ_density_kg_m3(s).map(|d| (s.time_s, d)))
        .collect();
    // Headings do not matter here: the windows need depth, pitch, roll and ballast.
    let samples = flight_samples(records, HeadingReference::True);
    steady_windows(&samples, &densities, opts)
        .into_iter()
        .map(|w| SteadySegment {
            mission: mission.to_string(),
            cycle,
            direction: w.direction,
            pitch_deg: w.pitch_deg,
            ballast_cc: w.ballast_cc,
            vertical_speed_mps: w.vertical_speed_mps,
            depth_m: w.depth_m,
            density_kg_m3: w.density_kg_m3,
            density_source: if w.density_kg_m3.is_some() {
                DensitySource::Ctd
            } else {
                DensitySource::None
            },
            duration_s: w.duration_s,
        })
        .collect()
}

/// One cycle's logs, as the calibration reads them.
#[derive(Debug, Clone, Copy)]
pub struct CycleLog<'a> {
    pub mission: &'a str,
    pub cycle: u32,
    pub records: &'a [NavRecord],
    /// The cycle's CTD samples in time order (empty without any).
    pub ctd: &'a [CtdSample],
}

/// The steady glide windows of many cycles, with the density of every window that has no CTD
/// sample of its own taken from its mission's CTD profile ([`DensityProfile`]) when the
/// mission has one and it reaches the window's depth.
pub fn calibration_windows(cycles: &[CycleLog<'_>], opts: &WindowOptions) -> Vec<SteadySegment> {
    let mut segments: Vec<SteadySegment> = cycles
        .iter()
        .flat_map(|c| steady_segments(c.records, c.ctd, c.mission, c.cycle, opts))
        .collect();
    let mut profiles: Vec<(&str, Option<DensityProfile>)> = Vec::new();
    for s in segments.iter_mut().filter(|s| s.density_kg_m3.is_none()) {
        let profile = match profiles.iter().position(|(m, _)| *m == s.mission) {
            Some(i) => &profiles[i].1,
            None => {
                let mission = cycles
                    .iter()
                    .find(|c| c.mission == s.mission)
                    .map_or("", |c| c.mission);
                let points: Vec<(f64, f64)> = cycles
                    .iter()
                    .filter(|c| c.mission == mission)
                    .flat_map(|c| ctd_depth_density(c.records, c.ctd))
                    .collect();
                profiles.push((
                    mission,
                    DensityProfile::from_points(&points, DensityProfile::BIN_M),
                ));
                &profiles[profiles.len() - 1].1
            }
        };
        if let Some(rho) = profile.as_ref().and_then(|p| p.density_at(s.depth_m)) {
            s.density_kg_m3 = Some(rho);
            s.density_source = DensitySource::Profile;
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::{ctd_sample, density_at_depth, yo_records};
    use super::*;

    #[test]
    fn windows_without_ctd_take_their_missions_profile() {
        let records = yo_records();
        // The CTD samples only on the way down (every 10 s), as many gliders do to save power.
        let ctd: Vec<CtdSample> = (0..200)
            .map(|i| i as f64 * 10.0)
            .map(|t| ctd_sample(t, 0.15 * t))
            .collect();
        let opts = WindowOptions::default();
        let cycles = [CycleLog {
            mission: "m",
            cycle: 1,
            records: &records,
            ctd: &ctd,
        }];
        let windows = calibration_windows(&cycles, &opts);
        let down: Vec<_> = windows
            .iter()
            .filter(|w| w.direction == GlideDirection::Descent)
            .collect();
        let up: Vec<_> = windows
            .iter()
            .filter(|w| w.direction == GlideDirection::Ascent)
            .collect();
        assert!(down.len() >= 5 && up.len() >= 5);
        assert!(down.iter().all(|w| w.density_source == DensitySource::Ctd));
        for w in &up {
            assert_eq!(w.density_source, DensitySource::Profile, "{w:?}");
            let d = w.density_kg_m3.unwrap();
            assert!((d - density_at_depth(w.depth_m)).abs() < 0.02, "{w:?}");
        }
        // Another mission's CTD does not fill this one's windows.
        let other = [
            CycleLog {
                mission: "m",
                cycle: 1,
                records: &records,
                ctd: &[],
            },
            CycleLog {
                mission: "n",
                cycle: 1,
                records: &records,
                ctd: &ctd,
            },
        ];
        let windows = calibration_windows(&other, &opts);
        assert!(
            windows
                .iter()
                .filter(|w| w.mission == "m")
                .all(|w| w.density_source == DensitySource::None && w.density_kg_m3.is_none())
        );
        // The profile's depths come from the navigation depth at each CTD time.
        let points = ctd_depth_density(&records, &ctd);
        assert!(points.len() > 150);
        assert!(
            points
                .iter()
                .all(|(z, d)| (d - density_at_depth(*z)).abs() < 0.05 || *z > 290.0)
        );
    }

    #[test]
    fn steady_windows_skip_the_edges_and_measure_the_rate() {
        let records = yo_records();
        let s = steady_segments(&records, &[], "m", 3, &WindowOptions::default());
        assert!(s.len() >= 15, "{}", s.len());
        for w in &s {
            let expect = if w.direction == GlideDirection::Descent {
                0.15
            } else {
                0.2
            };
            assert!((w.vertical_speed_mps - expect).abs() < 1e-9, "{w:?}");
            assert!(w.depth_m >= 15.0 && w.density_kg_m3.is_none());
            assert_eq!(w.density_source, DensitySource::None);
        }
        assert!(
            s.iter()
                .any(|w| w.direction == GlideDirection::Ascent && w.pitch_deg == 21.0)
        );
    }

    #[test]
    fn records_without_pitch_or_ballast_are_skipped_and_missing_roll_is_kept() {
        let full = yo_records();
        let opts = WindowOptions::default();
        let reference = steady_segments(&full, &[], "m", 3, &opts);
        // No roll column: the turn filter cannot apply, the windows are the same or more.
        let no_roll: Vec<NavRecord> = full
            .iter()
            .map(|r| NavRecord {
                roll_deg: None,
                ..*r
            })
            .collect();
        assert!(steady_segments(&no_roll, &[], "m", 3, &opts).len() >= reference.len());
        // Every third record without pitch, every fifth without ballast: fewer samples, the
        // same rates.
        let gappy: Vec<NavRecord> = full
            .iter()
            .enumerate()
            .map(|(i, r)| NavRecord {
                pitch_deg: if i % 3 == 0 { None } else { r.pitch_deg },
                ballast_pos_cc: if i % 5 == 0 { None } else { r.ballast_pos_cc },
                ..*r
            })
            .collect();
        let s = steady_segments(&gappy, &[], "m", 3, &opts);
        assert!(!s.is_empty());
        for w in &s {
            let expect = match w.direction {
                GlideDirection::Descent => 0.15,
                GlideDirection::Ascent => 0.2,
            };
            assert!((w.vertical_speed_mps - expect).abs() < 1e-9, "{w:?}");
        }
        // No pitch at all: nothing to calibrate against.
        let blind: Vec<NavRecord> = full
            .iter()
            .map(|r| NavRecord {
                pitch_deg: None,
                ..*r
            })
            .collect();
        assert!(steady_segments(&blind, &[], "m", 3, &opts).is_empty());
    }
}
