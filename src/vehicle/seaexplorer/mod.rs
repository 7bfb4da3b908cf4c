//! The Alseamar SeaExplorer: a wingless glider with an oil-bladder buoyancy engine and a moving
//! battery for pitch. Its parameters live in `config/seaexplorer.toml`, which is compiled in as
//! the default and can be replaced by a file of the same schema.

pub mod calibration;
mod config;

pub use config::{
    BuoyancyEngine, ConfigError, DEFAULT_CONFIG_TOML, HeadingControl, Hydrodynamics,
    MAX_MASS_IN_AIR_KG, MAX_POWER_W, NavigationPowers, SeaExplorerConfig, VehicleDescription,
};
pub mod formats;
pub mod logs;
pub mod saw;
pub mod telemetry;

use super::flight::{
    FlightError, FlightModel, FlightSolution, GlideDirection, SteadyGlideModel, VerticalTarget,
};
use super::{
    Activity, BatteryPack, BuoyancyTerms, NavigationPower, Phase, Sensor, TransitionDurations,
    Vehicle,
};

/// A SeaExplorer glider.
#[derive(Debug, Clone)]
pub struct SeaExplorer {
    config: SeaExplorerConfig,
}

impl SeaExplorer {
    pub fn new(config: SeaExplorerConfig) -> Self {
        Self { config }
    }

    /// The SeaExplorer as shipped in `config/seaexplorer.toml`.
    pub fn default_config() -> Self {
        Self::new(
            SeaExplorerConfig::from_toml(DEFAULT_CONFIG_TOML, "config/seaexplorer.toml")
                .expect("the built-in SeaExplorer configuration is valid (checked by tests)"),
        )
    }

    pub fn config(&self) -> &SeaExplorerConfig {
        &self.config
    }

    fn flight_model(&self) -> &dyn FlightModel {
        match &self.config.hydrodynamics {
            Hydrodynamics::SteadyGlide(m) => m,
            Hydrodynamics::Table(t) => t,
        }
    }
}

impl Vehicle for SeaExplorer {
    fn model_name(&self) -> &str {
        &self.config.vehicle.model
    }

    fn steady_flight(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError> {
        self.flight_model().solve(pitch_deg, direction, target)
    }

    fn logged_glide_solution(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        vertical_speed_mps: f64,
    ) -> Option<FlightSolution> {
        let target = VerticalTarget::VerticalSpeed {
            mps: vertical_speed_mps,
        };
        match &self.config.hydrodynamics {
            Hydrodynamics::SteadyGlide(m) => SteadyGlideModel {
                ballast_limit_cc: f64::INFINITY,
                trim_cc: 0.0,
                ..*m
            }
            .solve(pitch_deg, direction, target)
            .ok(),
            Hydrodynamics::Table(t) => t.solve(pitch_deg, direction, target).ok(),
        }
    }

    fn transitions(
        &self,
        descent: &FlightSolution,
        ascent: &FlightSolution,
    ) -> TransitionDurations {
        let b = &self.config.buoyancy;
        let (dive, climb, surface) = (descent.ballast_cc, ascent.ballast_cc, b.surface_ballast_cc);
        let down_surface = (surface - dive).max(0.0) / b.descent_flow_ccps;
        let down_top = (climb - dive).max(0.0) / b.descent_flow_ccps;
        let up = (climb - dive).max(0.0) / b.ascent_flow_ccps;
        let surfacing_pump_s = (surface - climb).max(0.0) / b.surfacing_flow_ccps;
        TransitionDurations {
            inflect_down_at_surface_s: down_surface + b.inflect_down_extra_s,
            inflect_down_at_surface_pump_s: down_surface,
            inflect_down_at_top_s: down_top + b.inflect_down_extra_s,
            inflect_down_at_top_pump_s: down_top,
            inflect_up_s: up + b.inflect_up_extra_s,
            inflect_up_pump_s: up,
            surfacing_pump_s,
            surfacing_s: surfacing_pump_s + b.surfacing_extra_s,
            surface_ballast_cc: surface,
            first_inflection_pitch_deg: b.first_inflection_pitch_deg,
        }
    }

    fn buoyancy_terms(&self) -> BuoyancyTerms {
        match &self.config.hydrodynamics {
            Hydrodynamics::SteadyGlide(m) => m.buoyancy_terms(),
            Hydrodynamics::Table(_) => BuoyancyTerms::default(),
        }
    }

    fn turning_radius_m(&self) -> f64 {
        self.config.heading.turning_radius_m
    }

    fn heading_deadband_deg(&self) -> f64 {
        self.config.heading.deadband_deg
    }

    fn depth_rating_m(&self) -> f64 {
        self.config.vehicle.depth_rating_m
    }

    fn navigation_power(&self, a: &Activity) -> NavigationPower {
        let p = &self.config.power;
        let transition = matches!(
            a.phase,
            Phase::InflectDown | Phase::InflectUp | Phase::Surfacing
        );
        let buoyancy_w = match (a.pumping, a.phase) {
            (false, _) => 0.0,
            (true, Phase::InflectDown) => p.valve_w,
            (true, _) => p.pump_at_surface_w + p.pump_per_depth_w_per_m * a.depth_m.max(0.0),
        };
        NavigationPower {
            hotel_w: p.hotel_w,
            buoyancy_w,
            // The moving mass shifts during the inflections; in 115 while the bladder fills.
            moving_mass_w: if transition && (a.pumping || a.phase != Phase::Surfacing) {
                p.moving_mass_w
            } else {
                0.0
            },
            roll_w: if a.turning && matches!(a.phase, Phase::Descent | Phase::Ascent) {
                p.roll_w
            } else {
                0.0
            },
            altimeter_w: if a.altimeter_on && a.phase.is_diving() {
                p.altimeter_w
            } else {
                0.0
            },
            communication_w: if a.radio_on && a.phase == Phase::Surface {
                p.gps_iridium_w
            } else {
                0.0
            },
        }
    }

    fn sensors(&self) -> &[Sensor] {
        &self.config.sensors
    }

    fn battery_packs(&self) -> &[BatteryPack] {
        &self.config.battery_packs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_configuration_is_valid_and_complete() {
        let g = SeaExplorer::default_config();
        assert!(g.sensors().len() >= 18, "{} sensors", g.sensors().len());
        assert!(g.battery_packs().len() >= 4);
        for name in ["FLBBCD", "GPCTD", "Legato", "Rinko"] {
            assert!(g.sensor(name).is_some(), "missing {name}");
        }
        for s in g.sensors() {
            assert!(!s.source.is_empty(), "sensor {} has no source", s.name);
        }
        for p in g.battery_packs() {
            assert!(!p.source.is_empty(), "pack {} has no source", p.name);
        }
    }

    #[test]
    fn impossible_masses_and_powers_are_refused_naming_the_field() {
        let base = SeaExplorer::default_config();
        for (overrides, field) in [
            (
                serde_json::json!({"vehicle": {"mass_in_air_kg": -5.0}}),
                "vehicle.mass_in_air_kg",
            ),
            (
                serde_json::json!({"vehicle": {"mass_in_air_kg": 0.0}}),
                "vehicle.mass_in_air_kg",
            ),
            (
                serde_json::json!({"vehicle": {"mass_in_air_kg": 1e6}}),
                "vehicle.mass_in_air_kg",
            ),
            (
                serde_json::json!({"power": {"hotel_w": 1e308}}),
                "power.hotel_w",
            ),
            (
                serde_json::json!({"power": {"gps_iridium_w": 1000.0}}),
                "power.gps_iridium_w",
            ),
            (
                serde_json::json!({"power": {"pump_per_depth_w_per_m": 2.0}}),
                "pump_per_depth_w_per_m",
            ),
        ] {
            let e = base
                .config()
                .with_overrides(&overrides, "test")
                .expect_err(&overrides.to_string())
                .to_string();
            assert!(e.contains(field), "{overrides}: {e}");
        }
        let fine =
            serde_json::json!({"vehicle": {"mass_in_air_kg": 62.5}, "power": {"hotel_w": 0.6}});
        base.config().with_overrides(&fine, "test").unwrap();
    }

    #[test]
    fn transition_durations_follow_the_ballast_formula() {
        let g = SeaExplorer::default_config();
        let down = g
            .steady_flight(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.18 },
            )
            .unwrap();
        let up = g
            .steady_flight(
                20.0,
                GlideDirection::Ascent,
                VerticalTarget::VerticalSpeed { mps: 0.18 },
            )
            .unwrap();
        let t = g.transitions(&down, &up);
        let b = &g.config().buoyancy;
        let expect = (b.surface_ballast_cc - down.ballast_cc) / b.descent_flow_ccps;
        assert!((t.inflect_down_at_surface_pump_s - expect).abs() < 1e-9);
        assert!((t.inflect_down_at_surface_s - expect - b.inflect_down_extra_s).abs() < 1e-9);
        let expect = (up.ballast_cc - down.ballast_cc) / b.ascent_flow_ccps;
        assert!((t.inflect_up_pump_s - expect).abs() < 1e-9);
        assert!((t.inflect_up_s - expect - b.inflect_up_extra_s).abs() < 1e-9);
        let expect = (up.ballast_cc - down.ballast_cc) / b.descent_flow_ccps;
        assert!((t.inflect_down_at_top_pump_s - expect).abs() < 1e-9);
        let expect = (b.surface_ballast_cc - up.ballast_cc) / b.surfacing_flow_ccps;
        assert!((t.surfacing_pump_s - expect).abs() < 1e-9);
        assert!(t.inflect_up_s > 0.0 && t.surfacing_pump_s > 0.0);
    }

    #[test]
    fn pump_power_grows_linearly_with_depth() {
        let g = SeaExplorer::default_config();
        let at = |depth_m| {
            g.navigation_power(&Activity {
                phase: Phase::InflectUp,
                depth_m,
                pumping: true,
                turning: false,
                altimeter_on: false,
                radio_on: false,
            })
            .buoyancy_w
        };
        let (p0, p500, p1000) = (at(0.0), at(500.0), at(1000.0));
        assert!(p1000 > p500 && p500 > p0);
        assert!(((p1000 - p500) - (p500 - p0)).abs() < 1e-9);
    }

    #[test]
    fn bad_configurations_name_the_field() {
        let text =
            DEFAULT_CONFIG_TOML.replace("turning_radius_m = 50.0", "turning_radius_m = -1.0");
        let err = SeaExplorerConfig::from_toml(&text, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("heading.turning_radius_m") && err.contains("x.toml"),
            "{err}"
        );
        let err = SeaExplorerConfig::from_toml("[vehicle]\nmodel = 3", "y.toml").unwrap_err();
        assert!(err.to_string().contains("y.toml"), "{err}");
    }
}
