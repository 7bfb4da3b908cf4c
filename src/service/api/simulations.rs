//! `/v1/simulations`: an ad hoc plan run as a background job, for pilots comparing options.

use super::plans::checked_plan;
use crate::service::AppState;
use crate::service::api::datasets::JobView;
use crate::service::auth::Caller;
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::Deserialize;
use utoipa::ToSchema;

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewSimulation {
    /// The plan as a JSON object (the CLI's schema) …
    #[schema(value_type = Object)]
    pub plan: Option<serde_json::Value>,
    /// … or as TOML text.
    pub plan_toml: Option<String>,
    /// Fly it with this glider's pack, sensors and calibration (id or name).
    pub glider: Option<String>,
}

#[utoipa::path(post, path = "/v1/simulations", operation_id = "create_simulation", tag = "simulations", request_body = NewSimulation,
    security(("bearer" = [])),
    responses((status = 202, description = "Queued", body = JobView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 422, description = "Invalid plan, naming the field", body = Problem)))]
pub async fn create(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewSimulation>,
) -> ApiResult<(StatusCode, Json<JobView>)> {
    caller.require_pilot()?;
    let (plan, glider) =
        checked_plan(&state, body.plan, body.plan_toml, body.glider.as_deref()).await?;
    let payload = serde_json::json!({
        "plan": plan,
        "glider_id": glider.map(|g| g.id),
        "requested_by": caller.author(),
    });
    let id = state
        .store
        .enqueue_job(
            crate::store::jobs::JobKind::Simulation,
            &payload.to_string(),
            &crate::service::now_rfc3339(),
        )
        .await?;
    let job = state
        .store
        .job(&id)
        .await?
        .ok_or_else(|| Problem::internal("job vanished"))?;
    Ok((StatusCode::ACCEPTED, Json(JobView::from_row(job)?)))
}

async fn find(state: &AppState, id: &str) -> ApiResult<crate::store::jobs::JobRow> {
    state
        .store
        .job(id)
        .await?
        .filter(|j| j.kind() == Some(crate::store::jobs::JobKind::Simulation))
        .ok_or_else(|| Problem::not_found(format!("no simulation {id}")))
}

#[utoipa::path(get, path = "/v1/simulations", operation_id = "list_simulations", tag = "simulations", security(("bearer" = [])),
    responses((status = 200, description = "Every simulation job", body = [JobView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn list(State(state): State<AppState>, caller: Caller) -> ApiResult<Json<Vec<JobView>>> {
    caller.require_pilot()?;
    let rows = state
        .store
        .jobs(Some(crate::store::jobs::JobKind::Simulation))
        .await?;
    Ok(Json(
        rows.into_iter()
            .map(JobView::from_row)
            .collect::<ApiResult<_>>()?,
    ))
}

#[utoipa::path(get, path = "/v1/simulations/{id}", operation_id = "get_simulation", tag = "simulations", security(("bearer" = [])),
    params(("id" = String, Path, description = "Simulation id")),
    responses((status = 200, description = "Status, and the result once done", body = JobView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such simulation", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<JobView>> {
    caller.require_pilot()?;
    Ok(Json(JobView::from_row(find(&state, &id).await?)?))
}

#[utoipa::path(post, path = "/v1/simulations/{id}/cancel", operation_id = "cancel_simulation", tag = "simulations", security(("bearer" = [])),
    params(("id" = String, Path, description = "Simulation id")),
    responses((status = 200, description = "Cancelled (a running one ends cancelled, without a result)", body = JobView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such simulation", body = Problem)))]
pub async fn cancel(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<JobView>> {
    caller.require_pilot()?;
    find(&state, &id).await?;
    let job = state
        .store
        .cancel_job(&id, &crate::service::now_rfc3339())
        .await?
        .ok_or_else(|| Problem::not_found(format!("no simulation {id}")))?;
    Ok(Json(JobView::from_row(job)?))
}
