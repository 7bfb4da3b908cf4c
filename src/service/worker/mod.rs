//! Background work shared by every server on the database: queued jobs (replanning after a
//! new dataset or an amendment, ad hoc simulations, dataset downloads, assembling plannings),
//! the periodic replan, and the blocks of planning jobs ([`plannings`]). Each job and block is
//! claimed by exactly one server (see [`crate::store::jobs`], [`crate::store::plannings`]).

mod plannings;

use super::AppState;
use super::api::datasets::{queue_replans, read_coverage};
use super::engine::resolve_plan;
use crate::mission::MissionPlan;
use crate::store::jobs::{JobKind, JobRow};
use std::time::Duration;
use tokio::sync::watch;

/// Runs until `stop` turns true; a job or block being run is finished first. Jobs and planning
/// blocks are taken by two loops side by side, so that a long block does not hold up a replan.
pub async fn run(state: AppState, stop: &mut watch::Receiver<bool>) {
    if !state.config.run_jobs {
        let _ = stop.wait_for(|s| *s).await;
        return;
    }
    let mut blocks_stop = stop.clone();
    tokio::join!(
        run_jobs(state.clone(), stop),
        plannings::run_blocks(state, &mut blocks_stop)
    );
}

async fn run_jobs(state: AppState, stop: &mut watch::Receiver<bool>) {
    let poll = Duration::from_secs_f64(state.config.job_poll_interval_s);
    let mut ticks: u64 = 0;
    loop {
        if *stop.borrow() {
            break;
        }
        if ticks % 30 == 0 {
            if let Ok(n) = state.store.requeue_stale_jobs(&stale_before(&state)).await {
                if n > 0 {
                    tracing::warn!(jobs = n, "requeued jobs whose server stopped running them");
                }
            }
        }
        ticks += 1;
        if state.config.replan_interval_s > 0.0 {
            match state
                .store
                .claim_schedule("replan-all", super::now_s(), state.config.replan_interval_s)
                .await
            {
                Ok(true) => periodic_replan(&state).await,
                Ok(false) => {}
                Err(e) => tracing::warn!(error = %e, "cannot read the schedule"),
            }
        }
        match state
            .store
            .claim_job(&state.server_id, &super::now_rfc3339())
            .await
        {
            Ok(Some(job)) => {
                run_job(&state, job).await;
                continue;
            }
            Ok(None) => {}
            Err(e) => tracing::warn!(error = %e, "cannot claim a job"),
        }
        tokio::select! {
            _ = tokio::time::sleep(poll) => {},
            _ = stop.changed() => {},
        }
    }
}

/// Work claimed before this time (RFC 3339) is taken as abandoned by a server that died: the
/// configured job timeout ago.
fn stale_before(state: &AppState) -> String {
    let cutoff = chrono::Utc::now()
        - chrono::Duration::milliseconds((state.config.job_timeout_s * 1000.0) as i64);
    cutoff.to_rfc3339_opts(chrono::SecondsFormat::Micros, true)
}

async fn periodic_replan(state: &AppState) {
    let now = super::now_rfc3339();
    let mut queued = 0;
    let Ok(missions) = state.store.flown_missions().await else {
        return;
    };
    for m in missions {
        let payload = serde_json::json!({"mission_id": m.id, "reason": "periodic"});
        if state
            .store
            .enqueue_job(JobKind::Replan, &payload.to_string(), &now)
            .await
            .is_ok()
        {
            queued += 1;
        }
    }
    tracing::info!(jobs = queued, "periodic replanning queued");
}

#[tracing::instrument(skip_all, fields(job = %job.id, kind = %job.kind))]
async fn run_job(state: &AppState, job: JobRow) {
    state.metrics.jobs_run.inc();
    let outcome = match job.kind() {
        Some(JobKind::Replan) => replan(state, &job).await,
        Some(JobKind::Simulation) => simulate(state, &job).await,
        Some(JobKind::Fetch) => fetch(state, &job).await,
        Some(JobKind::Planning) => plannings::assemble(state, &job).await,
        None => Err(format!("unknown job kind `{}`", job.kind)),
    };
    let now = super::now_rfc3339();
    let result = match &outcome {
        Ok(r) => Ok(r.as_str()),
        Err(e) => {
            tracing::warn!(error = %e, "job failed");
            Err(e.as_str())
        }
    };
    if let Err(e) = state
        .store
        .finish_job(&job.id, &state.server_id, result, &now)
        .await
    {
        tracing::error!(error = %e, "cannot record the end of a job");
    }
}

fn payload_field(job: &JobRow, name: &str) -> Result<String, String> {
    let v: serde_json::Value =
        serde_json::from_str(&job.payload).map_err(|e| format!("job payload: {e}"))?;
    v.get(name)
        .and_then(|x| x.as_str())
        .map(str::to_string)
        .ok_or_else(|| format!("job payload has no `{name}`"))
}

async fn replan(state: &AppState, job: &JobRow) -> Result<String, String> {
    let mission_id = payload_field(job, "mission_id")?;
    let f = state
        .replan(&mission_id, "replan", Some(job.id.clone()))
        .await
        .map_err(|e| e.to_string())?;
    Ok(match f {
        Some(f) => serde_json::json!({"forecast_id": f.id, "mission_id": mission_id}),
        None => serde_json::json!({"mission_id": mission_id, "skipped": "mission not being flown"}),
    }
    .to_string())
}

async fn simulate(state: &AppState, job: &JobRow) -> Result<String, String> {
    let v: serde_json::Value =
        serde_json::from_str(&job.payload).map_err(|e| format!("job payload: {e}"))?;
    let plan: MissionPlan = serde_json::from_value(v["plan"].clone()).map_err(|e| e.to_string())?;
    let glider = match v["glider_id"].as_str() {
        Some(id) => state.store.glider(id).await.map_err(|e| e.to_string())?,
        None => None,
    };
    let vehicle = state
        .engine
        .vehicle_for(glider.as_ref())
        .map_err(|e| e.to_string())?;
    let (_, resolved) =
        resolve_plan(&plan, glider.as_ref(), vehicle.as_ref()).map_err(|e| e.to_string())?;
    let (result, currents, bathymetry) = state
        .simulate_plan(resolved, vehicle)
        .await
        .map_err(|e| e.to_string())?;
    Ok(serde_json::json!({
        "metrics": result.metrics,
        "surfacings": result.surfacings.len(),
        "currents_dataset": currents,
        "bathymetry_dataset": bathymetry,
    })
    .to_string())
}

async fn fetch(state: &AppState, job: &JobRow) -> Result<String, String> {
    let id = payload_field(job, "dataset_id")?;
    let mut row = state
        .store
        .dataset(&id)
        .await
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("no dataset {id}"))?;
    let expected_sha256 = serde_json::from_str::<serde_json::Value>(&job.payload)
        .ok()
        .and_then(|v| v["sha256"].as_str().map(str::to_string));
    let target = state.config.data_dir.join(format!("{id}.nc"));
    let policy = state.config.download_policy();
    let url = row.source.clone();
    let mut r = row.clone();
    // The same downloader as `glidepath data fetch`: policy, stall timeout, resume, checksum.
    let downloaded = tokio::task::spawn_blocking(move || -> Result<_, String> {
        // No netrc or environment logins here: the server fetches for every user, so only a
        // login written in the dataset's own URL is sent.
        let d = crate::env::fetch::download(
            &url,
            &target,
            &policy,
            None,
            expected_sha256.as_deref(),
            &mut |_, _| {},
        )
        .map_err(|e| e.to_string())?;
        read_coverage(&mut r, &d.path)?;
        Ok(r)
    })
    .await
    .map_err(|e| e.to_string())?;
    match downloaded {
        Ok(ready) => {
            row = ready;
            state
                .store
                .dataset_ready(&row)
                .await
                .map_err(|e| e.to_string())?;
            let jobs = queue_replans(state, &row, "new dataset")
                .await
                .map_err(|p| p.detail)?;
            Ok(serde_json::json!({"dataset_id": id, "replan_jobs": jobs}).to_string())
        }
        Err(e) => {
            let _ = state.store.dataset_failed(&id, &e).await;
            Err(e)
        }
    }
}
