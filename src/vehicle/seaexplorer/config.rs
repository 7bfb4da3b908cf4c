//! The SeaExplorer's configuration (`config/seaexplorer.toml`): its description, hydrodynamics,
//! buoyancy engine, heading control, electrical draws, sensors and packs, read and checked
//! against the bounds a real glider keeps, and merged with a glider's own calibration.

use super::super::flight::{SteadyGlideModel, TableFlightModel};
use super::super::{BatteryPack, Sensor};
use serde::{Deserialize, Serialize};

/// The configuration shipped with glidepath (`config/seaexplorer.toml`).
pub const DEFAULT_CONFIG_TOML: &str = include_str!("../../../config/seaexplorer.toml");

/// A glider's mass in air, kg, is in (0, this): SeaExplorers weigh about 60 kg and the heaviest
/// gliders a few hundred; a tonne is a typo (or an attack), never a glider.
pub const MAX_MASS_IN_AIR_KG: f64 = 1000.0;

/// Every electrical draw, W, is below this: the pump, the largest, draws tens of watts, and a
/// glider's whole battery would not feed one kilowatt for a day.
pub const MAX_POWER_W: f64 = 1000.0;

/// General description of the vehicle (informative; the models below carry the numbers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleDescription {
    pub model: String,
    pub mass_in_air_kg: f64,
    pub hull_length_m: f64,
    pub hull_diameter_m: f64,
    pub depth_rating_m: f64,
}

/// Which flight model to use, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Hydrodynamics {
    SteadyGlide(SteadyGlideModel),
    Table(TableFlightModel),
}

/// The buoyancy engine: surface setting and how fast oil moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuoyancyEngine {
    /// Ballast at the surface (bladder full, mast out), cc.
    pub surface_ballast_cc: f64,
    /// I_d: flow while taking oil in to dive (valve), cc/s.
    pub descent_flow_ccps: f64,
    /// I_u: pump flow at the bottom turn-around, cc/s.
    pub ascent_flow_ccps: f64,
    /// I_s: pump flow near the surface, cc/s.
    pub surfacing_flow_ccps: f64,
    /// Time a 110 lasts beyond moving its oil (moving mass, settling), s.
    #[serde(default)]
    pub inflect_down_extra_s: f64,
    /// Time a 118 lasts beyond pumping its oil, s.
    #[serde(default)]
    pub inflect_up_extra_s: f64,
    /// Time a 115 lasts beyond pumping its oil (pitching nose down, mast out), s.
    #[serde(default)]
    pub surfacing_extra_s: f64,
    /// Pitch the glider dives at through its first inflection (110 at the surface), degrees:
    /// the moving mass goes forward before the oil is out, so it sinks nose-down, steeper than
    /// its glide. Without it, the first inflection sinks at the descent's pitch.
    #[serde(default)]
    pub first_inflection_pitch_deg: Option<f64>,
}

/// Heading control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingControl {
    pub turning_radius_m: f64,
    pub deadband_deg: f64,
}

/// Power of the vehicle's own systems.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationPowers {
    pub hotel_w: f64,
    pub valve_w: f64,
    /// Pump electrical power at the surface, W.
    pub pump_at_surface_w: f64,
    /// Growth of the pump's electrical power with depth, W per m (hydraulic work ∝ pressure).
    pub pump_per_depth_w_per_m: f64,
    pub moving_mass_w: f64,
    pub roll_w: f64,
    pub altimeter_w: f64,
    pub gps_iridium_w: f64,
}

/// Everything that defines a SeaExplorer for the simulator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeaExplorerConfig {
    pub vehicle: VehicleDescription,
    pub hydrodynamics: Hydrodynamics,
    pub buoyancy: BuoyancyEngine,
    pub heading: HeadingControl,
    pub power: NavigationPowers,
    pub battery_packs: Vec<BatteryPack>,
    pub sensors: Vec<Sensor>,
}

#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("vehicle configuration '{origin}' is not valid TOML for this schema: {message}")]
    Parse { origin: String, message: String },
    #[error("vehicle configuration '{origin}': {message}")]
    Invalid { origin: String, message: String },
    /// Overrides (JSON, e.g. a glider's calibration) that do not fit the schema.
    #[error("{origin} does not fit the vehicle configuration: {message}")]
    Overrides { origin: String, message: String },
}

impl SeaExplorerConfig {
    /// Parses and checks a configuration; `origin` names it in errors (a file path).
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let config: SeaExplorerConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        config.validate().map_err(|message| ConfigError::Invalid {
            origin: origin.to_string(),
            message,
        })?;
        Ok(config)
    }

    /// This configuration with `overrides` (a JSON object, e.g. a glider's own calibration)
    /// merged over it, checked like a file; errors name the overridden field.
    pub fn with_overrides(
        &self,
        overrides: &serde_json::Value,
        origin: &str,
    ) -> Result<Self, ConfigError> {
        fn merge(base: &mut serde_json::Value, over: &serde_json::Value) {
            match (base, over) {
                (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
                    for (k, v) in o {
                        merge(b.entry(k.clone()).or_insert(serde_json::Value::Null), v);
                    }
                }
                (b, o) => *b = o.clone(),
            }
        }
        let mut value = serde_json::to_value(self).map_err(|e| ConfigError::Overrides {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        merge(&mut value, overrides);
        let config: SeaExplorerConfig =
            serde_path_to_error::deserialize(value).map_err(|e| ConfigError::Overrides {
                origin: origin.to_string(),
                message: format!("{}: {}", e.path(), e.inner()),
            })?;
        config.validate().map_err(|message| ConfigError::Invalid {
            origin: origin.to_string(),
            message,
        })?;
        Ok(config)
    }

    fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("'{name}' must be positive, got {v}"))
            }
        };
        let non_negative = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("'{name}' must be zero or positive, got {v}"))
            }
        };
        let b = &self.buoyancy;
        positive("buoyancy.surface_ballast_cc", b.surface_ballast_cc)?;
        positive("buoyancy.descent_flow_ccps", b.descent_flow_ccps)?;
        positive("buoyancy.ascent_flow_ccps", b.ascent_flow_ccps)?;
        positive("buoyancy.surfacing_flow_ccps", b.surfacing_flow_ccps)?;
        non_negative("buoyancy.inflect_down_extra_s", b.inflect_down_extra_s)?;
        non_negative("buoyancy.inflect_up_extra_s", b.inflect_up_extra_s)?;
        non_negative("buoyancy.surfacing_extra_s", b.surfacing_extra_s)?;
        if let Some(p) = b.first_inflection_pitch_deg {
            if !(p.is_finite() && (5.0..=80.0).contains(&p)) {
                return Err(format!(
                    "'buoyancy.first_inflection_pitch_deg' must be 5 to 80 degrees, got {p}"
                ));
            }
        }
        for (name, v) in [
            ("buoyancy.inflect_down_extra_s", b.inflect_down_extra_s),
            ("buoyancy.inflect_up_extra_s", b.inflect_up_extra_s),
            ("buoyancy.surfacing_extra_s", b.surfacing_extra_s),
        ] {
            if v > 3600.0 {
                return Err(format!("'{name}' must be at most 3600 s, got {v}"));
            }
        }
        positive("vehicle.depth_rating_m", self.vehicle.depth_rating_m)?;
        let mass = self.vehicle.mass_in_air_kg;
        if !(mass.is_finite() && mass > 0.0 && mass < MAX_MASS_IN_AIR_KG) {
            return Err(format!(
                "'vehicle.mass_in_air_kg' must be in (0, {MAX_MASS_IN_AIR_KG}) kg, got {mass}"
            ));
        }
        let power = |name: &str, v: f64| {
            non_negative(name, v)?;
            if v < MAX_POWER_W {
                Ok(())
            } else {
                Err(format!("'{name}' must be below {MAX_POWER_W} W, got {v}"))
            }
        };
        positive("heading.turning_radius_m", self.heading.turning_radius_m)?;
        non_negative("heading.deadband_deg", self.heading.deadband_deg)?;
        let p = &self.power;
        for (name, v) in [
            ("power.hotel_w", p.hotel_w),
            ("power.valve_w", p.valve_w),
            ("power.pump_at_surface_w", p.pump_at_surface_w),
            ("power.moving_mass_w", p.moving_mass_w),
            ("power.roll_w", p.roll_w),
            ("power.altimeter_w", p.altimeter_w),
            ("power.gps_iridium_w", p.gps_iridium_w),
        ] {
            power(name, v)?;
        }
        // The pump at the depth rating is a power like the others.
        non_negative("power.pump_per_depth_w_per_m", p.pump_per_depth_w_per_m)?;
        power(
            "power.pump_per_depth_w_per_m × vehicle.depth_rating_m",
            p.pump_at_surface_w + p.pump_per_depth_w_per_m * self.vehicle.depth_rating_m,
        )?;
        match &self.hydrodynamics {
            Hydrodynamics::SteadyGlide(m) => {
                positive("hydrodynamics.water_density_kg_m3", m.water_density_kg_m3)?;
                positive("hydrodynamics.reference_area_m2", m.reference_area_m2)?;
                positive("hydrodynamics.drag_coefficient_0", m.drag_coefficient_0)?;
                non_negative(
                    "hydrodynamics.drag_coefficient_1_per_rad2",
                    m.drag_coefficient_1_per_rad2,
                )?;
                positive("hydrodynamics.lift_slope_per_rad", m.lift_slope_per_rad)?;
                positive("hydrodynamics.ballast_limit_cc", m.ballast_limit_cc)?;
                for (name, v) in [
                    ("hydrodynamics.trim_cc", m.trim_cc),
                    ("hydrodynamics.density_cc_per_kg_m3", m.density_cc_per_kg_m3),
                    ("hydrodynamics.depth_cc_per_m", m.depth_cc_per_m),
                ] {
                    if !v.is_finite() {
                        return Err(format!("'{name}' must be finite, got {v}"));
                    }
                }
                if m.trim_cc.abs() > m.ballast_limit_cc {
                    return Err(format!(
                        "'hydrodynamics.trim_cc' of {} cc is beyond the ±{} cc engine: no ballast could make the glider neutral",
                        m.trim_cc, m.ballast_limit_cc
                    ));
                }
                if !(0.0..=200.0).contains(&m.density_cc_per_kg_m3) {
                    return Err(format!(
                        "'hydrodynamics.density_cc_per_kg_m3' must be 0 to 200 (the hull volume in litres over ρ), got {}",
                        m.density_cc_per_kg_m3
                    ));
                }
                if m.depth_cc_per_m.abs() > 5.0 {
                    return Err(format!(
                        "'hydrodynamics.depth_cc_per_m' must be within ±5 cc/m, got {}",
                        m.depth_cc_per_m
                    ));
                }
            }
            Hydrodynamics::Table(t) => t.validate()?,
        }
        if self.battery_packs.is_empty() {
            return Err("at least one [[battery_packs]] entry is needed".into());
        }
        for pack in &self.battery_packs {
            positive(
                &format!("battery pack '{}' energy_wh", pack.name),
                pack.energy_wh,
            )?;
            if let Some(curve) = &pack.voltage_curve {
                curve
                    .validate()
                    .map_err(|m| format!("battery pack '{}' voltage_curve: {m}", pack.name))?;
            }
        }
        for sensor in &self.sensors {
            power(&format!("sensor '{}' power_w", sensor.name), sensor.power_w)?;
        }
        let mut names: Vec<String> = self
            .sensors
            .iter()
            .map(|s| s.name.to_ascii_lowercase())
            .collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("sensor '{}' is defined twice", w[0]));
        }
        Ok(())
    }
}
