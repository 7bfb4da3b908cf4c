//! The glider's buoyancy as this mission's dives show it.
//!
//! A glider's trim (its net buoyancy at zero ballast) moves between missions: a new sensor, a
//! different battery, fouling, another water mass. A trim wrong by 70 cc makes descents and
//! ascents 14–20 % wrong in opposite directions. Each logged steady glide tells the model the
//! net buoyancy the glider needed for the pitch and depth rate it flew (the flight model run
//! backwards); less the ballast it had, that is
//!
//! `offset = V₀ + K · (ρ − 1025) + c_z · z + ε`
//!
//! the trim `V₀`, the buoyancy gained in denser water `K` (the hull volume over ρ) and the
//! hull's compressibility `c_z`. The three are estimated by Bayesian linear regression with the
//! vehicle's configured terms as the prior mean, so a few dives move the trim (the term that
//! changes) and leave the hull's terms near their calibration unless the dives span enough
//! depth and density to say otherwise. The water's density comes from the payload's CTD when
//! it reported one (as a profile learned over the mission), else from the standard ocean.
//!
//! Recent dives count more (the trim drifts); the windows are kept so that the fit can be
//! rerun as the density profile fills in.

use crate::env::density::{DensityProfile, StandardOcean, WaterDensity};
use crate::geo::GeoPoint;
use crate::vehicle::GlideDirection;
use crate::vehicle::flight::{BuoyancyTerms, REFERENCE_DENSITY_KG_M3};
use crate::vehicle::telemetry::{DensitySample, GlideWindow, LoggedGlides, MeasuredDive};
use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

/// How sure the configuration's buoyancy terms are, and how noisy one glide window is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BuoyancyPrior {
    /// One standard deviation of the trim, cc: gliders are re-ballasted by tens to a hundred cc.
    pub trim_sigma_cc: f64,
    /// Of the density term, cc per kg/m³.
    pub density_sigma_cc_per_kg_m3: f64,
    /// Of the depth term, cc/m.
    pub depth_sigma_cc_per_m: f64,
    /// Of the ascents' trim beyond the descents', cc (the flight model's error by direction).
    #[serde(default = "default_direction_sigma")]
    pub direction_sigma_cc: f64,
    /// Noise of one window's offset: a fixed part (cc) and a part relative to the net
    /// buoyancy (the flight model's 5 % depth-rate error is 10 % of the net buoyancy).
    pub noise_cc: f64,
    pub relative_noise: f64,
    /// Weight of a dive's windows per dive since, so that a drifting trim is followed.
    pub dive_forgetting: f64,
}

fn default_direction_sigma() -> f64 {
    50.0
}

impl Default for BuoyancyPrior {
    fn default() -> Self {
        Self {
            trim_sigma_cc: 150.0,
            density_sigma_cc_per_kg_m3: 10.0,
            depth_sigma_cc_per_m: 0.15,
            direction_sigma_cc: default_direction_sigma(),
            noise_cc: 15.0,
            relative_noise: 0.1,
            dive_forgetting: 0.9,
        }
    }
}

/// A window the fit uses: where it was, and the net buoyancy the glide needed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrimWindow {
    pub dive: u32,
    /// Middle of the window, Unix s: where a payload file's CTD finds it.
    #[serde(default)]
    pub mid_time_s: f64,
    pub direction: GlideDirection,
    pub depth_m: f64,
    /// The commanded ballast (or, without one in the log, the ballast position), cc.
    pub ballast_cc: f64,
    /// The net buoyancy the flight model needs for the logged pitch and depth rate, cc.
    pub needed_cc: f64,
    /// The CTD's density in the window, kg/m³, if it sampled.
    pub density_kg_m3: Option<f64>,
}

/// Windows kept: about 15 dives of deep yos.
const MAX_WINDOWS: usize = 400;

/// The learned buoyancy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuoyancyEstimate {
    pub prior: BuoyancyPrior,
    pub windows: Vec<TrimWindow>,
    /// The water's density as the payload's CTD measured it over the mission.
    #[serde(default)]
    pub density_profile: DensityProfile,
    /// Dives taken in.
    pub dives: u32,
    /// The surface phases (116) the logs timed, s, newest last.
    #[serde(default)]
    pub surface_times_s: Vec<f64>,
    /// The ballast the glider held at the surface in its recent surfacings, cc, newest last.
    #[serde(default)]
    pub surface_ballasts_cc: Vec<f64>,
    /// How the glider glided in its recent dives, by direction and depth.
    #[serde(default)]
    pub glides: LoggedGlides,
    /// The deepest point of each recent dive, m, newest last.
    #[serde(default)]
    pub max_depths_m: Vec<f64>,
}

/// Weight of a dive's glides per dive since: the forecast flies like the last few dives.
const GLIDE_FORGETTING: f64 = 0.6;

/// Surfacings whose timing and ballast the forecast follows: the recent ones, because a pilot
/// changes the surface routine (Iridium sessions, the surface ballast) during a mission.
const RECENT_SURFACINGS: usize = 5;

/// The terms the forecast flies with, with their spread and support.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct BuoyancyFit {
    #[schema(value_type = Object)]
    pub terms: BuoyancyTerms,
    pub trim_sigma_cc: f64,
    pub ascent_trim_offset_sigma_cc: f64,
    pub density_sigma_cc_per_kg_m3: f64,
    pub depth_sigma_cc_per_m: f64,
    pub windows: usize,
    pub dives: u32,
    /// Windows with a CTD density of their own.
    pub windows_with_ctd: usize,
}

impl BuoyancyEstimate {
    pub fn new(prior: BuoyancyPrior) -> Self {
        Self {
            prior,
            windows: Vec::new(),
            density_profile: DensityProfile::default(),
            dives: 0,
            surface_times_s: Vec::new(),
            surface_ballasts_cc: Vec::new(),
            glides: LoggedGlides::default(),
            max_depths_m: Vec::new(),
        }
    }

    /// Takes in a logged dive's glide windows and its surface time.
    pub fn add_dive(&mut self, dive: &MeasuredDive) {
        self.dives += 1;
        self.glides.add_dive(dive, GLIDE_FORGETTING);
        if dive.max_depth_m.is_finite() && dive.max_depth_m > 0.0 {
            self.max_depths_m.push(dive.max_depth_m);
            if self.max_depths_m.len() > 4 * RECENT_SURFACINGS {
                self.max_depths_m.remove(0);
            }
        }
        for w in &dive.glides {
            if let Some(tw) = trim_window(dive.dive, w) {
                self.windows.push(tw);
            }
        }
        if self.windows.len() > MAX_WINDOWS {
            let excess = self.windows.len() - MAX_WINDOWS;
            self.windows.drain(..excess);
        }
        for w in &dive.glides {
            if let Some(rho) = w.density_kg_m3 {
                self.density_profile.add(w.depth_m, rho);
            }
        }
    }

    /// Takes in a payload file's CTD: the density profile, and the density of the windows it
    /// sampled during (a payload file may come after its navigation file).
    pub fn add_densities(&mut self, samples: &[DensitySample]) {
        for d in samples {
            self.density_profile.add(d.depth_m, d.density_kg_m3);
        }
        for w in self
            .windows
            .iter_mut()
            .filter(|w| w.density_kg_m3.is_none())
        {
            let mut near: Vec<f64> = samples
                .iter()
                .filter(|d| (d.time_s - w.mid_time_s).abs() <= 90.0)
                .map(|d| d.density_kg_m3)
                .collect();
            if !near.is_empty() {
                w.density_kg_m3 = Some(crate::stats::median(&mut near));
            }
        }
    }

    /// Takes in a surface phase the logs timed (from reaching the surface to diving again, s)
    /// and the ballast the glider held there (cc), either if known.
    pub fn add_surfacing(&mut self, duration_s: Option<f64>, ballast_cc: Option<f64>) {
        let keep = |v: &mut Vec<f64>, x: f64| {
            v.push(x);
            if v.len() > 4 * RECENT_SURFACINGS {
                v.remove(0);
            }
        };
        if let Some(t) = duration_s.filter(|t| t.is_finite() && *t > 0.0 && *t < 86_400.0) {
            keep(&mut self.surface_times_s, t);
        }
        if let Some(b) = ballast_cc.filter(|b| b.is_finite() && b.abs() < 2000.0) {
            keep(&mut self.surface_ballasts_cc, b);
        }
    }

    /// The median of the recent values, once there are two.
    fn recent_median(values: &[f64]) -> Option<f64> {
        if values.len() < 2 {
            return None;
        }
        let mut v = values[values.len().saturating_sub(RECENT_SURFACINGS)..].to_vec();
        Some(crate::stats::median(&mut v))
    }

    /// The median surface time of the recent logged surfacings, once there are two.
    pub fn surface_time_s(&self) -> Option<f64> {
        Self::recent_median(&self.surface_times_s)
    }

    /// The median surface ballast of the recent logged surfacings, once there are two.
    pub fn surface_ballast_cc(&self) -> Option<f64> {
        Self::recent_median(&self.surface_ballasts_cc)
    }

    /// How deep the recent dives went: the deepest of the last three, once there are three.
    /// Over a shelf the altimeter turns the glider well above its planned depth; one test dive
    /// or one early turn is not a shelf.
    pub fn turn_depth_m(&self) -> Option<f64> {
        const DIVES: usize = 3;
        (self.max_depths_m.len() >= DIVES).then(|| {
            self.max_depths_m[self.max_depths_m.len() - DIVES..]
                .iter()
                .fold(0.0, |a: f64, &b| a.max(b))
        })
    }

    /// The density the fit and the forecast use at a depth.
    pub fn density_at(&self, depth_m: f64) -> f64 {
        if self.density_profile.is_empty() {
            StandardOcean.density_kg_m3(0.0, depth_m, GeoPoint::new(0.0, 0.0))
        } else {
            self.density_profile.at(depth_m)
        }
    }

    /// The posterior terms, with `config` (the vehicle's terms) as the prior mean.
    pub fn fit(&self, config: BuoyancyTerms) -> BuoyancyFit {
        let p = &self.prior;
        let prior_precision = Matrix4::from_diagonal(&Vector4::new(
            1.0 / p.trim_sigma_cc.powi(2),
            1.0 / p.direction_sigma_cc.powi(2),
            1.0 / p.density_sigma_cc_per_kg_m3.powi(2),
            1.0 / p.depth_sigma_cc_per_m.powi(2),
        ));
        let mu = Vector4::new(
            config.trim_cc,
            config.ascent_trim_offset_cc,
            config.density_cc_per_kg_m3,
            config.depth_cc_per_m,
        );
        let mut precision = prior_precision;
        let mut rhs = prior_precision * mu;
        let newest = self.windows.iter().map(|w| w.dive).max().unwrap_or(0);
        let mut with_ctd = 0;
        for w in &self.windows {
            let rho = w
                .density_kg_m3
                .unwrap_or_else(|| self.density_at(w.depth_m));
            with_ctd += w.density_kg_m3.is_some() as usize;
            let ascent = (w.direction == GlideDirection::Ascent) as u8 as f64;
            let h = Vector4::new(1.0, ascent, rho - REFERENCE_DENSITY_KG_M3, w.depth_m);
            let y = w.needed_cc - w.ballast_cc;
            let sigma = p.noise_cc + p.relative_noise * w.needed_cc.abs();
            let age = newest.saturating_sub(w.dive) as i32;
            let weight = p.dive_forgetting.powi(age) / (sigma * sigma);
            precision += h * h.transpose() * weight;
            rhs += h * (weight * y);
        }
        let covariance = precision
            .try_inverse()
            .unwrap_or_else(|| prior_precision.try_inverse().unwrap_or_default());
        let x = covariance * rhs;
        BuoyancyFit {
            terms: BuoyancyTerms {
                trim_cc: x[0],
                ascent_trim_offset_cc: x[1],
                density_cc_per_kg_m3: x[2],
                depth_cc_per_m: x[3],
            },
            trim_sigma_cc: covariance[(0, 0)].max(0.0).sqrt(),
            ascent_trim_offset_sigma_cc: covariance[(1, 1)].max(0.0).sqrt(),
            density_sigma_cc_per_kg_m3: covariance[(2, 2)].max(0.0).sqrt(),
            depth_sigma_cc_per_m: covariance[(3, 3)].max(0.0).sqrt(),
            windows: self.windows.len(),
            dives: self.dives,
            windows_with_ctd: with_ctd,
        }
    }
}

fn trim_window(dive: u32, w: &GlideWindow) -> Option<TrimWindow> {
    let needed_cc = w.net_buoyancy_cc?;
    // A window whose needed buoyancy has the wrong sign for its direction is not a glide the
    // model can explain (a stall, a wave): it would pull the trim by hundreds of cc.
    let sign = -w.direction.depth_sign();
    if !(needed_cc * sign > 0.0 && needed_cc.is_finite() && w.ballast_cc.is_finite()) {
        return None;
    }
    Some(TrimWindow {
        dive,
        mid_time_s: w.mid_time_s,
        direction: w.direction,
        depth_m: w.depth_m,
        // Against the command when the log has it: the plan flies commands, and the trim then
        // carries how far the regulation stops from them.
        ballast_cc: w.commanded_ballast_cc.unwrap_or(w.ballast_cc),
        needed_cc,
        density_kg_m3: w.density_kg_m3,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(
        dive: u32,
        direction: GlideDirection,
        depth_m: f64,
        ballast_cc: f64,
        truth: &BuoyancyTerms,
    ) -> GlideWindow {
        let rho = StandardOcean.density_kg_m3(0.0, depth_m, GeoPoint::new(0.0, 0.0));
        let net = ballast_cc + truth.offset_cc(direction, depth_m, rho);
        let _ = dive;
        GlideWindow {
            direction,
            mid_time_s: 0.0,
            pitch_deg: 20.0,
            ballast_cc,
            vertical_speed_mps: 0.15,
            depth_m,
            density_kg_m3: None,
            duration_s: 180.0,
            net_buoyancy_cc: Some(net),
            commanded_ballast_cc: None,
        }
    }

    fn dive_of(n: u32, truth: &BuoyancyTerms) -> MeasuredDive {
        let mut glides = Vec::new();
        for k in 1..10 {
            let z = 60.0 * k as f64;
            glides.push(window(n, GlideDirection::Descent, z, -400.0, truth));
            glides.push(window(n, GlideDirection::Ascent, z, 150.0, truth));
        }
        MeasuredDive {
            dive: n,
            start_s: 0.0,
            end_s: 1.0,
            max_depth_m: 600.0,
            phases: Vec::new(),
            glides,
            through_water_m: None,
            dead_reckoning_coverage: 0.0,
            glide_bins: Vec::new(),
            glider_dead_reckoned_end: None,
            voltage_v: None,
        }
    }

    #[test]
    fn a_few_dives_find_a_trim_that_moved() {
        let config = BuoyancyTerms {
            trim_cc: 144.0,
            density_cc_per_kg_m3: 60.4,
            depth_cc_per_m: -0.236,
            ascent_trim_offset_cc: 0.0,
        };
        // The glider was re-ballasted: 70 cc heavier than its calibration, and its ascents
        // need 20 cc more than the flight model says.
        let truth = BuoyancyTerms {
            trim_cc: 74.0,
            ascent_trim_offset_cc: 20.0,
            ..config
        };
        let mut e = BuoyancyEstimate::new(BuoyancyPrior::default());
        let before = e.fit(config);
        // Without dives the configuration stands.
        assert!(
            (before.terms.trim_cc - config.trim_cc).abs() < 1e-9,
            "{before:?}"
        );
        assert!((before.terms.depth_cc_per_m - config.depth_cc_per_m).abs() < 1e-12);
        for n in 1..=5 {
            e.add_dive(&dive_of(n, &truth));
        }
        let fit = e.fit(config);
        assert!((fit.terms.trim_cc - 74.0).abs() < 5.0, "{fit:?}");
        assert!(
            (fit.terms.ascent_trim_offset_cc - 20.0).abs() < 5.0,
            "{fit:?}"
        );
        assert!((fit.terms.density_cc_per_kg_m3 - 60.4).abs() < 3.0);
        assert!(fit.trim_sigma_cc < before.trim_sigma_cc / 3.0);
        assert_eq!((fit.windows, fit.dives, fit.windows_with_ctd), (90, 5, 0));
    }

    #[test]
    fn a_window_the_model_cannot_explain_is_left_out() {
        let truth = BuoyancyTerms::default();
        let mut w = window(1, GlideDirection::Descent, 100.0, -300.0, &truth);
        w.net_buoyancy_cc = Some(40.0);
        assert!(trim_window(1, &w).is_none());
        w.net_buoyancy_cc = None;
        assert!(trim_window(1, &w).is_none());
        w.net_buoyancy_cc = Some(-250.0);
        assert!(trim_window(1, &w).is_some());
    }

    #[test]
    fn surface_times_and_ballasts_are_the_recent_medians() {
        let mut e = BuoyancyEstimate::new(BuoyancyPrior::default());
        e.add_surfacing(Some(800.0), Some(500.0));
        assert!(e.surface_time_s().is_none() && e.surface_ballast_cc().is_none());
        e.add_surfacing(Some(900.0), None);
        e.add_surfacing(Some(2000.0), Some(330.0));
        e.add_surfacing(Some(f64::NAN), Some(f64::NAN));
        assert_eq!(e.surface_time_s(), Some(900.0));
        assert_eq!(e.surface_ballast_cc(), Some(415.0));
        // Only the recent surfacings count: a routine changed mid-mission is followed.
        for _ in 0..5 {
            e.add_surfacing(Some(600.0), Some(320.0));
        }
        assert_eq!(e.surface_time_s(), Some(600.0));
        assert_eq!(e.surface_ballast_cc(), Some(320.0));
    }
}
