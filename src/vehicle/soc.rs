//! State of charge from battery voltage.
//!
//! Many gliders (the SeaExplorer among them) log only their battery voltage. Voltage is a poor
//! gauge: it is read to 0.1 V, it sags under load (about 1 V while the pump runs at depth) and
//! with cold, and on a primary-lithium pack it hardly moves until the end. A pack's
//! [`VoltageCurve`] turns a reading taken in a quiet phase (steady glide or at the surface) into
//! a state of charge *with its uncertainty*: the reading's spread times the local slope of the
//! curve. Where the curve is steep (a rechargeable pack near full) one reading says a lot;
//! where it is flat (a primary pack mid-life) it says almost nothing, and the supervision model
//! weighs it accordingly.

use serde::{Deserialize, Serialize};

/// State of charge against voltage for one pack, under a glider's typical light load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VoltageCurve {
    /// `[voltage V, state of charge %]` points, voltage strictly ascending, charge
    /// non-decreasing.
    pub points: Vec<[f64; 2]>,
    /// Spread of one reading about the curve (resolution, load, temperature), V.
    pub noise_v: f64,
    /// Where the curve comes from, or how it was fitted (`[estimate]` where it is one).
    pub source: String,
}

/// A state of charge read from a voltage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChargeReading {
    /// Best estimate, percent of the full pack.
    pub percent: f64,
    /// One standard deviation, percent.
    pub sigma_percent: f64,
    /// The voltage was outside the curve and the charge is held at its end.
    pub outside_curve: bool,
}

/// A one-reading uncertainty never beyond this: a voltage on a flat curve says "somewhere
/// between empty and full", not more.
const MAX_SIGMA_PERCENT: f64 = 50.0;

impl VoltageCurve {
    /// Checks the points and the noise; the message names what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        if self.points.len() < 2 {
            return Err("a voltage curve needs at least two [voltage, percent] points".into());
        }
        for (i, [v, soc]) in self.points.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(format!(
                    "voltage curve point {i}: voltage {v} must be positive"
                ));
            }
            if !(soc.is_finite() && (0.0..=100.0).contains(soc)) {
                return Err(format!(
                    "voltage curve point {i}: state of charge {soc} must be 0..100 %"
                ));
            }
        }
        for (i, w) in self.points.windows(2).enumerate() {
            if w[1][0] <= w[0][0] {
                return Err(format!(
                    "voltage curve points {i} and {}: voltages must be strictly ascending",
                    i + 1
                ));
            }
            if w[1][1] < w[0][1] {
                return Err(format!(
                    "voltage curve points {i} and {}: the charge must not fall as the voltage rises",
                    i + 1
                ));
            }
        }
        if self.points[self.points.len() - 1][1] <= self.points[0][1] {
            return Err("a voltage curve must span more than one state of charge".into());
        }
        if !(self.noise_v.is_finite() && self.noise_v > 0.0) {
            return Err(format!(
                "voltage curve noise_v must be a positive voltage, got {}",
                self.noise_v
            ));
        }
        Ok(())
    }

    /// Slope of the charge against voltage (% per V) on segment `i`.
    fn slope(&self, i: usize) -> f64 {
        let ([v0, s0], [v1, s1]) = (self.points[i], self.points[i + 1]);
        (s1 - s0) / (v1 - v0)
    }

    /// The state of charge at a voltage, with the uncertainty of one reading. `None` for a
    /// voltage that is not a number or not positive.
    pub fn charge_at(&self, voltage_v: f64) -> Option<ChargeReading> {
        if !(voltage_v.is_finite() && voltage_v > 0.0) {
            return None;
        }
        let n = self.points.len();
        let (lo, hi) = (self.points[0][0], self.points[n - 1][0]);
        // The segment holding the voltage (the end ones outside the curve).
        let i = self
            .points
            .partition_point(|p| p[0] <= voltage_v)
            .clamp(1, n - 1)
            - 1;
        let v = voltage_v.clamp(lo, hi);
        let ([v0, s0], [v1, s1]) = (self.points[i], self.points[i + 1]);
        let percent = s0 + (s1 - s0) * (v - v0) / (v1 - v0);
        // Near a knee the neighbouring segment's slope matters as much: take the steeper.
        let mut slope = self.slope(i);
        let near = 0.5 * self.noise_v;
        if i > 0 && v - v0 < near {
            slope = slope.max(self.slope(i - 1));
        }
        if i + 2 < n && v1 - v < near {
            slope = slope.max(self.slope(i + 1));
        }
        Some(ChargeReading {
            percent,
            sigma_percent: (slope * self.noise_v).min(MAX_SIGMA_PERCENT),
            outside_curve: voltage_v < lo || voltage_v > hi,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> VoltageCurve {
        VoltageCurve {
            points: vec![[21.0, 0.0], [25.0, 20.0], [28.0, 80.0], [29.0, 100.0]],
            noise_v: 0.1,
            source: "test".into(),
        }
    }

    #[test]
    fn interpolates_with_the_local_slope_as_uncertainty() {
        let c = curve();
        c.validate().unwrap();
        let r = c.charge_at(26.5).unwrap();
        assert!((r.percent - 50.0).abs() < 1e-9, "{r:?}");
        // 60 % over 3 V is 20 %/V: a 0.1 V reading is good to 2 %.
        assert!((r.sigma_percent - 2.0).abs() < 1e-9);
        let flat = c.charge_at(23.0).unwrap();
        assert!((flat.percent - 10.0).abs() < 1e-9);
        assert!((flat.sigma_percent - 0.5).abs() < 1e-9);
        assert!(!r.outside_curve && !flat.outside_curve);
    }

    #[test]
    fn readings_beyond_the_curve_are_held_at_its_ends() {
        let c = curve();
        let high = c.charge_at(30.0).unwrap();
        assert_eq!(high.percent, 100.0);
        assert!(high.outside_curve);
        let low = c.charge_at(18.0).unwrap();
        assert_eq!(low.percent, 0.0);
        assert!(c.charge_at(f64::NAN).is_none() && c.charge_at(-3.0).is_none());
    }

    #[test]
    fn a_flat_curve_says_little() {
        let flat = VoltageCurve {
            points: vec![[24.0, 0.0], [25.0, 10.0], [25.2, 90.0], [25.3, 100.0]],
            noise_v: 0.1,
            source: "test".into(),
        };
        flat.validate().unwrap();
        let r = flat.charge_at(25.1).unwrap();
        assert!(r.sigma_percent >= 40.0, "{r:?}");
        assert!(r.sigma_percent <= MAX_SIGMA_PERCENT);
    }

    #[test]
    fn bad_curves_are_refused_with_the_reason() {
        let mut c = curve();
        c.points.swap(1, 2);
        assert!(c.validate().unwrap_err().contains("ascending"));
        let mut c = curve();
        c.noise_v = 0.0;
        assert!(c.validate().unwrap_err().contains("noise_v"));
        let mut c = curve();
        c.points[3][1] = 120.0;
        assert!(c.validate().unwrap_err().contains("0..100"));
        let c = VoltageCurve {
            points: vec![[1.0, 50.0]],
            noise_v: 0.1,
            source: String::new(),
        };
        assert!(c.validate().is_err());
    }
}
