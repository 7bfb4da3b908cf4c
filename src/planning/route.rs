//! Time-dependent shortest routes over a glider waypoint graph.
//!
//! Edges are flown with one of several navigation profiles (shallow, deep, ...) and what an edge
//! costs depends on when the glider leaves (currents change), so costs come from the caller
//! through [`TimeDependentCosts`]. Two objectives:
//!
//! * [`fastest_route`]: earliest arrival, by time-dependent Dijkstra (optionally A*). Exact when
//!   the costs are FIFO (see [`TimeDependentCosts`]); choosing, per edge, the profile that arrives
//!   first.
//! * [`least_energy_route`]: least energy, by label-setting over Pareto labels
//!   `(energy_wh, arrival_s)` per node. See its documentation for when this is exact.
//!
//! The model has no waiting: a glider leaves a node the moment it arrives (under FIFO waiting
//! never arrives earlier, so the time objective loses nothing). A traversal is usable only if
//! `arrival_s` and `energy_wh` are finite, `arrival_s >= depart_s` and `energy_wh >= 0`; anything
//! else (NaN included) is treated like `None`, impassable: label-setting needs non-negative
//! costs, and without NaN the heap's order is total. Node ids outside the graph are unreachable.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::iter::successors;

pub type NodeId = usize;
pub type EdgeId = usize;

/// At most this many Pareto labels are kept per node by [`least_energy_route`].
pub const MAX_LABELS_PER_NODE: usize = 64;

/// Directed edges, by their tail: `out[from]` lists (to, edge id).
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    out: Vec<Vec<(NodeId, EdgeId)>>,
    edges: usize,
}

impl Adjacency {
    pub fn new(nodes: usize) -> Self {
        Self {
            out: vec![Vec::new(); nodes],
            edges: 0,
        }
    }

    /// Adds the directed edge `from → to`; ids are 0, 1, 2, ... in the order added.
    ///
    /// # Panics
    /// If `from` or `to` is not a node of the graph.
    pub fn add_edge(&mut self, from: NodeId, to: NodeId) -> EdgeId {
        let nodes = self.out.len();
        assert!(
            from < nodes && to < nodes,
            "edge {from} -> {to} names a node outside the graph of {nodes} nodes"
        );
        let id = self.edges;
        self.out[from].push((to, id));
        self.edges += 1;
        id
    }

    pub fn nodes(&self) -> usize {
        self.out.len()
    }

    pub fn edges(&self) -> usize {
        self.edges
    }

    /// The edges leaving `from`, as (to, edge id), in the order they were added.
    pub fn out(&self, from: NodeId) -> &[(NodeId, EdgeId)] {
        &self.out[from]
    }
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Traversal {
    pub arrival_s: f64,
    pub energy_wh: f64,
}

/// What flying an edge costs, for a profile, leaving at a time. Implementations must be FIFO per
/// (edge, profile): leaving later never arrives earlier (arrival_s is non-decreasing in
/// depart_s). They must also be deterministic, because routes are rebuilt by replaying the
/// chosen edges.
pub trait TimeDependentCosts: Sync {
    fn profiles(&self) -> usize;
    /// None: the edge cannot be flown with this profile (too shallow, blocked).
    fn traverse(&self, edge: EdgeId, profile: usize, depart_s: f64) -> Option<Traversal>;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    Time,
    Energy,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RouteLeg {
    pub from: NodeId,
    pub to: NodeId,
    pub edge: EdgeId,
    pub profile: usize,
    pub depart_s: f64,
    pub arrival_s: f64,
    pub energy_wh: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Route {
    pub legs: Vec<RouteLeg>,
    pub depart_s: f64,
    pub arrival_s: f64,
    pub energy_wh: f64,
}

impl Route {
    fn stay(depart_s: f64) -> Self {
        Self {
            legs: Vec::new(),
            depart_s,
            arrival_s: depart_s,
            energy_wh: 0.0,
        }
    }

    /// The nodes visited, start and end included; empty for an empty route (from == to), which
    /// does not record its node.
    pub fn nodes(&self) -> Vec<NodeId> {
        let mut nodes = Vec::with_capacity(self.legs.len() + 1);
        if let Some(first) = self.legs.first() {
            nodes.push(first.from);
        }
        nodes.extend(self.legs.iter().map(|leg| leg.to));
        nodes
    }

    pub fn duration_s(&self) -> f64 {
        self.arrival_s - self.depart_s
    }
}

/// `traverse`, with unusable answers (NaN, infinite, negative duration or energy) turned into
/// `None`, so that the searches below only ever see finite non-negative costs.
fn usable(
    costs: &impl TimeDependentCosts,
    edge: EdgeId,
    profile: usize,
    depart_s: f64,
) -> Option<Traversal> {
    let t = costs.traverse(edge, profile, depart_s)?;
    let ok = t.arrival_s.is_finite()
        && t.energy_wh.is_finite()
        && t.arrival_s >= depart_s
        && t.energy_wh >= 0.0;
    ok.then_some(t)
}

/// An f64 with a total order, for heap keys: the bits are remapped so that integer order is
/// numeric order (negatives flipped whole, positives with the sign bit set). Keys are never NaN
/// (costs are filtered by [`usable`], bounds are sanitised), where this order would be arbitrary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct TotalF64(u64);

impl TotalF64 {
    pub(super) fn new(x: f64) -> Self {
        let bits = x.to_bits();
        let negative = (bits >> 63) * u64::MAX; // all ones or all zeros
        Self(bits ^ (negative | 1 << 63))
    }
}

/// Min-heap entry: smallest key first, then smallest tie, then smallest id, so that runs are
/// reproducible on exact ties.
pub(super) type Entry = Reverse<(TotalF64, TotalF64, usize)>;

pub(super) fn entry(key: f64, tie: f64, id: usize) -> Entry {
    Reverse((TotalF64::new(key), TotalF64::new(tie), id))
}

/// The caller's lower bound, evaluated at most once per node (bounds such as great-circle
/// distance over top speed are not free). NaN or negative bounds count as 0; an infinite bound
/// declares the target unreachable from that node, which prunes it.
struct Bound<F> {
    f: F,
    cache: Vec<f64>,
}

impl<F: Fn(NodeId) -> f64> Bound<F> {
    fn new(f: F, nodes: usize) -> Self {
        Self {
            f,
            cache: vec![f64::NAN; nodes],
        }
    }

    fn at(&mut self, node: NodeId) -> f64 {
        let cached = self.cache[node];
        if !cached.is_nan() {
            return cached;
        }
        let bound = (self.f)(node).max(0.0); // max ignores NaN
        self.cache[node] = bound;
        bound
    }
}

/// One hop of a search tree, `(from, to, edge, profile)`: how a node (or label) was reached.
#[derive(Debug, Clone, Copy)]
struct Hop(NodeId, NodeId, EdgeId, usize);

/// Rebuilds a route by flying `hops` (given from the end back to the start, as searches find
/// them) again from `depart_s`, so that every leg's numbers are
/// exactly what the costs say for that departure (searches that reopen nodes may otherwise
/// keep a departure time that a later improvement superseded).
fn replay(costs: &impl TimeDependentCosts, hops: Vec<Hop>, depart_s: f64) -> Option<Route> {
    let mut route = Route::stay(depart_s);
    route.legs.reserve(hops.len());
    for Hop(from, to, edge, profile) in hops.into_iter().rev() {
        let t = usable(costs, edge, profile, route.arrival_s)?;
        route.legs.push(RouteLeg {
            from,
            to,
            edge,
            profile,
            depart_s: route.arrival_s,
            arrival_s: t.arrival_s,
            energy_wh: t.energy_wh,
        });
        route.arrival_s = t.arrival_s;
        route.energy_wh += t.energy_wh;
    }
    Some(route)
}

/// The answer for invalid queries (None) and for from == to (an empty route); None otherwise.
fn trivial(adj: &Adjacency, from: NodeId, to: NodeId, depart_s: f64) -> Option<Option<Route>> {
    if from >= adj.nodes() || to >= adj.nodes() || !depart_s.is_finite() {
        Some(None)
    } else {
        (from == to).then(|| Some(Route::stay(depart_s)))
    }
}

/// Earliest arrival at `to` leaving `from` at `depart_s`, by time-dependent Dijkstra, exact for
/// FIFO costs. On each edge the profile arriving first is used (ties: less energy, then the
/// lower profile index).
///
/// `lower_bound_s(node)` turns this into A*: it must never exceed the true remaining time from
/// `node` to `to` (admissible). With a consistent bound (or `|_| 0.0`, plain Dijkstra) every
/// node is expanded once; with a merely admissible one nodes may be reopened, which stays exact
/// but costs time.
///
/// Returns `None` when `to` cannot be reached (or a node id or `depart_s` is invalid); from ==
/// to gives an empty route arriving at `depart_s`.
pub fn fastest_route(
    adj: &Adjacency,
    costs: &impl TimeDependentCosts,
    from: NodeId,
    to: NodeId,
    depart_s: f64,
    lower_bound_s: impl Fn(NodeId) -> f64,
) -> Option<Route> {
    if let Some(answer) = trivial(adj, from, to, depart_s) {
        return answer;
    }
    let nodes = adj.nodes();
    let profiles = costs.profiles();
    let mut arrival_s = vec![f64::INFINITY; nodes];
    let mut reached_by: Vec<Option<Hop>> = vec![None; nodes];
    let mut bound = Bound::new(lower_bound_s, nodes);
    let mut heap = BinaryHeap::with_capacity(nodes.min(1 << 16));

    arrival_s[from] = depart_s;
    // Entries carry the arrival as their tie-breaker, which also tells stale ones apart.
    heap.push(entry(depart_s + bound.at(from), depart_s, from));
    while let Some(Reverse((_, TotalF64(at_bits), u))) = heap.pop() {
        let at_s = arrival_s[u];
        if at_bits != TotalF64::new(at_s).0 {
            continue; // superseded by a later, better push
        }
        if u == to {
            let back = successors(reached_by[to], |hop| reached_by[hop.0]);
            return replay(costs, back.collect(), depart_s);
        }
        for &(v, edge) in adj.out(u) {
            let mut best: Option<(Traversal, usize)> = None;
            for profile in 0..profiles {
                let Some(t) = usable(costs, edge, profile, at_s) else {
                    continue;
                };
                let better = best
                    .is_none_or(|(b, _)| (t.arrival_s, t.energy_wh) < (b.arrival_s, b.energy_wh));
                if better {
                    best = Some((t, profile));
                }
            }
            let Some((t, profile)) = best else { continue };
            if t.arrival_s >= arrival_s[v] {
                continue;
            }
            let h = bound.at(v);
            if h.is_infinite() {
                continue;
            }
            arrival_s[v] = t.arrival_s;
            reached_by[v] = Some(Hop(u, v, edge, profile));
            heap.push(entry(t.arrival_s + h, t.arrival_s, v));
        }
    }
    None
}

/// A partial route in the energy search: reaching `node` at `arrival_s` having used
/// `energy_wh`. Labels are never removed from the arena (children point at their parents);
/// `alive` is cleared when a label leaves its node's Pareto front.
#[derive(Debug, Clone, Copy)]
struct Label {
    node: NodeId,
    energy_wh: f64,
    arrival_s: f64,
    parent: Option<(usize, Hop)>,
    alive: bool,
}

/// `a` dominates `b` when it is no worse in both energy and arrival. Equal labels dominate each
/// other, so the one already kept wins: deterministic.
fn dominates(a: &Label, b: &Label) -> bool {
    a.energy_wh <= b.energy_wh && a.arrival_s <= b.arrival_s
}

/// Orders labels worst-last for the cap: more energy is worse, then later arrival, then the
/// younger label.
fn energy_order(labels: &[Label], a: usize, b: usize) -> Ordering {
    let (la, lb) = (&labels[a], &labels[b]);
    la.energy_wh
        .total_cmp(&lb.energy_wh)
        .then(la.arrival_s.total_cmp(&lb.arrival_s))
        .then(a.cmp(&b))
}

/// Adds label `id` to its node's Pareto front unless something there dominates it; drops the
/// labels it dominates; evicts the worst-energy label if the front is over the cap. Returns
/// whether `id` was kept.
fn admit(front: &mut Vec<usize>, labels: &mut [Label], id: usize) -> bool {
    let new = labels[id];
    if front.iter().any(|&old| dominates(&labels[old], &new)) {
        return false;
    }
    front.retain(|&old| {
        let keep = !dominates(&new, &labels[old]);
        if !keep {
            labels[old].alive = false;
        }
        keep
    });
    front.push(id);
    if front.len() > MAX_LABELS_PER_NODE {
        let (worst_at, &worst) = front
            .iter()
            .enumerate()
            .max_by(|(_, a), (_, b)| energy_order(labels, **a, **b))
            .expect("front is not empty");
        front.swap_remove(worst_at);
        labels[worst].alive = false;
        return worst != id;
    }
    true
}

/// Least total energy from `from` to `to` leaving at `depart_s`, by label-setting over Pareto
/// labels `(energy_wh, arrival_s)` per node: labels are expanded in order of energy (plus
/// `lower_bound_wh`, an admissible lower bound on the energy still needed to reach `to`; pass
/// `|_| 0.0` for none), and a label no better than another at the same node in both energy and
/// arrival is dropped. Profiles are alternatives: each one flown on an edge makes its own label.
///
/// When this is exact: dropping a label that arrives later with more energy assumes that
/// arriving earlier is never a disadvantage further on. That holds when, for every edge and
/// profile, leaving later neither arrives earlier (FIFO) nor uses less energy (for example when
/// energy does not depend on the departure time at all). Then the result is the least-energy
/// route over all paths, and it is a simple path. When leaving later can be cheaper (a current
/// that turns favourable), a dropped label might have led to a cheaper route, so the result is a
/// feasible route whose energy is at most that of the route [`fastest_route`] finds, but it may
/// not be the least. Above [`MAX_LABELS_PER_NODE`] labels at a node the best-energy ones are
/// kept, which may also make the result approximate.
///
/// Exact ties are broken deterministically (smaller energy, then earlier arrival, then the
/// label created first). Returns `None` when `to` cannot be reached; from == to gives an empty
/// route.
pub fn least_energy_route(
    adj: &Adjacency,
    costs: &impl TimeDependentCosts,
    from: NodeId,
    to: NodeId,
    depart_s: f64,
    lower_bound_wh: impl Fn(NodeId) -> f64,
) -> Option<Route> {
    if let Some(answer) = trivial(adj, from, to, depart_s) {
        return answer;
    }
    let nodes = adj.nodes();
    let profiles = costs.profiles();
    let mut bound = Bound::new(lower_bound_wh, nodes);
    let mut labels = vec![Label {
        node: from,
        energy_wh: 0.0,
        arrival_s: depart_s,
        parent: None,
        alive: true,
    }];
    let mut fronts: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    fronts[from].push(0);
    let mut heap = BinaryHeap::new();
    heap.push(entry(bound.at(from), depart_s, 0));
    while let Some(Reverse((_, _, id))) = heap.pop() {
        let label = labels[id];
        if !label.alive {
            continue;
        }
        if label.node == to {
            let back = successors(label.parent, |&(parent, _)| labels[parent].parent);
            return replay(costs, back.map(|(_, hop)| hop).collect(), depart_s);
        }
        for &(v, edge) in adj.out(label.node) {
            let h = bound.at(v);
            if h.is_infinite() {
                continue;
            }
            for profile in 0..profiles {
                let Some(t) = usable(costs, edge, profile, label.arrival_s) else {
                    continue;
                };
                let child = labels.len();
                labels.push(Label {
                    node: v,
                    energy_wh: label.energy_wh + t.energy_wh,
                    arrival_s: t.arrival_s,
                    parent: Some((id, Hop(label.node, v, edge, profile))),
                    alive: true,
                });
                if admit(&mut fronts[v], &mut labels, child) {
                    heap.push(entry(labels[child].energy_wh + h, t.arrival_s, child));
                } else {
                    labels.pop(); // never referenced: reuse its slot
                }
            }
        }
    }
    None
}

/// The best route by `objective`, without a heuristic.
pub fn route(
    adj: &Adjacency,
    costs: &impl TimeDependentCosts,
    from: NodeId,
    to: NodeId,
    depart_s: f64,
    objective: Objective,
) -> Option<Route> {
    match objective {
        Objective::Time => fastest_route(adj, costs, from, to, depart_s, |_| 0.0),
        Objective::Energy => least_energy_route(adj, costs, from, to, depart_s, |_| 0.0),
    }
}

/// The test oracle: tries every simple path from `from` to `to` (depth-first) with every
/// choice of profile on every edge, and returns the best by `objective` (Time: earliest
/// arrival, then less energy; Energy: less energy, then earlier arrival; the first found wins
/// exact ties). Exponential in the size of the graph: only for small graphs (about ten nodes).
pub fn exhaustive_route(
    adj: &Adjacency,
    costs: &impl TimeDependentCosts,
    from: NodeId,
    to: NodeId,
    depart_s: f64,
    objective: Objective,
) -> Option<Route> {
    if let Some(None) = trivial(adj, from, to, depart_s) {
        return None; // but from == to goes on: the search finds the empty route itself
    }
    let nodes = adj.nodes();
    let mut search = Exhaustive {
        adj,
        costs,
        to,
        objective,
        on_path: vec![false; nodes],
        legs: Vec::new(),
        depart_s,
        best: None,
    };
    search.on_path[from] = true;
    search.visit(from, depart_s, 0.0);
    search.best
}

struct Exhaustive<'a, C> {
    adj: &'a Adjacency,
    costs: &'a C,
    to: NodeId,
    objective: Objective,
    on_path: Vec<bool>,
    legs: Vec<RouteLeg>,
    depart_s: f64,
    best: Option<Route>,
}

impl<C: TimeDependentCosts> Exhaustive<'_, C> {
    fn visit(&mut self, node: NodeId, at_s: f64, used_wh: f64) {
        if node == self.to {
            let score = |arrival_s, energy_wh| match self.objective {
                Objective::Time => (arrival_s, energy_wh),
                Objective::Energy => (energy_wh, arrival_s),
            };
            let best = self.best.as_ref();
            if best.is_none_or(|b| score(at_s, used_wh) < score(b.arrival_s, b.energy_wh)) {
                self.best = Some(Route {
                    legs: self.legs.clone(),
                    depart_s: self.depart_s,
                    arrival_s: at_s,
                    energy_wh: used_wh,
                });
            }
            return;
        }
        for &(v, edge) in self.adj.out(node) {
            if self.on_path[v] {
                continue;
            }
            for profile in 0..self.costs.profiles() {
                let Some(t) = usable(self.costs, edge, profile, at_s) else {
                    continue;
                };
                self.legs.push(RouteLeg {
                    from: node,
                    to: v,
                    edge,
                    profile,
                    depart_s: at_s,
                    arrival_s: t.arrival_s,
                    energy_wh: t.energy_wh,
                });
                self.on_path[v] = true;
                self.visit(v, t.arrival_s, used_wh + t.energy_wh);
                self.on_path[v] = false;
                self.legs.pop();
            }
        }
    }
}

/// Checks FIFO for one (edge, profile) at the given departure times (any order; times where the
/// edge cannot be flown, or arrival is not finite, are skipped). Returns the first violation in
/// time order: `(t1, t2)` with `t1 < t2` but arrival(t1) > arrival(t2); `t1` is the earliest
/// departure arriving latest among those before `t2`.
pub fn fifo_violation(
    costs: &impl TimeDependentCosts,
    edge: EdgeId,
    profile: usize,
    departures_s: &[f64],
) -> Option<(f64, f64)> {
    let mut sorted: Vec<f64> = departures_s
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .collect();
    sorted.sort_by(f64::total_cmp);
    // Comparing against the latest arrival so far catches violations between samples that are
    // not adjacent, in one pass.
    let mut latest: Option<(f64, f64)> = None; // (depart_s, arrival_s)
    for t2 in sorted {
        let arrival2_s = match costs.traverse(edge, profile, t2) {
            Some(t) if t.arrival_s.is_finite() => t.arrival_s,
            _ => continue,
        };
        if let Some((t1, arrival1_s)) = latest {
            if t1 < t2 && arrival1_s > arrival2_s {
                return Some((t1, t2));
            }
            if arrival2_s <= arrival1_s {
                continue;
            }
        }
        latest = Some((t2, arrival2_s));
    }
    None
}

#[cfg(test)]
#[path = "route_tests.rs"]
mod tests;
