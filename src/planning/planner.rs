//! The planners over a flown [`CostMatrix`], as the CLI and the service call them: a coverage
//! tour from a start node, a time-dependent route between two nodes, and tours for a fleet.
//! Each answer is a path of [`PlannedLeg`]s (legs between non-neighbours expanded into the
//! graph's cheapest chain) with the planner's [`Estimate`], ready for [`super::planned`] to turn
//! into a plan and confirm by flying it.

use super::cost::Criterion;
use super::fleet::{FleetObjective, fleet_tours};
use super::graph::Graph;
use super::matrix::CostMatrix;
use super::planned::{Estimate, PlannedLeg};
use super::route::{Objective, Route, TimeDependentCosts, fastest_route, least_energy_route};
use super::tour::{
    CostTable, MAX_EXACT_NODES, Tour, best_time_dependent, held_karp, lawnmower, lower_bound,
    path_cost,
};
use serde::Serialize;

/// How a tour is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TourMethod {
    /// Boustrophedon rows over a grid.
    Lawnmower,
    /// Held–Karp, up to [`MAX_EXACT_NODES`] nodes.
    Exact,
    /// Construction, 2-opt and Or-opt; the best candidates re-flown with time-dependent costs.
    Heuristic,
}

impl std::str::FromStr for TourMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "lawnmower" => Ok(Self::Lawnmower),
            "exact" => Ok(Self::Exact),
            "heuristic" => Ok(Self::Heuristic),
            _ => Err(format!("method '{s}': give lawnmower, exact or heuristic")),
        }
    }
}

/// Candidates of the heuristic re-flown with time-dependent costs.
pub const TIME_DEPENDENT_CANDIDATES: usize = 5;

/// A planned path: the order of the nodes, the legs to fly, and what the matrix expects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedPath {
    /// Dense node indices in the order they are first visited.
    pub order: Vec<usize>,
    pub legs: Vec<PlannedLeg>,
    /// The static cost (by the criterion), a lower bound, and the gap between them.
    pub cost: f64,
    pub lower_bound: f64,
    pub gap: f64,
    pub estimate: Estimate,
}

/// Legs flown one after the other from `depart_s` with time-dependent costs: the arrival,
/// energy (Wh) and ground distance (m), or `None` when a leg cannot be flown.
fn fly_legs(m: &CostMatrix, start: usize, legs: &[PlannedLeg], depart_s: f64) -> Option<Estimate> {
    let (mut at, mut t, mut energy_wh, mut ground_m) = (start, depart_s, 0.0, 0.0);
    for leg in legs {
        let e = m.edge_between(at, leg.to)?;
        let tr = m.traverse(e, leg.profile, t)?;
        let slot = m.slot_at(t);
        ground_m += m
            .get(e, leg.profile, slot)
            .map_or(0.0, |c| c.distance_ground_m);
        energy_wh += tr.energy_wh;
        t = tr.arrival_s;
        at = leg.to;
    }
    Some(Estimate {
        duration_days: (t - depart_s) / 86_400.0,
        energy_wh,
        distance_km: ground_m / 1000.0,
    })
}

/// The legs of a node order: each step expanded into the cheapest chain from the slot the
/// glider gets there in.
fn expand(
    m: &CostMatrix,
    order: &[usize],
    criterion: Criterion,
    depart_s: f64,
) -> Option<Vec<PlannedLeg>> {
    let mut legs = Vec::new();
    let mut t = depart_s;
    for w in order.windows(2) {
        for (e, p) in m.chain(w[0], w[1], criterion, m.slot_at(t))? {
            let tr = m.traverse(e, p, t)?;
            t = tr.arrival_s;
            legs.push(PlannedLeg {
                to: m.edges[e].1,
                profile: p,
            });
        }
    }
    Some(legs)
}

/// The cost by `criterion` of going from `a` to `b` leaving at `t`, along the static chain of
/// the slot at `t`, every leg time-dependent: (arrival, cost).
fn chain_leg(
    m: &CostMatrix,
    a: usize,
    b: usize,
    t: f64,
    criterion: Criterion,
) -> Option<(f64, f64)> {
    let (mut now, mut cost) = (t, 0.0);
    for (e, p) in m.chain(a, b, criterion, m.slot_at(t))? {
        let tr = m.traverse(e, p, now)?;
        cost += match criterion {
            Criterion::Time => tr.arrival_s - now,
            Criterion::Energy => tr.energy_wh,
            _ => m
                .get(e, p, m.slot_at(now))
                .map_or(0.0, |c| criterion.of(&c)),
        };
        now = tr.arrival_s;
    }
    Some((now, cost))
}

/// Nodes a tour may cover: its table holds every pair (8 bytes each).
pub const MAX_TOUR_NODES: usize = 2_000;

/// A tour over every node of the matrix from `start` (dense index).
pub fn plan_tour(
    graph: &Graph,
    m: &CostMatrix,
    start: usize,
    method: TourMethod,
    criterion: Criterion,
    depart_s: f64,
) -> Result<PlannedPath, String> {
    if m.nodes.len() > MAX_TOUR_NODES {
        return Err(format!(
            "a tour covers up to {MAX_TOUR_NODES} nodes and the graph has {}: split the area or use a coarser grid",
            m.nodes.len()
        ));
    }
    if start >= m.nodes.len() {
        return Err(format!("start node #{start} is not in the graph"));
    }
    let table: CostTable = m.closure(criterion, m.slot_at(depart_s));
    let (order, cost, bound) = match method {
        TourMethod::Lawnmower => {
            let cells: Option<Vec<(usize, usize)>> = graph.nodes.iter().map(|n| n.cell).collect();
            let cells = cells.ok_or("the lawn mower needs grid nodes (--grid), not a node list")?;
            let order = lawnmower(&cells, start).map_err(|e| e.to_string())?;
            let cost = path_cost(&table, &order);
            (order, cost, lower_bound(&table, start))
        }
        TourMethod::Exact => {
            if m.nodes.len() > MAX_EXACT_NODES {
                return Err(format!(
                    "the exact method takes up to {MAX_EXACT_NODES} nodes and the graph has {}: use --method heuristic",
                    m.nodes.len()
                ));
            }
            let t: Tour = held_karp(&table, start).map_err(|e| e.to_string())?;
            (t.order, t.cost, t.lower_bound)
        }
        TourMethod::Heuristic => {
            let ranked = best_time_dependent(
                &table,
                start,
                TIME_DEPENDENT_CANDIDATES,
                depart_s,
                |a, b, t| chain_leg(m, a, b, t, criterion),
            )
            .map_err(|e| e.to_string())?;
            let (t, _, _) = ranked.into_iter().next().ok_or("no tour found")?;
            (t.order, t.cost, t.lower_bound)
        }
    };
    if !cost.is_finite() {
        return Err(
            "no tour joins every node: some legs could not be flown (see failed_legs)".into(),
        );
    }
    let legs = expand(m, &order, criterion, depart_s).ok_or("a leg of the tour cannot be flown")?;
    let estimate =
        fly_legs(m, start, &legs, depart_s).ok_or("a leg of the tour cannot be flown")?;
    let gap = if cost > 0.0 {
        (cost - bound) / cost
    } else {
        0.0
    };
    Ok(PlannedPath {
        order,
        legs,
        cost,
        lower_bound: bound,
        gap,
        estimate,
    })
}

/// The time-dependent route from `from` to `to` (dense indices), fastest or least energy, the
/// profile chosen per leg.
pub fn plan_route(
    m: &CostMatrix,
    from: usize,
    to: usize,
    objective: Objective,
    depart_s: f64,
) -> Result<(Route, PlannedPath), String> {
    let adj = m.adjacency();
    let route = match objective {
        Objective::Time => fastest_route(&adj, m, from, to, depart_s, |_| 0.0),
        Objective::Energy => least_energy_route(&adj, m, from, to, depart_s, |_| 0.0),
    }
    .ok_or("no route joins the two points through the graph (land, shallows or no-go zones in the way)")?;
    let legs: Vec<PlannedLeg> = route
        .legs
        .iter()
        .map(|l| PlannedLeg {
            to: l.to,
            profile: l.profile,
        })
        .collect();
    let estimate =
        fly_legs(m, from, &legs, depart_s).ok_or("a leg of the route cannot be flown")?;
    let cost = match objective {
        Objective::Time => route.arrival_s - route.depart_s,
        Objective::Energy => route.energy_wh,
    };
    let path = PlannedPath {
        order: route.nodes(),
        legs,
        cost,
        lower_bound: cost,
        gap: 0.0,
        estimate,
    };
    Ok((route, path))
}

/// One tour per glider from its launch node, sharing `targets` (dense indices).
pub fn plan_fleet(
    m: &CostMatrix,
    launches: &[usize],
    targets: &[usize],
    objective: FleetObjective,
    criterion: Criterion,
    depart_s: f64,
) -> Result<Vec<PlannedPath>, String> {
    if m.nodes.len() > MAX_TOUR_NODES {
        return Err(format!(
            "fleet tours cover up to {MAX_TOUR_NODES} nodes and the graph has {}",
            m.nodes.len()
        ));
    }
    let table = m.closure(criterion, m.slot_at(depart_s));
    let fleet = fleet_tours(&table, launches, targets, objective).map_err(|e| e.to_string())?;
    fleet
        .tours
        .into_iter()
        .map(|t| {
            let legs = expand(m, &t.order, criterion, depart_s).ok_or("a leg cannot be flown")?;
            let estimate =
                fly_legs(m, t.order[0], &legs, depart_s).ok_or("a leg cannot be flown")?;
            let gap = t.gap();
            Ok(PlannedPath {
                order: t.order,
                legs,
                cost: t.cost,
                lower_bound: t.lower_bound,
                gap,
                estimate,
            })
        })
        .collect()
}
