//! The stored form of a forecast: what the model concluded and what it was computed from.
//!
//! A forecast row's `body` is a [`ForecastRecord`], versioned by its `format`, and separate from
//! the answer the API gives (the service builds its view from the record on every read). Either
//! can change without the other: a new API field is computed from the record; a new record
//! format gets a new number, and older rows are still read. Rows written before the record had a
//! format (format 1: the API's answer of the time, its track and the model) are converted when
//! read, so no stored forecast is lost by an upgrade.

use super::StoreError;
use crate::geo::GeoPoint;
use crate::supervision::trim::BuoyancyFit;
use crate::supervision::{
    CurrentModelView, CurrentSource, CycleObservation, Fix, Forecast, ForecastStart, MissionEnd,
    ModelState, PredictedDive, Steering, Warning, WaypointForecast,
};
use serde::{Deserialize, Serialize};

/// The format this version writes.
pub const FORECAST_FORMAT: u32 = 2;

/// A forecast as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForecastRecord {
    /// [`FORECAST_FORMAT`] when written by this version.
    pub format: u32,
    pub id: String,
    pub mission_id: String,
    pub created_at: String,
    /// `start`, `surfacing`, `replan`, `amendment`, `telemetry`, ...
    pub trigger: String,
    pub surfacing_id: Option<String>,
    /// The waypoint steered for (absent once the plan is done).
    pub target: Option<ForecastTarget>,
    /// What the last cycle taught the model.
    pub last_cycle: Option<CycleObservation>,
    pub provenance: ForecastProvenance,
    pub forecast: Forecast,
}

/// The waypoint a forecast steers for, as the plan of the time named it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForecastTarget {
    /// Index in the resolved plan's waypoints.
    pub index: usize,
    pub name: String,
    pub position: GeoPoint,
}

/// What a forecast was computed from: enough to compute it again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForecastProvenance {
    pub simulator_version: String,
    pub plan_version: i64,
    pub glider_id: Option<String>,
    pub vehicle_model: String,
    pub currents_dataset: Option<String>,
    pub bathymetry_dataset: Option<String>,
    /// The fix the forecast starts from.
    pub start: Fix,
    /// The model state before this forecast.
    pub model: ModelState,
}

impl ForecastRecord {
    /// The model state after this forecast (what the next surfacing starts from).
    pub fn model(&self) -> &ModelState {
        &self.forecast.model
    }

    /// The document stored in a forecast row.
    pub fn to_json(&self) -> String {
        super::to_json(self)
    }

    /// A stored document, of this format or an older one.
    pub fn from_json(text: &str) -> Result<Self, StoreError> {
        let value: serde_json::Value = super::from_json("forecast", text)?;
        match value.get("format").and_then(|f| f.as_u64()) {
            Some(f) if f == u64::from(FORECAST_FORMAT) => {
                serde_json::from_value(value).map_err(|e| corrupt(e.to_string()))
            }
            Some(f) => Err(corrupt(format!(
                "format {f} is not one this version reads (it writes {FORECAST_FORMAT}): \
                 a newer glidepath wrote it"
            ))),
            None => serde_json::from_value::<format1::Stored>(value)
                .map(Self::from)
                .map_err(|e| corrupt(format!("a forecast of format 1 that does not parse: {e}"))),
        }
    }
}

fn corrupt(detail: String) -> StoreError {
    StoreError::Corrupt {
        what: "forecast",
        detail,
    }
}

/// Format 1, as written before records had a format: the answer the API gave, with the track
/// and the model after it. Frozen here: only what a record needs is read.
mod format1 {
    use super::*;

    #[derive(Deserialize)]
    pub(super) struct Stored {
        pub view: View,
        pub track: Vec<[f64; 4]>,
        pub model: ModelState,
    }

    #[derive(Deserialize)]
    pub(super) struct View {
        pub id: String,
        pub mission_id: String,
        pub created_at: String,
        pub trigger: String,
        pub surfacing_id: Option<String>,
        pub target_waypoint: Option<Target>,
        pub steering: Option<Steering>,
        #[serde(default)]
        pub start: ForecastStart,
        pub current_estimate: Option<Vector>,
        #[serde(default)]
        pub current_model: CurrentModelView,
        pub last_cycle: Option<LastCycle>,
        pub field_correction: Vector,
        pub energy_calibration: Energy,
        pub buoyancy: Option<BuoyancyFit>,
        #[serde(default)]
        pub surface_time_s: f64,
        pub next_dive: Option<PredictedDive>,
        pub waypoints: Vec<WaypointForecast>,
        pub end: End,
        pub warnings: Vec<Warning>,
        pub inputs: Inputs,
    }

    #[derive(Deserialize)]
    pub(super) struct Target {
        pub index: usize,
        pub name: String,
        pub lat_deg: f64,
        pub lon_deg: f64,
    }

    #[derive(Deserialize)]
    pub(super) struct Vector {
        pub east_mps: f64,
        pub north_mps: f64,
    }

    impl From<Vector> for crate::env::Current {
        fn from(v: Vector) -> Self {
            crate::env::Current {
                east_mps: v.east_mps,
                north_mps: v.north_mps,
            }
        }
    }

    #[derive(Deserialize)]
    pub(super) struct LastCycle {
        pub current: Option<Vector>,
        pub current_source: Option<String>,
        pub energy_used_wh: Option<f64>,
        pub energy_predicted_wh: Option<f64>,
        pub waypoints_passed: usize,
        pub dead_reckoning_rejected: Option<String>,
    }

    #[derive(Deserialize)]
    pub(super) struct Energy {
        pub factor: f64,
        pub sigma: Option<f64>,
        pub cycles: u32,
        #[serde(default)]
        pub readings: u32,
    }

    #[derive(Deserialize)]
    pub(super) struct End {
        #[serde(flatten)]
        pub end: MissionEnd,
    }

    #[derive(Deserialize)]
    pub(super) struct Inputs {
        pub simulator_version: String,
        pub plan_version: i64,
        pub glider_id: Option<String>,
        pub vehicle_model: String,
        pub currents_dataset: Option<String>,
        pub bathymetry_dataset: Option<String>,
        pub start: Fix,
        pub model: ModelState,
    }

    /// The source word of format 1 (`glider_dead_reckoning`, ...), as the model names it.
    pub(super) fn source(word: &str) -> Option<CurrentSource> {
        serde_json::from_value(serde_json::Value::String(word.to_string())).ok()
    }
}

impl From<format1::Stored> for ForecastRecord {
    fn from(old: format1::Stored) -> Self {
        let v = old.view;
        let source = v
            .last_cycle
            .as_ref()
            .and_then(|c| c.current_source.as_deref())
            .and_then(format1::source);
        let last_cycle = v.last_cycle.map(|c| CycleObservation {
            current: c.current.map(Into::into),
            source,
            energy_used_j: c.energy_used_wh.map(|wh| wh * 3600.0),
            energy_predicted_j: c.energy_predicted_wh.map(|wh| wh * 3600.0),
            waypoints_passed: c.waypoints_passed,
            dead_reckoning_rejected: c.dead_reckoning_rejected,
        });
        Self {
            format: FORECAST_FORMAT,
            id: v.id,
            mission_id: v.mission_id,
            created_at: v.created_at,
            trigger: v.trigger,
            surfacing_id: v.surfacing_id,
            target: v.target_waypoint.map(|t| ForecastTarget {
                index: t.index,
                name: t.name,
                position: GeoPoint::new(t.lat_deg, t.lon_deg),
            }),
            last_cycle,
            provenance: ForecastProvenance {
                simulator_version: v.inputs.simulator_version,
                plan_version: v.inputs.plan_version,
                glider_id: v.inputs.glider_id,
                vehicle_model: v.inputs.vehicle_model,
                currents_dataset: v.inputs.currents_dataset,
                bathymetry_dataset: v.inputs.bathymetry_dataset,
                start: v.inputs.start,
                model: v.inputs.model,
            },
            forecast: Forecast {
                start: v.inputs.start,
                from: v.start,
                steering: v.steering,
                current_estimate: v.current_estimate.map(Into::into),
                current_source: source,
                current_model: v.current_model,
                field_correction: v.field_correction.into(),
                energy_factor: v.energy_calibration.factor,
                energy_factor_sigma: v.energy_calibration.sigma,
                energy_cycles: v.energy_calibration.cycles,
                energy_readings: v.energy_calibration.readings,
                buoyancy: v.buoyancy,
                surface_time_s: v.surface_time_s,
                next_dive: v.next_dive,
                waypoints: v.waypoints,
                end: v.end.end,
                step_budget_spent: None,
                warnings: v.warnings,
                track: old.track,
                model: old.model,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_format_this_version_does_not_know_is_refused_naming_it() {
        let e = ForecastRecord::from_json(r#"{"format": 3, "id": "x"}"#).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("format 3"), "{text}");
        assert!(text.contains("newer glidepath"), "{text}");
    }

    #[test]
    fn a_document_of_neither_format_is_corrupt_not_a_panic() {
        for text in [
            "",
            "[]",
            "{}",
            r#"{"view": 1}"#,
            r#"{"format": "2"}"#,
            "nul",
        ] {
            let e = ForecastRecord::from_json(text).unwrap_err();
            assert!(
                matches!(
                    e,
                    StoreError::Corrupt {
                        what: "forecast",
                        ..
                    }
                ),
                "{text}: {e}"
            );
        }
    }
}
