//! Surfacing reports, stored once each per mission (a retransmission to the same mission finds
//! the first copy; the same fix after the glider's mission changed is the new mission's) and read
//! back in time order whatever order they arrived in.

use super::{Store, StoreError, with_pool};
use crate::store::forecasts::ForecastRow;

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct SurfacingRow {
    pub id: String,
    pub glider_id: String,
    pub mission_id: String,
    /// Identifies a report across retransmissions: a hash of what the glider measured.
    pub report_key: String,
    pub time_s: f64,
    pub dive: i64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// The report as posted, normalised, as JSON.
    pub report: String,
    /// Why the report is not used for the current estimate, if it is not.
    pub flag: Option<String>,
    /// The forecast given as the answer.
    pub forecast_id: Option<String>,
    pub received_at: String,
}

const COLUMNS: &str = "id, glider_id, mission_id, report_key, time_s, dive, lat_deg, lon_deg, report, flag, forecast_id, received_at";

/// What happened to a surfacing that was offered for storage.
#[derive(Debug, Clone)]
pub enum Recorded {
    /// Stored with its forecast.
    Stored,
    /// The same report was already stored (a retransmission): its first copy.
    Duplicate(Box<SurfacingRow>),
    /// The mission changed since the forecast was computed: compute again.
    Stale,
}

impl Store {
    /// The mission's copy of a report, if it was stored before (whatever the mission's status:
    /// the retransmission of the report that completed the plan still finds its answer).
    pub async fn surfacing_by_key(
        &self,
        mission_id: &str,
        report_key: &str,
    ) -> Result<Option<SurfacingRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, SurfacingRow>(&format!(
            "SELECT {COLUMNS} FROM surfacings WHERE mission_id = $1 AND report_key = $2"
        ))
        .bind(mission_id).bind(report_key).fetch_optional(p).await)?;
        Ok(row)
    }

    /// The mission of the glider's most recently received surfacing.
    pub async fn last_reported_mission(
        &self,
        glider_id: &str,
    ) -> Result<Option<String>, StoreError> {
        let row: Option<(String,)> = with_pool!(self, p => sqlx::query_as(
            "SELECT mission_id FROM surfacings WHERE glider_id = $1 ORDER BY received_at DESC, id DESC LIMIT 1"
        )
        .bind(glider_id).fetch_optional(p).await)?;
        Ok(row.map(|r| r.0))
    }

    /// A mission's surfacings in time order.
    pub async fn surfacings(&self, mission_id: &str) -> Result<Vec<SurfacingRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, SurfacingRow>(&format!(
            "SELECT {COLUMNS} FROM surfacings WHERE mission_id = $1 ORDER BY time_s, received_at, id"
        ))
        .bind(mission_id).fetch_all(p).await)?;
        Ok(rows)
    }

    /// Stores a surfacing and the forecast answering it (a late or rejected report has none:
    /// it is answered with the forecast it points to) in one transaction, if the mission is
    /// still at `expected_revision` and the report is new.
    pub async fn record_surfacing(
        &self,
        expected_revision: i64,
        surfacing: &SurfacingRow,
        forecast: Option<&ForecastRow>,
        completes_plan: Option<&str>,
    ) -> Result<Recorded, StoreError> {
        // The first statement writes, so that an SQLite transaction takes the write lock at once
        // and never has to upgrade a read lock (which fails instead of waiting).
        let outcome = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let bumped = sqlx::query("UPDATE missions SET revision = revision + 1, updated_at = $3 WHERE id = $1 AND revision = $2")
                .bind(&surfacing.mission_id).bind(expected_revision).bind(&surfacing.received_at)
                .execute(&mut *tx).await?.rows_affected();
            let inserted = sqlx::query(&format!(
                "INSERT INTO surfacings ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12) ON CONFLICT (mission_id, report_key) DO NOTHING"
            ))
            .bind(&surfacing.id).bind(&surfacing.glider_id).bind(&surfacing.mission_id)
            .bind(&surfacing.report_key).bind(surfacing.time_s).bind(surfacing.dive)
            .bind(surfacing.lat_deg).bind(surfacing.lon_deg).bind(&surfacing.report)
            .bind(&surfacing.flag).bind(&surfacing.forecast_id).bind(&surfacing.received_at)
            .execute(&mut *tx).await?.rows_affected();
            if inserted == 0 {
                tx.rollback().await?;
                Ok::<Option<bool>, sqlx::Error>(None)
            } else if bumped == 0 {
                tx.rollback().await?;
                Ok(Some(false))
            } else {
                if let Some(forecast) = forecast {
                    crate::store::forecasts::insert_forecast!(&mut *tx, forecast).await?;
                }
                // The report that completes the plan ends the mission in the same transaction,
                // so no later report can be taken by a mission whose plan is done.
                if let Some(detail) = completes_plan {
                    sqlx::query("UPDATE missions SET status = 'ended', updated_at = $2 WHERE id = $1")
                        .bind(&surfacing.mission_id).bind(&surfacing.received_at)
                        .execute(&mut *tx).await?;
                    sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, 'complete', $3, 'glidepath', $4)")
                        .bind(crate::store::new_id()).bind(&surfacing.mission_id).bind(detail)
                        .bind(&surfacing.received_at)
                        .execute(&mut *tx).await?;
                }
                tx.commit().await?;
                Ok(Some(true))
            }
        })?;
        match outcome {
            Some(true) => Ok(Recorded::Stored),
            Some(false) => Ok(Recorded::Stale),
            None => {
                let first = self
                    .surfacing_by_key(&surfacing.mission_id, &surfacing.report_key)
                    .await?;
                match first {
                    Some(row) => Ok(Recorded::Duplicate(Box::new(row))),
                    // Cannot happen: the conflict was on this very key.
                    None => Ok(Recorded::Stale),
                }
            }
        }
    }
}
