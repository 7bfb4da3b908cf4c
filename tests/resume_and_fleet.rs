//! A mission paused at a surfacing and resumed from its saved state ends exactly where one run
//! straight through ends; a fleet in parallel gives each glider its own result.

use glidepath::dive::NoSteps;
use glidepath::env::Environment;
use glidepath::mission::scenarios;
use glidepath::mission::{
    MissionState, StopReason, SurfacingReport, run_fleet, run_mission, run_mission_cycles,
};
use glidepath::vehicle::seaexplorer::SeaExplorer;

#[test]
fn pausing_and_resuming_from_saved_state_changes_nothing() {
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::nice_calvi();
    let sea = scenarios::ligurian_sea_for(&plan);
    let env = Environment::new(&sea, &sea);
    let resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
    let straight = run_mission(
        &resolved,
        &vehicle,
        env,
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    );

    let first = run_mission_cycles(
        &resolved,
        &vehicle,
        env,
        MissionState::at_launch(&resolved),
        &mut NoSteps,
        Some(7),
    );
    assert_eq!(
        first.metrics.stop_reason,
        StopReason::Paused { after_dives: 7 }
    );
    // The state goes through JSON as the service will store it.
    let saved = serde_json::to_string(&first.final_state).unwrap();
    let restored: MissionState = serde_json::from_str(&saved).unwrap();
    assert_eq!(restored, first.final_state);
    let resumed = run_mission(&resolved, &vehicle, env, restored, &mut NoSteps);
    assert_eq!(resumed.final_state, straight.final_state);
    assert_eq!(resumed.metrics.stop_reason, straight.metrics.stop_reason);
    assert_eq!(
        resumed.metrics.energy_left_percent,
        straight.metrics.energy_left_percent
    );
    assert_eq!(
        first.surfacings.len() + resumed.surfacings.len(),
        straight.surfacings.len()
    );
}

#[test]
fn a_fleet_runs_each_glider_as_if_alone() {
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::nice_calvi();
    let sea = scenarios::ligurian_sea_for(&plan);
    let env = Environment::new(&sea, &sea);
    let plans: Vec<_> = (0..6u64)
        .map(|seed| {
            let mut p = plan.validate(&vehicle, "nice-calvi").unwrap();
            p.seed = seed;
            p
        })
        .collect();
    let fleet = run_fleet(&plans, &vehicle, env);
    assert_eq!(fleet.len(), plans.len());
    for (p, r) in plans.iter().zip(&fleet) {
        let alone = run_mission(p, &vehicle, env, MissionState::at_launch(p), &mut NoSteps);
        assert_eq!(&alone, r);
    }
    assert_ne!(
        fleet[0].final_state.glider.position,
        fleet[1].final_state.glider.position
    );
}

#[test]
fn a_mission_restarts_from_a_reported_surfacing() {
    // Halfway along the second leg of the SEA041-like plan, with a fifth of the pack used.
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let env = Environment::new(&sea, &sea);
    let resolved = plan.validate(&vehicle, "sea041").unwrap();
    let report = SurfacingReport {
        time_s: resolved.start_time_s + 5.0 * 86_400.0,
        position: glidepath::geo::GeoPoint::new(43.15, 7.97),
        energy_used_j: 0.2 * resolved.battery_energy_j,
        segment: 1,
        dives: 40,
        current_estimate: Some(glidepath::env::Current {
            east_mps: -0.1,
            north_mps: -0.05,
        }),
        yos: None,
        speed_through_water_mps: Some(0.4),
    };
    let state = MissionState::from_surfacing(&resolved, &report).unwrap();
    assert_eq!(state.speed_through_water_estimate_mps, Some(0.4));
    let bad = SurfacingReport {
        energy_used_j: f64::NAN,
        ..report
    };
    assert!(
        MissionState::from_surfacing(&resolved, &bad)
            .unwrap_err()
            .contains("energy")
    );
    let bad = SurfacingReport {
        segment: 9,
        ..report
    };
    assert!(
        MissionState::from_surfacing(&resolved, &bad)
            .unwrap_err()
            .contains("segment 9")
    );
    let from_launch = run_mission(
        &resolved,
        &vehicle,
        env,
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    );
    let r = run_mission(&resolved, &vehicle, env, state, &mut NoSteps);
    assert_eq!(r.metrics.stop_reason, StopReason::PlanComplete);
    // It flies the two remaining legs only, from day 5 and 20 % used.
    assert_eq!(r.final_state.waypoints_hit.len(), 2);
    assert!(r.metrics.dives > 40 && r.metrics.dives < from_launch.metrics.dives + 40);
    assert!(r.surfacings[0].time_s > report.time_s && r.surfacings[0].dive == 41);
    let used = 100.0 - r.metrics.energy_left_percent;
    let used_from_launch = 100.0 - from_launch.metrics.energy_left_percent;
    assert!(used > 20.0 && used < 20.0 + used_from_launch, "{used}");
}

#[test]
fn the_repeated_sea041_plan_is_three_times_as_long() {
    use glidepath::vehicle::seaexplorer::SeaExplorer;
    let vehicle = SeaExplorer::default_config();
    let plan = glidepath::mission::scenarios::sea041_repeated(3);
    let resolved = plan.validate(&vehicle, "sea041 x3").unwrap();
    assert_eq!(resolved.segments.len(), 9);
    let field = glidepath::mission::scenarios::ligurian_sea_for(&plan);
    let r = glidepath::mission::run_mission(
        &resolved,
        &vehicle,
        glidepath::env::Environment::new(&field, &glidepath::env::analytic::DeepOcean),
        glidepath::mission::MissionState::at_launch(&resolved),
        &mut glidepath::dive::NoSteps,
    );
    assert_eq!(r.metrics.segments_completed, 9, "{}", r.metrics.stop_reason);
    assert!(
        (30.0..40.0).contains(&r.metrics.duration_days),
        "{}",
        r.metrics.duration_days
    );
}
