//! The body of `POST /v1/plannings`, checked into the request a planning is stored as
//! ([`PlanningSpec`]): every value refused with a 422 naming its field, in the library's words.

use super::gliders::named_glider;
use super::plans::read_plan;
use crate::mission::MissionPlan;
use crate::planning::cost::Criterion;
use crate::planning::graph::{GridSpec, Neighbourhood};
use crate::planning::nogo::NoGoZones;
use crate::planning::planner::TourMethod;
use crate::service::AppState;
use crate::service::engine::plannings::{
    NodeSource, NodeSpec, PathSpec, PlanningKind, PlanningSetup, PlanningSpec, RouteObjective,
    VehicleSpec, WaterSpec,
};
use crate::service::engine::resolve_plan;
use crate::service::problem::{ApiResult, Problem};
use serde::Deserialize;
use utoipa::ToSchema;

/// Legs a planning may fly (legs × profiles × departures).
pub const MAX_LEGS: usize = 1_000_000;
/// Nodes a node list may hold (a grid may hold [`crate::planning::graph::MAX_NODES`]).
pub const MAX_LIST_NODES: usize = 5_000;

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewPlanning {
    /// `matrix`, `tour` or `route`.
    pub kind: PlanningKind,
    /// A grid of nodes, `LAT_MIN,LON_MIN,LAT_MAX,LON_MAX,ROWS,COLS`, numbered row by row from
    /// the north-west corner …
    pub grid: Option<String>,
    /// … or a list of nodes (ids are their indices).
    pub nodes: Option<Vec<NodeSpec>>,
    /// `4`, `8` or `all` (default `4`).
    #[schema(value_type = String)]
    pub neighbours: Option<serde_json::Value>,
    /// Validation distance of every node, m (default 2500).
    pub validation_distance_m: Option<f64>,
    /// Shallowest seabed a node or leg may have, m (default: the profile's top turn-around
    /// depth plus its altimeter distance).
    pub min_depth_m: Option<f64>,
    /// GeoJSON polygons (a FeatureCollection, Feature or geometry) the legs must not enter.
    #[schema(value_type = Object)]
    pub no_go: Option<serde_json::Value>,
    /// The template plan as a JSON object in the plan schema (its first navigation profile,
    /// first payload profile, pack and settings fly the legs; default: the built-in SEA041-like
    /// plan) …
    #[schema(value_type = Object)]
    pub plan: Option<serde_json::Value>,
    /// … or as TOML text.
    pub plan_toml: Option<String>,
    /// Fly the legs with every navigation profile of the plan, not only its first.
    pub all_profiles: Option<bool>,
    /// Fly the legs with this glider's pack, sensors and calibration (id or name).
    pub glider: Option<String>,
    /// First departure, RFC 3339 (default: the plan's start time).
    pub depart: Option<String>,
    /// Departure slots (default 1).
    pub departures: Option<usize>,
    /// Hours between departure slots (default 24).
    pub every_hours: Option<f64>,
    /// Rows (nodes whose outgoing legs are flown together) per block, 1 to 10000 (default 8).
    pub block_rows: Option<usize>,
    /// `datasets` (default: the newest registered currents and bathymetry covering the nodes,
    /// else still water and a deep ocean, as forecasts) or `synthetic-ligurian-sea`.
    pub environment: Option<String>,
    /// With `datasets`: this currents dataset (id) instead of the newest covering the nodes.
    pub currents_dataset: Option<String>,
    /// With `datasets`: this bathymetry dataset (id).
    pub bathymetry_dataset: Option<String>,
    /// Tour: the start node id (default 0).
    pub start: Option<usize>,
    /// Tour: `lawnmower`, `exact` (Held–Karp, up to 16 nodes) or `heuristic` (default).
    pub method: Option<String>,
    /// Tour: `time`, `energy` (default), `distance-water` or `distance-ground`; route: `time`
    /// (default) or `energy`.
    pub objective: Option<String>,
    /// Route: the departure node id.
    pub from: Option<usize>,
    /// Route: the arrival node id.
    pub to: Option<usize>,
}

fn invalid(field: &str, message: impl Into<String>) -> Problem {
    Problem::invalid(field, message)
}

/// The template the legs are flown with: the plan given (or the built-in one), its first
/// navigation profile unless `all_profiles`, its first payload profile, starting at `depart`.
fn template(body: &mut NewPlanning) -> ApiResult<MissionPlan> {
    let field = if body.plan_toml.is_some() {
        "plan_toml"
    } else {
        "plan"
    };
    let (plan, toml) = (body.plan.take(), body.plan_toml.take());
    let mut plan = if plan.is_none() && toml.is_none() {
        crate::mission::scenarios::sea041()
    } else {
        read_plan(plan, toml)?
    };
    if !body.all_profiles.unwrap_or(false) {
        plan.navigation_profiles.truncate(1);
    }
    plan.payload_profiles.truncate(1);
    let (Some(nav), Some(payload)) = (
        plan.navigation_profiles.first().map(|p| p.name.clone()),
        plan.payload_profiles.first().map(|p| p.name.clone()),
    ) else {
        return Err(invalid(
            field,
            "a planning template needs a navigation and a payload profile",
        ));
    };
    // The template's own route is not flown: its legs with the kept profile keep it valid.
    plan.segments.retain(|s| s.navigation_profile == nav);
    for s in &mut plan.segments {
        s.payload_profile = payload.clone();
    }
    if let Some(depart) = &body.depart {
        plan.start_time = depart.parse().map_err(|e| {
            invalid(
                "depart",
                format!("`{depart}` is not an RFC 3339 time (2024-03-01T06:00:00Z): {e}"),
            )
        })?;
    }
    Ok(plan)
}

fn nodes(body: &NewPlanning) -> ApiResult<(NodeSource, &'static str)> {
    match (&body.grid, &body.nodes) {
        (Some(g), None) => Ok((
            NodeSource::Grid(g.parse::<GridSpec>().map_err(|m| invalid("grid", m))?),
            "grid",
        )),
        (None, Some(list)) => {
            if list.is_empty() {
                return Err(invalid("nodes", "no nodes: give at least one"));
            }
            if list.len() > MAX_LIST_NODES {
                return Err(invalid(
                    "nodes",
                    format!(
                        "{} nodes is more than the {MAX_LIST_NODES} a node list may hold (a grid may hold {})",
                        list.len(),
                        crate::planning::graph::MAX_NODES
                    ),
                ));
            }
            let mut checked: Vec<NodeSpec> = Vec::with_capacity(list.len());
            for (i, n) in list.iter().enumerate() {
                let name = crate::names::checked_name(&n.name, 100)
                    .map_err(|e| invalid(&format!("nodes[{i}].name"), e.message))?;
                if checked.iter().any(|c| c.name == name) {
                    return Err(invalid(
                        &format!("nodes[{i}].name"),
                        format!("node '{name}' is given twice"),
                    ));
                }
                let p = super::check_position(
                    &format!("nodes[{i}].lat_deg"),
                    n.lat_deg,
                    &format!("nodes[{i}].lon_deg"),
                    n.lon_deg,
                )?;
                checked.push(NodeSpec {
                    name,
                    lat_deg: p.lat_deg,
                    lon_deg: p.lon_deg,
                });
            }
            Ok((NodeSource::List(checked), "nodes"))
        }
        (Some(_), Some(_)) => Err(invalid("nodes", "give either `grid` or `nodes`, not both")),
        (None, None) => Err(invalid(
            "grid",
            "give the nodes: `grid` (LAT_MIN,LON_MIN,LAT_MAX,LON_MAX,ROWS,COLS) or `nodes` ([{name, lat_deg, lon_deg}])",
        )),
    }
}

fn neighbours(v: &Option<serde_json::Value>) -> ApiResult<Neighbourhood> {
    let text = match v {
        None => "4".to_string(),
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(serde_json::Value::Number(n)) => n.to_string(),
        Some(other) => other.to_string(),
    };
    text.parse().map_err(|m: String| invalid("neighbours", m))
}

/// The path of a tour or route, refusing the fields of another kind.
fn path(body: &NewPlanning) -> ApiResult<Option<PathSpec>> {
    let given = |name: &'static str, is: bool| is.then_some(name);
    let tour_fields = [
        given("start", body.start.is_some()),
        given("method", body.method.is_some()),
    ];
    let route_fields = [
        given("from", body.from.is_some()),
        given("to", body.to.is_some()),
    ];
    let refuse = |fields: &[Option<&'static str>], what: &str| -> ApiResult<()> {
        match fields.iter().flatten().next() {
            Some(f) => Err(invalid(
                f,
                format!(
                    "`{f}` is for a {what} planning, and this one is a {}",
                    body.kind.as_str()
                ),
            )),
            None => Ok(()),
        }
    };
    match body.kind {
        PlanningKind::Matrix => {
            refuse(&tour_fields, "tour")?;
            refuse(&route_fields, "route")?;
            refuse(
                &[given("objective", body.objective.is_some())],
                "tour or route",
            )?;
            Ok(None)
        }
        PlanningKind::Tour => {
            refuse(&route_fields, "route")?;
            let method: TourMethod = body
                .method
                .as_deref()
                .unwrap_or("heuristic")
                .parse()
                .map_err(|m: String| invalid("method", m))?;
            let objective: Criterion = body
                .objective
                .as_deref()
                .unwrap_or("energy")
                .parse()
                .map_err(|m: String| invalid("objective", m))?;
            Ok(Some(PathSpec::Tour {
                start: body.start.unwrap_or(0),
                method,
                objective,
            }))
        }
        PlanningKind::Route => {
            refuse(&tour_fields, "tour")?;
            let from = body
                .from
                .ok_or_else(|| invalid("from", "a route needs `from`, a node id"))?;
            let to = body
                .to
                .ok_or_else(|| invalid("to", "a route needs `to`, a node id"))?;
            if from == to {
                return Err(invalid("to", format!("`to` is `from` (node {from})")));
            }
            let objective = match body.objective.as_deref().unwrap_or("time") {
                "time" => RouteObjective::Time,
                "energy" => RouteObjective::Energy,
                o => {
                    return Err(invalid(
                        "objective",
                        format!("objective '{o}': give time or energy"),
                    ));
                }
            };
            Ok(Some(PathSpec::Route {
                from,
                to,
                objective,
            }))
        }
    }
}

/// A dataset named by a request: registered, of the right kind and ready.
async fn named_dataset(
    state: &AppState,
    field: &str,
    id: &str,
    kind: crate::env::DatasetKind,
) -> ApiResult<String> {
    let d = state
        .store
        .dataset(id)
        .await?
        .ok_or_else(|| invalid(field, format!("no dataset {id}")))?;
    if d.kind != kind {
        return Err(invalid(
            field,
            format!("dataset {id} is {:?}, not {kind:?}", d.kind).to_lowercase(),
        ));
    }
    if d.status != "ready" {
        return Err(invalid(
            field,
            format!("dataset {id} is {}, not ready", d.status),
        ));
    }
    Ok(d.id)
}

/// The body checked into the stored request, and the setup built from it (the graph, which
/// the checks of node ids and sizes need).
pub(crate) async fn checked_request(
    state: &AppState,
    mut body: NewPlanning,
) -> ApiResult<(PlanningSpec, PlanningSetup)> {
    let (source, nodes_field) = nodes(&body)?;
    let neighbourhood = neighbours(&body.neighbours)?;
    let path = path(&body)?;
    let v = body.validation_distance_m.unwrap_or(2500.0);
    if !(v.is_finite() && v > 0.0 && v <= 100_000.0) {
        return Err(invalid(
            "validation_distance_m",
            format!("{v}: give a distance in metres, above 0 and up to 100000"),
        ));
    }
    if let Some(m) = body.min_depth_m {
        if !(m.is_finite() && (0.0..=11_000.0).contains(&m)) {
            return Err(invalid(
                "min_depth_m",
                format!("{m}: give a depth in metres, 0 to 11000"),
            ));
        }
    }
    let no_go = match &body.no_go {
        None => None,
        Some(v) => {
            let text = v.to_string();
            NoGoZones::from_geojson(&text).map_err(|e| invalid("no_go", e.to_string()))?;
            Some(text)
        }
    };
    let departures = body.departures.unwrap_or(1);
    if departures == 0 || departures > 1000 {
        return Err(invalid(
            "departures",
            format!("{departures}: give 1 to 1000 slots"),
        ));
    }
    let every = body.every_hours.unwrap_or(24.0);
    if !(every.is_finite() && every > 0.0 && every <= 8760.0) {
        return Err(invalid(
            "every_hours",
            format!("{every}: give a positive number of hours, up to 8760"),
        ));
    }
    let block_rows = body.block_rows.unwrap_or(8);
    if !(1..=10_000).contains(&block_rows) {
        return Err(invalid(
            "block_rows",
            format!("{block_rows}: give 1 to 10000 rows per block"),
        ));
    }
    let template = template(&mut body)?;
    let glider = named_glider(state, "glider", body.glider.as_deref()).await?;
    let vehicle = state.engine.vehicle_for(glider.as_ref())?;
    let (template, resolved) = resolve_plan(&template, glider.as_ref(), vehicle.as_ref())?;
    let vehicle_spec = match &glider {
        Some(g) => VehicleSpec {
            glider_id: Some(g.id.clone()),
            model: g.vehicle_model.clone(),
            calibration: serde_json::from_str(&g.calibration).unwrap_or_default(),
        },
        None => VehicleSpec {
            glider_id: None,
            model: state
                .engine
                .vehicles()
                .names()
                .first()
                .copied()
                .unwrap_or_default()
                .to_string(),
            calibration: serde_json::Value::Null,
        },
    };
    let departures_s: Vec<f64> = (0..departures)
        .map(|k| resolved.start_time_s + k as f64 * every * 3600.0)
        .collect();
    let profiles = resolved.profile_names.len();
    let candidates = source.nodes();
    if neighbourhood == Neighbourhood::All {
        let n = candidates.len();
        let legs = n.saturating_mul(n.saturating_sub(1)) * profiles * departures;
        if legs > MAX_LEGS {
            return Err(invalid(
                "neighbours",
                format!(
                    "every pair of {n} nodes is {legs} legs with {profiles} profile(s) and {departures} departure(s), more than the {MAX_LEGS} a planning may fly: give 4 or 8 neighbours, or fewer nodes"
                ),
            ));
        }
    }
    let water = match body.environment.as_deref().unwrap_or("datasets") {
        "datasets" => {
            let centre = crate::geo::GeoPoint::new(
                candidates.iter().map(|n| n.lat_deg).sum::<f64>() / candidates.len() as f64,
                candidates.iter().map(|n| n.lon_deg).sum::<f64>() / candidates.len() as f64,
            );
            let (newest_c, newest_b) = state.newest_datasets(departures_s[0], centre).await?;
            let currents = match &body.currents_dataset {
                Some(id) => Some(
                    named_dataset(
                        state,
                        "currents_dataset",
                        id,
                        crate::env::DatasetKind::Currents,
                    )
                    .await?,
                ),
                None => newest_c,
            };
            let bathymetry = match &body.bathymetry_dataset {
                Some(id) => Some(
                    named_dataset(
                        state,
                        "bathymetry_dataset",
                        id,
                        crate::env::DatasetKind::Bathymetry,
                    )
                    .await?,
                ),
                None => newest_b,
            };
            WaterSpec::Datasets {
                currents,
                bathymetry,
            }
        }
        "synthetic-ligurian-sea" => {
            for (f, given) in [
                ("currents_dataset", &body.currents_dataset),
                ("bathymetry_dataset", &body.bathymetry_dataset),
            ] {
                if given.is_some() {
                    return Err(invalid(
                        f,
                        "datasets go with `environment: datasets`, not the synthetic Ligurian Sea",
                    ));
                }
            }
            WaterSpec::SyntheticLigurianSea
        }
        other => {
            return Err(invalid(
                "environment",
                format!("environment '{other}': give datasets or synthetic-ligurian-sea"),
            ));
        }
    };
    let spec = PlanningSpec {
        kind: body.kind,
        nodes: source,
        neighbours: neighbourhood,
        validation_distance_m: v,
        min_depth_m: body.min_depth_m,
        no_go,
        template,
        vehicle: vehicle_spec,
        departures_s,
        water,
        block_rows,
        path,
    };
    let setup = state.build_planning(spec.clone()).await?;
    check_graph(&setup, nodes_field)?;
    Ok((spec, setup))
}

/// Refuses a graph with no node, too many legs, or without the nodes its path needs.
fn check_graph(setup: &PlanningSetup, nodes_field: &str) -> ApiResult<()> {
    let g = &setup.graph;
    if g.nodes.is_empty() {
        let why = g
            .excluded
            .first()
            .map(|x| format!(" (node {} is {})", x.node.id, x.why))
            .unwrap_or_default();
        return Err(invalid(
            nodes_field,
            format!(
                "every node was left out by land, shallows or no-go zones{why}: move the nodes to sea"
            ),
        ));
    }
    let legs = setup.legs_total();
    if legs > MAX_LEGS {
        return Err(invalid(
            nodes_field,
            format!(
                "{} legs × {} profile(s) × {} departure(s) = {legs} legs, more than the {MAX_LEGS} a planning may fly: fewer nodes, neighbours, profiles or departures",
                g.edges.len(),
                setup.resolved.profile_names.len(),
                setup.spec.departures_s.len()
            ),
        ));
    }
    match setup.spec.path {
        Some(PathSpec::Tour { start, method, .. }) => {
            g.require(start).map_err(|m| invalid("start", m))?;
            if method == TourMethod::Exact && g.nodes.len() > crate::planning::tour::MAX_EXACT_NODES
            {
                return Err(invalid(
                    "method",
                    format!(
                        "the exact method takes up to {} nodes and the graph has {}: use heuristic",
                        crate::planning::tour::MAX_EXACT_NODES,
                        g.nodes.len()
                    ),
                ));
            }
            if method == TourMethod::Lawnmower && g.nodes.iter().any(|n| n.cell.is_none()) {
                return Err(invalid(
                    "method",
                    "the lawn mower needs grid nodes (`grid`), not a node list",
                ));
            }
        }
        Some(PathSpec::Route { from, to, .. }) => {
            g.require(from).map_err(|m| invalid("from", m))?;
            g.require(to).map_err(|m| invalid("to", m))?;
        }
        None => {}
    }
    Ok(())
}
