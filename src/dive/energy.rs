//! Energy accounting: what each consumer has used so far, and when the total first crosses
//! the levels a mission watches (the critical battery, the empty battery).

use crate::vehicle::NavigationPower;
use serde::{Deserialize, Serialize};

/// Energy used so far, by consumer, J.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyUsed {
    /// Used before this simulation started: a partly charged pack, or what a resumed mission
    /// had already used.
    #[serde(default)]
    pub prior_j: f64,
    pub hotel_j: f64,
    pub buoyancy_j: f64,
    pub moving_mass_j: f64,
    pub roll_j: f64,
    pub altimeter_j: f64,
    pub communication_j: f64,
    pub payload_j: f64,
}

impl EnergyUsed {
    /// Everything the vehicle's own systems used.
    pub fn navigation_j(&self) -> f64 {
        self.hotel_j
            + self.buoyancy_j
            + self.moving_mass_j
            + self.roll_j
            + self.altimeter_j
            + self.communication_j
    }

    pub fn total_j(&self) -> f64 {
        self.prior_j + self.navigation_j() + self.payload_j
    }

    pub(super) fn add(&mut self, nav: &NavigationPower, payload_w: f64, dt_s: f64) {
        self.hotel_j += nav.hotel_w * dt_s;
        self.buoyancy_j += nav.buoyancy_w * dt_s;
        self.moving_mass_j += nav.moving_mass_w * dt_s;
        self.roll_j += nav.roll_w * dt_s;
        self.altimeter_j += nav.altimeter_w * dt_s;
        self.communication_j += nav.communication_w * dt_s;
        self.payload_j += payload_w * dt_s;
    }
}

/// The energy-used levels a cycle watches, J, and when the total first crossed each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct EnergyThresholds {
    levels_j: [f64; 2],
    pub crossed_s: [Option<f64>; 2],
}

impl EnergyThresholds {
    pub(super) fn new(levels_j: [f64; 2]) -> Self {
        Self {
            levels_j,
            crossed_s: [None; 2],
        }
    }

    /// Takes in a step of `dt_s` from `start_s` over which the energy used went from
    /// `used_before_j` to `used_after_j`: a level first crossed in it is crossed where the
    /// energy, growing linearly over the step, reaches it.
    pub(super) fn step(&mut self, used_before_j: f64, used_after_j: f64, start_s: f64, dt_s: f64) {
        for (crossed, &level_j) in self.crossed_s.iter_mut().zip(&self.levels_j) {
            if crossed.is_none() && used_before_j < level_j && used_after_j >= level_j {
                let fraction = (level_j - used_before_j) / (used_after_j - used_before_j);
                *crossed = Some(start_s + fraction * dt_s);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_consumer_integrates_its_power_and_the_totals_add_up() {
        let mut e = EnergyUsed {
            prior_j: 1000.0,
            ..EnergyUsed::default()
        };
        let nav = NavigationPower {
            hotel_w: 0.5,
            buoyancy_w: 10.0,
            moving_mass_w: 2.0,
            roll_w: 1.0,
            altimeter_w: 0.25,
            communication_w: 4.0,
        };
        e.add(&nav, 3.0, 20.0);
        e.add(&nav, 3.0, 10.0);
        assert_eq!((e.hotel_j, e.buoyancy_j, e.roll_j), (15.0, 300.0, 30.0));
        assert_eq!((e.moving_mass_j, e.altimeter_j), (60.0, 7.5));
        assert_eq!((e.communication_j, e.payload_j), (120.0, 90.0));
        assert_eq!(e.navigation_j(), 15.0 + 300.0 + 60.0 + 30.0 + 7.5 + 120.0);
        assert_eq!(e.total_j(), 1000.0 + e.navigation_j() + 90.0);
    }

    #[test]
    fn a_level_is_crossed_where_the_energy_reaches_it_and_only_once() {
        let mut t = EnergyThresholds::new([150.0, 1000.0]);
        t.step(0.0, 100.0, 0.0, 10.0);
        assert_eq!(t.crossed_s, [None, None]);
        // 100 → 200 J over 10 s from t = 10 s: 150 J at 15 s.
        t.step(100.0, 200.0, 10.0, 10.0);
        assert_eq!(t.crossed_s, [Some(15.0), None]);
        t.step(200.0, 1000.0, 20.0, 8.0);
        assert_eq!(t.crossed_s, [Some(15.0), Some(28.0)]);
        // Starting above a level is no crossing.
        let mut late = EnergyThresholds::new([150.0, 1000.0]);
        late.step(160.0, 170.0, 0.0, 1.0);
        assert_eq!(late.crossed_s, [None, None]);
    }
}
