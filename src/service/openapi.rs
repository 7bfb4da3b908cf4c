//! The OpenAPI document, generated from the handlers' annotations (utoipa) as the router
//! registers them ([`super::api::routes`]): the document's description, tags and security are
//! here, its paths are the routes'. `openapi.yaml` at the repository root is this document; a
//! test fails when they differ.

use utoipa::OpenApi;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "glidepath supervision service",
        description = "Surfacings in, headings to steer and mission forecasts out. Every /v1 endpoint needs `Authorization: Bearer <token>`; errors are application/problem+json.",
        license(name = "Apache-2.0")
    ),
    modifiers(&BearerAuth),
    tags(
        (name = "surfacings", description = "What gliders report, and the answers"),
        (name = "forecasts", description = "Forecasts of the rest of a mission"),
        (name = "missions", description = "Plans and their life cycle"),
        (name = "gliders", description = "Registered vehicles"),
        (name = "simulations", description = "Ad hoc runs as background jobs"),
        (name = "plannings", description = "Cost matrices, coverage tours and routes flown with the simulator, in blocks shared by the servers"),
        (name = "datasets", description = "Current forecasts and bathymetry; background jobs"),
        (name = "tokens", description = "API tokens (admin)"),
    )
)]
pub struct ApiDoc;

struct BearerAuth;

impl utoipa::Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

/// The whole document: this description with the routes' paths.
pub fn document() -> utoipa::openapi::OpenApi {
    super::api::routes(0).split_for_parts().1
}

/// The document as YAML, as served at `/openapi.yaml` and checked in at the root.
pub fn yaml() -> String {
    static YAML: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    YAML.get_or_init(|| {
        document()
            .to_yaml()
            .unwrap_or_else(|e| format!("# cannot render the OpenAPI document: {e}\n"))
    })
    .clone()
}

/// The document as JSON, for tools and tests that walk it.
pub fn json() -> serde_json::Value {
    serde_json::to_value(document()).unwrap_or_default()
}

/// Plan parts that amendments carry as JSON in the CLI's plan schema: named components (not
/// inline objects) so that a generated client has one model for each.
macro_rules! plan_part {
    ($name:ident, $description:literal) => {
        pub struct $name;

        impl utoipa::PartialSchema for $name {
            fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
                utoipa::openapi::ObjectBuilder::new()
                    .description(Some($description))
                    .into()
            }
        }

        impl utoipa::ToSchema for $name {
            fn name() -> std::borrow::Cow<'static, str> {
                stringify!($name).into()
            }
        }
    };
}

plan_part!(
    PlanWaypoint,
    "A waypoint in the plan schema: `name`, `lat_deg`, `lon_deg`, `validation_distance_m`."
);
plan_part!(
    PlanNavigationProfile,
    "A navigation profile in the plan schema (`navigation_profiles[]`)."
);
plan_part!(
    PlanPayloadProfile,
    "A payload profile in the plan schema (`payload_profiles[]`)."
);
