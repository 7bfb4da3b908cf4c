//! Energy accounting and how flight profiles and payloads change a mission.

mod common;

use common::*;
use glidepath::dive::{NoSteps, StepRecord, TimeStep};
use glidepath::env::Environment;
use glidepath::env::analytic::{DeepOcean, UniformCurrent, still_water};
use glidepath::mission::scenarios;
use glidepath::mission::{MissionResult, MissionState, StopReason, run_mission};
use glidepath::vehicle::Phase;
use glidepath::vehicle::seaexplorer::SeaExplorer;

fn fly(plan: &glidepath::mission::MissionPlan) -> MissionResult {
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "test").unwrap();
    let field = UniformCurrent::new(-0.05, 0.03);
    run_mission(
        &resolved,
        &vehicle,
        Environment::new(&field, &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    )
}

#[test]
fn energy_parts_add_up_at_every_step_and_never_decrease() {
    let vehicle = SeaExplorer::default_config();
    let mut plan = transect(30_000.0, 45.0, 1_000.0);
    plan.initial_charge_percent = 90.0;
    let resolved = plan.validate(&vehicle, "test").unwrap();
    let mut steps: Vec<StepRecord> = Vec::new();
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&still_water(), &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut steps,
    );
    assert!(steps.len() > 100);
    let prior = 0.1 * resolved.battery_energy_j;
    let mut last_total = prior;
    for s in &steps {
        let e = &s.energy;
        let parts = e.hotel_j
            + e.buoyancy_j
            + e.moving_mass_j
            + e.roll_j
            + e.altimeter_j
            + e.communication_j;
        assert!((parts - e.navigation_j()).abs() < 1e-6);
        assert!((e.prior_j + e.navigation_j() + e.payload_j - e.total_j()).abs() < 1e-6);
        assert!((e.prior_j - prior).abs() < 1e-6);
        assert!(e.total_j() >= last_total - 1e-9, "energy used went down");
        last_total = e.total_j();
    }
    let m = &r.metrics;
    assert!((m.energy_left_wh * 3600.0 - (resolved.battery_energy_j - last_total)).abs() < 1e-3);
    // Each consumer did its job where it should: the pump at depth, the radio at the surface.
    assert!(
        m.energy_used.buoyancy_j > 0.0
            && m.energy_used.communication_j > 0.0
            && m.energy_used.payload_j > 0.0
    );
}

#[test]
fn pump_energy_per_dive_grows_with_depth() {
    let per_dive_pump = |z_bottom_m: f64| {
        let mut plan = transect(25_000.0, 0.0, 1_000.0);
        plan.navigation_profiles[0] = profile("deep", z_bottom_m, 1);
        let r = fly(&plan);
        r.metrics.energy_used.buoyancy_j / r.metrics.dives as f64
    };
    let (shallow, mid, deep) = (
        per_dive_pump(200.0),
        per_dive_pump(500.0),
        per_dive_pump(1000.0),
    );
    assert!(shallow < mid && mid < deep, "{shallow} {mid} {deep}");
    // Linear in depth: equal depth steps add (nearly) equal energy (the 115 pump near the
    // surface is the same for all).
    let step1 = (mid - shallow) / 300.0;
    let step2 = (deep - mid) / 500.0;
    assert!(
        rel_err(step1, step2) < 0.01,
        "{step1} vs {step2} J per metre"
    );
}

#[test]
fn two_yos_per_surfacing_surface_less_and_finish_sooner() {
    let mut sr1 = transect(80_000.0, 200.0, 2_000.0);
    sr1.navigation_profiles[0].surface_time_s = 900.0;
    let mut sr2 = sr1.clone();
    sr2.navigation_profiles[0].yos_per_surfacing = 2;
    let (a, b) = (fly(&sr1), fly(&sr2));
    assert_eq!(a.metrics.stop_reason, StopReason::PlanComplete);
    assert_eq!(b.metrics.stop_reason, StopReason::PlanComplete);
    assert!(
        b.metrics.dives < a.metrics.dives,
        "{} vs {}",
        b.metrics.dives,
        a.metrics.dives
    );
    assert!(b.metrics.yos >= b.metrics.dives * 2);
    assert!(b.metrics.end_time_s < a.metrics.end_time_s);
}

#[test]
fn an_extra_payload_lowers_the_energy_left() {
    let base = transect(50_000.0, 120.0, 1_000.0);
    let mut heavy = base.clone();
    heavy.payload_profiles[0] = payload(
        "science",
        &["FLBBCD", "GPCTD", "Legato", "Rinko", "SUNA", "MicroRider"],
    );
    let (a, b) = (fly(&base), fly(&heavy));
    assert_eq!(
        a.metrics.dives, b.metrics.dives,
        "the payload does not change the flight"
    );
    assert!(b.metrics.energy_left_percent < a.metrics.energy_left_percent - 1.0);
    assert!(b.metrics.energy_used.payload_j > a.metrics.energy_used.payload_j);
    assert!(
        (b.metrics.energy_used.navigation_j() - a.metrics.energy_used.navigation_j()).abs() < 1.0
    );
}

#[test]
fn sensor_phases_from_the_profile_are_honoured() {
    let mut plan = transect(20_000.0, 10.0, 1_000.0);
    plan.payload_profiles[0].sensors = vec![glidepath::mission::plan::SensorUse::Phases {
        name: "SUNA".into(),
        phases: vec!["surface".into()],
    }];
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "test").unwrap();
    let mut steps: Vec<StepRecord> = Vec::new();
    run_mission(
        &resolved,
        &vehicle,
        Environment::new(&still_water(), &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut steps,
    );
    let mut last = 0.0;
    for s in &steps {
        let grew = s.energy.payload_j - last > 1e-12;
        assert_eq!(
            grew,
            s.phase == Phase::Surface,
            "payload energy grew in phase {:?}",
            s.phase
        );
        last = s.energy.payload_j;
    }
}

#[test]
fn the_same_seed_gives_identical_results_and_another_seed_differs() {
    let plan = transect(40_000.0, 300.0, 1_000.0);
    let (a, b) = (fly(&plan), fly(&plan));
    assert_eq!(a, b);
    let mut other = plan.clone();
    other.seed = 99;
    let c = fly(&other);
    assert_ne!(a.final_state.glider.position, c.final_state.glider.position);
}

#[test]
fn a_small_battery_stops_at_the_critical_level_or_flies_on_when_asked() {
    let mut plan = transect(400_000.0, 90.0, 1_000.0);
    plan.initial_charge_percent = 20.0;
    let r = fly(&plan);
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::CriticalBattery { percent: 15.0 }
    );
    let t = r
        .metrics
        .critical_battery_time_s
        .expect("the crossing time is recorded");
    assert!(t > r.metrics.start_time_s && t <= r.metrics.end_time_s);
    assert!(r.metrics.energy_left_percent <= 15.0 && r.metrics.energy_left_percent > 13.0);

    plan.limits.stop_at_critical_battery = false;
    let r = fly(&plan);
    assert_eq!(r.metrics.stop_reason, StopReason::BatteryEmpty);
    assert!(r.metrics.critical_battery_time_s.is_some());
}

#[test]
fn the_mission_stops_at_its_maximum_duration() {
    let mut plan = transect(400_000.0, 90.0, 1_000.0);
    plan.limits.max_duration_days = 2.0;
    let r = fly(&plan);
    assert_eq!(r.metrics.stop_reason, StopReason::MaxDuration { days: 2.0 });
    assert!(r.metrics.duration_days >= 2.0 && r.metrics.duration_days < 2.2);
}

#[test]
fn fixed_and_adaptive_steps_agree_within_one_percent() {
    // The SEA041-like mission on the gridded synthetic Ligurian Sea (MEDSEA depth levels).
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(20).unwrap();
    let run = |step: TimeStep| {
        let mut p = plan.clone();
        p.time_step = step;
        let resolved = p.validate(&vehicle, "sea041").unwrap();
        run_mission(
            &resolved,
            &vehicle,
            Environment::new(&grid, &sea),
            MissionState::at_launch(&resolved),
            &mut NoSteps,
        )
        .metrics
    };
    let adaptive = run(TimeStep::Adaptive { max_step_s: 300.0 });
    let fixed = run(TimeStep::Fixed { step_s: 20.0 });
    assert_eq!(adaptive.stop_reason, StopReason::PlanComplete);
    assert!(
        fixed.steps > 2 * adaptive.steps,
        "{} vs {}",
        fixed.steps,
        adaptive.steps
    );
    assert!(
        rel_err(adaptive.dives as f64, fixed.dives as f64) <= 0.01,
        "{} vs {}",
        adaptive.dives,
        fixed.dives
    );
    assert!(rel_err(adaptive.duration_days, fixed.duration_days) < 0.01);
    assert!(rel_err(adaptive.energy_used.total_j(), fixed.energy_used.total_j()) < 0.01);
    assert!(
        rel_err(
            adaptive.distance_over_ground_km,
            fixed.distance_over_ground_km
        ) < 0.01
    );
}

#[test]
fn the_table_2_variants_order_as_in_the_reference() {
    // sr = 2 surfaces half as often; four more sensors leave far less energy. (On this
    // three-leg plan sr = 2 does not end sooner: waypoints are validated at surfacings, and
    // a cycle twice as long overshoots each turning point by about twice as far.)
    let vehicle = SeaExplorer::default_config();
    let results: Vec<_> = scenarios::sea041_variants()
        .into_iter()
        .map(|(label, plan)| {
            let sea = scenarios::ligurian_sea_for(&plan);
            let resolved = plan.validate(&vehicle, &label).unwrap();
            run_mission(
                &resolved,
                &vehicle,
                Environment::new(&sea, &sea),
                MissionState::at_launch(&resolved),
                &mut NoSteps,
            )
            .metrics
        })
        .collect();
    let (base, sr2, sensors) = (&results[0], &results[1], &results[2]);
    assert!(sr2.dives < base.dives && sr2.yos >= 2 * sr2.dives);
    assert!(sensors.energy_left_percent < base.energy_left_percent - 20.0);
    assert_eq!(sensors.dives, base.dives);
}
