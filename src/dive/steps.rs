//! What a cycle carries and logs from step to step: the glider's state, the record of each
//! step, and where records go (a log, nowhere, or a timer of the dive's phases).

use super::EnergyUsed;
use crate::env::Current;
use crate::geo::GeoPoint;
use crate::vehicle::Phase;
use serde::{Deserialize, Serialize};

/// The glider's physical state between steps: plain data, saved and resumed by the mission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GliderState {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    /// Where the glider really is.
    pub position: GeoPoint,
    /// Heading, degrees clockwise from true north.
    pub heading_deg: f64,
    pub energy: EnergyUsed,
    pub distance_through_water_m: f64,
    pub distance_over_ground_m: f64,
}

/// One integration step, as logged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    /// End of the step, seconds since the Unix epoch.
    pub time_s: f64,
    pub dive: u32,
    pub phase: Phase,
    pub position: GeoPoint,
    pub dead_reckoned: GeoPoint,
    pub depth_m: f64,
    pub desired_heading_deg: f64,
    pub heading_deg: f64,
    pub current: Current,
    pub energy: EnergyUsed,
}

/// Where steps go: a log, or nowhere when only the results matter (planners, benchmarks).
pub trait StepSink {
    fn record(&mut self, step: &StepRecord);
}

/// Discards steps.
pub struct NoSteps;

impl StepSink for NoSteps {
    fn record(&mut self, _step: &StepRecord) {}
}

impl StepSink for Vec<StepRecord> {
    fn record(&mut self, step: &StepRecord) {
        self.push(*step);
    }
}

/// Times each phase of the first dive it sees, and how deep the dive goes: the shape of a
/// dive without keeping its steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiveTimer {
    /// Seconds spent in each phase, indexed like [`Phase::ALL`].
    pub phase_s: [f64; 6],
    /// Depth covered in the steady descent and ascent, m.
    pub descent_m: f64,
    pub ascent_m: f64,
    pub max_depth_m: f64,
    /// Time and depth of the last step seen, and its dive.
    #[serde(skip)]
    last: (f64, f64, Option<u32>),
}

impl DiveTimer {
    /// A timer for the dive that starts (at the surface) at `start_s`.
    pub fn starting_at(start_s: f64) -> Self {
        Self {
            phase_s: [0.0; 6],
            descent_m: 0.0,
            ascent_m: 0.0,
            max_depth_m: 0.0,
            last: (start_s, 0.0, None),
        }
    }

    pub fn phase_s(&self, phase: Phase) -> f64 {
        self.phase_s[phase.index()]
    }

    /// Mean vertical speed of the steady descent, m/s.
    pub fn descent_mps(&self) -> Option<f64> {
        let t = self.phase_s(Phase::Descent);
        (t > 0.0).then(|| self.descent_m / t)
    }

    /// Mean vertical speed of the steady ascent, m/s.
    pub fn ascent_mps(&self) -> Option<f64> {
        let t = self.phase_s(Phase::Ascent);
        (t > 0.0).then(|| self.ascent_m / t)
    }

    /// From the first inflection to the surface (116 excluded), s.
    pub fn underwater_s(&self) -> f64 {
        self.phase_s.iter().sum::<f64>() - self.phase_s(Phase::Surface)
    }
}

impl StepSink for DiveTimer {
    fn record(&mut self, step: &StepRecord) {
        let (t0, z0, dive) = self.last;
        if dive.is_some_and(|d| d != step.dive) {
            return;
        }
        self.phase_s[step.phase.index()] += step.time_s - t0;
        match step.phase {
            Phase::Descent => self.descent_m += (step.depth_m - z0).max(0.0),
            Phase::Ascent => self.ascent_m += (z0 - step.depth_m).max(0.0),
            _ => {}
        }
        self.max_depth_m = self.max_depth_m.max(step.depth_m);
        self.last = (step.time_s, step.depth_m, Some(step.dive));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(time_s: f64, dive: u32, phase: Phase, depth_m: f64) -> StepRecord {
        StepRecord {
            time_s,
            dive,
            phase,
            position: GeoPoint::new(43.0, 7.0),
            dead_reckoned: GeoPoint::new(43.0, 7.0),
            depth_m,
            desired_heading_deg: 0.0,
            heading_deg: 0.0,
            current: Current::ZERO,
            energy: EnergyUsed::default(),
        }
    }

    #[test]
    fn a_timer_times_the_phases_of_the_first_dive_it_sees() {
        let mut t = DiveTimer::starting_at(1000.0);
        for s in [
            step(1100.0, 4, Phase::InflectDown, 2.0),
            step(1300.0, 4, Phase::Descent, 32.0),
            step(1500.0, 4, Phase::Descent, 62.0),
            step(1600.0, 4, Phase::InflectUp, 63.0),
            step(1800.0, 4, Phase::Ascent, 23.0),
            step(1900.0, 4, Phase::Surfacing, 0.0),
            step(2500.0, 4, Phase::Surface, 0.0),
            // The next dive is not this timer's.
            step(2600.0, 5, Phase::InflectDown, 3.0),
        ] {
            t.record(&s);
        }
        assert_eq!(t.phase_s(Phase::InflectDown), 100.0);
        assert_eq!(t.phase_s(Phase::Descent), 400.0);
        assert_eq!(t.phase_s(Phase::Surface), 600.0);
        assert_eq!((t.descent_m, t.ascent_m, t.max_depth_m), (60.0, 40.0, 63.0));
        assert_eq!(t.descent_mps(), Some(0.15));
        assert_eq!(t.ascent_mps(), Some(0.2));
        assert_eq!(t.underwater_s(), 900.0, "from 110 to the end of 115");
        assert_eq!(DiveTimer::starting_at(0.0).descent_mps(), None);
    }

    #[test]
    fn a_vector_keeps_every_step_and_no_steps_none() {
        let mut kept: Vec<StepRecord> = Vec::new();
        let s = step(10.0, 1, Phase::Descent, 5.0);
        kept.record(&s);
        kept.record(&s);
        NoSteps.record(&s);
        assert_eq!(kept, [s, s]);
    }
}
