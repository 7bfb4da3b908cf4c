//! A forecast's ensemble for the service: drawn as the mission's settings say (members, stated
//! errors, recovery points, extra current datasets) over the server's defaults, computed in the
//! background after the heading is answered, stored beside the forecast, and a warning on the
//! mission when the next cycle would cross the point of no return.

use super::datasets::{Loaded, environment};
use super::error::{EngineError, EngineResult};
use crate::env::CurrentField;
use crate::mission::ResolvedPlan;
use crate::mission::guidance::BearingWithCompensation;
use crate::service::AppState;
use crate::store::forecast_record::ForecastRecord;
use crate::supervision::ForecastInputs;
use crate::supervision::ensemble::no_return::RecoverySpec;
use crate::supervision::ensemble::{
    EnsembleConfig, EnsembleForecast, EnsembleInputs, MAX_MEMBERS, RecoveryPoint, ensemble_forecast,
};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use tracing::Instrument;
use utoipa::ToSchema;

/// How a mission's ensembles are drawn. Every field is optional: what is not set comes from the
/// server (`ensemble_members`) or the ensemble's defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionEnsemble {
    /// Members of each forecast's ensemble for this mission (0: none); absent: the server's
    /// `ensemble_members`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub members: Option<usize>,
    /// The stated σ of the current error, m/s per component; absent: the model's residuals
    /// (or its prior, before three cycles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_sigma_mps: Option<f64>,
    /// Correlation length (km) and time (hours) of the current error (defaults 30 km, 48 h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_length_km: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_time_h: Option<f64>,
    /// σ of the time at the surface, s (default 60), and of a GPS fix, m (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_time_sigma_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gps_sigma_m: Option<f64>,
    /// The level the pilot must not go below, percent (default 15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_battery_percent: Option<f64>,
    /// Seed of the draws (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Where the glider could be recovered (`"launch"`, `{"waypoint": NAME}`,
    /// `{"harbour": {name, lat_deg, lon_deg, validation_distance_m}}`): with any, every
    /// ensemble has the point of no return, and the mission is warned when the next cycle
    /// would cross it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub recovery: Vec<RecoverySpec>,
    /// Registered current datasets flown besides the one covering the glider: member `k`
    /// flies dataset `k mod n` (a multi-model ensemble).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub current_datasets: Vec<String>,
}

impl MissionEnsemble {
    /// The members this mission's ensembles fly on a server configured with `server_members`.
    pub fn members(&self, server_members: usize) -> usize {
        self.members.unwrap_or(server_members)
    }

    /// The draw: the settings over the defaults.
    pub fn config(&self, server_members: usize) -> EnsembleConfig {
        let d = EnsembleConfig::default();
        EnsembleConfig {
            members: self.members(server_members),
            seed: self.seed.unwrap_or(d.seed),
            current_sigma_mps: self.current_sigma_mps.or(d.current_sigma_mps),
            current_length_km: self.current_length_km.unwrap_or(d.current_length_km),
            current_time_h: self.current_time_h.unwrap_or(d.current_time_h),
            surface_time_sigma_s: self.surface_time_sigma_s.unwrap_or(d.surface_time_sigma_s),
            gps_sigma_m: self.gps_sigma_m.unwrap_or(d.gps_sigma_m),
            low_battery_percent: self.low_battery_percent.unwrap_or(d.low_battery_percent),
            fan_interval_h: d.fan_interval_h,
        }
    }

    /// The recovery points on `plan`.
    pub fn recovery_points(&self, plan: &ResolvedPlan) -> Result<Vec<RecoveryPoint>, String> {
        self.recovery.iter().map(|r| r.resolve(plan)).collect()
    }

    /// What is wrong with the settings for `plan`, if anything (the datasets are checked
    /// against the store by the API).
    pub fn check(&self, plan: &ResolvedPlan) -> Result<(), String> {
        if let Some(n) = self.members
            && n > MAX_MEMBERS
        {
            return Err(format!("members: {n} is outside 0 (none) to {MAX_MEMBERS}"));
        }
        // `members` 0 switches ensembles off; the rest is checked as drawn.
        self.config(1).check()?;
        self.recovery_points(plan)?;
        if self.current_datasets.len() > 16 {
            return Err(format!(
                "current_datasets: at most 16, got {}",
                self.current_datasets.len()
            ));
        }
        Ok(())
    }
}

impl AppState {
    /// A mission's ensemble settings (the defaults where a pilot set none).
    pub async fn mission_ensemble(&self, mission_id: &str) -> EngineResult<MissionEnsemble> {
        match self.store.mission_ensemble(mission_id).await? {
            None => Ok(MissionEnsemble::default()),
            Some(body) => serde_json::from_str(&body).map_err(|e| {
                EngineError::Internal(format!(
                    "the ensemble settings of mission {mission_id} are unreadable: {e}"
                ))
            }),
        }
    }

    /// The ensemble of a stored forecast, from what the forecast was computed from (its model
    /// state and the datasets covering its start) and the mission's settings, on the forecast
    /// pool behind the surfacings a glider waits for; stored beside the forecast. A point of
    /// no return the next cycle would cross is also a mission event (`point_of_no_return`).
    pub async fn compute_ensemble(
        &self,
        resolved: Arc<ResolvedPlan>,
        vehicle: Arc<dyn Vehicle>,
        record: &ForecastRecord,
    ) -> EngineResult<EnsembleForecast> {
        let settings = self.mission_ensemble(&record.mission_id).await?;
        let config = settings.config(self.config.ensemble_members);
        if config.members == 0 {
            return Err(EngineError::InvalidReport(
                "ensembles are off for this mission (members = 0)".into(),
            ));
        }
        let recovery = settings
            .recovery_points(&resolved)
            .map_err(EngineError::InvalidReport)?;
        let fix = record.provenance.start;
        let (currents, bathymetry) = self.datasets_at(&fix).await?;
        let mut others: Vec<Arc<Loaded>> = Vec::new();
        for id in &settings.current_datasets {
            match self.dataset_by_id(id).await? {
                Ok((row, loaded)) if matches!(*loaded, Loaded::Currents(_)) => {
                    if Some(&row.id) != currents.as_ref().map(|(c, _)| &c.id) {
                        others.push(loaded);
                    }
                }
                Ok(_) => {
                    tracing::warn!(dataset = %id, "not a currents dataset: left out of the ensemble")
                }
                Err(e) => tracing::warn!(dataset = %id, error = %e, "left out of the ensemble"),
            }
        }
        let resolved = Arc::new(resolved.with_step_budget(self.config.max_forecast_steps));
        let model = record.provenance.model.clone();
        let slot = self.engine.forecast_slot(false).await?;
        let currents_loaded = currents.as_ref().map(|(_, l)| l.clone());
        let bathymetry_loaded = bathymetry.as_ref().map(|(_, l)| l.clone());
        let ensemble = tokio::task::spawn_blocking(move || {
            let _slot = slot;
            let (field, seabed) =
                environment(currents_loaded.as_deref(), bathymetry_loaded.as_deref());
            let other_fields: Vec<&dyn CurrentField> = others
                .iter()
                .map(|l| environment(Some(l), None).0)
                .collect();
            let inputs = EnsembleInputs {
                forecast: ForecastInputs {
                    plan: &resolved,
                    vehicle: vehicle.as_ref(),
                    currents: field,
                    bathymetry: seabed,
                },
                other_currents: &other_fields,
                density: None,
                recovery: &recovery,
            };
            ensemble_forecast(&inputs, &model, &config, &BearingWithCompensation)
        })
        .await
        .map_err(|e| EngineError::Internal(format!("the ensemble failed: {e}")))?
        .map_err(EngineError::InvalidReport)?;
        let body = serde_json::to_string(&ensemble)
            .map_err(|e| EngineError::Internal(format!("the ensemble is not JSON: {e}")))?;
        let now = crate::service::now_rfc3339();
        self.store.insert_ensemble(&record.id, &now, &body).await?;
        if let Some(w) = ensemble
            .point_of_no_return
            .as_ref()
            .and_then(|p| p.warning.as_ref())
        {
            tracing::warn!(mission = %record.mission_id, forecast = %record.id, "{}", w.message);
            let detail = format!("forecast {}: {}", record.id, w.message);
            self.store
                .mission_warning(&record.mission_id, &w.code, &detail, &now)
                .await?;
        }
        Ok(ensemble)
    }

    /// Computes and stores a forecast's ensemble in the background when the mission's
    /// ensembles are on: the heading is answered first, and the ensemble joins the forecast
    /// (`GET …/forecast`) when it is done. `members` is what the mission's settings give.
    pub fn spawn_ensemble(
        &self,
        resolved: Arc<ResolvedPlan>,
        vehicle: Arc<dyn Vehicle>,
        record: ForecastRecord,
        members: usize,
    ) {
        if members == 0 {
            return;
        }
        let state = self.clone();
        let span = tracing::info_span!("ensemble", forecast = %record.id);
        tokio::spawn(
            async move {
                if let Err(e) = state.compute_ensemble(resolved, vehicle, &record).await {
                    tracing::warn!("the ensemble of forecast {} failed: {e}", record.id);
                }
            }
            .instrument(span),
        );
    }

    /// The stored ensemble of a forecast, if computed.
    pub async fn stored_ensemble(
        &self,
        forecast_id: &str,
    ) -> EngineResult<Option<EnsembleForecast>> {
        match self.store.ensemble(forecast_id).await? {
            None => Ok(None),
            Some(body) => serde_json::from_str(&body).map(Some).map_err(|e| {
                EngineError::Internal(format!(
                    "the stored ensemble of {forecast_id} is unreadable: {e}"
                ))
            }),
        }
    }
}
