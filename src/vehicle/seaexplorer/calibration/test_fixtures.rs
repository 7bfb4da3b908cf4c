//! Windows, logs and CTD samples made from known models, shared by the calibration's tests.

use super::{DensitySource, REFERENCE_DENSITY_KG_M3, SteadySegment, in_situ_density_kg_m3};
use crate::vehicle::flight::{FlightModel, GlideDirection, SteadyGlideModel, VerticalTarget};
use crate::vehicle::seaexplorer::formats::{CtdSample, NavRecord};

pub(super) fn truth() -> SteadyGlideModel {
    // From a complete model, so that any other (buoyancy) fields keep their neutral values.
    let mut m = SteadyGlideModel::slocum_merckelbach_2019();
    m.water_density_kg_m3 = 1025.0;
    m.reference_area_m2 = 0.0491;
    m.drag_coefficient_0 = 0.25;
    m.drag_coefficient_1_per_rad2 = 2.0;
    m.lift_slope_per_rad = 2.5;
    m.trim_cc = 0.0;
    m.ballast_limit_cc = 1e9;
    m
}

/// A model shaped like the shipped SeaExplorer fit.
pub(super) fn seaexplorer_like() -> SteadyGlideModel {
    SteadyGlideModel {
        drag_coefficient_0: 0.29,
        drag_coefficient_1_per_rad2: 5.0,
        lift_slope_per_rad: 13.66,
        ..truth()
    }
}

/// Segments a known model would log, at two pitches and several ballasts, two missions.
pub(super) fn synthetic_segments(
    model: &SteadyGlideModel,
    trims: [(f64, &str); 2],
) -> Vec<SteadySegment> {
    let mut out = Vec::new();
    for (trim, mission) in trims {
        for (direction, pitch, ballast) in [
            (GlideDirection::Descent, 18.0, -450.0),
            (GlideDirection::Descent, 21.0, -250.0),
            (GlideDirection::Ascent, 22.0, 150.0),
            (GlideDirection::Ascent, 19.0, 300.0),
        ] {
            let mut m = *model;
            m.trim_cc = trim;
            let s = m
                .solve(pitch, direction, VerticalTarget::Ballast { cc: ballast })
                .unwrap();
            out.push(SteadySegment {
                mission: mission.into(),
                cycle: 1,
                direction,
                pitch_deg: pitch,
                ballast_cc: ballast,
                vertical_speed_mps: s.vertical_speed_mps,
                depth_m: 300.0,
                density_kg_m3: None,
                density_source: DensitySource::None,
                duration_s: 180.0,
            });
        }
    }
    out
}

/// A stratified column: denser with depth, not linearly (so depth and density separate).
pub(super) fn density_at_depth(depth_m: f64) -> f64 {
    1023.0 + 3.0 * (1.0 - (-depth_m / 120.0).exp()) + 0.0045 * depth_m
}

pub(super) const K_CC: f64 = 60.0;
pub(super) const CZ_CC_PER_M: f64 = -0.24;

/// Windows from a model whose net buoyancy has density and depth terms, over a yo's depths,
/// every one with CTD density.
pub(super) fn stratified_segments(
    model: &SteadyGlideModel,
    mission: &str,
    trim_cc: f64,
    n: usize,
) -> Vec<SteadySegment> {
    (0..n)
        .map(|i| {
            let depth_m = 20.0 + 660.0 * i as f64 / (n - 1) as f64;
            let density = density_at_depth(depth_m);
            let (direction, pitch, ballast) = if i % 2 == 0 {
                (
                    GlideDirection::Descent,
                    17.0 + (i % 5) as f64,
                    -480.0 + 20.0 * (i % 7) as f64,
                )
            } else {
                (
                    GlideDirection::Ascent,
                    19.0 + (i % 3) as f64,
                    120.0 + 25.0 * (i % 6) as f64,
                )
            };
            let mut m = *model;
            m.trim_cc =
                trim_cc + K_CC * (density - REFERENCE_DENSITY_KG_M3) + CZ_CC_PER_M * depth_m;
            let w = m
                .solve(pitch, direction, VerticalTarget::Ballast { cc: ballast })
                .unwrap()
                .vertical_speed_mps;
            SteadySegment {
                mission: mission.into(),
                cycle: 1 + (i / 10) as u32,
                direction,
                pitch_deg: pitch,
                ballast_cc: ballast,
                vertical_speed_mps: w,
                depth_m,
                density_kg_m3: Some(density),
                density_source: DensitySource::Ctd,
                duration_s: 180.0,
            }
        })
        .collect()
}

pub(super) fn record(time_s: f64, nav_state: u16, depth_m: f64) -> NavRecord {
    NavRecord {
        time_s,
        nav_state,
        depth_m,
        heading_deg: None,
        declination_deg: None,
        pitch_deg: None,
        roll_deg: None,
        lat_deg: None,
        lon_deg: None,
        dead_reckoning: None,
        desired_heading_deg: None,
        ballast_cmd_cc: None,
        ballast_pos_cc: None,
        voltage_v: None,
        altitude_m: None,
    }
}

/// One yo sampled every 20 s: 0.15 m/s down for 2000 s, then 0.2 m/s up.
pub(super) fn yo_records() -> Vec<NavRecord> {
    (0..200)
        .map(|i| {
            let t = i as f64 * 20.0;
            let (state, depth) = if i < 100 {
                (100, 0.15 * t)
            } else {
                (117, 0.15 * 1980.0 - 0.2 * (t - 2000.0))
            };
            NavRecord {
                pitch_deg: Some(if state == 100 { -18.0 } else { 21.0 }),
                roll_deg: Some(if i == 50 { 30.0 } else { 1.0 }),
                ballast_pos_cc: Some(if state == 100 { -300.0 } else { 200.0 }),
                voltage_v: Some(29.0),
                ..record(t, state, depth)
            }
        })
        .collect()
}

/// The CTD sample that gives `density_at_depth` at a pressure (found by bisection on the
/// conductivity at 10 °C).
pub(super) fn ctd_sample(time_s: f64, depth_m: f64) -> CtdSample {
    let target = density_at_depth(depth_m);
    let (mut lo, mut hi) = (2.0, 6.0);
    let mut s = CtdSample {
        time_s,
        conductivity_s_per_m: 4.0,
        temperature_c: 10.0,
        pressure_dbar: depth_m,
    };
    for _ in 0..60 {
        s.conductivity_s_per_m = 0.5 * (lo + hi);
        if in_situ_density_kg_m3(&s).unwrap() < target {
            lo = s.conductivity_s_per_m;
        } else {
            hi = s.conductivity_s_per_m;
        }
    }
    s
}
