//! Taking a glider's report: judged against what the mission has seen, assimilated into the
//! internal model if it is usable, forecast from, and stored with its answer in one step.
//!
//! A report is identified by what the glider measured (time, fix, dive) within its mission, so a
//! retransmission finds the first copy and gets the same answer. Whether a report may move the
//! model is the internal model's call ([`crate::supervision::judge`]): a late, repeated,
//! implausible or mistimed report is stored, flagged and answered with the forecast in force.
//! Surfacings posted by gliders and the ones telemetry files carry take this same path.

use super::MissionContext;
use super::error::{EngineError, EngineResult};
use crate::geo::GeoPoint;
use crate::service::AppState;
use crate::store::forecast_record::ForecastRecord;
use crate::store::gliders::GliderRow;
use crate::store::new_id;
use crate::store::surfacings::{Recorded, SurfacingRow};
use crate::supervision::judge::{MissionWindow, UsedFix, judge_fix};
use crate::supervision::{Fix, ModelState};
use crate::vehicle::telemetry::MeasuredDive;
use sha2::{Digest, Sha256};

/// Identifies a report across retransmissions.
pub fn report_key(time_s: f64, p: GeoPoint, dive: u32) -> String {
    let text = format!(
        "{}|{:.7}|{:.7}|{dive}",
        (time_s * 1000.0).round() as i64,
        p.lat_deg,
        p.lon_deg
    );
    Sha256::digest(text.as_bytes())
        .iter()
        .take(16)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The fixes the model has used: the stored reports not set aside, and the model's last fix
/// (the launch, before any report).
fn used_fixes(history: &[SurfacingRow], model: &ModelState) -> Vec<UsedFix> {
    let reports: Vec<UsedFix> = history
        .iter()
        .filter(|s| s.flag.is_none())
        .map(|s| UsedFix {
            time_s: s.time_s,
            position: GeoPoint::new(s.lat_deg, s.lon_deg),
            dive: s.dive.clamp(0, u32::MAX as i64) as u32,
            reported: true,
        })
        .collect();
    model
        .last_fix
        .iter()
        .map(|f| UsedFix {
            time_s: f.time_s,
            position: f.position,
            dive: f.dive,
            // The model's fix is a report's unless no report was used yet (the launch).
            reported: !reports.is_empty(),
        })
        .chain(reports.iter().copied())
        .collect()
}

/// A report ready for the model: the checked fix, what is stored of it, and what a telemetry
/// file adds (the dive flown after the fix, the time the glider spent at the surface).
pub struct Report {
    pub fix: Fix,
    /// What is stored of the report (its body as received), JSON.
    pub body_json: String,
    pub dive: Option<MeasuredDive>,
    pub surface_time_s: Option<f64>,
    pub surface_ballast_cc: Option<f64>,
}

/// What became of a report.
pub struct Taken {
    pub row: SurfacingRow,
    /// The answer: the forecast this report led to, or the one in force.
    pub forecast: ForecastRecord,
    /// The same report was stored before: this is the answer it got then.
    pub duplicate: bool,
    /// Members of the ensemble computed for this answer's forecast in the background (0:
    /// none).
    pub ensemble_members: usize,
}

/// The stored answer of a stored report.
pub async fn stored(state: &AppState, row: SurfacingRow) -> EngineResult<Taken> {
    let forecast_id = row
        .forecast_id
        .as_deref()
        .ok_or_else(|| EngineError::Internal("a stored surfacing without its answer".into()))?;
    let f = state
        .store
        .forecast(forecast_id)
        .await?
        .ok_or_else(|| EngineError::Internal("a surfacing's forecast is missing".into()))?;
    Ok(Taken {
        row,
        forecast: ForecastRecord::from_json(&f.body)?,
        duplicate: true,
        ensemble_members: 0,
    })
}

/// Judges a report for the glider's mission, moves the model with it if it is usable, and
/// stores it with its answer (the new forecast, or the one in force).
pub async fn take_report(
    state: &AppState,
    glider: &GliderRow,
    mut ctx: MissionContext,
    report: Report,
) -> EngineResult<Taken> {
    let fix = report.fix;
    let key = report_key(fix.time_s, fix.position, fix.dive);
    if let Some(first) = state.store.surfacing_by_key(&ctx.mission.id, &key).await? {
        return stored(state, first).await;
    }
    // One surfacing of a mission at a time on this server; the revision check in the store
    // covers other servers.
    let lock = state.engine.mission_lock(&ctx.mission.id);
    let _guard = lock.lock().await;
    for _ in 0..8 {
        if let Some(first) = state.store.surfacing_by_key(&ctx.mission.id, &key).await? {
            return stored(state, first).await;
        }
        let mission = state
            .store
            .mission(&ctx.mission.id)
            .await?
            .ok_or_else(|| EngineError::NoMission(ctx.mission.id.clone()))?;
        let flown = mission.status().is_flown();
        if !flown && !state.store.takes_reports_after_completion(&mission).await? {
            return Err(EngineError::Conflict(format!(
                "mission {} is {}: it takes no more surfacings",
                mission.id, mission.status
            )));
        }
        let revision = mission.revision;
        // The plan is parsed and resolved again only when an amendment or an assignment
        // changed it since.
        if mission.plan_version != ctx.mission.plan_version
            || mission.glider_id != ctx.mission.glider_id
        {
            ctx = state.mission_context(mission).await?;
        } else {
            ctx.mission = mission;
        }
        let history = state.store.surfacings(&ctx.mission.id).await?;
        let latest = state.latest_forecast(&ctx.mission.id).await?;
        let model = latest
            .as_ref()
            .map(|f| f.model().clone())
            .unwrap_or_else(|| ModelState::new(state.config.model_priors()));
        let plan = &ctx.resolved;
        let window = MissionWindow {
            start_s: plan.start_time_s,
            end_s: plan.start_time_s + plan.limits.max_duration_days * 86_400.0,
            expected_cycle_s: model.next_cycle.map(|c| c.duration_s),
        };
        let verdict = judge_fix(
            fix.time_s,
            fix.position,
            fix.dive,
            &used_fixes(&history, &model),
            &window,
            &model.priors.limits,
        );
        let flag = verdict.flag();
        let surfacing_id = new_id();
        let (forecast_row, forecast) = match (&flag, &latest) {
            (None, _) => {
                let mut model = model.clone();
                let observation = model.assimilate(plan, &fix);
                if report.surface_time_s.is_some() || report.surface_ballast_cc.is_some() {
                    model
                        .learned()
                        .add_surfacing(report.surface_time_s, report.surface_ballast_cc);
                }
                if let Some(d) = &report.dive {
                    model.record_dive(d.clone());
                }
                let (record, row) = state
                    .compute_forecast(
                        &ctx,
                        model,
                        Some(observation),
                        "surfacing",
                        Some(surfacing_id.clone()),
                        None,
                    )
                    .await?;
                (Some(row), record)
            }
            (Some(_), Some(latest)) => (None, latest.clone()),
            (Some(why), None) => {
                return Err(EngineError::Conflict(format!(
                    "the mission has no forecast to answer with yet, and this report is not used: {why}"
                )));
            }
        };
        let row = SurfacingRow {
            id: surfacing_id,
            glider_id: glider.id.clone(),
            mission_id: ctx.mission.id.clone(),
            report_key: key.clone(),
            time_s: fix.time_s,
            dive: fix.dive as i64,
            lat_deg: fix.position.lat_deg,
            lon_deg: fix.position.lon_deg,
            report: report.body_json.clone(),
            flag,
            forecast_id: Some(
                forecast_row
                    .as_ref()
                    .map_or(forecast.id.clone(), |f| f.id.clone()),
            ),
            received_at: crate::service::now_rfc3339(),
        };
        // A used fix from which no segment is left to fly (it validated the last waypoint)
        // completes the plan.
        let completes_plan = (flown && row.flag.is_none() && forecast.forecast.steering.is_none())
            .then(|| {
                format!(
                    "dive {}'s fix at {} completed the plan",
                    fix.dive,
                    crate::time::rfc3339(fix.time_s)
                )
            });
        match state
            .store
            .record_surfacing(
                revision,
                &row,
                forecast_row.as_ref(),
                completes_plan.as_deref(),
            )
            .await?
        {
            Recorded::Stored => {
                let mut ensemble_members = 0;
                if forecast_row.is_some() {
                    ensemble_members = state
                        .mission_ensemble(&ctx.mission.id)
                        .await?
                        .members(state.config.ensemble_members);
                    state.spawn_ensemble(
                        ctx.resolved.clone(),
                        ctx.vehicle.clone(),
                        forecast.clone(),
                        ensemble_members,
                    );
                }
                return Ok(Taken {
                    row,
                    forecast,
                    duplicate: false,
                    ensemble_members,
                });
            }
            Recorded::Duplicate(first) => return stored(state, *first).await,
            Recorded::Stale => continue,
        }
    }
    Err(EngineError::Conflict(
        "the mission kept changing while this surfacing was processed; send it again".into(),
    ))
}
