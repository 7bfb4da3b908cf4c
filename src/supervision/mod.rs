//! The internal model of a glider in operation: what the supervision service believes about a
//! mission, updated at every surfacing, and the forecast it gives back.
//!
//! At a surfacing the model takes the real position and time as the new initial state and
//! learns from the cycle just ended:
//! - the **current** ([`current`]): dead reckoning of the cycle (the glider's own, its logged
//!   flight, or the model's prediction) against the GPS fix, less what the current field
//!   predicted there; the residuals of the recent cycles are split into a slowly varying mean,
//!   which corrects the field for the rest of the mission, and tides, which only steer the
//!   next cycle;
//! - the **consumption** ([`energy`]): each battery reading (energy, percent or voltage) against
//!   what the model predicted the glider used, in a Bayesian estimate of a consumption factor
//!   that one noisy reading cannot run away with;
//! - the **trim** ([`trim`]): the logged descents and ascents against the flight model, a
//!   per-mission estimate of the glider's neutral ballast and depth-dependent buoyancy that the
//!   forecast flies with.
//!
//! Before any of that, [`judge`] decides whether a report may be used at all. [`forecast`]
//! then simulates the rest of the mission with what was learned, steered by the mission loop's
//! guidance ([`forecast_guided`] takes another, a router).
//!
//! Like the rest of the core this is pure: the same model state, fix, plan and environment give
//! the same forecast. The service stores the model state with every forecast, so any forecast
//! can be recomputed from what is stored.

pub mod current;
pub mod energy;
pub mod ensemble;
mod forecast;
pub mod judge;
pub mod trim;

pub use current::{CurrentFit, CurrentHistory, CurrentPrior, CycleCurrent, field_mean_over_cycle};
pub use energy::{
    ConsumptionEstimate, ConsumptionPrior, EnergyReading, FACTOR_RANGE, ReadingSource,
};
pub use forecast::{
    CurrentModelView, Forecast, ForecastInputs, ForecastStart, MissionEnd, PredictedDive, Steering,
    Warning, WaypointForecast, forecast, forecast_guided,
};
pub use trim::{BuoyancyEstimate, BuoyancyPrior};

use crate::env::Current;
use crate::geo::{GeoPoint, LocalFrame, ned_between, offset_ned};
use crate::mission::ResolvedPlan;
use crate::vehicle::telemetry::MeasuredDive;
use serde::{Deserialize, Serialize};

/// A surfacing as the model uses it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fix {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    pub position: GeoPoint,
    /// What the battery said, if anything.
    #[serde(default)]
    pub battery: Option<EnergyReading>,
    pub dive: u32,
    /// The segment the glider says it flies, if it says.
    pub segment: Option<usize>,
    /// Where the glider's own dead reckoning put it, if it says (and it was judged plausible).
    pub dead_reckoned: Option<GeoPoint>,
    /// The glider's own current estimate, if it gives one.
    pub glider_current: Option<Current>,
    /// The heading the glider flew over the cycle that ended here, if it says (it may not have
    /// steered what the model told it).
    #[serde(default)]
    pub heading_deg: Option<f64>,
}

impl Fix {
    /// The launch of a plan: its start point and time, no reading (the plan's initial charge is
    /// the prior), no dive yet.
    pub fn launch(plan: &ResolvedPlan) -> Fix {
        Fix {
            time_s: plan.start_time_s,
            position: plan.start,
            battery: None,
            dive: 0,
            segment: None,
            dead_reckoned: None,
            glider_current: None,
            heading_deg: None,
        }
    }
}

/// What the model predicted for the cycle after a surfacing, kept until the next one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CyclePrediction {
    pub start_time_s: f64,
    pub start: GeoPoint,
    pub duration_s: f64,
    /// Mean velocity through water over the cycle (surface time included), m/s east/north.
    pub through_water: Current,
    /// Energy the uncorrected model uses over the cycle, J.
    pub energy_j: f64,
    /// The heading the model told the glider to steer, degrees.
    pub heading_deg: f64,
}

/// The last cycle's track, where the observed current was felt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleTrack {
    pub start_time_s: f64,
    pub start: GeoPoint,
    pub end_time_s: f64,
    pub end: GeoPoint,
}

/// Where a cycle's current estimate came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurrentSource {
    /// The glider's dead-reckoned position against its GPS fix.
    GliderDeadReckoning,
    /// The dive's logged headings and pitches, flown through the flight model, against the fix.
    LoggedFlight,
    /// The model's dead reckoning of the last cycle against the GPS fix.
    ModelDeadReckoning,
    /// The glider's own estimate, taken as reported.
    GliderEstimate,
}

/// The priors the model starts a mission with.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelPriors {
    #[serde(default)]
    pub consumption: ConsumptionPrior,
    #[serde(default)]
    pub current: CurrentPrior,
    #[serde(default)]
    pub buoyancy: BuoyancyPrior,
    #[serde(default)]
    pub limits: judge::JudgeLimits,
}

/// What the model believes about a mission between surfacings: plain data, stored with each
/// forecast.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelState {
    /// Segment being flown.
    pub segment: usize,
    pub last_fix: Option<Fix>,
    pub next_cycle: Option<CyclePrediction>,
    /// The last cycle's current, as observed (tides and all), m/s.
    pub observed_current: Option<Current>,
    pub current_source: Option<CurrentSource>,
    pub last_cycle: Option<CycleTrack>,
    #[serde(default)]
    pub priors: ModelPriors,
    /// Every cycle's observed current, for the mean-and-tide fit.
    #[serde(default)]
    pub currents: CurrentHistory,
    /// The consumption factor and the charge (`None` until the first surfacing).
    #[serde(default)]
    pub consumption: Option<ConsumptionEstimate>,
    /// The glider's trim and depth-dependent buoyancy learned from its logged dives.
    #[serde(default)]
    pub buoyancy: Option<BuoyancyEstimate>,
    /// The dive flown after the last fix, as logged (a telemetry file reports the fix before a
    /// dive and the dive itself); the next fix is dead-reckoned over it, and the forecast
    /// starts from its end.
    #[serde(default)]
    pub dive_after_fix: Option<MeasuredDive>,
}

/// What one surfacing taught the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleObservation {
    /// Mean current over the cycle just ended, if it could be estimated.
    pub current: Option<Current>,
    pub source: Option<CurrentSource>,
    /// Energy the glider used over the cycle by its readings, and what the model predicted, J.
    pub energy_used_j: Option<f64>,
    pub energy_predicted_j: Option<f64>,
    pub waypoints_passed: usize,
    /// Why the glider's dead-reckoned position was set aside, if it was.
    #[serde(default)]
    pub dead_reckoning_rejected: Option<String>,
}

/// A logged dive is the one between two fixes if it starts after the first and ends before the
/// second (with this slack for clocks and sampling).
const DIVE_MATCH_SLACK_S: f64 = 300.0;

impl ModelState {
    /// A new mission's model with the given priors.
    pub fn new(priors: ModelPriors) -> Self {
        Self {
            priors,
            ..Self::default()
        }
    }

    /// Takes in a fix newer than the last one and returns what it showed.
    pub fn assimilate(&mut self, plan: &ResolvedPlan, fix: &Fix) -> CycleObservation {
        let mut seen = CycleObservation {
            current: None,
            source: None,
            energy_used_j: None,
            energy_predicted_j: None,
            waypoints_passed: 0,
            dead_reckoning_rejected: None,
        };
        // The cycle since the previous fix, if the glider dived since (a second fix at the
        // surface, or the real launch fix after the plan's, only moves the start).
        let previous = self
            .last_fix
            .filter(|p| fix.time_s > p.time_s && fix.dive > p.dive);
        let segment_before = self.segment;
        match fix.segment {
            Some(s) => self.segment = s.min(plan.segments.len()),
            None => {
                let from = previous.map_or(fix.position, |p| p.position);
                while self.segment < plan.segments.len() {
                    let (target, radius_m) = plan.waypoints[plan.segments[self.segment].to];
                    if closest_approach_m(from, fix.position, target) <= radius_m {
                        self.segment += 1;
                    } else {
                        break;
                    }
                }
            }
        }
        seen.waypoints_passed = self.segment.saturating_sub(segment_before);
        let consumption = self.consumption.get_or_insert_with(|| {
            ConsumptionEstimate::prior(
                plan.initial_energy_used_j,
                plan.battery_energy_j,
                &self.priors.consumption,
            )
        });
        // The logged dive between the previous fix and this one, if telemetry gave one.
        let dive = self.dive_after_fix.take().filter(|d| {
            previous.is_some_and(|p| {
                d.start_s >= p.time_s - DIVE_MATCH_SLACK_S
                    && d.end_s <= fix.time_s + DIVE_MATCH_SLACK_S
            })
        });
        let mut reading_usable = self.last_fix.is_none_or(|p| p.dive == fix.dive);
        if let Some(prev) = previous {
            let dt = fix.time_s - prev.time_s;
            // Dead reckoning of the cycle, best source first; a glider's own position that no
            // glider and no ocean could produce is set aside with the reason.
            let before = judge::UsedFix {
                time_s: prev.time_s,
                position: prev.position,
                dive: prev.dive,
                reported: true,
            };
            let mut plausible =
                |dr: GeoPoint, source: CurrentSource| match judge::judge_dead_reckoned(
                    &before,
                    fix.time_s,
                    fix.position,
                    dr,
                    &self.priors.limits,
                ) {
                    Ok(()) => Some((dr, source)),
                    Err(why) => {
                        seen.dead_reckoning_rejected = Some(why);
                        None
                    }
                };
            let glider = fix
                .dead_reckoned
                .or(dive.as_ref().and_then(|d| d.glider_dead_reckoned_end))
                .and_then(|dr| plausible(dr, CurrentSource::GliderDeadReckoning));
            let logged = || {
                dive.as_ref()
                    .and_then(|d| d.through_water_m)
                    .map(|[north_m, east_m]| offset_ned(prev.position, north_m, east_m))
            };
            let dead_reckoned = glider
                .or_else(|| logged().and_then(|dr| plausible(dr, CurrentSource::LoggedFlight)))
                .or_else(|| {
                    let pred = self
                        .next_cycle
                        .filter(|p| (p.start_time_s - prev.time_s).abs() < 1.0)?;
                    // Turned onto the heading the glider says it flew, if it says.
                    let turn = fix
                        .heading_deg
                        .filter(|h| h.is_finite())
                        .map_or(0.0, |h| (h - pred.heading_deg).to_radians());
                    let (e, n) = (pred.through_water.east_mps, pred.through_water.north_mps);
                    let east = e * turn.cos() + n * turn.sin();
                    let north = -e * turn.sin() + n * turn.cos();
                    Some((
                        offset_ned(prev.position, north * dt, east * dt),
                        CurrentSource::ModelDeadReckoning,
                    ))
                });
            if let Some((dr, source)) = dead_reckoned {
                let (north_m, east_m) = ned_between(dr, fix.position);
                seen.current = Some(Current {
                    east_mps: east_m / dt,
                    north_mps: north_m / dt,
                });
                seen.source = Some(source);
            }
            if let Some(pred) = self.next_cycle.filter(|p| p.duration_s > 0.0) {
                // A cycle that ran longer or shorter than predicted used proportionally more.
                let predicted = pred.energy_j * dt / pred.duration_s;
                consumption.add_predicted(predicted);
                seen.energy_predicted_j = Some(predicted);
                reading_usable = true;
                if let (Some(now), Some(before)) = (fix.battery, prev.battery) {
                    seen.energy_used_j = Some(now.used_j - before.used_j);
                }
            }
            self.last_cycle = Some(CycleTrack {
                start_time_s: prev.time_s,
                start: prev.position,
                end_time_s: fix.time_s,
                end: fix.position,
            });
            if let Some(c) = seen.current {
                let depth_m = dive.as_ref().map_or_else(
                    || {
                        plan.segments
                            .get(segment_before)
                            .map_or(0.0, |s| plan.cycle_plans[s.navigation].z_bottom_m)
                    },
                    |d| d.max_depth_m,
                );
                self.currents.add(CycleCurrent {
                    start_s: prev.time_s,
                    end_s: fix.time_s,
                    start: prev.position,
                    end: fix.position,
                    depth_m,
                    observed: c,
                });
            }
        }
        // Without a prediction for the time since the previous reading, a reading cannot be
        // told apart from consumption: only the first one (what the glider had at the start)
        // is taken without one.
        if let (Some(reading), true) = (fix.battery, reading_usable) {
            consumption.observe(&reading);
        }
        if seen.current.is_none() {
            if let Some(c) = fix.glider_current {
                seen.current = Some(c);
                seen.source = Some(CurrentSource::GliderEstimate);
            }
        }
        if let Some(c) = seen.current {
            self.observed_current = Some(c);
            self.current_source = seen.source;
        }
        self.last_fix = Some(*fix);
        self.next_cycle = None;
        seen
    }

    /// What the glider's logs teach the model (its trim, glides and surface routine), made
    /// with the mission's priors the first time.
    pub fn learned(&mut self) -> &mut BuoyancyEstimate {
        let priors = self.priors.buoyancy;
        self.buoyancy
            .get_or_insert_with(|| BuoyancyEstimate::new(priors))
    }

    /// Takes in a logged dive: its glides teach the trim, and if it was flown after the last
    /// fix it is where the next fix is dead-reckoned from and where the forecast starts.
    pub fn record_dive(&mut self, dive: MeasuredDive) {
        self.learned().add_dive(&dive);
        if self
            .last_fix
            .is_some_and(|f| dive.start_s >= f.time_s - DIVE_MATCH_SLACK_S)
        {
            self.dive_after_fix = Some(dive);
        }
    }
}

/// Smallest distance from `p` to the straight (local-plane) track from `a` to `b`, m.
pub(crate) fn closest_approach_m(a: GeoPoint, b: GeoPoint, p: GeoPoint) -> f64 {
    let frame = LocalFrame::new(a);
    let (bn, be) = frame.to_ned(b);
    let (pn, pe) = frame.to_ned(p);
    let len2 = bn * bn + be * be;
    let t = if len2 > 0.0 {
        ((pn * bn + pe * be) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (pn - t * bn).hypot(pe - t * be)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_approach_is_measured_along_the_track() {
        let a = GeoPoint::new(43.0, 7.0);
        let b = offset_ned(a, 0.0, 10_000.0);
        let p = offset_ned(a, 300.0, 5_000.0);
        // Within the few metres a geodesic and the local plane differ by over 10 km.
        assert!((closest_approach_m(a, b, p) - 300.0).abs() < 5.0);
        // Beyond the end, the distance to the end.
        let q = offset_ned(a, 0.0, 12_000.0);
        assert!((closest_approach_m(a, b, q) - 2_000.0).abs() < 5.0);
        // Before the start, the distance to the start.
        let r = offset_ned(a, 0.0, -700.0);
        assert!((closest_approach_m(a, b, r) - 700.0).abs() < 1.0);
    }
}
