//! Registered environment datasets (current forecasts, bathymetry) and their coverage.
//!
//! Which dataset covers a point is the library's rule ([`crate::geo::extent::LonLatBox`]): SQL only narrows the
//! candidates by kind, status, time and latitude, because a box across the antimeridian (its
//! eastern edge west of its western one, or past 180 in rows stored before the edges were
//! normalised) cannot be tested with two comparisons.

use super::{Store, StoreError, with_pool};
use crate::env::DatasetKind;
use crate::geo::GeoPoint;
use crate::geo::extent::Extent;

#[derive(Debug, Clone)]
pub struct DatasetRow {
    pub id: String,
    pub kind: DatasetKind,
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
    /// What the file covers, once it has been read (columns `lon_min_deg`, `lon_max_deg`,
    /// `lat_min_deg`, `lat_max_deg`).
    pub extent: Option<Extent>,
    /// `fetching`, `ready` or `failed`.
    pub status: String,
    pub error: Option<String>,
    pub created_at: String,
}

impl DatasetRow {
    /// True when the dataset's box holds the point (false before its file has been read).
    pub fn covers(&self, point: GeoPoint) -> bool {
        self.extent
            .and_then(|e| e.lon_lat_box())
            .is_some_and(|b| b.contains(point))
    }

    /// The extent's columns, in `COLUMNS` order (`NULL` before the file has been read).
    fn extent_columns(&self) -> [Option<f64>; 4] {
        match self.extent {
            Some(e) => [
                Some(e.lat_south_deg),
                Some(e.lat_north_deg),
                Some(e.lon_west_deg),
                Some(e.lon_east_deg),
            ],
            None => [None; 4],
        }
    }
}

/// Read by hand: the kind is parsed into its enum, and the four extent columns make one
/// [`Extent`] (or none while any is `NULL`).
impl<'r, R: sqlx::Row> sqlx::FromRow<'r, R> for DatasetRow
where
    &'r str: sqlx::ColumnIndex<R>,
    String: sqlx::Decode<'r, R::Database> + sqlx::Type<R::Database>,
    Option<String>: sqlx::Decode<'r, R::Database> + sqlx::Type<R::Database>,
    Option<f64>: sqlx::Decode<'r, R::Database> + sqlx::Type<R::Database>,
{
    fn from_row(row: &'r R) -> Result<Self, sqlx::Error> {
        let kind: String = row.try_get("kind")?;
        let kind = kind
            .parse()
            .map_err(|e: String| sqlx::Error::ColumnDecode {
                index: "kind".into(),
                source: e.into(),
            })?;
        let edge = |column: &'r str| row.try_get::<Option<f64>, _>(column);
        let extent = match (
            edge("lon_min_deg")?,
            edge("lon_max_deg")?,
            edge("lat_min_deg")?,
            edge("lat_max_deg")?,
        ) {
            (Some(lon_west_deg), Some(lon_east_deg), Some(lat_south_deg), Some(lat_north_deg)) => {
                Some(Extent {
                    lon_west_deg,
                    lon_east_deg,
                    lat_south_deg,
                    lat_north_deg,
                })
            }
            _ => None,
        };
        Ok(Self {
            id: row.try_get("id")?,
            kind,
            name: row.try_get("name")?,
            source: row.try_get("source")?,
            local_path: row.try_get("local_path")?,
            east_var: row.try_get("east_var")?,
            north_var: row.try_get("north_var")?,
            variable: row.try_get("variable")?,
            valid_from_s: row.try_get("valid_from_s")?,
            valid_to_s: row.try_get("valid_to_s")?,
            extent,
            status: row.try_get("status")?,
            error: row.try_get("error")?,
            created_at: row.try_get("created_at")?,
        })
    }
}

const COLUMNS: &str = "id, kind, name, source, local_path, east_var, north_var, variable, valid_from_s, valid_to_s, lat_min_deg, lat_max_deg, lon_min_deg, lon_max_deg, status, error, created_at";

impl Store {
    pub async fn insert_dataset(&self, d: &DatasetRow) -> Result<(), StoreError> {
        let [lat_min, lat_max, lon_min, lon_max] = d.extent_columns();
        with_pool!(self, p => sqlx::query(&format!(
            "INSERT INTO datasets ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16, $17)"
        ))
        .bind(&d.id).bind(d.kind.as_str()).bind(&d.name).bind(&d.source).bind(&d.local_path)
        .bind(&d.east_var).bind(&d.north_var).bind(&d.variable)
        .bind(d.valid_from_s).bind(d.valid_to_s)
        .bind(lat_min).bind(lat_max).bind(lon_min).bind(lon_max)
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
        kind: DatasetKind,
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
        .bind(kind.as_str()).bind(time_s).bind(lat_deg).fetch_all(p).await)?;
        let point = GeoPoint::new(lat_deg, lon_deg);
        Ok(candidates.into_iter().find(|d| d.covers(point)))
    }

    /// Marks a dataset ready with where it is and what it covers.
    pub async fn dataset_ready(&self, d: &DatasetRow) -> Result<(), StoreError> {
        let [lat_min, lat_max, lon_min, lon_max] = d.extent_columns();
        with_pool!(self, p => sqlx::query(
            "UPDATE datasets SET status = 'ready', local_path = $2, valid_from_s = $3, valid_to_s = $4, \
             lat_min_deg = $5, lat_max_deg = $6, lon_min_deg = $7, lon_max_deg = $8, error = NULL WHERE id = $1"
        )
        .bind(&d.id).bind(&d.local_path).bind(d.valid_from_s).bind(d.valid_to_s)
        .bind(lat_min).bind(lat_max).bind(lon_min).bind(lon_max)
        .execute(p).await.map(|_| ()))?;
        Ok(())
    }

    pub async fn dataset_failed(&self, id: &str, error: &str) -> Result<(), StoreError> {
        with_pool!(self, p => sqlx::query("UPDATE datasets SET status = 'failed', error = $2 WHERE id = $1")
            .bind(id).bind(error).execute(p).await.map(|_| ()))?;
        Ok(())
    }
}
