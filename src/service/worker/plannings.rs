//! The blocks of planning jobs: each server takes one queued block at a time, flies the legs
//! leaving its rows and stores them; whoever stores the last block queues the `planning` job
//! that assembles the matrix (and plans the tour or route on it). Blocks whose server died are
//! put back in the queue after `job_timeout_s`, as jobs are; a planning whose last block was
//! stored without its job queued (the server stopped in between) gets one on the next sweep.

use super::payload_field;
use crate::service::AppState;
use crate::store::jobs::JobRow;
use crate::store::plannings::BlockRow;
use std::time::Duration;
use tokio::sync::watch;

/// Takes and flies blocks until `stop` turns true; a block being flown is finished first.
pub(super) async fn run_blocks(state: AppState, stop: &mut watch::Receiver<bool>) {
    let poll = Duration::from_secs_f64(state.config.job_poll_interval_s);
    let mut ticks: u64 = 0;
    loop {
        if *stop.borrow() {
            break;
        }
        if ticks % 30 == 0 {
            sweep(&state).await;
        }
        ticks += 1;
        match state
            .store
            .claim_block(&state.server_id, &crate::service::now_rfc3339())
            .await
        {
            Ok(Some(block)) => {
                fly(&state, block).await;
                continue;
            }
            Ok(None) => {}
            Err(e) => tracing::warn!(error = %e, "cannot claim a planning block"),
        }
        tokio::select! {
            _ = tokio::time::sleep(poll) => {},
            _ = stop.changed() => {},
        }
    }
}

/// Puts stale blocks back in the queue and queues the assembly of plannings left without one.
async fn sweep(state: &AppState) {
    match state
        .store
        .requeue_stale_blocks(&super::stale_before(state))
        .await
    {
        Ok(n) if n > 0 => {
            tracing::warn!(
                blocks = n,
                "requeued planning blocks whose server stopped flying them"
            );
        }
        Ok(_) => {}
        Err(e) => tracing::warn!(error = %e, "cannot requeue stale planning blocks"),
    }
    if let Ok(ids) = state.store.unassembled_plannings().await {
        for id in ids {
            queue_assembly(state, &id).await;
        }
    }
}

async fn queue_assembly(state: &AppState, planning_id: &str) {
    match state
        .store
        .enqueue_assembly_if_complete(planning_id, &crate::service::now_rfc3339())
        .await
    {
        Ok(Some(job)) => {
            tracing::info!(planning = %planning_id, %job, "every block flown: assembly queued")
        }
        Ok(None) => {}
        Err(e) => tracing::warn!(planning = %planning_id, error = %e, "cannot queue the assembly"),
    }
}

/// Why a block was not flown: the database did not answer (the block is left to be requeued)
/// or the planning cannot be flown at all (it fails, with the reason).
enum NotFlown {
    Later(String),
    Never(String),
}

impl From<crate::store::StoreError> for NotFlown {
    fn from(e: crate::store::StoreError) -> Self {
        NotFlown::Later(e.to_string())
    }
}

impl From<crate::service::engine::EngineError> for NotFlown {
    fn from(e: crate::service::engine::EngineError) -> Self {
        use crate::service::engine::EngineError as E;
        match e {
            E::Store(e) => e.into(),
            e @ E::ShuttingDown => NotFlown::Later(e.to_string()),
            e => NotFlown::Never(e.to_string()),
        }
    }
}

/// Flies one claimed block and stores its legs; a planning that cannot be rebuilt (a dataset
/// removed meanwhile) fails, with the reason.
#[tracing::instrument(skip_all, fields(planning = %block.planning_id, block = block.block))]
async fn fly(state: &AppState, block: BlockRow) {
    let legs = async {
        let p = state
            .store
            .planning(&block.planning_id)
            .await?
            .ok_or_else(|| NotFlown::Later("the planning vanished".into()))?;
        let setup = state.planning_setup(&p.id, &p.request).await?;
        let rows = block.row_start.max(0) as usize..block.row_end.max(0) as usize;
        let legs = state.fly_block(setup, rows).await?;
        Ok::<_, NotFlown>(crate::store::to_json(&legs))
    }
    .await;
    let now = crate::service::now_rfc3339();
    match legs {
        Ok(json) => {
            match state
                .store
                .finish_block(
                    &block.planning_id,
                    block.block,
                    &state.server_id,
                    &json,
                    &now,
                )
                .await
            {
                Ok(true) => queue_assembly(state, &block.planning_id).await,
                Ok(false) => {
                    tracing::warn!("the block was taken back meanwhile: its legs are dropped")
                }
                Err(e) => tracing::error!(error = %e, "cannot store the block's legs"),
            }
        }
        Err(NotFlown::Later(e)) => {
            tracing::warn!(error = %e, "block not flown: it goes back to the queue after job_timeout_s");
        }
        Err(NotFlown::Never(e)) => {
            tracing::warn!(error = %e, "planning failed");
            if let Err(e) = state
                .store
                .finish_planning(&block.planning_id, Err(&e), &now)
                .await
            {
                tracing::error!(error = %e, "cannot record the planning's failure");
            }
        }
    }
}

/// The `planning` job: assembles the blocks' legs into the matrix, plans the path and stores
/// the result. Idempotent: a planning no longer queued or running is left as it is.
pub(super) async fn assemble(state: &AppState, job: &JobRow) -> Result<String, String> {
    let id = payload_field(job, "planning_id")?;
    let p = state
        .store
        .planning(&id)
        .await
        .map_err(|e| e.to_string())?
        .ok_or_else(|| format!("no planning {id}"))?;
    if !matches!(p.state.as_str(), "queued" | "running") {
        return Ok(
            serde_json::json!({"planning_id": id, "skipped": format!("planning is {}", p.state)})
                .to_string(),
        );
    }
    let outcome = async {
        let setup = state
            .planning_setup(&p.id, &p.request)
            .await
            .map_err(|e| e.to_string())?;
        let mut flown = Vec::with_capacity(setup.legs_total());
        for (k, legs) in state
            .store
            .block_legs(&id)
            .await
            .map_err(|e| e.to_string())?
            .into_iter()
            .enumerate()
        {
            let legs = legs.ok_or_else(|| format!("block {k} has no legs stored"))?;
            let mut block: Vec<crate::planning::matrix::FlownLeg> =
                crate::store::from_json("planning block legs", &legs).map_err(|e| e.to_string())?;
            flown.append(&mut block);
        }
        state
            .assemble(setup, flown)
            .await
            .map_err(|e| e.to_string())
    }
    .await;
    let now = crate::service::now_rfc3339();
    let (stored, answer) = match &outcome {
        Ok(a) => match &a.result {
            Ok(result) => (
                state
                    .store
                    .finish_planning(&id, Ok((result, &a.matrix)), &now)
                    .await,
                Ok(serde_json::json!({"planning_id": id, "state": "done"}).to_string()),
            ),
            Err(e) => (
                state.store.finish_planning(&id, Err(e), &now).await,
                Err(e.clone()),
            ),
        },
        Err(e) => (
            state.store.finish_planning(&id, Err(e), &now).await,
            Err(e.clone()),
        ),
    };
    stored.map_err(|e| e.to_string())?;
    answer
}
