//! Errors as `application/problem+json` (RFC 9457), naming the field at fault.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// An error answer.
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct Problem {
    /// A URI naming the kind of problem (`about:blank` style tags under glidepath's namespace).
    #[serde(rename = "type")]
    pub kind: String,
    pub title: String,
    pub status: u16,
    pub detail: String,
    /// The request field at fault, as a path (`waypoints[2].lat_deg`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

impl Problem {
    pub fn new(status: StatusCode, kind: &str, detail: impl Into<String>) -> Self {
        Self {
            kind: format!("https://glidepath.dev/problems/{kind}"),
            title: status.canonical_reason().unwrap_or("error").to_string(),
            status: status.as_u16(),
            detail: detail.into(),
            field: None,
        }
    }

    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    pub fn bad_request(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, "bad-request", detail)
    }

    /// The body parsed but a value is wrong.
    pub fn invalid(field: &str, detail: impl Into<String>) -> Self {
        Self::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid-field", detail).with_field(field)
    }

    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not-found", detail)
    }

    pub fn conflict(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::CONFLICT, "conflict", detail)
    }

    pub fn unauthorized(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::UNAUTHORIZED, "unauthorized", detail)
    }

    pub fn forbidden(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::FORBIDDEN, "forbidden", detail)
    }

    pub fn internal(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", detail)
    }

    pub fn unavailable(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::SERVICE_UNAVAILABLE, "unavailable", detail)
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let mut response = (status, axum::Json(&self)).into_response();
        response.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/problem+json"),
        );
        if status == StatusCode::UNAUTHORIZED {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

impl From<crate::store::StoreError> for Problem {
    fn from(e: crate::store::StoreError) -> Self {
        match e {
            crate::store::StoreError::Conflict(detail) => return Problem::conflict(detail),
            crate::store::StoreError::Invalid { field, message } => {
                return Problem::invalid(field, message);
            }
            _ => {}
        }
        tracing::error!(error = %e, "storage error");
        Problem::unavailable(format!("the database did not answer: {e}"))
    }
}

/// The engine's errors as HTTP answers: a domain error says what is wrong, this says which status
/// and problem type a client gets for it.
impl From<crate::service::engine::EngineError> for Problem {
    fn from(e: crate::service::engine::EngineError) -> Self {
        use crate::service::engine::EngineError as E;
        match e {
            E::Store(e) => e.into(),
            E::InvalidPlan { field, message } => Problem::invalid(&field, message),
            E::InvalidCalibration(message) => Problem::invalid("calibration", message),
            E::InvalidReport(message) => Problem::invalid("surfacing", message),
            e @ E::TooCostly { .. } => Problem::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                "forecast-too-costly",
                e.to_string(),
            )
            .with_field("plan.time_step"),
            e @ E::NoMission(_) => Problem::not_found(e.to_string()),
            E::Conflict(detail) => Problem::conflict(detail),
            e @ E::ShuttingDown => Problem::unavailable(e.to_string()),
            E::Internal(detail) => Problem::internal(detail),
        }
    }
}

pub type ApiResult<T> = Result<T, Problem>;
