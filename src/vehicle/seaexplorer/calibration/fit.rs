//! The fit: `C_D0`, the lift slope and the buoyancy terms adjusted by Levenberg–Marquardt
//! until the model reproduces the logged depth rates, with the support of every fitted term.

use super::plausibility::Plausibility;
use super::residuals::{BuoyancyTerms, CalibrationRow, evaluate};
use super::statistics::{
    max_relative_error_percent, relative_depth_rate_errors, rms_depth_rate_error_mps,
    rms_relative_error_percent,
};
use super::windows::{DensitySource, SteadySegment};
use crate::vehicle::flight::{
    FlightError, FlightModel, FlightSolution, GlideDirection, SteadyGlideModel, VerticalTarget,
};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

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

impl Calibration {
    /// The rms relative depth-rate error, percent, of another model's coefficients (the
    /// configured ones, say) with this fit's buoyancy terms, on the windows this fit used: how
    /// well those coefficients describe the same glides.
    pub fn rms_error_percent_of(&self, model: &SteadyGlideModel) -> f64 {
        let used: Vec<SteadySegment> = self.rows.iter().map(|r| r.segment.clone()).collect();
        rms_relative_error_percent(&evaluate(model, &self.buoyancy, &used))
    }

    /// The descent the fitted coefficients alone give at a pitch and depth rate: no trim and no
    /// engine limit, so that its ballast is the net buoyancy the glide needs.
    pub fn untrimmed_descent(
        &self,
        pitch_deg: f64,
        vertical_speed_mps: f64,
    ) -> Result<FlightSolution, FlightError> {
        let mut model = self.model;
        model.trim_cc = 0.0;
        model.ballast_limit_cc = f64::INFINITY;
        model.solve(
            pitch_deg,
            GlideDirection::Descent,
            VerticalTarget::VerticalSpeed {
                mps: vertical_speed_mps,
            },
        )
    }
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

/// Levenberg–Marquardt iterations at most.
pub(super) const MAX_ITERATIONS: usize = 300;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CalibrationError {
    #[error("no steady glides found in the logs: nothing to calibrate against")]
    NoSegments,
    #[error("the fit did not converge to a model with a steady glide for every window")]
    NoConvergence,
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
        DVector::from_vec(relative_depth_rate_errors(&evaluate(&m, &t, segments)))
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
        rms_error_percent: rms_relative_error_percent(&rows),
        max_error_percent: max_relative_error_percent(&rows),
        rms_error_mps: rms_depth_rate_error_mps(&rows),
        rows,
        iterations,
        support,
        warnings: Vec::new(),
    };
    c.warnings = plausibility.warnings(&c);
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::*;
    use super::*;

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
}
