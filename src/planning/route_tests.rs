//! Tests for the time-dependent routing: against the exhaustive oracle on random small graphs,
//! FIFO, per-edge profile choice, edge cases, and a 100×100 grid against static Dijkstra.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::f64::consts::TAU;

/// Travel time `base + amp·sin(ω t + φ)`: FIFO because `amp·ω < 1` keeps arrival increasing.
#[derive(Debug, Clone, Copy)]
struct Wave {
    base_s: f64,
    amp_s: f64,
    omega_per_s: f64,
    phase: f64,
    base_wh: f64,
    amp_wh: f64,
    energy_omega_per_s: f64,
    energy_phase: f64,
}

/// How energy varies with the departure time.
#[derive(Debug, Clone, Copy, PartialEq)]
enum EnergyShape {
    /// `base + amp·sin(ω t + φ)`: leaving later can be cheaper.
    Oscillating,
    /// `base + amp·(t + (sin(ω t + φ) − sin φ)/ω)`: wavy but never cheaper later (and `base`
    /// at t = 0, so `base` is a lower bound for t >= 0).
    NonDecreasing,
}

struct SineCosts {
    /// `[edge][profile]`; None: blocked.
    waves: Vec<Vec<Option<Wave>>>,
    profiles: usize,
    shape: EnergyShape,
}

impl TimeDependentCosts for SineCosts {
    fn profiles(&self) -> usize {
        self.profiles
    }

    fn traverse(&self, edge: EdgeId, profile: usize, depart_s: f64) -> Option<Traversal> {
        let w = self.waves[edge][profile]?;
        let arrival_s = depart_s + w.base_s + w.amp_s * (w.omega_per_s * depart_s + w.phase).sin();
        let e_arg = w.energy_omega_per_s * depart_s + w.energy_phase;
        let energy_wh = match self.shape {
            EnergyShape::Oscillating => w.base_wh + w.amp_wh * e_arg.sin(),
            EnergyShape::NonDecreasing => {
                w.base_wh
                    + w.amp_wh
                        * (depart_s + (e_arg.sin() - w.energy_phase.sin()) / w.energy_omega_per_s)
            }
        };
        Some(Traversal {
            arrival_s,
            energy_wh,
        })
    }
}

/// `(from, to, depart_s)`.
type Query = (NodeId, NodeId, f64);

/// A random graph of 6–9 nodes with 1–3 profiles, and 4 random queries on it.
fn random_case(seed: u64, shape: EnergyShape) -> (Adjacency, SineCosts, Vec<Query>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nodes = rng.random_range(6..=9);
    let profiles = rng.random_range(1..=3);
    let mut adj = Adjacency::new(nodes);
    for u in 0..nodes {
        for v in 0..nodes {
            if u != v && rng.random_bool(0.3) {
                adj.add_edge(u, v);
                // Parallel edges: the searches must not assume one edge per node pair.
                if rng.random_bool(0.1) {
                    adj.add_edge(u, v);
                }
            }
        }
    }
    let wave = |rng: &mut ChaCha8Rng| {
        let omega_per_s = TAU / rng.random_range(600.0..7200.0);
        let base_s = rng.random_range(300.0..3000.0);
        let base_wh = rng.random_range(1.0..10.0);
        Wave {
            base_s,
            amp_s: (rng.random_range(0.0..0.95) / omega_per_s).min(0.9 * base_s),
            omega_per_s,
            phase: rng.random_range(0.0..TAU),
            base_wh,
            amp_wh: match shape {
                EnergyShape::Oscillating => rng.random_range(0.0..0.9) * base_wh,
                EnergyShape::NonDecreasing => rng.random_range(0.0..2e-4),
            },
            energy_omega_per_s: TAU / rng.random_range(600.0..7200.0),
            energy_phase: rng.random_range(0.0..TAU),
        }
    };
    let waves = (0..adj.edges())
        .map(|_| {
            let blocked = |rng: &mut ChaCha8Rng| rng.random_bool(0.1);
            (0..profiles)
                .map(|_| (!blocked(&mut rng)).then(|| wave(&mut rng)))
                .collect()
        })
        .collect();
    let queries = (0..4)
        .map(|_| {
            let (from, to) = (rng.random_range(0..nodes), rng.random_range(0..nodes));
            // Negative times too (the heap key must order them), except where the energy
            // bound used with NonDecreasing holds only from t = 0.
            let earliest_s = if shape == EnergyShape::Oscillating {
                -5000.0
            } else {
                0.0
            };
            (from, to, rng.random_range(earliest_s..10_000.0))
        })
        .collect();
    let costs = SineCosts {
        waves,
        profiles,
        shape,
    };
    (adj, costs, queries)
}

/// Legs chain from `from` to `to` over real edges, each leg is what the costs say for its
/// departure, and the totals add up.
fn assert_consistent(adj: &Adjacency, costs: &impl TimeDependentCosts, r: &Route, q: Query) {
    let (from, to, depart_s) = q;
    assert_eq!(r.depart_s, depart_s);
    let mut at = (from, depart_s, 0.0);
    for leg in &r.legs {
        assert_eq!((leg.from, leg.depart_s), (at.0, at.1), "not chained: {r:?}");
        assert!(adj.out(leg.from).contains(&(leg.to, leg.edge)));
        let t = costs.traverse(leg.edge, leg.profile, leg.depart_s).unwrap();
        assert_eq!((t.arrival_s, t.energy_wh), (leg.arrival_s, leg.energy_wh));
        at = (leg.to, leg.arrival_s, at.2 + leg.energy_wh);
    }
    assert_eq!((at.0, at.1), (to, r.arrival_s));
    assert!((at.2 - r.energy_wh).abs() < 1e-9);
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Static lower bounds to `to` from per-edge minimum costs (Dijkstra on reversed edges):
/// admissible and consistent.
fn reverse_bounds(
    adj: &Adjacency,
    edge_min: impl Fn(EdgeId) -> Option<f64>,
    to: NodeId,
) -> Vec<f64> {
    let mut rev = Adjacency::new(adj.nodes());
    let mut rev_w = Vec::new();
    for u in 0..adj.nodes() {
        for &(v, e) in adj.out(u) {
            if let Some(w) = edge_min(e) {
                rev.add_edge(v, u);
                rev_w.push(w);
            }
        }
    }
    static_dijkstra(&rev, |e| rev_w[e], to)
}

fn static_dijkstra(adj: &Adjacency, weight: impl Fn(EdgeId) -> f64, from: NodeId) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; adj.nodes()];
    let mut heap = BinaryHeap::new();
    dist[from] = 0.0;
    // Non-negative f64s order like their bit patterns.
    heap.push(Reverse((0.0f64.to_bits(), from)));
    while let Some(Reverse((bits, u))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[u] {
            continue;
        }
        for &(v, e) in adj.out(u) {
            let nd = d + weight(e);
            if nd < dist[v] {
                dist[v] = nd;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    dist
}

fn wave_min_s(costs: &SineCosts, e: EdgeId) -> Option<f64> {
    costs.waves[e]
        .iter()
        .flatten()
        .map(|w| w.base_s - w.amp_s)
        .reduce(f64::min)
}

#[test]
fn fastest_equals_exhaustive_on_random_graphs() {
    let (mut compared, mut reached) = (0, 0);
    for seed in 0..150 {
        let (adj, costs, queries) = random_case(seed, EnergyShape::Oscillating);
        for q @ (from, to, depart_s) in queries {
            let oracle = exhaustive_route(&adj, &costs, from, to, depart_s, Objective::Time);
            let found = route(&adj, &costs, from, to, depart_s, Objective::Time);
            // A* with a consistent bound, and with a merely admissible one (shrunk by a
            // different factor per node it is inconsistent, so nodes get reopened).
            let bounds = reverse_bounds(&adj, |e| wave_min_s(&costs, e), to);
            let shrunk = |n: NodeId| bounds[n] * ((n * 37 + seed as usize) % 10) as f64 / 10.0;
            let astar = fastest_route(&adj, &costs, from, to, depart_s, |n| bounds[n]);
            let loose = fastest_route(&adj, &costs, from, to, depart_s, shrunk);
            compared += 1;
            match (&oracle, &found) {
                (None, None) => assert!(astar.is_none() && loose.is_none()),
                (Some(o), Some(f)) => {
                    reached += 1;
                    assert_consistent(&adj, &costs, f, q);
                    for r in [f, astar.as_ref().unwrap(), loose.as_ref().unwrap()] {
                        assert!(close(r.arrival_s, o.arrival_s), "{seed}: {r:?} vs {o:?}");
                    }
                }
                _ => panic!("seed {seed}: reachability differs: {oracle:?} vs {found:?}"),
            }
        }
    }
    // The generator must produce real work, or the comparison above proves nothing.
    assert!(reached > compared / 3, "{reached} of {compared} reachable");
}

#[test]
fn least_energy_equals_exhaustive_when_later_is_never_cheaper() {
    let (mut compared, mut multi_leg) = (0, 0);
    for seed in 0..150 {
        let (adj, costs, queries) = random_case(seed, EnergyShape::NonDecreasing);
        for q @ (from, to, depart_s) in queries {
            let oracle = exhaustive_route(&adj, &costs, from, to, depart_s, Objective::Energy);
            let found = route(&adj, &costs, from, to, depart_s, Objective::Energy);
            let min_wh = |e: EdgeId| {
                costs.waves[e]
                    .iter()
                    .flatten()
                    .map(|w| w.base_wh)
                    .reduce(f64::min)
            };
            let bounds = reverse_bounds(&adj, min_wh, to);
            let astar = least_energy_route(&adj, &costs, from, to, depart_s, |n| bounds[n]);
            match (&oracle, &found) {
                (None, None) => assert!(astar.is_none()),
                (Some(o), Some(f)) => {
                    compared += 1;
                    multi_leg += usize::from(o.legs.len() > 1);
                    assert_consistent(&adj, &costs, f, q);
                    for r in [f, astar.as_ref().unwrap()] {
                        assert!(close(r.energy_wh, o.energy_wh), "{seed}: {r:?} vs {o:?}");
                    }
                }
                _ => panic!("seed {seed}: reachability differs: {oracle:?} vs {found:?}"),
            }
        }
    }
    assert!(
        multi_leg > 100,
        "{multi_leg} of {compared} routes have several legs"
    );
}

#[test]
fn least_energy_is_bracketed_when_later_can_be_cheaper() {
    // Here the Pareto pruning is a heuristic (documented): the result must still be a real
    // route, no worse than the fastest route's energy and no better than the oracle's optimum.
    let (mut compared, mut exact) = (0, 0);
    for seed in 0..150 {
        let (adj, costs, queries) = random_case(seed, EnergyShape::Oscillating);
        for q @ (from, to, depart_s) in queries {
            let found = route(&adj, &costs, from, to, depart_s, Objective::Energy);
            let Some(o) = exhaustive_route(&adj, &costs, from, to, depart_s, Objective::Energy)
            else {
                assert!(found.is_none());
                continue;
            };
            let f = found.unwrap();
            let fastest = route(&adj, &costs, from, to, depart_s, Objective::Time).unwrap();
            assert_consistent(&adj, &costs, &f, q);
            assert!(f.energy_wh >= o.energy_wh - 1e-9, "{seed}: beat the oracle");
            assert!(
                f.energy_wh <= fastest.energy_wh + 1e-9,
                "{seed}: worse than fastest"
            );
            compared += 1;
            exact += usize::from(close(f.energy_wh, o.energy_wh));
        }
    }
    eprintln!("least_energy_route exact in {exact} of {compared} oscillating cases");
    assert!(
        exact * 10 >= compared * 9,
        "exact in only {exact} of {compared}"
    );
}

/// More than the cap of fast, energy-hungry labels reach the target (via nodes 1..=70) before
/// the slow, frugal one (via node 71), which must still win: the cap evicts by energy.
#[test]
fn label_cap_keeps_the_least_energy_route() {
    let fan = MAX_LABELS_PER_NODE + 6;
    let (via_frugal, to) = (fan + 1, fan + 2);
    let mut adj = Adjacency::new(fan + 3);
    for u in 1..=via_frugal {
        adj.add_edge(0, u);
        adj.add_edge(u, to);
    }
    let costs = FnCosts(1, move |e, _, t| {
        let (u, last_leg) = (e / 2 + 1, e % 2 == 1);
        match (u == via_frugal, last_leg) {
            (true, false) => leg(t + 10.0, 1.0),
            (true, true) => leg(t + 5000.0, 1.0),
            // Cheap to reach, so expanded first; every one Pareto-optimal at `to`.
            (false, false) => leg(t + 1.0, u as f64 / 100.0),
            (false, true) => leg(t + 1000.0 - u as f64, 100.0),
        }
    });
    let o = exhaustive_route(&adj, &costs, 0, to, 0.0, Objective::Energy).unwrap();
    let f = route(&adj, &costs, 0, to, 0.0, Objective::Energy).unwrap();
    assert_eq!(f, o);
    assert_eq!((f.nodes(), f.energy_wh), (vec![0, via_frugal, to], 2.0));
}

struct FnCosts<F>(usize, F);
impl<F: Fn(EdgeId, usize, f64) -> Option<Traversal> + Sync> TimeDependentCosts for FnCosts<F> {
    fn profiles(&self) -> usize {
        self.0
    }
    fn traverse(&self, edge: EdgeId, profile: usize, depart_s: f64) -> Option<Traversal> {
        (self.1)(edge, profile, depart_s)
    }
}

fn leg(arrival_s: f64, energy_wh: f64) -> Option<Traversal> {
    Some(Traversal {
        arrival_s,
        energy_wh,
    })
}

#[test]
fn fifo_violation_finds_a_constructed_violation_only() {
    // amp·ω = 50 · 0.1 = 5 > 1: leaving during the falling half of the wave arrives earlier.
    let bad = FnCosts(1, |_, _, t: f64| {
        leg(t + 100.0 + 50.0 * (0.1 * t).sin(), 1.0)
    });
    let samples: Vec<f64> = (0..200).map(|i| i as f64 * 0.7).collect();
    let (t1, t2) = fifo_violation(&bad, 0, 0, &samples).expect("violation not found");
    let at = |t| bad.traverse(0, 0, t).unwrap().arrival_s;
    assert!(t1 < t2 && at(t1) > at(t2), "{t1} {t2}");

    let (_, good, _) = random_case(7, EnergyShape::Oscillating);
    let dense: Vec<f64> = (0..5000).rev().map(|i| i as f64 * 3.0).collect();
    for edge in 0..good.waves.len() {
        for profile in 0..good.profiles {
            assert_eq!(fifo_violation(&good, edge, profile, &dense), None);
        }
    }
    // Non-adjacent samples: arrival dips below an earlier, not the previous, sample.
    let steps = FnCosts(1, |_, _, t: f64| {
        leg(if t < 1.5 { 10.0 + t } else { 11.0 }, 0.0)
    });
    assert_eq!(
        fifo_violation(&steps, 0, 0, &[2.0, 1.0, 0.0, 1.2]),
        Some((1.2, 2.0))
    );
}

#[test]
fn later_departure_never_arrives_earlier() {
    for seed in 0..20 {
        let (adj, costs, _) = random_case(seed, EnergyShape::Oscillating);
        for (from, to) in [(0, adj.nodes() - 1), (1, 2)] {
            let mut last_s = f64::NEG_INFINITY;
            for i in 0..300 {
                let depart_s = i as f64 * 37.0;
                if let Some(r) = fastest_route(&adj, &costs, from, to, depart_s, |_| 0.0) {
                    assert!(r.arrival_s >= last_s, "seed {seed} at {depart_s}");
                    last_s = r.arrival_s;
                }
            }
        }
    }
}

/// Deep under a surface jet: on edge 0 a jet against the glider makes the deep profile (1)
/// faster and cheaper; on edge 1 the water is too shallow to dive well, so shallow (0) wins.
#[test]
fn profile_is_chosen_per_edge() {
    let mut adj = Adjacency::new(3);
    adj.add_edge(0, 1);
    adj.add_edge(1, 2);
    let costs = FnCosts(2, |edge, profile, t| match (edge, profile) {
        (0, 0) => leg(t + 5000.0, 8.0),
        (0, 1) => leg(t + 3000.0, 5.0),
        (1, 0) => leg(t + 2000.0, 3.0),
        (1, 1) => leg(t + 4000.0, 6.0),
        _ => unreachable!(),
    });
    for objective in [Objective::Time, Objective::Energy] {
        let r = route(&adj, &costs, 0, 2, 100.0, objective).unwrap();
        let profiles: Vec<usize> = r.legs.iter().map(|l| l.profile).collect();
        assert_eq!(profiles, [1, 0], "{objective:?}");
        assert_eq!(r.nodes(), [0, 1, 2]);
        assert_eq!(
            (r.arrival_s, r.energy_wh, r.duration_s()),
            (5100.0, 8.0, 5000.0)
        );
    }
}

#[test]
fn nan_and_unusable_costs_are_impassable() {
    let mut adj = Adjacency::new(2);
    adj.add_edge(0, 1);
    let some_nan = FnCosts(3, |_, p, t| match p {
        0 => leg(f64::NAN, 1.0),
        1 => leg(t + 10.0, f64::NAN),
        _ => leg(t + 50.0, 1.0),
    });
    for objective in [Objective::Time, Objective::Energy] {
        let r = route(&adj, &some_nan, 0, 1, 0.0, objective).unwrap();
        assert_eq!(r.legs[0].profile, 2);
    }
    let unusable = FnCosts(3, |_, p, t| match p {
        0 => leg(f64::NAN, 1.0),
        1 => leg(t - 1.0, 1.0),
        _ => leg(t + 1.0, -1.0),
    });
    for objective in [Objective::Time, Objective::Energy] {
        assert_eq!(route(&adj, &unusable, 0, 1, 0.0, objective), None);
        assert_eq!(
            exhaustive_route(&adj, &unusable, 0, 1, 0.0, objective),
            None
        );
    }
}

#[test]
fn unreachable_and_same_node() {
    let mut adj = Adjacency::new(4);
    adj.add_edge(0, 1);
    adj.add_edge(1, 0);
    adj.add_edge(2, 3); // 3 reachable only from 2
    let blocked_edge = adj.add_edge(1, 3);
    let costs = FnCosts(2, move |e, _, t| {
        (e != blocked_edge).then(|| leg(t + 1.0, 1.0)).flatten()
    });
    for objective in [Objective::Time, Objective::Energy] {
        assert_eq!(route(&adj, &costs, 0, 3, 0.0, objective), None);
        assert_eq!(route(&adj, &costs, 0, 2, 0.0, objective), None);
        assert_eq!(route(&adj, &costs, 0, 99, 0.0, objective), None);
        assert_eq!(exhaustive_route(&adj, &costs, 0, 3, 0.0, objective), None);
        for r in [
            route(&adj, &costs, 1, 1, 42.0, objective).unwrap(),
            exhaustive_route(&adj, &costs, 1, 1, 42.0, objective).unwrap(),
        ] {
            assert!(r.legs.is_empty() && r.nodes().is_empty());
            assert_eq!((r.depart_s, r.arrival_s, r.energy_wh), (42.0, 42.0, 0.0));
        }
    }
}

/// 100×100 grid, 8 neighbours; travel times interpolated in hourly tables (the host's kind of
/// cost model). `time_varying = false` makes every table constant.
struct GridCosts {
    base_s: Vec<[f32; 2]>,
    table_of_edge: Vec<u8>,
    tables: Vec<[f32; 49]>,
}

const SIDE: usize = 100;

fn grid(time_varying: bool) -> (Adjacency, GridCosts) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut adj = Adjacency::new(SIDE * SIDE);
    let mut base_s = Vec::new();
    for r in 0..SIDE {
        for c in 0..SIDE {
            for (dr, dc) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let (nr, nc) = (r as i64 + dr, c as i64 + dc);
                if (0..SIDE as i64).contains(&nr) && (0..SIDE as i64).contains(&nc) {
                    adj.add_edge(r * SIDE + c, nr as usize * SIDE + nc as usize);
                    let len_m = if dr != 0 && dc != 0 { 2828.0 } else { 2000.0 };
                    base_s.push([
                        len_m / rng.random_range(0.3..0.5),
                        len_m / rng.random_range(0.3..0.5),
                    ]);
                }
            }
        }
    }
    let table_of_edge = (0..adj.edges()).map(|_| rng.random_range(0..64)).collect();
    // Factors in [0.9, 1.1]: at most 0.2 · 9,430 s of change per hour, well below 3,600 s, so
    // arrivals stay FIFO.
    let tables = (0..64)
        .map(|_| {
            std::array::from_fn(|_| {
                if time_varying {
                    rng.random_range(0.9..1.1)
                } else {
                    1.0
                }
            })
        })
        .collect();
    (
        adj,
        GridCosts {
            base_s,
            table_of_edge,
            tables,
        },
    )
}

impl TimeDependentCosts for GridCosts {
    fn profiles(&self) -> usize {
        2
    }
    fn traverse(&self, edge: EdgeId, profile: usize, depart_s: f64) -> Option<Traversal> {
        let table = &self.tables[self.table_of_edge[edge] as usize];
        let hours = (depart_s / 3600.0).clamp(0.0, 47.999);
        let (i, frac) = (hours as usize, hours.fract());
        let factor = table[i] as f64 * (1.0 - frac) + table[i + 1] as f64 * frac;
        let travel_s = self.base_s[edge][profile] as f64 * factor;
        Some(Traversal {
            arrival_s: depart_s + travel_s,
            energy_wh: travel_s * if profile == 0 { 1e-3 } else { 1.2e-3 },
        })
    }
}

#[test]
fn grid_equals_static_dijkstra_when_costs_do_not_change() {
    let (adj, costs) = grid(false);
    let depart_s = 1000.0;
    let dist = static_dijkstra(
        &adj,
        |e| {
            costs.base_s[e]
                .iter()
                .map(|&b| b as f64)
                .fold(f64::INFINITY, f64::min)
        },
        0,
    );
    for to in [SIDE * SIDE - 1, SIDE - 1, 5050, 1] {
        let r = fastest_route(&adj, &costs, 0, to, depart_s, |_| 0.0).unwrap();
        assert_consistent(&adj, &costs, &r, (0, to, depart_s));
        assert!(
            close(r.duration_s(), dist[to]),
            "{} vs {}",
            r.duration_s(),
            dist[to]
        );
    }
}

#[test]
fn grid_fastest_route_is_fast() {
    let (adj, costs) = grid(true);
    for edge in (0..adj.edges()).step_by(997) {
        let samples: Vec<f64> = (0..2000).map(|i| i as f64 * 60.0).collect();
        assert_eq!(fifo_violation(&costs, edge, 0, &samples), None);
    }
    let mut times_ms = Vec::new();
    for k in 0..5 {
        let start = std::time::Instant::now();
        let r = fastest_route(&adj, &costs, 0, SIDE * SIDE - 1, k as f64 * 7200.0, |_| 0.0);
        times_ms.push(start.elapsed().as_secs_f64() * 1e3);
        assert!(r.unwrap().legs.len() >= SIDE - 1);
    }
    times_ms.sort_by(f64::total_cmp);
    eprintln!("10,000-node fastest_route: {times_ms:.2?} ms");
    if !cfg!(debug_assertions) {
        assert!(times_ms[2] < 1000.0, "median {:.1} ms", times_ms[2]);
    }
}
