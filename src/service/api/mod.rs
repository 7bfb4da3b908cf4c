//! The `/v1` resources. Each handler checks the caller's role, validates its input into the
//! core's types and answers JSON (errors as problem+json).

pub mod datasets;
pub mod gliders;
pub mod missions;
pub mod simulations;
pub mod surfacings;
pub mod telemetry;
pub mod tokens;

#[cfg(test)]
mod bodies_under_fuzzing;

use super::AppState;
use axum::Router;
use axum::routing::{get, post};

/// The `/v1` routes; telemetry files may be larger than other bodies (`telemetry_max_bytes`).
pub fn routes(telemetry_max_bytes: usize) -> Router<AppState> {
    Router::new()
        .route("/tokens", post(tokens::create).get(tokens::list))
        .route("/tokens/{id}", axum::routing::delete(tokens::revoke))
        .route("/gliders", post(gliders::register).get(gliders::list))
        .route("/gliders/{id}", get(gliders::get))
        .route(
            "/gliders/{id}/surfacings",
            post(surfacings::post).get(surfacings::list),
        )
        .route(
            "/gliders/{id}/telemetry",
            post(telemetry::post).layer(axum::extract::DefaultBodyLimit::max(telemetry_max_bytes)),
        )
        .route("/missions", post(missions::create).get(missions::list))
        .route("/missions/{id}", get(missions::get))
        .route("/missions/{id}/assign", post(missions::assign))
        .route("/missions/{id}/start", post(missions::start))
        .route("/missions/{id}/pause", post(missions::pause))
        .route("/missions/{id}/end", post(missions::end))
        .route("/missions/{id}/amendments", post(missions::amend))
        .route("/missions/{id}/plans", get(missions::plans))
        .route("/missions/{id}/plans/{version}", get(missions::plan))
        .route("/missions/{id}/events", get(missions::events))
        .route("/missions/{id}/forecast", get(missions::forecast))
        .route("/missions/{id}/forecasts", get(missions::forecasts))
        .route("/missions/{id}/track", get(missions::track))
        .route(
            "/simulations",
            post(simulations::create).get(simulations::list),
        )
        .route("/simulations/{id}", get(simulations::get))
        .route("/simulations/{id}/cancel", post(simulations::cancel))
        .route("/datasets", post(datasets::register).get(datasets::list))
        .route("/datasets/{id}", get(datasets::get))
        .route("/jobs", get(datasets::jobs))
}

/// Checks a latitude/longitude pair, naming the field.
pub(crate) fn check_position(
    lat_field: &str,
    lat_deg: f64,
    lon_field: &str,
    lon_deg: f64,
) -> Result<crate::geo::GeoPoint, super::problem::Problem> {
    use super::problem::Problem;
    if !(lat_deg.is_finite() && (-90.0..=90.0).contains(&lat_deg)) {
        return Err(Problem::invalid(
            lat_field,
            format!("latitude {lat_deg} is outside -90..90"),
        ));
    }
    if !(lon_deg.is_finite() && (-180.0..=360.0).contains(&lon_deg)) {
        return Err(Problem::invalid(
            lon_field,
            format!("longitude {lon_deg} is outside -180..360"),
        ));
    }
    Ok(crate::geo::GeoPoint::new(
        lat_deg,
        crate::geo::wrap_lon_deg(lon_deg),
    ))
}

/// Parses an RFC 3339 time into Unix seconds, naming the field.
pub(crate) fn parse_time(field: &str, text: &str) -> Result<f64, super::problem::Problem> {
    chrono::DateTime::parse_from_rfc3339(text)
        .map(|t| t.timestamp_micros() as f64 / 1e6)
        .map_err(|e| {
            super::problem::Problem::invalid(
                field,
                format!("`{text}` is not an RFC 3339 time (2026-06-01T12:00:00Z): {e}"),
            )
        })
}
