//! The mission loop against closed-form answers: straight transects in still water, a uniform
//! cross-current with and without compensation, and a current stronger than the glider.

mod common;

use common::*;
use glidepath::dive::{NoSteps, StepRecord};
use glidepath::env::analytic::{DeepOcean, UniformCurrent, still_water};
use glidepath::env::{Current, Environment};
use glidepath::geo::{distance_and_bearing, heading_difference_deg, ned_between};
use glidepath::mission::{MissionState, StopReason, run_mission};
use glidepath::vehicle::Phase;

/// Horizontal distance and duration of one cycle of a resolved profile, from its phase speeds
/// and durations alone (no simulation). The inflections follow the ballast: while the oil
/// moves linearly the net buoyancy `n(t)` does, and the glider sinks or rises at
/// `w = w_glide √(|n| / |n_glide|)`, which integrates to two thirds of the glide's speed over
/// the time the net buoyancy takes to go from zero to the glide's. (For a vehicle whose
/// buoyancy does not change with depth: `constant_buoyancy_vehicle`.)
fn cycle_geometry(plan: &glidepath::mission::ResolvedPlan) -> (f64, f64) {
    let c = &plan.cycle_plans[0];
    let (d, u) = (&c.descent, &c.ascent);
    let t = &c.transitions;
    let trim = c.buoyancy.trim_cc;
    let (surface, dive, climb) = (
        t.surface_ballast_cc + trim,
        d.ballast_cc + trim,
        u.ballast_cc + trim,
    );
    let (w_d, w_u) = (d.vertical_speed_mps, u.vertical_speed_mps);
    // 110 at the surface: floats until the net buoyancy turns negative, then sinks.
    let sinking_s = t.inflect_down_at_surface_pump_s * (-dive) / (surface - dive);
    let z_110 = w_d
        * (2.0 / 3.0 * sinking_s
            + (t.inflect_down_at_surface_s - t.inflect_down_at_surface_pump_s));
    let t_down = (c.z_bottom_m - z_110) / w_d;
    // 118: sinks until neutral, then rises, then climbs at the glide's speed.
    let to_neutral_s = t.inflect_up_pump_s * (-dive) / (climb - dive);
    let z_118 = c.z_bottom_m + w_d * 2.0 / 3.0 * to_neutral_s
        - w_u
            * (2.0 / 3.0 * (t.inflect_up_pump_s - to_neutral_s)
                + (t.inflect_up_s - t.inflect_up_pump_s));
    let t_up = (z_118 - c.z_surface_m) / w_u;
    // 115: glides while it pumps, then noses down to the surface.
    let distance =
        d.horizontal_speed_mps * t_down + u.horizontal_speed_mps * (t_up + t.surfacing_pump_s);
    let duration = t.inflect_down_at_surface_s
        + t_down
        + t.inflect_up_s
        + t_up
        + t.surfacing_s
        + c.surface_time_s;
    (distance, duration)
}

/// The shipped SeaExplorer with another turning radius and no buoyancy change with depth, so
/// that its glides keep one speed and the cycle has a closed form.
fn constant_buoyancy_vehicle(radius_m: f64) -> glidepath::vehicle::seaexplorer::SeaExplorer {
    use glidepath::vehicle::seaexplorer::{Hydrodynamics, SeaExplorer};
    let mut c = seaexplorer_with_turning_radius(radius_m).config().clone();
    if let Hydrodynamics::SteadyGlide(m) = &mut c.hydrodynamics {
        m.density_cc_per_kg_m3 = 0.0;
        m.depth_cc_per_m = 0.0;
    }
    SeaExplorer::new(c)
}

#[test]
fn still_water_transect_matches_geometry() {
    // A negligible turning radius isolates the geometry from the heading dynamics.
    let vehicle = constant_buoyancy_vehicle(0.01);
    let plan = transect(60_000.0, 63.0, 1_000.0)
        .validate(&vehicle, "test")
        .unwrap();
    let water = still_water();
    let env = Environment::new(&water, &DeepOcean);
    let r = run_mission(
        &plan,
        &vehicle,
        env,
        MissionState::at_launch(&plan),
        &mut NoSteps,
    );
    assert_eq!(r.metrics.stop_reason, StopReason::PlanComplete);
    let (cycle_m, cycle_s) = cycle_geometry(&plan);
    let dives = r.metrics.dives as f64;
    let m = &r.metrics;
    assert!(
        rel_err(m.distance_through_water_km * 1e3, dives * cycle_m) < 0.005,
        "{} vs {}",
        m.distance_through_water_km,
        dives * cycle_m / 1e3
    );
    assert!(rel_err(m.end_time_s - m.start_time_s, dives * cycle_s) < 0.005);
    // In still water the track is the straight geodesic: over-ground equals through-water and
    // the glider ends on the bearing to the waypoint.
    let (straight_m, bearing) = distance_and_bearing(plan.start, r.final_state.glider.position);
    assert!(
        rel_err(straight_m, m.distance_through_water_km * 1e3) < 0.005,
        "{straight_m}"
    );
    assert!(
        heading_difference_deg(bearing, 63.0).abs() < 0.5,
        "{bearing}"
    );
    // The waypoint is hit on the dive that brings the track within 1 km of it.
    let needed = (60_000.0 - 1_000.0) / cycle_m;
    assert_eq!(
        r.metrics.dives,
        needed.ceil() as u32,
        "needed {needed} cycles"
    );
}

#[test]
fn cross_current_with_compensation_matches_the_uniform_current_oracle() {
    let vehicle = constant_buoyancy_vehicle(0.01);
    let radius_m = 1_000.0;
    let distance_m = 100_000.0;
    // The oracle's constant heading divides by the cycle's mean speed through water.
    let mut plan = transect(distance_m, 90.0, radius_m);
    plan.current_compensation.speed = glidepath::mission::plan::CompensationSpeed::CycleMean;
    let plan = plan.validate(&vehicle, "test").unwrap();
    let current = Current {
        east_mps: 0.0,
        north_mps: 0.1,
    };
    let field = UniformCurrent(current);
    let env = Environment::new(&field, &DeepOcean);
    let r = run_mission(
        &plan,
        &vehicle,
        env,
        MissionState::at_launch(&plan),
        &mut NoSteps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics
    );
    let hit = &r.final_state.waypoints_hit[0];
    let travel_s = hit.time_s - plan.start_time_s;

    // docs/models.md §4: constant heading is time-optimal in a uniform current;
    // 1/T = [d·w + sqrt((d·w)² + |d|² (V² − |w|²))] / |d|², with V the cycle-mean speed through
    // water (transitions and surface time included, as the current acts throughout).
    let (cycle_m, cycle_s) = cycle_geometry(&plan);
    let v = cycle_m / cycle_s;
    let d = distance_m - radius_m;
    let (dx, dy) = (d, 0.0); // east, north
    let (wx, wy) = (current.east_mps, current.north_mps);
    let dw = dx * wx + dy * wy;
    let d2 = dx * dx + dy * dy;
    let oracle_s = d2 / (dw + (dw * dw + d2 * (v * v - wx * wx - wy * wy)).sqrt());
    eprintln!(
        "travel {travel_s:.0} s, oracle {oracle_s:.0} s, max cross-track {:.0} m",
        r.metrics.max_cross_track_m
    );
    assert!(
        rel_err(travel_s, oracle_s) < 0.02,
        "travel {travel_s:.0} s, oracle {oracle_s:.0} s"
    );
    // The glider crabbed south of east once it had a current estimate.
    let later = &r.surfacings[3];
    assert!(
        later.commanded_heading_deg > 95.0 && later.commanded_heading_deg < 130.0,
        "{later:?}"
    );
    // It held the line: the cross-track error stays a fraction of one cycle's drift.
    assert!(
        r.metrics.max_cross_track_m < 0.1 * cycle_s * 1.5 + 500.0,
        "{}",
        r.metrics.max_cross_track_m
    );
}

#[test]
fn without_compensation_the_drift_is_current_times_time() {
    let vehicle = seaexplorer_with_turning_radius(0.01);
    let mut plan = transect(40_000.0, 90.0, 1_000.0);
    plan.current_compensation.enabled = false;
    let plan = plan.validate(&vehicle, "test").unwrap();
    let current = Current {
        east_mps: 0.05,
        north_mps: -0.12,
    };
    let field = UniformCurrent(current);
    let mut steps: Vec<StepRecord> = Vec::new();
    let r = run_mission(
        &plan,
        &vehicle,
        Environment::new(&field, &DeepOcean),
        MissionState::at_launch(&plan),
        &mut steps,
    );
    assert!(r.surfacings.len() >= 3);
    let mut cycle_start = plan.start_time_s;
    for s in &r.surfacings {
        let end = steps.iter().rev().find(|x| x.dive == s.dive).unwrap();
        let elapsed = end.time_s - cycle_start;
        let (n, e) = ned_between(end.dead_reckoned, end.position);
        assert!(
            (n - current.north_mps * elapsed).abs() < 0.5,
            "dive {}: north drift {n} vs {}",
            s.dive,
            current.north_mps * elapsed
        );
        assert!(
            (e - current.east_mps * elapsed).abs() < 0.5,
            "dive {}: east drift {e}",
            s.dive
        );
        // The estimate the glider forms is the current itself.
        assert!((s.current_estimate.north_mps - current.north_mps).abs() < 1e-3);
        // Every dive steers the plain bearing.
        assert_eq!(s.commanded_heading_deg, s.bearing_deg);
        cycle_start = end.time_s;
    }
}

#[test]
fn a_current_stronger_than_the_glider_makes_the_waypoint_unreachable() {
    let vehicle = seaexplorer_with_turning_radius(0.01);
    let plan = transect(80_000.0, 90.0, 1_000.0)
        .validate(&vehicle, "test")
        .unwrap();
    let field = UniformCurrent::new(0.0, 0.8);
    let r = run_mission(
        &plan,
        &vehicle,
        Environment::new(&field, &DeepOcean),
        MissionState::at_launch(&plan),
        &mut NoSteps,
    );
    match &r.metrics.stop_reason {
        StopReason::WaypointUnreachable { waypoint, detail } => {
            assert_eq!(waypoint, "B");
            assert!(detail.contains("stronger"), "{detail}");
        }
        other => panic!("expected unreachable, got {other:?}"),
    }
    assert_eq!(r.metrics.waypoints_hit, 0);
}

#[test]
fn heading_turns_at_speed_over_turning_radius() {
    let vehicle = seaexplorer_with_turning_radius(50.0);
    let mut plan = transect(30_000.0, 0.0, 1_000.0);
    plan.time_step = glidepath::dive::TimeStep::Fixed { step_s: 1.0 };
    let plan = plan.validate(&vehicle, "test").unwrap();
    let mut steps: Vec<StepRecord> = Vec::new();
    let _ = run_mission(
        &plan,
        &vehicle,
        Environment::new(&still_water(), &DeepOcean),
        MissionState::at_launch(&plan),
        &mut steps,
    );
    let vx = plan.cycle_plans[0].descent.horizontal_speed_mps;
    let rate_deg_s = (vx / 50.0).to_degrees();
    let descent: Vec<&StepRecord> = steps
        .iter()
        .filter(|s| s.dive == 1 && s.phase == Phase::Descent)
        .collect();
    let turning: Vec<f64> = descent
        .windows(2)
        .map(|w| {
            heading_difference_deg(w[0].heading_deg, w[1].heading_deg).abs()
                / (w[1].time_s - w[0].time_s)
        })
        .filter(|r| *r > 1e-6)
        .collect();
    assert!(
        !turning.is_empty(),
        "the first dive starts off course and turns"
    );
    // Full-rate turning steps turn at exactly V/R; the last one finishes the turn.
    let full: Vec<&f64> = turning
        .iter()
        .filter(|r| (**r - rate_deg_s).abs() < 1e-6)
        .collect();
    assert!(
        full.len() + 1 >= turning.len(),
        "{turning:?} vs {rate_deg_s}"
    );
    assert!(
        descent.last().unwrap().heading_deg.abs() < 1e-6
            || (descent.last().unwrap().heading_deg - 360.0).abs() < 1e-6
    );
}

#[test]
fn local_radii_steps_track_the_geodesic_steps() {
    // The same 60 km transect in a cross-current, stepped both ways: the fast local-radii
    // update and a full geodesic solution per step end within a metre of each other.
    let vehicle = seaexplorer_with_turning_radius(50.0);
    let field = UniformCurrent::new(0.03, 0.08);
    let run = |update| {
        let mut plan = transect(60_000.0, 135.0, 1_000.0);
        plan.position_update = update;
        let plan = plan.validate(&vehicle, "test").unwrap();
        run_mission(
            &plan,
            &vehicle,
            Environment::new(&field, &DeepOcean),
            MissionState::at_launch(&plan),
            &mut NoSteps,
        )
    };
    let (a, b) = (
        run(glidepath::geo::PositionUpdate::LocalRadii),
        run(glidepath::geo::PositionUpdate::Geodesic),
    );
    assert_eq!(a.metrics.dives, b.metrics.dives);
    let gap =
        glidepath::geo::distance_m(a.final_state.glider.position, b.final_state.glider.position);
    assert!(gap < 1.0, "the two steppers end {gap} m apart");
}
