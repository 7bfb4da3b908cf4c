//! Truths drawn from a stated error model, for the ensemble's coverage tests: the glider as it
//! really is (its consumption factor, trim, charge at launch and surface time) flown every step
//! through the full loop in the water as it really is (the forecast field plus a correlated
//! current error).

use glidepath::dive::NoSteps;
use glidepath::env::perturbation::{CurrentError, PerturbedCurrents};
use glidepath::env::{Bathymetry, CurrentField, Environment};
use glidepath::mission::{MissionResult, MissionState, ResolvedPlan, run_mission};
use glidepath::vehicle::calibrated::AsObserved;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::{BuoyancyTerms, Vehicle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The error model truths are drawn from (one standard deviation of each).
#[derive(Debug, Clone, Copy)]
pub struct StatedError {
    pub current: CurrentError,
    pub factor_sigma: f64,
    pub trim_sigma_cc: f64,
    pub charge_sigma_percent: f64,
    pub surface_time_sigma_s: f64,
}

impl StatedError {
    /// Errors of the size met in operations: a model current wrong by 6 cm/s over 30 km and
    /// two days, a consumption 15 % off, a trim 40 cc off, a charge 2 % off, a minute at the
    /// surface.
    pub fn typical() -> Self {
        Self {
            current: CurrentError {
                sigma_mps: 0.06,
                length_m: 30_000.0,
                time_s: 48.0 * 3600.0,
            },
            factor_sigma: 0.15,
            trim_sigma_cc: 40.0,
            charge_sigma_percent: 2.0,
            surface_time_sigma_s: 60.0,
        }
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Truth `k`: its own draw of every error, flown from launch to its end.
pub fn fly_truth(
    resolved: &ResolvedPlan,
    vehicle: &SeaExplorer,
    currents: &dyn CurrentField,
    seabed: &dyn Bathymetry,
    error: &StatedError,
    k: u64,
) -> MissionResult {
    let mut rng = ChaCha8Rng::seed_from_u64(1_000 + k);
    let terms = vehicle.buoyancy_terms();
    let factor = (1.0 + error.factor_sigma * normal(&mut rng)).max(0.2);
    let trim_cc = terms.trim_cc + error.trim_sigma_cc * normal(&mut rng);
    let charge_j =
        resolved.battery_energy_j * error.charge_sigma_percent / 100.0 * normal(&mut rng);
    let surface_offset_s = error.surface_time_sigma_s * normal(&mut rng);
    let mut plan = resolved.with_buoyancy(vehicle, BuoyancyTerms { trim_cc, ..terms });
    for c in &mut plan.cycle_plans {
        c.surface_time_s = (c.surface_time_s + surface_offset_s).max(0.0);
    }
    let mut plan = plan.with_payload_power_scaled(factor);
    plan.initial_energy_used_j = (resolved.initial_energy_used_j + charge_j).max(0.0);
    let glider = AsObserved {
        inner: vehicle,
        factor,
        glides: None,
    };
    let water = PerturbedCurrents::new(currents, error.current, 77_000 + k, resolved.start);
    run_mission(
        &plan,
        &glider,
        Environment::new(&water, seabed),
        MissionState::at_launch(&plan),
        &mut NoSteps,
    )
}
