//! Ensembles: the spread of a forecast, stored beside it once computed.

use super::{Store, StoreError, with_pool};

impl Store {
    /// Stores the ensemble of a forecast; a second one for the same forecast is ignored (two
    /// servers, or a retry, computed the same seeded ensemble).
    pub async fn insert_ensemble(
        &self,
        forecast_id: &str,
        created_at: &str,
        body: &str,
    ) -> Result<(), StoreError> {
        with_pool!(self, p => sqlx::query(
            "INSERT INTO forecast_ensembles (forecast_id, created_at, body) VALUES ($1, $2, $3) ON CONFLICT (forecast_id) DO NOTHING",
        )
        .bind(forecast_id)
        .bind(created_at)
        .bind(body)
        .execute(p)
        .await
        .map(|_| ()))?;
        Ok(())
    }

    /// The stored ensemble of a forecast (JSON), if it has been computed.
    pub async fn ensemble(&self, forecast_id: &str) -> Result<Option<String>, StoreError> {
        let body = with_pool!(self, p => sqlx::query_scalar::<_, String>(
            "SELECT body FROM forecast_ensembles WHERE forecast_id = $1",
        )
        .bind(forecast_id)
        .fetch_optional(p)
        .await)?;
        Ok(body)
    }
}
