//! Forecasts: every answer the service gave, with the inputs that reproduce it.

use super::{Store, StoreError, with_pool};

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct ForecastRow {
    pub id: String,
    pub mission_id: String,
    /// `surfacing`, `replan`, `start` or `request`.
    pub trigger: String,
    pub surfacing_id: Option<String>,
    pub job_id: Option<String>,
    pub plan_version: i64,
    pub created_at: String,
    /// The forecast document, JSON.
    pub body: String,
}

const COLUMNS: &str =
    "id, mission_id, trigger, surfacing_id, job_id, plan_version, created_at, body";

/// The insert of a forecast, on any executor of either backend (a pool or a transaction).
macro_rules! insert_forecast {
    ($executor:expr, $f:expr) => {
        sqlx::query(
            "INSERT INTO forecasts (id, mission_id, trigger, surfacing_id, job_id, plan_version, created_at, body) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
        )
        .bind(&$f.id)
        .bind(&$f.mission_id)
        .bind(&$f.trigger)
        .bind(&$f.surfacing_id)
        .bind(&$f.job_id)
        .bind($f.plan_version)
        .bind(&$f.created_at)
        .bind(&$f.body)
        .execute($executor)
    };
}
pub(crate) use insert_forecast;

impl Store {
    pub async fn insert_forecast(&self, f: &ForecastRow) -> Result<(), StoreError> {
        with_pool!(self, p => insert_forecast!(p, f).await.map(|_| ()))?;
        Ok(())
    }

    /// Stores a forecast if the mission is still at `expected_revision` (nothing changed it
    /// since the forecast's inputs were read); `false` when it was.
    pub async fn record_forecast(
        &self,
        mission_id: &str,
        expected_revision: i64,
        f: &ForecastRow,
    ) -> Result<bool, StoreError> {
        let stored = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let n = sqlx::query("UPDATE missions SET revision = revision + 1 WHERE id = $1 AND revision = $2")
                .bind(mission_id).bind(expected_revision).execute(&mut *tx).await?.rows_affected();
            if n == 1 {
                insert_forecast!(&mut *tx, f).await?;
                tx.commit().await?;
            }
            Ok::<bool, sqlx::Error>(n == 1)
        })?;
        Ok(stored)
    }

    pub async fn forecast(&self, id: &str) -> Result<Option<ForecastRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, ForecastRow>(&format!("SELECT {COLUMNS} FROM forecasts WHERE id = $1"))
            .bind(id).fetch_optional(p).await)?;
        Ok(row)
    }

    /// The newest forecast of a mission.
    pub async fn latest_forecast(
        &self,
        mission_id: &str,
    ) -> Result<Option<ForecastRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, ForecastRow>(&format!(
            "SELECT {COLUMNS} FROM forecasts WHERE mission_id = $1 ORDER BY created_at DESC, id DESC LIMIT 1"
        )).bind(mission_id).fetch_optional(p).await)?;
        Ok(row)
    }

    /// A mission's forecasts, oldest first.
    pub async fn forecasts(&self, mission_id: &str) -> Result<Vec<ForecastRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, ForecastRow>(&format!(
            "SELECT {COLUMNS} FROM forecasts WHERE mission_id = $1 ORDER BY created_at, id"
        )).bind(mission_id).fetch_all(p).await)?;
        Ok(rows)
    }

    /// How many forecasts a job stored (a job that ran twice would show two).
    pub async fn count_forecasts_of_job(&self, job_id: &str) -> Result<i64, StoreError> {
        let n: i64 = with_pool!(self, p => sqlx::query_scalar("SELECT COUNT(*) FROM forecasts WHERE job_id = $1")
            .bind(job_id).fetch_one(p).await)?;
        Ok(n)
    }
}
