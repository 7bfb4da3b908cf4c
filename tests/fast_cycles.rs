//! The fast cycle kernel (a cycle flown once and reused, `mission::TemplateCycles`) against the
//! full step loop over whole missions: every arrival, the end, the energy, the dives and the
//! distance within 1 %, on the gridded Ligurian Sea with its seabed, on the analytic sea, and
//! with a 30-day mission on a primary pack.

use glidepath::dive::NoSteps;
use glidepath::env::{Bathymetry, CurrentField, Environment};
use glidepath::geo::GeoPoint;
use glidepath::mission::guidance::BearingWithCompensation;
use glidepath::mission::{
    FullCycles, MissionPlan, MissionResult, MissionState, TemplateCycles, run_mission_with,
    scenarios,
};
use glidepath::vehicle::seaexplorer::SeaExplorer;

fn fly_both(
    plan: &MissionPlan,
    currents: &dyn CurrentField,
) -> (MissionResult, MissionResult, TemplateCycles) {
    fly_both_over(plan, currents, &scenarios::ligurian_sea_for(plan))
}

fn fly_both_over(
    plan: &MissionPlan,
    currents: &dyn CurrentField,
    seabed: &dyn Bathymetry,
) -> (MissionResult, MissionResult, TemplateCycles) {
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "test").unwrap();
    let env = Environment::new(currents, seabed);
    let run = |kernel: &mut dyn glidepath::mission::CycleKernel| {
        run_mission_with(
            &resolved,
            &vehicle,
            env,
            MissionState::at_launch(&resolved),
            &mut NoSteps,
            None,
            &BearingWithCompensation,
            kernel,
        )
    };
    let full = run(&mut FullCycles);
    let mut fast_kernel = TemplateCycles::new();
    let fast = run(&mut fast_kernel);
    (full, fast, fast_kernel)
}

/// Asserts the fast run is the full one within 1 %: elapsed times to every waypoint and to the
/// end, the energy used, the dives and the distance over ground.
fn within_one_percent(full: &MissionResult, fast: &MissionResult) {
    let (a, b) = (&full.metrics, &fast.metrics);
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-9);
    eprintln!(
        "end {:.4} / {:.4} d, energy left {:.3} / {:.3} %, dives {} / {}, over ground {:.2} / {:.2} km, stop {} / {}",
        a.duration_days,
        b.duration_days,
        a.energy_left_percent,
        b.energy_left_percent,
        a.dives,
        b.dives,
        a.distance_over_ground_km,
        b.distance_over_ground_km,
        a.stop_reason,
        b.stop_reason
    );
    assert_eq!(a.stop_reason, b.stop_reason);
    assert!(rel(a.duration_days, b.duration_days) < 0.01);
    assert!(rel(a.energy_used.total_j(), b.energy_used.total_j()) < 0.01);
    assert!(rel(a.dives as f64, b.dives as f64) < 0.01 + 1.0 / a.dives as f64);
    assert!(rel(a.distance_over_ground_km, b.distance_over_ground_km) < 0.01);
    let (ha, hb) = (
        &full.final_state.waypoints_hit,
        &fast.final_state.waypoints_hit,
    );
    assert_eq!(ha.len(), hb.len());
    for (x, y) in ha.iter().zip(hb) {
        assert_eq!(x.waypoint, y.waypoint);
        let (ex, ey) = (x.time_s - a.start_time_s, y.time_s - a.start_time_s);
        eprintln!(
            "  {}: {:.3} / {:.3} d (dives {} / {})",
            x.name,
            ex / 86_400.0,
            ey / 86_400.0,
            x.dive,
            y.dive
        );
        assert!(rel(ex, ey) < 0.01, "{x:?} {y:?}");
    }
}

#[test]
fn the_fast_kernel_flies_sea041_on_the_grid_within_one_percent_of_the_full_loop() {
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(14).unwrap();
    let (full, fast, kernel) = fly_both(&plan, &grid);
    eprintln!(
        "template cycles {}, full cycles {}",
        kernel.from_template, kernel.full
    );
    within_one_percent(&full, &fast);
    // Most cycles are from the template; those near the coast's shelf fly in full.
    assert!(kernel.from_template > 4 * kernel.full, "{kernel:?}");
    assert!(fast.metrics.steps > 0);
}

#[test]
fn the_fast_kernel_flies_the_analytic_sea_within_one_percent_of_the_full_loop() {
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let (full, fast, _) = fly_both(&plan, &sea);
    within_one_percent(&full, &fast);
}

#[test]
fn the_fast_kernel_flies_thirty_days_within_one_percent_of_the_full_loop() {
    let mut plan = scenarios::sea041_repeated(3);
    plan.limits.max_duration_days = 30.0;
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(32).unwrap();
    let (full, fast, _) = fly_both(&plan, &grid);
    within_one_percent(&full, &fast);
}

/// 400 m of water west of 8° E, deep water east of it.
struct ShelfWest;

impl Bathymetry for ShelfWest {
    fn seabed_depth_m(&self, p: GeoPoint) -> Option<f64> {
        Some(if p.lon_deg < 8.0 { 400.0 } else { 2500.0 })
    }

    fn describe(&self) -> String {
        "400 m west of 8° E".into()
    }
}

#[test]
fn over_a_shelf_the_fast_kernel_flies_the_full_loop_and_stays_within_one_percent() {
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(14).unwrap();
    let (full, fast, kernel) = fly_both_over(&plan, &grid, &ShelfWest);
    eprintln!(
        "template cycles {}, full cycles {}",
        kernel.from_template, kernel.full
    );
    // West of 8° E the 1000 m dive turns on the altimeter: those cycles fly in full.
    assert!(kernel.full > 20 && kernel.from_template > 20, "{kernel:?}");
    within_one_percent(&full, &fast);
    let shallow = full
        .surfacings
        .iter()
        .filter(|s| s.position.lon_deg < 7.9)
        .map(|s| s.max_depth_m)
        .fold(0.0, f64::max);
    assert!(shallow < 400.0, "{shallow}");
}
