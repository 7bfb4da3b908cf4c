//! `POST /v1/gliders/{id}/telemetry?file=NAME`: one file as the glider sent it (a SeaExplorer
//! navigation `*.gli.sub.N` or payload `*.pld1.sub.N` log, realtime or delayed, plain or
//! gzipped), answered as a surfacing is.
//!
//! Reading the file is the vehicle's business ([`crate::vehicle::seaexplorer::telemetry`]); this
//! handler stores it (once per mission, name and content), hands what it says to the internal
//! model and answers:
//! - a navigation file's GPS fix becomes a surfacing (judged, stored and answered like a posted
//!   one), its dive teaches the model the glider's trim and timing, and the forecast starts
//!   where that dive ended;
//! - a navigation file without a fix still teaches its dive;
//! - a payload file's CTD gives the water's density profile, which the trim and the forecast's
//!   glides use.

use super::forecasts::ForecastView;
use super::surfacings::{PositionBody, SurfacingBody, SurfacingView, check};
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::engine::reports::{Report, take_report};
use crate::service::extract::{PathId, QueryParams};
use crate::service::problem::{ApiResult, Problem};
use crate::store::telemetry::TelemetryRow;
use crate::store::{from_json, new_id, to_json};
use crate::vehicle::seaexplorer::formats::{
    LogKind, LogName, decode_log_within, log_name, parse_gli, parse_pld1_ctd,
};
use crate::vehicle::seaexplorer::telemetry::{
    NavigationCycle, navigation_cycle, payload_densities,
};
use crate::vehicle::telemetry::DensitySample;
use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use axum::http::{HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use utoipa::{IntoParams, ToSchema};

/// Largest text a posted file may expand to, bytes: a full-rate payload log of a long cycle is
/// tens of megabytes.
const MAX_TEXT_BYTES: u64 = 256 << 20;

#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct TelemetryQuery {
    /// The file's name as the glider wrote it, e.g. `sea035.12.gli.sub.38` or
    /// `sea046.45.pld1.raw.10.gz`: it says the cycle and the kind.
    pub file: String,
}

/// A stored telemetry file.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct TelemetryFileView {
    pub id: String,
    pub name: String,
    /// `navigation` or `payload`.
    pub kind: String,
    pub cycle: i64,
    pub sha256: String,
    pub size_bytes: i64,
    pub received_at: String,
    /// What was read from it.
    #[schema(value_type = Object)]
    pub summary: serde_json::Value,
}

/// The answer to a telemetry file.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct TelemetryAnswer {
    pub file: TelemetryFileView,
    /// The surfacing the file carried (a navigation file with a GPS fix).
    pub surfacing: Option<SurfacingView>,
    pub forecast: ForecastView,
}

/// What a navigation file was read as, for the stored summary.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct NavigationSummary {
    records: usize,
    /// The surfacing after this dive number.
    fix_after_dive: Option<u32>,
    cycle: NavigationCycle,
}

/// What a payload file was read as.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PayloadSummary {
    ctd_samples: usize,
    densities: usize,
    min_density_kg_m3: Option<f64>,
    max_density_kg_m3: Option<f64>,
    max_depth_m: Option<f64>,
}

fn file_view(row: &TelemetryRow) -> ApiResult<TelemetryFileView> {
    Ok(TelemetryFileView {
        id: row.id.clone(),
        name: row.name.clone(),
        kind: row.kind.clone(),
        cycle: row.cycle,
        sha256: row.sha256.clone(),
        size_bytes: row.size_bytes,
        received_at: row.received_at.clone(),
        summary: from_json("telemetry summary", &row.summary)?,
    })
}

fn respond(code: StatusCode, duplicate: bool, answer: TelemetryAnswer) -> Response {
    let mut headers = HeaderMap::new();
    headers.insert(
        "glidepath-duplicate",
        HeaderValue::from_static(if duplicate { "true" } else { "false" }),
    );
    (code, headers, Json(answer)).into_response()
}

/// The answer a stored file got.
async fn stored_answer(state: &AppState, row: &TelemetryRow) -> ApiResult<Response> {
    let forecast = match &row.forecast_id {
        Some(id) => state.store.forecast(id).await?,
        None => None,
    }
    .ok_or_else(|| Problem::internal("a stored telemetry file without its answer"))?;
    let forecast = crate::store::forecast_record::ForecastRecord::from_json(&forecast.body)?;
    let surfacing = match &row.surfacing_id {
        Some(id) => state
            .store
            .surfacings(row.mission_id.as_deref().unwrap_or_default())
            .await?
            .into_iter()
            .find(|s| &s.id == id)
            .map(|s| SurfacingView::from_row(&s))
            .transpose()?,
        None => None,
    };
    Ok(respond(
        StatusCode::OK,
        true,
        TelemetryAnswer {
            file: file_view(row)?,
            surfacing,
            forecast: ForecastView::of(&forecast),
        },
    ))
}

/// A file name the service takes: a SeaExplorer log's, with no path in it.
fn checked_name(name: &str) -> ApiResult<LogName> {
    if name.is_empty()
        || name.len() > 200
        || name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
    {
        return Err(Problem::invalid(
            "file",
            "give the file's own name (no directory, at most 200 characters)",
        ));
    }
    log_name(name).ok_or_else(|| {
        Problem::invalid(
            "file",
            format!(
                "`{name}` is not a SeaExplorer navigation or payload log name: expected NAME.gli.sub.N or NAME.pld1.sub.N (or .raw.N), optionally .gz"
            ),
        )
    })
}

#[utoipa::path(post, path = "/v1/gliders/{id}/telemetry", operation_id = "post_telemetry", tag = "surfacings",
    request_body(content = Vec<u8>, description = "The file's bytes as the glider sent them (text or gzip)", content_type = "application/octet-stream"),
    security(("bearer" = [])),
    params(("id" = String, Path, description = "Glider id or name"), TelemetryQuery),
    responses((status = 201, description = "Stored; what it taught the model and the forecast", body = TelemetryAnswer),
        (status = 200, description = "The same file again: the answer it got the first time", body = TelemetryAnswer),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "A token of another glider", body = Problem),
        (status = 404, description = "No such glider", body = Problem),
        (status = 409, description = "The glider flies no mission", body = Problem),
        (status = 413, description = "Body too large", body = Problem),
        (status = 422, description = "Not a file of this glider's kind, or broken (the problem names the line and column)", body = Problem)))]
pub async fn post(
    State(state): State<AppState>,
    caller: Caller,
    PathId(glider): PathId,
    QueryParams(query): QueryParams<TelemetryQuery>,
    body: Bytes,
) -> ApiResult<Response> {
    let glider = super::surfacings::ingest_glider(&state, &caller, &glider).await?;
    let name = checked_name(&query.file)?;
    let mission = crate::service::api::surfacings::reporting_mission(&state, &glider)
        .await?
        .ok_or_else(|| {
            Problem::conflict(format!(
                "glider {} flies no active mission: start one before posting its files",
                glider.name
            ))
        })?;
    tracing::Span::current().record("mission", mission.id.as_str());
    let sha256: String = Sha256::digest(&body)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if let Some(row) = state
        .store
        .telemetry_file(&mission.id, &query.file, &sha256)
        .await?
    {
        return stored_answer(&state, &row).await;
    }
    if body.is_empty() {
        return Err(Problem::invalid("body", "the file is empty"));
    }
    // A log compresses about tenfold; far beyond that it is not a log (or a decompression bomb).
    let text = decode_log_within(&query.file, &body, MAX_TEXT_BYTES)
        .map_err(|e| Problem::invalid("body", e.to_string()))?;
    let ctx = state.mission_context(mission.clone()).await?;
    let (summary, surfacing, forecast) = match name.kind {
        LogKind::Navigation => {
            let records = parse_gli(&text, &query.file)
                .map_err(|e| Problem::invalid("body", e.to_string()))?;
            if records.is_empty() {
                return Err(Problem::invalid(
                    "body",
                    format!("{}: a header but no records", query.file),
                ));
            }
            // The payload of the same cycle may have come first: its CTD gives the densities.
            let densities: Vec<(f64, f64)> = cycle_densities(&state, &mission.id, name.cycle)
                .await?
                .iter()
                .map(|d| (d.time_s, d.density_kg_m3))
                .collect();
            let cycle = navigation_cycle(&records, name.cycle, &densities, ctx.vehicle.as_ref());
            let fix_after_dive = cycle.fix.map(|_| name.cycle.saturating_sub(1));
            let summary = NavigationSummary {
                records: records.len(),
                fix_after_dive,
                cycle: cycle.clone(),
            };
            match cycle.fix {
                Some(fix) => {
                    let report_body = SurfacingBody {
                        time: crate::report::rfc3339(fix.time_s),
                        lat_deg: fix.position.lat_deg,
                        lon_deg: fix.position.lon_deg,
                        fix_quality: None,
                        dive: name.cycle.saturating_sub(1),
                        battery_percent: None,
                        battery_percent_step: None,
                        energy_used_wh: None,
                        energy_sigma_wh: None,
                        voltage_v: cycle.voltage_v,
                        dead_reckoned: cycle.dead_reckoned_before_fix.map(|p| PositionBody {
                            lat_deg: p.lat_deg,
                            lon_deg: p.lon_deg,
                        }),
                        current: None,
                        heading_deg: None,
                        segment: None,
                    };
                    let checked = check(
                        report_body,
                        &ctx.resolved,
                        ctx.vehicle.as_ref(),
                        crate::service::now_s(),
                        false,
                    )?;
                    let taken = take_report(
                        &state,
                        &glider,
                        ctx,
                        Report {
                            fix: checked.fix,
                            body_json: to_json(&checked.body),
                            dive: cycle.dive.clone(),
                            surface_time_s: cycle.surface_time_s,
                            surface_ballast_cc: cycle.surface_ballast_cc,
                        },
                    )
                    .await?;
                    let view = SurfacingView::from_row(&taken.row)?;
                    (
                        to_json(&summary),
                        Some(view),
                        ForecastView::of(&taken.forecast),
                    )
                }
                None => {
                    let dive = cycle.dive.clone();
                    let (surface_time_s, surface_ballast_cc) =
                        (cycle.surface_time_s, cycle.surface_ballast_cc);
                    let stored = state
                        .update_model(&mission.id, "telemetry", move |model| {
                            if surface_time_s.is_some() || surface_ballast_cc.is_some() {
                                model
                                    .learned()
                                    .add_surfacing(surface_time_s, surface_ballast_cc);
                            }
                            if let Some(d) = &dive {
                                model.record_dive(d.clone());
                            }
                        })
                        .await?;
                    (to_json(&summary), None, ForecastView::of(&stored))
                }
            }
        }
        LogKind::Payload => {
            let ctd = parse_pld1_ctd(&text, &query.file)
                .map_err(|e| Problem::invalid("body", e.to_string()))?;
            let densities = payload_densities(&ctd);
            let summary = PayloadSummary {
                ctd_samples: ctd.len(),
                densities: densities.len(),
                min_density_kg_m3: densities.iter().map(|d| d.density_kg_m3).reduce(f64::min),
                max_density_kg_m3: densities.iter().map(|d| d.density_kg_m3).reduce(f64::max),
                max_depth_m: densities.iter().map(|d| d.depth_m).reduce(f64::max),
            };
            let stored = state
                .update_model(&mission.id, "telemetry", move |model| {
                    if densities.is_empty() {
                        return;
                    }
                    model.learned().add_densities(&densities);
                })
                .await?;
            (to_json(&summary), None, ForecastView::of(&stored))
        }
    };
    let row = TelemetryRow {
        id: new_id(),
        glider_id: glider.id.clone(),
        mission_id: Some(mission.id.clone()),
        name: query.file.clone(),
        sha256,
        kind: match name.kind {
            LogKind::Navigation => "navigation".into(),
            LogKind::Payload => "payload".into(),
        },
        cycle: name.cycle as i64,
        size_bytes: body.len() as i64,
        content: body.to_vec(),
        summary,
        surfacing_id: surfacing.as_ref().map(|s| s.id.clone()),
        forecast_id: Some(forecast.id.clone()),
        received_at: crate::service::now_rfc3339(),
    };
    if !state.store.insert_telemetry_file(&row).await? {
        // The same file was stored by a request racing this one: its answer stands.
        if let Some(first) = state
            .store
            .telemetry_file(&mission.id, &query.file, &row.sha256)
            .await?
        {
            return stored_answer(&state, &first).await;
        }
    }
    Ok(respond(
        StatusCode::CREATED,
        false,
        TelemetryAnswer {
            file: file_view(&row)?,
            surfacing,
            forecast,
        },
    ))
}

/// The densities of a cycle's payload files already stored for the mission.
async fn cycle_densities(
    state: &AppState,
    mission_id: &str,
    cycle: u32,
) -> ApiResult<Vec<DensitySample>> {
    let mut out = Vec::new();
    for f in state
        .store
        .telemetry_files(mission_id, "payload", cycle as i64)
        .await?
    {
        let Ok(text) = decode_log_within(&f.name, &f.content, MAX_TEXT_BYTES) else {
            continue;
        };
        if let Ok(ctd) = parse_pld1_ctd(&text, &f.name) {
            out.extend(payload_densities(&ctd));
        }
    }
    Ok(out)
}
