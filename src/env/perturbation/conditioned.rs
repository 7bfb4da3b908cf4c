//! A member's current error conditioned on what the glider measured.
//!
//! The error of a current field is taken as a bias `b` that holds everywhere (a model that is
//! wrong the same way over the mission's area, or no model at all), of prior spread `s`, plus
//! a correlated error `σ·ε(p)` ([`PerturbedCurrents`]). Each cycle's dead reckoning against its
//! fix measures the sum there and then (its observed current minus the field's mean over the
//! cycle), to within the observation's own noise `τ`. [`ConditionedCurrents`] is a conditional
//! simulation of that error model given the measurements: the member's own draw `b + σ·ε(p)`
//! plus, for each measurement `i`, the covariance `s² + σ²·ρ(p, pᵢ)` times a weight `αᵢ`, where
//! `α = (K + τ²I)⁻¹ (y − b − σ·ε(P) − η)`, `K` is the measurements' covariance and `η` the
//! member's draw of their noise. So what the cycles measured holds near where it was measured;
//! the part the measurements put down to the bias holds everywhere, and the rest relaxes, in
//! distance and time, into the member's own error with the error model's own correlation `ρ`
//! (exact for the value noise of [`PerturbedCurrents`]). Without measurements a member is its
//! bias draw plus its own error.

use super::{Cell, CurrentError, PerturbedCurrents, cells_correlation};
use crate::env::{Current, CurrentField};
use crate::geo::GeoPoint;
use nalgebra::{DMatrix, DVector};

/// The error a cycle measured, at the middle of its track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorObservation {
    pub time_s: f64,
    pub position: GeoPoint,
    /// Observed current minus the field's, m/s.
    pub error: Current,
}

/// What a member is conditioned on, the same for every member.
#[derive(Debug, Clone, Copy)]
pub struct Measurements<'m> {
    pub observations: &'m [ErrorObservation],
    /// One standard deviation of an observation's noise, m/s per component.
    pub noise_mps: f64,
    /// Prior spread of the bias, m/s per component.
    pub bias_sigma_mps: f64,
}

/// A member's standard normal draws: of the bias (east, north), and of each observation's
/// noise (east, north; missing ones count as 0).
#[derive(Debug, Clone, Copy)]
pub struct MemberDraws<'m> {
    pub bias: [f64; 2],
    pub noise: &'m [[f64; 2]],
}

/// A current field with a member's error conditioned on measurements.
pub struct ConditionedCurrents<'a> {
    pub free: PerturbedCurrents<'a>,
    /// The bias the member flies with, m/s.
    pub bias: Current,
    /// The measurements' lattice cells and their weights `σ²·α` (east, north).
    cells: Vec<Cell>,
    weights: Vec<[f64; 2]>,
}

impl<'a> ConditionedCurrents<'a> {
    /// `field` with member `seed`'s error (the lattice laid about `origin`), conditioned on
    /// `measured`.
    pub fn new(
        field: &'a dyn CurrentField,
        error: CurrentError,
        seed: u64,
        origin: GeoPoint,
        measured: &Measurements<'_>,
        draws: &MemberDraws<'_>,
    ) -> Self {
        let free = PerturbedCurrents::new(field, error, seed, origin);
        let s = measured.bias_sigma_mps;
        let own_bias = [s * draws.bias[0], s * draws.bias[1]];
        let mut cells = Vec::with_capacity(measured.observations.len());
        let mut kept = Vec::with_capacity(measured.observations.len());
        for (i, o) in measured.observations.iter().enumerate() {
            if let Some(c) = free.cell(o.time_s, o.position)
                && o.error.east_mps.is_finite()
                && o.error.north_mps.is_finite()
            {
                cells.push(c);
                kept.push(i);
            }
        }
        let n = cells.len();
        let (var, bias_var) = (error.sigma_mps.powi(2), s * s);
        let noise_var = measured.noise_mps.powi(2);
        let covariance = DMatrix::from_fn(n, n, |i, j| {
            bias_var
                + var * cells_correlation(cells[i], cells[j])
                + if i == j { noise_var } else { 0.0 }
        });
        let mut bias = own_bias;
        let weights = match covariance.cholesky().filter(|_| n > 0) {
            // Nothing to condition on, or nothing with any spread: the member's own draw.
            None => {
                cells.clear();
                Vec::new()
            }
            Some(chol) => {
                let innovation = |component: usize| {
                    DVector::from_fn(n, |k, _| {
                        let o = &measured.observations[kept[k]];
                        let own = free.error_at(o.time_s, o.position);
                        let eta = draws.noise.get(kept[k]).map_or(0.0, |d| d[component]);
                        let (y, e) = if component == 0 {
                            (o.error.east_mps, own.east_mps)
                        } else {
                            (o.error.north_mps, own.north_mps)
                        };
                        y - own_bias[component] - e - measured.noise_mps * eta
                    })
                };
                let alpha = [chol.solve(&innovation(0)), chol.solve(&innovation(1))];
                for c in 0..2 {
                    bias[c] += bias_var * alpha[c].sum();
                }
                (0..n)
                    .map(|k| [var * alpha[0][k], var * alpha[1][k]])
                    .collect()
            }
        };
        Self {
            free,
            bias: Current {
                east_mps: bias[0],
                north_mps: bias[1],
            },
            cells,
            weights,
        }
    }

    /// Measurements the member is conditioned on.
    pub fn observations(&self) -> usize {
        self.cells.len()
    }

    /// The member's error at a place and time, m/s.
    pub fn error_at(&self, time_s: f64, position: GeoPoint) -> Current {
        let mut e = self.free.error_at(time_s, position) + self.bias;
        if self.cells.is_empty() {
            return e;
        }
        let Some(here) = self.free.cell(time_s, position) else {
            return e;
        };
        for (c, w) in self.cells.iter().zip(&self.weights) {
            let rho = cells_correlation(here, *c);
            if rho != 0.0 {
                e.east_mps += rho * w[0];
                e.north_mps += rho * w[1];
            }
        }
        e
    }
}

impl CurrentField for ConditionedCurrents<'_> {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        self.free.field.current_at(time_s, depth_m, position) + self.error_at(time_s, position)
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.free.field.depth_levels_m()
    }

    /// The error is the same at every depth: the field's mean plus the error once.
    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &crate::env::DepthWeights<'_>,
    ) -> Current {
        weights.plus_uniform(
            self.free
                .field
                .depth_mean_current(time_s, position, weights),
            self.error_at(time_s, position),
        )
    }

    fn describe(&self) -> String {
        format!(
            "{} and a bias of ({:.3}, {:.3}) m/s, conditioned on {} measured errors",
            self.free.describe(),
            self.bias.east_mps,
            self.bias.north_mps,
            self.cells.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::analytic::still_water;
    use crate::geo::offset_ned;

    const ORIGIN: GeoPoint = GeoPoint::new(43.3, 7.6);
    const ERROR: CurrentError = CurrentError {
        sigma_mps: 0.1,
        length_m: 20_000.0,
        time_s: 86_400.0,
    };

    const NO_DRAWS: MemberDraws = MemberDraws {
        bias: [0.0; 2],
        noise: &[],
    };

    /// Exact measurements of an error without bias.
    fn exact(observations: &[ErrorObservation]) -> Measurements<'_> {
        Measurements {
            observations,
            noise_mps: 0.0,
            bias_sigma_mps: 0.0,
        }
    }

    fn observed(time_s: f64, position: GeoPoint, east_mps: f64) -> ErrorObservation {
        ErrorObservation {
            time_s,
            position,
            error: Current {
                east_mps,
                north_mps: -0.05,
            },
        }
    }

    /// Mean and spread of the members' east error at a place and time, and the correlation
    /// with the first observation.
    fn spread(members: &[ConditionedCurrents], at: (f64, GeoPoint)) -> (f64, f64) {
        let v: Vec<f64> = members
            .iter()
            .map(|c| c.error_at(at.0, at.1).east_mps)
            .collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        (mean, sd)
    }

    #[test]
    fn an_exact_measurement_holds_where_it_was_made_and_fades_away() {
        let water = still_water();
        let o = observed(1e6, ORIGIN, 0.15);
        let members: Vec<ConditionedCurrents> = (0..4000)
            .map(|m| ConditionedCurrents::new(&water, ERROR, m, ORIGIN, &exact(&[o]), &NO_DRAWS))
            .collect();
        for c in &members[..5] {
            let at = c.current_at(o.time_s, 30.0, o.position);
            assert!((at.east_mps - 0.15).abs() < 1e-12 && (at.north_mps + 0.05).abs() < 1e-12);
            assert_eq!(c.observations(), 1);
        }
        // Between: the mean is ρ × the measured error, the spread σ √(1 − ρ²).
        let at = (
            o.time_s + 0.4 * ERROR.time_s,
            offset_ned(ORIGIN, 0.0, 5_000.0),
        );
        let rho = members[0].free.correlation((o.time_s, o.position), at);
        assert!(rho > 0.2 && rho < 0.9, "{rho}");
        let (mean, sd) = spread(&members, at);
        assert!(
            (mean - rho * 0.15).abs() < 0.006,
            "{mean} against {}",
            rho * 0.15
        );
        let expected = ERROR.sigma_mps * (1.0 - rho * rho).sqrt();
        assert!((sd - expected).abs() < 0.006, "{sd} against {expected}");
        // Two correlation times later, the measurement is forgotten.
        let (mean, sd) = spread(&members, (o.time_s + 2.0 * ERROR.time_s, ORIGIN));
        assert!(
            mean.abs() < 0.006 && (sd - ERROR.sigma_mps).abs() < 0.006,
            "{mean} {sd}"
        );
    }

    #[test]
    fn noisy_measurements_weigh_by_their_noise_and_agree_with_their_average() {
        let water = still_water();
        // Three measurements close together, each good to σ: together they pin the error
        // about as well as one good to σ/√3, at the value they share.
        let obs: Vec<ErrorObservation> = (0..3)
            .map(|i| {
                observed(
                    1e6 + 600.0 * i as f64,
                    offset_ned(ORIGIN, 50.0 * i as f64, 0.0),
                    0.12,
                )
            })
            .collect();
        let draws = |m: u64| -> Vec<[f64; 2]> {
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(m);
            (0..3)
                .map(|_| {
                    let u1: f64 = 1.0 - rand::Rng::random::<f64>(&mut rng);
                    let u2: f64 = rand::Rng::random::<f64>(&mut rng);
                    let r = (-2.0 * u1.ln()).sqrt();
                    [
                        r * (std::f64::consts::TAU * u2).cos(),
                        r * (std::f64::consts::TAU * u2).sin(),
                    ]
                })
                .collect()
        };
        let members: Vec<ConditionedCurrents> = (0..4000)
            .map(|m| {
                let noise = draws(m);
                let measured = Measurements {
                    observations: &obs,
                    noise_mps: ERROR.sigma_mps,
                    bias_sigma_mps: 0.0,
                };
                let d = MemberDraws {
                    bias: [0.0; 2],
                    noise: &noise,
                };
                ConditionedCurrents::new(&water, ERROR, m, ORIGIN, &measured, &d)
            })
            .collect();
        let (mean, sd) = spread(&members, (obs[0].time_s, obs[0].position));
        // Posterior of one value seen 3 times with noise σ under a prior σ: mean 3/4 of it,
        // spread σ/2.
        assert!((mean - 0.75 * 0.12).abs() < 0.006, "{mean}");
        assert!((sd - 0.5 * ERROR.sigma_mps).abs() < 0.006, "{sd}");
        // Without measurements, or with NaN ones, the member's own error.
        let nan = observed(f64::NAN, ORIGIN, 0.1);
        let free = ConditionedCurrents::new(&water, ERROR, 9, ORIGIN, &exact(&[nan]), &NO_DRAWS);
        assert_eq!(free.observations(), 0);
        let at = offset_ned(ORIGIN, 3_000.0, 1_000.0);
        assert_eq!(free.error_at(1e6, at), free.free.error_at(1e6, at));
    }

    #[test]
    fn what_the_measurements_put_down_to_the_bias_holds_everywhere() {
        let water = still_water();
        // A bias of 0.2 m/s (prior spread 0.3) under an error of σ 0.1: eight cycles over a
        // day, all showing 0.2 m/s east, each to within 0.02 m/s.
        let obs: Vec<ErrorObservation> = (0..8)
            .map(|i| {
                observed(
                    1e6 + 10_800.0 * i as f64,
                    offset_ned(ORIGIN, 0.0, 3_000.0 * i as f64),
                    0.2,
                )
            })
            .collect();
        let measured = Measurements {
            observations: &obs,
            noise_mps: 0.02,
            bias_sigma_mps: 0.3,
        };
        let members: Vec<ConditionedCurrents> = (0..2000)
            .map(|m| {
                let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(m);
                let mut z = || {
                    let u1: f64 = 1.0 - rand::Rng::random::<f64>(&mut rng);
                    let u2: f64 = rand::Rng::random::<f64>(&mut rng);
                    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                };
                let bias = [z(), z()];
                let noise: Vec<[f64; 2]> = (0..8).map(|_| [z(), z()]).collect();
                ConditionedCurrents::new(
                    &water,
                    ERROR,
                    m,
                    ORIGIN,
                    &measured,
                    &MemberDraws {
                        bias,
                        noise: &noise,
                    },
                )
            })
            .collect();
        // Where measured, 0.2; a week later and 200 km away, the bias's share of it, with the
        // free error's spread on top of the bias's own.
        let (mean, sd) = spread(&members, (obs[7].time_s, obs[7].position));
        assert!((mean - 0.2).abs() < 0.01 && sd < 0.03, "{mean} {sd}");
        let far = (1e6 + 7.0 * 86_400.0, offset_ned(ORIGIN, -200_000.0, 0.0));
        let (mean, sd) = spread(&members, far);
        assert!(mean > 0.1 && mean < 0.2, "{mean}");
        assert!(
            sd > 0.9 * ERROR.sigma_mps && sd < 1.6 * ERROR.sigma_mps,
            "{sd}"
        );
        // Without measurements: the bias draw and the free error.
        let none = Measurements {
            observations: &[],
            ..measured
        };
        let c = ConditionedCurrents::new(
            &water,
            ERROR,
            3,
            ORIGIN,
            &none,
            &MemberDraws {
                bias: [1.0, -1.0],
                noise: &[],
            },
        );
        assert_eq!(
            c.bias,
            Current {
                east_mps: 0.3,
                north_mps: -0.3
            }
        );
        assert_eq!(
            c.error_at(far.0, far.1),
            c.free.error_at(far.0, far.1) + c.bias
        );
    }
}
