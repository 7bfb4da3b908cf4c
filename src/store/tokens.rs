//! API tokens: only a SHA-256 hash of each token is stored; the token itself is shown once.

use super::{Store, StoreError, new_id, with_pool};
use sha2::{Digest, Sha256};

/// What a token may do.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Manage tokens and gliders, and everything a pilot may do.
    Admin,
    /// Read everything, change missions, run simulations, register datasets.
    Pilot,
    /// Bound to one glider: may only post that glider's surfacings.
    Ingest,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Admin => "admin",
            Role::Pilot => "pilot",
            Role::Ingest => "ingest",
        }
    }

    pub fn parse(text: &str) -> Option<Role> {
        match text {
            "admin" => Some(Role::Admin),
            "pilot" => Some(Role::Pilot),
            "ingest" => Some(Role::Ingest),
            _ => None,
        }
    }
}

/// A stored token (without the secret).
#[derive(Debug, Clone, sqlx::FromRow)]
pub struct TokenRow {
    pub id: String,
    pub role: String,
    pub glider_id: Option<String>,
    pub label: String,
    pub created_at: String,
    pub revoked_at: Option<String>,
}

/// Tokens are 256 random bits, so one fast hash is enough: there is nothing to brute-force.
pub fn hash_token(token: &str) -> String {
    let digest = Sha256::digest(token.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// A new random token: `gp_` and 64 hex digits.
pub fn generate_token() -> String {
    use rand::RngCore;
    let mut bytes = [0u8; 32];
    rand::rng().fill_bytes(&mut bytes);
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!("gp_{hex}")
}

impl Store {
    /// Stores the hash of `token` and returns the new token's id.
    pub async fn insert_token(
        &self,
        token: &str,
        role: Role,
        glider_id: Option<&str>,
        label: &str,
        now: &str,
    ) -> Result<String, StoreError> {
        let id = new_id();
        with_pool!(self, p => sqlx::query(
            "INSERT INTO tokens (id, token_hash, role, glider_id, label, created_at) VALUES ($1, $2, $3, $4, $5, $6)",
        )
        .bind(&id)
        .bind(hash_token(token))
        .bind(role.as_str())
        .bind(glider_id)
        .bind(label)
        .bind(now)
        .execute(p)
        .await
        .map(|_| ()))?;
        Ok(id)
    }

    /// The live token whose hash matches.
    pub async fn find_token(&self, token: &str) -> Result<Option<TokenRow>, StoreError> {
        let row = with_pool!(self, p => sqlx::query_as::<_, TokenRow>(
            "SELECT id, role, glider_id, label, created_at, revoked_at FROM tokens WHERE token_hash = $1 AND revoked_at IS NULL",
        )
        .bind(hash_token(token))
        .fetch_optional(p)
        .await)?;
        Ok(row)
    }

    /// Whether a token with this secret was ever stored (live or revoked).
    pub async fn token_known(&self, token: &str) -> Result<bool, StoreError> {
        let n: i64 = with_pool!(self, p => sqlx::query_scalar("SELECT COUNT(*) FROM tokens WHERE token_hash = $1")
            .bind(hash_token(token)).fetch_one(p).await)?;
        Ok(n > 0)
    }

    pub async fn list_tokens(&self) -> Result<Vec<TokenRow>, StoreError> {
        let rows = with_pool!(self, p => sqlx::query_as::<_, TokenRow>(
            "SELECT id, role, glider_id, label, created_at, revoked_at FROM tokens ORDER BY created_at, id",
        )
        .fetch_all(p)
        .await)?;
        Ok(rows)
    }

    pub async fn count_tokens(&self) -> Result<i64, StoreError> {
        let n: i64 = with_pool!(self, p => sqlx::query_scalar("SELECT COUNT(*) FROM tokens").fetch_one(p).await)?;
        Ok(n)
    }

    /// Revokes a token; `false` when there is no live token with that id.
    pub async fn revoke_token(&self, id: &str, now: &str) -> Result<bool, StoreError> {
        let n = with_pool!(self, p => sqlx::query(
            "UPDATE tokens SET revoked_at = $2 WHERE id = $1 AND revoked_at IS NULL",
        )
        .bind(id)
        .bind(now)
        .execute(p)
        .await
        .map(|r| r.rows_affected()))?;
        Ok(n == 1)
    }
}
