//! Seeded, correlated errors on a current field: one ensemble member's version of the ocean.
//!
//! A forecast current is wrong by tenths of a metre per second, and its errors are correlated
//! over tens of kilometres and a day or so. [`PerturbedCurrents`] adds to a field an error
//! `σ·(e, n)` whose two components are independent smooth random fields of unit variance in
//! (east, north, time), fixed by a seed: the same seed gives the same error, bit for bit.
//!
//! The random fields are value noise: independent standard normal values on a lattice whose
//! spacing is the correlation length (and time), blended between the 8 lattice corners around
//! a point with smoothstep weights `w(f) = f²(3 − 2f)`. A blend of independent values has a
//! variance `Π (w₀² + w₁²)` that dips between lattice points; dividing by its square root makes
//! the variance exactly 1 everywhere, so `σ` is the error's standard deviation at every place
//! and time. The correlation falls from 1 at zero lag to 0 beyond one lattice spacing. The
//! lattice values are drawn from a table of 4096 normal deviates by a hash of the lattice
//! indices and the seed, so a sample costs 16 hashes and no transcendental function. The error
//! is the same at every depth (forecast errors are mostly barotropic at the scales a glider
//! feels); positions are measured in a local frame about `origin`.

use super::{Current, CurrentField};
use crate::geo::{GeoPoint, LocalFrame};
use std::sync::OnceLock;

mod conditioned;
pub use conditioned::{ConditionedCurrents, ErrorObservation, Measurements, MemberDraws};

/// How wrong a current field is taken to be.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CurrentError {
    /// Standard deviation of each component, m/s.
    pub sigma_mps: f64,
    /// Distance over which the error stays correlated (the lattice spacing), m.
    pub length_m: f64,
    /// Time over which the error stays correlated, s.
    pub time_s: f64,
}

impl CurrentError {
    /// Refuses errors that make no field, naming the value.
    pub fn check(&self) -> Result<(), String> {
        if !(self.sigma_mps.is_finite() && (0.0..=5.0).contains(&self.sigma_mps)) {
            return Err(format!(
                "current error σ {} m/s: give 0 to 5 m/s",
                self.sigma_mps
            ));
        }
        if !(self.length_m.is_finite() && self.length_m >= 100.0) {
            return Err(format!(
                "correlation length {} m: give 100 m or more",
                self.length_m
            ));
        }
        if !(self.time_s.is_finite() && self.time_s >= 60.0) {
            return Err(format!(
                "correlation time {} s: give 60 s or more",
                self.time_s
            ));
        }
        Ok(())
    }
}

const TABLE_BITS: u32 = 12;

/// 4096 standard normal deviates (Box–Muller on a fixed splitmix64 stream), shuffled by the hash.
fn normal_table() -> &'static [f64; 1 << TABLE_BITS] {
    static TABLE: OnceLock<[f64; 1 << TABLE_BITS]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        let mut uniform = || {
            state = splitmix64(state);
            // 53 random bits in (0, 1]: never 0, so the logarithm is finite.
            ((state >> 11) as f64 + 1.0) / (1u64 << 53) as f64
        };
        let mut t = [0.0; 1 << TABLE_BITS];
        for pair in t.chunks_mut(2) {
            let (u1, u2) = (uniform(), uniform());
            let r = (-2.0 * u1.ln()).sqrt();
            let a = std::f64::consts::TAU * u2;
            pair[0] = r * a.cos();
            pair[1] = r * a.sin();
        }
        // The sample's own mean and spread are removed, so the table is exactly N(0, 1) in its
        // first two moments.
        let mean = t.iter().sum::<f64>() / t.len() as f64;
        let sd = (t.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / t.len() as f64).sqrt();
        for x in &mut t {
            *x = (*x - mean) / sd;
        }
        t
    })
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The lattice value at (i, j, k) of component `c` for `seed`.
fn lattice(seed: u64, c: u64, i: i64, j: i64, k: i64) -> f64 {
    let h = splitmix64(
        seed ^ splitmix64(
            (i as u64).wrapping_mul(0x9E37_79B9)
                ^ (j as u64).wrapping_mul(0x85EB_CA6B).rotate_left(21)
                ^ (k as u64).wrapping_mul(0xC2B2_AE35).rotate_left(42)
                ^ c.wrapping_mul(0x27D4_EB2F_1656_67C5),
        ),
    );
    normal_table()[(h >> (64 - TABLE_BITS)) as usize]
}

fn smoothstep(f: f64) -> f64 {
    f * f * (3.0 - 2.0 * f)
}

/// The correlation of value noise between two lattice cells with their blend weights (see
/// [`PerturbedCurrents::correlation`]).
pub(crate) fn cells_correlation(a: Cell, b: Cell) -> f64 {
    let ((ia, wa), (ib, wb)) = (a, b);
    let mut rho = 1.0;
    for d in 0..3 {
        let mut shared = 0.0;
        for (u, &x) in wa[d].iter().enumerate() {
            for (v, &y) in wb[d].iter().enumerate() {
                if ia[d] + u as i64 == ib[d] + v as i64 {
                    shared += x * y;
                }
            }
        }
        let norm = |w: [f64; 2]| (w[0] * w[0] + w[1] * w[1]).sqrt();
        rho *= shared / (norm(wa[d]) * norm(wb[d]));
    }
    rho
}

/// A lattice cell (east, north, time indices) and its corners' blend weights.
pub(crate) type Cell = ([i64; 3], [[f64; 2]; 3]);

/// A current field with a member's correlated error added.
pub struct PerturbedCurrents<'a> {
    pub field: &'a dyn CurrentField,
    pub error: CurrentError,
    pub seed: u64,
    frame: LocalFrame,
}

impl<'a> PerturbedCurrents<'a> {
    /// `field` with the error of member `seed`, positions measured from `origin`. The error must
    /// pass [`CurrentError::check`].
    pub fn new(
        field: &'a dyn CurrentField,
        error: CurrentError,
        seed: u64,
        origin: GeoPoint,
    ) -> Self {
        Self {
            field,
            error,
            seed,
            frame: LocalFrame::new(origin),
        }
    }

    /// The lattice cell of a place and time (east, north, time) and the blend weights of its
    /// two corners in each; `None` for a place or time that is not finite.
    pub(crate) fn cell(&self, time_s: f64, position: GeoPoint) -> Option<Cell> {
        let (n, e) = self.frame.to_ned(position);
        let (x, y, t) = (
            e / self.error.length_m,
            n / self.error.length_m,
            time_s / self.error.time_s,
        );
        if !(x.is_finite() && y.is_finite() && t.is_finite()) {
            return None;
        }
        let (i, j, k) = (x.floor(), y.floor(), t.floor());
        let w = |f: f64| {
            let s = smoothstep(f);
            [1.0 - s, s]
        };
        Some((
            [i as i64, j as i64, k as i64],
            [w(x - i), w(y - j), w(t - k)],
        ))
    }

    /// The correlation of the error between two places and times: the blends share lattice
    /// values only where their cells touch, so it is the product over east, north and time of
    /// the shared corners' weight products, over the two blends' norms. 1 at zero lag, 0 one
    /// lattice spacing (or more) apart.
    pub fn correlation(&self, a: (f64, GeoPoint), b: (f64, GeoPoint)) -> f64 {
        match (self.cell(a.0, a.1), self.cell(b.0, b.1)) {
            (Some(a), Some(b)) => cells_correlation(a, b),
            _ => 0.0,
        }
    }

    /// The error alone at a place and time, m/s.
    pub fn error_at(&self, time_s: f64, position: GeoPoint) -> Current {
        let Some(([i, j, k], [ax, ay, at])) = self.cell(time_s, position) else {
            return Current::ZERO;
        };
        let mut sum = [0.0; 2];
        for (di, &a) in ax.iter().enumerate() {
            for (dj, &b) in ay.iter().enumerate() {
                for (dk, &c) in at.iter().enumerate() {
                    let w = a * b * c;
                    let (ii, jj, kk) = (i + di as i64, j + dj as i64, k + dk as i64);
                    sum[0] += w * lattice(self.seed, 0, ii, jj, kk);
                    sum[1] += w * lattice(self.seed, 1, ii, jj, kk);
                }
            }
        }
        let var = |a: [f64; 2]| a[0] * a[0] + a[1] * a[1];
        let scale = self.error.sigma_mps / (var(ax) * var(ay) * var(at)).sqrt();
        Current {
            east_mps: sum[0] * scale,
            north_mps: sum[1] * scale,
        }
    }
}

impl CurrentField for PerturbedCurrents<'_> {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        self.field.current_at(time_s, depth_m, position) + self.error_at(time_s, position)
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.field.depth_levels_m()
    }

    /// The error is the same at every depth: the field's mean plus the error once.
    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &crate::env::DepthWeights<'_>,
    ) -> Current {
        weights.plus_uniform(
            self.field.depth_mean_current(time_s, position, weights),
            self.error_at(time_s, position),
        )
    }

    fn describe(&self) -> String {
        format!(
            "{} + correlated error σ {:.3} m/s over {:.0} km and {:.1} h (member {})",
            self.field.describe(),
            self.error.sigma_mps,
            self.error.length_m / 1000.0,
            self.error.time_s / 3600.0,
            self.seed
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::analytic::still_water;
    use crate::geo::destination;

    const ORIGIN: GeoPoint = GeoPoint::new(43.3, 7.6);
    const ERROR: CurrentError = CurrentError {
        sigma_mps: 0.1,
        length_m: 20_000.0,
        time_s: 86_400.0,
    };

    /// Samples of the error of members 0..members at random places and times (seeded).
    fn samples(members: u64, per_member: usize) -> Vec<Current> {
        let water = still_water();
        let mut state = 7u64;
        let mut u = || {
            state = splitmix64(state);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out = Vec::new();
        for m in 0..members {
            let p = PerturbedCurrents::new(&water, ERROR, m, ORIGIN);
            for _ in 0..per_member {
                let at = destination(ORIGIN, 360.0 * u(), 200_000.0 * u());
                out.push(p.current_at(1.7e9 + 30.0 * 86_400.0 * u(), 50.0, at));
            }
        }
        out
    }

    #[test]
    fn the_error_has_the_stated_spread_everywhere() {
        let s = samples(200, 50);
        for c in [
            s.iter().map(|c| c.east_mps).collect::<Vec<_>>(),
            s.iter().map(|c| c.north_mps).collect(),
        ] {
            let mean = c.iter().sum::<f64>() / c.len() as f64;
            let sd = (c.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / c.len() as f64).sqrt();
            assert!(mean.abs() < 0.005, "mean {mean}");
            assert!((sd - ERROR.sigma_mps).abs() < 0.005, "sd {sd}");
        }
        // Halfway between lattice points the spread is the same (the blend is normalised).
        let water = still_water();
        let mid: Vec<f64> = (0..4000)
            .map(|m| {
                let p = PerturbedCurrents::new(&water, ERROR, m, ORIGIN);
                let at = crate::geo::offset_ned(ORIGIN, 10_000.0, 10_000.0);
                p.error_at(0.5 * ERROR.time_s, at).east_mps
            })
            .collect();
        let sd = (mid.iter().map(|x| x * x).sum::<f64>() / mid.len() as f64).sqrt();
        assert!((sd - ERROR.sigma_mps).abs() < 0.006, "sd halfway {sd}");
    }

    #[test]
    fn nearby_errors_are_correlated_and_distant_ones_are_not() {
        let water = still_water();
        let corr = |dn_m: f64, dt_s: f64| {
            let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
            for m in 0..3000 {
                let p = PerturbedCurrents::new(&water, ERROR, m, ORIGIN);
                let start = crate::geo::offset_ned(ORIGIN, 3_000.0 * (m % 7) as f64, 0.0);
                let a = p.error_at(1e5, start).east_mps;
                let b = p
                    .error_at(1e5 + dt_s, crate::geo::offset_ned(start, dn_m, 0.0))
                    .east_mps;
                sab += a * b;
                saa += a * a;
                sbb += b * b;
            }
            sab / (saa * sbb).sqrt()
        };
        assert!(corr(2_000.0, 0.0) > 0.9, "{}", corr(2_000.0, 0.0));
        assert!(corr(0.0, 3_600.0) > 0.9, "{}", corr(0.0, 3_600.0));
        assert!(corr(60_000.0, 0.0).abs() < 0.1, "{}", corr(60_000.0, 0.0));
        assert!(corr(0.0, 5.0 * 86_400.0).abs() < 0.1);
    }

    #[test]
    fn the_correlation_is_the_members_own() {
        // The exact correlation against the one measured over many members.
        let water = still_water();
        let a = (1e5, crate::geo::offset_ned(ORIGIN, 4_000.0, -3_000.0));
        for (dn_m, dt_s) in [
            (0.0, 0.0),
            (6_000.0, 0.0),
            (0.0, 30_000.0),
            (9_000.0, 20_000.0),
        ] {
            let b = (a.0 + dt_s, crate::geo::offset_ned(a.1, dn_m, 0.0));
            let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
            for m in 0..20_000 {
                let p = PerturbedCurrents::new(&water, ERROR, m, ORIGIN);
                let (x, y) = (p.error_at(a.0, a.1).east_mps, p.error_at(b.0, b.1).east_mps);
                sab += x * y;
                saa += x * x;
                sbb += y * y;
            }
            let measured = sab / (saa * sbb).sqrt();
            let exact = PerturbedCurrents::new(&water, ERROR, 0, ORIGIN).correlation(a, b);
            assert!(
                (measured - exact).abs() < 0.03,
                "{dn_m} m, {dt_s} s: {measured} against {exact}"
            );
        }
        let p = PerturbedCurrents::new(&water, ERROR, 0, ORIGIN);
        assert_eq!(p.correlation(a, (a.0 + 2.0 * ERROR.time_s, a.1)), 0.0);
        assert_eq!(p.correlation(a, (f64::NAN, a.1)), 0.0);
    }

    #[test]
    fn a_member_is_its_seed_and_adds_to_the_field() {
        let field = crate::env::analytic::UniformCurrent::new(0.2, -0.1);
        let at = crate::geo::offset_ned(ORIGIN, 5_000.0, -7_000.0);
        let a = PerturbedCurrents::new(&field, ERROR, 3, ORIGIN);
        let b = PerturbedCurrents::new(&field, ERROR, 3, ORIGIN);
        let c = PerturbedCurrents::new(&field, ERROR, 4, ORIGIN);
        let (x, y, z) = (
            a.current_at(1e6, 10.0, at),
            b.current_at(1e6, 10.0, at),
            c.current_at(1e6, 10.0, at),
        );
        assert_eq!(x, y);
        assert_ne!(x, z);
        let d = a.error_at(1e6, at);
        assert_eq!(x.east_mps, 0.2 + d.east_mps);
        assert_eq!(x.north_mps, -0.1 + d.north_mps);
        // No error at all with σ = 0; NaN places give the field itself, not NaN.
        let none = PerturbedCurrents::new(
            &field,
            CurrentError {
                sigma_mps: 0.0,
                ..ERROR
            },
            3,
            ORIGIN,
        );
        assert_eq!(none.current_at(1e6, 10.0, at), field.0);
        let nan = a.current_at(f64::NAN, 10.0, at);
        assert_eq!(nan, field.0);
        assert!(a.describe().contains("member 3"));
    }

    #[test]
    fn errors_that_make_no_field_are_refused() {
        for (e, says) in [
            (
                CurrentError {
                    sigma_mps: -0.1,
                    ..ERROR
                },
                "σ",
            ),
            (
                CurrentError {
                    sigma_mps: f64::NAN,
                    ..ERROR
                },
                "σ",
            ),
            (
                CurrentError {
                    length_m: 10.0,
                    ..ERROR
                },
                "length",
            ),
            (
                CurrentError {
                    time_s: f64::INFINITY,
                    ..ERROR
                },
                "time",
            ),
        ] {
            assert!(e.check().unwrap_err().contains(says));
        }
        assert!(ERROR.check().is_ok());
    }
}
