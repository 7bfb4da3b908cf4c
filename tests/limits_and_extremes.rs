//! The mission loop at its limits: a duration that ends inside a cycle, a battery already low
//! or emptying underwater, waypoints crossed within a step, a seabed rising under a blind
//! glider, multi-yo dives over shallow water, hostile plan values, and steps near a pole.

mod common;

use common::*;
use glidepath::dive::{NoSteps, StepRecord, TimeStep};
use glidepath::env::analytic::{DeepOcean, FlatSeabed, still_water};
use glidepath::env::{Bathymetry, Environment};
use glidepath::geo::GeoPoint;
use glidepath::mission::{MissionPlan, MissionState, PlanFormat, StopReason, run_mission};
use glidepath::vehicle::seaexplorer::SeaExplorer;

fn fly_with(plan: &MissionPlan, bathymetry: &dyn Bathymetry) -> glidepath::mission::MissionResult {
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "test").unwrap();
    run_mission(
        &resolved,
        &vehicle,
        Environment::new(&still_water(), bathymetry),
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    )
}

#[test]
fn the_maximum_duration_stops_a_dive_that_would_outlast_it() {
    let mut plan = transect(50_000.0, 90.0, 1_000.0);
    plan.navigation_profiles[0].yos_per_surfacing = 400; // a 400-yo dive: about 40 days
    plan.limits.max_duration_days = 5.0;
    let r = fly_with(&plan, &DeepOcean);
    assert_eq!(r.metrics.stop_reason, StopReason::MaxDuration { days: 5.0 });
    assert!(
        r.metrics.duration_days <= 5.01,
        "{}",
        r.metrics.duration_days
    );
}

#[test]
fn a_battery_that_empties_underwater_is_not_a_completed_plan() {
    let mut plan = transect(20_000.0, 90.0, 1_000.0);
    plan.initial_charge_percent = 0.2;
    plan.limits.stop_at_critical_battery = false;
    let r = fly_with(&plan, &DeepOcean);
    assert_eq!(r.metrics.stop_reason, StopReason::BatteryEmpty);
    assert_eq!(r.metrics.waypoints_hit, 0);
    assert!(
        r.metrics.energy_left_percent > -0.5,
        "{}",
        r.metrics.energy_left_percent
    );
}

#[test]
fn a_battery_already_below_critical_is_reported_at_once() {
    let mut plan = transect(20_000.0, 90.0, 1_000.0);
    plan.initial_charge_percent = 14.0;
    let r = fly_with(&plan, &DeepOcean);
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::CriticalBattery { percent: 15.0 }
    );
    assert_eq!(
        r.metrics.critical_battery_time_s,
        Some(r.metrics.start_time_s)
    );
    plan.limits.stop_at_critical_battery = false;
    let r = fly_with(&plan, &DeepOcean);
    assert_eq!(
        r.metrics.critical_battery_time_s,
        Some(r.metrics.start_time_s)
    );
}

#[test]
fn a_small_validation_distance_is_caught_between_step_ends() {
    // 300 s steps move the glider about 130 m: a 40 m circle lies between step ends.
    let vehicle = seaexplorer_with_turning_radius(0.01);
    let mut plan = transect(10_000.0, 0.0, 40.0);
    plan.time_step = TimeStep::Fixed { step_s: 300.0 };
    plan.current_compensation.enabled = false;
    let resolved = plan.validate(&vehicle, "test").unwrap();
    let mut steps: Vec<StepRecord> = Vec::new();
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&still_water(), &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut steps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics.stop_reason
    );
    assert_eq!(
        r.metrics.dives, 3,
        "the waypoint 10 km north is passed on the third dive"
    );
}

/// A seabed rising eastward: 1500 m at the origin, 1 m shallower every 10 m east.
struct Slope;

impl Bathymetry for Slope {
    fn seabed_depth_m(&self, p: GeoPoint) -> Option<f64> {
        let east_m = (p.lon_deg - ORIGIN.lon_deg) * 111_320.0 * ORIGIN.lat_deg.to_radians().cos();
        Some(1500.0 - east_m / 10.0)
    }
    fn describe(&self) -> String {
        "slope".into()
    }
}

#[test]
fn a_blind_glider_runs_into_a_rising_seabed() {
    let mut plan = transect(30_000.0, 90.0, 1_000.0);
    plan.payload_profiles[0].altimeter = false;
    let r = fly_with(&plan, &Slope);
    assert!(
        matches!(r.metrics.stop_reason, StopReason::Grounded { .. }),
        "{:?}",
        r.metrics.stop_reason
    );
    // With the altimeter it turns above the seabed and flies on until the water is too shallow.
    plan.payload_profiles[0].altimeter = true;
    let r = fly_with(&plan, &Slope);
    assert!(r.metrics.dives > 1);
}

#[test]
fn multi_yo_dives_over_water_shallower_than_z_top_surface_instead_of_idling() {
    let mut plan = transect(40_000.0, 90.0, 1_000.0);
    plan.navigation_profiles[0].z_top_m = Some(90.0);
    plan.navigation_profiles[0].yos_per_surfacing = 5;
    let shallow = FlatSeabed { depth_m: 100.0 };
    let r = fly_with(&plan, &shallow);
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics.stop_reason
    );
    assert_eq!(
        r.metrics.yos, r.metrics.dives,
        "one yo per dive when the bottom turn is above z_top"
    );
    plan.navigation_profiles[0].yos_per_surfacing = 1;
    let one = fly_with(&plan, &shallow);
    assert!((r.metrics.energy_left_percent - one.metrics.energy_left_percent).abs() < 2.0);
}

#[test]
fn hostile_plan_values_are_refused_not_panicked_on() {
    let vehicle = SeaExplorer::default_config();
    let base = glidepath::mission::scenarios::NICE_CALVI_TOML;
    let check = |text: &str, needle: &str| {
        let err = MissionPlan::parse(text, PlanFormat::Toml, "p.toml")
            .and_then(|p| p.validate(&vehicle, "p.toml").map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "'{err}' does not mention '{needle}'");
    };
    let saw = base.replace("vertical_speed_mps = 0.19    # 0.20 m/s at 20° needs ~512 cc, beyond the ±500 cc engine\npitch_deg = 20.0\nz_top_m = 10.0\nz_bottom_m = 1000.0", "saw = \"saw(Zé1000; BU+200; BD-200; PD20)\"");
    check(&saw, "saw");
    check(
        &base.replace("z_bottom_m = 1000.0", "z_bottom_m = 6000.0"),
        "depth rating",
    );
    check(
        &base.replace("vertical_speed_mps = 0.19", "vertical_speed_mps = 0.0002"),
        "vertical_speed_mps",
    );
    check(
        &base.replace("name = \"Calvi\"", "name = \"Nice\""),
        "more than one waypoint",
    );
}

#[test]
fn the_table_model_refuses_ballast_of_the_wrong_sign() {
    use glidepath::vehicle::{GlideDirection, Vehicle, VerticalTarget};
    let text = include_str!("../examples/seaexplorer-table.toml");
    let table = SeaExplorer::new(
        glidepath::vehicle::seaexplorer::SeaExplorerConfig::from_toml(text, "t").unwrap(),
    );
    assert!(
        table
            .steady_flight(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::Ballast { cc: 250.0 }
            )
            .is_err()
    );
    assert!(
        table
            .steady_flight(
                20.0,
                GlideDirection::Ascent,
                VerticalTarget::Ballast { cc: -250.0 }
            )
            .is_err()
    );
    assert!(
        table
            .steady_flight(
                20.0,
                GlideDirection::Ascent,
                VerticalTarget::Ballast { cc: 250.0 }
            )
            .is_ok()
    );
    let bad = text.replace(
        "ballast_limit_cc = 500.0      # [datasheet] ±500 ml buoyancy engine",
        "ballast_limit_cc = nan",
    );
    assert!(
        glidepath::vehicle::seaexplorer::SeaExplorerConfig::from_toml(&bad, "t")
            .unwrap_err()
            .to_string()
            .contains("ballast_limit_cc")
    );
}

#[test]
fn steps_near_a_pole_stay_on_the_globe() {
    let p = glidepath::geo::step_ned(GeoPoint::new(89.95, 10.0), 20_000.0, 0.0);
    assert!(p.lat_deg <= 90.0 && p.lat_deg > 89.7, "{p:?}");
}
