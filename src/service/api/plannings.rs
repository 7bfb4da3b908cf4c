//! `/v1/plannings`: cost matrices flown with the simulator over a graph of nodes, and the
//! coverage tours and time-dependent routes planned on them, as background work shared by every
//! server: the legs are flown in blocks of rows, each by whichever server claims it, and
//! assembled once every block is done ([`crate::store::plannings`]). A tour's or route's plan
//! becomes a mission with one more request.

use super::missions::{MissionView, insert_mission};
use super::planning_request::{NewPlanning, checked_request};
use super::plans::checked_plan;
use crate::planning::cost::Criterion;
use crate::planning::export::{matrix_csv, matrix_geojson, matrix_json};
use crate::planning::graph::Graph;
use crate::planning::matrix::CostMatrix;
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::extract::{JsonBody, PathId, QueryParams};
use crate::service::problem::{ApiResult, Problem};
use crate::store::from_json;
use crate::store::plannings::{BlockRow, PlanningRow};
use axum::Json;
use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use utoipa::{IntoParams, ToSchema};

/// Where to find a planning's parts.
#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct PlanningLinks {
    /// This planning.
    pub planning: String,
    pub blocks: String,
    pub matrix: String,
    pub cancel: String,
    /// For a tour or route: turn its plan into a mission.
    pub mission: Option<String>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct PlanningView {
    pub id: String,
    /// `matrix`, `tour` or `route`.
    pub kind: String,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub state: String,
    /// Nodes in the graph (those land, shallows and no-go zones left).
    pub nodes: i64,
    /// Legs to fly: legs × profiles × departures.
    pub legs_total: i64,
    pub blocks_total: i64,
    pub blocks_done: i64,
    pub error: Option<String>,
    /// Once done: `nodes`, `excluded_nodes`, `excluded_legs`, `legs`, `failed_legs`,
    /// `profiles`, `departures`, and for a tour or route `path`: `order` (node ids), `cost`,
    /// `lower_bound`, `gap`, `estimate`, `flown` (the plan flown end to end), `plan`.
    #[schema(value_type = Object)]
    pub result: Option<serde_json::Value>,
    pub created_by: String,
    pub created_at: String,
    pub finished_at: Option<String>,
    pub links: PlanningLinks,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct BlockView {
    pub block: i64,
    /// Dense node indices `[row_start, row_end)` whose outgoing legs the block flies.
    pub row_start: i64,
    pub row_end: i64,
    /// `queued`, `running` or `done`.
    pub state: String,
    /// The server that flies (or flew) it.
    pub claimed_by: Option<String>,
    pub claimed_at: Option<String>,
    /// Times it was claimed (more than one: a server stopped while flying it).
    pub attempts: i64,
    pub finished_at: Option<String>,
}

impl From<BlockRow> for BlockView {
    fn from(b: BlockRow) -> Self {
        Self {
            block: b.block,
            row_start: b.row_start,
            row_end: b.row_end,
            state: b.state,
            claimed_by: b.claimed_by,
            claimed_at: b.claimed_at,
            attempts: b.attempts,
            finished_at: b.finished_at,
        }
    }
}

async fn view(state: &AppState, p: PlanningRow) -> ApiResult<PlanningView> {
    let blocks_done = state.store.blocks_done(&p.id).await?;
    let base = format!("/v1/plannings/{}", p.id);
    Ok(PlanningView {
        result: p
            .result
            .as_deref()
            .map(|r| from_json("planning result", r))
            .transpose()?,
        links: PlanningLinks {
            blocks: format!("{base}/blocks"),
            matrix: format!("{base}/matrix"),
            cancel: format!("{base}/cancel"),
            mission: (p.kind != "matrix").then(|| format!("{base}/mission")),
            planning: base,
        },
        id: p.id,
        kind: p.kind,
        state: p.state,
        nodes: p.nodes,
        legs_total: p.legs_total,
        blocks_total: p.blocks_total,
        blocks_done,
        error: p.error,
        created_by: p.created_by,
        created_at: p.created_at,
        finished_at: p.finished_at,
    })
}

async fn find(state: &AppState, id: &str) -> ApiResult<PlanningRow> {
    state
        .store
        .planning(id)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no planning {id}")))
}

#[utoipa::path(post, path = "/v1/plannings", operation_id = "create_planning", tag = "plannings", request_body = NewPlanning,
    security(("bearer" = [])),
    responses((status = 202, description = "Queued: its blocks are flown by the servers' workers", body = PlanningView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 422, description = "Invalid request, naming the field (a planning flies at most 1000000 legs)", body = Problem)))]
pub async fn create(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewPlanning>,
) -> ApiResult<(StatusCode, Json<PlanningView>)> {
    caller.require_pilot()?;
    let (spec, setup) = checked_request(&state, body).await?;
    let blocks = setup.blocks();
    let row = PlanningRow {
        id: crate::store::new_id(),
        kind: spec.kind.as_str().into(),
        request: crate::store::to_json(&spec),
        state: "queued".into(),
        nodes: setup.graph.nodes.len() as i64,
        legs_total: setup.legs_total() as i64,
        blocks_total: blocks.len() as i64,
        result: None,
        error: None,
        assembly_job: None,
        created_by: caller.author(),
        created_at: crate::service::now_rfc3339(),
        finished_at: None,
    };
    state.store.create_planning(&row, &blocks).await?;
    state.remember_planning(&row.id, Arc::new(setup));
    Ok((StatusCode::ACCEPTED, Json(view(&state, row).await?)))
}

#[utoipa::path(get, path = "/v1/plannings", operation_id = "list_plannings", tag = "plannings", security(("bearer" = [])),
    responses((status = 200, description = "Every planning, oldest first", body = [PlanningView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
) -> ApiResult<Json<Vec<PlanningView>>> {
    caller.require_pilot()?;
    let mut out = Vec::new();
    for p in state.store.plannings().await? {
        out.push(view(&state, p).await?);
    }
    Ok(Json(out))
}

#[utoipa::path(get, path = "/v1/plannings/{id}", operation_id = "get_planning", tag = "plannings", security(("bearer" = [])),
    params(("id" = String, Path, description = "Planning id")),
    responses((status = 200, description = "State, blocks done, and the result once done", body = PlanningView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such planning", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<PlanningView>> {
    caller.require_pilot()?;
    let p = find(&state, &id).await?;
    Ok(Json(view(&state, p).await?))
}

#[utoipa::path(get, path = "/v1/plannings/{id}/blocks", operation_id = "list_planning_blocks", tag = "plannings", security(("bearer" = [])),
    params(("id" = String, Path, description = "Planning id")),
    responses((status = 200, description = "Its blocks: rows, state, which server flew each and how many times it was claimed", body = [BlockView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such planning", body = Problem)))]
pub async fn blocks(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<Vec<BlockView>>> {
    caller.require_pilot()?;
    find(&state, &id).await?;
    let rows = state.store.planning_blocks(&id).await?;
    Ok(Json(rows.into_iter().map(BlockView::from).collect()))
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct MatrixQuery {
    /// `json` (default: nodes, legs with their four costs per profile and departure, what was
    /// left out), `csv` (one square matrix: `criterion`, `profile`, `slot`) or `geojson`.
    pub format: Option<String>,
    /// CSV: `time` (default), `energy`, `distance-water` or `distance-ground`.
    pub criterion: Option<String>,
    /// CSV: the navigation profile's name (default: the first).
    pub profile: Option<String>,
    /// CSV: the departure slot, from 0 (default 0).
    pub slot: Option<usize>,
}

#[utoipa::path(get, path = "/v1/plannings/{id}/matrix", operation_id = "get_planning_matrix", tag = "plannings", security(("bearer" = [])),
    params(("id" = String, Path, description = "Planning id"), MatrixQuery),
    responses((status = 200, description = "The matrix", content(
            (serde_json::Value = "application/json"),
            (String = "text/csv"),
            (serde_json::Value = "application/geo+json"))),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such planning", body = Problem),
        (status = 409, description = "Not done yet", body = Problem),
        (status = 422, description = "Unknown format, criterion, profile or slot", body = Problem)))]
pub async fn matrix(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
    QueryParams(q): QueryParams<MatrixQuery>,
) -> ApiResult<Response> {
    caller.require_pilot()?;
    let p = find(&state, &id).await?;
    if p.state != "done" {
        return Err(Problem::conflict(format!(
            "planning {id} is {}: its matrix is there once it is done",
            p.state
        )));
    }
    let text = state
        .store
        .planning_matrix(&id)
        .await?
        .ok_or_else(|| Problem::internal(format!("planning {id} is done without a matrix")))?;
    #[derive(Deserialize)]
    struct Stored {
        graph: Graph,
        matrix: CostMatrix,
    }
    let Stored { graph, matrix: m } = from_json("planning matrix", &text)?;
    let json = |content_type: &'static str, v: serde_json::Value| {
        ([(header::CONTENT_TYPE, content_type)], v.to_string()).into_response()
    };
    match q.format.as_deref().unwrap_or("json") {
        "json" => Ok(json("application/json", matrix_json(&graph, &m))),
        "geojson" => Ok(json("application/geo+json", matrix_geojson(&graph, &m))),
        "csv" => {
            let criterion: Criterion =
                q.criterion
                    .as_deref()
                    .unwrap_or("time")
                    .parse()
                    .map_err(|e: String| {
                        Problem::invalid("criterion", e.replacen("objective", "criterion", 1))
                    })?;
            let profile = match &q.profile {
                None => 0,
                Some(name) => m.profiles.iter().position(|p| p == name).ok_or_else(|| {
                    Problem::invalid(
                        "profile",
                        format!(
                            "no profile `{name}` in this matrix (it has {})",
                            m.profiles.join(", ")
                        ),
                    )
                })?,
            };
            let slot = q.slot.unwrap_or(0);
            if slot >= m.departures_s.len() {
                return Err(Problem::invalid(
                    "slot",
                    format!(
                        "slot {slot}: this matrix has {} departure slot(s), from 0",
                        m.departures_s.len()
                    ),
                ));
            }
            Ok((
                [(header::CONTENT_TYPE, "text/csv; charset=utf-8")],
                matrix_csv(&m, criterion, profile, slot),
            )
                .into_response())
        }
        other => Err(Problem::invalid(
            "format",
            format!("format '{other}': give json, csv or geojson"),
        )),
    }
}

#[derive(Debug, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanningMission {
    /// Defaults to the plan's name.
    pub name: Option<String>,
    /// Glider (id or name) to fly it.
    pub glider: Option<String>,
}

#[utoipa::path(post, path = "/v1/plannings/{id}/mission", operation_id = "create_planning_mission", tag = "plannings",
    request_body = PlanningMission, security(("bearer" = [])),
    params(("id" = String, Path, description = "Planning id")),
    responses((status = 201, description = "A mission flying the planned path (status `planned`), as POST /v1/missions makes it", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such planning", body = Problem),
        (status = 409, description = "A matrix planning (no path), or not done", body = Problem),
        (status = 422, description = "Unknown glider, or the plan does not fit it", body = Problem)))]
pub async fn mission(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
    JsonBody(body): JsonBody<PlanningMission>,
) -> ApiResult<(StatusCode, Json<MissionView>)> {
    caller.require_pilot()?;
    let p = find(&state, &id).await?;
    if p.kind == "matrix" {
        return Err(Problem::conflict(format!(
            "planning {id} is a matrix: it has no path to fly (plan a tour or a route)"
        )));
    }
    if p.state != "done" {
        return Err(Problem::conflict(format!(
            "planning {id} is {}: its plan is there once it is done",
            p.state
        )));
    }
    let result: serde_json::Value =
        from_json("planning result", p.result.as_deref().unwrap_or("null"))?;
    let plan = result["path"]["plan"].clone();
    if !plan.is_object() {
        return Err(Problem::internal(format!(
            "planning {id} is done without a plan"
        )));
    }
    let (plan, glider) = checked_plan(&state, Some(plan), None, body.glider.as_deref()).await?;
    let created = insert_mission(
        &state,
        &caller,
        &plan,
        glider,
        body.name.as_deref(),
        Vec::new(),
    )
    .await?;
    Ok((StatusCode::CREATED, Json(created)))
}

#[utoipa::path(post, path = "/v1/plannings/{id}/cancel", operation_id = "cancel_planning", tag = "plannings", security(("bearer" = [])),
    params(("id" = String, Path, description = "Planning id")),
    responses((status = 200, description = "Cancelled: its queued blocks are not flown, nothing is assembled", body = PlanningView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such planning", body = Problem),
        (status = 409, description = "Already done, failed or cancelled", body = Problem)))]
pub async fn cancel(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<PlanningView>> {
    caller.require_pilot()?;
    let p = find(&state, &id).await?;
    if !matches!(p.state.as_str(), "queued" | "running") {
        return Err(Problem::conflict(format!("planning {id} is {}", p.state)));
    }
    let p = state
        .store
        .cancel_planning(&id, &crate::service::now_rfc3339())
        .await?
        .ok_or_else(|| Problem::not_found(format!("no planning {id}")))?;
    if p.state != "cancelled" {
        return Err(Problem::conflict(format!("planning {id} is {}", p.state)));
    }
    Ok(Json(view(&state, p).await?))
}
