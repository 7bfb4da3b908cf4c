//! The current a glider has felt, separated into a slowly varying part and tides.
//!
//! Each cycle gives one observation: the mean current over the cycle from dead reckoning
//! against the GPS fix, less what the current field predicted along the same track (the
//! *residual*, what the field misses). On a tidal shelf one cycle's residual is mostly tide:
//! 0.2–0.5 m/s that reverses every six hours. Carried into the rest of the mission as if it
//! were permanent, it sends every forecast astray.
//!
//! So the residual is modelled per component (east, north) as a constant plus the two
//! strongest tidal constituents, M2 (12.42 h) and K1 (23.93 h), each averaged over the cycle it
//! was observed in:
//!
//! `r(t₀, t₁) = m + Σ_c [a_c · C_c(t₀, t₁) + b_c · S_c(t₀, t₁)] + ε`
//!
//! with `C_c`, `S_c` the means of `cos ω_c t` and `sin ω_c t` over the cycle. It is a Bayesian
//! linear regression: `m` has a prior around zero (the field is right until shown otherwise),
//! the tidal coefficients a prior of the configured tidal strength, `ε` the observation noise.
//! Older cycles count less (a memory of a few days), because the glider moves on and the
//! field's errors change with place. Until the cycles span a tidal period the data cannot tell
//! a mean from a tide, and the posterior says so: the mean stays near the field and its spread
//! stays large. Once they do, the fit separates them.
//!
//! The forecast of the rest of the mission uses the mean only (a tide averages out over the
//! mission); the heading for the next cycle uses the mean plus the tide predicted over that
//! cycle.

use crate::env::{Current, CurrentField};
use crate::geo::{GeoPoint, ned_between, offset_ned};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// A tidal constituent: name and period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constituent {
    pub name: &'static str,
    pub period_s: f64,
}

/// The principal lunar semi-diurnal and the luni-solar diurnal constituents: the strongest
/// semi-diurnal and diurnal tides on most shelves. S2 and N2 are too close to M2 to be told
/// apart over a few days of cycles, and are absorbed by it.
pub const CONSTITUENTS: [Constituent; 2] = [
    Constituent {
        name: "M2",
        period_s: 12.420_601_2 * 3600.0,
    },
    Constituent {
        name: "K1",
        period_s: 23.934_469_6 * 3600.0,
    },
];

const N: usize = 1 + 2 * CONSTITUENTS.len();

/// How much the model expects before seeing any cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurrentPrior {
    /// Spread of the field's mean error, m/s (per component).
    pub mean_sigma_mps: f64,
    /// Spread of each tidal coefficient, m/s (per component and constituent).
    pub tide_sigma_mps: f64,
    /// Noise of one cycle's observation (fix and dead-reckoning errors, eddies, inertial
    /// motion), m/s.
    pub noise_mps: f64,
    /// Time over which an old cycle's weight falls by e, s.
    pub memory_s: f64,
}

impl Default for CurrentPrior {
    fn default() -> Self {
        // Model currents are typically wrong by tenths of a m/s; shelf tides reach 0.2–0.5 m/s;
        // a GPS fix (10 m) over a 3 h cycle is 0.001 m/s but dead reckoning through the wrong
        // speed or heading is a few cm/s; a glider covers 20–30 km in three days.
        Self {
            mean_sigma_mps: 0.2,
            tide_sigma_mps: 0.15,
            noise_mps: 0.04,
            memory_s: 3.0 * 86_400.0,
        }
    }
}

/// One cycle's current: what dead reckoning against the fix showed, over a track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleCurrent {
    pub start_s: f64,
    pub end_s: f64,
    pub start: GeoPoint,
    pub end: GeoPoint,
    /// Deepest point of the cycle, m: the field is averaged from the surface to here.
    pub depth_m: f64,
    pub observed: Current,
}

/// Mean of the field over a cycle's track (a straight line in time and space) and from the
/// surface to `depth_m`: what the cycle's dead reckoning would have shown had the field been
/// right.
pub fn field_mean_over_cycle(
    field: &dyn CurrentField,
    start_s: f64,
    start: GeoPoint,
    end_s: f64,
    end: GeoPoint,
    depth_m: f64,
) -> Current {
    const ALONG: usize = 5;
    const DEPTHS: usize = 11;
    let (north_m, east_m) = ned_between(start, end);
    let (mut e, mut n) = (0.0, 0.0);
    for i in 0..ALONG {
        let f = (i as f64 + 0.5) / ALONG as f64;
        let p = offset_ned(start, north_m * f, east_m * f);
        let t = start_s + f * (end_s - start_s);
        for k in 0..DEPTHS {
            let z = depth_m.max(0.0) * k as f64 / (DEPTHS - 1) as f64;
            let c = field.current_at(t, z, p);
            e += c.east_mps;
            n += c.north_mps;
        }
    }
    let count = (ALONG * DEPTHS) as f64;
    Current {
        east_mps: e / count,
        north_mps: n / count,
    }
}

/// Cycles kept for the fit: beyond this, a cycle's weight is negligible at any usual memory.
const MAX_CYCLES: usize = 96;

/// The cycles seen, newest last.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CurrentHistory {
    pub cycles: Vec<CycleCurrent>,
}

/// A tidal constituent as fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TidalFit {
    pub name: String,
    pub period_h: f64,
    /// Amplitude of the eastward and northward tidal current, m/s.
    pub east_amplitude_mps: f64,
    pub north_amplitude_mps: f64,
}

/// What the cycles say about the current.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurrentFit {
    /// The slowly varying part of the residual: what the forecast adds to the field.
    pub mean_residual: Current,
    /// One standard deviation of each component of the mean, m/s.
    pub mean_sigma_mps: f64,
    pub tides: Vec<TidalFit>,
    /// Cycles used and the time they span, h.
    pub cycles: usize,
    pub span_h: f64,
    /// In words: which current is used and why.
    pub reason: String,
    coefficients: [[f64; N]; 2],
}

impl CurrentHistory {
    pub fn add(&mut self, cycle: CycleCurrent) {
        if !(cycle.end_s > cycle.start_s
            && cycle.depth_m.is_finite()
            && cycle.start.is_valid()
            && cycle.end.is_valid()
            && cycle.observed.east_mps.is_finite()
            && cycle.observed.north_mps.is_finite())
        {
            return;
        }
        self.cycles.push(cycle);
        if self.cycles.len() > MAX_CYCLES {
            self.cycles.remove(0);
        }
    }

    /// The newest cycle's observed current.
    pub fn last_observed(&self) -> Option<Current> {
        self.cycles.last().map(|c| c.observed)
    }

    /// The fit as seen at `now_s`, of what `field` misses.
    pub fn fit(&self, field: &dyn CurrentField, now_s: f64, prior: &CurrentPrior) -> CurrentFit {
        let mut precision = SMatrix::<f64, N, N>::zeros();
        precision[(0, 0)] = 1.0 / prior.mean_sigma_mps.powi(2);
        for k in 1..N {
            precision[(k, k)] = 1.0 / prior.tide_sigma_mps.powi(2);
        }
        let prior_precision = precision;
        let mut rhs = [SVector::<f64, N>::zeros(), SVector::<f64, N>::zeros()];
        let noise_var = prior.noise_mps.powi(2);
        let mut used = 0;
        let mut first = f64::INFINITY;
        let mut last = f64::NEG_INFINITY;
        for c in &self.cycles {
            let age_s = (now_s - c.end_s).max(0.0);
            let weight = (-age_s / prior.memory_s).exp();
            if weight < 1e-3 {
                continue;
            }
            let h = regressors(c.start_s, c.end_s);
            let f = field_mean_over_cycle(field, c.start_s, c.start, c.end_s, c.end, c.depth_m);
            let residual = Current {
                east_mps: c.observed.east_mps - f.east_mps,
                north_mps: c.observed.north_mps - f.north_mps,
            };
            precision += h * h.transpose() * (weight / noise_var);
            rhs[0] += h * (weight * residual.east_mps / noise_var);
            rhs[1] += h * (weight * residual.north_mps / noise_var);
            used += 1;
            first = first.min(c.start_s);
            last = last.max(c.end_s);
        }
        let covariance = precision
            .try_inverse()
            .unwrap_or_else(|| prior_precision.try_inverse().unwrap_or_default());
        let east = covariance * rhs[0];
        let north = covariance * rhs[1];
        let mut coefficients = [[0.0; N]; 2];
        for k in 0..N {
            coefficients[0][k] = east[k];
            coefficients[1][k] = north[k];
        }
        let mean_sigma_mps = covariance[(0, 0)].max(0.0).sqrt();
        let tides: Vec<TidalFit> = CONSTITUENTS
            .iter()
            .enumerate()
            .map(|(i, c)| TidalFit {
                name: c.name.into(),
                period_h: c.period_s / 3600.0,
                east_amplitude_mps: east[1 + 2 * i].hypot(east[2 + 2 * i]),
                north_amplitude_mps: north[1 + 2 * i].hypot(north[2 + 2 * i]),
            })
            .collect();
        let span_h = if used > 0 {
            (last - first) / 3600.0
        } else {
            0.0
        };
        let mean = Current {
            east_mps: east[0],
            north_mps: north[0],
        };
        let strongest = tides.iter().fold(0.0f64, |a, t| {
            a.max(t.east_amplitude_mps.hypot(t.north_amplitude_mps))
        });
        let reason = if used == 0 {
            "no cycle observed yet: the current field alone".to_string()
        } else if span_h < CONSTITUENTS[0].period_s / 3600.0 {
            format!(
                "{used} cycle(s) over {span_h:.1} h, less than a tidal period: the field is corrected by {:.2} m/s (±{mean_sigma_mps:.2}), part of what was seen, because a tide cannot yet be told from a mean",
                mean.speed_mps()
            )
        } else if strongest > 2.0 * prior.noise_mps {
            format!(
                "{used} cycles over {span_h:.1} h: a mean correction of {:.2} m/s (±{mean_sigma_mps:.2}) and a tide of up to {strongest:.2} m/s (M2 and K1 fitted); the forecast uses the mean, the next cycle's heading the mean plus the tide",
                mean.speed_mps()
            )
        } else {
            format!(
                "{used} cycles over {span_h:.1} h: a mean correction of {:.2} m/s (±{mean_sigma_mps:.2}); no tide stands out",
                mean.speed_mps()
            )
        };
        CurrentFit {
            mean_residual: mean,
            mean_sigma_mps,
            tides,
            cycles: used,
            span_h,
            reason,
            coefficients,
        }
    }
}

/// `[1, C_M2, S_M2, C_K1, S_K1]`: the regressors of a cycle from `t0` to `t1` (Unix s), the
/// means of cos and sin of each constituent's phase over the cycle.
fn regressors(t0: f64, t1: f64) -> SVector<f64, N> {
    let mut h = SVector::<f64, N>::zeros();
    h[0] = 1.0;
    for (i, c) in CONSTITUENTS.iter().enumerate() {
        let omega = std::f64::consts::TAU / c.period_s;
        // Phases from a fixed epoch, reduced first so that large Unix times keep precision.
        let p0 = (t0 % c.period_s) * omega;
        let p1 = p0 + (t1 - t0) * omega;
        let dp = p1 - p0;
        let (mc, ms) = if dp.abs() < 1e-9 {
            (p0.cos(), p0.sin())
        } else {
            ((p1.sin() - p0.sin()) / dp, (p0.cos() - p1.cos()) / dp)
        };
        h[1 + 2 * i] = mc;
        h[2 + 2 * i] = ms;
    }
    h
}

impl CurrentFit {
    /// The residual expected over an interval (Unix s): the mean plus the tide averaged over it.
    pub fn residual_over(&self, start_s: f64, end_s: f64) -> Current {
        let h = regressors(start_s, end_s.max(start_s));
        let dot = |c: &[f64; N]| (0..N).map(|k| c[k] * h[k]).sum::<f64>();
        Current {
            east_mps: dot(&self.coefficients[0]),
            north_mps: dot(&self.coefficients[1]),
        }
    }

    /// The tide alone averaged over an interval.
    pub fn tide_over(&self, start_s: f64, end_s: f64) -> Current {
        let r = self.residual_over(start_s, end_s);
        Current {
            east_mps: r.east_mps - self.mean_residual.east_mps,
            north_mps: r.north_mps - self.mean_residual.north_mps,
        }
    }
}

/// A field plus the tides a fit found, at every place the same: what the members of an
/// ensemble fly before their error is added.
pub struct WithFittedTide<'a> {
    pub field: &'a dyn CurrentField,
    pub fit: &'a CurrentFit,
}

impl CurrentField for WithFittedTide<'_> {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        self.field.current_at(time_s, depth_m, position) + self.fit.tide_over(time_s, time_s)
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.field.depth_levels_m()
    }

    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &crate::env::DepthWeights<'_>,
    ) -> Current {
        weights.plus_uniform(
            self.field.depth_mean_current(time_s, position, weights),
            self.fit.tide_over(time_s, time_s),
        )
    }

    fn describe(&self) -> String {
        format!("{} with the fitted tides", self.field.describe())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::analytic::UniformCurrent;

    static STILL: UniformCurrent = UniformCurrent(Current::ZERO);

    const HOUR: f64 = 3600.0;
    const T0: f64 = 1_700_000_000.0;

    /// A start 1.5 h before an M2 crest (a whole number of periods from the Unix epoch), so
    /// that a first 3 h cycle is centred on the peak of an eastward tide.
    fn start_before_crest() -> f64 {
        let p = CONSTITUENTS[0].period_s;
        (T0 / p).round() * p - 1.5 * HOUR
    }

    /// Cycles of `cycle_h` through a mean plus an M2 tide, as dead reckoning would see them.
    fn cycles(mean: Current, tide_mps: f64, n: usize, cycle_h: f64) -> CurrentHistory {
        let mut h = CurrentHistory::default();
        let omega = std::f64::consts::TAU / CONSTITUENTS[0].period_s;
        let t0 = start_before_crest();
        for i in 0..n {
            let (a, b) = (
                t0 + i as f64 * cycle_h * HOUR,
                t0 + (i + 1) as f64 * cycle_h * HOUR,
            );
            // The cycle mean of tide_mps · cos(ω t) eastward.
            let tide = tide_mps * ((omega * b).sin() - (omega * a).sin()) / (omega * (b - a));
            let c = Current {
                east_mps: mean.east_mps + tide,
                north_mps: mean.north_mps,
            };
            h.add(CycleCurrent {
                start_s: a,
                end_s: b,
                start: GeoPoint::new(50.0, -130.0),
                end: GeoPoint::new(50.01, -130.0),
                depth_m: 500.0,
                observed: c,
            });
        }
        h
    }

    #[test]
    fn a_tide_is_separated_from_the_mean_once_the_cycles_span_it() {
        let mean = Current {
            east_mps: 0.05,
            north_mps: -0.03,
        };
        let h = cycles(mean, 0.4, 16, 3.0);
        let last = h.cycles.last().unwrap().end_s;
        let fit = h.fit(&STILL, last, &CurrentPrior::default());
        assert!(
            (fit.mean_residual.east_mps - 0.05).abs() < 0.03,
            "{:?}",
            fit.mean_residual
        );
        assert!((fit.mean_residual.north_mps + 0.03).abs() < 0.02);
        let m2 = &fit.tides[0];
        assert!((m2.east_amplitude_mps - 0.4).abs() < 0.1, "{m2:?}");
        // The next cycle's tide is predicted, not carried over from the last one.
        let (a, b) = (last, last + 3.0 * HOUR);
        let omega = std::f64::consts::TAU / CONSTITUENTS[0].period_s;
        let truth = 0.4 * ((omega * b).sin() - (omega * a).sin()) / (omega * (b - a));
        let predicted = fit.tide_over(a, b).east_mps;
        assert!((predicted - truth).abs() < 0.08, "{predicted} vs {truth}");
        assert!(fit.reason.contains("tide"), "{}", fit.reason);
    }

    #[test]
    fn a_single_strong_tidal_cycle_is_not_taken_for_the_mean() {
        // One cycle at the peak of a 0.45 m/s tide over a true mean of zero.
        let h = cycles(Current::ZERO, 0.45, 1, 3.0);
        let seen = h.cycles[0].observed.east_mps;
        assert!(seen > 0.3, "{seen}");
        let fit = h.fit(&STILL, h.cycles[0].end_s, &CurrentPrior::default());
        assert!(
            fit.mean_residual.east_mps < 0.75 * seen,
            "{} of {seen}",
            fit.mean_residual.east_mps
        );
        assert!(fit.mean_sigma_mps > 0.08, "{}", fit.mean_sigma_mps);
        assert!(
            fit.reason.contains("less than a tidal period"),
            "{}",
            fit.reason
        );
    }

    #[test]
    fn a_steady_current_is_learned_without_a_tide() {
        let mean = Current {
            east_mps: 0.2,
            north_mps: 0.1,
        };
        let h = cycles(mean, 0.0, 12, 3.0);
        let fit = h.fit(
            &STILL,
            h.cycles.last().unwrap().end_s,
            &CurrentPrior::default(),
        );
        assert!((fit.mean_residual.east_mps - 0.2).abs() < 0.02, "{fit:?}");
        assert!((fit.mean_residual.north_mps - 0.1).abs() < 0.02);
        assert!(fit.tides.iter().all(|t| t.east_amplitude_mps < 0.05));
        assert!(fit.reason.contains("no tide"), "{}", fit.reason);
    }

    #[test]
    fn old_cycles_fade_and_bad_ones_are_dropped() {
        let mut h = cycles(
            Current {
                east_mps: 0.3,
                north_mps: 0.0,
            },
            0.0,
            8,
            3.0,
        );
        let end = h.cycles.last().unwrap().end_s;
        // A month later (ten memories) the old cycles say nothing.
        let fit = h.fit(&STILL, end + 30.0 * 86_400.0, &CurrentPrior::default());
        assert_eq!(fit.cycles, 0);
        assert_eq!(fit.mean_residual, Current::ZERO);
        let good = h.cycles[0];
        h.add(CycleCurrent {
            start_s: end,
            end_s: end,
            ..good
        });
        h.add(CycleCurrent {
            start_s: end,
            end_s: end + 100.0,
            observed: Current {
                east_mps: f64::NAN,
                north_mps: 0.0,
            },
            ..good
        });
        assert_eq!(h.cycles.len(), 8);
    }

    #[test]
    fn the_residual_is_what_the_field_misses() {
        let mean = Current {
            east_mps: 0.25,
            north_mps: 0.0,
        };
        let h = cycles(mean, 0.0, 12, 3.0);
        // A field that already has 0.2 m/s of it leaves 0.05 to correct.
        let field = UniformCurrent(Current {
            east_mps: 0.2,
            north_mps: 0.0,
        });
        let fit = h.fit(
            &field,
            h.cycles.last().unwrap().end_s,
            &CurrentPrior::default(),
        );
        assert!((fit.mean_residual.east_mps - 0.05).abs() < 0.01, "{fit:?}");
    }

    #[test]
    fn regressors_are_cycle_means() {
        let h = regressors(T0, T0 + 1.0);
        let omega = std::f64::consts::TAU / CONSTITUENTS[0].period_s;
        let p = (T0 % CONSTITUENTS[0].period_s) * omega;
        assert!((h[1] - p.cos()).abs() < 1e-3 && (h[2] - p.sin()).abs() < 1e-3);
        // Over a whole period the tide averages out.
        let full = regressors(T0, T0 + CONSTITUENTS[0].period_s);
        assert!(full[1].abs() < 1e-9 && full[2].abs() < 1e-9);
    }
}
