//! Dead reckoning through water over a dive's steady glides, and the glides summed by depth
//! bin (what [`super::LoggedGlides`] learns from).

use super::FlightSample;
use crate::vehicle::{GlideDirection, Phase, Vehicle};
use serde::{Deserialize, Serialize};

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

/// Dead reckoning through water over the steady glides: each interval between two samples of
/// the same steady phase moves along their mean heading at the horizontal speed the flight
/// model gives for their mean pitch and the local depth rate. Inflections and the surface
/// move nothing (the glider is nearly still through water while its oil moves). Returns the
/// displacement, the share of the steady time that had a heading and a pitch, and the glides
/// summed by direction and depth bin.
pub(super) fn dead_reckon(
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
