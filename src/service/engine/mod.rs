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

mod datasets;
pub mod ensembles;
mod error;
mod forecasts;
pub mod plannings;
pub mod reports;

pub use error::{EngineError, EngineResult};

use super::AppState;
use crate::mission::{MissionPlan, ResolvedPlan};
use crate::store::forecast_record::ForecastRecord;
use crate::store::from_json;
use crate::store::gliders::GliderRow;
use crate::store::missions::MissionRow;
use crate::supervision::ModelState;
use crate::vehicle::Vehicle;
use crate::vehicle::registry::{VehicleError, VehicleRegistry};
use datasets::Loaded;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// Per-server caches, the vehicle models and the forecast limiter.
pub struct Engine {
    datasets: Mutex<HashMap<String, Arc<Loaded>>>,
    /// The vehicle models gliders are registered with.
    vehicles: VehicleRegistry,
    /// Forecasts running at once.
    slots: Arc<Semaphore>,
    /// Of those, forecasts no glider waits for (one fewer, at least one).
    background_slots: Arc<Semaphore>,
    /// One lock per mission, so that this server works on one surfacing of a mission at a time
    /// (the database's revision check keeps servers from overwriting each other).
    locks: Mutex<HashMap<String, Arc<tokio::sync::Mutex<()>>>>,
    /// Plannings rebuilt from their requests (graph, vehicle, water), by id; a few are kept.
    plannings: Mutex<HashMap<String, Arc<plannings::PlanningSetup>>>,
}

impl Engine {
    /// An engine running `threads` forecasts at once (0: one per core), with the vehicle models
    /// glidepath carries.
    pub fn new(threads: usize) -> Self {
        Self::with_vehicles(threads, VehicleRegistry::default())
    }

    pub fn with_vehicles(threads: usize, vehicles: VehicleRegistry) -> Self {
        let n = if threads == 0 {
            std::thread::available_parallelism().map_or(2, |n| n.get())
        } else {
            threads
        };
        Self {
            datasets: Mutex::new(HashMap::new()),
            vehicles,
            slots: Arc::new(Semaphore::new(n)),
            background_slots: Arc::new(Semaphore::new(n.saturating_sub(1).max(1))),
            locks: Mutex::new(HashMap::new()),
            plannings: Mutex::new(HashMap::new()),
        }
    }

    /// The vehicle models this server knows.
    pub fn vehicles(&self) -> &VehicleRegistry {
        &self.vehicles
    }

    /// The vehicle of a registered glider (its model with its calibration), or of the first
    /// registered model, as configured, for a mission without a glider.
    pub fn vehicle_for(&self, glider: Option<&GliderRow>) -> EngineResult<Arc<dyn Vehicle>> {
        let Some(g) = glider else {
            let default = self.vehicles.names().first().copied().unwrap_or_default();
            return self
                .vehicles
                .vehicle(default, &serde_json::Value::Null, "the default vehicle")
                .map_err(|e| EngineError::Internal(e.to_string()));
        };
        let overrides: serde_json::Value = serde_json::from_str(&g.calibration).map_err(|e| {
            EngineError::Internal(format!("glider {} calibration is not JSON: {e}", g.name))
        })?;
        self.vehicles
            .vehicle(
                &g.vehicle_model,
                &overrides,
                &format!("glider {} calibration", g.name),
            )
            .map_err(|e| match e {
                VehicleError::Calibration(m) => EngineError::InvalidCalibration(m),
                unknown => EngineError::Internal(format!("glider {}: {unknown}", g.name)),
            })
    }

    /// A slot to run a forecast in; `glider_waits` for a surfacing's. Held by the blocking task
    /// itself, so that a request given up on (timed out) keeps its slot until the computation
    /// really ends.
    async fn forecast_slot(&self, glider_waits: bool) -> EngineResult<ForecastSlot> {
        let closed = |_| EngineError::ShuttingDown;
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

    fn cached_planning(&self, id: &str) -> Option<Arc<plannings::PlanningSetup>> {
        self.plannings
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(id)
            .cloned()
    }

    /// Keeps a planning's setup; the oldest kept are dropped past a few (a setup holds its
    /// graph, and plannings are flown one or two at a time).
    fn keep_planning(&self, id: &str, setup: Arc<plannings::PlanningSetup>) {
        const KEPT: usize = 8;
        let mut kept = self.plannings.lock().unwrap_or_else(|e| e.into_inner());
        if kept.len() >= KEPT {
            kept.clear();
        }
        kept.insert(id.to_string(), setup);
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

/// A mission with everything needed to simulate it.
pub struct MissionContext {
    pub mission: MissionRow,
    pub plan: MissionPlan,
    pub glider: Option<GliderRow>,
    pub vehicle: Arc<dyn Vehicle>,
    pub resolved: Arc<ResolvedPlan>,
}

/// Checks a plan against a vehicle (and the glider's pack and sensors) and resolves it.
pub fn resolve_plan(
    plan: &MissionPlan,
    glider: Option<&GliderRow>,
    vehicle: &dyn Vehicle,
) -> EngineResult<(MissionPlan, ResolvedPlan)> {
    let invalid = |field: String, message: String| EngineError::InvalidPlan { field, message };
    let mut plan = plan.clone();
    // The plan's own pack must be one even when the glider's replaces it: it is stored.
    if vehicle.battery_pack(&plan.battery_pack).is_none() {
        return Err(invalid(
            "plan.battery_pack".into(),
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
                        return Err(invalid(
                            format!("plan.payload_profiles[{i}].sensors[{k}]"),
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
        invalid(field, e.message.clone())
    })?;
    Ok((plan, resolved))
}

impl AppState {
    /// A mission with its current plan, glider and vehicle.
    pub async fn mission_context(&self, mission: MissionRow) -> EngineResult<MissionContext> {
        let version = self
            .store
            .plan_version(&mission.id, mission.plan_version)
            .await?
            .ok_or_else(|| {
                EngineError::Internal(format!("mission {} lost its plan", mission.id))
            })?;
        let plan: MissionPlan = from_json("mission plan", &version.plan)?;
        let glider = match &mission.glider_id {
            Some(id) => self.store.glider(id).await?,
            None => None,
        };
        let vehicle = self.engine.vehicle_for(glider.as_ref())?;
        let (plan, resolved) = resolve_plan(&plan, glider.as_ref(), vehicle.as_ref())?;
        Ok(MissionContext {
            mission,
            plan,
            glider,
            vehicle,
            resolved: Arc::new(resolved),
        })
    }

    /// The newest forecast of a mission.
    pub async fn latest_forecast(&self, mission_id: &str) -> EngineResult<Option<ForecastRecord>> {
        match self.store.latest_forecast(mission_id).await? {
            Some(row) => Ok(Some(ForecastRecord::from_json(&row.body)?)),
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
    ) -> EngineResult<Option<ForecastRecord>> {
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
    ) -> EngineResult<ForecastRecord> {
        // One change of a mission's model at a time on this server, like surfacings.
        let lock = self.engine.mission_lock(mission_id);
        let _guard = lock.lock().await;
        // A completed mission still learns from its last files (the payload file of the cycle
        // that completed it).
        self.replan_with(mission_id, trigger, None, true, &change)
            .await?
            .ok_or_else(|| {
                EngineError::Conflict(format!(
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
    ) -> EngineResult<Option<ForecastRecord>> {
        for _ in 0..5 {
            let Some(mission) = self.store.mission(mission_id).await? else {
                return Err(EngineError::NoMission(mission_id.to_string()));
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
            let mut model = latest.model().clone();
            model.next_cycle = None;
            change(&mut model);
            // The last cycle's observation has not changed.
            let (record, row) = self
                .compute_forecast(
                    &ctx,
                    model,
                    latest.last_cycle,
                    trigger,
                    None,
                    job_id.clone(),
                )
                .await?;
            if self
                .store
                .record_forecast(mission_id, revision, &row)
                .await?
            {
                return Ok(Some(record));
            }
        }
        Err(EngineError::Conflict(format!(
            "mission {mission_id} kept changing while it was being replanned"
        )))
    }
}
