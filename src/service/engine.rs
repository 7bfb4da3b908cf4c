//! Forecasts for the service: the mission's plan and glider from the store, the newest dataset
//! that covers the glider, the internal model ([`crate::supervision`]) and the stored answer.
//!
//! Datasets are loaded once per server and kept (a cache, rebuilt from the files after a
//! restart). Forecasts run on the blocking pool, at most `forecast_threads` at a time, so that a
//! burst of surfacings queues instead of thrashing. A surfacing's forecast (a glider waits at the
//! surface for its heading) may take any free slot; every other forecast (starts, replans,
//! amendments, telemetry, simulations) leaves one slot to them, so that expensive starts cannot
//! hold every slot while a glider waits. Each forecast is also bounded in steps
//! (`max_forecast_steps`): a plan that needs more is refused (422), not run for minutes.

use super::AppState;
use super::problem::{ApiResult, Problem};
use crate::env::DatasetKind;
use crate::env::analytic::{DeepOcean, UniformCurrent};
use crate::env::grid::bathymetry::GridBathymetry;
use crate::env::grid::currents::GridCurrentField;
use crate::env::netcdf::bathymetry::load_bathymetry;
use crate::env::netcdf::currents::{Window, load_currents};
use crate::env::{Bathymetry, Current, CurrentField};
use crate::geo::GeoPoint;
use crate::mission::{MissionPlan, ResolvedPlan};
use crate::report::rfc3339;
use crate::store::datasets::DatasetRow;
use crate::store::forecasts::ForecastRow;
use crate::store::gliders::GliderRow;
use crate::store::missions::MissionRow;
use crate::store::{from_json, new_id, to_json};
use crate::supervision::trim::BuoyancyFit;
use crate::supervision::{
    CurrentModelView, CurrentSource, CycleObservation, Fix, ForecastInputs, ForecastStart,
    MissionEnd, ModelState, PredictedDive, Steering, Warning, WaypointForecast, forecast,
};
use crate::vehicle::seaexplorer::SeaExplorer;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use utoipa::ToSchema;

/// A current vector with its speed and direction, for people.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CurrentView {
    pub east_mps: f64,
    pub north_mps: f64,
    pub speed_mps: f64,
    /// Direction the current flows towards, degrees true.
    pub direction_deg: f64,
}

impl From<Current> for CurrentView {
    fn from(c: Current) -> Self {
        Self {
            east_mps: c.east_mps,
            north_mps: c.north_mps,
            speed_mps: c.speed_mps(),
            direction_deg: c.direction_deg(),
        }
    }
}

/// What the last cycle showed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct LastCycleView {
    /// Mean current over the cycle, from dead reckoning against the GPS fix.
    pub current: Option<CurrentView>,
    /// `glider_dead_reckoning`, `model_dead_reckoning` or `glider_estimate`.
    pub current_source: Option<String>,
    /// Energy the glider reported using over the cycle, Wh.
    pub energy_used_wh: Option<f64>,
    /// Energy the uncorrected model predicted for it, Wh.
    pub energy_predicted_wh: Option<f64>,
    pub waypoints_passed: usize,
    /// Why the glider's dead-reckoned position was set aside (the model dead-reckoned itself).
    pub dead_reckoning_rejected: Option<String>,
}

impl From<CycleObservation> for LastCycleView {
    fn from(o: CycleObservation) -> Self {
        let source_name = |s: CurrentSource| {
            serde_json::to_value(s)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        };
        Self {
            current: o.current.map(CurrentView::from),
            current_source: o.source.map(source_name),
            energy_used_wh: o.energy_used_j.map(|j| j / 3600.0),
            energy_predicted_wh: o.energy_predicted_j.map(|j| j / 3600.0),
            waypoints_passed: o.waypoints_passed,
            dead_reckoning_rejected: o.dead_reckoning_rejected,
        }
    }
}

/// The consumption correction: the glider's consumption against the model's, estimated from
/// its battery readings (a Bayesian estimate from the configured factor 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct EnergyCalibrationView {
    pub factor: f64,
    /// One standard deviation of the factor.
    pub sigma: Option<f64>,
    /// Cycles whose predicted consumption the readings were compared with.
    pub cycles: u32,
    /// Battery readings taken in.
    #[serde(default)]
    pub readings: u32,
}

/// The waypoint the glider heads for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TargetView {
    pub index: usize,
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub distance_m: f64,
}

/// The end of the mission as forecast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct EndView {
    pub time: String,
    #[serde(flatten)]
    pub end: MissionEnd,
}

/// What a forecast was computed from, enough to compute it again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ForecastInputsView {
    pub simulator_version: String,
    pub plan_version: i64,
    pub glider_id: Option<String>,
    pub vehicle_model: String,
    pub currents_dataset: Option<String>,
    pub bathymetry_dataset: Option<String>,
    /// The fix the forecast starts from.
    #[schema(value_type = Object)]
    pub start: Fix,
    /// The internal model state the forecast was computed from.
    #[schema(value_type = Object)]
    pub model: ModelState,
}

/// A forecast of the rest of a mission, and the heading to steer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ForecastView {
    pub id: String,
    pub mission_id: String,
    pub created_at: String,
    /// `start`, `surfacing`, `replan` or `request`.
    pub trigger: String,
    pub surfacing_id: Option<String>,
    pub target_waypoint: Option<TargetView>,
    /// Bearing, heading to steer and the compensation alone; absent once the plan is done.
    pub steering: Option<Steering>,
    /// Where the forecast starts: the fix, or (from a telemetry file) the end of the dive
    /// logged after it, dead-reckoned. (Absent from forecasts stored before it was given.)
    #[serde(default)]
    pub start: ForecastStart,
    /// The current the heading compensates over the next cycle (field, mean correction and
    /// predicted tide).
    pub current_estimate: Option<CurrentView>,
    /// Which current the model uses, and why: the mean correction of the field and the tides.
    #[serde(default)]
    pub current_model: CurrentModelView,
    pub last_cycle: Option<LastCycleView>,
    /// What the internal model adds to the current field for the rest of the mission.
    pub field_correction: CurrentView,
    pub energy_calibration: EnergyCalibrationView,
    /// The trim and buoyancy terms learned from the glider's logged dives, when there are any.
    pub buoyancy: Option<BuoyancyFit>,
    /// Time at the surface the forecast flies with, s (the logs' median once they show it).
    #[serde(default)]
    pub surface_time_s: f64,
    /// The next dive as the model expects the glider to fly it.
    pub next_dive: Option<PredictedDive>,
    /// Every waypoint still ahead, with the forecast arrival and battery.
    pub waypoints: Vec<WaypointForecast>,
    pub end: EndView,
    pub warnings: Vec<Warning>,
    pub inputs: ForecastInputsView,
}

/// A forecast as stored: the answer, its track and the model state after it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredForecast {
    pub view: ForecastView,
    /// Forecast surfacings: (time s, lat, lon, battery %).
    pub track: Vec<[f64; 4]>,
    pub model: ModelState,
}

/// A dataset loaded into memory.
enum Loaded {
    Currents(GridCurrentField),
    Bathymetry(GridBathymetry),
}

/// Still water and deep ocean where no dataset covers the glider.
static STILL_WATER: UniformCurrent = UniformCurrent(Current::ZERO);

/// The loaded datasets as the core's fields.
fn environment<'a>(
    currents: Option<&'a Loaded>,
    bathymetry: Option<&'a Loaded>,
) -> (&'a dyn CurrentField, &'a dyn Bathymetry) {
    let field: &dyn CurrentField = match currents {
        Some(Loaded::Currents(f)) => f,
        _ => &STILL_WATER,
    };
    let seabed: &dyn Bathymetry = match bathymetry {
        Some(Loaded::Bathymetry(b)) => b,
        _ => &DeepOcean,
    };
    (field, seabed)
}

/// Per-server caches and the forecast limiter.
pub struct Engine {
    datasets: Mutex<HashMap<String, Arc<Loaded>>>,
    /// Forecasts running at once.
    slots: Arc<Semaphore>,
    /// Of those, forecasts no glider waits for (one fewer, at least one).
    background_slots: Arc<Semaphore>,
    /// One lock per mission, so that this server works on one surfacing of a mission at a time
    /// (the database's revision check keeps servers from overwriting each other).
    locks: Mutex<HashMap<String, Arc<tokio::sync::Mutex<()>>>>,
}

impl Engine {
    pub fn new(threads: usize) -> Self {
        let n = if threads == 0 {
            std::thread::available_parallelism().map_or(2, |n| n.get())
        } else {
            threads
        };
        Self {
            datasets: Mutex::new(HashMap::new()),
            slots: Arc::new(Semaphore::new(n)),
            background_slots: Arc::new(Semaphore::new(n.saturating_sub(1).max(1))),
            locks: Mutex::new(HashMap::new()),
        }
    }

    /// A slot to run a forecast in; `glider_waits` for a surfacing's. Held by the blocking task
    /// itself, so that a request given up on (timed out) keeps its slot until the computation
    /// really ends.
    async fn forecast_slot(&self, glider_waits: bool) -> ApiResult<ForecastSlot> {
        let closed = |_| Problem::unavailable("the server is shutting down");
        let background = if glider_waits {
            None
        } else {
            Some(
                self.background_slots
                    .clone()
                    .acquire_owned()
                    .await
                    .map_err(closed)?,
            )
        };
        let slot = self.slots.clone().acquire_owned().await.map_err(closed)?;
        Ok(ForecastSlot {
            _slot: slot,
            _background: background,
        })
    }

    pub fn mission_lock(&self, mission_id: &str) -> Arc<tokio::sync::Mutex<()>> {
        let mut locks = self.locks.lock().unwrap_or_else(|e| e.into_inner());
        locks
            .entry(mission_id.to_string())
            .or_insert_with(|| Arc::new(tokio::sync::Mutex::new(())))
            .clone()
    }

    fn cached(&self, id: &str) -> Option<Arc<Loaded>> {
        self.datasets
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(id)
            .cloned()
    }

    fn keep(&self, id: &str, loaded: Arc<Loaded>) {
        self.datasets
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(id.to_string(), loaded);
    }
}

/// A forecast's place on the pool, given back when dropped.
struct ForecastSlot {
    _slot: OwnedSemaphorePermit,
    _background: Option<OwnedSemaphorePermit>,
}

/// The answer to a forecast or simulation that took the server's step budget.
fn too_costly(steps: u64, budget: u64) -> Problem {
    Problem::new(
        axum::http::StatusCode::UNPROCESSABLE_ENTITY,
        "forecast-too-costly",
        format!(
            "the simulation was stopped after {steps} steps (this server's max_forecast_steps is \
             {budget}): the plan costs more than the server runs per forecast; use adaptive \
             steps (time_step.mode = \"adaptive\"), a larger fixed step or a shorter \
             limits.max_duration_days"
        ),
    )
    .with_field("plan.time_step")
}

/// A mission with everything needed to simulate it.
pub struct MissionContext {
    pub mission: MissionRow,
    pub plan: MissionPlan,
    pub glider: Option<GliderRow>,
    pub vehicle: Arc<SeaExplorer>,
    pub resolved: Arc<ResolvedPlan>,
}

/// The vehicle of a registered glider: the SeaExplorer configuration with its overrides.
pub fn vehicle_for(glider: Option<&GliderRow>) -> Result<SeaExplorer, Problem> {
    let base = SeaExplorer::default_config();
    let Some(g) = glider else {
        return Ok(base);
    };
    let overrides: serde_json::Value = serde_json::from_str(&g.calibration)
        .map_err(|e| Problem::internal(format!("glider {} calibration: {e}", g.name)))?;
    if overrides.as_object().is_none_or(|o| o.is_empty()) {
        return Ok(base);
    }
    let config = base
        .config()
        .with_overrides(&overrides, &format!("glider {} calibration", g.name))
        .map_err(|e| Problem::invalid("calibration", e.to_string()))?;
    Ok(SeaExplorer::new(config))
}

/// The glider a request names (id or name) in `field`, if it names one.
pub async fn named_glider(
    state: &AppState,
    field: &str,
    glider: Option<&str>,
) -> ApiResult<Option<GliderRow>> {
    match glider {
        Some(g) => {
            Ok(Some(state.store.glider(g).await?.ok_or_else(|| {
                Problem::invalid(field, format!("no glider `{g}`"))
            })?))
        }
        None => Ok(None),
    }
}

/// Checks a plan against a vehicle (and the glider's pack and sensors) and resolves it.
pub fn resolve_plan(
    plan: &MissionPlan,
    glider: Option<&GliderRow>,
    vehicle: &SeaExplorer,
) -> Result<(MissionPlan, ResolvedPlan), Problem> {
    let mut plan = plan.clone();
    // The plan's own pack must be one even when the glider's replaces it: it is stored.
    if crate::vehicle::Vehicle::battery_pack(vehicle, &plan.battery_pack).is_none() {
        return Err(Problem::invalid(
            "plan.battery_pack",
            format!("unknown battery pack `{}`", plan.battery_pack),
        ));
    }
    if let Some(g) = glider {
        if let Some(pack) = &g.battery_pack {
            plan.battery_pack = pack.clone();
        }
        let sensors: Vec<String> = serde_json::from_str(&g.sensors).unwrap_or_default();
        if !sensors.is_empty() {
            for (i, p) in plan.payload_profiles.iter().enumerate() {
                for (k, s) in p.sensors.iter().enumerate() {
                    if !sensors
                        .iter()
                        .any(|have| have.eq_ignore_ascii_case(s.name()))
                    {
                        return Err(Problem::invalid(
                            &format!("plan.payload_profiles[{i}].sensors[{k}]"),
                            format!(
                                "glider {} does not carry the sensor `{}` (it carries: {})",
                                g.name,
                                s.name(),
                                sensors.join(", ")
                            ),
                        ));
                    }
                }
            }
        }
    }
    let resolved = plan.validate(vehicle, "plan").map_err(|e| {
        let field = if e.field.is_empty() {
            "plan".to_string()
        } else {
            format!("plan.{}", e.field)
        };
        Problem::invalid(&field, e.message.clone())
    })?;
    Ok((plan, resolved))
}

impl AppState {
    /// A mission with its current plan, glider and vehicle.
    pub async fn mission_context(&self, mission: MissionRow) -> ApiResult<MissionContext> {
        let version = self
            .store
            .plan_version(&mission.id, mission.plan_version)
            .await?
            .ok_or_else(|| Problem::internal(format!("mission {} lost its plan", mission.id)))?;
        let plan: MissionPlan = from_json("mission plan", &version.plan)?;
        let glider = match &mission.glider_id {
            Some(id) => self.store.glider(id).await?,
            None => None,
        };
        let vehicle = vehicle_for(glider.as_ref())?;
        let (plan, resolved) = resolve_plan(&plan, glider.as_ref(), &vehicle)?;
        Ok(MissionContext {
            mission,
            plan,
            glider,
            vehicle: Arc::new(vehicle),
            resolved: Arc::new(resolved),
        })
    }

    /// The seabed at `position` in the newest bathymetry dataset covering it (for checking
    /// waypoints outside a forecast), or `None` where none does.
    pub(crate) async fn sounding(
        &self,
        time_s: f64,
        position: GeoPoint,
    ) -> ApiResult<Option<crate::mission::seabed::Sounding>> {
        let Some((row, loaded)) = self
            .dataset(DatasetKind::Bathymetry, time_s, position)
            .await?
        else {
            return Ok(None);
        };
        let (_, seabed) = environment(None, Some(&loaded));
        Ok(seabed
            .seabed_depth_m(position)
            .map(|depth_m| crate::mission::seabed::Sounding {
                depth_m,
                source: format!("bathymetry dataset `{}`", row.name),
            }))
    }

    /// The newest registered dataset of `kind` covering the point and time, loaded. A dataset
    /// that cannot be loaded (its file gone or broken) is marked failed, with the reason, and
    /// the next newest is used, down to none (still water, deep ocean).
    async fn dataset(
        &self,
        kind: DatasetKind,
        time_s: f64,
        position: GeoPoint,
    ) -> ApiResult<Option<(DatasetRow, Arc<Loaded>)>> {
        for _ in 0..8 {
            let Some(row) = self
                .store
                .newest_dataset_covering(kind, time_s, position.lat_deg, position.lon_deg)
                .await?
            else {
                return Ok(None);
            };
            if let Some(loaded) = self.engine.cached(&row.id) {
                return Ok(Some((row, loaded)));
            }
            let path = PathBuf::from(row.local_path.clone().unwrap_or_else(|| row.source.clone()));
            let r = row.clone();
            let loaded = tokio::task::spawn_blocking(move || -> Result<Loaded, String> {
                match r.kind {
                    DatasetKind::Currents => load_currents(
                        &[path],
                        r.east_var.as_deref(),
                        r.north_var.as_deref(),
                        Window {
                            region: None,
                            time: None,
                        },
                    )
                    .map(|(f, _)| Loaded::Currents(f))
                    .map_err(|e| e.to_string()),
                    DatasetKind::Bathymetry => load_bathymetry(&path, r.variable.as_deref(), None)
                        .map(|(b, _)| Loaded::Bathymetry(b))
                        .map_err(|e| e.to_string()),
                }
            })
            .await
            .map_err(|e| Problem::internal(e.to_string()))?;
            match loaded {
                Ok(loaded) => {
                    let loaded = Arc::new(loaded);
                    self.engine.keep(&row.id, loaded.clone());
                    return Ok(Some((row, loaded)));
                }
                Err(e) => {
                    tracing::error!(dataset = %row.id, name = %row.name, error = %e, "dataset cannot be loaded: marked failed");
                    self.store
                        .dataset_failed(&row.id, &format!("cannot be loaded: {e}"))
                        .await?;
                }
            }
        }
        Ok(None)
    }

    /// The forecast from `model` (whose last fix is the start), stored as a row ready to insert.
    pub async fn compute_forecast(
        &self,
        ctx: &MissionContext,
        model: ModelState,
        last_cycle: Option<LastCycleView>,
        trigger: &str,
        surfacing_id: Option<String>,
        job_id: Option<String>,
    ) -> ApiResult<(StoredForecast, ForecastRow)> {
        let fix = model
            .last_fix
            .ok_or_else(|| Problem::internal("the internal model has no fix"))?;
        let currents = self
            .dataset(DatasetKind::Currents, fix.time_s, fix.position)
            .await?;
        let bathymetry = self
            .dataset(DatasetKind::Bathymetry, fix.time_s, fix.position)
            .await?;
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
        .map_err(|e| Problem::internal(format!("the forecast failed: {e}")))?
        .map_err(|e| Problem::invalid("surfacing", e))?;
        if let Some(steps) = result.step_budget_spent {
            return Err(too_costly(steps, budget));
        }
        if !(result.end.time_s.is_finite()
            && result.end.energy_left_percent.is_finite()
            && result.energy_factor.is_finite())
        {
            return Err(Problem::invalid(
                "surfacing",
                "the forecast from this report is not finite: check the battery and time fields",
            ));
        }
        self.metrics
            .forecast_seconds
            .get_or_create(&super::metrics::TriggerLabels {
                trigger: trigger.to_string(),
            })
            .observe(started.elapsed().as_secs_f64());

        let plan = &ctx.resolved;
        let id = new_id();
        let created_at = super::now_rfc3339();
        let target_waypoint = result.steering.map(|s| {
            let (p, _) = plan.waypoints[s.target_index];
            TargetView {
                index: s.target_index,
                name: plan.waypoint_names[s.target_index].clone(),
                lat_deg: p.lat_deg,
                lon_deg: p.lon_deg,
                distance_m: s.distance_to_target_m,
            }
        });
        let view = ForecastView {
            id: id.clone(),
            mission_id: ctx.mission.id.clone(),
            created_at: created_at.clone(),
            trigger: trigger.to_string(),
            surfacing_id: surfacing_id.clone(),
            target_waypoint,
            steering: result.steering,
            start: result.from.clone(),
            current_estimate: result.current_estimate.map(CurrentView::from),
            current_model: result.current_model.clone(),
            last_cycle,
            field_correction: result.field_correction.into(),
            energy_calibration: EnergyCalibrationView {
                factor: result.energy_factor,
                sigma: result.energy_factor_sigma,
                cycles: result.energy_cycles,
                readings: result.energy_readings,
            },
            buoyancy: result.buoyancy,
            surface_time_s: result.surface_time_s,
            next_dive: result.next_dive,
            waypoints: result.waypoints,
            end: EndView {
                time: rfc3339(result.end.time_s),
                end: result.end,
            },
            warnings: result.warnings,
            inputs: ForecastInputsView {
                simulator_version: format!("glidepath {}", env!("CARGO_PKG_VERSION")),
                plan_version: ctx.mission.plan_version,
                glider_id: ctx.mission.glider_id.clone(),
                vehicle_model: "SeaExplorer".into(),
                currents_dataset: currents.map(|(d, _)| d.id),
                bathymetry_dataset: bathymetry.map(|(d, _)| d.id),
                start: fix,
                model: model_before,
            },
        };
        let stored = StoredForecast {
            view,
            track: result.track,
            model: result.model,
        };
        let row = ForecastRow {
            id,
            mission_id: ctx.mission.id.clone(),
            trigger: trigger.to_string(),
            surfacing_id,
            job_id,
            plan_version: ctx.mission.plan_version,
            created_at,
            body: to_json(&stored),
        };
        Ok((stored, row))
    }

    /// An ad hoc run of a plan from launch through the newest datasets covering its start
    /// (still water and deep ocean where there are none). Returns the result and the dataset
    /// ids used.
    pub async fn simulate_plan(
        &self,
        plan: ResolvedPlan,
        vehicle: SeaExplorer,
    ) -> ApiResult<(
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
                &vehicle,
                crate::env::Environment::new(field, seabed),
                crate::mission::MissionState::at_launch(&plan),
                &mut crate::dive::NoSteps,
            )
        })
        .await
        .map_err(|e| Problem::internal(format!("the simulation failed: {e}")))?;
        if let crate::mission::StopReason::StepBudgetSpent { steps } = result.metrics.stop_reason {
            return Err(too_costly(steps, budget));
        }
        Ok((
            result,
            currents.map(|(d, _)| d.id),
            bathymetry.map(|(d, _)| d.id),
        ))
    }

    /// The newest forecast of a mission, parsed.
    pub async fn latest_forecast(&self, mission_id: &str) -> ApiResult<Option<StoredForecast>> {
        match self.store.latest_forecast(mission_id).await? {
            Some(row) => Ok(Some(from_json("forecast", &row.body)?)),
            None => Ok(None),
        }
    }

    /// Forecasts the mission again from its latest model state (a new dataset, an amendment,
    /// the periodic replan), unless a surfacing changed it meanwhile.
    pub async fn replan(
        &self,
        mission_id: &str,
        trigger: &str,
        job_id: Option<String>,
    ) -> ApiResult<Option<StoredForecast>> {
        self.replan_with(mission_id, trigger, job_id, false, &|_| {})
            .await
    }

    /// Changes the mission's model (what a telemetry file taught it) and forecasts again; the
    /// mission must be flown and have a forecast (it has one from its start).
    pub async fn update_model(
        &self,
        mission_id: &str,
        trigger: &str,
        change: impl Fn(&mut ModelState) + Send + Sync,
    ) -> ApiResult<StoredForecast> {
        // One change of a mission's model at a time on this server, like surfacings.
        let lock = self.engine.mission_lock(mission_id);
        let _guard = lock.lock().await;
        // A completed mission still learns from its last files (the payload file of the cycle
        // that completed it).
        self.replan_with(mission_id, trigger, None, true, &change)
            .await?
            .ok_or_else(|| {
                Problem::conflict(format!(
                    "mission {mission_id} is not being flown (or has no forecast yet): it takes no telemetry"
                ))
            })
    }

    async fn replan_with(
        &self,
        mission_id: &str,
        trigger: &str,
        job_id: Option<String>,
        completed_too: bool,
        change: &(dyn Fn(&mut ModelState) + Send + Sync),
    ) -> ApiResult<Option<StoredForecast>> {
        for _ in 0..5 {
            let Some(mission) = self.store.mission(mission_id).await? else {
                return Err(Problem::not_found(format!("no mission {mission_id}")));
            };
            let flown = mission.status().is_flown();
            let completed =
                completed_too && self.store.takes_reports_after_completion(&mission).await?;
            if !(flown || completed) {
                return Ok(None);
            }
            let revision = mission.revision;
            let ctx = self.mission_context(mission).await?;
            let Some(latest) = self.latest_forecast(mission_id).await? else {
                return Ok(None);
            };
            let mut model = latest.model.clone();
            model.next_cycle = None;
            change(&mut model);
            // The last cycle's observation has not changed.
            let last_cycle = latest.view.last_cycle.clone();
            let (stored, row) = self
                .compute_forecast(&ctx, model, last_cycle, trigger, None, job_id.clone())
                .await?;
            if self
                .store
                .record_forecast(mission_id, revision, &row)
                .await?
            {
                return Ok(Some(stored));
            }
        }
        Err(Problem::conflict(format!(
            "mission {mission_id} kept changing while it was being replanned"
        )))
    }
}
