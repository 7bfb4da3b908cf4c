//! The payload's power by phase and depth band, and the navigation devices its profile turns
//! on.

use crate::vehicle::Phase;
use serde::Serialize;

/// Payload power by navigation phase and depth, and which navigation devices the payload
/// profile turns on.
///
/// The sensors' watts per phase come in depth bands (sensors that acquire in depth zones draw
/// different powers at different depths): sorted by depth, each band from the previous band's
/// limit (exclusive; the surface for the first) down to its own (inclusive), the last one
/// unbounded. Built once when a plan is resolved; a payload without depth zones has one band,
/// which [`PayloadPower::sensors_w_at`] reads without a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PayloadPower {
    /// Never empty; the last band's limit is `f64::INFINITY`.
    bands: Vec<PayloadBand>,
    pub altimeter_on: bool,
    pub radio_on: bool,
}

/// The sensors' power in one depth band of a [`PayloadPower`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PayloadBand {
    /// Deepest depth of the band, m (inclusive); `f64::INFINITY` (serialised as `null`) for the
    /// last band.
    #[serde(serialize_with = "finite_or_null")]
    pub until_depth_m: f64,
    /// W, indexed like [`Phase::ALL`].
    pub sensors_w: [f64; 6],
}

fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_some(v)
    } else {
        s.serialize_none()
    }
}

impl PayloadPower {
    /// The same watts at every depth: one band.
    pub fn uniform(sensors_w: [f64; 6], altimeter_on: bool, radio_on: bool) -> Self {
        Self {
            bands: vec![PayloadBand {
                until_depth_m: f64::INFINITY,
                sensors_w,
            }],
            altimeter_on,
            radio_on,
        }
    }

    /// Watts by depth band, `(until_depth_m, W per phase)`, in any order: sorted, neighbours of
    /// the same watts merged. The deepest limit must be `f64::INFINITY` (the band beyond every
    /// zone), every limit a depth (not NaN), no limit given twice.
    pub fn banded(
        bands: impl IntoIterator<Item = (f64, [f64; 6])>,
        altimeter_on: bool,
        radio_on: bool,
    ) -> Result<Self, String> {
        let mut given: Vec<PayloadBand> = bands
            .into_iter()
            .map(|(until_depth_m, sensors_w)| PayloadBand {
                until_depth_m,
                sensors_w,
            })
            .collect();
        if let Some(b) = given.iter().find(|b| b.until_depth_m.is_nan()) {
            return Err(format!("a band's depth limit is not a number: {b:?}"));
        }
        given.sort_by(|a, b| a.until_depth_m.total_cmp(&b.until_depth_m));
        if let Some(w) = given
            .windows(2)
            .find(|w| w[0].until_depth_m == w[1].until_depth_m)
        {
            return Err(format!(
                "the depth limit {} m is given to two bands",
                w[0].until_depth_m
            ));
        }
        match given.last() {
            Some(last) if last.until_depth_m == f64::INFINITY => {}
            _ => return Err("the deepest band must be unbounded (f64::INFINITY)".into()),
        }
        // A band drawing what the next one draws adds nothing: it is absorbed by the next.
        let mut bands: Vec<PayloadBand> = Vec::with_capacity(given.len());
        for band in given.into_iter().rev() {
            match bands.last() {
                Some(deeper) if deeper.sensors_w == band.sensors_w => {}
                _ => bands.push(band),
            }
        }
        bands.reverse();
        Ok(Self {
            bands,
            altimeter_on,
            radio_on,
        })
    }

    /// The depth bands, shallowest first, the last unbounded.
    pub fn bands(&self) -> &[PayloadBand] {
        &self.bands
    }

    /// The sensors' power in a phase at a depth, W.
    pub fn sensors_w_at(&self, phase: Phase, depth_m: f64) -> f64 {
        let k = phase.index();
        match self.bands.as_slice() {
            [only] => only.sensors_w[k],
            bands => bands
                .iter()
                .find(|b| depth_m <= b.until_depth_m)
                .or(bands.last())
                .map_or(0.0, |b| b.sensors_w[k]),
        }
    }

    /// The most the sensors draw in a phase at any depth, W (with one band, its power).
    pub fn sensors_w(&self, phase: Phase) -> f64 {
        let k = phase.index();
        self.bands
            .iter()
            .map(|b| b.sensors_w[k])
            .fold(0.0, f64::max)
    }

    /// Every sensor power multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        let mut scaled = self.clone();
        for band in &mut scaled.bands {
            for w in &mut band.sensors_w {
                *w *= factor;
            }
        }
        scaled
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Watts in every phase.
    fn all(w: f64) -> [f64; 6] {
        [w; 6]
    }

    #[test]
    fn bands_are_sorted_merged_and_read_by_depth() {
        let p = PayloadPower::banded(
            [
                (f64::INFINITY, all(0.5)),
                (100.0, all(2.0)),
                (50.0, all(2.0)),
                (300.0, all(0.5)),
            ],
            true,
            false,
        )
        .unwrap();
        // 50 m draws what 100 m draws and 300 m what the deep band draws: two bands left.
        let limits: Vec<f64> = p.bands().iter().map(|b| b.until_depth_m).collect();
        assert_eq!(limits, [100.0, f64::INFINITY]);
        assert_eq!(p.sensors_w_at(Phase::Descent, 0.0), 2.0);
        assert_eq!(
            p.sensors_w_at(Phase::Descent, 100.0),
            2.0,
            "a limit is inclusive"
        );
        assert_eq!(p.sensors_w_at(Phase::Descent, 100.1), 0.5);
        assert_eq!(p.sensors_w_at(Phase::Descent, 5000.0), 0.5);
        assert_eq!(p.sensors_w(Phase::Ascent), 2.0, "the most at any depth");
        assert!(p.altimeter_on && !p.radio_on);
    }

    #[test]
    fn each_phase_draws_its_own_watts() {
        let w = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let p = PayloadPower::uniform(w, false, true);
        for (phase, watts) in Phase::ALL.into_iter().zip(w) {
            assert_eq!(p.sensors_w_at(phase, 123.0), watts);
            assert_eq!(p.sensors_w(phase), watts);
        }
        let half = p.scaled(0.5);
        assert_eq!(half.sensors_w_at(Phase::Surface, 0.0), 3.0);
        assert_eq!(half.radio_on, p.radio_on);
    }

    #[test]
    fn bands_without_an_unbounded_one_or_with_a_limit_twice_are_refused() {
        let bounded = PayloadPower::banded([(100.0, all(1.0))], false, false);
        assert!(bounded.unwrap_err().contains("unbounded"));
        let twice = PayloadPower::banded(
            [
                (100.0, all(1.0)),
                (100.0, all(2.0)),
                (f64::INFINITY, all(0.0)),
            ],
            false,
            false,
        );
        assert!(twice.unwrap_err().contains("100 m"));
        let nan = PayloadPower::banded([(f64::NAN, all(1.0))], false, false);
        assert!(nan.unwrap_err().contains("not a number"));
        let none = PayloadPower::banded([], false, false);
        assert!(none.is_err());
    }
}
