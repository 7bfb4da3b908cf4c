//! Coverage paths over a glider cost table: open Hamiltonian paths (start at a given node, visit
//! every node once, no return) on asymmetric costs, solved exactly (Held–Karp, up to
//! [`MAX_EXACT_NODES`]) or heuristically (constructions + 2-opt/Or-opt + iterated local search),
//! with a proven lower bound, a lawn-mower order for grids, and re-evaluation of candidate paths
//! with time-dependent legs.

use std::collections::BTreeMap;
use std::fmt;

#[path = "tour_search.rs"]
pub(crate) mod search;

#[cfg(test)]
#[path = "tour_tests.rs"]
mod tests;

pub type NodeId = usize;

/// Costs between n nodes, row-major, cost(i, j) for the leg from i to j; INFINITY: no leg.
/// The diagonal is never read.
#[derive(Debug, Clone)]
pub struct CostTable {
    n: usize,
    cost: Vec<f64>,
}

impl CostTable {
    /// Errors when `cost.len() != n * n`, or when an entry is NaN or -INFINITY (a NaN leg is
    /// almost always a simulator failure; report it rather than plan around it).
    pub fn new(n: usize, cost: Vec<f64>) -> Result<Self, String> {
        if cost.len() != n * n {
            return Err(format!(
                "cost table for {n} nodes needs {} entries (n*n, row-major), got {}",
                n * n,
                cost.len()
            ));
        }
        if let Some(k) = cost
            .iter()
            .position(|c| c.is_nan() || *c == f64::NEG_INFINITY)
        {
            return Err(format!(
                "cost({}, {}) is {}: use f64::INFINITY for a missing leg",
                k / n,
                k % n,
                cost[k]
            ));
        }
        Ok(CostTable { n, cost })
    }

    /// Builds the table from `f(from, to)`; NaN and -INFINITY are read as a missing leg
    /// (INFINITY). Use [`CostTable::new`] to have them reported instead.
    pub fn from_fn(n: usize, f: impl Fn(NodeId, NodeId) -> f64) -> Self {
        let mut cost = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let c = f(i, j);
                cost.push(if c.is_nan() || c == f64::NEG_INFINITY {
                    f64::INFINITY
                } else {
                    c
                });
            }
        }
        CostTable { n, cost }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Panics if either id is out of range.
    pub fn get(&self, from: NodeId, to: NodeId) -> f64 {
        assert!(from < self.n && to < self.n, "node out of range");
        self.cost[from * self.n + to]
    }

    /// The same table restricted to `nodes` (renumbered 0..nodes.len() in that order).
    /// Panics if a node is out of range.
    pub fn subset(&self, nodes: &[NodeId]) -> CostTable {
        let m = nodes.len();
        let mut cost = Vec::with_capacity(m * m);
        for &a in nodes {
            for &b in nodes {
                cost.push(self.get(a, b));
            }
        }
        CostTable { n: m, cost }
    }
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tour {
    /// Starts with the start node; every node once.
    pub order: Vec<NodeId>,
    /// Sum of leg costs along `order`.
    pub cost: f64,
    /// A proven lower bound on the best path from this start.
    pub lower_bound: f64,
}

impl Tour {
    /// (cost - lower_bound) / cost, 0 when cost is 0.
    pub fn gap(&self) -> f64 {
        if self.cost == 0.0 {
            0.0
        } else {
            (self.cost - self.lower_bound) / self.cost
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum TourError {
    NoNodes,
    StartOutOfRange {
        start: NodeId,
        n: usize,
    },
    TooManyForExact {
        n: usize,
        max: usize,
    },
    /// No finite Hamiltonian path found.
    NoPath,
    /// A fleet target was listed twice or is also a launch node.
    DuplicateNode {
        node: NodeId,
    },
}

impl fmt::Display for TourError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TourError::NoNodes => write!(f, "no nodes to tour: give at least one node"),
            TourError::StartOutOfRange { start, n } => write!(
                f,
                "start node {start} is out of range: the table has {n} nodes (ids 0..{n})"
            ),
            TourError::TooManyForExact { n, max } => write!(
                f,
                "{n} nodes is too many for the exact method (at most {max}): \
                 use the heuristic method above {max} nodes"
            ),
            TourError::NoPath => write!(
                f,
                "no finite path visits every node: some nodes cannot be reached (or left); \
                 check the INFINITY legs or drop unreachable nodes"
            ),
            TourError::DuplicateNode { node } => write!(
                f,
                "node {node} is listed twice (as a target twice, or as a target and a launch): \
                 list each target once and keep launches out of the targets"
            ),
        }
    }
}

impl std::error::Error for TourError {}

pub const MAX_EXACT_NODES: usize = 16;

fn check(n: usize, start: NodeId) -> Result<(), TourError> {
    if n == 0 {
        Err(TourError::NoNodes)
    } else if start >= n {
        Err(TourError::StartOutOfRange { start, n })
    } else {
        Ok(())
    }
}

/// Sum of the legs of `order`; INFINITY when a leg is missing.
pub fn path_cost(costs: &CostTable, order: &[NodeId]) -> f64 {
    order.windows(2).map(|w| costs.get(w[0], w[1])).sum()
}

/// A lower bound on every Hamiltonian path from `start`: the max of
/// (a) the in-degree bound: every node but the start is entered exactly once, so the path costs at
///     least the sum over v != start of the cheapest leg into v;
/// (b) the out-degree bound: every node but the (unknown) last one is left exactly once, never
///     towards the start, so the path costs at least the sum of the cheapest such leg out of each
///     node minus the largest of those over the possible last nodes;
/// (c) the minimum spanning tree of the symmetrised costs min(c_ij, c_ji): the path's legs form a
///     spanning tree, and each leg costs at least its symmetrised weight; tightened by Held–Karp
///     Lagrangian node penalties (100 subgradient steps, O(n^2) each; see `tree_bound`).
///
/// INFINITY means no finite path can exist. Returns 0 for one node; panics if `start` is out of
/// range.
pub fn lower_bound(costs: &CostTable, start: NodeId) -> f64 {
    let n = costs.len();
    assert!(start < n, "start out of range");
    if n == 1 {
        return 0.0;
    }
    let min_in = |v: NodeId| {
        (0..n)
            .filter(|&u| u != v)
            .map(|u| costs.get(u, v))
            .fold(f64::INFINITY, f64::min)
    };
    let in_bound: f64 = (0..n).filter(|&v| v != start).map(min_in).sum();

    let min_out: Vec<f64> = (0..n)
        .map(|v| {
            (0..n)
                .filter(|&u| u != v && u != start)
                .map(|u| costs.get(v, u))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let dead_ends: Vec<NodeId> = (0..n).filter(|&v| min_out[v].is_infinite()).collect();
    let out_bound = match dead_ends.as_slice() {
        // The only node that may have no way out is the last one.
        [] => {
            let last = (0..n)
                .filter(|&v| v != start)
                .map(|v| min_out[v])
                .fold(f64::NEG_INFINITY, f64::max);
            min_out.iter().sum::<f64>() - last
        }
        [v] if *v != start => (0..n).filter(|u| u != v).map(|u| min_out[u]).sum(),
        _ => f64::INFINITY,
    };

    let w: Vec<f64> = (0..n * n)
        .map(|k| costs.get(k / n, k % n).min(costs.get(k % n, k / n)))
        .collect();
    in_bound.max(out_bound).max(tree_bound(&w, n, start))
}

/// Minimum spanning tree of `w` (symmetric, n x n) with node penalties `pi` added to every edge
/// end: the tree weight and each node's degree. Prim, O(n^2).
fn penalised_mst(w: &[f64], n: usize, pi: &[f64], degree: &mut [i64]) -> f64 {
    let mut in_tree = vec![false; n];
    let mut dist = vec![f64::INFINITY; n];
    let mut from = vec![usize::MAX; n];
    degree.fill(0);
    dist[0] = 0.0;
    let mut total = 0.0;
    for _ in 0..n {
        let mut u = usize::MAX;
        for v in (0..n).filter(|&v| !in_tree[v]) {
            if u == usize::MAX || dist[v] < dist[u] {
                u = v;
            }
        }
        in_tree[u] = true;
        total += dist[u];
        if from[u] != usize::MAX {
            degree[u] += 1;
            degree[from[u]] += 1;
        }
        for v in (0..n).filter(|&v| !in_tree[v]) {
            let d = w[u * n + v] + pi[u] + pi[v];
            if d < dist[v] {
                dist[v] = d;
                from[v] = u;
            }
        }
    }
    total
}

/// The spanning-tree bound tightened with Held–Karp Lagrangian penalties. For any penalties pi,
/// a path P (degree 1 at the start and at its end e, 2 elsewhere) satisfies
/// `cost(P) >= w(P) = w'(P) - 2 sum(pi) + pi[start] + pi[e]`, which is at least
/// `MST(w') - 2 sum(pi) + pi[start] + min_{v != start} pi[v]`, with `w'_uv = w_uv + pi[u] + pi[v]`.
/// So every iterate is a valid bound (pi = 0 is the plain MST); subgradient steps push the degrees
/// towards a path's and the best iterate is kept.
fn tree_bound(w: &[f64], n: usize, start: NodeId) -> f64 {
    let mut pi = vec![0.0; n];
    let mut degree = vec![0_i64; n];
    let mut best = f64::NEG_INFINITY;
    let mut step = 0.0;
    for iteration in 0..100 {
        let tree = penalised_mst(w, n, &pi, &mut degree);
        if !tree.is_finite() {
            // Disconnected even when symmetrised: no path at all.
            return tree;
        }
        let end = (0..n)
            .filter(|&v| v != start)
            .min_by(|&a, &b| pi[a].total_cmp(&pi[b]))
            .unwrap_or(start);
        let bound = tree - 2.0 * pi.iter().sum::<f64>() + pi[start] + pi[end];
        best = best.max(bound);
        if iteration == 0 {
            step = tree.abs() / (2.0 * n as f64);
        }
        let target = |v: NodeId| 2 - i64::from(v == start) - i64::from(v == end);
        let norm: i64 = (0..n).map(|v| (degree[v] - target(v)).pow(2)).sum();
        if norm == 0 || step <= 0.0 {
            break; // The tree is a path: the bound is that path's cost.
        }
        for (v, p) in pi.iter_mut().enumerate() {
            *p += step * (degree[v] - target(v)) as f64;
        }
        step *= 0.95;
    }
    best
}

/// Exact (Held–Karp dynamic programming over subsets), n <= MAX_EXACT_NODES. Its lower_bound is
/// its cost. Ties between equally cheap paths resolve deterministically.
pub fn held_karp(costs: &CostTable, start: NodeId) -> Result<Tour, TourError> {
    let n = costs.len();
    check(n, start)?;
    if n > MAX_EXACT_NODES {
        return Err(TourError::TooManyForExact {
            n,
            max: MAX_EXACT_NODES,
        });
    }
    if n == 1 {
        return Ok(Tour {
            order: vec![start],
            cost: 0.0,
            lower_bound: 0.0,
        });
    }
    let others: Vec<NodeId> = (0..n).filter(|&v| v != start).collect();
    let m = others.len();
    let full = 1usize << m;
    let c: Vec<f64> = others
        .iter()
        .flat_map(|&a| others.iter().map(move |&b| costs.get(a, b)))
        .collect();
    // dp[mask * m + j]: cheapest path from start through exactly `mask`, ending at others[j].
    let mut dp = vec![f64::INFINITY; full * m];
    let mut parent = vec![u8::MAX; full * m];
    for (j, &v) in others.iter().enumerate() {
        dp[(1 << j) * m + j] = costs.get(start, v);
    }
    for mask in 1..full {
        for j in 0..m {
            let d = dp[mask * m + j];
            if mask & (1 << j) == 0 || !d.is_finite() {
                continue;
            }
            let mut rest = !mask & (full - 1);
            while rest != 0 {
                let k = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let idx = (mask | (1 << k)) * m + k;
                let nd = d + c[j * m + k];
                if nd < dp[idx] {
                    dp[idx] = nd;
                    parent[idx] = j as u8;
                }
            }
        }
    }
    let last_row = (full - 1) * m;
    let (mut j, best) = (0..m)
        .map(|j| (j, dp[last_row + j]))
        .fold(
            (0, f64::INFINITY),
            |acc, x| if x.1 < acc.1 { x } else { acc },
        );
    if !best.is_finite() {
        return Err(TourError::NoPath);
    }
    let mut mask = full - 1;
    let mut rev = Vec::with_capacity(n);
    loop {
        rev.push(others[j]);
        let p = parent[mask * m + j];
        mask &= !(1 << j);
        if p == u8::MAX {
            break;
        }
        j = p as usize;
    }
    rev.push(start);
    rev.reverse();
    let cost = path_cost(costs, &rev);
    Ok(Tour {
        order: rev,
        cost,
        lower_bound: cost,
    })
}

/// Construction (nearest neighbour from start AND cheapest insertion) then local search: 2-opt
/// (the reversed segment is costed as actually flown backwards) and Or-opt (segments of 1–3 nodes,
/// also reversed) until no improving move, then deterministic iterated local search (splitmix64
/// kicks from a fixed seed) for variety. The start stays first. Returns up to `candidates`
/// distinct finite tours, best first (`candidates == 0` is read as 1); when there are too few
/// distinct local optima (tiny instances) the list is padded with the cheapest single-node
/// relocations of the best tour. Same input, same output, bit for bit.
///
/// `NoPath` here means no finite path was *found*; on very sparse tables a path may still exist
/// (try [`held_karp`] when n <= 16).
pub fn heuristic(
    costs: &CostTable,
    start: NodeId,
    candidates: usize,
) -> Result<Vec<Tour>, TourError> {
    check(costs.len(), start)?;
    let legs = search::Legs::new(costs);
    let lb = lower_bound(costs, start);
    let tours: Vec<Tour> = search::search(&legs, start, candidates.max(1))
        .into_iter()
        .filter(|(c, _)| c.missing == 0)
        .map(|(_, order)| Tour {
            cost: path_cost(costs, &order),
            order,
            lower_bound: lb,
        })
        .collect();
    if tours.is_empty() {
        return Err(TourError::NoPath);
    }
    Ok(tours)
}

/// Boustrophedon (lawn-mower) order over nodes on a grid: `cells[k] = (row, col)` of node k, rows
/// numbered from the north, columns from the west; rows may be ragged or missing (land).
///
/// The rule:
/// 1. From `start`, sweep its row towards the nearer row end (the side with fewer nodes; ties go
///    west).
/// 2. Snake through the rows on the side (north or south of the start's row) with fewer rows,
///    moving away from the start's row (fewer rows: shorter way back; ties go north).
/// 3. Come back and sweep the rest of the start's row.
/// 4. Snake through the rows on the other side, moving away from the start's row.
///
/// Every row (or row remainder) is entered at whichever of its two ends is nearer, in columns, to
/// the last node visited (ties: west end first), which gives alternating directions on full
/// rows. From a grid corner steps 1 and 2 are empty, so it is the classic snake. Nodes sharing a
/// cell are kept adjacent, in id order.
pub fn lawnmower(cells: &[(usize, usize)], start: NodeId) -> Result<Vec<NodeId>, TourError> {
    check(cells.len(), start)?;
    let mut rows: BTreeMap<usize, Vec<NodeId>> = BTreeMap::new();
    for (k, &(r, _)) in cells.iter().enumerate() {
        rows.entry(r).or_default().push(k);
    }
    for row in rows.values_mut() {
        row.sort_by_key(|&k| (cells[k].1, k));
    }
    let (r0, _) = cells[start];
    let row0 = &rows[&r0];
    let pos = row0.iter().position(|&k| k == start).unwrap_or(0);
    let (west, east) = (&row0[..pos], &row0[pos + 1..]);
    let mut order = vec![start];
    let rest = if east.len() < west.len() {
        order.extend_from_slice(east);
        west
    } else {
        order.extend(west.iter().rev());
        east
    };
    let north: Vec<&Vec<NodeId>> = rows.range(..r0).rev().map(|(_, v)| v).collect();
    let south: Vec<&Vec<NodeId>> = rows.range(r0 + 1..).map(|(_, v)| v).collect();
    let (first, second) = if south.len() < north.len() {
        (south, north)
    } else {
        (north, south)
    };
    let sweep = |order: &mut Vec<NodeId>, nodes: &[NodeId]| {
        let (Some(&w), Some(&e)) = (nodes.first(), nodes.last()) else {
            return;
        };
        let here = cells[*order.last().unwrap_or(&start)].1;
        if cells[e].1.abs_diff(here) < cells[w].1.abs_diff(here) {
            order.extend(nodes.iter().rev());
        } else {
            order.extend_from_slice(nodes);
        }
    };
    for row in first {
        sweep(&mut order, row);
    }
    sweep(&mut order, rest);
    for row in second {
        sweep(&mut order, row);
    }
    Ok(order)
}

/// Re-evaluates a tour with time-dependent legs: `leg(from, to, depart_s)` returns
/// Some((arrival_s, cost)) or None. Returns (arrival_s at the last node, total cost), or None if
/// a leg is missing. A one-node order arrives at `depart_s` for nothing.
pub fn time_dependent_cost(
    order: &[NodeId],
    depart_s: f64,
    leg: impl Fn(NodeId, NodeId, f64) -> Option<(f64, f64)>,
) -> Option<(f64, f64)> {
    let (mut t_s, mut total) = (depart_s, 0.0);
    for w in order.windows(2) {
        let (arrival_s, cost) = leg(w[0], w[1], t_s)?;
        t_s = arrival_s;
        total += cost;
    }
    Some((t_s, total))
}

/// The heuristic's candidates re-flown with time-dependent legs, best by time-dependent cost first
/// (ties: earlier arrival, then static rank). Candidates with a missing time-dependent leg are
/// dropped; `NoPath` if none survives. Returns Vec<(Tour, td_arrival_s, td_cost)>.
pub fn best_time_dependent(
    costs: &CostTable,
    start: NodeId,
    candidates: usize,
    depart_s: f64,
    leg: impl Fn(NodeId, NodeId, f64) -> Option<(f64, f64)>,
) -> Result<Vec<(Tour, f64, f64)>, TourError> {
    let mut out: Vec<(Tour, f64, f64)> = heuristic(costs, start, candidates)?
        .into_iter()
        .filter_map(|t| {
            let (arrival_s, cost) = time_dependent_cost(&t.order, depart_s, &leg)?;
            Some((t, arrival_s, cost))
        })
        .collect();
    if out.is_empty() {
        return Err(TourError::NoPath);
    }
    out.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.1.total_cmp(&b.1)));
    Ok(out)
}
