//! Another vehicle plugs into the same dive and mission levels by implementing `Vehicle` alone:
//! here a Slocum-like winged glider with the public Slocum flight coefficients (docs/models.md §1).

use glidepath::dive::NoSteps;
use glidepath::env::Environment;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::mission::scenarios;
use glidepath::mission::{MissionState, StopReason, run_mission};
use glidepath::vehicle::flight::{
    FlightError, FlightModel, FlightSolution, GlideDirection, SteadyGlideModel, VerticalTarget,
};
use glidepath::vehicle::{
    ActivePhases, Activity, BatteryPack, NavigationPower, Phase, Sensor, TransitionDurations,
    Vehicle,
};

struct WingedGlider {
    flight: SteadyGlideModel,
    packs: Vec<BatteryPack>,
    sensors: Vec<Sensor>,
}

impl WingedGlider {
    fn new() -> Self {
        Self {
            flight: SteadyGlideModel {
                ballast_limit_cc: 700.0,
                ..SteadyGlideModel::slocum_merckelbach_2019()
            },
            packs: vec![BatteryPack {
                name: "li-ion-standard".into(),
                chemistry: "li-ion".into(),
                rechargeable: true,
                energy_wh: 2000.0,
                source: "test".into(),
                voltage_curve: None,
            }],
            sensors: ["FLBBCD", "GPCTD", "Legato", "Rinko"]
                .iter()
                .map(|n| Sensor {
                    aliases: Vec::new(),
                    name: n.to_string(),
                    kind: String::new(),
                    power_w: 0.2,
                    default_phases: ActivePhases {
                        descent: true,
                        ascent: true,
                        surface: false,
                    },
                    source: "test".into(),
                })
                .collect(),
        }
    }
}

impl Vehicle for WingedGlider {
    fn model_name(&self) -> &str {
        "winged test glider"
    }
    fn steady_flight(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError> {
        self.flight.solve(pitch_deg, direction, target)
    }
    fn transitions(
        &self,
        _descent: &FlightSolution,
        _ascent: &FlightSolution,
    ) -> TransitionDurations {
        TransitionDurations {
            inflect_down_at_surface_s: 30.0,
            inflect_down_at_surface_pump_s: 30.0,
            inflect_down_at_top_s: 30.0,
            inflect_down_at_top_pump_s: 30.0,
            inflect_up_s: 60.0,
            inflect_up_pump_s: 60.0,
            surfacing_pump_s: 20.0,
            surfacing_s: 40.0,
            surface_ballast_cc: 600.0,
            first_inflection_pitch_deg: None,
        }
    }
    fn turning_radius_m(&self) -> f64 {
        20.0
    }
    fn heading_deadband_deg(&self) -> f64 {
        1.0
    }
    fn navigation_power(&self, a: &Activity) -> NavigationPower {
        NavigationPower {
            hotel_w: 0.5,
            buoyancy_w: if a.pumping && a.phase != Phase::InflectDown {
                50.0 + 0.1 * a.depth_m
            } else {
                0.0
            },
            communication_w: if a.phase == Phase::Surface { 2.0 } else { 0.0 },
            ..NavigationPower::default()
        }
    }
    fn sensors(&self) -> &[Sensor] {
        &self.sensors
    }
    fn battery_packs(&self) -> &[BatteryPack] {
        &self.packs
    }
}

#[test]
fn a_winged_glider_flies_the_same_plan_through_the_same_loop() {
    let winged = WingedGlider::new();
    let plan = scenarios::nice_calvi();
    let field = UniformCurrent::new(-0.05, -0.02);
    let env = Environment::new(&field, &DeepOcean);
    let resolved = plan.validate(&winged, "nice-calvi").unwrap();
    let r = run_mission(
        &resolved,
        &winged,
        env,
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    );
    assert_eq!(r.metrics.stop_reason, StopReason::PlanComplete);
    // The Slocum check value (u = 0.465 m/s at 20°, 0.20 m/s) scales with the vertical speed.
    let u = resolved.cycle_plans[0].descent.horizontal_speed_mps;
    assert!((u - 0.465 * 0.19 / 0.20).abs() < 0.001, "{u}");
    // The loop charged exactly this vehicle's powers: 2 W for each 600 s surface period, no
    // moving mass, no altimeter power (this vehicle has none).
    let e = &r.metrics.energy_used;
    assert!(
        (e.communication_j - r.metrics.dives as f64 * 600.0 * 2.0).abs() < 1e-6,
        "{}",
        e.communication_j
    );
    assert_eq!((e.moving_mass_j, e.altimeter_j, e.roll_j), (0.0, 0.0, 0.0));
    assert!(e.buoyancy_j > r.metrics.dives as f64 * 60.0 * 50.0);
}
