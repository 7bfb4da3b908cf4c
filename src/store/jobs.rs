//! Background jobs and periodic schedules, shared by every server on the database.
//!
//! A job is claimed by one server only: on PostgreSQL with `FOR UPDATE SKIP LOCKED` (servers
//! skip the rows another is claiming instead of waiting for them), on SQLite by the single
//! writer. A schedule fires once per period however many servers watch it.

use super::{Backend, Store, StoreError, new_id, with_pool};
use serde::{Deserialize, Serialize};

/// What a background job does, as `?kind=` filters on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum JobKind {
    Replan,
    Simulation,
    Fetch,
    /// Assembling a planning's flown blocks (see [`super::plannings`]).
    Planning,
}

impl JobKind {
    pub const ALL: [JobKind; 4] = [
        JobKind::Replan,
        JobKind::Simulation,
        JobKind::Fetch,
        JobKind::Planning,
    ];

    /// The word stored and shown (`replan`, `simulation`, `fetch`, `planning`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Replan => "replan",
            Self::Simulation => "simulation",
            Self::Fetch => "fetch",
            Self::Planning => "planning",
        }
    }

    /// The kind a stored word names, if any.
    pub fn parse(word: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == word)
    }
}

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct JobRow {
    pub id: String,
    /// A [`JobKind`]'s word (see [`JobRow::kind`]).
    pub kind: String,
    /// `queued`, `running`, `done`, `failed` or `cancelled`.
    pub state: String,
    pub payload: String,
    pub result: Option<String>,
    pub error: Option<String>,
    pub attempts: i64,
    pub claimed_by: Option<String>,
    /// Set when a cancel was asked for while the job ran.
    pub cancel: i64,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
}

impl JobRow {
    /// What the job does; `None` for a word this version does not know (a newer server's job).
    pub fn kind(&self) -> Option<JobKind> {
        JobKind::parse(&self.kind)
    }
}

const COLUMNS: &str = "id, kind, state, payload, result, error, attempts, claimed_by, cancel, created_at, started_at, finished_at";

impl Store {
    pub async fn enqueue_job(
        &self,
        kind: JobKind,
        payload: &str,
        now: &str,
    ) -> Result<String, StoreError> {
        let id = new_id();
        with_pool!(self, p => sqlx::query(
            "INSERT INTO jobs (id, kind, state, payload, created_at) VALUES ($1, $2, 'queued', $3, $4)"
        ).bind(&id).bind(kind.as_str()).bind(payload).bind(now).execute(p).await.map(|_| ()))?;
        Ok(id)
    }

    /// Takes the oldest queued job for `worker`, if there is one.
    pub async fn claim_job(&self, worker: &str, now: &str) -> Result<Option<JobRow>, StoreError> {
        let lock = match self.backend() {
            Backend::Postgres => "FOR UPDATE SKIP LOCKED",
            Backend::Sqlite => "",
        };
        let sql = format!(
            "UPDATE jobs SET state = 'running', claimed_by = $1, started_at = $2, attempts = attempts + 1 \
             WHERE id = (SELECT id FROM jobs WHERE state = 'queued' ORDER BY created_at, id LIMIT 1 {lock}) \
             RETURNING {COLUMNS}"
        );
        let row = with_pool!(self, p => sqlx::query_as::<_, JobRow>(&sql)
            .bind(worker).bind(now).fetch_optional(p).await)?;
        Ok(row)
    }

    /// Ends a running job; a job cancelled while it ran ends `cancelled` and keeps no result.
    pub async fn finish_job(
        &self,
        id: &str,
        worker: &str,
        result: Result<&str, &str>,
        now: &str,
    ) -> Result<(), StoreError> {
        let (ok, err) = match result {
            Ok(r) => (Some(r), None),
            Err(e) => (None, Some(e)),
        };
        with_pool!(self, p => sqlx::query(
            "UPDATE jobs SET \
               state = CASE WHEN cancel = 1 THEN 'cancelled' WHEN $3 IS NULL THEN 'failed' ELSE 'done' END, \
               result = CASE WHEN cancel = 1 THEN NULL ELSE $3 END, error = $4, finished_at = $5 \
             WHERE id = $1 AND claimed_by = $2 AND state = 'running'"
        ).bind(id).bind(worker).bind(ok).bind(err).bind(now).execute(p).await.map(|_| ()))?;
        Ok(())
    }

    /// Cancels a job: at once when queued, at its end when running. `None` for an unknown id.
    pub async fn cancel_job(&self, id: &str, now: &str) -> Result<Option<JobRow>, StoreError> {
        with_pool!(self, p => {
            sqlx::query("UPDATE jobs SET state = 'cancelled', finished_at = $2 WHERE id = $1 AND state = 'queued'")
                .bind(id).bind(now).execute(p).await?;
            sqlx::query("UPDATE jobs SET cancel = 1 WHERE id = $1 AND state = 'running'")
                .bind(id).execute(p).await.map(|_| ())
        })?;
        self.job(id).await
    }

    pub async fn job(&self, id: &str) -> Result<Option<JobRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, JobRow>(&format!("SELECT {COLUMNS} FROM jobs WHERE id = $1"))
            .bind(id).fetch_optional(p).await)?;
        Ok(row)
    }

    pub async fn jobs(&self, kind: Option<JobKind>) -> Result<Vec<JobRow>, StoreError> {
        let kind = kind.map(JobKind::as_str);
        let rows = with_pool!(self, p => sqlx::query_as::<_, JobRow>(&format!(
            "SELECT {COLUMNS} FROM jobs WHERE ($1 IS NULL OR kind = $1) ORDER BY created_at, id"
        )).bind(kind).fetch_all(p).await)?;
        Ok(rows)
    }

    /// Puts back in the queue jobs whose server died while running them (started before
    /// `started_before`, an RFC 3339 time).
    pub async fn requeue_stale_jobs(&self, started_before: &str) -> Result<u64, StoreError> {
        let n = with_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = 'queued', claimed_by = NULL WHERE state = 'running' AND started_at < $1"
        ).bind(started_before).execute(p).await.map(|r| r.rows_affected()))?;
        Ok(n)
    }

    /// `true` for the one caller that should run the schedule `name` now; the next run is then
    /// `period_s` later.
    pub async fn claim_schedule(
        &self,
        name: &str,
        now_s: f64,
        period_s: f64,
    ) -> Result<bool, StoreError> {
        let n = with_pool!(self, p => {
            sqlx::query("INSERT INTO schedules (name, next_run_s) VALUES ($1, $2) ON CONFLICT (name) DO NOTHING")
                .bind(name).bind(now_s + period_s).execute(p).await?;
            sqlx::query("UPDATE schedules SET next_run_s = $3 WHERE name = $1 AND next_run_s <= $2")
                .bind(name).bind(now_s).bind(now_s + period_s).execute(p).await.map(|r| r.rows_affected())
        })?;
        Ok(n == 1)
    }
}
