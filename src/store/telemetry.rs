//! Telemetry files, stored whole and once each: a file is identified by its glider, its name
//! and the hash of its content, so a retransmission finds the first copy (and its answer) and
//! a corrected file of the same name is a new one.

use super::{Store, StoreError, with_pool};

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct TelemetryRow {
    pub id: String,
    pub glider_id: String,
    pub mission_id: Option<String>,
    pub name: String,
    /// SHA-256 of the content, hex.
    pub sha256: String,
    /// `navigation` or `payload`.
    pub kind: String,
    pub cycle: i64,
    pub size_bytes: i64,
    /// The file as posted (gzipped if it came gzipped).
    pub content: Vec<u8>,
    /// What was read from it, JSON.
    pub summary: String,
    pub surfacing_id: Option<String>,
    /// The answer it got.
    pub forecast_id: Option<String>,
    pub received_at: String,
}

const COLUMNS: &str = "id, glider_id, mission_id, name, sha256, kind, cycle, size_bytes, content, summary, surfacing_id, forecast_id, received_at";

impl Store {
    /// The mission's file of this name and content, if it was stored before.
    pub async fn telemetry_file(
        &self,
        mission_id: &str,
        name: &str,
        sha256: &str,
    ) -> Result<Option<TelemetryRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, TelemetryRow>(&format!(
            "SELECT {COLUMNS} FROM telemetry_files WHERE mission_id = $1 AND name = $2 AND sha256 = $3"
        ))
        .bind(mission_id).bind(name).bind(sha256).fetch_optional(p).await)?;
        Ok(row)
    }

    /// A mission's files of one kind and cycle, oldest first.
    pub async fn telemetry_files(
        &self,
        mission_id: &str,
        kind: &str,
        cycle: i64,
    ) -> Result<Vec<TelemetryRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, TelemetryRow>(&format!(
            "SELECT {COLUMNS} FROM telemetry_files WHERE mission_id = $1 AND kind = $2 AND cycle = $3 ORDER BY received_at, id"
        ))
        .bind(mission_id).bind(kind).bind(cycle).fetch_all(p).await)?;
        Ok(rows)
    }

    /// Stores a file; `false` when the same mission, name and content were stored meanwhile.
    pub async fn insert_telemetry_file(&self, f: &TelemetryRow) -> Result<bool, StoreError> {
        let n = with_pool!(self, p => sqlx::query(&format!(
            "INSERT INTO telemetry_files ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13) ON CONFLICT (mission_id, name, sha256) DO NOTHING"
        ))
        .bind(&f.id).bind(&f.glider_id).bind(&f.mission_id).bind(&f.name).bind(&f.sha256)
        .bind(&f.kind).bind(f.cycle).bind(f.size_bytes).bind(&f.content).bind(&f.summary)
        .bind(&f.surfacing_id).bind(&f.forecast_id).bind(&f.received_at)
        .execute(p).await.map(|r| r.rows_affected()))?;
        Ok(n == 1)
    }
}
