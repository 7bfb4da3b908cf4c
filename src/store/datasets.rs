//! Registered environment datasets (current forecasts, bathymetry) and their coverage.
//!
//! Which dataset covers a point is the library's rule ([`LonLatBox`]): SQL only narrows the
//! candidates by kind, status, time and latitude, because a box across the antimeridian (its
//! eastern edge west of its western one, or past 180 in rows stored before the edges were
//! normalised) cannot be tested with two comparisons.

use super::{Store, StoreError, with_pool};
use crate::geo::{GeoPoint, LonLatBox};

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct DatasetRow {
    pub id: String,
    /// `currents` or `bathymetry`.
    pub kind: String,
    pub name: String,
    /// The path or URL it was registered with.
    pub source: String,
    /// Where the file is on this machine (the download, for a URL).
    pub local_path: Option<String>,
    pub east_var: Option<String>,
    pub north_var: Option<String>,
    pub variable: Option<String>,
    pub valid_from_s: Option<f64>,
    pub valid_to_s: Option<f64>,
    pub lat_min_deg: Option<f64>,
    pub lat_max_deg: Option<f64>,
    pub lon_min_deg: Option<f64>,
    pub lon_max_deg: Option<f64>,
    /// `fetching`, `ready` or `failed`.
    pub status: String,
    pub error: Option<String>,
    pub created_at: String,
}

impl DatasetRow {
    /// The box the dataset covers, once its file has been read.
    pub fn extent(&self) -> Option<LonLatBox> {
        LonLatBox::new(
            self.lon_min_deg?,
            self.lon_max_deg?,
            self.lat_min_deg?,
            self.lat_max_deg?,
        )
    }

    /// True when the dataset's box holds the point (false before its file has been read).
    pub fn covers(&self, point: GeoPoint) -> bool {
        self.extent().is_some_and(|b| b.contains(point))
    }
}

const COLUMNS: &str = "id, kind, name, source, local_path, east_var, north_var, variable, valid_from_s, valid_to_s, lat_min_deg, lat_max_deg, lon_min_deg, lon_max_deg, status, error, created_at";

impl Store {
    pub async fn insert_dataset(&self, d: &DatasetRow) -> Result<(), StoreError> {
        with_pool!(self, p => sqlx::query(&format!(
            "INSERT INTO datasets ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16, $17)"
        ))
        .bind(&d.id).bind(&d.kind).bind(&d.name).bind(&d.source).bind(&d.local_path)
        .bind(&d.east_var).bind(&d.north_var).bind(&d.variable)
        .bind(d.valid_from_s).bind(d.valid_to_s)
        .bind(d.lat_min_deg).bind(d.lat_max_deg).bind(d.lon_min_deg).bind(d.lon_max_deg)
        .bind(&d.status).bind(&d.error).bind(&d.created_at)
        .execute(p).await.map(|_| ()))?;
        Ok(())
    }

    pub async fn dataset(&self, id: &str) -> Result<Option<DatasetRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, DatasetRow>(&format!("SELECT {COLUMNS} FROM datasets WHERE id = $1"))
            .bind(id).fetch_optional(p).await)?;
        Ok(row)
    }

    pub async fn datasets(&self) -> Result<Vec<DatasetRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, DatasetRow>(&format!("SELECT {COLUMNS} FROM datasets ORDER BY created_at, id"))
            .fetch_all(p).await)?;
        Ok(rows)
    }

    /// The newest ready dataset of `kind` whose time span holds `time_s` and whose box holds
    /// the point (bathymetry has no time span).
    pub async fn newest_dataset_covering(
        &self,
        kind: &str,
        time_s: f64,
        lat_deg: f64,
        lon_deg: f64,
    ) -> Result<Option<DatasetRow>, StoreError> {
        let candidates = with_pool!(self, p => sqlx::query_as::<_, DatasetRow>(&format!(
            "SELECT {COLUMNS} FROM datasets WHERE kind = $1 AND status = 'ready' \
             AND (valid_from_s IS NULL OR valid_from_s <= $2) AND (valid_to_s IS NULL OR valid_to_s >= $2) \
             AND lat_min_deg <= $3 AND lat_max_deg >= $3 \
             ORDER BY created_at DESC, id DESC"
        ))
        .bind(kind).bind(time_s).bind(lat_deg).fetch_all(p).await)?;
        let point = GeoPoint::new(lat_deg, lon_deg);
        Ok(candidates.into_iter().find(|d| d.covers(point)))
    }

    /// Marks a dataset ready with where it is and what it covers.
    pub async fn dataset_ready(&self, d: &DatasetRow) -> Result<(), StoreError> {
        with_pool!(self, p => sqlx::query(
            "UPDATE datasets SET status = 'ready', local_path = $2, valid_from_s = $3, valid_to_s = $4, \
             lat_min_deg = $5, lat_max_deg = $6, lon_min_deg = $7, lon_max_deg = $8, error = NULL WHERE id = $1"
        )
        .bind(&d.id).bind(&d.local_path).bind(d.valid_from_s).bind(d.valid_to_s)
        .bind(d.lat_min_deg).bind(d.lat_max_deg).bind(d.lon_min_deg).bind(d.lon_max_deg)
        .execute(p).await.map(|_| ()))?;
        Ok(())
    }

    pub async fn dataset_failed(&self, id: &str, error: &str) -> Result<(), StoreError> {
        with_pool!(self, p => sqlx::query("UPDATE datasets SET status = 'failed', error = $2 WHERE id = $1")
            .bind(id).bind(error).execute(p).await.map(|_| ()))?;
        Ok(())
    }
}
