use super::search::{Legs, local_search, nearest_neighbour};
use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_asym(n: usize, seed: u64) -> CostTable {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let c: Vec<f64> = (0..n * n).map(|_| rng.random_range(1.0..100.0)).collect();
    CostTable::new(n, c).unwrap()
}

fn points(n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
        .collect()
}

/// Euclidean distance flown at unit speed through a uniform current `cur`: asymmetric, metric-ish.
fn current_table(p: &[(f64, f64)], cur: (f64, f64)) -> CostTable {
    CostTable::from_fn(p.len(), |i, j| {
        let (dx, dy) = (p[j].0 - p[i].0, p[j].1 - p[i].1);
        let d = (dx * dx + dy * dy).sqrt();
        if d == 0.0 {
            return 0.0;
        }
        d / (1.0 + (dx * cur.0 + dy * cur.1) / d)
    })
}

fn brute_force(costs: &CostTable, start: NodeId) -> f64 {
    fn rec(c: &CostTable, last: NodeId, left: &mut Vec<NodeId>, acc: f64, best: &mut f64) {
        if left.is_empty() {
            *best = best.min(acc);
            return;
        }
        for i in 0..left.len() {
            let v = left.swap_remove(i);
            rec(c, v, left, acc + c.get(last, v), best);
            left.push(v);
            let end = left.len() - 1;
            left.swap(i, end);
        }
    }
    let mut left: Vec<NodeId> = (0..costs.len()).filter(|&v| v != start).collect();
    let mut best = f64::INFINITY;
    rec(costs, start, &mut left, 0.0, &mut best);
    best
}

fn is_path_from(order: &[NodeId], n: usize, start: NodeId) -> bool {
    let mut seen = vec![false; n];
    order.len() == n
        && order[0] == start
        && order
            .iter()
            .all(|&v| v < n && !std::mem::replace(&mut seen[v], true))
}

#[test]
fn held_karp_matches_brute_force_up_to_8() {
    for n in 1..=8 {
        for seed in 0..4 {
            let c = random_asym(n, 100 * n as u64 + seed);
            for start in [0, n / 2, n - 1] {
                let t = held_karp(&c, start).unwrap();
                let bf = brute_force(&c, start);
                assert!(is_path_from(&t.order, n, start), "{:?}", t.order);
                assert!(
                    (t.cost - bf).abs() < 1e-9,
                    "n={n} seed={seed}: {} vs {bf}",
                    t.cost
                );
                assert!((path_cost(&c, &t.order) - t.cost).abs() < 1e-9);
                assert_eq!(t.lower_bound, t.cost);
                assert!(lower_bound(&c, start) <= bf + 1e-9);
            }
        }
    }
}

#[test]
fn held_karp_handles_missing_legs() {
    // Only the chain 3 -> 1 -> 4 -> 0 -> 2 is finite (plus one useless leg).
    let chain = [3, 1, 4, 0, 2];
    let c = CostTable::from_fn(5, |i, j| {
        let pi = chain.iter().position(|&v| v == i).unwrap();
        if chain.get(pi + 1) == Some(&j) {
            1.0 + j as f64
        } else if (i, j) == (2, 1) {
            0.5
        } else {
            f64::INFINITY
        }
    });
    let t = held_karp(&c, 3).unwrap();
    assert_eq!(t.order, chain);
    assert_eq!(held_karp(&c, 0), Err(TourError::NoPath));
    let h = heuristic(&c, 3, 3).unwrap();
    assert_eq!(h[0].order, chain);
    assert_eq!(h.len(), 1, "only one finite path exists");
}

#[test]
fn heuristic_never_beats_exact_and_is_close_on_euclidean() {
    let mut gaps = Vec::new();
    for n in 12..=16 {
        for seed in 0..4 {
            let p = points(n, 7000 + 10 * n as u64 + seed);
            let tables = [
                current_table(&p, (0.0, 0.0)),
                current_table(&p, (0.4, -0.2)),
            ];
            for c in &tables {
                let exact = held_karp(c, 0).unwrap();
                let h = heuristic(c, 0, 3).unwrap();
                let lb = lower_bound(c, 0);
                assert!(
                    lb <= exact.cost + 1e-9,
                    "bound {lb} above exact {}",
                    exact.cost
                );
                for t in &h {
                    assert!(is_path_from(&t.order, n, 0));
                    assert!(t.cost >= exact.cost - 1e-9);
                    assert_eq!(t.lower_bound, lb);
                }
                gaps.push(h[0].cost / exact.cost - 1.0);
            }
        }
    }
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    assert!(mean < 0.02, "mean excess over exact {mean}");
}

#[test]
fn heuristic_on_random_asymmetric_bounds_hold() {
    for seed in 0..6 {
        let c = random_asym(11, 900 + seed);
        let exact = held_karp(&c, 2).unwrap();
        let h = heuristic(&c, 2, 5).unwrap();
        assert!(h[0].cost >= exact.cost - 1e-9);
        assert!(lower_bound(&c, 2) <= exact.cost + 1e-9);
    }
}

#[test]
fn candidates_distinct_sorted_deterministic() {
    let p = points(25, 42);
    let c = current_table(&p, (0.3, 0.1));
    let a = heuristic(&c, 4, 6).unwrap();
    let b = heuristic(&c, 4, 6).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 6);
    for w in a.windows(2) {
        assert!(w[0].cost <= w[1].cost);
        assert_ne!(w[0].order, w[1].order);
    }
    for (i, t) in a.iter().enumerate() {
        assert!(is_path_from(&t.order, 25, 4));
        assert_eq!(t.cost, path_cost(&c, &t.order));
        assert!(a[i + 1..].iter().all(|u| u.order != t.order));
    }
    // Tiny instance: padded up to every possible order (3! = 6 from a fixed start of 4 nodes).
    let small = heuristic(&random_asym(4, 3), 0, 10).unwrap();
    assert_eq!(small.len(), 6);
}

#[test]
fn local_search_fixes_bad_nearest_neighbour() {
    // On a line: the start at 0, one node at -1.5 and a run at 1..=10. Nearest neighbour runs
    // right and flies all the way back (10 + 11.5); going left first costs 1.5 + 11.5.
    let mut xs = vec![0.0, -1.5];
    xs.extend((1..=10).map(f64::from));
    let c = CostTable::from_fn(xs.len(), |i, j| (xs[i] - xs[j]).abs());
    let legs = Legs::new(&c);
    let mut order = nearest_neighbour(&legs, 0);
    assert!((path_cost(&c, &order) - 21.5).abs() < 1e-9);
    local_search(&legs, &mut order);
    assert!((path_cost(&c, &order) - 13.0).abs() < 1e-9, "{order:?}");
    assert_eq!(order[..2], [0, 1]);
}

#[test]
fn two_opt_fixes_crossing() {
    // Square corners visited 0 -> 2 -> 1 -> 3 cross; 2-opt uncrosses to 0 -> 1 -> 2 -> 3.
    let p = [(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)];
    let c = current_table(&p, (0.0, 0.0));
    let legs = Legs::new(&c);
    let mut order = vec![0, 2, 1, 3];
    local_search(&legs, &mut order);
    assert!((path_cost(&c, &order) - 3.0).abs() < 1e-9, "{order:?}");
}

#[test]
fn local_search_respects_asymmetry() {
    // Cheap forwards along 0..n, very expensive backwards: reversing any segment must be refused.
    let n = 9;
    let c = CostTable::from_fn(n, |i, j| {
        if j > i {
            (j - i) as f64
        } else {
            50.0 * (i - j) as f64
        }
    });
    let legs = Legs::new(&c);
    let mut order: Vec<NodeId> = (0..n).collect();
    local_search(&legs, &mut order);
    assert_eq!(order, (0..n).collect::<Vec<_>>());
    for seed in 0..10 {
        let c = random_asym(20, 50 + seed);
        let legs = Legs::new(&c);
        let mut order: Vec<NodeId> = (0..20).collect();
        let before = path_cost(&c, &order);
        local_search(&legs, &mut order);
        assert!(is_path_from(&order, 20, 0));
        assert!(path_cost(&c, &order) < before);
    }
}

#[test]
fn lower_bound_examples() {
    // In-degree bound: three nodes, every leg into 1 and 2 costs 5.
    let c = CostTable::from_fn(3, |_, _| 5.0);
    assert_eq!(lower_bound(&c, 0), 10.0);
    // A node unreachable both ways: no finite path.
    let c = CostTable::from_fn(3, |i, j| if i == 2 || j == 2 { f64::INFINITY } else { 1.0 });
    assert_eq!(lower_bound(&c, 0), f64::INFINITY);
    assert_eq!(lower_bound(&CostTable::from_fn(1, |_, _| 0.0), 0), 0.0);
}

#[test]
fn errors() {
    let empty = CostTable::new(0, vec![]).unwrap();
    assert_eq!(held_karp(&empty, 0), Err(TourError::NoNodes));
    assert_eq!(heuristic(&empty, 0, 1), Err(TourError::NoNodes));
    let c = random_asym(4, 1);
    assert_eq!(
        held_karp(&c, 4),
        Err(TourError::StartOutOfRange { start: 4, n: 4 })
    );
    assert_eq!(
        heuristic(&c, 9, 1),
        Err(TourError::StartOutOfRange { start: 9, n: 4 })
    );
    let big = random_asym(17, 1);
    assert_eq!(
        held_karp(&big, 0),
        Err(TourError::TooManyForExact { n: 17, max: 16 })
    );
    assert!(heuristic(&big, 0, 1).is_ok());
    let inf = CostTable::from_fn(5, |_, _| f64::INFINITY);
    assert_eq!(held_karp(&inf, 0), Err(TourError::NoPath));
    assert_eq!(heuristic(&inf, 0, 2), Err(TourError::NoPath));
    assert!(CostTable::new(2, vec![0.0; 3]).is_err());
    assert!(CostTable::new(2, vec![0.0, f64::NAN, 1.0, 0.0]).is_err());
    assert_eq!(lawnmower(&[], 0), Err(TourError::NoNodes));
    assert_eq!(
        lawnmower(&[(0, 0)], 1),
        Err(TourError::StartOutOfRange { start: 1, n: 1 })
    );
    let msg = TourError::TooManyForExact { n: 20, max: 16 }.to_string();
    assert!(msg.contains("heuristic"), "{msg}");
}

#[test]
fn single_node_and_pair() {
    let one = CostTable::from_fn(1, |_, _| 0.0);
    assert_eq!(held_karp(&one, 0).unwrap().order, [0]);
    assert_eq!(heuristic(&one, 0, 3).unwrap()[0].order, [0]);
    let two = CostTable::new(2, vec![0.0, 3.0, 4.0, 0.0]).unwrap();
    let t = heuristic(&two, 1, 3).unwrap();
    assert_eq!(t.len(), 1);
    assert_eq!((t[0].order.clone(), t[0].cost), (vec![1, 0], 4.0));
    assert_eq!(t[0].gap(), 0.0);
}

fn grid(rows: usize, cols: usize) -> Vec<(usize, usize)> {
    (0..rows)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .collect()
}

#[test]
fn lawnmower_corners_are_snakes() {
    let g = grid(3, 4);
    let nw = [0, 1, 2, 3, 7, 6, 5, 4, 8, 9, 10, 11];
    assert_eq!(lawnmower(&g, 0).unwrap(), nw);
    assert_eq!(
        lawnmower(&g, 3).unwrap(),
        [3, 2, 1, 0, 4, 5, 6, 7, 11, 10, 9, 8]
    );
    assert_eq!(
        lawnmower(&g, 8).unwrap(),
        [8, 9, 10, 11, 7, 6, 5, 4, 0, 1, 2, 3]
    );
    assert_eq!(
        lawnmower(&g, 11).unwrap(),
        [11, 10, 9, 8, 4, 5, 6, 7, 3, 2, 1, 0]
    );
}

#[test]
fn lawnmower_interior_start_follows_rule() {
    let g = grid(3, 4);
    // Start (1,1): west side first (1 node vs 2), north row (tie on sides), rest of row 1, south.
    assert_eq!(
        lawnmower(&g, 5).unwrap(),
        [5, 4, 0, 1, 2, 3, 7, 6, 11, 10, 9, 8]
    );
}

#[test]
fn lawnmower_every_start_every_node_once() {
    let g = grid(5, 6);
    for s in 0..g.len() {
        let o = lawnmower(&g, s).unwrap();
        assert!(is_path_from(&o, g.len(), s), "start {s}: {o:?}");
    }
    // Ragged: land cells removed, a missing row, nodes listed out of order, one shared cell.
    let cells = vec![
        (4, 2),
        (0, 0),
        (0, 3),
        (1, 1),
        (1, 2),
        (1, 5),
        (4, 0),
        (2, 4),
        (4, 1),
        (0, 1),
        (1, 1),
    ];
    for s in 0..cells.len() {
        let o = lawnmower(&cells, s).unwrap();
        assert!(is_path_from(&o, cells.len(), s), "start {s}: {o:?}");
    }
}

#[test]
fn time_dependent_cost_sums_varying_legs() {
    // Legs take 10 s; before t = 15 s they cost 1, after 3 (the tide turns).
    let leg =
        |_: NodeId, _: NodeId, t_s: f64| Some((t_s + 10.0, if t_s < 15.0 { 1.0 } else { 3.0 }));
    assert_eq!(
        time_dependent_cost(&[0, 1, 2, 3], 0.0, leg),
        Some((30.0, 5.0))
    );
    assert_eq!(
        time_dependent_cost(&[0, 1, 2, 3], 20.0, leg),
        Some((50.0, 9.0))
    );
    assert_eq!(time_dependent_cost(&[2], 7.0, leg), Some((7.0, 0.0)));
    let missing =
        |a: NodeId, b: NodeId, t_s: f64| (!(a == 1 && b == 2)).then_some((t_s + 1.0, 1.0));
    assert_eq!(time_dependent_cost(&[0, 1, 2], 0.0, missing), None);
    assert_eq!(
        time_dependent_cost(&[0, 2, 1], 0.0, missing),
        Some((2.0, 2.0))
    );
}

#[test]
fn best_time_dependent_prefers_what_the_tide_favours() {
    let p = points(9, 77);
    let c = current_table(&p, (0.0, 0.0));
    let exact = held_karp(&c, 0).unwrap();
    let first = exact.order[1];
    // The static best's first leg is against a strong current at departure: 10x cost.
    let leg = |a: NodeId, b: NodeId, t_s: f64| {
        let s = c.get(a, b);
        let k = if a == 0 && b == first && t_s < 1.0 {
            10.0
        } else {
            1.0
        };
        Some((t_s + s, k * s))
    };
    let out = best_time_dependent(&c, 0, 8, 0.0, leg).unwrap();
    assert_eq!(out.len(), 8);
    assert_eq!(
        out.iter()
            .filter(|(t, _, _)| t.order == exact.order)
            .count(),
        1
    );
    assert_ne!(out[0].0.order[1], first, "picked {:?}", out[0].0.order);
    for w in out.windows(2) {
        assert!(w[0].2 <= w[1].2);
    }
    let (arr, td) = time_dependent_cost(&out[0].0.order, 0.0, leg).unwrap();
    assert_eq!((out[0].1, out[0].2), (arr, td));
    assert!(out[0].0.cost > exact.cost - 1e-9);
}

#[test]
fn local_search_keeps_the_optimum_optimal() {
    // A move costed as if legs were symmetric looks improving here but is not; from the exact
    // optimum every truly costed move is non-improving, so the cost must stay exactly optimal.
    for seed in 0..8 {
        let c = random_asym(12, 300 + seed);
        let exact = held_karp(&c, 0).unwrap();
        let legs = Legs::new(&c);
        let mut order = exact.order.clone();
        local_search(&legs, &mut order);
        assert!(
            (path_cost(&c, &order) - exact.cost).abs() < 1e-9,
            "seed {seed}"
        );
        let mut reversed: Vec<NodeId> = std::iter::once(0)
            .chain(exact.order[1..].iter().rev().copied())
            .collect();
        let before = path_cost(&c, &reversed);
        local_search(&legs, &mut reversed);
        assert!(path_cost(&c, &reversed) <= before);
    }
}

#[test]
fn lawnmower_ragged_exact_order() {
    // Row 0: cols 0..=2; row 1: cols 1, 2 (col 0 is land); row 2: cols 0 and 2.
    let cells = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 0), (2, 2)];
    // Row 1 is entered at col 2 (nearest to where row 0 ended); row 2's ends are equally far
    // from col 1, so the west end goes first.
    assert_eq!(lawnmower(&cells, 0).unwrap(), [0, 1, 2, 4, 3, 5, 6]);
}
