//! Missions, every version of their plan (amendments keep the old ones) and their event log.

use super::{Store, StoreError, new_id, with_pool};

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct MissionRow {
    pub id: String,
    pub name: String,
    pub glider_id: Option<String>,
    pub status: String,
    pub plan_version: i64,
    /// Bumped by every change that a forecast depends on (optimistic concurrency).
    pub revision: i64,
    pub created_at: String,
    pub updated_at: String,
}

impl MissionRow {
    /// The stored status. The schema's CHECK admits only the four words; anything else reads as
    /// ended, which takes nothing.
    pub fn status(&self) -> crate::mission::MissionStatus {
        crate::mission::MissionStatus::parse(&self.status)
            .unwrap_or(crate::mission::MissionStatus::Ended)
    }
}

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct PlanVersionRow {
    pub mission_id: String,
    pub version: i64,
    /// The plan as JSON (the CLI's plan schema).
    pub plan: String,
    /// What changed from the previous version, as JSON.
    pub amendment: Option<String>,
    pub author: String,
    pub created_at: String,
}

#[derive(Debug, Clone, sqlx::FromRow)]
pub struct MissionEventRow {
    pub id: String,
    pub mission_id: String,
    pub action: String,
    pub detail: Option<String>,
    pub author: String,
    pub created_at: String,
}

const COLUMNS: &str = "id, name, glider_id, status, plan_version, revision, created_at, updated_at";

impl Store {
    /// A new mission with its first plan.
    pub async fn insert_mission(
        &self,
        m: &MissionRow,
        plan_json: &str,
        author: &str,
    ) -> Result<(), StoreError> {
        with_pool!(self, p => {
            let mut tx = p.begin().await?;
            sqlx::query(&format!("INSERT INTO missions ({COLUMNS}) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)"))
                .bind(&m.id).bind(&m.name).bind(&m.glider_id).bind(&m.status)
                .bind(m.plan_version).bind(m.revision).bind(&m.created_at).bind(&m.updated_at)
                .execute(&mut *tx).await?;
            sqlx::query("INSERT INTO mission_plans (mission_id, version, plan, amendment, author, created_at) VALUES ($1, $2, $3, NULL, $4, $5)")
                .bind(&m.id).bind(m.plan_version).bind(plan_json).bind(author).bind(&m.created_at)
                .execute(&mut *tx).await?;
            sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, 'create', NULL, $3, $4)")
                .bind(new_id()).bind(&m.id).bind(author).bind(&m.created_at)
                .execute(&mut *tx).await?;
            tx.commit().await
        })?;
        Ok(())
    }

    pub async fn mission(&self, id: &str) -> Result<Option<MissionRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, MissionRow>(&format!("SELECT {COLUMNS} FROM missions WHERE id = $1"))
            .bind(id).fetch_optional(p).await)?;
        Ok(row)
    }

    pub async fn list_missions(&self, status: Option<&str>) -> Result<Vec<MissionRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, MissionRow>(&format!(
            "SELECT {COLUMNS} FROM missions WHERE ($1 IS NULL OR status = $1) ORDER BY created_at, id"
        ))
        .bind(status).fetch_all(p).await)?;
        Ok(rows)
    }

    /// Missions being flown (active or paused), oldest first.
    pub async fn flown_missions(&self) -> Result<Vec<MissionRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, MissionRow>(&format!(
            "SELECT {COLUMNS} FROM missions WHERE status IN ('active', 'paused') ORDER BY created_at, id"
        ))
        .fetch_all(p).await)?;
        Ok(rows)
    }

    pub async fn count_flown_missions(&self) -> Result<i64, StoreError> {
        let n: i64 = with_pool!(self, p => sqlx::query_scalar("SELECT COUNT(*) FROM missions WHERE status IN ('active', 'paused')")
            .fetch_one(p).await)?;
        Ok(n)
    }

    /// The glider's mission that is being flown (active or paused), if any.
    pub async fn current_mission_of(
        &self,
        glider_id: &str,
    ) -> Result<Option<MissionRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, MissionRow>(&format!(
            "SELECT {COLUMNS} FROM missions WHERE glider_id = $1 AND status IN ('active', 'paused') ORDER BY updated_at DESC LIMIT 1"
        ))
        .bind(glider_id).fetch_optional(p).await)?;
        Ok(row)
    }

    /// The glider's last mission if the surfacing that completed its plan ended it: it still
    /// takes the glider's reports and files (the payload file of its last cycle, fixes while the
    /// glider waits for recovery) until another mission of the glider starts or ends.
    pub async fn completed_mission_of(
        &self,
        glider_id: &str,
    ) -> Result<Option<MissionRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, MissionRow>(&format!(
            "SELECT {COLUMNS} FROM missions m WHERE glider_id = $1 AND status <> 'planned' ORDER BY updated_at DESC, id DESC LIMIT 1"
        ))
        .bind(glider_id).fetch_optional(p).await)?;
        let Some(row) = row.filter(|m| m.status() == crate::mission::MissionStatus::Ended) else {
            return Ok(None);
        };
        let completed = self
            .mission_events(&row.id)
            .await?
            .last()
            .is_some_and(|e| e.action == "complete");
        Ok(completed.then_some(row))
    }

    /// Whether `mission` was ended by the surfacing that completed its plan and still takes its
    /// glider's reports (it is that glider's [`Store::completed_mission_of`]).
    pub async fn takes_reports_after_completion(
        &self,
        mission: &MissionRow,
    ) -> Result<bool, StoreError> {
        if mission.status() != crate::mission::MissionStatus::Ended {
            return Ok(false);
        }
        let Some(glider) = mission.glider_id.as_deref() else {
            return Ok(false);
        };
        Ok(self
            .completed_mission_of(glider)
            .await?
            .is_some_and(|m| m.id == mission.id))
    }

    /// Changes the status (and optionally the glider) if the mission is still at
    /// `expected_revision`; records the event. `false` when someone else changed it first.
    #[allow(clippy::too_many_arguments)]
    pub async fn update_mission(
        &self,
        id: &str,
        expected_revision: i64,
        status: &str,
        glider_id: Option<&str>,
        action: &str,
        detail: Option<&str>,
        author: &str,
        now: &str,
    ) -> Result<bool, StoreError> {
        let updated = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let n = match sqlx::query("UPDATE missions SET status = $3, glider_id = $4, revision = revision + 1, updated_at = $5 WHERE id = $1 AND revision = $2")
                .bind(id).bind(expected_revision).bind(status).bind(glider_id).bind(now)
                .execute(&mut *tx).await
            {
                Ok(r) => r.rows_affected(),
                Err(sqlx::Error::Database(e)) if e.is_unique_violation() => {
                    return Err(StoreError::Conflict(
                        "the glider already flies another mission".into(),
                    ));
                }
                Err(e) => return Err(e.into()),
            };
            if n == 1 {
                sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, $3, $4, $5, $6)")
                    .bind(new_id()).bind(id).bind(action).bind(detail).bind(author).bind(now)
                    .execute(&mut *tx).await?;
                tx.commit().await?;
            }
            Ok::<bool, StoreError>(n == 1)
        })?;
        Ok(updated)
    }

    /// Stores a new plan version if the mission is still at `expected_revision`.
    pub async fn amend_mission(
        &self,
        id: &str,
        expected_revision: i64,
        plan_json: &str,
        amendment_json: &str,
        author: &str,
        now: &str,
    ) -> Result<Option<i64>, StoreError> {
        let version = with_pool!(self, p => {
            let mut tx = p.begin().await?;
            let n = sqlx::query("UPDATE missions SET plan_version = plan_version + 1, revision = revision + 1, updated_at = $3 WHERE id = $1 AND revision = $2")
                .bind(id).bind(expected_revision).bind(now)
                .execute(&mut *tx).await?.rows_affected();
            if n == 1 {
                let version: i64 = sqlx::query_scalar("SELECT plan_version FROM missions WHERE id = $1")
                    .bind(id).fetch_one(&mut *tx).await?;
                sqlx::query("INSERT INTO mission_plans (mission_id, version, plan, amendment, author, created_at) VALUES ($1, $2, $3, $4, $5, $6)")
                    .bind(id).bind(version).bind(plan_json).bind(amendment_json).bind(author).bind(now)
                    .execute(&mut *tx).await?;
                sqlx::query("INSERT INTO mission_events (id, mission_id, action, detail, author, created_at) VALUES ($1, $2, 'amend', $3, $4, $5)")
                    .bind(new_id()).bind(id).bind(amendment_json).bind(author).bind(now)
                    .execute(&mut *tx).await?;
                tx.commit().await?;
                Ok::<Option<i64>, sqlx::Error>(Some(version))
            } else {
                Ok(None)
            }
        })?;
        Ok(version)
    }

    pub async fn plan_versions(&self, mission_id: &str) -> Result<Vec<PlanVersionRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, PlanVersionRow>(
            "SELECT mission_id, version, plan, amendment, author, created_at FROM mission_plans WHERE mission_id = $1 ORDER BY version"
        ).bind(mission_id).fetch_all(p).await)?;
        Ok(rows)
    }

    pub async fn plan_version(
        &self,
        mission_id: &str,
        version: i64,
    ) -> Result<Option<PlanVersionRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, PlanVersionRow>(
            "SELECT mission_id, version, plan, amendment, author, created_at FROM mission_plans WHERE mission_id = $1 AND version = $2"
        ).bind(mission_id).bind(version).fetch_optional(p).await)?;
        Ok(row)
    }

    pub async fn mission_events(
        &self,
        mission_id: &str,
    ) -> Result<Vec<MissionEventRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, MissionEventRow>(
            "SELECT id, mission_id, action, detail, author, created_at FROM mission_events WHERE mission_id = $1 ORDER BY created_at, id"
        ).bind(mission_id).fetch_all(p).await)?;
        Ok(rows)
    }
}
