//! `/v1/datasets`: current forecasts and bathymetry the missions fly through, and `/v1/jobs`.
//!
//! A dataset is a NetCDF file on the server's disk or a URL the server downloads. Its time span
//! and box are read from the file; missions use the newest ready dataset that covers the
//! glider. Registering one queues a replanning job for every mission it covers.

use super::parse_time;
use crate::env::DatasetKind;
use crate::env::netcdf::bathymetry::inspect_bathymetry;
use crate::env::netcdf::product::inspect_current_files;
use crate::geo::extent::Extent;
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::extract::{JsonBody, PathId, QueryParams};
use crate::service::problem::{ApiResult, Problem};
use crate::store::datasets::DatasetRow;
use crate::store::jobs::{JobKind, JobRow};
use crate::store::{from_json, new_id};
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use std::path::Path;
use utoipa::{IntoParams, ToSchema};

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewDataset {
    /// `currents` or `bathymetry`.
    pub kind: String,
    pub name: String,
    /// A NetCDF file in one of the server's data directories (`data_dir`, `dataset_dirs`):
    /// absolute, or relative to a data directory.
    pub path: Option<String>,
    /// Or a URL the server downloads (schemes `download_schemes`, https by default; public
    /// addresses only unless configured otherwise).
    pub url: Option<String>,
    /// The SHA-256 the downloaded file must have (64 hexadecimal digits); a different file
    /// fails the download job.
    pub sha256: Option<String>,
    /// Eastward and northward variables, when the names are not standard.
    pub east_var: Option<String>,
    pub north_var: Option<String>,
    /// Bathymetry variable, when not standard.
    pub variable: Option<String>,
    /// Valid time span (RFC 3339); defaults to the file's time axis.
    pub valid_from: Option<String>,
    pub valid_to: Option<String>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct DatasetView {
    pub id: String,
    #[schema(value_type = String)]
    pub kind: DatasetKind,
    pub name: String,
    pub source: String,
    /// `fetching`, `ready` or `failed`.
    pub status: String,
    pub error: Option<String>,
    pub valid_from: Option<String>,
    pub valid_to: Option<String>,
    pub lat_min_deg: Option<f64>,
    pub lat_max_deg: Option<f64>,
    pub lon_min_deg: Option<f64>,
    pub lon_max_deg: Option<f64>,
    pub created_at: String,
    /// Replanning jobs queued by this registration.
    #[serde(default)]
    pub replan_jobs: Vec<String>,
}

impl DatasetView {
    fn from_row(d: DatasetRow, replan_jobs: Vec<String>) -> Self {
        let edge = |deg: fn(&Extent) -> f64| d.extent.as_ref().map(deg);
        Self {
            id: d.id,
            kind: d.kind,
            name: d.name,
            source: d.source,
            status: d.status,
            error: d.error,
            valid_from: d.valid_from_s.map(crate::report::rfc3339),
            valid_to: d.valid_to_s.map(crate::report::rfc3339),
            lat_min_deg: edge(|e| e.lat_south_deg),
            lat_max_deg: edge(|e| e.lat_north_deg),
            lon_min_deg: edge(|e| e.lon_west_deg),
            lon_max_deg: edge(|e| e.lon_east_deg),
            created_at: d.created_at,
            replan_jobs,
        }
    }
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct JobView {
    pub id: String,
    /// `replan`, `simulation`, `fetch` or `planning`.
    pub kind: String,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub state: String,
    #[schema(value_type = Object)]
    pub payload: serde_json::Value,
    #[schema(value_type = Object)]
    pub result: Option<serde_json::Value>,
    pub error: Option<String>,
    pub attempts: i64,
    pub claimed_by: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
}

impl JobView {
    pub fn from_row(j: JobRow) -> ApiResult<Self> {
        Ok(Self {
            payload: from_json("job payload", &j.payload)?,
            result: j
                .result
                .as_deref()
                .map(|r| from_json("job result", r))
                .transpose()?,
            id: j.id,
            kind: j.kind,
            state: j.state,
            error: j.error,
            attempts: j.attempts,
            claimed_by: j.claimed_by,
            created_at: j.created_at,
            started_at: j.started_at,
            finished_at: j.finished_at,
        })
    }
}

/// Reads a file's coverage into the row (blocking: call from the blocking pool).
pub fn read_coverage(row: &mut DatasetRow, path: &Path) -> Result<(), String> {
    let parse = |t: &str| {
        chrono::DateTime::parse_from_rfc3339(t)
            .map(|t| t.timestamp_micros() as f64 / 1e6)
            .ok()
    };
    match row.kind {
        DatasetKind::Currents => {
            let r = inspect_current_files(
                &[path.to_path_buf()],
                row.east_var.as_deref(),
                row.north_var.as_deref(),
            )
            .map_err(|e| e.to_string())?;
            row.extent = Some(r.extent);
            row.valid_from_s = row.valid_from_s.or_else(|| parse(&r.time_start));
            row.valid_to_s = row.valid_to_s.or_else(|| parse(&r.time_end));
        }
        DatasetKind::Bathymetry => {
            let r = inspect_bathymetry(path, row.variable.as_deref()).map_err(|e| e.to_string())?;
            row.extent = Some(r.extent);
        }
    }
    row.local_path = Some(path.display().to_string());
    Ok(())
}

/// Queues a replanning job for every mission being flown whose glider the dataset covers.
pub async fn queue_replans(
    state: &AppState,
    d: &DatasetRow,
    reason: &str,
) -> ApiResult<Vec<String>> {
    let mut jobs = Vec::new();
    let now = crate::service::now_rfc3339();
    for m in state.store.flown_missions().await? {
        // One mission's unreadable forecast must not hold back the others' replans.
        let f = match state.latest_forecast(&m.id).await {
            Ok(Some(f)) => f,
            Ok(None) => continue,
            Err(e) => {
                tracing::warn!(mission = %m.id, error = %e, "not replanned");
                continue;
            }
        };
        let Some(fix) = f.model().last_fix else {
            continue;
        };
        if d.covers(fix.position) {
            let payload =
                serde_json::json!({"mission_id": m.id, "reason": reason, "dataset_id": d.id});
            jobs.push(
                state
                    .store
                    .enqueue_job(JobKind::Replan, &payload.to_string(), &now)
                    .await?,
            );
        }
    }
    Ok(jobs)
}

#[utoipa::path(post, path = "/v1/datasets", operation_id = "register_dataset", tag = "datasets", request_body = NewDataset,
    security(("bearer" = [])),
    responses((status = 201, description = "Registered (ready, or fetching for a URL); replans queued", body = DatasetView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 422, description = "Invalid field, or a file glidepath cannot read", body = Problem)))]
pub async fn register(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewDataset>,
) -> ApiResult<(StatusCode, Json<DatasetView>)> {
    caller.require_pilot()?;
    let kind: DatasetKind = body
        .kind
        .parse()
        .map_err(|message: String| Problem::invalid("kind", message))?;
    let name = crate::names::checked_name(&body.name, 200)
        .map_err(|e| Problem::invalid("name", e.message))?;
    let valid_from_s = body
        .valid_from
        .as_deref()
        .map(|t| parse_time("valid_from", t))
        .transpose()?;
    let valid_to_s = body
        .valid_to
        .as_deref()
        .map(|t| parse_time("valid_to", t))
        .transpose()?;
    if let (Some(a), Some(b)) = (valid_from_s, valid_to_s) {
        if b < a {
            return Err(Problem::invalid("valid_to", "ends before valid_from"));
        }
    }
    if let Some(digest) = &body.sha256 {
        if digest.len() != 64 || !digest.chars().all(|c| c.is_ascii_hexdigit()) {
            return Err(Problem::invalid(
                "sha256",
                "give the SHA-256 of the file as 64 hexadecimal digits",
            ));
        }
    }
    let source = match (&body.path, &body.url) {
        (Some(p), None) => p.clone(),
        (None, Some(u)) => {
            // Scheme and addresses now, for a clear answer; the download checks them again.
            let policy = state.config.download_policy();
            let url = u.clone();
            tokio::task::spawn_blocking(move || policy.check_source(&url))
                .await
                .map_err(|e| Problem::internal(e.to_string()))?
                .map_err(|e| Problem::invalid("url", e.to_string()))?;
            u.clone()
        }
        _ => {
            return Err(Problem::invalid(
                "path",
                "give exactly one of `path` and `url`",
            ));
        }
    };
    let mut row = DatasetRow {
        id: new_id(),
        kind,
        name,
        source: source.clone(),
        local_path: None,
        east_var: body.east_var,
        north_var: body.north_var,
        variable: body.variable,
        valid_from_s,
        valid_to_s,
        extent: None,
        status: "fetching".into(),
        error: None,
        created_at: crate::service::now_rfc3339(),
    };
    if body.path.is_some() {
        // One answer for every path outside the data directories, existing or not.
        let dirs = state.config.data_dirs();
        let requested = source.clone();
        let path = tokio::task::spawn_blocking(move || dirs.resolve(&requested))
            .await
            .map_err(|e| Problem::internal(e.to_string()))?
            .map_err(|e| Problem::invalid("path", e.to_string()))?;
        let mut r = row.clone();
        row = tokio::task::spawn_blocking(move || read_coverage(&mut r, &path).map(|_| r))
            .await
            .map_err(|e| Problem::internal(e.to_string()))?
            .map_err(|e| Problem::invalid("path", e))?;
        row.status = "ready".into();
        state.store.insert_dataset(&row).await?;
        let jobs = queue_replans(&state, &row, "new dataset").await?;
        Ok((StatusCode::CREATED, Json(DatasetView::from_row(row, jobs))))
    } else {
        state.store.insert_dataset(&row).await?;
        let payload = serde_json::json!({"dataset_id": row.id, "sha256": body.sha256});
        let job = state
            .store
            .enqueue_job(
                JobKind::Fetch,
                &payload.to_string(),
                &crate::service::now_rfc3339(),
            )
            .await?;
        Ok((
            StatusCode::CREATED,
            Json(DatasetView::from_row(row, vec![job])),
        ))
    }
}

#[utoipa::path(get, path = "/v1/datasets", operation_id = "list_datasets", tag = "datasets", security(("bearer" = [])),
    responses((status = 200, description = "Every dataset", body = [DatasetView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
) -> ApiResult<Json<Vec<DatasetView>>> {
    caller.require_pilot()?;
    let rows = state.store.datasets().await?;
    Ok(Json(
        rows.into_iter()
            .map(|d| DatasetView::from_row(d, vec![]))
            .collect(),
    ))
}

#[utoipa::path(get, path = "/v1/datasets/{id}", operation_id = "get_dataset", tag = "datasets", security(("bearer" = [])),
    params(("id" = String, Path, description = "Dataset id")),
    responses((status = 200, description = "The dataset", body = DatasetView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such dataset", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<DatasetView>> {
    caller.require_pilot()?;
    let d = state
        .store
        .dataset(&id)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no dataset {id}")))?;
    Ok(Json(DatasetView::from_row(d, vec![])))
}

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct JobFilter {
    /// Only jobs of this kind; any other value is refused (400).
    #[param(inline)]
    pub kind: Option<JobKind>,
}

#[utoipa::path(get, path = "/v1/jobs", operation_id = "list_jobs", tag = "datasets", security(("bearer" = [])),
    params(JobFilter),
    responses((status = 200, description = "Background jobs, oldest first", body = [JobView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn jobs(
    State(state): State<AppState>,
    caller: Caller,
    QueryParams(filter): QueryParams<JobFilter>,
) -> ApiResult<Json<Vec<JobView>>> {
    caller.require_pilot()?;
    let rows = state.store.jobs(filter.kind).await?;
    Ok(Json(
        rows.into_iter()
            .map(JobView::from_row)
            .collect::<ApiResult<_>>()?,
    ))
}
