//! Steady-glide windows: the stretches of a dive's descents and ascents where the glider flew
//! a steady glide, each summarised by its pitch, ballast, depth rate, depth and density. The
//! internal model learns the trim from them, and the SeaExplorer calibration fits its flight
//! model to them.

use super::FlightSample;
use crate::stats::median;
use crate::vehicle::{GlideDirection, Phase};
use serde::{Deserialize, Serialize};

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
