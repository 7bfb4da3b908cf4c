//! `/v1/missions`: plans (the CLI's schema, or a SeaExplorer `.msn` converted to it), their
//! life cycle (assign, start, pause, end), amendments that keep every previous version, and
//! forecasts.

use super::gliders::named_glider;
use super::plans::{MsnPlanOptions, checked_plan, msn_problem, read_msn_plan};
use crate::mission::MissionPlan;
use crate::mission::plan::MAX_PLAN_NAME_CHARS;
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::engine::resolve_plan;
use crate::service::extract::{JsonBody, PathId, QueryParams};
use crate::service::problem::{ApiResult, Problem};
use crate::store::missions::{MissionEventRow, MissionRow, PlanVersionRow};
use crate::store::{from_json, new_id, to_json};
use crate::supervision::{Fix, ModelState};
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use utoipa::{IntoParams, ToSchema};

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewMission {
    /// Defaults to the plan's name.
    pub name: Option<String>,
    /// The plan as a JSON object in the CLI's plan schema (see `examples/`).
    #[schema(value_type = Object)]
    pub plan: Option<serde_json::Value>,
    /// Or the plan as TOML text, exactly as in a plan file.
    pub plan_toml: Option<String>,
    /// Or a SeaExplorer mission file (`.msn`) as text, with `msn_options` for what such a file
    /// does not hold. The mission stores the plan converted from it (the CLI's schema), whose
    /// segments fly from the launch position (`from = "start"`).
    pub plan_msn: Option<String>,
    /// With `plan_msn` only: its launch position (required), time, pack, validation distance and
    /// surface time.
    pub msn_options: Option<MsnPlanOptions>,
    /// Glider (id or name) to fly it.
    pub glider: Option<String>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct MissionView {
    pub id: String,
    pub name: String,
    pub glider_id: Option<String>,
    /// `planned`, `active`, `paused` or `ended` (by the pilot, or by the surfacing that
    /// completed the plan: its events say which).
    pub status: MissionStatus,
    pub plan_version: i64,
    pub created_at: String,
    pub updated_at: String,
    /// The current plan.
    #[schema(value_type = Object)]
    pub plan: serde_json::Value,
    /// What reading the plan had to say (a `.msn`'s settings that are not applied, the values
    /// taken from `msn_options`); only in the answer that creates the mission.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct MissionEventView {
    pub action: String,
    pub detail: Option<String>,
    pub author: String,
    pub created_at: String,
}

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Assignment {
    /// Glider id or name.
    pub glider: String,
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct MissionFilter {
    /// Only missions in this state; any other value is refused (400).
    #[param(inline)]
    pub status: Option<MissionStatus>,
}

pub use crate::mission::MissionStatus;

fn view(m: MissionRow, plan: &PlanVersionRow) -> ApiResult<MissionView> {
    let status = m.status();
    Ok(MissionView {
        plan: from_json("mission plan", &plan.plan)?,
        id: m.id,
        name: m.name,
        glider_id: m.glider_id,
        status,
        plan_version: m.plan_version,
        created_at: m.created_at,
        updated_at: m.updated_at,
        notes: Vec::new(),
    })
}

pub(crate) async fn mission_view(state: &AppState, m: MissionRow) -> ApiResult<MissionView> {
    let plan = state
        .store
        .plan_version(&m.id, m.plan_version)
        .await?
        .ok_or_else(|| Problem::internal(format!("mission {} lost its plan", m.id)))?;
    view(m, &plan)
}

pub(crate) async fn find_mission(state: &AppState, id: &str) -> ApiResult<MissionRow> {
    tracing::Span::current().record("mission", id);
    state
        .store
        .mission(id)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no mission {id}")))
}

#[utoipa::path(post, path = "/v1/missions", operation_id = "create_mission", tag = "missions", request_body = NewMission,
    security(("bearer" = [])),
    responses((status = 201, description = "Created (status `planned`)", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 422, description = "Invalid plan, naming the field", body = Problem)))]
pub async fn create(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewMission>,
) -> ApiResult<(StatusCode, Json<MissionView>)> {
    caller.require_pilot()?;
    let (plan, glider, notes) = match (body.plan_msn, body.msn_options) {
        (None, Some(_)) => {
            return Err(Problem::invalid(
                "msn_options",
                "msn_options go with plan_msn (a SeaExplorer .msn); `plan` and `plan_toml` \
                 give these values themselves",
            ));
        }
        (None, None) => {
            if body.plan.is_none() && body.plan_toml.is_none() {
                return Err(Problem::invalid(
                    "plan",
                    "give exactly one of `plan` (JSON), `plan_toml` and `plan_msn` (a SeaExplorer .msn)",
                ));
            }
            let (plan, glider) =
                checked_plan(&state, body.plan, body.plan_toml, body.glider.as_deref()).await?;
            (plan, glider, Vec::new())
        }
        (Some(text), options) => {
            if body.plan.is_some() || body.plan_toml.is_some() {
                return Err(Problem::invalid(
                    "plan_msn",
                    "give exactly one of `plan` (JSON), `plan_toml` and `plan_msn`",
                ));
            }
            let glider = named_glider(&state, "glider", body.glider.as_deref()).await?;
            let vehicle = state.engine.vehicle_for(glider.as_ref())?;
            let read = read_msn_plan(
                &text,
                options.unwrap_or_default(),
                glider.as_ref(),
                vehicle.as_ref(),
            )?;
            resolve_plan(&read.plan, glider.as_ref(), vehicle.as_ref())
                .map_err(|e| msn_problem(e.into(), &read))?;
            (read.plan, glider, read.notes)
        }
    };
    let created =
        insert_mission(&state, &caller, &plan, glider, body.name.as_deref(), notes).await?;
    Ok((StatusCode::CREATED, Json(created)))
}

/// Stores a new mission (status `planned`) flying a checked plan, named `name` or as its plan.
pub(crate) async fn insert_mission(
    state: &AppState,
    caller: &Caller,
    plan: &MissionPlan,
    glider: Option<crate::store::gliders::GliderRow>,
    name: Option<&str>,
    notes: Vec<String>,
) -> ApiResult<MissionView> {
    let now = crate::service::now_rfc3339();
    let name = crate::names::checked_name(name.unwrap_or(&plan.name), MAX_PLAN_NAME_CHARS)
        .map_err(|e| Problem::invalid("name", e.message))?;
    let row = MissionRow {
        id: new_id(),
        name,
        glider_id: glider.map(|g| g.id),
        status: MissionStatus::Planned.as_str().into(),
        plan_version: 1,
        revision: 0,
        created_at: now.clone(),
        updated_at: now,
    };
    let plan_json = to_json(plan);
    state
        .store
        .insert_mission(&row, &plan_json, &caller.author())
        .await?;
    tracing::Span::current().record("mission", row.id.as_str());
    let plan_row = PlanVersionRow {
        mission_id: row.id.clone(),
        version: 1,
        plan: plan_json,
        amendment: None,
        author: caller.author(),
        created_at: row.created_at.clone(),
    };
    let mut created = view(row, &plan_row)?;
    created.notes = notes;
    Ok(created)
}

#[utoipa::path(get, path = "/v1/missions", operation_id = "list_missions", tag = "missions", security(("bearer" = [])),
    params(MissionFilter),
    responses((status = 200, description = "Missions", body = [MissionView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
    QueryParams(filter): QueryParams<MissionFilter>,
) -> ApiResult<Json<Vec<MissionView>>> {
    caller.require_pilot()?;
    let rows = state
        .store
        .list_missions(filter.status.map(MissionStatus::as_str))
        .await?;
    let mut out = Vec::with_capacity(rows.len());
    for m in rows {
        out.push(mission_view(&state, m).await?);
    }
    Ok(Json(out))
}

#[utoipa::path(get, path = "/v1/missions/{id}", operation_id = "get_mission", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "The mission and its current plan", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<MissionView>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    Ok(Json(mission_view(&state, m).await?))
}

#[utoipa::path(post, path = "/v1/missions/{id}/assign", operation_id = "assign_mission", tag = "missions", request_body = Assignment,
    security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Assigned", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "The mission is not planned", body = Problem),
        (status = 422, description = "Unknown glider, or the plan does not fit it", body = Problem)))]
pub async fn assign(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
    JsonBody(body): JsonBody<Assignment>,
) -> ApiResult<Json<MissionView>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    if m.status() != MissionStatus::Planned {
        return Err(Problem::conflict(format!(
            "mission {id} is {}: only a planned mission can change glider",
            m.status
        )));
    }
    let glider = state
        .store
        .glider(&body.glider)
        .await?
        .ok_or_else(|| Problem::invalid("glider", format!("no glider `{}`", body.glider)))?;
    let ctx_plan = state
        .store
        .plan_version(&m.id, m.plan_version)
        .await?
        .ok_or_else(|| Problem::internal("mission without plan"))?;
    let plan: MissionPlan = from_json("mission plan", &ctx_plan.plan)?;
    let vehicle = state.engine.vehicle_for(Some(&glider))?;
    resolve_plan(&plan, Some(&glider), vehicle.as_ref())?;
    transition(
        &state,
        &caller,
        m,
        MissionStatus::Planned,
        Some(glider.id),
        "assign",
        Some(glider.name),
    )
    .await
}

/// Moves a mission to `status` (if nobody changed it meanwhile) and answers its view.
async fn transition(
    state: &AppState,
    caller: &Caller,
    m: MissionRow,
    status: MissionStatus,
    glider_id: Option<String>,
    action: &str,
    detail: Option<String>,
) -> ApiResult<Json<MissionView>> {
    let now = crate::service::now_rfc3339();
    let updated = state
        .store
        .update_mission(
            &m.id,
            m.revision,
            status.as_str(),
            glider_id.as_deref(),
            action,
            detail.as_deref(),
            &caller.author(),
            &now,
        )
        .await?;
    if !updated {
        return Err(Problem::conflict(format!(
            "mission {} changed while this request was handled; try again",
            m.id
        )));
    }
    let m = find_mission(state, &m.id).await?;
    Ok(Json(mission_view(state, m).await?))
}

#[utoipa::path(post, path = "/v1/missions/{id}/start", operation_id = "start_mission", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Active; a first forecast from launch is stored", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "No glider, the glider flies another mission, or the mission ended", body = Problem)))]
pub async fn start(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<MissionView>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    let Some(glider_id) = m.glider_id.clone() else {
        return Err(Problem::conflict(format!(
            "mission {id} has no glider: assign one first"
        )));
    };
    if m.status() == MissionStatus::Ended {
        return Err(Problem::conflict(format!("mission {id} is ended")));
    }
    if let Some(other) = state.store.current_mission_of(&glider_id).await? {
        if other.id != m.id {
            return Err(Problem::conflict(format!(
                "the glider already flies mission {} ({})",
                other.id, other.name
            )));
        }
    }
    // The open-loop forecast from launch (what the next surfacings are compared with) is
    // computed first: a start that cannot forecast changes nothing. A mission active without
    // any forecast (an older failure) gets one here.
    let needs_forecast = state.store.latest_forecast(&id).await?.is_none();
    let launch = if needs_forecast {
        let ctx = state.mission_context(m.clone()).await?;
        let mut model = ModelState::default();
        model.assimilate(&ctx.resolved, &Fix::launch(&ctx.resolved));
        Some(
            state
                .compute_forecast(&ctx, model, None, "start", None, None)
                .await?
                .1,
        )
    } else {
        None
    };
    let view = if m.status() == MissionStatus::Active {
        Json(mission_view(&state, m.clone()).await?)
    } else {
        transition(
            &state,
            &caller,
            m.clone(),
            MissionStatus::Active,
            Some(glider_id),
            "start",
            None,
        )
        .await?
    };
    if let Some(row) = launch {
        let revision = if m.status() == MissionStatus::Active {
            m.revision
        } else {
            m.revision + 1
        };
        if !state.store.record_forecast(&id, revision, &row).await? {
            return Err(Problem::conflict(format!(
                "mission {id} changed while it was started; start it again"
            )));
        }
    }
    Ok(view)
}

#[utoipa::path(post, path = "/v1/missions/{id}/pause", operation_id = "pause_mission", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Paused (surfacings are still taken in)", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "The mission is not active", body = Problem)))]
pub async fn pause(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<MissionView>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    if m.status() != MissionStatus::Active {
        return Err(Problem::conflict(format!(
            "mission {id} is {}, not active",
            m.status
        )));
    }
    let glider = m.glider_id.clone();
    transition(
        &state,
        &caller,
        m,
        MissionStatus::Paused,
        glider,
        "pause",
        None,
    )
    .await
}

#[utoipa::path(post, path = "/v1/missions/{id}/end", operation_id = "end_mission", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Ended", body = MissionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "Already ended", body = Problem)))]
pub async fn end(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<MissionView>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    if m.status() == MissionStatus::Ended {
        return Err(Problem::conflict(format!("mission {id} has already ended")));
    }
    let glider = m.glider_id.clone();
    transition(
        &state,
        &caller,
        m,
        MissionStatus::Ended,
        glider,
        "end",
        None,
    )
    .await
}

#[utoipa::path(get, path = "/v1/missions/{id}/events", operation_id = "list_mission_events", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Who did what, when", body = [MissionEventView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem)))]
pub async fn events(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<Vec<MissionEventView>>> {
    caller.require_pilot()?;
    find_mission(&state, &id).await?;
    let rows: Vec<MissionEventRow> = state.store.mission_events(&id).await?;
    Ok(Json(
        rows.into_iter()
            .map(|e| MissionEventView {
                action: e.action,
                detail: e.detail,
                author: e.author,
                created_at: e.created_at,
            })
            .collect(),
    ))
}
