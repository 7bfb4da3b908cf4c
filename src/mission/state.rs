//! Where a mission is between cycles: the resumable [`MissionState`] (plain data, saved and
//! resumed), the state at launch, and the state rebuilt from what a glider reports at a real
//! surfacing ([`SurfacingReport`]).

use super::ResolvedPlan;
use crate::dive::{EnergyUsed, GliderState};
use crate::env::Current;
use crate::geo::GeoPoint;
use serde::{Deserialize, Serialize};

/// More dives than any glider mission makes (a year of 10-minute dives is 52 560).
pub const MAX_DIVES: u32 = 1_000_000;

/// Everything needed to continue a mission from a surfacing: plain data, saved and resumed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionState {
    pub glider: GliderState,
    /// Index of the segment being flown.
    pub segment: usize,
    /// Dives (surfacing cycles) completed.
    pub dives: u32,
    pub yos: u32,
    /// Mean current over the last cycle, from dead reckoning against the GPS fix.
    pub current_estimate: Option<Current>,
    /// Mean speed through water over the last cycle, m/s (what the heading correction uses).
    pub speed_through_water_estimate_mps: Option<f64>,
    /// Cycles in a row whose heading correction had no solution.
    pub unsolvable_cycles: u32,
    /// When the battery crossed the critical level, if it has.
    pub critical_battery_time_s: Option<f64>,
    pub waypoints_hit: Vec<WaypointHit>,
    pub steps: u64,
}

/// What a glider reports at a surfacing, enough to restart the simulation from its real state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfacingReport {
    /// Seconds since the Unix epoch.
    pub time_s: f64,
    pub position: GeoPoint,
    /// Energy used since launch (a full pack), J.
    pub energy_used_j: f64,
    /// Segment being flown (0-based).
    pub segment: usize,
    /// Dives completed.
    pub dives: u32,
    /// The current the glider (or the shore) estimated over the last cycle.
    pub current_estimate: Option<Current>,
    /// Yos completed, when known (otherwise one per dive is assumed).
    #[serde(default)]
    pub yos: Option<u32>,
    /// Mean speed through water over the last cycle, m/s, when known.
    #[serde(default)]
    pub speed_through_water_mps: Option<f64>,
}

impl MissionState {
    /// The state at a real surfacing: the mission goes on from where the glider is, with what
    /// it has used. Waypoints before `segment` count as done (`waypoints_hit` lists only those
    /// hit after the restart).
    pub fn from_surfacing(plan: &ResolvedPlan, report: &SurfacingReport) -> Result<Self, String> {
        if !report.time_s.is_finite() {
            return Err(format!("surfacing time {} is not a number", report.time_s));
        }
        if !report.position.is_valid() {
            return Err(format!(
                "surfacing position ({}, {}) is not a valid latitude/longitude",
                report.position.lat_deg, report.position.lon_deg
            ));
        }
        if !(report.energy_used_j.is_finite() && report.energy_used_j >= 0.0) {
            return Err(format!(
                "energy used {} J must be zero or positive",
                report.energy_used_j
            ));
        }
        if report.dives > MAX_DIVES {
            return Err(format!(
                "dive number {} is beyond any mission ({MAX_DIVES})",
                report.dives
            ));
        }
        if report.segment > plan.segments.len() {
            return Err(format!(
                "segment {} does not exist: the plan has {}",
                report.segment,
                plan.segments.len()
            ));
        }
        if let Some(c) = report.current_estimate {
            if !(c.east_mps.is_finite() && c.north_mps.is_finite()) {
                return Err("the current estimate is not a number".into());
            }
        }
        let mut state = Self::at_launch(plan);
        state.glider.time_s = report.time_s;
        state.glider.position = report.position;
        state.glider.energy = EnergyUsed {
            prior_j: report.energy_used_j,
            ..EnergyUsed::default()
        };
        state.segment = report.segment;
        state.dives = report.dives;
        state.yos = report.yos.unwrap_or(report.dives);
        state.current_estimate = report.current_estimate;
        state.speed_through_water_estimate_mps = report
            .speed_through_water_mps
            .filter(|s| s.is_finite() && *s > 0.0);
        Ok(state)
    }

    /// The state at launch.
    pub fn at_launch(plan: &ResolvedPlan) -> Self {
        Self {
            glider: GliderState {
                time_s: plan.start_time_s,
                position: plan.start,
                heading_deg: 0.0,
                energy: EnergyUsed {
                    prior_j: plan.initial_energy_used_j,
                    ..EnergyUsed::default()
                },
                distance_through_water_m: 0.0,
                distance_over_ground_m: 0.0,
            },
            segment: 0,
            dives: 0,
            yos: 0,
            current_estimate: None,
            speed_through_water_estimate_mps: None,
            unsolvable_cycles: 0,
            critical_battery_time_s: None,
            waypoints_hit: Vec::new(),
            steps: 0,
        }
    }
}

/// A waypoint reached: which, when, and on which dive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointHit {
    pub waypoint: usize,
    pub name: String,
    pub time_s: f64,
    pub dive: u32,
}
