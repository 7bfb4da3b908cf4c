//! Multi-glider coverage: split a set of targets among k gliders, each flying an open path from
//! its own launch node, minimising either the makespan (the longest glider's cost) or the total
//! cost, then tour each glider's share with the single-glider solvers in [`super::tour`].

use super::tour::search::{Cost, Legs, local_search};
use super::tour::{
    CostTable, NodeId, Tour, TourError, held_karp, heuristic, lower_bound, path_cost,
};
use std::cmp::Ordering;

#[cfg(test)]
#[path = "fleet_tests.rs"]
mod tests;

/// Glider shares up to this many nodes (launch included) are re-solved exactly at the end;
/// Held–Karp grows as 2^n, and 12 keeps it around a millisecond.
const EXACT_SHARE_NODES: usize = 12;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FleetObjective {
    /// The largest single tour cost (e.g. mission duration when gliders fly in parallel).
    Makespan,
    /// The sum of all tour costs (e.g. total energy).
    TotalCost,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FleetPlan {
    /// One per glider, in the order of `launches`; `order` starts with the glider's launch node.
    /// Each `lower_bound` bounds only that glider's path over its own assigned targets (the
    /// bound of [`lower_bound`] on its subset, or the exact cost when Held–Karp solved it); the
    /// fleet as a whole gets no bound beyond that.
    pub tours: Vec<Tour>,
    pub makespan: f64,
    pub total_cost: f64,
}

/// k gliders start at `launches[g]` (node ids in `costs`, distinct from `targets`; two gliders may
/// share a launch node) and together visit every node in `targets` exactly once, each glider an
/// open path. Minimises the makespan or the total cost.
///
/// Method: two initial assignments (each target to its cheapest launch; and greedy insertion,
/// each step placing the target/glider pair that grows the objective least), each improved by
/// moving single targets between gliders and swapping target pairs while the objective improves
/// (for the makespan, compared leximax: the sorted tour costs, largest first, so ties at the
/// maximum still make progress), with 2-opt/Or-opt after every accepted change. The better plan
/// is kept and each glider's share re-solved (Held–Karp up to 12 nodes, else [`heuristic`]).
/// With one glider this is exactly the single-glider solve. Deterministic. A glider may get no
/// targets (its tour is just its launch node).
pub fn fleet_tours(
    costs: &CostTable,
    launches: &[NodeId],
    targets: &[NodeId],
    objective: FleetObjective,
) -> Result<FleetPlan, TourError> {
    let n = costs.len();
    if launches.is_empty() || n == 0 {
        return Err(TourError::NoNodes);
    }
    if let Some(&bad) = launches.iter().chain(targets).find(|&&v| v >= n) {
        return Err(TourError::StartOutOfRange { start: bad, n });
    }
    let mut seen = vec![false; n];
    for &t in targets {
        if seen[t] || launches.contains(&t) {
            return Err(TourError::DuplicateNode { node: t });
        }
        seen[t] = true;
    }
    let k = launches.len();
    let orders: Vec<Vec<NodeId>> = if k == 1 {
        vec![
            std::iter::once(launches[0])
                .chain(targets.iter().copied())
                .collect(),
        ]
    } else {
        // Work on the sub-table of the nodes involved, so unrelated graph nodes cost nothing.
        let mut nodes: Vec<NodeId> = Vec::new();
        for &v in launches.iter().chain(targets) {
            if !nodes.contains(&v) {
                nodes.push(v);
            }
        }
        let local = |v: NodeId| nodes.iter().position(|&u| u == v).unwrap_or(0);
        let sub = costs.subset(&nodes);
        let legs = Legs::new(&sub);
        let starts: Vec<NodeId> = launches.iter().map(|&v| local(v)).collect();
        let goals: Vec<NodeId> = targets.iter().map(|&v| local(v)).collect();
        let mut best: Option<(Vec<Cost>, Vec<Vec<NodeId>>)> = None;
        for mut plan in [
            nearest_launch(&legs, &starts, &goals),
            greedy_insertion(&legs, &starts, &goals, objective),
        ] {
            improve(&legs, &mut plan, objective);
            let c = tour_costs(&legs, &plan);
            if best
                .as_ref()
                .is_none_or(|(b, _)| better(&c, b, objective, legs.eps))
            {
                best = Some((c, plan));
            }
        }
        let plan = best.map(|b| b.1).unwrap_or_default();
        plan.into_iter()
            .map(|o| o.into_iter().map(|v| nodes[v]).collect())
            .collect()
    };
    let mut tours = Vec::with_capacity(k);
    for order in orders {
        tours.push(solve_share(costs, order, k == 1)?);
    }
    let makespan = tours.iter().map(|t| t.cost).fold(0.0, f64::max);
    let total_cost = tours.iter().map(|t| t.cost).sum();
    Ok(FleetPlan {
        tours,
        makespan,
        total_cost,
    })
}

/// Re-solves one glider's share (launch first) and keeps the cheaper of that and `order`, unless
/// `fresh`, where the single-glider solver's answer is taken as is.
fn solve_share(costs: &CostTable, order: Vec<NodeId>, fresh: bool) -> Result<Tour, TourError> {
    let sub = costs.subset(&order);
    let solved = if order.len() <= EXACT_SHARE_NODES {
        held_karp(&sub, 0)
    } else {
        heuristic(&sub, 0, 1).map(|mut v| v.swap_remove(0))
    };
    let lb = lower_bound(&sub, 0);
    let kept = match solved {
        Ok(t) if fresh || t.cost <= path_cost(costs, &order) => Tour {
            order: t.order.iter().map(|&i| order[i]).collect(),
            cost: t.cost,
            lower_bound: t.lower_bound.max(lb),
        },
        Ok(_) => Tour {
            cost: path_cost(costs, &order),
            order,
            lower_bound: lb,
        },
        Err(e) => return Err(e),
    };
    if kept.cost.is_finite() {
        Ok(kept)
    } else {
        Err(TourError::NoPath)
    }
}

fn tour_costs(legs: &Legs, plan: &[Vec<NodeId>]) -> Vec<Cost> {
    plan.iter().map(|o| legs.path(o)).collect()
}

/// Whether tour costs `a` beat `b` under `objective` by more than `eps`.
fn better(a: &[Cost], b: &[Cost], objective: FleetObjective, eps: f64) -> bool {
    let total = |v: &[Cost]| v.iter().fold(Cost::ZERO, |s, &c| s + c);
    let leximax = |v: &[Cost]| {
        let mut s = v.to_vec();
        s.sort_by(|x, y| y.cmp_total(x));
        s
    };
    let leximax_better = || {
        for (x, y) in leximax(a).iter().zip(leximax(b).iter()) {
            if x.beats(*y, eps) {
                return true;
            }
            if y.beats(*x, eps) {
                return false;
            }
        }
        false
    };
    match objective {
        FleetObjective::Makespan => leximax_better(),
        FleetObjective::TotalCost => {
            let (ta, tb) = (total(a), total(b));
            ta.beats(tb, eps) || (!tb.beats(ta, eps) && leximax_better())
        }
    }
}

/// Each target to the glider whose launch reaches it cheapest, inserted cheaply into its path.
fn nearest_launch(legs: &Legs, starts: &[NodeId], goals: &[NodeId]) -> Vec<Vec<NodeId>> {
    let mut plan: Vec<Vec<NodeId>> = starts.iter().map(|&s| vec![s]).collect();
    for &t in goals {
        let g = (0..starts.len())
            .min_by(|&a, &b| legs.leg(starts[a], t).cmp_total(&legs.leg(starts[b], t)))
            .unwrap_or(0);
        let (at, _) = legs.best_insertion(&plan[g], t);
        plan[g].insert(at, t);
    }
    for o in &mut plan {
        local_search(legs, o);
    }
    plan
}

/// Repeatedly places the target/glider pair whose cheapest insertion grows the objective least:
/// the resulting tour cost for the makespan, the insertion cost for the total.
fn greedy_insertion(
    legs: &Legs,
    starts: &[NodeId],
    goals: &[NodeId],
    objective: FleetObjective,
) -> Vec<Vec<NodeId>> {
    let mut plan: Vec<Vec<NodeId>> = starts.iter().map(|&s| vec![s]).collect();
    let mut cost = vec![Cost::ZERO; starts.len()];
    let mut left: Vec<NodeId> = goals.to_vec();
    while !left.is_empty() {
        let mut pick: Option<(Cost, usize, usize, usize, Cost)> = None;
        for (li, &t) in left.iter().enumerate() {
            for (g, o) in plan.iter().enumerate() {
                let (at, d) = legs.best_insertion(o, t);
                let key = match objective {
                    FleetObjective::Makespan => cost[g] + d,
                    FleetObjective::TotalCost => d,
                };
                if pick.is_none_or(|p| key.cmp_total(&p.0) == Ordering::Less) {
                    pick = Some((key, li, g, at, d));
                }
            }
        }
        let Some((_, li, g, at, d)) = pick else { break };
        plan[g].insert(at, left.remove(li));
        cost[g] = cost[g] + d;
    }
    for o in &mut plan {
        local_search(legs, o);
    }
    plan
}

/// Moves and swaps targets between gliders while the objective improves by more than eps.
fn improve(legs: &Legs, plan: &mut [Vec<NodeId>], objective: FleetObjective) {
    let k = plan.len();
    let mut costs = tour_costs(legs, plan);
    let removal = |o: &[NodeId], i: usize| {
        let next = o.get(i + 1).copied();
        let joined = next.map_or(Cost::ZERO, |b| legs.leg(o[i - 1], b));
        let cut = legs.leg(o[i - 1], o[i]) + next.map_or(Cost::ZERO, |b| legs.leg(o[i], b));
        joined - cut
    };
    // Every accepted change lowers the objective by more than eps; the cap is only a backstop.
    for _ in 0..1_000 {
        let mut changed = false;
        for a in 0..k {
            let mut i = 1;
            while i < plan[a].len() {
                let t = plan[a][i];
                let mut applied = false;
                for b in (0..k).filter(|&b| b != a) {
                    let (at, d) = legs.best_insertion(&plan[b], t);
                    let mut trial = costs.clone();
                    trial[a] = costs[a] + removal(&plan[a], i);
                    trial[b] = costs[b] + d;
                    if better(&trial, &costs, objective, legs.eps) {
                        plan[a].remove(i);
                        plan[b].insert(at, t);
                        polish(legs, plan, &mut costs, &[a, b]);
                        (applied, changed) = (true, true);
                        break;
                    }
                }
                if !applied {
                    i += 1;
                }
            }
        }
        for a in 0..k {
            for b in a + 1..k {
                changed |= swap_pass(legs, plan, &mut costs, objective, a, b);
            }
        }
        if !changed {
            break;
        }
    }
}

/// Tries swapping each target of glider `a` with each target of glider `b`, each re-inserted at
/// its cheapest place in the other path.
fn swap_pass(
    legs: &Legs,
    plan: &mut [Vec<NodeId>],
    costs: &mut [Cost],
    objective: FleetObjective,
    a: usize,
    b: usize,
) -> bool {
    let mut changed = false;
    let mut i = 1;
    while i < plan[a].len() {
        let mut j = 1;
        while j < plan[b].len() {
            let (ta, tb) = (plan[a][i], plan[b][j]);
            let mut oa = plan[a].clone();
            oa.remove(i);
            let mut ob = plan[b].clone();
            ob.remove(j);
            let (at_a, _) = legs.best_insertion(&oa, tb);
            oa.insert(at_a, tb);
            let (at_b, _) = legs.best_insertion(&ob, ta);
            ob.insert(at_b, ta);
            let mut trial = costs.to_vec();
            trial[a] = legs.path(&oa);
            trial[b] = legs.path(&ob);
            if better(&trial, costs, objective, legs.eps) {
                plan[a] = oa;
                plan[b] = ob;
                polish(legs, plan, costs, &[a, b]);
                changed = true;
            }
            j += 1;
        }
        i += 1;
    }
    changed
}

fn polish(legs: &Legs, plan: &mut [Vec<NodeId>], costs: &mut [Cost], which: &[usize]) {
    for &g in which {
        local_search(legs, &mut plan[g]);
        costs[g] = legs.path(&plan[g]);
    }
}
