//! Running a forecast or an ad hoc simulation on the bounded pool, within the step budget, and
//! the record it is stored as.

use super::MissionContext;
use super::datasets::environment;
use super::error::{EngineError, EngineResult};
use crate::env::DatasetKind;
use crate::mission::ResolvedPlan;
use crate::service::AppState;
use crate::store::forecast_record::{
    FORECAST_FORMAT, ForecastProvenance, ForecastRecord, ForecastTarget,
};
use crate::store::forecasts::ForecastRow;
use crate::store::new_id;
use crate::supervision::{CycleObservation, ForecastInputs, ModelState, forecast};
use crate::vehicle::Vehicle;
use std::sync::Arc;
use std::time::Instant;

impl AppState {
    /// The forecast from `model` (whose last fix is the start), as a record and as the row that
    /// stores it.
    pub async fn compute_forecast(
        &self,
        ctx: &MissionContext,
        model: ModelState,
        last_cycle: Option<CycleObservation>,
        trigger: &str,
        surfacing_id: Option<String>,
        job_id: Option<String>,
    ) -> EngineResult<(ForecastRecord, ForecastRow)> {
        let fix = model
            .last_fix
            .ok_or_else(|| EngineError::InvalidReport("the internal model has no fix".into()))?;
        let (currents, bathymetry) = self.datasets_at(&fix).await?;
        let budget = self.config.max_forecast_steps;
        let resolved = Arc::new(ctx.resolved.with_step_budget(budget));
        let vehicle = ctx.vehicle.clone();
        let model_before = model.clone();
        let slot = self.engine.forecast_slot(trigger == "surfacing").await?;
        let started = Instant::now();
        let currents_loaded = currents.as_ref().map(|(_, l)| l.clone());
        let bathymetry_loaded = bathymetry.as_ref().map(|(_, l)| l.clone());
        let result = tokio::task::spawn_blocking(move || {
            let _slot = slot;
            let (field, seabed) =
                environment(currents_loaded.as_deref(), bathymetry_loaded.as_deref());
            let inputs = ForecastInputs {
                plan: &resolved,
                vehicle: vehicle.as_ref(),
                currents: field,
                bathymetry: seabed,
            };
            forecast(&inputs, &model)
        })
        .await
        .map_err(|e| EngineError::Internal(format!("the forecast failed: {e}")))?
        .map_err(EngineError::InvalidReport)?;
        if let Some(steps) = result.step_budget_spent {
            return Err(EngineError::TooCostly { steps, budget });
        }
        if !(result.end.time_s.is_finite()
            && result.end.energy_left_percent.is_finite()
            && result.energy_factor.is_finite())
        {
            return Err(EngineError::InvalidReport(
                "the forecast from this report is not finite: check the battery and time fields"
                    .into(),
            ));
        }
        self.metrics
            .forecast_seconds
            .get_or_create(&crate::service::metrics::TriggerLabels {
                trigger: trigger.to_string(),
            })
            .observe(started.elapsed().as_secs_f64());

        let plan = &ctx.resolved;
        let record = ForecastRecord {
            format: FORECAST_FORMAT,
            id: new_id(),
            mission_id: ctx.mission.id.clone(),
            created_at: crate::service::now_rfc3339(),
            trigger: trigger.to_string(),
            surfacing_id,
            target: result.steering.map(|s| ForecastTarget {
                index: s.target_index,
                name: plan.waypoint_names[s.target_index].clone(),
                position: plan.waypoints[s.target_index].0,
            }),
            last_cycle,
            provenance: ForecastProvenance {
                simulator_version: format!("glidepath {}", env!("CARGO_PKG_VERSION")),
                plan_version: ctx.mission.plan_version,
                glider_id: ctx.mission.glider_id.clone(),
                vehicle_model: ctx.vehicle.model_name().to_string(),
                currents_dataset: currents.map(|(d, _)| d.id),
                bathymetry_dataset: bathymetry.map(|(d, _)| d.id),
                start: fix,
                model: model_before,
            },
            forecast: result,
        };
        let row = ForecastRow {
            id: record.id.clone(),
            mission_id: record.mission_id.clone(),
            trigger: record.trigger.clone(),
            surfacing_id: record.surfacing_id.clone(),
            job_id,
            plan_version: ctx.mission.plan_version,
            created_at: record.created_at.clone(),
            body: record.to_json(),
        };
        Ok((record, row))
    }

    /// An ad hoc run of a plan from launch through the newest datasets covering its start
    /// (still water and deep ocean where there are none). Returns the result and the dataset
    /// ids used.
    pub async fn simulate_plan(
        &self,
        plan: ResolvedPlan,
        vehicle: Arc<dyn Vehicle>,
    ) -> EngineResult<(
        crate::mission::MissionResult,
        Option<String>,
        Option<String>,
    )> {
        let currents = self
            .dataset(DatasetKind::Currents, plan.start_time_s, plan.start)
            .await?;
        let bathymetry = self
            .dataset(DatasetKind::Bathymetry, plan.start_time_s, plan.start)
            .await?;
        let c = currents.as_ref().map(|(_, l)| l.clone());
        let b = bathymetry.as_ref().map(|(_, l)| l.clone());
        let budget = self.config.max_forecast_steps;
        let plan = plan.with_step_budget(budget);
        let slot = self.engine.forecast_slot(false).await?;
        let result = tokio::task::spawn_blocking(move || {
            let _slot = slot;
            let (field, seabed) = environment(c.as_deref(), b.as_deref());
            crate::mission::run_mission(
                &plan,
                vehicle.as_ref(),
                crate::env::Environment::new(field, seabed),
                crate::mission::MissionState::at_launch(&plan),
                &mut crate::dive::NoSteps,
            )
        })
        .await
        .map_err(|e| EngineError::Internal(format!("the simulation failed: {e}")))?;
        if let crate::mission::StopReason::StepBudgetSpent { steps } = result.metrics.stop_reason {
            return Err(EngineError::TooCostly { steps, budget });
        }
        Ok((
            result,
            currents.map(|(d, _)| d.id),
            bathymetry.map(|(d, _)| d.id),
        ))
    }
}
