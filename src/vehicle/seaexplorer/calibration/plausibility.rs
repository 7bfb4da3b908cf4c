//! Physical bounds a fitted model should meet, each broken bound named with its reason.

use super::fit::{Calibration, MAX_ITERATIONS, MIN_CTD_FRACTION, MIN_CTD_WINDOWS};
use serde::Serialize;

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
///
/// [`SteadyGlideModel::slocum_merckelbach_2019`]: crate::vehicle::flight::SteadyGlideModel::slocum_merckelbach_2019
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

#[cfg(test)]
mod tests {
    use super::super::fit;
    use super::super::test_fixtures::*;
    use super::*;
    use crate::vehicle::flight::SteadyGlideModel;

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
}
