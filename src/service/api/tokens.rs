//! `/v1/tokens`: admins create (shown once), list and revoke API tokens.

use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use crate::store::tokens::{Role, TokenRow, generate_token};
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewToken {
    pub role: Role,
    /// The glider (id or name) an `ingest` token is bound to.
    pub glider: Option<String>,
    /// Who or what holds the token.
    pub label: Option<String>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct CreatedToken {
    pub id: String,
    /// The secret: shown this once, stored only as a hash.
    pub token: String,
    pub role: Role,
    pub glider_id: Option<String>,
    pub label: String,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct TokenView {
    pub id: String,
    pub role: String,
    pub glider_id: Option<String>,
    pub label: String,
    pub created_at: String,
    pub revoked_at: Option<String>,
}

impl From<TokenRow> for TokenView {
    fn from(t: TokenRow) -> Self {
        Self {
            id: t.id,
            role: t.role,
            glider_id: t.glider_id,
            label: t.label,
            created_at: t.created_at,
            revoked_at: t.revoked_at,
        }
    }
}

/// Creates a token for `role` (an `ingest` token must name its glider) and stores its hash.
pub async fn create_token(
    state: &AppState,
    role: Role,
    glider: Option<&str>,
    label: &str,
) -> ApiResult<CreatedToken> {
    let glider_id = match (role, glider) {
        (Role::Ingest, Some(g)) => Some(
            state
                .store
                .glider(g)
                .await?
                .ok_or_else(|| Problem::invalid("glider", format!("no glider `{g}`")))?
                .id,
        ),
        (Role::Ingest, None) => {
            return Err(Problem::invalid(
                "glider",
                "an ingest token must be bound to a glider",
            ));
        }
        (_, Some(_)) => {
            return Err(Problem::invalid(
                "glider",
                "only ingest tokens are bound to a glider",
            ));
        }
        (_, None) => None,
    };
    let token = generate_token();
    let id = state
        .store
        .insert_token(
            &token,
            role,
            glider_id.as_deref(),
            label,
            &crate::service::now_rfc3339(),
        )
        .await?;
    Ok(CreatedToken {
        id,
        token,
        role,
        glider_id,
        label: label.to_string(),
    })
}

#[utoipa::path(post, path = "/v1/tokens", operation_id = "create_token", tag = "tokens", request_body = NewToken,
    security(("bearer" = [])),
    responses((status = 201, description = "The new token, shown once", body = CreatedToken),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "Not an admin token", body = Problem),
        (status = 422, description = "Invalid field", body = Problem)))]
pub async fn create(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewToken>,
) -> ApiResult<(StatusCode, Json<CreatedToken>)> {
    caller.require_admin()?;
    let label = body
        .label
        .unwrap_or_else(|| format!("{} token", body.role.as_str()));
    let label = crate::names::checked_name(&label, 200)
        .map_err(|e| Problem::invalid("label", e.message))?;
    let created = create_token(&state, body.role, body.glider.as_deref(), &label).await?;
    Ok((StatusCode::CREATED, Json(created)))
}

#[utoipa::path(get, path = "/v1/tokens", operation_id = "list_tokens", tag = "tokens", security(("bearer" = [])),
    responses((status = 200, description = "Every token (without secrets)", body = [TokenView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "Not an admin token", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
) -> ApiResult<Json<Vec<TokenView>>> {
    caller.require_admin()?;
    let rows = state.store.list_tokens().await?;
    Ok(Json(rows.into_iter().map(TokenView::from).collect()))
}

#[utoipa::path(delete, path = "/v1/tokens/{id}", operation_id = "revoke_token", tag = "tokens", security(("bearer" = [])),
    params(("id" = String, Path, description = "Token id")),
    responses((status = 204, description = "Revoked"),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "Not an admin token", body = Problem),
        (status = 404, description = "No live token with that id", body = Problem)))]
pub async fn revoke(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<StatusCode> {
    caller.require_admin()?;
    if state
        .store
        .revoke_token(&id, &crate::service::now_rfc3339())
        .await?
    {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(Problem::not_found(format!("no live token {id}")))
    }
}
