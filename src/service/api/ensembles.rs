//! A mission's ensemble settings (`/v1/missions/{id}/ensemble`): how many members its
//! forecasts' ensembles fly, the stated errors, the recovery points of the point of no return
//! and the extra current datasets of a multi-model ensemble.

use super::missions::find_mission;
use crate::env::DatasetKind;
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::engine::ensembles::MissionEnsemble;
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use crate::store::to_json;
use axum::Json;
use axum::extract::State;

#[utoipa::path(get, path = "/v1/missions/{id}/ensemble", operation_id = "get_mission_ensemble", tag = "forecasts", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "The mission's ensemble settings (empty: the server's defaults)", body = MissionEnsemble),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<MissionEnsemble>> {
    caller.require_pilot()?;
    find_mission(&state, &id).await?;
    Ok(Json(state.mission_ensemble(&id).await?))
}

#[utoipa::path(put, path = "/v1/missions/{id}/ensemble", operation_id = "set_mission_ensemble", tag = "forecasts", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    request_body = MissionEnsemble,
    responses((status = 200, description = "The settings now in force, for the next forecast's ensemble", body = MissionEnsemble),
        (status = 400, description = "Not JSON", body = Problem),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "The mission has ended", body = Problem),
        (status = 422, description = "A setting is invalid or unknown, naming it", body = Problem)))]
pub async fn put(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
    JsonBody(settings): JsonBody<MissionEnsemble>,
) -> ApiResult<Json<MissionEnsemble>> {
    caller.require_pilot()?;
    let m = find_mission(&state, &id).await?;
    if m.status() == crate::mission::MissionStatus::Ended {
        return Err(Problem::conflict(format!("mission {id} has ended")));
    }
    let ctx = state.mission_context(m).await?;
    settings
        .check(&ctx.resolved)
        .map_err(|e| Problem::invalid("ensemble", e))?;
    for (i, d) in settings.current_datasets.iter().enumerate() {
        let field = format!("current_datasets[{i}]");
        let row = state
            .store
            .dataset(d)
            .await?
            .ok_or_else(|| Problem::invalid(&field, format!("there is no dataset {d}")))?;
        if row.kind != DatasetKind::Currents {
            return Err(Problem::invalid(
                &field,
                format!("dataset {d} (`{}`) is not a currents dataset", row.name),
            ));
        }
        if row.status == "failed" {
            return Err(Problem::invalid(
                &field,
                format!(
                    "dataset {d} (`{}`) failed: {}",
                    row.name,
                    row.error.unwrap_or_default()
                ),
            ));
        }
    }
    state
        .store
        .set_mission_ensemble(
            &id,
            &to_json(&settings),
            &caller.author(),
            &crate::service::now_rfc3339(),
        )
        .await?;
    Ok(Json(settings))
}
