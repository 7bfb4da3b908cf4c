//! The internal model against a "truth": a mission flown through a current and with a
//! consumption the model does not know, replayed into the model surfacing by surfacing.

use glidepath::dive::NoSteps;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::env::{Current, Environment};
use glidepath::mission::scenarios;
use glidepath::mission::{MissionResult, MissionState, run_mission};
use glidepath::supervision::{EnergyReading, Fix, ForecastInputs, ModelState, forecast};
use glidepath::vehicle::calibrated::AsObserved;
use glidepath::vehicle::seaexplorer::SeaExplorer;

fn truth(factor: f64, current: Current) -> (glidepath::mission::ResolvedPlan, MissionResult) {
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::nice_calvi()
        .validate(&vehicle, "nice-calvi")
        .unwrap();
    let scaled = AsObserved {
        inner: &vehicle,
        factor,
        glides: None,
    };
    let field = UniformCurrent(current);
    let result = run_mission(
        &plan.with_payload_power_scaled(factor),
        &scaled,
        Environment::new(&field, &DeepOcean),
        MissionState::at_launch(&plan),
        &mut NoSteps,
    );
    (plan, result)
}

#[test]
fn forecasts_converge_on_the_truth_after_a_few_surfacings() {
    let current = Current {
        east_mps: -0.05,
        north_mps: 0.07,
    };
    let (plan, truth) = truth(1.3, current);
    assert_eq!(truth.metrics.stop_reason.to_string(), "plan complete");
    let vehicle = SeaExplorer::default_config();
    let still = UniformCurrent(Current::ZERO);
    let inputs = ForecastInputs {
        plan: &plan,
        vehicle: &vehicle,
        currents: &still,
        bathymetry: &DeepOcean,
    };
    let capacity = plan.battery_energy_j;
    let mut model = ModelState::default();
    let launch = Fix::launch(&plan);
    model.assimilate(&plan, &launch);
    let open = forecast(&inputs, &model).unwrap();
    model = open.model.clone();
    let end_time = truth.metrics.end_time_s;
    let end_energy = truth.metrics.energy_left_percent;
    let open_time_err = (open.end.time_s - end_time).abs();
    let open_energy_err = (open.end.energy_left_percent - end_energy).abs();
    let mut last = None;
    for (k, s) in truth.surfacings.iter().enumerate().take(8) {
        let fix = Fix {
            time_s: s.time_s,
            position: s.position,
            battery: Some(EnergyReading::from_energy(
                (capacity - capacity * s.energy_left_percent / 100.0) / 3600.0,
                None,
                capacity,
            )),
            dive: s.dive,
            segment: None,
            dead_reckoned: None,
            glider_current: None,
            heading_deg: Some(s.commanded_heading_deg),
        };
        model.assimilate(&plan, &fix);
        let f = forecast(&inputs, &model).unwrap();
        eprintln!(
            "after {} surfacings: end {:+.0} s, energy {:+.2} %, factor {:.3}, current {:?}",
            k + 1,
            f.end.time_s - end_time,
            f.end.energy_left_percent - end_energy,
            f.energy_factor,
            f.current_estimate
        );
        model = f.model.clone();
        last = Some(f);
    }
    let f = last.unwrap();
    let c = f.current_estimate.unwrap();
    assert!(
        (c.east_mps - current.east_mps).abs() < 0.01
            && (c.north_mps - current.north_mps).abs() < 0.01,
        "{c:?}"
    );
    assert!((f.energy_factor - 1.3).abs() < 0.01, "{}", f.energy_factor);
    let time_err = (f.end.time_s - end_time).abs();
    let energy_err = (f.end.energy_left_percent - end_energy).abs();
    eprintln!(
        "open loop: end {open_time_err:.0} s, energy {open_energy_err:.2} %; after 8: {time_err:.0} s, {energy_err:.2} %"
    );
    assert!(time_err < open_time_err / 5.0);
    assert!(energy_err < open_energy_err / 5.0);
}

#[test]
fn warnings_name_a_shallow_seabed_and_a_plan_too_long() {
    use glidepath::env::analytic::FlatSeabed;
    let vehicle = SeaExplorer::default_config();
    let mut plan = scenarios::nice_calvi();
    plan.limits.max_duration_days = 2.0;
    let plan = plan.validate(&vehicle, "nice-calvi").unwrap();
    let still = UniformCurrent(Current::ZERO);
    let shallow = FlatSeabed { depth_m: 300.0 };
    let inputs = ForecastInputs {
        plan: &plan,
        vehicle: &vehicle,
        currents: &still,
        bathymetry: &shallow,
    };
    let mut model = ModelState::default();
    model.assimilate(&plan, &Fix::launch(&plan));
    let f = forecast(&inputs, &model).unwrap();
    let codes: Vec<&str> = f.warnings.iter().map(|w| w.code.as_str()).collect();
    assert!(
        codes.contains(&"seabed_shallower_than_profile"),
        "{codes:?}"
    );
    assert!(codes.contains(&"mission_too_long"), "{codes:?}");
    let seabed = f
        .warnings
        .iter()
        .find(|w| w.code == "seabed_shallower_than_profile")
        .unwrap();
    assert!(seabed.message.contains("300 m"), "{}", seabed.message);
    // In deep water with time enough, no warning.
    let plan = scenarios::nice_calvi()
        .validate(&vehicle, "nice-calvi")
        .unwrap();
    let inputs = ForecastInputs {
        plan: &plan,
        vehicle: &vehicle,
        currents: &still,
        bathymetry: &DeepOcean,
    };
    let f = forecast(&inputs, &model).unwrap();
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
}
