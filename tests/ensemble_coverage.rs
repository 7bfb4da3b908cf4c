//! The ensemble's spread is honest: truths drawn from the stated error model (a correlated
//! current error, the consumption factor, the trim, the charge at launch and the surface time)
//! fall inside the ensemble's P10–P90 in 80 % ± 5 % of the cases, for the arrival at the end
//! of the plan and for the end battery. Each truth is flown every step through the full loop;
//! the ensemble flies templates through the internal model's forecast path from the launch fix.

use glidepath::dive::NoSteps;
use glidepath::env::Environment;
use glidepath::env::perturbation::{CurrentError, PerturbedCurrents};
use glidepath::mission::{MissionState, StopReason, run_mission, scenarios};
use glidepath::supervision::ensemble::{EnsembleConfig, EnsembleInputs, ensemble_forecast};
use glidepath::supervision::{ConsumptionPrior, Fix, ForecastInputs, ModelPriors, ModelState};
use glidepath::vehicle::Vehicle;
use glidepath::vehicle::calibrated::AsObserved;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Truths drawn. With n truths, a perfectly calibrated ensemble's coverage scatters by
/// √(0.8 · 0.2 / n) (2.8 % at 200): 500 keep the ± 5 % window beyond 2.5 σ of that noise.
const TRUTHS: u64 = 500;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[test]
fn truths_from_the_stated_error_fall_inside_p10_p90_four_times_in_five() {
    let vehicle = SeaExplorer::default_config();
    let mut plan = scenarios::nice_calvi();
    plan.limits.max_duration_days = 8.0;
    let resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
    let sea = scenarios::ligurian_sea_for(&plan);
    // The stated error model.
    let error = CurrentError {
        sigma_mps: 0.06,
        length_m: 30_000.0,
        time_s: 48.0 * 3600.0,
    };
    let priors = ModelPriors {
        consumption: ConsumptionPrior {
            factor_sigma: 0.15,
            initial_charge_sigma_percent: 2.0,
        },
        buoyancy: glidepath::supervision::BuoyancyPrior {
            trim_sigma_cc: 40.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let config = EnsembleConfig {
        members: 100,
        current_sigma_mps: Some(error.sigma_mps),
        current_length_km: error.length_m / 1000.0,
        current_time_h: error.time_s / 3600.0,
        surface_time_sigma_s: 60.0,
        gps_sigma_m: 0.0,
        ..EnsembleConfig::default()
    };
    let capacity_j = resolved.battery_energy_j;
    let terms = vehicle.buoyancy_terms();

    let (mut arrival_in, mut battery_in, mut arrived) = (0u32, 0u32, 0u32);
    for k in 0..TRUTHS {
        let mut rng = ChaCha8Rng::seed_from_u64(1_000 + k);
        let factor = (1.0 + priors.consumption.factor_sigma * normal(&mut rng)).max(0.2);
        let trim_cc = terms.trim_cc + priors.buoyancy.trim_sigma_cc * normal(&mut rng);
        let charge_j =
            capacity_j * priors.consumption.initial_charge_sigma_percent / 100.0 * normal(&mut rng);
        let surface_offset_s = config.surface_time_sigma_s * normal(&mut rng);
        // The truth: the glider as it really is, through the field as it really is.
        let mut truth_plan = resolved.with_buoyancy(
            &vehicle,
            glidepath::vehicle::BuoyancyTerms { trim_cc, ..terms },
        );
        for c in &mut truth_plan.cycle_plans {
            c.surface_time_s = (c.surface_time_s + surface_offset_s).max(0.0);
        }
        let mut truth_plan = truth_plan.with_payload_power_scaled(factor);
        truth_plan.initial_energy_used_j = (resolved.initial_energy_used_j + charge_j).max(0.0);
        let truth_vehicle = AsObserved {
            inner: &vehicle,
            factor,
            glides: None,
        };
        let truth_field = PerturbedCurrents::new(&sea, error, 77_000 + k, resolved.start);
        let truth = run_mission(
            &truth_plan,
            &truth_vehicle,
            Environment::new(&truth_field, &sea),
            MissionState::at_launch(&truth_plan),
            &mut NoSteps,
        );

        // The ensemble from the launch fix, as the service's model makes it.
        let mut model = ModelState::new(priors);
        model.assimilate(&resolved, &Fix::launch(&resolved));
        let inputs = EnsembleInputs {
            forecast: ForecastInputs {
                plan: &resolved,
                vehicle: &vehicle,
                currents: &sea,
                bathymetry: &sea,
            },
            other_currents: &[],
            density: None,
            recovery: &[],
        };
        let e = ensemble_forecast(
            &inputs,
            &model,
            &EnsembleConfig {
                seed: 5_000 + k,
                ..config
            },
            &glidepath::mission::guidance::BearingWithCompensation,
        )
        .unwrap();
        if e.end
            .energy_left_percent
            .covers(truth.metrics.energy_left_percent)
        {
            battery_in += 1;
        }
        let last = e.waypoints.last().unwrap();
        if let (Some(hit), Some(q)) = (truth.final_state.waypoints_hit.last(), last.arrival_s) {
            if truth.metrics.stop_reason == StopReason::PlanComplete {
                arrived += 1;
                if q.covers(hit.time_s) {
                    arrival_in += 1;
                }
            }
        }
    }
    let n = TRUTHS as f64;
    let battery = battery_in as f64 / n;
    let arrival = arrival_in as f64 / arrived as f64;
    eprintln!(
        "coverage over {TRUTHS} truths: end battery {:.1} %, arrival {:.1} % (of {arrived} that arrived)",
        100.0 * battery,
        100.0 * arrival
    );
    assert!(arrived as f64 > 0.9 * n, "{arrived}");
    assert!((battery - 0.8).abs() <= 0.05, "battery coverage {battery}");
    assert!((arrival - 0.8).abs() <= 0.05, "arrival coverage {arrival}");
}
