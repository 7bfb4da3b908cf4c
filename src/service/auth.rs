//! Bearer tokens and what each role may do.
//!
//! | role | may |
//! |---|---|
//! | `admin` | everything, including tokens and gliders |
//! | `pilot` | read everything; create and change missions, simulations, datasets; post surfacings |
//! | `ingest` | post the surfacings of its one glider, nothing else |

use super::AppState;
use super::problem::Problem;
use crate::store::tokens::Role;
use axum::extract::FromRequestParts;
use axum::http::header;
use axum::http::request::Parts;

/// Who is asking.
#[derive(Debug, Clone)]
pub struct Caller {
    pub token_id: String,
    pub role: Role,
    /// The one glider an ingest token is bound to.
    pub glider_id: Option<String>,
    pub label: String,
}

impl Caller {
    /// How amendments and events name their author.
    pub fn author(&self) -> String {
        format!(
            "{} ({}, token {})",
            self.label,
            self.role.as_str(),
            self.token_id
        )
    }

    pub fn require_admin(&self) -> Result<(), Problem> {
        match self.role {
            Role::Admin => Ok(()),
            _ => Err(Problem::forbidden("this needs an admin token")),
        }
    }

    /// Reading missions, gliders, forecasts; changing missions.
    pub fn require_pilot(&self) -> Result<(), Problem> {
        match self.role {
            Role::Admin | Role::Pilot => Ok(()),
            Role::Ingest => Err(Problem::forbidden(
                "an ingest token may only post its glider's surfacings",
            )),
        }
    }

    /// Posting a surfacing of `glider_id`.
    pub fn require_ingest_for(&self, glider_id: &str) -> Result<(), Problem> {
        match (self.role, &self.glider_id) {
            (Role::Admin | Role::Pilot, _) => Ok(()),
            (Role::Ingest, Some(own)) if own == glider_id => Ok(()),
            (Role::Ingest, _) => Err(Problem::forbidden(
                "this ingest token belongs to another glider",
            )),
        }
    }
}

impl FromRequestParts<AppState> for Caller {
    type Rejection = Problem;

    async fn from_request_parts(
        parts: &mut Parts,
        state: &AppState,
    ) -> Result<Self, Self::Rejection> {
        let value = parts
            .headers
            .get(header::AUTHORIZATION)
            .ok_or_else(|| Problem::unauthorized("send `Authorization: Bearer <token>`"))?;
        let text = value
            .to_str()
            .map_err(|_| Problem::unauthorized("the Authorization header is not text"))?;
        let token = text
            .strip_prefix("Bearer ")
            .or_else(|| text.strip_prefix("bearer "))
            .map(str::trim)
            .filter(|t| !t.is_empty() && t.len() <= 200)
            .ok_or_else(|| {
                Problem::unauthorized("the Authorization header must be `Bearer <token>`")
            })?;
        let row = state
            .store
            .find_token(token)
            .await?
            .ok_or_else(|| Problem::unauthorized("unknown or revoked token"))?;
        let role = Role::parse(&row.role)
            .ok_or_else(|| Problem::internal(format!("token {} has an unknown role", row.id)))?;
        tracing::Span::current().record("token", row.id.as_str());
        Ok(Caller {
            token_id: row.id,
            role,
            glider_id: row.glider_id,
            label: row.label,
        })
    }
}
