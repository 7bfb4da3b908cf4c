//! Registered gliders: the vehicle model, its battery pack, sensors and calibration overrides.

use super::{Store, StoreError, with_pool};

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct GliderRow {
    pub id: String,
    pub name: String,
    pub serial: Option<String>,
    pub vehicle_model: String,
    pub battery_pack: Option<String>,
    /// JSON array of sensor names.
    pub sensors: String,
    /// JSON object merged over the vehicle configuration.
    pub calibration: String,
    pub created_at: String,
}

const COLUMNS: &str =
    "id, name, serial, vehicle_model, battery_pack, sensors, calibration, created_at";

impl Store {
    /// `false` when the name is already taken.
    pub async fn insert_glider(&self, g: &GliderRow) -> Result<bool, StoreError> {
        crate::names::checked_glider_name(&g.name).map_err(|e| StoreError::Invalid {
            field: "name",
            message: e.message,
        })?;
        let n = with_pool!(self, p => sqlx::query(&format!(
            "INSERT INTO gliders ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8) ON CONFLICT (name) DO NOTHING"
        ))
        .bind(&g.id)
        .bind(&g.name)
        .bind(&g.serial)
        .bind(&g.vehicle_model)
        .bind(&g.battery_pack)
        .bind(&g.sensors)
        .bind(&g.calibration)
        .bind(&g.created_at)
        .execute(p)
        .await
        .map(|r| r.rows_affected()))?;
        Ok(n == 1)
    }

    /// A glider by id or by name.
    pub async fn glider(&self, id_or_name: &str) -> Result<Option<GliderRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, GliderRow>(&format!(
            "SELECT {COLUMNS} FROM gliders WHERE id = $1 OR name = $1 ORDER BY (id = $1) DESC LIMIT 1"
        ))
        .bind(id_or_name)
        .fetch_optional(p)
        .await)?;
        Ok(row)
    }

    pub async fn list_gliders(&self) -> Result<Vec<GliderRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, GliderRow>(&format!(
            "SELECT {COLUMNS} FROM gliders ORDER BY name"
        ))
        .fetch_all(p)
        .await)?;
        Ok(rows)
    }
}
