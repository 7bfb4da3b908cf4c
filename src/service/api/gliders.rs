//! `/v1/gliders`: registering a glider (model, pack, sensors, calibration overrides).

use crate::names::{MAX_GLIDER_NAME_CHARS, checked_glider_name, checked_name};
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use crate::store::gliders::GliderRow;
use crate::store::{from_json, new_id, to_json};
use axum::Json;
use axum::extract::State;
use axum::http::StatusCode;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "SEA041", "serial": "SEA041", "vehicle_model": "seaexplorer",
    "battery_pack": "li-ion-standard", "sensors": ["GPCTD"],
    "calibration": {"hydrodynamics": {"drag_coefficient_0": 0.3}}}))]
pub struct NewGlider {
    /// Unique name, e.g. `SEA041`; surfacings may address the glider by it.
    pub name: String,
    pub serial: Option<String>,
    /// Only `seaexplorer` for now.
    #[serde(default = "default_model")]
    pub vehicle_model: String,
    /// Battery pack fitted (a name from the vehicle configuration); missions use it.
    pub battery_pack: Option<String>,
    /// Sensors fitted; mission payloads may only use these (empty: any).
    #[serde(default)]
    pub sensors: Vec<String>,
    /// Overrides merged over the vehicle configuration (`config/seaexplorer.toml` as JSON),
    /// e.g. `{"hydrodynamics": {"drag_coefficient_0": 0.3}}`.
    #[serde(default)]
    #[schema(value_type = Object)]
    pub calibration: serde_json::Value,
}

fn default_model() -> String {
    "seaexplorer".into()
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct GliderView {
    pub id: String,
    pub name: String,
    pub serial: Option<String>,
    pub vehicle_model: String,
    pub battery_pack: Option<String>,
    pub sensors: Vec<String>,
    #[schema(value_type = Object)]
    pub calibration: serde_json::Value,
    pub created_at: String,
}

impl GliderView {
    pub fn from_row(g: GliderRow) -> ApiResult<Self> {
        Ok(Self {
            sensors: from_json("glider sensors", &g.sensors)?,
            calibration: from_json("glider calibration", &g.calibration)?,
            id: g.id,
            name: g.name,
            serial: g.serial,
            vehicle_model: g.vehicle_model,
            battery_pack: g.battery_pack,
            created_at: g.created_at,
        })
    }
}

#[utoipa::path(post, path = "/v1/gliders", operation_id = "register_glider", tag = "gliders", request_body = NewGlider,
    security(("bearer" = [])),
    responses((status = 201, description = "Registered", body = GliderView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "Not an admin token", body = Problem),
        (status = 409, description = "The name is taken", body = Problem),
        (status = 422, description = "Invalid field", body = Problem)))]
pub async fn register(
    State(state): State<AppState>,
    caller: Caller,
    JsonBody(body): JsonBody<NewGlider>,
) -> ApiResult<(StatusCode, Json<GliderView>)> {
    caller.require_admin()?;
    let name = checked_glider_name(&body.name).map_err(|e| Problem::invalid("name", e.message))?;
    let serial = body
        .serial
        .as_deref()
        .map(|s| checked_name(s, MAX_GLIDER_NAME_CHARS))
        .transpose()
        .map_err(|e| Problem::invalid("serial", e.message))?;
    let model = state
        .engine
        .vehicles()
        .model(&body.vehicle_model)
        .map_err(|e| Problem::invalid("vehicle_model", e.to_string()))?
        .name();
    if !(body.calibration.is_null() || body.calibration.is_object()) {
        return Err(Problem::invalid("calibration", "must be a JSON object"));
    }
    let calibration = if body.calibration.is_null() {
        serde_json::json!({})
    } else {
        body.calibration
    };
    let row = GliderRow {
        id: new_id(),
        name: name.clone(),
        serial,
        vehicle_model: model.into(),
        battery_pack: body.battery_pack,
        sensors: to_json(&body.sensors),
        calibration: to_json(&calibration),
        created_at: crate::service::now_rfc3339(),
    };
    // The configuration, pack and sensors must make a vehicle.
    let vehicle = state.engine.vehicle_for(Some(&row))?;
    if let Some(pack) = &row.battery_pack {
        if vehicle.battery_pack(pack).is_none() {
            let known: Vec<&str> = vehicle
                .battery_packs()
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            return Err(Problem::invalid(
                "battery_pack",
                format!(
                    "unknown battery pack `{pack}` (known: {})",
                    known.join(", ")
                ),
            ));
        }
    }
    for (i, s) in body.sensors.iter().enumerate() {
        if vehicle.sensor(s).is_none() {
            return Err(Problem::invalid(
                &format!("sensors[{i}]"),
                format!("unknown sensor `{s}`"),
            ));
        }
    }
    if !state.store.insert_glider(&row).await? {
        return Err(Problem::conflict(format!(
            "a glider named `{name}` is already registered"
        )));
    }
    tracing::Span::current().record("glider", row.id.as_str());
    Ok((StatusCode::CREATED, Json(GliderView::from_row(row)?)))
}

#[utoipa::path(get, path = "/v1/gliders", operation_id = "list_gliders", tag = "gliders", security(("bearer" = [])),
    responses((status = 200, description = "Every glider", body = [GliderView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem)))]
pub async fn list(
    State(state): State<AppState>,
    caller: Caller,
) -> ApiResult<Json<Vec<GliderView>>> {
    caller.require_pilot()?;
    let rows = state.store.list_gliders().await?;
    Ok(Json(
        rows.into_iter()
            .map(GliderView::from_row)
            .collect::<ApiResult<_>>()?,
    ))
}

#[utoipa::path(get, path = "/v1/gliders/{id}", operation_id = "get_glider", tag = "gliders", security(("bearer" = [])),
    params(("id" = String, Path, description = "Glider id or name")),
    responses((status = 200, description = "The glider", body = GliderView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such glider", body = Problem)))]
pub async fn get(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<GliderView>> {
    caller.require_pilot()?;
    let g = state
        .store
        .glider(&id)
        .await?
        .ok_or_else(|| Problem::not_found(format!("no glider `{id}`")))?;
    Ok(Json(GliderView::from_row(g)?))
}

/// The glider a request names (id or name) in `field`, if it names one.
pub(crate) async fn named_glider(
    state: &AppState,
    field: &str,
    glider: Option<&str>,
) -> ApiResult<Option<GliderRow>> {
    match glider {
        Some(g) => {
            Ok(Some(state.store.glider(g).await?.ok_or_else(|| {
                Problem::invalid(field, format!("no glider `{g}`"))
            })?))
        }
        None => Ok(None),
    }
}
