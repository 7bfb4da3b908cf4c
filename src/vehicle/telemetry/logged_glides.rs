//! How a glider really glided, by direction and depth bin, over its recent dives: what a
//! forecast flown "as observed" uses instead of the steady-glide model.

use super::{GLIDE_BIN_M, MeasuredDive};
use crate::vehicle::GlideDirection;
use serde::{Deserialize, Serialize};

/// A glide as recent dives flew it at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoggedGlide {
    pub horizontal_mps: f64,
    pub vertical_mps: f64,
    /// The ballast it was flown at, cc.
    pub ballast_cc: f64,
}

/// How this glider really glides, by direction and depth, over its recent dives: pitch
/// changes with the net buoyancy (the moving mass holds its place), so that a SeaExplorer
/// descends at 24° near the surface and 15° at 700 m, and no steady-glide model at one pitch
/// reproduces that. A forecast at the same ballasts flies these speeds.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LoggedGlides {
    /// Per direction (descent, ascent), per depth bin: weighted duration, depth, horizontal
    /// distance and ballast × duration.
    pub descent: Vec<[f64; 4]>,
    pub ascent: Vec<[f64; 4]>,
    pub dives: u32,
}

/// A bin is used once it holds this much weighted glide time, s.
const MIN_BIN_S: f64 = 20.0;

impl LoggedGlides {
    /// Takes in a dive; earlier dives weigh `forgetting` times less each.
    pub fn add_dive(&mut self, dive: &MeasuredDive, forgetting: f64) {
        if dive.glide_bins.is_empty() {
            return;
        }
        for b in self.descent.iter_mut().chain(self.ascent.iter_mut()) {
            for v in b.iter_mut() {
                *v *= forgetting;
            }
        }
        for g in &dive.glide_bins {
            let table = match g.direction {
                GlideDirection::Descent => &mut self.descent,
                GlideDirection::Ascent => &mut self.ascent,
            };
            let i = g.bin as usize;
            if i >= 2000 {
                continue;
            }
            if table.len() <= i {
                table.resize(i + 1, [0.0; 4]);
            }
            let e = &mut table[i];
            e[0] += g.duration_s;
            e[1] += g.depth_m;
            e[2] += g.horizontal_m;
            e[3] += g.ballast_cc * g.duration_s;
        }
        self.dives += 1;
    }

    /// The glide at a depth: its own bin, or the nearest within two bins, if they hold enough.
    pub fn at(&self, direction: GlideDirection, depth_m: f64) -> Option<LoggedGlide> {
        let table = match direction {
            GlideDirection::Descent => &self.descent,
            GlideDirection::Ascent => &self.ascent,
        };
        let i = (depth_m.max(0.0) / GLIDE_BIN_M) as i64;
        for d in [0i64, -1, 1, -2, 2] {
            let Some(e) = usize::try_from(i + d).ok().and_then(|k| table.get(k)) else {
                continue;
            };
            if e[0] >= MIN_BIN_S && e[1] > 0.0 {
                return Some(LoggedGlide {
                    horizontal_mps: e[2] / e[0],
                    vertical_mps: e[1] / e[0],
                    ballast_cc: e[3] / e[0],
                });
            }
        }
        None
    }

    /// Deepest depth with a glide in this direction, m.
    pub fn deepest_m(&self, direction: GlideDirection) -> f64 {
        let table = match direction {
            GlideDirection::Descent => &self.descent,
            GlideDirection::Ascent => &self.ascent,
        };
        table
            .iter()
            .rposition(|e| e[0] >= MIN_BIN_S)
            .map_or(0.0, |i| (i + 1) as f64 * GLIDE_BIN_M)
    }
}

#[cfg(test)]
mod tests {
    use super::super::GlideBin;
    use super::*;

    fn dive_with(bins: Vec<GlideBin>) -> MeasuredDive {
        MeasuredDive {
            dive: 1,
            start_s: 0.0,
            end_s: 3600.0,
            max_depth_m: 100.0,
            phases: Vec::new(),
            glides: Vec::new(),
            through_water_m: None,
            dead_reckoning_coverage: 0.0,
            glide_bins: bins,
            glider_dead_reckoned_end: None,
            voltage_v: None,
        }
    }

    /// 100 s of descent in the 30–40 m bin: 15 m down and 40 m across at −200 cc.
    fn descent_bin(bin: u32, duration_s: f64) -> GlideBin {
        GlideBin {
            direction: GlideDirection::Descent,
            bin,
            duration_s,
            depth_m: 0.15 * duration_s,
            horizontal_m: 0.4 * duration_s,
            ballast_cc: -200.0,
        }
    }

    #[test]
    fn a_depth_takes_its_own_bin_or_the_nearest_within_two() {
        let mut g = LoggedGlides::default();
        g.add_dive(
            &dive_with(vec![descent_bin(3, 100.0), descent_bin(9, 10.0)]),
            0.5,
        );
        assert_eq!(g.dives, 1);
        let at = |depth_m: f64| g.at(GlideDirection::Descent, depth_m);
        let own = at(35.0).unwrap();
        assert!((own.horizontal_mps - 0.4).abs() < 1e-12);
        assert!((own.vertical_mps - 0.15).abs() < 1e-12);
        assert!((own.ballast_cc + 200.0).abs() < 1e-12);
        assert_eq!(at(55.0), Some(own), "two bins away");
        assert_eq!(at(65.0), None, "three bins away");
        // 10 s is too little glide to go by.
        assert_eq!(at(95.0), None);
        assert_eq!(g.at(GlideDirection::Ascent, 35.0), None);
        assert_eq!(g.deepest_m(GlideDirection::Descent), 40.0);
        // A dive without glides is not counted.
        g.add_dive(&dive_with(Vec::new()), 0.5);
        assert_eq!(g.dives, 1);
    }

    #[test]
    fn earlier_dives_weigh_less_by_the_forgetting_factor() {
        let mut g = LoggedGlides::default();
        g.add_dive(&dive_with(vec![descent_bin(3, 100.0)]), 0.5);
        let faster = GlideBin {
            horizontal_m: 0.7 * 100.0,
            ballast_cc: -500.0,
            ..descent_bin(3, 100.0)
        };
        g.add_dive(&dive_with(vec![faster]), 0.5);
        // Half of the first dive's 100 s, all of the second's.
        let e = g.at(GlideDirection::Descent, 35.0).unwrap();
        assert!((e.horizontal_mps - (0.5 * 40.0 + 70.0) / 150.0).abs() < 1e-12);
        assert!((e.ballast_cc - (0.5 * -200.0 * 100.0 - 500.0 * 100.0) / 150.0).abs() < 1e-9);
        assert_eq!(g.dives, 2);
    }
}
