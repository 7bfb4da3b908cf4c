//! Adjacency matrices: every leg of a graph flown with every profile from every departure slot,
//! in parallel, and what planners read from them: a leg's cost at any departure time
//! (interpolated between slots, kept first-in-first-out) and the static cost between any two
//! nodes (the cheapest chain of legs).

use super::cost::{Criterion, EdgeCost, TravelCost};
use super::graph::{Graph, Node};
use super::route::{Adjacency, TimeDependentCosts, TotalF64, Traversal, entry};
use super::tour::CostTable;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// A leg that could not be flown, and why (node ids, profile name, departure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegFailure {
    pub from: usize,
    pub to: usize,
    pub profile: String,
    pub departure_s: f64,
    pub reason: String,
}

/// The costs of a graph's legs, for each profile and departure slot (written and read back
/// whole as JSON, so that a stored matrix is the one flown).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostMatrix {
    pub nodes: Vec<Node>,
    /// Directed legs by dense node index, sorted by (from, to).
    pub edges: Vec<(usize, usize)>,
    pub profiles: Vec<String>,
    /// Departure slots, Unix seconds, ascending.
    pub departures_s: Vec<f64>,
    /// `costs[(edge · profiles + profile) · slots + slot]`; `None` where the leg failed.
    costs: Vec<Option<EdgeCost>>,
    pub failures: Vec<LegFailure>,
}

/// Which legs to fly: all, or those leaving a range of nodes (dense indices), the block of rows
/// a worker claims.
pub type RowRange = std::ops::Range<usize>;

/// One flown leg: (edge, profile, slot) and its cost or why it failed.
pub type FlownLeg = (usize, usize, usize, Result<EdgeCost, String>);

/// Flies the legs that leave the nodes in `rows`, every profile of `cost`, every slot; calls
/// `progress` with the number of legs done so far (from any thread).
pub fn fly_rows(
    graph: &Graph,
    cost: &dyn TravelCost,
    departures_s: &[f64],
    rows: RowRange,
    progress: &(dyn Fn(u64) + Sync),
) -> Vec<FlownLeg> {
    let profiles = cost.profiles().len();
    let slots = departures_s.len();
    let first = graph.edges.partition_point(|e| e.0 < rows.start);
    let last = graph.edges.partition_point(|e| e.0 < rows.end);
    let done = AtomicU64::new(0);
    (first..last)
        .into_par_iter()
        .flat_map_iter(|e| {
            let (a, b) = graph.edges[e];
            let (pa, pb) = (graph.nodes[a].position(), graph.nodes[b].position());
            let flown: Vec<FlownLeg> = (0..profiles)
                .flat_map(|p| (0..slots).map(move |s| (p, s)))
                .map(|(p, s)| {
                    let r = cost
                        .travel(pa, pb, p, departures_s[s])
                        .map_err(|f| f.reason);
                    (e, p, s, r)
                })
                .collect();
            progress(done.fetch_add(flown.len() as u64, Ordering::Relaxed) + flown.len() as u64);
            flown
        })
        .collect()
}

impl CostMatrix {
    /// Flies every leg of `graph` (see [`fly_rows`]).
    pub fn fly(
        graph: &Graph,
        cost: &dyn TravelCost,
        departures_s: &[f64],
        progress: &(dyn Fn(u64) + Sync),
    ) -> CostMatrix {
        let flown = fly_rows(graph, cost, departures_s, 0..graph.nodes.len(), progress);
        Self::assemble(
            graph,
            cost.profiles().to_vec(),
            departures_s.to_vec(),
            flown,
        )
    }

    /// A matrix from legs flown in blocks (by any number of workers); a leg never flown stays
    /// `None` and is listed as failed.
    pub fn assemble(
        graph: &Graph,
        profiles: Vec<String>,
        departures_s: Vec<f64>,
        flown: Vec<FlownLeg>,
    ) -> CostMatrix {
        let (p_n, s_n) = (profiles.len(), departures_s.len());
        let mut costs = vec![None; graph.edges.len() * p_n * s_n];
        let mut seen = vec![false; costs.len()];
        let mut failures = Vec::new();
        for (e, p, s, r) in flown {
            let k = (e * p_n + p) * s_n + s;
            if k >= costs.len() {
                continue;
            }
            seen[k] = true;
            match r {
                Ok(c) => costs[k] = Some(c),
                Err(reason) => failures.push((k, reason)),
            }
        }
        for (k, was) in seen.iter().enumerate() {
            if !was {
                failures.push((k, "not flown".into()));
            }
        }
        failures.sort_by_key(|f| f.0);
        let failures = failures
            .into_iter()
            .map(|(k, reason)| {
                let (e, rest) = (k / (p_n * s_n), k % (p_n * s_n));
                let (a, b) = graph.edges[e];
                LegFailure {
                    from: graph.nodes[a].id,
                    to: graph.nodes[b].id,
                    profile: profiles[rest / s_n].clone(),
                    departure_s: departures_s[rest % s_n],
                    reason,
                }
            })
            .collect();
        CostMatrix {
            nodes: graph.nodes.clone(),
            edges: graph.edges.clone(),
            profiles,
            departures_s,
            costs,
            failures,
        }
    }

    /// The cost of leg `edge` with `profile` from slot `slot`.
    pub fn get(&self, edge: usize, profile: usize, slot: usize) -> Option<EdgeCost> {
        let k = (edge * self.profiles.len() + profile) * self.departures_s.len() + slot;
        self.costs.get(k).copied().flatten()
    }

    /// Legs flown (successfully or not).
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }

    /// The legs as an adjacency list (edge ids are this matrix's).
    pub fn adjacency(&self) -> Adjacency {
        let mut adj = Adjacency::new(self.nodes.len());
        for &(a, b) in &self.edges {
            adj.add_edge(a, b);
        }
        adj
    }

    /// The edge from `a` to `b` (dense indices), if the graph has it.
    pub fn edge_between(&self, a: usize, b: usize) -> Option<usize> {
        let i = self.edges.partition_point(|e| *e < (a, b));
        (self.edges.get(i) == Some(&(a, b))).then_some(i)
    }

    /// The cheapest profile of a leg from a slot by `criterion`, and its cost.
    pub fn best_profile(
        &self,
        edge: usize,
        slot: usize,
        criterion: Criterion,
    ) -> Option<(usize, EdgeCost)> {
        (0..self.profiles.len())
            .filter_map(|p| self.get(edge, p, slot).map(|c| (p, c)))
            .min_by(|x, y| criterion.of(&x.1).total_cmp(&criterion.of(&y.1)))
    }

    /// Each leg's cost by `criterion` from slot `slot` with its cheapest profile (INFINITY where
    /// no profile flies it): the static weights of the closure and its chains.
    fn leg_weights(&self, criterion: Criterion, slot: usize) -> Vec<f64> {
        (0..self.edges.len())
            .map(|e| {
                self.best_profile(e, slot, criterion)
                    .map_or(f64::INFINITY, |(_, c)| criterion.of(&c))
            })
            .collect()
    }

    /// The cheapest chains of legs between every pair of nodes from slot `slot` by `criterion`
    /// (each leg with its cheapest profile): the static table tours are searched on. Chains, not
    /// just legs, so a 4-neighbour grid still has a cost between any two nodes.
    pub fn closure(&self, criterion: Criterion, slot: usize) -> CostTable {
        let n = self.nodes.len();
        let weights = self.leg_weights(criterion, slot);
        let adj = self.adjacency();
        let rows: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|s| shortest_from(&adj, &weights, s).0)
            .collect();
        CostTable::from_fn(n, |i, j| rows[i][j])
    }

    /// The cheapest chain of legs from `a` to `b` (dense indices) as (edge, profile) pairs.
    pub fn chain(
        &self,
        a: usize,
        b: usize,
        criterion: Criterion,
        slot: usize,
    ) -> Option<Vec<(usize, usize)>> {
        let weights = self.leg_weights(criterion, slot);
        let (dist, via) = shortest_from(&self.adjacency(), &weights, a);
        if !dist[b].is_finite() {
            return None;
        }
        let mut legs = Vec::new();
        let mut at = b;
        while at != a {
            let e = via[at]?;
            let (p, _) = self.best_profile(e, slot, criterion)?;
            legs.push((e, p));
            at = self.edges[e].0;
        }
        legs.reverse();
        Some(legs)
    }

    /// The slot whose departure is the latest at or before `time_s` (the first before any).
    pub fn slot_at(&self, time_s: f64) -> usize {
        self.departures_s
            .partition_point(|&t| t <= time_s)
            .saturating_sub(1)
    }
}

/// Static Dijkstra from `source`: distances and the edge each node was reached by.
fn shortest_from(
    adj: &Adjacency,
    weights: &[f64],
    source: usize,
) -> (Vec<f64>, Vec<Option<usize>>) {
    let n = adj.nodes();
    let mut dist = vec![f64::INFINITY; n];
    let mut via = vec![None; n];
    let mut heap = std::collections::BinaryHeap::new();
    dist[source] = 0.0;
    heap.push(entry(0.0, 0.0, source));
    while let Some(std::cmp::Reverse((key, _, u))) = heap.pop() {
        if key != TotalF64::new(dist[u]) {
            continue; // superseded by a shorter distance
        }
        let d = dist[u];
        for &(v, e) in adj.out(u) {
            let nd = d + weights[e];
            if nd < dist[v] {
                dist[v] = nd;
                via[v] = Some(e);
                heap.push(entry(nd, 0.0, v));
            }
        }
    }
    (dist, via)
}

/// A leg's cost at any departure time: the travel time and energy interpolated linearly
/// between the slots around it (held at the first and last slot outside them). Arrivals are
/// kept first-in-first-out by letting the glider wait for a later slot when that arrives
/// sooner (waiting is counted as time, and the later slot's energy is taken): leaving later
/// then never arrives earlier, which the time-dependent route search needs to be exact.
impl TimeDependentCosts for CostMatrix {
    fn profiles(&self) -> usize {
        self.profiles.len()
    }

    fn traverse(&self, edge: usize, profile: usize, depart_s: f64) -> Option<Traversal> {
        let slots = &self.departures_s;
        let at = |s: usize| self.get(edge, profile, s);
        let k = slots.partition_point(|&t| t <= depart_s);
        let here = if k == 0 {
            at(0)?
        } else if k == slots.len() {
            at(k - 1)?
        } else {
            let (a, b) = (at(k - 1)?, at(k)?);
            let w = (depart_s - slots[k - 1]) / (slots[k] - slots[k - 1]);
            EdgeCost {
                time_s: a.time_s + w * (b.time_s - a.time_s),
                energy_wh: a.energy_wh + w * (b.energy_wh - a.energy_wh),
                distance_water_m: a.distance_water_m
                    + w * (b.distance_water_m - a.distance_water_m),
                distance_ground_m: a.distance_ground_m
                    + w * (b.distance_ground_m - a.distance_ground_m),
            }
        };
        let mut best = Traversal {
            arrival_s: depart_s + here.time_s,
            energy_wh: here.energy_wh,
        };
        for (s, &t) in slots.iter().enumerate().skip(k) {
            if t >= best.arrival_s {
                break;
            }
            if let Some(c) = at(s) {
                if t + c.time_s < best.arrival_s {
                    best = Traversal {
                        arrival_s: t + c.time_s,
                        energy_wh: c.energy_wh,
                    };
                }
            }
        }
        Some(best)
    }
}
