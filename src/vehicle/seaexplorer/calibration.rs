//! Calibrating the SeaExplorer flight model against real navigation logs.
//!
//! The logs give, every 10–20 s, the pitch, the ballast position and the depth; the payload's
//! pumped CTD gives the water's in-situ density. Steady descents (100) and ascents (117) are cut
//! into windows of a few minutes; in each, the depth rate is a straight-line fit of depth
//! against time. The fit adjusts the parasitic drag `C_D0` and the hull lift slope `a` of the
//! steady-glide model, with the glider's net buoyancy in each window modelled as
//!
//! `net (cc) = ballast + V0[mission] + K · (ρ_insitu − 1025) + c_z · depth`
//!
//! (`V0` the mission's trim; `K` = hull volume / ρ, the buoyancy gained in denser water; `c_z`
//! the hull's compressibility), so that the model, given the logged pitch and ballast,
//! reproduces the logged depth rate. It minimises the relative depth-rate error with
//! Levenberg–Marquardt. `C_D1` is held at its configured value: the logs cannot separate it
//! from `a` (any value from 0 to about 20 fits equally well).
//!
//! **CTD coverage.** The density term is fitted when at least [`MIN_CTD_WINDOWS`] windows and
//! at least [`MIN_CTD_FRACTION`] of them have a CTD sample of their own. A window without one
//! takes the density of its mission's CTD profile at its depth ([`DensityProfile`]: the median
//! in-situ density in depth bins of that mission's own samples); a mission with no CTD at all
//! gets a depth term of its own, which then also absorbs the stratification. Below the rule,
//! every mission gets its own depth term and the density is not used. [`FitSupport`] says how
//! many windows carried each fitted term.
//!
//! **Plausibility.** [`Plausibility`] checks the fit against physical bounds (angle of attack,
//! lift slope for the hull, `C_D0`, trim within the engine, depth-rate error) and the fit
//! lists, with the reason, every bound it breaks in [`Calibration::warnings`].

use super::formats::{CtdSample, NavRecord};
use crate::stats::median;
use crate::vehicle::Phase;
use crate::vehicle::flight::{FlightModel, GlideDirection, SteadyGlideModel, VerticalTarget};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Reference density of the buoyancy terms, kg/m³.
pub use crate::vehicle::flight::REFERENCE_DENSITY_KG_M3;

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

/// How steady glides are cut out of a log (the same windows the internal model learns the
/// trim from).
pub use crate::vehicle::telemetry::WindowOptions;

/// In-situ density (TEOS-10, `gsw`) from a CTD sample. Absolute Salinity is taken as Reference
/// Salinity and Conservative Temperature as the in-situ temperature: both approximations change
/// the density by about 0.02 kg/m³ (about 1 cc of buoyancy) over these depths.
pub fn in_situ_density_kg_m3(s: &CtdSample) -> Option<f64> {
    let sp = gsw::practical_salinity::sp_from_c(
        s.conductivity_s_per_m * 10.0,
        s.temperature_c,
        s.pressure_dbar,
    )
    .ok()?;
    if !(2.0..=42.0).contains(&sp) {
        return None;
    }
    let sa = gsw::conversions::sr_from_sp(sp);
    gsw::volume::rho(sa, s.temperature_c, s.pressure_dbar)
        .ok()
        .filter(|r| r.is_finite())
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
    let samples =
        super::telemetry::flight_samples(records, super::telemetry::HeadingReference::True);
    crate::vehicle::telemetry::steady_windows(&samples, &densities, opts)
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

/// A mission's CTD profile: the median in-situ density in depth bins, from that mission's
/// own CTD samples (all cycles together), for the windows that have no CTD sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DensityProfile {
    /// Width of the depth bins, m.
    pub bin_m: f64,
    /// (median depth in m, median density in kg/m³, samples) of each bin, shallowest first;
    /// only bins with at least [`DensityProfile::MIN_BIN_SAMPLES`] samples.
    pub bins: Vec<(f64, f64, usize)>,
}

impl DensityProfile {
    /// Default bin width, m: fine against the 15–20 m a 180 s window spans vertically.
    pub const BIN_M: f64 = 10.0;
    /// Fewer samples in a bin than this and it is left out (a spike, a sensor start-up).
    pub const MIN_BIN_SAMPLES: usize = 3;

    /// The profile of (depth m, density kg/m³) points; `None` when no bin has enough samples.
    pub fn from_points(points: &[(f64, f64)], bin_m: f64) -> Option<Self> {
        if !(bin_m.is_finite() && bin_m > 0.0) {
            return None;
        }
        let mut by_bin: std::collections::BTreeMap<i64, (Vec<f64>, Vec<f64>)> = Default::default();
        for &(depth_m, density) in points {
            if depth_m.is_finite() && density.is_finite() && depth_m >= 0.0 {
                let bin = by_bin.entry((depth_m / bin_m).floor() as i64).or_default();
                bin.0.push(depth_m);
                bin.1.push(density);
            }
        }
        let bins: Vec<(f64, f64, usize)> = by_bin
            .into_values()
            .filter(|(z, _)| z.len() >= Self::MIN_BIN_SAMPLES)
            .map(|(mut z, mut d)| (median(&mut z), median(&mut d), z.len()))
            .collect();
        (!bins.is_empty()).then_some(Self { bin_m, bins })
    }

    /// Density at a depth: linear between the bins' median depths, the outermost bin's value up
    /// to one bin width beyond it, `None` further out (the CTD never sampled there).
    pub fn density_at(&self, depth_m: f64) -> Option<f64> {
        let (first, last) = (self.bins.first()?, self.bins.last()?);
        if !depth_m.is_finite() || depth_m < first.0 - self.bin_m || depth_m > last.0 + self.bin_m {
            return None;
        }
        if depth_m <= first.0 {
            return Some(first.1);
        }
        if depth_m >= last.0 {
            return Some(last.1);
        }
        let upper = self.bins.partition_point(|b| b.0 < depth_m);
        let (a, b) = (self.bins[upper - 1], self.bins[upper]);
        Some(a.1 + (b.1 - a.1) * (depth_m - a.0) / (b.0 - a.0))
    }
}

/// The depth of each CTD sample (the navigation depth interpolated at its time, so that
/// profile and windows share one depth) and its in-situ density. Samples more than 60 s from
/// the nearest navigation record on either side are left out.
pub fn ctd_depth_density(records: &[NavRecord], ctd: &[CtdSample]) -> Vec<(f64, f64)> {
    let mut nav: Vec<(f64, f64)> = records.iter().map(|r| (r.time_s, r.depth_m)).collect();
    nav.sort_by(|a, b| a.0.total_cmp(&b.0));
    ctd.iter()
        .filter_map(|s| {
            let density = in_situ_density_kg_m3(s)?;
            let after = nav.partition_point(|(t, _)| *t < s.time_s);
            let (t1, z1) = *nav.get(after)?;
            if t1 == s.time_s {
                return Some((z1, density));
            }
            let (t0, z0) = *nav.get(after.checked_sub(1)?)?;
            if s.time_s - t0 > 60.0 || t1 - s.time_s > 60.0 {
                return None;
            }
            Some((z0 + (z1 - z0) * (s.time_s - t0) / (t1 - t0), density))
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

/// The buoyancy the glider has beyond its ballast, per window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BuoyancyTerms {
    /// Trim per mission: net buoyancy at zero ballast, at 1025 kg/m³ and the surface, cc.
    pub trims_cc: Vec<(String, f64)>,
    /// Buoyancy gained per kg/m³ of denser water, cc (the hull volume over ρ); `None` when
    /// the fit ran without CTD density.
    pub density_cc_per_kg_m3: Option<f64>,
    /// Buoyancy change with depth, cc/m: `*`, one value shared by the missions with CTD
    /// density, and one per mission without (where it also absorbs the stratification).
    pub depth_cc_per_m: Vec<(String, f64)>,
}

impl BuoyancyTerms {
    /// A mission's own entry, else the shared `*` one, else 0.
    fn lookup(table: &[(String, f64)], mission: &str) -> f64 {
        table
            .iter()
            .find(|(m, _)| m == mission)
            .or_else(|| table.iter().find(|(m, _)| m == "*"))
            .map_or(0.0, |(_, v)| *v)
    }

    /// Net buoyancy beyond the ballast for a window, cc.
    pub fn offset_cc(&self, s: &SteadySegment) -> f64 {
        let density = match (self.density_cc_per_kg_m3, s.density_kg_m3) {
            (Some(k), Some(rho)) => k * (rho - REFERENCE_DENSITY_KG_M3),
            _ => 0.0,
        };
        Self::lookup(&self.trims_cc, &s.mission)
            + density
            + Self::lookup(&self.depth_cc_per_m, &s.mission) * s.depth_m
    }
}

/// One window against the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationRow {
    pub segment: SteadySegment,
    /// Depth rate the model gives for the logged pitch and ballast.
    pub modelled_vertical_speed_mps: Option<f64>,
    /// Horizontal speed through water the model gives for the logged pitch and depth rate.
    pub modelled_horizontal_speed_mps: Option<f64>,
    pub modelled_angle_of_attack_deg: Option<f64>,
    /// Net buoyancy (cc) the model needs for the logged pitch and depth rate.
    pub modelled_net_buoyancy_cc: Option<f64>,
    /// Net buoyancy (cc) the logged ballast gives with the fitted buoyancy terms.
    pub net_buoyancy_cc: f64,
}

/// The fitted model and how well it matches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// Hydrodynamic coefficients (its `trim_cc` is left as it started).
    pub model: SteadyGlideModel,
    pub buoyancy: BuoyancyTerms,
    /// The windows the fit used, against the fitted model.
    pub rows: Vec<CalibrationRow>,
    /// Root-mean-square relative depth-rate error, percent.
    pub rms_error_percent: f64,
    pub max_error_percent: f64,
    /// Root-mean-square depth-rate error, m/s.
    pub rms_error_mps: f64,
    pub iterations: usize,
    /// How many windows carried each fitted term.
    pub support: FitSupport,
    /// What is physically implausible about the fit, and why (see [`Plausibility`]); empty
    /// when nothing is.
    pub warnings: Vec<String>,
}

/// Windows with a CTD sample of their own needed to fit the density term: at least this many...
pub const MIN_CTD_WINDOWS: usize = 20;
/// ...and at least this fraction of all windows. Below either, `K` would rest on a few
/// windows (or mostly on profile densities), and the depth terms per mission take over.
pub const MIN_CTD_FRACTION: f64 = 0.5;

/// How many windows supported each fitted term.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitSupport {
    /// Windows given to the fit.
    pub windows: usize,
    /// Windows left out: in a mission with CTD density, but with no CTD sample and beyond the
    /// depths of the mission's profile.
    pub excluded_windows: usize,
    /// `C_D0` and the lift slope rest on every window used.
    pub drag_and_lift_windows: usize,
    /// Windows per mission: the support of each trim.
    pub trim_windows: Vec<(String, usize)>,
    /// Windows with a CTD sample of their own (the coverage rule counts these).
    pub ctd_windows: usize,
    /// Whether the density term `K` was fitted (the coverage rule held).
    pub density_term_fitted: bool,
    /// Windows carrying `K` with their own CTD density (0 when `K` is not fitted).
    pub density_from_ctd_windows: usize,
    /// Windows carrying `K` with their mission's profile density instead of a CTD sample.
    pub density_from_profile_windows: usize,
    /// Windows per depth term, named as in [`BuoyancyTerms::depth_cc_per_m`].
    pub depth_term_windows: Vec<(String, usize)>,
}

/// Physical bounds a fitted SeaExplorer model should meet; [`Plausibility::warnings`] names
/// every one a fit breaks and why. docs/calibration.md gives the reasoning behind each.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plausibility {
    /// Angle of attack of the fitted model at the logged pitches, degrees: below, the fit is
    /// running to a → ∞ (lift for free: the buoyancy terms have absorbed the speed); above,
    /// a body's lift is no longer linear in α and the hull's lee side separates.
    pub angle_of_attack_deg: (f64, f64),
    /// Lift per radian `S·a`, m²/rad, for a wingless hull (see [`Plausibility::for_hull`]).
    pub lift_m2_per_rad: (f64, f64),
    /// `C_D0` on the hull cross-section: from laminar skin friction alone to a flat disc.
    pub drag_coefficient_0: (f64, f64),
    /// Largest plausible depth-rate error, rms percent: the window-to-window noise of the
    /// logged rates (internal waves, vertical currents) is 5–10 %.
    pub max_rms_error_percent: f64,
    /// Fewer windows than this behind a term (a mission's trim, a depth term) and it is
    /// poorly determined.
    pub min_term_windows: usize,
}

/// Lift per radian of the Slocum hull alone: 3.8 /rad on S = 0.1 m² (Merckelbach et al. 2019,
/// [`SteadyGlideModel::slocum_merckelbach_2019`]), m²/rad.
pub const SLOCUM_HULL_LIFT_M2_PER_RAD: f64 = 0.38;
/// Planform (length × diameter) of the Slocum hull that lift belongs to, about 1.5 m × 0.22 m.
pub const SLOCUM_HULL_PLANFORM_M2: f64 = 1.5 * 0.22;

impl Plausibility {
    /// The bounds for a wingless hull of this length and diameter. A slender body's lift at
    /// small angles grows with its planform (viscous cross-flow), so the expected `S·a` is the
    /// Slocum hull's scaled by the ratio of planform areas; a factor of two either way covers
    /// carrying a hull coefficient from one hull to another. For the SeaExplorer (2.0 m ×
    /// 0.25 m) that is 0.29–1.15 m²/rad: 5.9–23.5 /rad on its 0.0491 m² cross-section.
    pub fn for_hull(length_m: f64, diameter_m: f64) -> Self {
        let expected =
            SLOCUM_HULL_LIFT_M2_PER_RAD * length_m * diameter_m / SLOCUM_HULL_PLANFORM_M2;
        Self {
            angle_of_attack_deg: (1.0, 8.0),
            lift_m2_per_rad: (0.5 * expected, 2.0 * expected),
            drag_coefficient_0: (0.05, 1.0),
            max_rms_error_percent: 15.0,
            min_term_windows: 10,
        }
    }

    /// The SeaExplorer's hull (`config/seaexplorer.toml`: 2.0 m × 0.25 m).
    pub fn seaexplorer() -> Self {
        Self::for_hull(2.0, 0.25)
    }

    /// Every bound the fit breaks, each saying what and why.
    pub fn warnings(&self, c: &Calibration) -> Vec<String> {
        let mut out = Vec::new();
        let m = &c.model;
        let s = &c.support;
        if !s.density_term_fitted {
            out.push(format!(
                "no density term: {} of {} windows have a CTD sample (the density term needs at least {} and at least {:.0} %); per-mission depth terms absorb the stratification, which leaves the lift slope poorly determined (docs/calibration.md: a ≈ 20–30 /rad without density)",
                s.ctd_windows,
                s.windows,
                MIN_CTD_WINDOWS,
                100.0 * MIN_CTD_FRACTION
            ));
        }
        if s.excluded_windows > 0 {
            out.push(format!(
                "{} windows left out: no CTD sample and deeper or shallower than their mission's CTD profile reaches",
                s.excluded_windows
            ));
        }
        // Angle of attack at the logged pitches: the middle 90 % of the windows.
        let mut alphas: Vec<f64> = c
            .rows
            .iter()
            .filter_map(|r| m.angle_of_attack_rad(r.segment.pitch_deg.to_radians()))
            .map(f64::to_degrees)
            .collect();
        let mut pitches: Vec<f64> = c.rows.iter().map(|r| r.segment.pitch_deg).collect();
        if !alphas.is_empty() {
            let (lo, hi) = (percentile(&mut alphas, 0.05), percentile(&mut alphas, 0.95));
            let (b0, b1) = self.angle_of_attack_deg;
            if lo < b0 || hi > b1 {
                out.push(format!(
                    "implausible angle of attack: the fitted model flies {lo:.1}–{hi:.1}° at the logged pitches ({:.0}–{:.0}°, middle 90 % of windows), outside {b0}–{b1}°: {}",
                    percentile(&mut pitches, 0.05),
                    percentile(&mut pitches, 0.95),
                    if lo < b0 {
                        "so small an angle means lift for free (a → ∞): the buoyancy terms have absorbed what the speed should tell"
                    } else {
                        "beyond about 8° a hull's lift is no longer linear in the angle of attack and its lee side separates, so the model does not hold there"
                    }
                ));
            }
        }
        let lift = m.lift_slope_per_rad * m.reference_area_m2;
        let (l0, l1) = self.lift_m2_per_rad;
        if !(l0..=l1).contains(&lift) {
            out.push(format!(
                "implausible lift slope {:.2} /rad (S·a = {lift:.3} m²/rad): a wingless hull of this size should give {:.1}–{:.1} /rad on S = {} m² ({l0:.2}–{l1:.2} m²/rad: the Slocum hull's lift scaled by planform area, within a factor of two)",
                m.lift_slope_per_rad,
                l0 / m.reference_area_m2,
                l1 / m.reference_area_m2,
                m.reference_area_m2
            ));
        }
        let (d0, d1) = self.drag_coefficient_0;
        if !(d0..=d1).contains(&m.drag_coefficient_0) {
            out.push(format!(
                "implausible C_D0 {:.3}: outside {d0}–{d1} ({})",
                m.drag_coefficient_0,
                if m.drag_coefficient_0 < d0 {
                    "less than laminar skin friction alone gives a hull of this length"
                } else {
                    "more than a flat disc facing the flow: not a streamlined hull"
                }
            ));
        }
        if m.ballast_limit_cc.is_finite() {
            for (mission, trim) in &c.buoyancy.trims_cc {
                if trim.abs() > m.ballast_limit_cc {
                    out.push(format!(
                        "implausible trim for {mission}: {trim:+.0} cc is beyond the ±{:.0} cc engine, so the glider could not have both dived and climbed (is the ballast column in cc, with the glider's sign?)",
                        m.ballast_limit_cc
                    ));
                }
            }
        }
        if c.rms_error_percent > self.max_rms_error_percent {
            out.push(format!(
                "the model does not describe the glides: rms depth-rate error {:.1} % is above {:.0} % (the logged rates scatter by 5–10 %)",
                c.rms_error_percent, self.max_rms_error_percent
            ));
        }
        for (what, table) in [
            ("trim", &s.trim_windows),
            ("depth term", &s.depth_term_windows),
        ] {
            for (mission, n) in table {
                if *n < self.min_term_windows {
                    out.push(format!(
                        "the {what} of {} rests on {n} windows (fewer than {}): poorly determined",
                        if mission == "*" {
                            "the missions with CTD"
                        } else {
                            mission
                        },
                        self.min_term_windows
                    ));
                }
            }
        }
        if c.iterations >= MAX_ITERATIONS {
            out.push(format!(
                "the fit stopped after {MAX_ITERATIONS} iterations without settling"
            ));
        }
        out
    }
}

impl Default for Plausibility {
    fn default() -> Self {
        Self::seaexplorer()
    }
}

/// Nearest-rank percentile (`p` in 0..=1) of a non-empty slice (sorts it).
fn percentile(values: &mut [f64], p: f64) -> f64 {
    values.sort_by(|a, b| a.total_cmp(b));
    let i = ((values.len() - 1) as f64 * p).round() as usize;
    values[i.min(values.len() - 1)]
}

/// Levenberg–Marquardt iterations at most.
const MAX_ITERATIONS: usize = 300;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CalibrationError {
    #[error("no steady glides found in the logs: nothing to calibrate against")]
    NoSegments,
    #[error("the fit did not converge to a model with a steady glide for every window")]
    NoConvergence,
}

/// Compares a model with buoyancy terms to windows.
pub fn evaluate(
    model: &SteadyGlideModel,
    terms: &BuoyancyTerms,
    segments: &[SteadySegment],
) -> Vec<CalibrationRow> {
    segments
        .iter()
        .map(|s| {
            let mut m = *model;
            m.ballast_limit_cc = f64::INFINITY;
            m.trim_cc = terms.offset_cc(s);
            let forward = m
                .solve(
                    s.pitch_deg,
                    s.direction,
                    VerticalTarget::Ballast { cc: s.ballast_cc },
                )
                .ok();
            m.trim_cc = 0.0;
            let inverse = m
                .solve(
                    s.pitch_deg,
                    s.direction,
                    VerticalTarget::VerticalSpeed {
                        mps: s.vertical_speed_mps,
                    },
                )
                .ok();
            CalibrationRow {
                segment: s.clone(),
                modelled_vertical_speed_mps: forward.map(|f| f.vertical_speed_mps),
                modelled_horizontal_speed_mps: inverse.map(|f| f.horizontal_speed_mps),
                modelled_angle_of_attack_deg: inverse.map(|f| f.angle_of_attack_deg),
                modelled_net_buoyancy_cc: inverse.map(|f| f.ballast_cc),
                net_buoyancy_cc: s.ballast_cc + terms.offset_cc(s),
            }
        })
        .collect()
}

fn relative_errors(rows: &[CalibrationRow]) -> Vec<f64> {
    rows.iter()
        .map(|r| match r.modelled_vertical_speed_mps {
            Some(w) => (w - r.segment.vertical_speed_mps) / r.segment.vertical_speed_mps,
            None => 1.0,
        })
        .collect()
}

/// Fits `C_D0`, the lift slope and the buoyancy terms; `fixed` supplies the coefficients that
/// are not fitted (density, reference area, `C_D1`) and the engine's limit. The density term is
/// fitted when the CTD coverage rule holds ([`MIN_CTD_WINDOWS`], [`MIN_CTD_FRACTION`]); the
/// fit is checked against [`Plausibility::seaexplorer`].
pub fn fit(
    fixed: &SteadyGlideModel,
    segments: &[SteadySegment],
) -> Result<Calibration, CalibrationError> {
    fit_with(fixed, segments, &Plausibility::seaexplorer())
}

/// [`fit`] with the plausibility bounds of another hull.
pub fn fit_with(
    fixed: &SteadyGlideModel,
    segments: &[SteadySegment],
    plausibility: &Plausibility,
) -> Result<Calibration, CalibrationError> {
    if segments.is_empty() {
        return Err(CalibrationError::NoSegments);
    }
    let ctd_windows = segments
        .iter()
        .filter(|s| s.density_source == DensitySource::Ctd && s.density_kg_m3.is_some())
        .count();
    let with_density = ctd_windows >= MIN_CTD_WINDOWS
        && ctd_windows as f64 >= MIN_CTD_FRACTION * segments.len() as f64;
    let mut missions: Vec<String> = segments.iter().map(|s| s.mission.clone()).collect();
    missions.sort();
    missions.dedup();
    // With the density term: the missions with any density share one depth term, the others
    // have their own; a window of a mission with density but none of its own is left out.
    let density_missions: Vec<String> = if with_density {
        missions
            .iter()
            .filter(|m| {
                segments
                    .iter()
                    .any(|s| &s.mission == *m && s.density_kg_m3.is_some())
            })
            .cloned()
            .collect()
    } else {
        Vec::new()
    };
    let given = segments;
    let used: Vec<SteadySegment> = given
        .iter()
        .filter(|s| s.density_kg_m3.is_some() || !density_missions.contains(&s.mission))
        .cloned()
        .collect();
    let segments = used.as_slice();
    let own_depth: Vec<String> = missions
        .iter()
        .filter(|m| !density_missions.contains(m))
        .cloned()
        .collect();
    let nm = missions.len();
    // Parameters: ln C_D0, ln a, a trim per mission, then K and the shared c_z (with density),
    // then a c_z per mission without density.
    let first_own = 2 + nm + if with_density { 2 } else { 0 };
    let n_params = first_own + own_depth.len();
    let unpack = |x: &DVector<f64>| {
        let mut m = *fixed;
        m.drag_coefficient_0 = x[0].exp();
        m.lift_slope_per_rad = x[1].exp();
        let trims_cc = missions
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), x[2 + i]))
            .collect();
        let mut depth_cc_per_m = Vec::new();
        if with_density {
            depth_cc_per_m.push(("*".to_string(), x[3 + nm]));
        }
        depth_cc_per_m.extend(
            own_depth
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), x[first_own + i])),
        );
        let terms = BuoyancyTerms {
            trims_cc,
            density_cc_per_kg_m3: with_density.then(|| x[2 + nm]),
            depth_cc_per_m,
        };
        (m, terms)
    };
    let residuals = |x: &DVector<f64>| {
        let (m, t) = unpack(x);
        DVector::from_vec(relative_errors(&evaluate(&m, &t, segments)))
    };
    // Always the same start, so the result depends on the data alone (the valley along
    // C_D0–a is shallow): C_D0 0.25, a 10 /rad, no trim, no depth terms.
    let mut x = DVector::from_element(n_params, 0.0);
    x[0] = 0.25f64.ln();
    x[1] = 10.0f64.ln();
    // Should some window have no steady glide there, raise the lift slope until all glide.
    let all_glide = |x: &DVector<f64>| {
        let (m, t) = unpack(x);
        evaluate(&m, &t, segments)
            .iter()
            .all(|r| r.modelled_vertical_speed_mps.is_some())
    };
    for slope in [20.0f64, 40.0, 80.0] {
        if all_glide(&x) {
            break;
        }
        x[1] = slope.ln();
    }
    let mut r = residuals(&x);
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for _ in 0..MAX_ITERATIONS {
        iterations += 1;
        let mut jac = DMatrix::zeros(r.len(), n_params);
        for j in 0..n_params {
            let h = if j < 2 { 1e-5 } else { 1e-3 };
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += h;
            xm[j] -= h;
            jac.set_column(j, &((residuals(&xp) - residuals(&xm)) / (2.0 * h)));
        }
        let jt = jac.transpose();
        let jtj = &jt * &jac;
        let g = &jt * &r;
        let mut improved = false;
        for _ in 0..25 {
            let mut a = jtj.clone();
            for k in 0..n_params {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &x + &step;
            let rt = residuals(&trial);
            let ct = rt.norm_squared();
            if ct < cost {
                improved = (cost - ct) > 1e-12 * cost.max(1e-30);
                x = trial;
                r = rt;
                cost = ct;
                lambda = (lambda * 0.3).max(1e-12);
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let (model, buoyancy) = unpack(&x);
    let rows = evaluate(&model, &buoyancy, segments);
    if rows.iter().any(|r| r.modelled_vertical_speed_mps.is_none()) {
        return Err(CalibrationError::NoConvergence);
    }
    let errors = relative_errors(&rows);
    let n = errors.len() as f64;
    let abs_errors: Vec<f64> = rows
        .iter()
        .map(|r| r.modelled_vertical_speed_mps.unwrap_or(0.0) - r.segment.vertical_speed_mps)
        .collect();
    let count = |f: &dyn Fn(&SteadySegment) -> bool| segments.iter().filter(|s| f(s)).count();
    let support = FitSupport {
        windows: given.len(),
        excluded_windows: given.len() - segments.len(),
        drag_and_lift_windows: segments.len(),
        trim_windows: missions
            .iter()
            .map(|m| (m.clone(), count(&|s| &s.mission == m)))
            .collect(),
        ctd_windows,
        density_term_fitted: with_density,
        density_from_ctd_windows: if with_density {
            count(&|s| s.density_source == DensitySource::Ctd)
        } else {
            0
        },
        density_from_profile_windows: if with_density {
            count(&|s| s.density_source == DensitySource::Profile)
        } else {
            0
        },
        depth_term_windows: buoyancy
            .depth_cc_per_m
            .iter()
            .map(|(m, _)| {
                let n = if m == "*" {
                    count(&|s| density_missions.contains(&s.mission))
                } else {
                    count(&|s| &s.mission == m)
                };
                (m.clone(), n)
            })
            .collect(),
    };
    let mut c = Calibration {
        model,
        buoyancy,
        rows,
        rms_error_percent: 100.0 * (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_error_percent: 100.0 * errors.iter().fold(0.0f64, |a, e| a.max(e.abs())),
        rms_error_mps: (abs_errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        iterations,
        support,
        warnings: Vec::new(),
    };
    c.warnings = plausibility.warnings(&c);
    Ok(c)
}

/// Speed over ground of one dive, from the GPS fix before it to the first fix after it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixToFix {
    pub mission: String,
    pub cycle: u32,
    pub distance_m: f64,
    pub elapsed_s: f64,
    pub speed_over_ground_mps: f64,
    /// Bearing from the first fix to the second, degrees.
    pub bearing_deg: f64,
}

/// The GPS position of a record: `None` without one, or when the row's position is the
/// glider's dead reckoning (`DeadReckoning` = 1).
fn gps_fix(r: &NavRecord) -> Option<(f64, f64)> {
    match (r.lat_deg, r.lon_deg, r.dead_reckoning) {
        (Some(lat), Some(lon), None | Some(false)) => Some((lat, lon)),
        _ => None,
    }
}

/// Fix-to-fix speeds over ground: positions in the logs are held at the last GPS fix while
/// underwater, so the dive of cycle N runs from the position its descent holds to the first new
/// position logged in cycle N + 1. Rows without a position, or whose position is dead-reckoned,
/// are passed over. `cycles` are (mission, cycle, records) in cycle order.
pub fn fix_to_fix_speeds(cycles: &[(&str, u32, &[NavRecord])]) -> Vec<FixToFix> {
    let mut out = Vec::new();
    for pair in cycles.windows(2) {
        let ((mission, cycle, a), (next_mission, next_cycle, b)) = (pair[0], pair[1]);
        if mission != next_mission || next_cycle != cycle + 1 {
            continue;
        }
        // The dive starts at the first 110 after the surface phase; its position is the fix
        // the descent holds.
        let Some(dive_start) = a.iter().position(|r| r.phase() == Some(Phase::InflectDown)) else {
            continue;
        };
        let Some(descent) = a[dive_start..]
            .iter()
            .position(|r| r.phase() == Some(Phase::Descent))
        else {
            continue;
        };
        // The last GPS fix at or before the descent's start.
        let Some(start) = a[..=dive_start + descent].iter().rev().find_map(gps_fix) else {
            continue;
        };
        let Some((fix, end)) = b
            .iter()
            .find_map(|r| gps_fix(r).filter(|p| *p != start).map(|p| (r, p)))
        else {
            continue;
        };
        let p0 = crate::geo::GeoPoint::new(start.0, start.1);
        let p1 = crate::geo::GeoPoint::new(end.0, end.1);
        let elapsed_s = fix.time_s - a[dive_start].time_s;
        // A cycle file cut short (the first of a download, a recovery) is no dive.
        if elapsed_s < 1_800.0 {
            continue;
        }
        let (distance_m, bearing_deg) = crate::geo::distance_and_bearing(p0, p1);
        out.push(FixToFix {
            mission: mission.to_string(),
            cycle,
            distance_m,
            elapsed_s,
            speed_over_ground_mps: distance_m / elapsed_s,
            bearing_deg,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth() -> SteadyGlideModel {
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
    fn seaexplorer_like() -> SteadyGlideModel {
        SteadyGlideModel {
            drag_coefficient_0: 0.29,
            drag_coefficient_1_per_rad2: 5.0,
            lift_slope_per_rad: 13.66,
            ..truth()
        }
    }

    /// Segments a known model would log, at two pitches and several ballasts, two missions.
    fn synthetic_segments(model: &SteadyGlideModel, trims: [(f64, &str); 2]) -> Vec<SteadySegment> {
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
    fn density_at_depth(depth_m: f64) -> f64 {
        1023.0 + 3.0 * (1.0 - (-depth_m / 120.0).exp()) + 0.0045 * depth_m
    }

    const K_CC: f64 = 60.0;
    const CZ_CC_PER_M: f64 = -0.24;

    /// Windows from a model whose net buoyancy has density and depth terms, over a yo's depths,
    /// every one with CTD density.
    fn stratified_segments(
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

    fn record(time_s: f64, nav_state: u16, depth_m: f64) -> NavRecord {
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
    fn yo_records() -> Vec<NavRecord> {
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
    fn ctd_sample(time_s: f64, depth_m: f64) -> CtdSample {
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

    #[test]
    fn the_fit_recovers_a_known_model() {
        let t = truth();
        let segments = synthetic_segments(&t, [(120.0, "a"), (-40.0, "b")]);
        let mut start = t;
        start.drag_coefficient_0 = 0.1;
        start.lift_slope_per_rad = 5.0;
        let c = fit(&start, &segments).unwrap();
        assert!(
            (c.model.drag_coefficient_0 - 0.25).abs() < 1e-3,
            "{:?}",
            c.model
        );
        assert!(
            (c.model.lift_slope_per_rad - 2.5).abs() < 1e-2,
            "{:?}",
            c.model
        );
        let trims = &c.buoyancy.trims_cc;
        // All windows sit at 300 m, so trim and the per-mission depth term share the offset.
        let offset = |i: usize| trims[i].1 + c.buoyancy.depth_cc_per_m[i].1 * 300.0;
        assert!(
            (offset(0) - 120.0).abs() < 0.5 && (offset(1) + 40.0).abs() < 0.5,
            "{:?}",
            c.buoyancy
        );
        assert!(c.rms_error_percent < 0.01);
        // Without CTD: no density term, a depth term per mission, and a warning saying so.
        assert!(!c.support.density_term_fitted && c.buoyancy.density_cc_per_kg_m3.is_none());
        assert_eq!(c.support.trim_windows, [("a".into(), 4), ("b".into(), 4)]);
        assert_eq!(
            c.support.depth_term_windows,
            [("a".into(), 4), ("b".into(), 4)]
        );
        assert!(
            c.warnings.iter().any(|w| w.starts_with("no density term")),
            "{:?}",
            c.warnings
        );
    }

    #[test]
    fn with_ctd_density_the_fit_recovers_the_density_and_depth_terms() {
        let t = seaexplorer_like();
        let mut segments = stratified_segments(&t, "a", 140.0, 40);
        segments.extend(stratified_segments(&t, "b", 15.0, 30));
        let c = fit(&t, &segments).unwrap();
        assert!(c.support.density_term_fitted);
        let k = c.buoyancy.density_cc_per_kg_m3.unwrap();
        assert!((k - K_CC).abs() < 0.5, "K {k}");
        assert_eq!(c.buoyancy.depth_cc_per_m.len(), 1);
        assert!((c.buoyancy.depth_cc_per_m[0].1 - CZ_CC_PER_M).abs() < 0.01);
        assert!((c.model.lift_slope_per_rad / 13.66 - 1.0).abs() < 0.01);
        assert!((c.model.drag_coefficient_0 / 0.29 - 1.0).abs() < 0.01);
        assert_eq!(
            (
                c.support.density_from_ctd_windows,
                c.support.density_from_profile_windows
            ),
            (70, 0)
        );
        assert_eq!(c.support.depth_term_windows, [("*".into(), 70)]);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }

    #[test]
    fn the_ctd_coverage_rule_decides_the_density_term() {
        let t = seaexplorer_like();
        let full = stratified_segments(&t, "a", 140.0, 60);
        let keep_ctd = |n: usize| {
            let mut s = full.clone();
            for w in s.iter_mut().skip(n) {
                w.density_kg_m3 = None;
                w.density_source = DensitySource::None;
            }
            s
        };
        // 30 of 60 (half, and ≥ 20): fitted; the other 30 have no density at all and, their
        // mission having some, are left out and counted.
        let c = fit(&t, &keep_ctd(30)).unwrap();
        assert!(c.support.density_term_fitted);
        assert_eq!((c.support.windows, c.support.excluded_windows), (60, 30));
        assert_eq!(c.rows.len(), 30);
        assert!(
            c.warnings.iter().any(|w| w.contains("30 windows left out")),
            "{:?}",
            c.warnings
        );
        // 29 of 60 (less than half): no density term, one depth term for the mission.
        let c = fit(&t, &keep_ctd(29)).unwrap();
        assert!(!c.support.density_term_fitted);
        assert_eq!(c.support.ctd_windows, 29);
        assert_eq!((c.support.excluded_windows, c.rows.len()), (0, 60));
        assert_eq!(c.support.depth_term_windows, [("a".into(), 60)]);
        assert!(
            c.warnings
                .iter()
                .any(|w| w.starts_with("no density term: 29 of 60"))
        );
        // 19 of 30 (more than half, but fewer than 20): no density term either.
        let c = fit(
            &t,
            &full[..30]
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    let mut w = w.clone();
                    if i >= 19 {
                        w.density_kg_m3 = None;
                        w.density_source = DensitySource::None;
                    }
                    w
                })
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert!(!c.support.density_term_fitted);
        // Profile densities stand in for CTD samples in the fit but not in the rule.
        let mut profiled = keep_ctd(29);
        for w in profiled.iter_mut().skip(29) {
            w.density_kg_m3 = Some(density_at_depth(w.depth_m));
            w.density_source = DensitySource::Profile;
        }
        assert!(!fit(&t, &profiled).unwrap().support.density_term_fitted);
        let mut profiled = keep_ctd(30);
        for w in profiled.iter_mut().skip(30) {
            w.density_kg_m3 = Some(density_at_depth(w.depth_m));
            w.density_source = DensitySource::Profile;
        }
        let c = fit(&t, &profiled).unwrap();
        assert_eq!(
            (
                c.support.density_from_ctd_windows,
                c.support.density_from_profile_windows
            ),
            (30, 30)
        );
        assert!((c.buoyancy.density_cc_per_kg_m3.unwrap() - K_CC).abs() < 0.5);
    }

    #[test]
    fn a_mission_without_ctd_gets_its_own_depth_term() {
        let t = seaexplorer_like();
        let mut segments = stratified_segments(&t, "a", 140.0, 50);
        let mut no_ctd = stratified_segments(&t, "b", 15.0, 30);
        for w in &mut no_ctd {
            w.density_kg_m3 = None;
            w.density_source = DensitySource::None;
        }
        segments.extend(no_ctd);
        let c = fit(&t, &segments).unwrap();
        assert!(c.support.density_term_fitted);
        let names: Vec<&str> = c
            .buoyancy
            .depth_cc_per_m
            .iter()
            .map(|(m, _)| m.as_str())
            .collect();
        assert_eq!(names, ["*", "b"]);
        assert_eq!(
            c.support.depth_term_windows,
            [("*".into(), 50), ("b".into(), 30)]
        );
        assert_eq!(c.support.excluded_windows, 0);
        assert!((c.buoyancy.density_cc_per_kg_m3.unwrap() - K_CC).abs() < 1.0);
        // The lookup takes b's own term, and a's the shared one.
        let b = c.rows.iter().find(|r| r.segment.mission == "b").unwrap();
        let own = c.buoyancy.depth_cc_per_m[1].1;
        let trim_b = c.buoyancy.trims_cc[1].1;
        assert!(
            (c.buoyancy.offset_cc(&b.segment) - (trim_b + own * b.segment.depth_m)).abs() < 1e-9
        );
    }

    #[test]
    fn an_implausible_model_is_flagged() {
        // Lift slope 5.7 /rad with C_D0 0.70: about 15° angle of attack at 20° pitch.
        let wrong = SteadyGlideModel {
            drag_coefficient_0: 0.70,
            drag_coefficient_1_per_rad2: 5.0,
            lift_slope_per_rad: 5.7,
            ..truth()
        };
        let alpha = wrong
            .angle_of_attack_rad(20f64.to_radians())
            .unwrap()
            .to_degrees();
        assert!((alpha - 15.0).abs() < 0.5, "{alpha}");
        let mut segments = stratified_segments(&wrong, "a", 140.0, 40);
        segments.extend(stratified_segments(&wrong, "b", 15.0, 30));
        let c = fit(&wrong, &segments).unwrap();
        assert!(
            (c.model.lift_slope_per_rad - 5.7).abs() < 0.05,
            "{:?}",
            c.model
        );
        assert!(
            c.rms_error_percent < 0.1,
            "the fit recovers the model it was made from"
        );
        let aoa = c.warnings.iter().find(|w| w.contains("angle of attack"));
        assert!(
            aoa.is_some_and(|w| w.contains("outside 1–8°") && w.contains("lee side")),
            "{:?}",
            c.warnings
        );
        assert!(
            c.warnings
                .iter()
                .any(|w| w.contains("implausible lift slope 5.70"))
        );
        // The same windows from a SeaExplorer-like model: no warning.
        let right = seaexplorer_like();
        let mut segments = stratified_segments(&right, "a", 140.0, 40);
        segments.extend(stratified_segments(&right, "b", 15.0, 30));
        let c = fit(&right, &segments).unwrap();
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }

    #[test]
    fn every_plausibility_bound_names_its_reason() {
        let t = seaexplorer_like();
        let mut segments = stratified_segments(&t, "a", 140.0, 40);
        segments.extend(stratified_segments(&t, "b", 15.0, 30));
        let good = fit(&t, &segments).unwrap();
        let p = Plausibility::seaexplorer();
        assert!(p.warnings(&good).is_empty());
        let with = |f: &dyn Fn(&mut Calibration)| {
            let mut c = good.clone();
            f(&mut c);
            p.warnings(&c)
        };
        // (A drag that high also raises the angle of attack beyond its bound.)
        let w = with(&|c| c.model.drag_coefficient_0 = 1.5);
        assert!(
            w.iter()
                .any(|w| w.contains("C_D0 1.500") && w.contains("flat disc")),
            "{w:?}"
        );
        let w = with(&|c| c.model.drag_coefficient_0 = 0.02);
        assert!(w.iter().any(|w| w.contains("skin friction")), "{w:?}");
        let w = with(&|c| {
            c.model.ballast_limit_cc = 500.0;
            c.buoyancy.trims_cc[0].1 = 620.0;
        });
        assert!(
            w.len() == 1 && w[0].contains("+620 cc is beyond the ±500 cc engine"),
            "{w:?}"
        );
        let w = with(&|c| c.rms_error_percent = 18.0);
        assert!(
            w.len() == 1 && w[0].contains("18.0 % is above 15 %"),
            "{w:?}"
        );
        let w = with(&|c| c.model.lift_slope_per_rad = 80.0);
        assert!(w.iter().any(|w| w.contains("lift slope 80.00")), "{w:?}");
        assert!(
            w.iter().any(|w| w.contains("lift for free")),
            "a → ∞ flies at a small angle: {w:?}"
        );
        let w = with(&|c| c.support.trim_windows[1].1 = 4);
        assert!(
            w.len() == 1 && w[0].contains("trim of b rests on 4 windows"),
            "{w:?}"
        );
        // The bounds: 5.9–23.5 /rad on the SeaExplorer's cross-section.
        let (l0, l1) = p.lift_m2_per_rad;
        assert!((l0 / 0.0491 - 5.87).abs() < 0.05 && (l1 / 0.0491 - 23.5).abs() < 0.1);
    }

    #[test]
    fn density_profiles_take_bin_medians_and_stop_beyond_the_samples() {
        let mut points = Vec::new();
        for i in 0..100 {
            let z = 20.0 + i as f64;
            points.push((z, density_at_depth(z)));
        }
        points.push((55.0, 2000.0)); // a spike: the bin median ignores it
        points.push((400.0, 1030.0)); // a lone sample: too few for a bin
        let p = DensityProfile::from_points(&points, 10.0).unwrap();
        assert_eq!(p.bins.len(), 10, "{:?}", p.bins);
        assert_eq!(p.bins[0].0, 24.5, "the median depth of the bin's samples");
        for z in [30.0, 57.3, 99.0, 114.0] {
            let d = p.density_at(z).unwrap();
            assert!((d - density_at_depth(z)).abs() < 0.01, "{z}: {d}");
        }
        assert_eq!(
            p.density_at(15.0),
            Some(p.bins[0].1),
            "held one bin beyond the top"
        );
        assert_eq!(p.density_at(14.0), None);
        assert_eq!(p.density_at(125.0), None);
        assert_eq!(p.density_at(f64::NAN), None);
        assert!(DensityProfile::from_points(&[(10.0, 1025.0)], 10.0).is_none());
        assert!(DensityProfile::from_points(&points, 0.0).is_none());
    }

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

    #[test]
    fn fix_to_fix_passes_over_dead_reckoned_positions() {
        let at = |t: f64, state: u16, lat: f64, lon: f64, dr: Option<bool>| NavRecord {
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            dead_reckoning: dr,
            ..record(t, state, 0.0)
        };
        let a = vec![
            at(0.0, 116, 43.0, 7.0, Some(false)),
            at(10.0, 110, 43.0, 7.0, Some(false)),
            at(20.0, 100, 43.001, 7.001, Some(true)),
            at(3000.0, 117, 43.01, 7.02, Some(true)),
        ];
        let b = vec![
            at(3600.0, 115, 43.02, 7.03, Some(true)),
            record(3610.0, 116, 0.0),
            at(3620.0, 116, 43.01, 7.0, Some(false)),
        ];
        let f = fix_to_fix_speeds(&[("m", 1, &a), ("m", 2, &b)]);
        assert_eq!(f.len(), 1);
        // From the fix at 43.0 °N to the next real fix 0.01° north: about 1.11 km.
        assert!((f[0].distance_m - 1111.0).abs() < 5.0, "{:?}", f[0]);
        assert_eq!(f[0].elapsed_s, 3610.0);
        assert!(f[0].bearing_deg.abs() < 1.0 || f[0].bearing_deg > 359.0);
    }

    #[test]
    fn density_of_standard_sea_water() {
        // C = 4.29140 S/m at 15 °C and 0 dbar is practical salinity 35 by definition.
        let s = CtdSample {
            time_s: 0.0,
            conductivity_s_per_m: 4.2914,
            temperature_c: 15.0,
            pressure_dbar: 0.0,
        };
        let rho = in_situ_density_kg_m3(&s).unwrap();
        assert!((rho - 1026.0).abs() < 0.2, "{rho}");
        let deep = CtdSample {
            pressure_dbar: 1000.0,
            ..s
        };
        assert!(in_situ_density_kg_m3(&deep).unwrap() > rho + 4.0);
    }
}
