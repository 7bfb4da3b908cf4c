//! Ensembles: the spread of a forecast, stored beside it once computed, and each mission's
//! ensemble settings.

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

    /// Sets a mission's ensemble settings (JSON), replacing any, with an `ensemble` event.
    pub async fn set_mission_ensemble(
        &self,
        mission_id: &str,
        settings: &str,
        author: &str,
        at: &str,
    ) -> Result<(), StoreError> {
        let event_id = super::new_id();
        with_pool!(self, p => {
            let mut tx = p.begin().await?;
            sqlx::query(
                "INSERT INTO mission_ensembles (mission_id, settings, author, updated_at) VALUES ($1, $2, $3, $4) ON CONFLICT (mission_id) DO UPDATE SET settings = excluded.settings, author = excluded.author, updated_at = excluded.updated_at",
            )
            .bind(mission_id)
            .bind(settings)
            .bind(author)
            .bind(at)
            .execute(&mut *tx)
            .await?;
            sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, 'ensemble', $3, $4, $5)")
                .bind(&event_id)
                .bind(mission_id)
                .bind(settings)
                .bind(author)
                .bind(at)
                .execute(&mut *tx)
                .await?;
            tx.commit().await
        })?;
        Ok(())
    }

    /// A mission's ensemble settings (JSON), if a pilot set any.
    pub async fn mission_ensemble(&self, mission_id: &str) -> Result<Option<String>, StoreError> {
        let body = with_pool!(self, p => sqlx::query_scalar::<_, String>(
            "SELECT settings FROM mission_ensembles WHERE mission_id = $1",
        )
        .bind(mission_id)
        .fetch_optional(p)
        .await)?;
        Ok(body)
    }

    /// Records something the service noticed about a mission (author `glidepath`).
    pub async fn mission_warning(
        &self,
        mission_id: &str,
        action: &str,
        detail: &str,
        at: &str,
    ) -> Result<(), StoreError> {
        let id = super::new_id();
        with_pool!(self, p => sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, $3, $4, 'glidepath', $5)")
            .bind(&id)
            .bind(mission_id)
            .bind(action)
            .bind(detail)
            .bind(at)
            .execute(p)
            .await
            .map(|_| ()))?;
        Ok(())
    }
}
