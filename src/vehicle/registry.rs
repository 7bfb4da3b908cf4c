//! Vehicle models by name: what a registered glider's `vehicle_model` turns into.
//!
//! The service stores a glider as a model name (`seaexplorer`) and a calibration (overrides of
//! the model's configuration, as JSON). Everything above the vehicle level needs only a
//! [`Vehicle`]; the [`VehicleRegistry`] is the one place that knows which models exist and how
//! each one takes its calibration, so that supporting another glider adds an entry here and
//! touches neither the service nor the mission loop.

use super::Vehicle;
use super::seaexplorer::SeaExplorer;
use std::sync::Arc;

/// One kind of vehicle: its name and how it is configured for one glider.
pub trait VehicleModel: Send + Sync {
    /// The name gliders are registered with, lower case (`seaexplorer`).
    fn name(&self) -> &'static str;

    /// The vehicle with a glider's calibration: a JSON object merged over the model's own
    /// configuration (an empty object or `null` is the model as configured). `origin` names the
    /// overrides in errors.
    fn configured(
        &self,
        overrides: &serde_json::Value,
        origin: &str,
    ) -> Result<Arc<dyn Vehicle>, String>;
}

/// The SeaExplorer, from its built-in configuration.
pub struct SeaExplorerModel {
    base: SeaExplorer,
}

impl Default for SeaExplorerModel {
    fn default() -> Self {
        Self {
            base: SeaExplorer::default_config(),
        }
    }
}

impl VehicleModel for SeaExplorerModel {
    fn name(&self) -> &'static str {
        "seaexplorer"
    }

    fn configured(
        &self,
        overrides: &serde_json::Value,
        origin: &str,
    ) -> Result<Arc<dyn Vehicle>, String> {
        if overrides.is_null() || overrides.as_object().is_some_and(|o| o.is_empty()) {
            return Ok(Arc::new(self.base.clone()));
        }
        let config = self
            .base
            .config()
            .with_overrides(overrides, origin)
            .map_err(|e| e.to_string())?;
        Ok(Arc::new(SeaExplorer::new(config)))
    }
}

/// Why no vehicle could be made for a glider.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VehicleError {
    #[error("unknown vehicle model `{model}` (known: {known})")]
    UnknownModel { model: String, known: String },
    #[error("{0}")]
    Calibration(String),
}

/// The vehicle models a program knows, by name.
pub struct VehicleRegistry {
    models: Vec<Arc<dyn VehicleModel>>,
}

impl Default for VehicleRegistry {
    /// The models glidepath carries: the SeaExplorer.
    fn default() -> Self {
        Self::new(vec![Arc::new(SeaExplorerModel::default())])
    }
}

impl VehicleRegistry {
    pub fn new(models: Vec<Arc<dyn VehicleModel>>) -> Self {
        Self { models }
    }

    /// The model of this name, ignoring ASCII case.
    pub fn model(&self, name: &str) -> Result<&dyn VehicleModel, VehicleError> {
        self.models
            .iter()
            .find(|m| m.name().eq_ignore_ascii_case(name))
            .map(|m| m.as_ref())
            .ok_or_else(|| VehicleError::UnknownModel {
                model: name.to_string(),
                known: self.names().join(", "),
            })
    }

    /// The names of the models, in registration order.
    pub fn names(&self) -> Vec<&'static str> {
        self.models.iter().map(|m| m.name()).collect()
    }

    /// The vehicle of a glider of model `name` with its calibration `overrides`.
    pub fn vehicle(
        &self,
        name: &str,
        overrides: &serde_json::Value,
        origin: &str,
    ) -> Result<Arc<dyn Vehicle>, VehicleError> {
        self.model(name)?
            .configured(overrides, origin)
            .map_err(VehicleError::Calibration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_are_found_by_name_in_any_case() {
        let registry = VehicleRegistry::default();
        assert_eq!(registry.names(), ["seaexplorer"]);
        let v = registry
            .vehicle("SeaExplorer", &serde_json::json!({}), "test")
            .unwrap();
        assert_eq!(v.model_name(), SeaExplorer::default_config().model_name());
        let e = registry
            .vehicle("slocum", &serde_json::Value::Null, "test")
            .err()
            .unwrap();
        assert_eq!(
            e.to_string(),
            "unknown vehicle model `slocum` (known: seaexplorer)"
        );
    }

    #[test]
    fn a_calibration_changes_the_vehicle_and_a_bad_one_is_named() {
        let registry = VehicleRegistry::default();
        let base = registry
            .vehicle("seaexplorer", &serde_json::Value::Null, "t")
            .unwrap();
        let heavy = registry
            .vehicle(
                "seaexplorer",
                &serde_json::json!({"hydrodynamics": {"drag_coefficient_0": 0.6}}),
                "glider X calibration",
            )
            .unwrap();
        let glide = |v: &Arc<dyn Vehicle>| {
            v.steady_flight(
                20.0,
                crate::vehicle::GlideDirection::Descent,
                crate::vehicle::VerticalTarget::VerticalSpeed { mps: 0.15 },
            )
            .expect("a 0.15 m/s descent at 20° is flyable")
        };
        let (light, draggy) = (glide(&base), glide(&heavy));
        // The same vertical speed through more drag needs more buoyancy.
        assert!(
            draggy.ballast_cc.abs() > light.ballast_cc.abs(),
            "{draggy:?} against {light:?}"
        );
        let e = registry
            .vehicle(
                "seaexplorer",
                &serde_json::json!({"hydrodynamics": {"no_such_term": 1}}),
                "glider X calibration",
            )
            .err()
            .unwrap();
        assert!(e.to_string().contains("glider X calibration"), "{e}");
    }
}
