//! The ensemble's spread is honest: truths drawn from the stated error model (a correlated
//! current error, the consumption factor, the trim, the charge at launch and the surface time)
//! fall inside the ensemble's P10–P90 in 80 % ± 5 % of the cases, for the arrival at the end
//! of the plan and for the end battery. Each truth is flown every step through the full loop;
//! the ensemble flies templates through the internal model's forecast path from the launch fix.

mod common;

use common::truths::{StatedError, fly_truth};
use glidepath::mission::{StopReason, scenarios};
use glidepath::supervision::ensemble::{EnsembleConfig, EnsembleInputs, ensemble_forecast};
use glidepath::supervision::{ConsumptionPrior, Fix, ForecastInputs, ModelPriors, ModelState};
use glidepath::vehicle::seaexplorer::SeaExplorer;

/// Truths drawn. With n truths, a perfectly calibrated ensemble's coverage scatters by
/// √(0.8 · 0.2 / n) (2.8 % at 200): 500 keep the ± 5 % window beyond 2.5 σ of that noise.
const TRUTHS: u64 = 500;

#[test]
fn truths_from_the_stated_error_fall_inside_p10_p90_four_times_in_five() {
    let vehicle = SeaExplorer::default_config();
    let mut plan = scenarios::nice_calvi();
    plan.limits.max_duration_days = 8.0;
    let resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
    let sea = scenarios::ligurian_sea_for(&plan);
    let error = StatedError::typical();
    let priors = ModelPriors {
        consumption: ConsumptionPrior {
            factor_sigma: error.factor_sigma,
            initial_charge_sigma_percent: error.charge_sigma_percent,
        },
        buoyancy: glidepath::supervision::BuoyancyPrior {
            trim_sigma_cc: error.trim_sigma_cc,
            ..Default::default()
        },
        // The stated error has no bias over the area: the field is right on average.
        current: glidepath::supervision::CurrentPrior {
            mean_sigma_mps: 0.005,
            ..Default::default()
        },
        ..Default::default()
    };
    let config = EnsembleConfig {
        members: 100,
        current_sigma_mps: Some(error.current.sigma_mps),
        current_length_km: error.current.length_m / 1000.0,
        current_time_h: error.current.time_s / 3600.0,
        surface_time_sigma_s: error.surface_time_sigma_s,
        gps_sigma_m: 0.0,
        ..EnsembleConfig::default()
    };

    let (mut arrival_in, mut battery_in, mut arrived) = (0u32, 0u32, 0u32);
    for k in 0..TRUTHS {
        let truth = fly_truth(&resolved, &vehicle, &sea, &sea, &error, k);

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
