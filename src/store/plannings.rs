//! Planning jobs: a cost matrix (and the tour or route planned on it) flown in blocks by every
//! server sharing the database.
//!
//! A planning is stored with its checked request and one block per range of rows (the legs
//! leaving a run of nodes, by dense index), created together in one transaction. Servers take
//! blocks one at a time with [`Store::claim_block`]: on PostgreSQL the block is picked with
//! `FOR UPDATE SKIP LOCKED` (servers skip the rows another is claiming instead of waiting for
//! them), on SQLite by the single writer; only blocks of a planning still queued or running are
//! taken. The server that claimed a block stores its flown legs ([`Store::finish_block`], only
//! while the block is still its own), then asks [`Store::enqueue_assembly_if_complete`]: the one
//! caller that finds every block done sets the planning's assembly job and queues it
//! ([`JobKind::Planning`]) in one transaction, so the matrix is assembled once. A block whose
//! server died is put back in the queue by [`Store::requeue_stale_blocks`] (its next claim counts
//! one more attempt), as jobs are.

use super::jobs::JobKind;
use super::{Backend, Store, StoreError, new_id, with_pool};

/// A planning, without its (large) assembled matrix.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct PlanningRow {
    pub id: String,
    /// `matrix`, `tour` or `route`.
    pub kind: String,
    /// The checked request (JSON).
    pub request: String,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub state: String,
    pub nodes: i64,
    pub legs_total: i64,
    pub blocks_total: i64,
    /// The summary and path (JSON), once done.
    pub result: Option<String>,
    pub error: Option<String>,
    pub assembly_job: Option<String>,
    pub created_by: String,
    pub created_at: String,
    pub finished_at: Option<String>,
}

/// One block of rows of a planning.
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct BlockRow {
    pub planning_id: String,
    pub block: i64,
    /// Dense node indices `[row_start, row_end)`.
    pub row_start: i64,
    pub row_end: i64,
    /// `queued`, `running` or `done`.
    pub state: String,
    pub claimed_by: Option<String>,
    pub claimed_at: Option<String>,
    pub attempts: i64,
    pub created_at: String,
    pub finished_at: Option<String>,
}

const COLUMNS: &str = "id, kind, request, state, nodes, legs_total, blocks_total, result, error, assembly_job, created_by, created_at, finished_at";
const BLOCK_COLUMNS: &str = "planning_id, block, row_start, row_end, state, claimed_by, claimed_at, attempts, created_at, finished_at";

impl Store {
    /// Stores a planning (state `queued`) and its blocks, `rows[k]` the rows of block `k`.
    pub async fn create_planning(
        &self,
        p: &PlanningRow,
        rows: &[(usize, usize)],
    ) -> Result<(), StoreError> {
        with_pool!(self, pool => {
            let mut tx = pool.begin().await?;
            sqlx::query(&format!(
                "INSERT INTO plannings ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13)"
            ))
            .bind(&p.id).bind(&p.kind).bind(&p.request).bind(&p.state).bind(p.nodes)
            .bind(p.legs_total).bind(p.blocks_total).bind(&p.result).bind(&p.error)
            .bind(&p.assembly_job).bind(&p.created_by).bind(&p.created_at).bind(&p.finished_at)
            .execute(&mut *tx).await?;
            for (k, &(start, end)) in rows.iter().enumerate() {
                sqlx::query(
                    "INSERT INTO planning_blocks (planning_id, block, row_start, row_end, state, attempts, created_at) \
                     VALUES ($1, $2, $3, $4, 'queued', 0, $5)",
                )
                .bind(&p.id).bind(k as i64).bind(start as i64).bind(end as i64).bind(&p.created_at)
                .execute(&mut *tx).await?;
            }
            tx.commit().await
        })?;
        Ok(())
    }

    pub async fn planning(&self, id: &str) -> Result<Option<PlanningRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, PlanningRow>(&format!("SELECT {COLUMNS} FROM plannings WHERE id = $1"))
            .bind(id).fetch_optional(p).await)?;
        Ok(row)
    }

    /// Every planning, oldest first.
    pub async fn plannings(&self) -> Result<Vec<PlanningRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, PlanningRow>(&format!("SELECT {COLUMNS} FROM plannings ORDER BY created_at, id"))
            .fetch_all(p).await)?;
        Ok(rows)
    }

    /// The assembled matrix (JSON) of a planning, once done.
    pub async fn planning_matrix(&self, id: &str) -> Result<Option<String>, StoreError> {
        let m: Option<Option<String>> = with_pool!(self, p => sqlx::query_scalar("SELECT matrix FROM plannings WHERE id = $1")
            .bind(id).fetch_optional(p).await)?;
        Ok(m.flatten())
    }

    /// The blocks of a planning, in order.
    pub async fn planning_blocks(&self, id: &str) -> Result<Vec<BlockRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, BlockRow>(&format!(
            "SELECT {BLOCK_COLUMNS} FROM planning_blocks WHERE planning_id = $1 ORDER BY block"
        )).bind(id).fetch_all(p).await)?;
        Ok(rows)
    }

    /// Blocks of a planning that are done.
    pub async fn blocks_done(&self, id: &str) -> Result<i64, StoreError> {
        let n = with_pool!(self, p => sqlx::query_scalar::<_, i64>(
            "SELECT COUNT(*) FROM planning_blocks WHERE planning_id = $1 AND state = 'done'"
        ).bind(id).fetch_one(p).await)?;
        Ok(n)
    }

    /// Takes the oldest queued block of a planning still queued or running for `worker`, and
    /// marks its planning running.
    pub async fn claim_block(
        &self,
        worker: &str,
        now: &str,
    ) -> Result<Option<BlockRow>, StoreError> {
        let lock = match self.backend() {
            Backend::Postgres => "FOR UPDATE SKIP LOCKED",
            Backend::Sqlite => "",
        };
        let sql = format!(
            "UPDATE planning_blocks SET state = 'running', claimed_by = $1, claimed_at = $2, attempts = attempts + 1 \
             WHERE (planning_id, block) = (\
               SELECT b.planning_id, b.block FROM planning_blocks b \
               WHERE b.state = 'queued' AND EXISTS (\
                 SELECT 1 FROM plannings p WHERE p.id = b.planning_id AND p.state IN ('queued', 'running')) \
               ORDER BY b.created_at, b.planning_id, b.block LIMIT 1 {lock}) \
             RETURNING {BLOCK_COLUMNS}"
        );
        let row = with_pool!(self, p => sqlx::query_as::<_, BlockRow>(&sql)
            .bind(worker).bind(now).fetch_optional(p).await)?;
        if let Some(b) = &row {
            with_pool!(self, p => sqlx::query("UPDATE plannings SET state = 'running' WHERE id = $1 AND state = 'queued'")
                .bind(&b.planning_id).execute(p).await.map(|_| ()))?;
        }
        Ok(row)
    }

    /// Stores a block's flown legs (JSON) if `worker` still holds it; `false` when it does not
    /// (the block was put back in the queue and taken by another server meanwhile).
    pub async fn finish_block(
        &self,
        planning_id: &str,
        block: i64,
        worker: &str,
        legs_json: &str,
        now: &str,
    ) -> Result<bool, StoreError> {
        let n = with_pool!(self, p => sqlx::query(
            "UPDATE planning_blocks SET state = 'done', legs = $4, finished_at = $5 \
             WHERE planning_id = $1 AND block = $2 AND claimed_by = $3 AND state = 'running'"
        ).bind(planning_id).bind(block).bind(worker).bind(legs_json).bind(now)
            .execute(p).await.map(|r| r.rows_affected()))?;
        Ok(n == 1)
    }

    /// When every block of the planning is done and nobody has yet, queues the job that
    /// assembles it and returns its id; `None` otherwise. Called after a block's legs are
    /// committed, so that whoever stores the last block sees them all.
    pub async fn enqueue_assembly_if_complete(
        &self,
        planning_id: &str,
        now: &str,
    ) -> Result<Option<String>, StoreError> {
        let job = new_id();
        let payload = serde_json::json!({ "planning_id": planning_id }).to_string();
        let queued = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let n = sqlx::query(
                "UPDATE plannings SET assembly_job = $2 \
                 WHERE id = $1 AND assembly_job IS NULL AND state IN ('queued', 'running') \
                 AND NOT EXISTS (SELECT 1 FROM planning_blocks WHERE planning_id = $1 AND state <> 'done')"
            ).bind(planning_id).bind(&job).execute(&mut *tx).await?.rows_affected();
            if n == 1 {
                sqlx::query("INSERT INTO jobs (id, kind, state, payload, created_at) VALUES ($1, $2, 'queued', $3, $4)")
                    .bind(&job).bind(JobKind::Planning.as_str()).bind(&payload).bind(now)
                    .execute(&mut *tx).await?;
            }
            tx.commit().await.map(|_| n == 1)
        })?;
        Ok(queued.then_some(job))
    }

    /// Plannings queued or running whose blocks are all done but that have no assembly job (the
    /// server that stored the last block stopped before queueing it).
    pub async fn unassembled_plannings(&self) -> Result<Vec<String>, StoreError> {
        let ids = with_pool!(self, p => sqlx::query_scalar::<_, String>(
            "SELECT id FROM plannings p WHERE state IN ('queued', 'running') AND assembly_job IS NULL \
             AND NOT EXISTS (SELECT 1 FROM planning_blocks b WHERE b.planning_id = p.id AND b.state <> 'done')"
        ).fetch_all(p).await)?;
        Ok(ids)
    }

    /// Every block's legs (JSON), in block order, for assembly.
    pub async fn block_legs(&self, planning_id: &str) -> Result<Vec<Option<String>>, StoreError> {
        let legs = with_pool!(self, p => sqlx::query_scalar::<_, Option<String>>(
            "SELECT legs FROM planning_blocks WHERE planning_id = $1 ORDER BY block"
        ).bind(planning_id).fetch_all(p).await)?;
        Ok(legs)
    }

    /// Ends a planning: done with its result and matrix (the blocks' legs, now in the matrix,
    /// are dropped), or failed with the reason. Only a planning still queued or running changes
    /// (a cancelled one stays cancelled); `false` when it did not.
    pub async fn finish_planning(
        &self,
        id: &str,
        outcome: Result<(&str, &str), &str>,
        now: &str,
    ) -> Result<bool, StoreError> {
        let (result, matrix, error) = match outcome {
            Ok((r, m)) => (Some(r), Some(m), None),
            Err(e) => (None, None, Some(e)),
        };
        let state = if error.is_none() { "done" } else { "failed" };
        let n = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let n = sqlx::query(
                "UPDATE plannings SET state = $2, result = $3, matrix = $4, error = $5, finished_at = $6 \
                 WHERE id = $1 AND state IN ('queued', 'running')"
            ).bind(id).bind(state).bind(result).bind(matrix).bind(error).bind(now)
                .execute(&mut *tx).await?.rows_affected();
            if n == 1 && error.is_none() {
                sqlx::query("UPDATE planning_blocks SET legs = NULL WHERE planning_id = $1")
                    .bind(id).execute(&mut *tx).await?;
            }
            tx.commit().await.map(|_| n)
        })?;
        Ok(n == 1)
    }

    /// Cancels a queued or running planning: its queued blocks are never flown, a block being
    /// flown is not assembled. `None` for an unknown id.
    pub async fn cancel_planning(
        &self,
        id: &str,
        now: &str,
    ) -> Result<Option<PlanningRow>, StoreError> {
        with_pool!(self, p => sqlx::query(
            "UPDATE plannings SET state = 'cancelled', finished_at = $2 WHERE id = $1 AND state IN ('queued', 'running')"
        ).bind(id).bind(now).execute(p).await.map(|_| ()))?;
        self.planning(id).await
    }

    /// Puts back in the queue blocks whose server died while flying them (claimed before
    /// `claimed_before`, an RFC 3339 time).
    pub async fn requeue_stale_blocks(&self, claimed_before: &str) -> Result<u64, StoreError> {
        let n = with_pool!(self, p => sqlx::query(
            "UPDATE planning_blocks SET state = 'queued', claimed_by = NULL \
             WHERE state = 'running' AND claimed_at < $1"
        ).bind(claimed_before).execute(p).await.map(|r| r.rows_affected()))?;
        Ok(n)
    }
}
