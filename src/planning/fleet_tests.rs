use super::*;
use crate::planning::tour::heuristic;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn euclid(p: &[(f64, f64)]) -> CostTable {
    CostTable::from_fn(p.len(), |i, j| {
        ((p[i].0 - p[j].0).powi(2) + (p[i].1 - p[j].1).powi(2)).sqrt()
    })
}

fn random_points(n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
        .collect()
}

/// Every target exactly once, each tour from its launch, costs and totals consistent.
fn check_plan(plan: &FleetPlan, costs: &CostTable, launches: &[NodeId], targets: &[NodeId]) {
    assert_eq!(plan.tours.len(), launches.len());
    let mut visited: Vec<NodeId> = Vec::new();
    for (t, &l) in plan.tours.iter().zip(launches) {
        assert_eq!(t.order[0], l);
        visited.extend(&t.order[1..]);
        assert!((t.cost - path_cost(costs, &t.order)).abs() < 1e-9);
        assert!(t.lower_bound <= t.cost + 1e-9);
    }
    visited.sort_unstable();
    let mut want = targets.to_vec();
    want.sort_unstable();
    assert_eq!(visited, want);
    let mk = plan.tours.iter().map(|t| t.cost).fold(0.0, f64::max);
    let tot: f64 = plan.tours.iter().map(|t| t.cost).sum();
    assert!((plan.makespan - mk).abs() < 1e-9 && (plan.total_cost - tot).abs() < 1e-9);
}

#[test]
fn random_fleets_cover_every_target_once() {
    for seed in 0..4 {
        let p = random_points(43, seed);
        let c = euclid(&p);
        let launches = [0, 1, 2];
        let targets: Vec<NodeId> = (3..43).collect();
        for obj in [FleetObjective::Makespan, FleetObjective::TotalCost] {
            let plan = fleet_tours(&c, &launches, &targets, obj).unwrap();
            check_plan(&plan, &c, &launches, &targets);
            assert_eq!(plan, fleet_tours(&c, &launches, &targets, obj).unwrap());
        }
    }
}

#[test]
fn makespan_beats_naive_nearest_launch_split() {
    for seed in 10..14 {
        let p = random_points(33, seed);
        let c = euclid(&p);
        let launches = [0, 1, 2];
        let targets: Vec<NodeId> = (3..33).collect();
        let plan = fleet_tours(&c, &launches, &targets, FleetObjective::Makespan).unwrap();
        let naive = launches
            .iter()
            .map(|&l| {
                let mut share = vec![l];
                share.extend(targets.iter().filter(|&&t| {
                    launches
                        .iter()
                        .min_by(|&&a, &&b| c.get(a, t).total_cmp(&c.get(b, t)))
                        == Some(&l)
                }));
                heuristic(&c.subset(&share), 0, 1).unwrap()[0].cost
            })
            .fold(0.0, f64::max);
        assert!(
            plan.makespan <= naive + 1e-9,
            "{} vs naive {naive}",
            plan.makespan
        );
    }
}

#[test]
fn one_glider_is_the_single_heuristic_tour() {
    let p = random_points(21, 5);
    let c = euclid(&p);
    let targets: Vec<NodeId> = (1..21).collect();
    let plan = fleet_tours(&c, &[0], &targets, FleetObjective::Makespan).unwrap();
    let single = &heuristic(&c, 0, 1).unwrap()[0];
    assert_eq!(plan.tours[0].order, single.order);
    assert_eq!(plan.tours[0].cost, single.cost);
    // Small shares are solved exactly.
    let small: Vec<NodeId> = (1..9).collect();
    let plan = fleet_tours(&c, &[0], &small, FleetObjective::TotalCost).unwrap();
    let exact = held_karp(&c.subset(&[0, 1, 2, 3, 4, 5, 6, 7, 8]), 0).unwrap();
    assert!((plan.total_cost - exact.cost).abs() < 1e-9);
    assert_eq!(plan.tours[0].lower_bound, plan.tours[0].cost);
}

#[test]
fn two_clusters_each_glider_takes_its_own() {
    // Launch 0 inside cluster A (around x = 0), launch 1 inside cluster B (around x = 200).
    let mut p = vec![(0.0, 0.0), (200.0, 0.0)];
    for k in 0..6 {
        p.push((-5.0 + 2.0 * k as f64, 3.0 * (k % 2) as f64));
        p.push((195.0 + 2.0 * k as f64, 3.0 * (k % 2) as f64));
    }
    let c = euclid(&p);
    let targets: Vec<NodeId> = (2..14).collect();
    for obj in [FleetObjective::Makespan, FleetObjective::TotalCost] {
        let plan = fleet_tours(&c, &[0, 1], &targets, obj).unwrap();
        check_plan(&plan, &c, &[0, 1], &targets);
        assert!(
            plan.tours[0].order[1..].iter().all(|&v| p[v].0 < 100.0),
            "{obj:?}"
        );
        assert!(
            plan.tours[1].order[1..].iter().all(|&v| p[v].0 > 100.0),
            "{obj:?}"
        );
    }
}

#[test]
fn makespan_objective_balances_where_total_does_not() {
    // Targets on a ring of radius 10 around two launches at the centre: one glider flying the
    // whole ring is cheapest in total, two half rings finish far sooner.
    let mut p = vec![(0.0, 0.0), (0.0, 0.01)];
    p.extend((0..16).map(|k| {
        let a = k as f64 * std::f64::consts::TAU / 16.0;
        (10.0 * a.cos(), 10.0 * a.sin())
    }));
    let c = euclid(&p);
    let targets: Vec<NodeId> = (2..18).collect();
    let mk = fleet_tours(&c, &[0, 1], &targets, FleetObjective::Makespan).unwrap();
    let tot = fleet_tours(&c, &[0, 1], &targets, FleetObjective::TotalCost).unwrap();
    check_plan(&mk, &c, &[0, 1], &targets);
    check_plan(&tot, &c, &[0, 1], &targets);
    assert!(
        mk.makespan < tot.makespan - 10.0,
        "{} vs {}",
        mk.makespan,
        tot.makespan
    );
    assert!(tot.total_cost < mk.total_cost);
    assert!(
        tot.tours.iter().any(|t| t.order.len() == 1),
        "total: one glider idles"
    );
    assert!(
        mk.tours.iter().all(|t| t.order.len() > 4),
        "makespan: both fly"
    );
}

#[test]
fn idle_glider_and_no_targets() {
    let p = vec![(0.0, 0.0), (1000.0, 0.0), (1.0, 0.0), (2.0, 1.0)];
    let c = euclid(&p);
    let plan = fleet_tours(&c, &[0, 1], &[2, 3], FleetObjective::TotalCost).unwrap();
    assert_eq!(plan.tours[1].order, [1]);
    assert_eq!(plan.tours[1].cost, 0.0);
    let none = fleet_tours(&c, &[0, 1], &[], FleetObjective::Makespan).unwrap();
    assert_eq!((none.makespan, none.total_cost), (0.0, 0.0));
}

#[test]
fn fleet_errors() {
    let c = euclid(&random_points(6, 1));
    let obj = FleetObjective::Makespan;
    assert_eq!(fleet_tours(&c, &[], &[1], obj), Err(TourError::NoNodes));
    assert_eq!(
        fleet_tours(&c, &[0], &[1, 9], obj),
        Err(TourError::StartOutOfRange { start: 9, n: 6 })
    );
    assert_eq!(
        fleet_tours(&c, &[0], &[1, 1], obj),
        Err(TourError::DuplicateNode { node: 1 })
    );
    assert_eq!(
        fleet_tours(&c, &[0, 2], &[1, 2], obj),
        Err(TourError::DuplicateNode { node: 2 })
    );
    let inf = CostTable::from_fn(4, |_, _| f64::INFINITY);
    assert_eq!(
        fleet_tours(&inf, &[0, 1], &[2, 3], obj),
        Err(TourError::NoPath)
    );
}
