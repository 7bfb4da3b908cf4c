//! Planning jobs for the service: the checked request a planning is stored as, and everything a
//! server rebuilds from it to fly any block of legs or assemble the result.
//!
//! The request ([`PlanningSpec`]) pins everything a leg's cost depends on: the nodes, the
//! neighbourhood and the no-go zones (so the graph), the template plan (with the glider's pack
//! already applied), the vehicle model and calibration, the departures, and the water (the
//! datasets by id, chosen when the planning was created, or the synthetic Ligurian Sea). Any
//! server rebuilds the same graph and cost from it ([`AppState::planning_setup`], kept per server
//! like loaded datasets), and [`crate::planning::matrix::fly_rows`] is deterministic, so blocks
//! flown by different servers assemble into the matrix one process would have flown.

use super::datasets::{Loaded, environment};
use super::error::{EngineError, EngineResult};
use crate::env::scenario::LigurianSea;
use crate::env::{Bathymetry, CurrentField, Environment};
use crate::mission::{MissionPlan, ResolvedPlan};
use crate::planning::cost::{Criterion, SimulatedCost};
use crate::planning::graph::{Graph, GridSpec, Neighbourhood, Node};
use crate::planning::matrix::{CostMatrix, FlownLeg, fly_rows};
use crate::planning::nogo::NoGoZones;
use crate::planning::planned::{ConfirmedPlan, choose_route, fly_path};
use crate::planning::planner::{PlannedPath, TourMethod, plan_route, plan_tour};
use crate::planning::route::Objective;
use crate::service::AppState;
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::sync::Arc;

/// What a planning computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlanningKind {
    /// The cost matrix only.
    Matrix,
    /// A coverage tour of every node from a start node, on the matrix.
    Tour,
    /// The time-dependent route between two nodes, on the matrix.
    Route,
}

impl PlanningKind {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Matrix => "matrix",
            Self::Tour => "tour",
            Self::Route => "route",
        }
    }
}

/// A node of a node list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// Where the nodes come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NodeSource {
    Grid(GridSpec),
    /// Ids are the list's indices.
    List(Vec<NodeSpec>),
}

impl NodeSource {
    /// The candidate nodes, before the water leaves any out.
    pub fn nodes(&self) -> Vec<Node> {
        match self {
            Self::Grid(g) => g.nodes(),
            Self::List(list) => list
                .iter()
                .enumerate()
                .map(|(id, n)| Node {
                    id,
                    name: n.name.clone(),
                    lat_deg: n.lat_deg,
                    lon_deg: n.lon_deg,
                    cell: None,
                })
                .collect(),
        }
    }
}

/// The water the legs are flown through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaterSpec {
    /// Registered datasets by id; none: still water, deep ocean (as forecasts).
    Datasets {
        currents: Option<String>,
        bathymetry: Option<String>,
    },
    /// The synthetic Ligurian Sea (currents and seabed) of the template's start day.
    SyntheticLigurianSea,
}

/// The vehicle, as the glider was when the planning was created.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleSpec {
    pub glider_id: Option<String>,
    pub model: String,
    pub calibration: serde_json::Value,
}

/// What a route minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum RouteObjective {
    Time,
    Energy,
}

/// The path planned on the matrix, by node id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathSpec {
    Tour {
        start: usize,
        method: TourMethod,
        objective: Criterion,
    },
    Route {
        from: usize,
        to: usize,
        objective: RouteObjective,
    },
}

/// A planning's checked request: everything its legs and result are rebuilt from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanningSpec {
    pub kind: PlanningKind,
    pub nodes: NodeSource,
    pub neighbours: Neighbourhood,
    pub validation_distance_m: f64,
    /// The shallowest seabed a node or leg may have (default: the template profile's need).
    pub min_depth_m: Option<f64>,
    /// GeoJSON polygons the legs must not enter.
    pub no_go: Option<String>,
    /// The template plan (profiles, payload, pack, time step, compensation, limits); its start
    /// time is the first departure.
    pub template: MissionPlan,
    pub vehicle: VehicleSpec,
    /// Departure slots, Unix seconds, ascending.
    pub departures_s: Vec<f64>,
    pub water: WaterSpec,
    pub block_rows: usize,
    pub path: Option<PathSpec>,
}

/// The water, loaded.
enum Water {
    Datasets(Option<Arc<Loaded>>, Option<Arc<Loaded>>),
    Ligurian(LigurianSea),
}

/// A planning rebuilt from its request: the graph, the vehicle, the resolved template and the
/// water.
pub struct PlanningSetup {
    pub spec: PlanningSpec,
    pub graph: Graph,
    pub vehicle: Arc<dyn Vehicle>,
    pub resolved: ResolvedPlan,
    water: Water,
    /// What the water must offer a node or leg, and the zones legs avoid (the great circle of a
    /// route is checked against both).
    need: crate::planning::graph::DepthNeed,
    nogo: NoGoZones,
}

fn fields(water: &Water) -> (&dyn CurrentField, &dyn Bathymetry) {
    match water {
        Water::Datasets(c, b) => environment(c.as_deref(), b.as_deref()),
        Water::Ligurian(sea) => (sea, sea),
    }
}

impl PlanningSetup {
    pub fn environment(&self) -> Environment<'_> {
        let (currents, bathymetry) = fields(&self.water);
        Environment::new(currents, bathymetry)
    }

    pub fn cost(&self) -> SimulatedCost<'_> {
        SimulatedCost::new(
            self.vehicle.as_ref(),
            self.environment(),
            &self.resolved,
            self.spec.validation_distance_m,
        )
    }

    /// Legs flown in all: every leg, profile and departure.
    pub fn legs_total(&self) -> usize {
        self.graph.edges.len() * self.resolved.profile_names.len() * self.spec.departures_s.len()
    }

    /// The rows `[start, end)` of each block.
    pub fn blocks(&self) -> Vec<(usize, usize)> {
        let n = self.graph.nodes.len();
        let step = self.spec.block_rows.max(1);
        (0..n.div_ceil(step))
            .map(|k| (k * step, ((k + 1) * step).min(n)))
            .collect()
    }
}

/// What assembling a planning stores: its result (summary and path) and its matrix (with the
/// graph), as JSON; `Err` when the planner found no path.
pub struct Assembled {
    pub result: Result<String, String>,
    pub matrix: String,
}

impl AppState {
    /// The setup of a stored planning, from this server's cache or rebuilt from the request.
    pub async fn planning_setup(
        &self,
        id: &str,
        request: &str,
    ) -> EngineResult<Arc<PlanningSetup>> {
        if let Some(s) = self.engine.cached_planning(id) {
            return Ok(s);
        }
        let spec: PlanningSpec = crate::store::from_json("planning request", request)?;
        let setup = Arc::new(self.build_planning(spec).await?);
        self.engine.keep_planning(id, setup.clone());
        Ok(setup)
    }

    /// Keeps the setup a planning was created with, so that this server does not rebuild it.
    pub fn remember_planning(&self, id: &str, setup: Arc<PlanningSetup>) {
        self.engine.keep_planning(id, setup);
    }

    /// Loads the water, builds the graph and resolves the template of a request.
    pub async fn build_planning(&self, spec: PlanningSpec) -> EngineResult<PlanningSetup> {
        let vehicle = self
            .engine
            .vehicles()
            .vehicle(
                &spec.vehicle.model,
                &spec.vehicle.calibration,
                "the planning's glider calibration",
            )
            .map_err(|e| EngineError::InvalidCalibration(e.to_string()))?;
        let resolved = spec
            .template
            .validate(vehicle.as_ref(), "plan")
            .map_err(|e| EngineError::InvalidPlan {
                field: if e.field.is_empty() {
                    "plan".into()
                } else {
                    format!("plan.{}", e.field)
                },
                message: e.message.clone(),
            })?;
        let water = match &spec.water {
            WaterSpec::SyntheticLigurianSea => {
                Water::Ligurian(crate::mission::scenarios::ligurian_sea_for(&spec.template))
            }
            WaterSpec::Datasets {
                currents,
                bathymetry,
            } => Water::Datasets(
                self.pinned_dataset(currents.as_deref()).await?,
                self.pinned_dataset(bathymetry.as_deref()).await?,
            ),
        };
        let nogo = match &spec.no_go {
            Some(text) => NoGoZones::from_geojson(text)
                .map_err(|e| EngineError::Internal(format!("no_go: {e}")))?,
            None => NoGoZones::default(),
        };
        let mut need = crate::planning::graph::DepthNeed::of_template(&spec.template);
        if let Some(m) = spec.min_depth_m {
            need.min_depth_m = m;
        }
        let (nodes, neighbours) = (spec.nodes.nodes(), spec.neighbours);
        // The graph samples the seabed along every leg: off the async runtime.
        let (water, graph, nogo) = tokio::task::spawn_blocking(move || {
            let graph = Graph::build(nodes, neighbours, fields(&water).1, need, &nogo);
            (water, graph, nogo)
        })
        .await
        .map_err(|e| EngineError::Internal(format!("building the graph failed: {e}")))?;
        Ok(PlanningSetup {
            spec,
            graph,
            vehicle,
            resolved,
            water,
            need,
            nogo,
        })
    }

    /// The newest currents and bathymetry datasets covering a place at a time (ids), as a
    /// forecast from there would use them.
    pub async fn newest_datasets(
        &self,
        time_s: f64,
        position: crate::geo::GeoPoint,
    ) -> EngineResult<(Option<String>, Option<String>)> {
        use crate::env::DatasetKind;
        let c = self
            .dataset(DatasetKind::Currents, time_s, position)
            .await?;
        let b = self
            .dataset(DatasetKind::Bathymetry, time_s, position)
            .await?;
        Ok((c.map(|(d, _)| d.id), b.map(|(d, _)| d.id)))
    }

    /// A dataset a planning was given, loaded; an error when it cannot be (it was removed).
    async fn pinned_dataset(&self, id: Option<&str>) -> EngineResult<Option<Arc<Loaded>>> {
        let Some(id) = id else {
            return Ok(None);
        };
        match self.dataset_by_id(id).await? {
            Ok((_, loaded)) => Ok(Some(loaded)),
            Err(e) => Err(EngineError::Internal(format!(
                "dataset {id} cannot be loaded: {e}"
            ))),
        }
    }

    /// Flies the legs leaving the rows of one block, on the forecast pool.
    pub async fn fly_block(
        &self,
        setup: Arc<PlanningSetup>,
        rows: std::ops::Range<usize>,
    ) -> EngineResult<Vec<FlownLeg>> {
        let slot = self.engine.forecast_slot(false).await?;
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
            let cost = setup.cost();
            fly_rows(&setup.graph, &cost, &setup.spec.departures_s, rows, &|_| {})
        })
        .await
        .map_err(|e| EngineError::Internal(format!("flying the block failed: {e}")))
    }

    /// The matrix from every block's legs, and for a tour or route the path planned on it,
    /// turned into a plan and flown end to end.
    pub async fn assemble(
        &self,
        setup: Arc<PlanningSetup>,
        flown: Vec<FlownLeg>,
    ) -> EngineResult<Assembled> {
        let slot = self.engine.forecast_slot(false).await?;
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
            let m = CostMatrix::assemble(
                &setup.graph,
                setup.resolved.profile_names.clone(),
                setup.spec.departures_s.clone(),
                flown,
            );
            let path = match &setup.spec.path {
                None => Ok(None),
                Some(p) => planned(&setup, &m, p).map(Some),
            };
            let summary = json!({
                "nodes": m.nodes.len(),
                "excluded_nodes": setup.graph.excluded,
                "excluded_legs": setup.graph.excluded_legs.len(),
                "legs": m.len(),
                "failed_legs": m.failures.len(),
                "profiles": m.profiles,
                "departures": m.departures_s.iter().map(|&t| crate::planning::export::rfc3339(t)).collect::<Vec<_>>(),
            });
            let result = path.map(|path| {
                let mut r = summary;
                if let Some(p) = path {
                    r["path"] = p;
                }
                r.to_string()
            });
            let matrix = json!({ "graph": setup.graph, "matrix": m }).to_string();
            Assembled { result, matrix }
        })
        .await
        .map_err(|e| EngineError::Internal(format!("assembling the planning failed: {e}")))
    }
}

/// The planned path of a tour or route as JSON: node ids, costs, the plan and its flight.
fn planned(
    setup: &PlanningSetup,
    m: &CostMatrix,
    path: &PathSpec,
) -> Result<serde_json::Value, String> {
    let g = &setup.graph;
    let depart_s = setup.spec.departures_s[0];
    let mut great_circle = None;
    let mut extra_route: Option<serde_json::Value> = None;
    let (start, name, planned, extra): (usize, String, PlannedPath, serde_json::Value) = match *path
    {
        PathSpec::Tour {
            start,
            method,
            objective,
        } => {
            let s = g.require(start).map_err(|e| format!("start: {e}"))?;
            let p = plan_tour(g, m, s, method, objective, depart_s)?;
            let extra = json!({"method": method, "objective": objective});
            (s, format!("coverage tour from node {start}"), p, extra)
        }
        PathSpec::Route {
            from,
            to,
            objective,
        } => {
            let a = g.require(from).map_err(|e| format!("from: {e}"))?;
            let b = g.require(to).map_err(|e| format!("to: {e}"))?;
            let o = match objective {
                RouteObjective::Time => Objective::Time,
                RouteObjective::Energy => Objective::Energy,
            };
            let (route, p) = plan_route(m, a, b, o, depart_s)?;
            let profiles: Vec<&str> = route
                .legs
                .iter()
                .map(|l| m.profiles[l.profile].as_str())
                .collect();
            let extra = json!({"objective": objective, "profiles": profiles});
            great_circle = Some((b, o == Objective::Energy));
            (
                a,
                format!("planned route from node {from} to node {to}"),
                p,
                extra,
            )
        }
    };
    let c: ConfirmedPlan = match great_circle {
        // A route is flown beside the great circle, and the better as flown is the answer.
        Some((to, by_energy)) => {
            let (_, bathymetry) = fields(&setup.water);
            let blocked = g
                .leg_blocked(start, to, bathymetry, setup.need, &setup.nogo)
                .map(|why| why.to_string());
            let choice = choose_route(
                &setup.spec.template,
                &g.nodes,
                start,
                to,
                &planned.legs,
                planned.estimate,
                setup.spec.validation_distance_m,
                by_energy,
                blocked,
                setup.vehicle.as_ref(),
                setup.environment(),
            )?;
            extra_route = Some(json!({
                "chosen": if choice.route_wins { "route" } else { "great-circle" },
                "route_flown": choice.route.flown,
                "great_circle_flown": choice.great_circle.flown,
                "great_circle_blocked": choice.great_circle_blocked,
            }));
            choice.chosen().clone()
        }
        None => fly_path(
            &setup.spec.template,
            &name,
            &g.nodes,
            start,
            &planned.legs,
            planned.estimate,
            setup.spec.validation_distance_m,
            setup.vehicle.as_ref(),
            setup.environment(),
        )?,
    };
    let mut out = json!({
        "order": planned.order.iter().map(|&i| g.nodes[i].id).collect::<Vec<_>>(),
        "cost": planned.cost,
        "lower_bound": planned.lower_bound,
        "gap": planned.gap,
        "estimate": planned.estimate,
        "flown": c.flown,
        "mean_along_track_current_mps": c.mean_along_track_current_mps,
        "plan": c.plan,
    });
    if let (Some(o), Some(e)) = (out.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    if let (Some(o), Some(Some(e))) = (
        out.as_object_mut(),
        extra_route.as_ref().map(|v| v.as_object()),
    ) {
        o.extend(e.clone());
    }
    Ok(out)
}
