//! What the battery readings of a mission say about the glider's consumption.
//!
//! Each reading (energy used, a battery percent, or a voltage through the pack's
//! [`VoltageCurve`](crate::vehicle::soc::VoltageCurve)) is a noisy observation of the energy
//! used since the pack was full. The model explains it as
//!
//! `used(t) = E₀ + k · P(t) + ε`
//!
//! with `E₀` the energy already used at launch, `P(t)` what the uncorrected model predicts the
//! glider used from launch to `t`, `k` the consumption factor (the glider's appetite against the
//! model's) and `ε` the reading's error (quantisation, gauge noise, voltage sag). `[E₀, k]` is
//! estimated by Bayesian linear regression (a Kalman filter on a static state): the prior is the
//! plan's initial charge and the configured factor 1 with a stated spread, and every reading
//! updates both. Readings are compared with the accumulated prediction rather than with each
//! other, so the quantisation of one reading never becomes a cycle's "consumption": a coarse
//! gauge moves the estimate little, and the spread of the factor can only shrink as readings
//! accumulate.

use serde::{Deserialize, Serialize};

/// The consumption factor is kept within this range whatever the readings say: a glider using
/// a fifth or five times what its model predicts has a fault to look at, not a calibration to
/// apply.
pub const FACTOR_RANGE: (f64, f64) = (0.2, 5.0);

/// The prior of the consumption estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsumptionPrior {
    /// One standard deviation of the factor before any reading (the configuration's factor is 1).
    pub factor_sigma: f64,
    /// One standard deviation of the charge at launch, percent of the pack.
    pub initial_charge_sigma_percent: f64,
}

impl Default for ConsumptionPrior {
    fn default() -> Self {
        // A glider's measured consumption differs from its datasheet model by tens of percent
        // (sensor duty cycles, pump efficiency, temperature); the charge at launch is known to a
        // few percent from the pre-deployment check.
        Self {
            factor_sigma: 0.25,
            initial_charge_sigma_percent: 5.0,
        }
    }
}

/// What a surfacing said about the battery, turned into energy used since full.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyReading {
    /// Energy used since the pack was full, J.
    pub used_j: f64,
    /// One standard deviation of the reading, J.
    pub sigma_j: f64,
    /// `energy`, `percent`, `voltage` or `launch`.
    pub source: ReadingSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReadingSource {
    /// The glider's own energy counter.
    Energy,
    /// A battery percent.
    Percent,
    /// A voltage through the pack's curve.
    Voltage,
    /// The plan's charge at launch (no reading).
    Launch,
}

/// Gauge noise of a battery percent or energy counter beyond its quantisation, percent of the
/// pack: what makes two readings of the same charge differ.
pub const GAUGE_NOISE_PERCENT: f64 = 0.1;

impl EnergyReading {
    /// A reading of energy used (Wh of a pack of `capacity_j`), with the counter's noise unless
    /// the glider states it.
    pub fn from_energy(used_wh: f64, sigma_wh: Option<f64>, capacity_j: f64) -> Self {
        Self {
            used_j: used_wh * 3600.0,
            sigma_j: sigma_wh
                .map(|s| s * 3600.0)
                .unwrap_or(GAUGE_NOISE_PERCENT / 100.0 * capacity_j),
            source: ReadingSource::Energy,
        }
    }

    /// A battery percent. `step` is the gauge's quantisation (percent); without it, the
    /// coarsest of 1, 0.5, 0.1 and 0.01 % that the value is a multiple of.
    pub fn from_percent(percent: f64, step: Option<f64>, capacity_j: f64) -> Self {
        let step = step.unwrap_or_else(|| quantisation_of(percent));
        let sigma_percent = (step * step / 12.0 + GAUGE_NOISE_PERCENT.powi(2)).sqrt();
        Self {
            used_j: capacity_j * (1.0 - percent / 100.0),
            sigma_j: capacity_j * sigma_percent / 100.0,
            source: ReadingSource::Percent,
        }
    }

    /// A charge read from a voltage (see [`crate::vehicle::soc`]).
    pub fn from_charge(percent: f64, sigma_percent: f64, capacity_j: f64) -> Self {
        Self {
            used_j: capacity_j * (1.0 - percent / 100.0),
            sigma_j: capacity_j * sigma_percent.max(GAUGE_NOISE_PERCENT) / 100.0,
            source: ReadingSource::Voltage,
        }
    }

    /// The battery in a percent of `capacity_j`.
    pub fn percent_left(&self, capacity_j: f64) -> f64 {
        100.0 * (1.0 - self.used_j / capacity_j)
    }
}

/// The coarsest usual gauge step a reported percent is a multiple of.
fn quantisation_of(percent: f64) -> f64 {
    for step in [1.0, 0.5, 0.1, 0.01] {
        let k = percent / step;
        if (k - k.round()).abs() < 1e-6 {
            return step;
        }
    }
    0.0
}

/// The posterior of `[E₀, k]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsumptionEstimate {
    /// Energy used at launch, J (posterior mean).
    pub initial_used_j: f64,
    /// The consumption factor (posterior mean, not yet held within [`FACTOR_RANGE`]).
    pub factor_mean: f64,
    /// Covariance of `[E₀ (J), k]`.
    pub covariance: [[f64; 2]; 2],
    /// What the uncorrected model predicts the glider used from launch to the last fix, J.
    pub predicted_since_launch_j: f64,
    /// Readings taken in.
    pub readings: u32,
    /// Cycles whose predicted consumption has been added.
    pub cycles: u32,
}

impl ConsumptionEstimate {
    /// The prior for a pack of `capacity_j` of which `initial_used_j` is used at launch.
    pub fn prior(initial_used_j: f64, capacity_j: f64, prior: &ConsumptionPrior) -> Self {
        let s0 = prior.initial_charge_sigma_percent / 100.0 * capacity_j;
        Self {
            initial_used_j,
            factor_mean: 1.0,
            covariance: [[s0 * s0, 0.0], [0.0, prior.factor_sigma.powi(2)]],
            predicted_since_launch_j: 0.0,
            readings: 0,
            cycles: 0,
        }
    }

    /// The factor the forecast flies with, held within [`FACTOR_RANGE`].
    pub fn factor(&self) -> f64 {
        self.factor_mean.clamp(FACTOR_RANGE.0, FACTOR_RANGE.1)
    }

    /// One standard deviation of the factor.
    pub fn factor_sigma(&self) -> f64 {
        self.covariance[1][1].max(0.0).sqrt()
    }

    /// The energy used by now (the last fix): mean and one standard deviation, J.
    pub fn used_now_j(&self) -> (f64, f64) {
        let p = self.predicted_since_launch_j;
        let c = &self.covariance;
        let var = c[0][0] + 2.0 * p * c[0][1] + p * p * c[1][1];
        (self.initial_used_j + self.factor() * p, var.max(0.0).sqrt())
    }

    /// Adds what the model predicts the glider used over one more cycle (J, factor 1).
    pub fn add_predicted(&mut self, predicted_j: f64) {
        if predicted_j.is_finite() && predicted_j > 0.0 {
            self.predicted_since_launch_j += predicted_j;
            self.cycles += 1;
        }
    }

    /// Takes in a reading at the last fix. A reading that is not a number, or whose spread is
    /// not positive, changes nothing.
    pub fn observe(&mut self, reading: &EnergyReading) {
        let (y, s) = (reading.used_j, reading.sigma_j);
        if !(y.is_finite() && s.is_finite() && s > 0.0) {
            return;
        }
        // h = [1, P]: the reading is E₀ + k·P plus noise.
        let h = [1.0, self.predicted_since_launch_j];
        let c = self.covariance;
        let ch = [
            c[0][0] * h[0] + c[0][1] * h[1],
            c[1][0] * h[0] + c[1][1] * h[1],
        ];
        let innovation_var = h[0] * ch[0] + h[1] * ch[1] + s * s;
        let gain = [ch[0] / innovation_var, ch[1] / innovation_var];
        let predicted = self.initial_used_j + self.factor_mean * h[1];
        let innovation = y - predicted;
        self.initial_used_j += gain[0] * innovation;
        self.factor_mean += gain[1] * innovation;
        // Joseph-free form is enough here: the state is two static numbers and the update is
        // symmetric by construction; it is re-symmetrised against rounding.
        let mut next = [[0.0; 2]; 2];
        for (i, row) in next.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = c[i][j] - gain[i] * ch[j];
            }
        }
        let off = 0.5 * (next[0][1] + next[1][0]);
        next[0][1] = off;
        next[1][0] = off;
        next[0][0] = next[0][0].max(0.0);
        next[1][1] = next[1][1].max(0.0);
        self.covariance = next;
        self.readings += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAPACITY_J: f64 = 3000.0 * 3600.0;

    fn prior() -> ConsumptionEstimate {
        ConsumptionEstimate::prior(0.0, CAPACITY_J, &ConsumptionPrior::default())
    }

    #[test]
    fn exact_readings_recover_the_factor() {
        let mut e = prior();
        e.observe(&EnergyReading::from_energy(0.0, None, CAPACITY_J));
        let per_cycle_j = 15.0 * 3600.0;
        for i in 1..=10 {
            e.add_predicted(per_cycle_j);
            let used_wh = 1.3 * 15.0 * i as f64;
            e.observe(&EnergyReading::from_energy(used_wh, None, CAPACITY_J));
        }
        assert!((e.factor() - 1.3).abs() < 0.01, "{e:?}");
        assert!(e.factor_sigma() < 0.03);
        let (used, sigma) = e.used_now_j();
        assert!((used / 3600.0 - 195.0).abs() < 1.0 && sigma / 3600.0 < 3.0);
    }

    #[test]
    fn one_coarse_reading_moves_the_factor_little_and_sigma_never_grows() {
        let mut e = prior();
        e.observe(&EnergyReading::from_percent(100.0, None, CAPACITY_J));
        let mut sigmas = vec![e.factor_sigma()];
        // 9 Wh a cycle is 0.3 % of the pack: a 1 % gauge step is three cycles' worth.
        e.add_predicted(9.0 * 3600.0);
        e.observe(&EnergyReading::from_percent(99.0, None, CAPACITY_J));
        sigmas.push(e.factor_sigma());
        assert!(
            (e.factor() - 1.0).abs() < 0.5,
            "one step of the gauge is not a factor of 3: {}",
            e.factor()
        );
        for i in 2..=40 {
            e.add_predicted(9.0 * 3600.0);
            // The truth uses 1.2 times the model; the gauge shows whole percents.
            let used_percent = 1.2 * 0.3 * i as f64;
            e.observe(&EnergyReading::from_percent(
                (100.0 - used_percent).round(),
                None,
                CAPACITY_J,
            ));
            sigmas.push(e.factor_sigma());
        }
        assert!(
            sigmas.windows(2).all(|w| w[1] <= w[0] + 1e-12),
            "{sigmas:?}"
        );
        assert!((e.factor() - 1.2).abs() < 0.15, "{}", e.factor());
        assert!(sigmas.last().unwrap() < &0.1);
    }

    #[test]
    fn flat_voltage_readings_leave_the_prior_alone() {
        let mut e = prior();
        for i in 0..10 {
            e.add_predicted(9.0 * 3600.0);
            // A primary pack's plateau: ±40 % per reading, and readings that swing.
            let percent = if i % 2 == 0 { 60.0 } else { 90.0 };
            e.observe(&EnergyReading::from_charge(percent, 40.0, CAPACITY_J));
        }
        assert!((e.factor() - 1.0).abs() < 0.1, "{}", e.factor());
        assert!(e.factor_sigma() > 0.2);
    }

    #[test]
    fn quantisation_is_read_from_the_value() {
        assert_eq!(quantisation_of(87.0), 1.0);
        assert_eq!(quantisation_of(87.5), 0.5);
        assert_eq!(quantisation_of(87.3), 0.1);
        assert_eq!(quantisation_of(87.31), 0.01);
        assert_eq!(quantisation_of(87.312_345), 0.0);
        let coarse = EnergyReading::from_percent(87.0, None, CAPACITY_J);
        let fine = EnergyReading::from_percent(87.312_345, None, CAPACITY_J);
        assert!(coarse.sigma_j > 2.5 * fine.sigma_j);
        let mut e = prior();
        e.observe(&EnergyReading {
            used_j: f64::NAN,
            sigma_j: 1.0,
            source: ReadingSource::Energy,
        });
        assert_eq!(e.readings, 0);
    }
}
