//! The forecast as the service answers it: the heading to steer, the waypoints still ahead,
//! the end of the mission, the warnings, and the model state to go on from.

use crate::env::Current;
use crate::supervision::current::TidalFit;
use crate::supervision::trim::BuoyancyFit;
use crate::supervision::{CurrentSource, Fix, ModelState};
use serde::{Deserialize, Serialize};

/// A warning for the pilot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Warning {
    /// `battery_low`, `battery_empty`, `waypoint_unreachable`, `strong_current`,
    /// `seabed_shallower_than_profile`, `mission_too_long`, `grounded` or `fix_rejected`.
    pub code: String,
    pub message: String,
}

/// The forecast of a waypoint still ahead.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WaypointForecast {
    pub index: usize,
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Arrival, seconds since the Unix epoch (`None`: not reached before the mission stops).
    pub arrival_time_s: Option<f64>,
    /// The same, RFC 3339.
    pub arrival_time: Option<String>,
    pub arrival_dive: Option<u32>,
    pub battery_left_percent: Option<f64>,
}

/// The heading to steer for the next cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Steering {
    pub target_index: usize,
    pub distance_to_target_m: f64,
    /// Great-circle bearing to the target, degrees true.
    pub bearing_deg: f64,
    /// The bearing plus the current compensation, degrees true.
    pub heading_deg: f64,
    /// The compensation alone (`heading − bearing`), degrees.
    pub compensation_deg: f64,
    /// `false` when the current is too strong for a compensated heading.
    pub solvable: bool,
}

/// The end of the mission as forecast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MissionEnd {
    pub time_s: f64,
    pub stop_reason: String,
    pub plan_complete: bool,
    pub dives: u32,
    pub energy_left_percent: f64,
    pub energy_left_wh: f64,
    pub distance_over_ground_km: f64,
}

/// Where and when the forecast starts.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ForecastStart {
    /// Arrival at the surface, seconds since the Unix epoch.
    pub time_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Dives completed.
    pub dive: u32,
    /// `false`: a GPS fix; `true`: dead-reckoned from the last fix over a logged dive.
    pub estimated: bool,
    /// In words.
    pub source: String,
    /// The battery there, as the model estimates it (readings and consumption together).
    pub battery_percent: f64,
    pub battery_sigma_percent: f64,
}

/// The current the model uses, and why.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CurrentModelView {
    /// The mean current expected over the next cycle at the glider (the field, its mean
    /// correction and the predicted tide): what the heading compensates.
    #[schema(value_type = Object)]
    pub steering: Current,
    /// What the forecast of the rest of the mission adds to the field everywhere.
    #[schema(value_type = Object)]
    pub mean_correction: Current,
    /// One standard deviation of each component of the mean correction, m/s.
    pub mean_sigma_mps: f64,
    /// The tide predicted over the next cycle (in `steering`, not in the rest of the forecast).
    #[schema(value_type = Object)]
    pub tide_next_cycle: Current,
    pub tides: Vec<TidalFit>,
    /// Cycles the fit used, and the time they span.
    pub cycles: usize,
    pub span_h: f64,
    pub reason: String,
}

/// The next dive as the model expects the glider to fly it (from where the forecast starts).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PredictedDive {
    /// From the first inflection to the surface, s.
    pub underwater_s: f64,
    pub descent_s: f64,
    pub ascent_s: f64,
    /// Mean vertical speed of the steady descent and ascent, m/s.
    pub descent_mps: Option<f64>,
    pub ascent_mps: Option<f64>,
    pub max_depth_m: f64,
}

/// Everything the model concluded from a surfacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Forecast {
    /// The last fix taken in.
    pub start: Fix,
    /// Where the forecast starts from (the fix, or the end of the dive logged after it).
    pub from: ForecastStart,
    pub steering: Option<Steering>,
    /// The current the heading compensates (see [`CurrentModelView::steering`]), m/s.
    pub current_estimate: Option<Current>,
    /// Where the last cycle's current came from.
    pub current_source: Option<CurrentSource>,
    pub current_model: CurrentModelView,
    /// What the correction adds to the current field, m/s.
    pub field_correction: Current,
    pub energy_factor: f64,
    pub energy_factor_sigma: Option<f64>,
    pub energy_cycles: u32,
    pub energy_readings: u32,
    /// The trim and buoyancy terms the forecast flew with, when logged dives taught them.
    pub buoyancy: Option<BuoyancyFit>,
    /// The surface time the forecast flew with, s (the logs' median once they show two).
    pub surface_time_s: f64,
    /// The next dive as the model expects it.
    pub next_dive: Option<PredictedDive>,
    pub waypoints: Vec<WaypointForecast>,
    pub end: MissionEnd,
    /// Steps taken when the run stopped on the plan's step budget (the forecast is cut short:
    /// the service refuses it).
    pub step_budget_spent: Option<u64>,
    pub warnings: Vec<Warning>,
    /// Forecast surfacings: (time s, lat, lon, battery %).
    pub track: Vec<[f64; 4]>,
    /// The model state after this surfacing, with the prediction for the next cycle.
    pub model: ModelState,
}
