//! Path planning against oracles: the matrix in still water (symmetric, whole cycles of the
//! glider's own speed and overheads) and in a uniform current (the closed-form crossing), the
//! time-dependent route against an exhaustive search on a flown matrix, a route around a jet
//! against the great circle when both are flown, the profile chosen per leg under a surface jet,
//! a lawn mower that visits every node once, and plans that fly and go to a `.msn`.

mod common;

use common::*;
use glidepath::env::analytic::{DeepOcean, UniformCurrent, still_water};
use glidepath::env::{Current, CurrentField, Environment};
use glidepath::geo::{GeoPoint, distance_m};
use glidepath::mission::plan::CompensationSpeed;
use glidepath::mission::{MissionPlan, MissionState, ResolvedPlan, StopReason, run_mission_cycles};
use glidepath::planning::cost::{ClosedFormCost, Criterion, SimulatedCost, TravelCost};
use glidepath::planning::graph::{DepthNeed, Graph, GridSpec, Neighbourhood};
use glidepath::planning::matrix::{CostMatrix, fly_rows};
use glidepath::planning::nogo::NoGoZones;
use glidepath::planning::planned::{Estimate, PlannedLeg, confirm, path_plan};
use glidepath::planning::planner::{TourMethod, plan_route, plan_tour};
use glidepath::planning::route::{Objective, exhaustive_route, fastest_route};
use glidepath::vehicle::seaexplorer::SeaExplorer;

const VALIDATION_M: f64 = 200.0;

fn need() -> DepthNeed {
    DepthNeed {
        min_depth_m: 40.0,
        leg_sample_m: 500.0,
    }
}

/// A template with a 150 m profile (short cycles) compensating from the first dive with the
/// cycle-mean speed (the time-optimal constant heading of a uniform current).
fn template() -> MissionPlan {
    let mut plan = transect(20_000.0, 90.0, VALIDATION_M);
    plan.navigation_profiles = vec![profile("shallow", 150.0, 1)];
    for s in &mut plan.segments {
        s.navigation_profile = "shallow".into();
    }
    plan.current_compensation.from_dive = 1;
    plan.current_compensation.speed = CompensationSpeed::CycleMean;
    plan
}

/// Distance over ground and through water (m) and duration (s) of one still-water cycle of
/// the template's profile, after a first cycle (which starts with a turn from a random
/// heading).
fn one_cycle(vehicle: &SeaExplorer, plan: &ResolvedPlan) -> (f64, f64, f64) {
    let water = still_water();
    let env = Environment::new(&water, &DeepOcean);
    let first = run_mission_cycles(
        plan,
        vehicle,
        env,
        MissionState::at_launch(plan),
        &mut glidepath::dive::NoSteps,
        Some(1),
    );
    let s0 = first.final_state.clone();
    let second = run_mission_cycles(
        plan,
        vehicle,
        env,
        s0.clone(),
        &mut glidepath::dive::NoSteps,
        Some(1),
    );
    let g = &second.final_state.glider;
    (
        g.distance_over_ground_m - s0.glider.distance_over_ground_m,
        g.distance_through_water_m - s0.glider.distance_through_water_m,
        g.time_s - s0.glider.time_s,
    )
}

/// A 3 × 3 grid around `ORIGIN` with `spacing_m` between rows and columns.
fn grid(spacing_m: f64) -> Vec<glidepath::planning::graph::Node> {
    let dlat = spacing_m / 110_600.0;
    let dlon = spacing_m / (111_320.0 * ORIGIN.lat_deg.to_radians().cos());
    GridSpec {
        lat_min_deg: ORIGIN.lat_deg - dlat,
        lon_min_deg: ORIGIN.lon_deg - dlon,
        lat_max_deg: ORIGIN.lat_deg + dlat,
        lon_max_deg: ORIGIN.lon_deg + dlon,
        rows: 3,
        cols: 3,
    }
    .nodes()
}

#[test]
fn in_still_water_the_matrix_is_symmetric_and_counts_whole_cycles() {
    // A negligible turning radius isolates the geometry from the turn out of the random surface
    // heading.
    let vehicle = seaexplorer_with_turning_radius(0.01);
    let plan = template().validate(&vehicle, "t").unwrap();
    let (per_cycle_m, _, cycle_s) = one_cycle(&vehicle, &plan);
    // Legs end when the track first comes within the validation distance, at the end of that
    // cycle: half a cycle of margin either side of a whole number of cycles.
    let spacing = VALIDATION_M + 8.5 * per_cycle_m;
    let graph = Graph::build(
        grid(spacing),
        Neighbourhood::Four,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    assert_eq!(graph.edges.len(), 24);
    let water = still_water();
    let cost = SimulatedCost::new(
        &vehicle,
        Environment::new(&water, &DeepOcean),
        &plan,
        VALIDATION_M,
    );
    let m = CostMatrix::fly(&graph, &cost, &[plan.start_time_s], &|_| {});
    assert!(m.failures.is_empty(), "{:?}", m.failures);
    for (e, &(a, b)) in m.edges.iter().enumerate() {
        let c = m.get(e, 0, 0).unwrap();
        let back = m.get(m.edge_between(b, a).unwrap(), 0, 0).unwrap();
        assert!(
            (c.time_s - back.time_s).abs() < 1.0,
            "{a}->{b}: {} against {}",
            c.time_s,
            back.time_s
        );
        let d = distance_m(graph.nodes[a].position(), graph.nodes[b].position());
        let cycles = ((d - VALIDATION_M) / per_cycle_m).ceil();
        let expected = cycles * cycle_s;
        // The first cycle turns from a random heading: a few percent of one cycle.
        assert!(
            (c.time_s - expected).abs() < 0.1 * cycle_s,
            "{a}->{b}: {:.0} s flown, {expected:.0} s = {cycles} cycles of {cycle_s:.0} s",
            c.time_s
        );
        assert!(c.distance_ground_m > d - VALIDATION_M && c.distance_ground_m < d + per_cycle_m);
    }
}

#[test]
fn in_a_uniform_current_each_leg_takes_the_closed_form_crossing() {
    let vehicle = seaexplorer_with_turning_radius(0.01);
    let plan = template().validate(&vehicle, "t").unwrap();
    let (per_cycle_m, water_per_cycle_m, cycle_s) = one_cycle(&vehicle, &plan);
    let spacing = VALIDATION_M + 10.5 * per_cycle_m;
    let graph = Graph::build(
        grid(spacing),
        Neighbourhood::Four,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    let w = Current {
        east_mps: 0.10,
        north_mps: -0.05,
    };
    let field = UniformCurrent(w);
    let simulated = SimulatedCost::new(
        &vehicle,
        Environment::new(&field, &DeepOcean),
        &plan,
        VALIDATION_M,
    );
    let closed = ClosedFormCost {
        speed_through_water_mps: water_per_cycle_m / cycle_s,
        current: w,
        mean_power_w: 1.0,
        validation_distance_m: VALIDATION_M,
        profiles: vec!["shallow".into()],
    };
    let depart = [plan.start_time_s];
    let flown = CostMatrix::fly(&graph, &simulated, &depart, &|_| {});
    let oracle = CostMatrix::fly(&graph, &closed, &depart, &|_| {});
    let still = spacing / (water_per_cycle_m / cycle_s);
    let mut against_still = 0.0f64;
    for e in 0..flown.edges.len() {
        let (sim, cf) = (flown.get(e, 0, 0).unwrap(), oracle.get(e, 0, 0).unwrap());
        // Legs end at the end of a cycle: up to one cycle after the crossing.
        assert!(
            sim.time_s > cf.time_s - 0.25 * cycle_s && sim.time_s < cf.time_s + 1.25 * cycle_s,
            "leg {e} {:?}: {:.0} s flown, {:.0} s closed form (cycle {cycle_s:.0} s)",
            flown.edges[e],
            sim.time_s,
            cf.time_s
        );
        against_still = against_still.max((cf.time_s - still).abs());
    }
    // The current matters more than the tolerance: the oracle is not the still-water one.
    assert!(against_still > 3.0 * cycle_s, "{against_still} s");
    // The trait serves planners alike: the closed form's table has the same shape.
    assert_eq!(oracle.closure(Criterion::Time, 0).len(), 9);
}

#[test]
fn rows_flown_in_blocks_make_the_same_matrix() {
    let vehicle = SeaExplorer::default_config();
    let plan = template().validate(&vehicle, "t").unwrap();
    let graph = Graph::build(
        grid(3000.0),
        Neighbourhood::Eight,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    let field = UniformCurrent::new(0.05, 0.02);
    let cost = SimulatedCost::new(
        &vehicle,
        Environment::new(&field, &DeepOcean),
        &plan,
        VALIDATION_M,
    );
    let departs = [plan.start_time_s, plan.start_time_s + 6.0 * 3600.0];
    let whole = CostMatrix::fly(&graph, &cost, &departs, &|_| {});
    let mut flown = fly_rows(&graph, &cost, &departs, 5..9, &|_| {});
    flown.extend(fly_rows(&graph, &cost, &departs, 0..5, &|_| {}));
    let blocks = CostMatrix::assemble(&graph, cost.profiles().to_vec(), departs.to_vec(), flown);
    assert_eq!(blocks, whole);
    // A block never flown is reported, not made up.
    let partial = CostMatrix::assemble(
        &graph,
        cost.profiles().to_vec(),
        departs.to_vec(),
        fly_rows(&graph, &cost, &departs, 0..5, &|_| {}),
    );
    assert!(
        !partial.failures.is_empty() && partial.failures.iter().all(|f| f.reason == "not flown")
    );
}

/// The synthetic Ligurian Sea matrix over a small grid, three departures 8 h apart.
fn ligurian(vehicle: &SeaExplorer, rows: usize, cols: usize) -> (Graph, CostMatrix, ResolvedPlan) {
    let template = glidepath::mission::scenarios::sea041();
    let sea = glidepath::mission::scenarios::ligurian_sea_for(&template);
    let plan = template.validate(vehicle, "t").unwrap();
    let spec = GridSpec {
        lat_min_deg: 43.40,
        lon_min_deg: 7.27,
        lat_max_deg: 43.58,
        lon_max_deg: 7.58,
        rows,
        cols,
    };
    let graph = Graph::build(
        spec.nodes(),
        Neighbourhood::Eight,
        &sea,
        need(),
        &NoGoZones::default(),
    );
    let cost = SimulatedCost::new(vehicle, Environment::new(&sea, &sea), &plan, 2500.0);
    let departs: Vec<f64> = (0..3)
        .map(|k| plan.start_time_s + k as f64 * 8.0 * 3600.0)
        .collect();
    let m = CostMatrix::fly(&graph, &cost, &departs, &|_| {});
    (graph, m, plan)
}

#[test]
fn the_time_dependent_route_equals_an_exhaustive_search_on_a_flown_matrix() {
    let vehicle = SeaExplorer::default_config();
    let (_, m, plan) = ligurian(&vehicle, 3, 3);
    assert!(m.failures.is_empty(), "{:?}", m.failures);
    let adj = m.adjacency();
    for (from, to) in [(0, 8), (8, 0), (2, 6), (3, 5)] {
        for k in 0..4 {
            let depart = plan.start_time_s + k as f64 * 5.0 * 3600.0;
            let fast = fastest_route(&adj, &m, from, to, depart, |_| 0.0).unwrap();
            let all = exhaustive_route(&adj, &m, from, to, depart, Objective::Time).unwrap();
            assert!(
                (fast.arrival_s - all.arrival_s).abs() < 1e-6,
                "{from}->{to} at +{k}×5 h: {} against {}",
                fast.arrival_s,
                all.arrival_s
            );
            // FIFO: leaving an hour later never arrives sooner.
            let later = fastest_route(&adj, &m, from, to, depart + 3600.0, |_| 0.0).unwrap();
            assert!(later.arrival_s >= fast.arrival_s - 1e-6);
        }
    }
}

/// A jet flowing east at `east_mps` (west when negative) in a band `half_width_m` either side
/// of the latitude of `ORIGIN`, in the upper `depth_m`, nothing elsewhere.
struct Jet {
    depth_m: f64,
    half_width_m: f64,
    east_mps: f64,
}

impl CurrentField for Jet {
    fn current_at(&self, _t: f64, depth_m: f64, p: GeoPoint) -> Current {
        let y = (p.lat_deg - ORIGIN.lat_deg) * 110_600.0;
        if depth_m <= self.depth_m && y.abs() <= self.half_width_m {
            Current {
                east_mps: self.east_mps,
                north_mps: 0.0,
            }
        } else {
            Current::ZERO
        }
    }
    fn describe(&self) -> String {
        "test jet".into()
    }
}

/// A 5 × 9 grid 4 km apart centred on `ORIGIN`, and A (west end) and B (east end) of its
/// middle row.
fn jet_grid() -> (Vec<glidepath::planning::graph::Node>, usize, usize) {
    let (dlat, dlon) = (
        2.0 * 4000.0 / 110_600.0,
        4.0 * 4000.0 / (111_320.0 * ORIGIN.lat_deg.to_radians().cos()),
    );
    let spec = GridSpec {
        lat_min_deg: ORIGIN.lat_deg - dlat,
        lon_min_deg: ORIGIN.lon_deg - dlon,
        lat_max_deg: ORIGIN.lat_deg + dlat,
        lon_max_deg: ORIGIN.lon_deg + dlon,
        rows: 5,
        cols: 9,
    };
    (spec.nodes(), 18, 26)
}

#[test]
fn around_a_jet_the_route_beats_the_great_circle_when_both_are_flown() {
    let vehicle = SeaExplorer::default_config();
    let mut t = template();
    t.limits.max_duration_days = 30.0;
    let plan = t.validate(&vehicle, "t").unwrap();
    // Against the glider's 0.28 m/s mean speed through water, along the great circle.
    let jet = Jet {
        depth_m: 10_000.0,
        half_width_m: 2500.0,
        east_mps: -0.18,
    };
    let env = Environment::new(&jet, &DeepOcean);
    let (nodes, a, b) = jet_grid();
    let graph = Graph::build(
        nodes,
        Neighbourhood::Eight,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    let cost = SimulatedCost::new(&vehicle, env, &plan, VALIDATION_M);
    let m = CostMatrix::fly(&graph, &cost, &[plan.start_time_s], &|_| {});
    let (route, path) = plan_route(&m, a, b, Objective::Time, plan.start_time_s)
        .unwrap_or_else(|e| panic!("{e}: {:?}", &m.failures[..m.failures.len().min(8)]));
    assert!(
        route
            .legs
            .iter()
            .any(|l| m.nodes[l.to].cell.unwrap().0 != 2),
        "the route leaves the jet's row: {:?}",
        path.order
    );
    let fly = |legs: &[PlannedLeg]| {
        let p = path_plan(&t, "t", t.start_time, &graph.nodes, a, legs, VALIDATION_M);
        let estimate = Estimate {
            duration_days: 1.0,
            energy_wh: 0.0,
            distance_km: 0.0,
        };
        confirm(p, estimate, &vehicle, env).unwrap().flown
    };
    let routed = fly(&path.legs);
    let direct = fly(&[PlannedLeg { to: b, profile: 0 }]);
    assert_eq!(routed.stop_reason, StopReason::PlanComplete);
    assert!(
        direct.stop_reason != StopReason::PlanComplete
            || routed.duration_days < 0.8 * direct.duration_days,
        "route {:.2} d against the great circle {:.2} d ({})",
        routed.duration_days,
        direct.duration_days,
        direct.stop_reason
    );
    // The planner's estimate is what flying the plan gives, within a cycle per leg.
    assert!(
        (routed.duration_days - path.estimate.duration_days).abs()
            < 0.2 * path.estimate.duration_days,
        "flown {:.2} d, estimated {:.2} d",
        routed.duration_days,
        path.estimate.duration_days
    );
}

#[test]
fn the_profile_is_chosen_per_leg_with_a_surface_jet_and_against_it() {
    let vehicle = SeaExplorer::default_config();
    let mut t = template();
    t.navigation_profiles = vec![profile("shallow", 100.0, 1), profile("deep", 600.0, 1)];
    for s in &mut t.segments {
        s.navigation_profile = "shallow".into();
    }
    let plan = t.validate(&vehicle, "t").unwrap();
    // An eastward jet in the upper 150 m everywhere.
    let jet = Jet {
        depth_m: 150.0,
        half_width_m: 1e9,
        east_mps: 0.2,
    };
    let (nodes, a, b) = jet_grid();
    let graph = Graph::build(
        nodes,
        Neighbourhood::Four,
        &DeepOcean,
        need(),
        &NoGoZones::default(),
    );
    let cost = SimulatedCost::new(&vehicle, Environment::new(&jet, &DeepOcean), &plan, 1500.0);
    let m = CostMatrix::fly(&graph, &cost, &[plan.start_time_s], &|_| {});
    let share = |from: usize, to: usize, profile: usize| {
        let (route, _) = plan_route(&m, from, to, Objective::Time, plan.start_time_s).unwrap();
        route.legs.iter().filter(|l| l.profile == profile).count() as f64 / route.legs.len() as f64
    };
    // East, with the jet: in it. West, against it: under it.
    assert!(share(a, b, 0) > 0.5, "east: {} shallow", share(a, b, 0));
    assert!(share(b, a, 1) > 0.5, "west: {} deep", share(b, a, 1));
    // In still water the deep profile is the faster: the shallow one is chosen for the jet.
    let water = still_water();
    let calm = SimulatedCost::new(
        &vehicle,
        Environment::new(&water, &DeepOcean),
        &plan,
        1500.0,
    );
    let (pa, pb) = (m.nodes[a].position(), m.nodes[a + 1].position());
    let shallow_calm = calm.travel(pa, pb, 0, plan.start_time_s).unwrap();
    let deep_calm = calm.travel(pa, pb, 1, plan.start_time_s).unwrap();
    assert!(
        deep_calm.time_s < shallow_calm.time_s,
        "{deep_calm:?} {shallow_calm:?}"
    );
}

#[test]
fn a_lawn_mower_visits_every_node_once_and_its_plan_flies_and_goes_to_a_msn() {
    let vehicle = SeaExplorer::default_config();
    let (graph, m, plan) = ligurian(&vehicle, 3, 4);
    let template = glidepath::mission::scenarios::sea041();
    for start in [0, 3, 5, 11] {
        let path = plan_tour(
            &graph,
            &m,
            start,
            TourMethod::Lawnmower,
            Criterion::Time,
            plan.start_time_s,
        )
        .unwrap();
        let mut seen = path.order.clone();
        seen.sort_unstable();
        assert_eq!(
            seen,
            (0..graph.nodes.len()).collect::<Vec<_>>(),
            "from {start}"
        );
        assert_eq!(path.order[0], start);
        assert!(path.lower_bound <= path.cost + 1e-9);
    }
    let path = plan_tour(
        &graph,
        &m,
        0,
        TourMethod::Exact,
        Criterion::Time,
        plan.start_time_s,
    )
    .unwrap();
    let mower = plan_tour(
        &graph,
        &m,
        0,
        TourMethod::Lawnmower,
        Criterion::Time,
        plan.start_time_s,
    )
    .unwrap();
    assert!(path.cost <= mower.cost + 1e-6 && path.gap.abs() < 1e-9);
    let p = path_plan(
        &template,
        "tour",
        template.start_time,
        &graph.nodes,
        0,
        &path.legs,
        2500.0,
    );
    let sea = glidepath::mission::scenarios::ligurian_sea_for(&template);
    let c = confirm(p, path.estimate, &vehicle, Environment::new(&sea, &sea)).unwrap();
    assert_eq!(c.flown.stop_reason, StopReason::PlanComplete);
    assert_eq!(c.flown.segments_completed, path.legs.len());
    let written = glidepath::mission::seaexplorer::msn::write_msn(&c.plan, 7).unwrap();
    assert_eq!(written.text.matches("=wp(").count(), path.legs.len());
}
