//! A mission's plan: the plan a request carries (JSON, TOML or a SeaExplorer `.msn` converted to
//! the CLI's schema), its versions, and the amendments that make new ones while it is flown.
//!
//! The rules of an amendment are the library's ([`crate::mission::amendments`]); this module
//! carries them over HTTP, checks the amended plan against the glider and the seabed, and
//! stores it as a new version, keeping every previous one.

use super::forecasts::ForecastView;
use super::gliders::named_glider;
use super::missions::{MissionView, find_mission, mission_view};
use crate::mission::plan::{NavigationProfile, PayloadProfile, Waypoint};
use crate::mission::seaexplorer::msn::{MsnError, MsnOptions, MsnPlan, read_msn};
use crate::mission::{MissionPlan, MissionStatus, PlanFormat};
use crate::service::AppState;
use crate::service::auth::Caller;
use crate::service::engine::resolve_plan;
use crate::service::extract::{JsonBody, PathId};
use crate::service::problem::{ApiResult, Problem};
use crate::store::missions::PlanVersionRow;
use crate::store::{from_json, to_json};
use axum::Json;
use axum::extract::State;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// What a SeaExplorer `.msn` does not hold. The payload is the altimeter and radio only; a
/// mission can add sensors later with an `add_payload_profile` and `set_profiles` amendment.
#[derive(Debug, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MsnPlanOptions {
    /// Launch position (required: a `.msn` has none).
    pub start: Option<LaunchPosition>,
    /// Launch time, RFC 3339 (default: now).
    pub start_time: Option<chrono::DateTime<chrono::Utc>>,
    /// Battery pack of the vehicle configuration (default: the glider's, else the first of the
    /// configuration). A glider with a pack of its own flies that one, as with every plan.
    pub battery_pack: Option<String>,
    /// Validation distance of every waypoint, m (default 500).
    pub validation_distance_m: Option<f64>,
    /// Time at the surface after each dive, s (default 600).
    pub surface_time_s: Option<f64>,
}

/// A position in degrees.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LaunchPosition {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct PlanVersionView {
    pub version: i64,
    #[schema(value_type = Object)]
    pub plan: serde_json::Value,
    /// What changed from the previous version (absent for the first).
    #[schema(value_type = Object)]
    pub amendment: Option<serde_json::Value>,
    pub author: String,
    pub created_at: String,
}

// The wire form of `mission::amendments::Amendment`, which holds the rules; this one carries the
// OpenAPI schema (its doc comment is the schema's description).
/// One change to a plan. Only segments not yet flown may change.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(tag = "op", rename_all = "snake_case", deny_unknown_fields)]
pub enum Amendment {
    /// A new waypoint before the target of `segment`: that segment now ends at it and a new one
    /// goes on to the old target with the same profiles.
    InsertWaypoint {
        segment: usize,
        #[schema(value_type = crate::service::openapi::PlanWaypoint)]
        waypoint: Waypoint,
    },
    /// Skips the target of `segment`: the glider heads straight for the one after it.
    SkipWaypoint { segment: usize },
    /// From `from_segment` on, fly these profiles (either or both).
    SetProfiles {
        from_segment: usize,
        navigation_profile: Option<String>,
        payload_profile: Option<String>,
    },
    /// Adds (or replaces, by name) a navigation profile.
    AddNavigationProfile {
        #[schema(value_type = crate::service::openapi::PlanNavigationProfile)]
        profile: NavigationProfile,
    },
    /// Adds (or replaces, by name) a payload profile.
    AddPayloadProfile {
        #[schema(value_type = crate::service::openapi::PlanPayloadProfile)]
        profile: PayloadProfile,
    },
}

impl From<Amendment> for crate::mission::amendments::Amendment {
    fn from(a: Amendment) -> Self {
        use crate::mission::amendments::Amendment as Domain;
        match a {
            Amendment::InsertWaypoint { segment, waypoint } => {
                Domain::InsertWaypoint { segment, waypoint }
            }
            Amendment::SkipWaypoint { segment } => Domain::SkipWaypoint { segment },
            Amendment::SetProfiles {
                from_segment,
                navigation_profile,
                payload_profile,
            } => Domain::SetProfiles {
                from_segment,
                navigation_profile,
                payload_profile,
            },
            Amendment::AddNavigationProfile { profile } => Domain::AddNavigationProfile { profile },
            Amendment::AddPayloadProfile { profile } => Domain::AddPayloadProfile { profile },
        }
    }
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AmendmentRequest {
    /// Why (kept with the new version).
    pub reason: Option<String>,
    pub operations: Vec<Amendment>,
}

#[derive(Debug, Serialize, Deserialize, ToSchema)]
pub struct AmendmentResult {
    pub mission: MissionView,
    /// Waypoints of the amended plan that no bathymetry dataset covers, so that were not
    /// checked against the seabed (land, too shallow), as `waypoints[i] (name)`.
    #[serde(default)]
    pub unchecked_waypoints: Vec<String>,
    /// The forecast with the new plan (for a mission being flown).
    pub forecast: Option<ForecastView>,
}

/// Reads a plan given as a JSON object or TOML text, naming the field at fault.
pub(crate) fn read_plan(
    plan: Option<serde_json::Value>,
    plan_toml: Option<String>,
) -> ApiResult<MissionPlan> {
    match (plan, plan_toml) {
        (Some(v), None) => {
            let text =
                serde_json::to_string(&v).map_err(|e| Problem::invalid("plan", e.to_string()))?;
            MissionPlan::parse(&text, PlanFormat::Json, "plan")
                .map_err(|e| Problem::invalid(&format!("plan.{}", e.field), e.message.clone()))
        }
        (None, Some(t)) => MissionPlan::parse(&t, PlanFormat::Toml, "plan_toml")
            .map_err(|e| Problem::invalid(&format!("plan_toml.{}", e.field), e.message.clone())),
        _ => Err(Problem::invalid(
            "plan",
            "give exactly one of `plan` (JSON) and `plan_toml`",
        )),
    }
}

/// Reads a SeaExplorer `.msn` (`plan_msn`) with its options into a plan, naming `plan_msn` (with
/// the line) or `msn_options.<field>` at fault. The pack defaults to the glider's, else the
/// vehicle's first.
pub(crate) fn read_msn_plan(
    text: &str,
    options: MsnPlanOptions,
    glider: Option<&crate::store::gliders::GliderRow>,
    vehicle: &dyn crate::vehicle::Vehicle,
) -> ApiResult<MsnPlan> {
    let start = options.start.ok_or_else(|| {
        Problem::invalid(
            "msn_options.start",
            "a .msn has no launch position: give msn_options.start = {lat_deg, lon_deg}",
        )
    })?;
    let packs: Vec<&str> = vehicle
        .battery_packs()
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    let battery_pack = match options.battery_pack {
        Some(p) if packs.contains(&p.as_str()) => p,
        Some(p) => {
            return Err(Problem::invalid(
                "msn_options.battery_pack",
                format!(
                    "unknown pack `{p}`; the {} has {}",
                    vehicle.model_name(),
                    packs.join(", ")
                ),
            ));
        }
        None => match glider.and_then(|g| g.battery_pack.clone()) {
            Some(p) => p,
            None => packs
                .first()
                .map(|p| p.to_string())
                .ok_or_else(|| Problem::invalid("msn_options.battery_pack", "give a pack"))?,
        },
    };
    let mut msn = MsnOptions::new(
        options.start_time.unwrap_or_else(chrono::Utc::now),
        crate::geo::GeoPoint::new(start.lat_deg, start.lon_deg),
        battery_pack,
    );
    if let Some(d) = options.validation_distance_m {
        msn.validation_distance_m = d;
    }
    msn.surface_time_s = options.surface_time_s;
    read_msn(text, "plan_msn", &msn).map_err(|e| match e {
        MsnError::Line { line, message, .. } => {
            Problem::invalid("plan_msn", format!("line {line}: {message}"))
        }
        MsnError::File { message, .. } => Problem::invalid("plan_msn", message),
        MsnError::Option {
            option, message, ..
        } => Problem::invalid(&format!("msn_options.{option}"), message),
    })
}

/// A validation error of a plan converted from `plan_msn`, pointed back at the request: the
/// options it came from, or the `.msn` line.
pub(crate) fn msn_problem(problem: Problem, read: &MsnPlan) -> Problem {
    let Some(field) = problem
        .field
        .as_deref()
        .and_then(|f| f.strip_prefix("plan."))
        .map(str::to_string)
    else {
        return problem;
    };
    let option = match field.as_str() {
        "start" => Some("msn_options.start"),
        "battery_pack" => Some("msn_options.battery_pack"),
        f if f.ends_with(".validation_distance_m") => Some("msn_options.validation_distance_m"),
        f if f.ends_with(".surface_time_s") => Some("msn_options.surface_time_s"),
        _ => None,
    };
    if let Some(option) = option {
        return Problem::invalid(option, problem.detail);
    }
    let detail = match read.source_line(&field) {
        Some(line) => format!(
            "line {line} ({field} of the converted plan): {}",
            problem.detail
        ),
        None => format!("{field} of the converted plan: {}", problem.detail),
    };
    Problem::invalid("plan_msn", detail)
}

/// A request's plan (JSON or TOML) and glider, checked against each other.
pub(crate) async fn checked_plan(
    state: &AppState,
    plan: Option<serde_json::Value>,
    plan_toml: Option<String>,
    glider: Option<&str>,
) -> ApiResult<(MissionPlan, Option<crate::store::gliders::GliderRow>)> {
    let plan = read_plan(plan, plan_toml)?;
    let glider = named_glider(state, "glider", glider).await?;
    let vehicle = state.engine.vehicle_for(glider.as_ref())?;
    resolve_plan(&plan, glider.as_ref(), vehicle.as_ref())?;
    Ok((plan, glider))
}

#[utoipa::path(post, path = "/v1/missions/{id}/amendments", operation_id = "amend_mission", tag = "missions",
    request_body = AmendmentRequest, security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "The new plan version (and forecast)", body = AmendmentResult),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem),
        (status = 409, description = "The mission ended, or changed meanwhile", body = Problem),
        (status = 422, description = "An operation is invalid, naming it", body = Problem)))]
pub async fn amend(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
    JsonBody(body): JsonBody<AmendmentRequest>,
) -> ApiResult<Json<AmendmentResult>> {
    caller.require_pilot()?;
    if body.operations.is_empty() {
        return Err(Problem::invalid("operations", "no operations"));
    }
    let m = find_mission(&state, &id).await?;
    if m.status() == MissionStatus::Ended {
        return Err(Problem::conflict(format!("mission {id} has ended")));
    }
    let ctx = state.mission_context(m.clone()).await?;
    let flown = state
        .latest_forecast(&id)
        .await?
        .map_or(0, |f| f.model().segment);
    let operations: Vec<crate::mission::amendments::Amendment> =
        body.operations.iter().cloned().map(Into::into).collect();
    let amended = crate::mission::amendments::apply_amendments(&ctx.plan, &operations, flown)
        .map_err(|e| Problem::invalid(&e.path(), e.message))?;
    let (_, resolved) = resolve_plan(&amended, ctx.glider.as_ref(), ctx.vehicle.as_ref())?;
    let unchecked_waypoints = checked_against_seabed(&state, &resolved).await?;
    let record = serde_json::json!({
        "reason": body.reason,
        "operations": body.operations,
        "from_version": m.plan_version,
    });
    let version = state
        .store
        .amend_mission(
            &id,
            m.revision,
            &to_json(&amended),
            &record.to_string(),
            &caller.author(),
            &crate::service::now_rfc3339(),
        )
        .await?;
    if version.is_none() {
        return Err(Problem::conflict(format!(
            "mission {id} changed while this amendment was checked; try again"
        )));
    }
    let forecast = state
        .replan(&id, "amendment", None)
        .await?
        .map(|f| ForecastView::of(&f));
    let m = find_mission(&state, &id).await?;
    Ok(Json(AmendmentResult {
        mission: mission_view(&state, m).await?,
        unchecked_waypoints,
        forecast,
    }))
}

/// Checks an amended plan's waypoints against the bathymetry datasets covering each (the
/// library's rule, as the CLI applies it); returns the waypoints none covers.
async fn checked_against_seabed(
    state: &AppState,
    resolved: &crate::mission::ResolvedPlan,
) -> ApiResult<Vec<String>> {
    let now_s = chrono::Utc::now().timestamp() as f64;
    let mut soundings = Vec::with_capacity(resolved.waypoints.len());
    for &(position, _) in &resolved.waypoints {
        soundings.push(state.sounding(now_s, position).await?);
    }
    let unchecked = crate::mission::seabed::check_waypoint_soundings(resolved, "plan", |i, _| {
        soundings[i].clone()
    })
    .map_err(|e| Problem::invalid(&format!("plan.{}", e.field), e.message))?;
    Ok(unchecked
        .into_iter()
        .map(|i| format!("waypoints[{i}] ({})", resolved.waypoint_names[i]))
        .collect())
}

#[utoipa::path(get, path = "/v1/missions/{id}/plans", operation_id = "list_mission_plans", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id")),
    responses((status = 200, description = "Every version of the plan, oldest first", body = [PlanVersionView]),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission", body = Problem)))]
pub async fn plans(
    State(state): State<AppState>,
    caller: Caller,
    PathId(id): PathId,
) -> ApiResult<Json<Vec<PlanVersionView>>> {
    caller.require_pilot()?;
    find_mission(&state, &id).await?;
    let rows = state.store.plan_versions(&id).await?;
    Ok(Json(rows.iter().map(plan_view).collect::<ApiResult<_>>()?))
}

fn plan_view(r: &PlanVersionRow) -> ApiResult<PlanVersionView> {
    Ok(PlanVersionView {
        version: r.version,
        plan: from_json("mission plan", &r.plan)?,
        amendment: r
            .amendment
            .as_deref()
            .map(|a| from_json("amendment", a))
            .transpose()?,
        author: r.author.clone(),
        created_at: r.created_at.clone(),
    })
}

#[utoipa::path(get, path = "/v1/missions/{id}/plans/{version}", operation_id = "get_mission_plan", tag = "missions", security(("bearer" = [])),
    params(("id" = String, Path, description = "Mission id"), ("version" = i64, Path, description = "Plan version (1 is the original)")),
    responses((status = 200, description = "That version", body = PlanVersionView),
        (status = 401, description = "No or unknown token", body = Problem),
        (status = 403, description = "An ingest token", body = Problem),
        (status = 404, description = "No such mission or version", body = Problem)))]
pub async fn plan(
    State(state): State<AppState>,
    caller: Caller,
    axum::extract::Path((id, version)): axum::extract::Path<(String, String)>,
) -> ApiResult<Json<PlanVersionView>> {
    caller.require_pilot()?;
    let version: i64 = version
        .parse()
        .map_err(|_| Problem::not_found(format!("plan version `{version}` is not a number")))?;
    let row = state
        .store
        .plan_version(&id, version)
        .await?
        .ok_or_else(|| Problem::not_found(format!("mission {id} has no plan version {version}")))?;
    Ok(Json(plan_view(&row)?))
}
