//! `POST /v1/gliders/{id}/surfacings`: a glider at the surface, answered with the heading to
//! steer and the forecast of the rest of its mission.
//!
//! This module checks what a glider posts, field by field, and answers; taking the report
//! (judging, assimilating, forecasting, storing) is the engine's
//! ([`crate::service::engine::reports`]), shared with the surfacings that telemetry files carry.

use super::forecasts::ForecastView;
use super::{check_position, parse_time};
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::engine::reports::{Report, report_key, stored, take_report};
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use crate::store::gliders::GliderRow;
use crate::store::surfacings::SurfacingRow;
use crate::store::{from_json, to_json};
use crate::supervision::judge::Verdict;
use crate::supervision::{EnergyReading, Fix};
use crate::vehicle::Vehicle;
use axum::Json;
use axum::extract::State;
use axum::http::{HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PositionBody {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CurrentBody {
    pub east_mps: f64,
    pub north_mps: f64,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FixQuality {
    pub hdop: Option<f64>,
    pub satellites: Option<u32>,
}

/// What the glider (its management system) reports at a surfacing.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SurfacingBody {
    /// GPS fix time, RFC 3339.
    pub time: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub fix_quality: Option<FixQuality>,
    /// Dives completed.
    pub dive: u32,
    /// Battery left, percent (give this, `energy_used_wh` or `voltage_v`).
    pub battery_percent: Option<f64>,
    /// The battery gauge's step, percent (0.5, 1, ...); without it, read from the value.
    pub battery_percent_step: Option<f64>,
    /// Energy used from the full pack, Wh (wins over `battery_percent` and `voltage_v`).
    pub energy_used_wh: Option<f64>,
    /// The energy counter's uncertainty, Wh (default 0.1 % of the pack).
    pub energy_sigma_wh: Option<f64>,
    /// Battery voltage in a quiet phase (steady glide or at the surface, not while pumping),
    /// read through the pack's voltage curve when nothing better is given.
    pub voltage_v: Option<f64>,
    /// Where the glider's dead reckoning put it.
    pub dead_reckoned: Option<PositionBody>,
    /// The glider's own estimate of the current over the last cycle.
    pub current: Option<CurrentBody>,
    /// Heading flown over the last cycle, degrees.
    pub heading_deg: Option<f64>,
    /// Segment being flown (0-based), if the glider knows.
    pub segment: Option<usize>,
}

/// How a report was used.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct SurfacingView {
    pub id: String,
    pub glider_id: String,
    pub mission_id: String,
    pub time: String,
    pub dive: u32,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// `used`, `late` (older than the newest report: stored, not used), `repeat` (the same
    /// or an earlier dive number than the newest report: stored, not used) or `rejected`
    /// (an implausible fix: stored, flagged, not used).
    pub status: String,
    pub flag: Option<String>,
    pub received_at: String,
}

impl SurfacingView {
    pub(crate) fn from_row(row: &SurfacingRow) -> ApiResult<Self> {
        let body: SurfacingBody = from_json("surfacing", &row.report)?;
        // The flag's first word says why a report was not used (see `Verdict::flag`).
        let status = Verdict::status_of_flag(row.flag.as_deref());
        Ok(Self {
            id: row.id.clone(),
            glider_id: row.glider_id.clone(),
            mission_id: row.mission_id.clone(),
            time: body.time,
            dive: body.dive,
            lat_deg: row.lat_deg,
            lon_deg: row.lon_deg,
            status: status.into(),
            flag: row.flag.clone(),
            received_at: row.received_at.clone(),
        })
    }
}

/// The answer to a surfacing.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct SurfacingAnswer {
    pub surfacing: SurfacingView,
    pub forecast: ForecastView,
}

/// A report checked field by field, as the model uses it.
pub(crate) struct Checked {
    pub fix: Fix,
    pub body: SurfacingBody,
}

/// The battery reading a report carries: the energy counter, else the percent, else the voltage
/// through the pack's curve.
fn battery_reading(
    body: &SurfacingBody,
    plan: &crate::mission::ResolvedPlan,
    vehicle: &dyn Vehicle,
) -> ApiResult<Option<EnergyReading>> {
    let capacity_j = plan.battery_energy_j;
    if let Some(p) = body.battery_percent {
        if !(p.is_finite() && (0.0..=100.0).contains(&p)) {
            return Err(Problem::invalid(
                "battery_percent",
                format!("{p} % is outside 0..100"),
            ));
        }
    }
    if let Some(step) = body.battery_percent_step {
        if !(step.is_finite() && step > 0.0 && step <= 10.0) {
            return Err(Problem::invalid(
                "battery_percent_step",
                format!("{step} is not a gauge step (0 to 10 %)"),
            ));
        }
    }
    if let Some(v) = body.voltage_v {
        if !(v.is_finite() && v > 0.0 && v < 1000.0) {
            return Err(Problem::invalid(
                "voltage_v",
                format!("{v} V is not a battery voltage"),
            ));
        }
    }
    if let Some(s) = body.energy_sigma_wh {
        if !(s.is_finite() && s > 0.0 && s * 3600.0 <= capacity_j) {
            return Err(Problem::invalid(
                "energy_sigma_wh",
                format!("{s} Wh must be positive and at most the pack's capacity"),
            ));
        }
    }
    match (body.energy_used_wh, body.battery_percent, body.voltage_v) {
        (Some(wh), _, _) => {
            if !(wh.is_finite() && wh >= 0.0 && wh * 3600.0 <= capacity_j) {
                return Err(Problem::invalid(
                    "energy_used_wh",
                    format!(
                        "{wh} Wh must be between 0 and the pack's {:.0} Wh",
                        capacity_j / 3600.0
                    ),
                ));
            }
            Ok(Some(EnergyReading::from_energy(
                wh,
                body.energy_sigma_wh,
                capacity_j,
            )))
        }
        (None, Some(p), _) => Ok(Some(EnergyReading::from_percent(
            p,
            body.battery_percent_step,
            capacity_j,
        ))),
        (None, None, Some(v)) => {
            let pack = vehicle.battery_pack(&plan.battery_pack);
            let charge = pack.and_then(|p| p.charge_from_voltage(v)).ok_or_else(|| {
                Problem::invalid(
                    "voltage_v",
                    format!(
                        "the battery pack `{}` has no voltage curve in the vehicle configuration: give `battery_percent` or `energy_used_wh`, or add a `voltage_curve` to the pack",
                        plan.battery_pack
                    ),
                )
            })?;
            Ok(Some(EnergyReading::from_charge(
                charge.percent,
                charge.sigma_percent,
                capacity_j,
            )))
        }
        (None, None, None) => Ok(None),
    }
}

/// Checks a report field by field against the mission's plan. `battery_required` refuses a
/// report with no battery figure at all (a JSON surfacing; a telemetry file may lack one).
pub(crate) fn check(
    body: SurfacingBody,
    plan: &crate::mission::ResolvedPlan,
    vehicle: &dyn Vehicle,
    now_s: f64,
    battery_required: bool,
) -> ApiResult<Checked> {
    let time_s = parse_time("time", &body.time)?;
    if time_s > now_s + 86_400.0 {
        return Err(Problem::invalid(
            "time",
            format!(
                "{} is more than a day in the future: check the glider's clock",
                body.time
            ),
        ));
    }
    if time_s < plan.start_time_s - 86_400.0 {
        return Err(Problem::invalid(
            "time",
            format!(
                "{} is before the mission's start ({})",
                body.time,
                crate::report::rfc3339(plan.start_time_s)
            ),
        ));
    }
    if body.dive > crate::mission::MAX_DIVES {
        return Err(Problem::invalid(
            "dive",
            format!("dive {} is beyond any mission", body.dive),
        ));
    }
    if let Some(s) = body.segment {
        if s >= plan.segments.len() {
            return Err(Problem::invalid(
                "segment",
                format!(
                    "segment {s} does not exist: the plan has {} (0-based)",
                    plan.segments.len()
                ),
            ));
        }
    }
    let position = check_position("lat_deg", body.lat_deg, "lon_deg", body.lon_deg)?;
    let battery = battery_reading(&body, plan, vehicle)?;
    if battery.is_none() && battery_required {
        return Err(Problem::invalid(
            "battery_percent",
            "give the battery left (`battery_percent`), the energy used (`energy_used_wh`) or the voltage (`voltage_v`)",
        ));
    }
    let dead_reckoned = body
        .dead_reckoned
        .map(|d| {
            check_position(
                "dead_reckoned.lat_deg",
                d.lat_deg,
                "dead_reckoned.lon_deg",
                d.lon_deg,
            )
        })
        .transpose()?;
    let glider_current = match body.current {
        Some(c) => {
            if !(c.east_mps.is_finite()
                && c.north_mps.is_finite()
                && c.east_mps.hypot(c.north_mps) < 10.0)
            {
                return Err(Problem::invalid(
                    "current",
                    "the current must be finite and under 10 m/s",
                ));
            }
            Some(crate::env::Current {
                east_mps: c.east_mps,
                north_mps: c.north_mps,
            })
        }
        None => None,
    };
    if let Some(h) = body.heading_deg {
        if !(h.is_finite() && (-360.0..=720.0).contains(&h)) {
            return Err(Problem::invalid(
                "heading_deg",
                format!("{h} is not a heading"),
            ));
        }
    }
    if let Some(q) = body.fix_quality {
        if let Some(h) = q.hdop {
            if !(h.is_finite() && h >= 0.0) {
                return Err(Problem::invalid(
                    "fix_quality.hdop",
                    format!("{h} is not a dilution of precision"),
                ));
            }
        }
    }
    Ok(Checked {
        fix: Fix {
            time_s,
            position,
            battery,
            dive: body.dive,
            segment: body.segment,
            dead_reckoned,
            glider_current,
            heading_deg: body.heading_deg,
        },
        body,
    })
}

pub(crate) fn answer(
    row: &SurfacingRow,
    forecast: ForecastView,
    duplicate: bool,
) -> ApiResult<Response> {
    let view = SurfacingView::from_row(row)?;
    let mut headers = HeaderMap::new();
    headers.insert(
        "glidepath-duplicate",
        HeaderValue::from_static(if duplicate { "true" } else { "false" }),
    );
    let code = if duplicate {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    Ok((
        code,
        headers,
        Json(SurfacingAnswer {
            surfacing: view,
            forecast,
        }),
    )
        .into_response())
}

#[utoipa::path(post, path = "/v1/gliders/{id}/surfacings", operation_id = "post_surfacing", tag = "surfacings",
    request_body = SurfacingBody, security(("bearer" = [])),
    params(("id" = String, Path, description = "Glider id or name")),
    responses((status = 201, description = "Stored; the heading and the forecast", body = SurfacingAnswer),
        (status = 200, description = "A retransmission: the answer the first copy got", body = SurfacingAnswer),
        (status = 400, description = "Not JSON", body = Problem),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "A token of another glider", body = Problem),
        (status = 404, description = "No such glider", body = Problem),
        (status = 409, description = "The glider flies no mission", body = Problem),
        (status = 413, description = "Body too large", body = Problem),
        (status = 422, description = "Invalid field (NaN or out-of-range coordinates, …)", body = Problem)))]
pub async fn post(
    State(state): State<AppState>,
    caller: Caller,
    PathId(glider): PathId,
    JsonBody(body): JsonBody<SurfacingBody>,
) -> ApiResult<Response> {
    let glider = ingest_glider(&state, &caller, &glider).await?;
    let Some(mission) = reporting_mission(&state, &glider).await? else {
        return retransmitted_after_the_end(&state, &glider, body).await;
    };
    tracing::Span::current().record("mission", mission.id.as_str());
    let ctx = state.mission_context(mission).await?;
    let checked = check(
        body,
        &ctx.resolved,
        ctx.vehicle.as_ref(),
        crate::service::now_s(),
        true,
    )?;
    let taken = take_report(
        &state,
        &glider,
        ctx,
        Report {
            fix: checked.fix,
            body_json: to_json(&checked.body),
            dive: None,
            surface_time_s: None,
            surface_ballast_cc: None,
        },
    )
    .await?;
    let mut view = ForecastView::of(&taken.forecast);
    let members = taken.ensemble_members;
    if members > 0 && taken.row.flag.is_none() {
        view.ensemble = Some(super::forecasts::EnsembleSection::pending(members));
    }
    answer(&taken.row, view, taken.duplicate)
}

/// The mission a glider's reports go to: the one it flies, else the one whose plan it just
/// completed (its last files and fixes still belong there).
pub(crate) async fn reporting_mission(
    state: &AppState,
    glider: &GliderRow,
) -> ApiResult<Option<crate::store::missions::MissionRow>> {
    if let Some(m) = state.store.current_mission_of(&glider.id).await? {
        return Ok(Some(m));
    }
    Ok(state.store.completed_mission_of(&glider.id).await?)
}

/// A report to a glider that flies no mission: the retransmission of a report its last mission
/// took (the one that completed the plan, say) gets that answer; anything else is refused.
async fn retransmitted_after_the_end(
    state: &AppState,
    glider: &GliderRow,
    body: SurfacingBody,
) -> ApiResult<Response> {
    let refused = |why: String| {
        Problem::conflict(format!(
            "glider {} flies no active mission{why}: start one before posting surfacings",
            glider.name
        ))
    };
    let Some(mission_id) = state.store.last_reported_mission(&glider.id).await? else {
        return Err(refused(String::new()));
    };
    let Some(mission) = state.store.mission(&mission_id).await? else {
        return Err(refused(String::new()));
    };
    let why = format!(" (its last mission {} is {})", mission.id, mission.status);
    let ctx = state.mission_context(mission).await?;
    let Ok(checked) = check(
        body,
        &ctx.resolved,
        ctx.vehicle.as_ref(),
        crate::service::now_s(),
        true,
    ) else {
        return Err(refused(why));
    };
    let fix = checked.fix;
    let key = report_key(fix.time_s, fix.position, fix.dive);
    match state.store.surfacing_by_key(&ctx.mission.id, &key).await? {
        Some(first) => {
            let taken = stored(state, first).await?;
            answer(&taken.row, ForecastView::of(&taken.forecast), true)
        }
        None => Err(refused(why)),
    }
}

/// The glider a report is posted for, if the caller may post for it. An ingest token learns
/// nothing about other gliders, not even whether they exist.
pub(crate) async fn ingest_glider(
    state: &AppState,
    caller: &Caller,
    glider: &str,
) -> ApiResult<GliderRow> {
    let Some(row) = state.store.glider(glider).await? else {
        if caller.role == crate::store::tokens::Role::Ingest {
            return Err(Problem::forbidden(
                "this ingest token belongs to another glider",
            ));
        }
        return Err(Problem::not_found(format!("no glider `{glider}`")));
    };
    caller.require_ingest_for(&row.id)?;
    tracing::Span::current().record("glider", row.id.as_str());
    Ok(row)
}

#[utoipa::path(get, path = "/v1/gliders/{id}/surfacings", operation_id = "list_surfacings", tag = "surfacings", security(("bearer" = [])),
    params(("id" = String, Path, description = "Glider id or name")),
    responses((status = 200, description = "The glider's surfacings in its current (or last) mission, in time order", body = [SurfacingView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such glider", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
    PathId(glider): PathId,
) -> ApiResult<Json<Vec<SurfacingView>>> {
    caller.require_pilot()?;
    let glider = state
        .store
        .glider(&glider)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no glider `{glider}`")))?;
    // One mission's reports: the one being flown, else the one the glider last reported to.
    let mission_id = match state.store.current_mission_of(&glider.id).await? {
        Some(m) => Some(m.id),
        None => state.store.last_reported_mission(&glider.id).await?,
    };
    let mut out = Vec::new();
    if let Some(mission_id) = mission_id {
        for s in state.store.surfacings(&mission_id).await? {
            // A mission reassigned to another glider keeps the first glider's reports apart.
            if s.glider_id == glider.id {
                out.push(SurfacingView::from_row(&s)?);
            }
        }
    }
    Ok(Json(out))
}
