//! The reference paper's planning experiment with no files: a 30-node, 4-neighbour grid
//! between Nice and Calvi (2500 m validation distance), its matrix flown with the SEA041-like
//! profile through the synthetic Ligurian Sea, and the coverage tours from node 0 (north-west
//! corner) and node 29 (south-east corner) flown end to end, side by side with the paper's
//! Table 3.

use super::cost::{Criterion, SimulatedCost};
use super::graph::{DepthNeed, Graph, GridSpec, Neighbourhood};
use super::matrix::CostMatrix;
use super::nogo::NoGoZones;
use super::planned::{ConfirmedPlan, fly_path};
use super::planner::{PlannedPath, TourMethod, plan_tour};
use crate::env::Environment;
use crate::mission::{MissionPlan, scenarios};
use crate::vehicle::Vehicle;
use serde::Serialize;

/// The demo's grid: 5 rows × 6 columns, about 5 km apart, across the Northern Current 10 to 30 km
/// off the Riviera south-west of Nice, all in deep water.
pub const DEMO_GRID: GridSpec = GridSpec {
    lat_min_deg: 43.40,
    lon_min_deg: 7.27,
    lat_max_deg: 43.58,
    lon_max_deg: 7.58,
    rows: 5,
    cols: 6,
};

pub const DEMO_VALIDATION_DISTANCE_M: f64 = 2500.0;

/// The paper's Table 3 (Hamiltonian path starts): (start node, days, km, energy left %).
pub const REFERENCE_TABLE_3: [(usize, f64, f64, f64); 2] =
    [(0, 5.67, 86.93, 83.18), (29, 5.19, 66.64, 84.61)];

/// One start node's tour, planned and flown.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemoTour {
    pub start: usize,
    pub order: Vec<usize>,
    pub path: PlannedPath,
    pub confirmed: ConfirmedPlan,
}

/// What the demo found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanningDemo {
    pub graph: Graph,
    pub matrix: CostMatrix,
    pub tours: Vec<DemoTour>,
}

/// The template the demo flies: the SEA041-like profile, payload and pack.
pub fn demo_template() -> MissionPlan {
    scenarios::sea041()
}

/// The demo's graph and its matrix (one profile, one departure at the template's start).
pub fn demo_matrix(vehicle: &dyn Vehicle) -> Result<(Graph, CostMatrix), String> {
    demo_matrix_slots(vehicle, 1, 3600.0)
}

/// The demo's graph and its matrix flown from `slots` departures `every_s` apart.
pub fn demo_matrix_slots(
    vehicle: &dyn Vehicle,
    slots: usize,
    every_s: f64,
) -> Result<(Graph, CostMatrix), String> {
    let template = demo_template();
    let sea = scenarios::ligurian_sea_for(&template);
    let graph = Graph::build(
        DEMO_GRID.nodes(),
        Neighbourhood::Four,
        &sea,
        DepthNeed::of_template(&template),
        &NoGoZones::default(),
    );
    let resolved = template
        .validate(vehicle, "the demo template")
        .map_err(|e| e.to_string())?;
    let cost = SimulatedCost::new(
        vehicle,
        Environment::new(&sea, &sea),
        &resolved,
        DEMO_VALIDATION_DISTANCE_M,
    );
    let departures: Vec<f64> = (0..slots)
        .map(|k| resolved.start_time_s + k as f64 * every_s)
        .collect();
    let matrix = CostMatrix::fly(&graph, &cost, &departures, &|_| {});
    Ok((graph, matrix))
}

/// The whole experiment: the matrix, and the heuristic tours from nodes 0 and 29 flown.
pub fn planning_demo(vehicle: &dyn Vehicle) -> Result<PlanningDemo, String> {
    let (graph, matrix) = demo_matrix(vehicle)?;
    let template = demo_template();
    let sea = scenarios::ligurian_sea_for(&template);
    let depart_s = matrix.departures_s[0];
    let mut tours = Vec::new();
    for start_id in [0, 29] {
        let start = graph.require(start_id)?;
        let path = plan_tour(
            &graph,
            &matrix,
            start,
            TourMethod::Heuristic,
            Criterion::Energy,
            depart_s,
        )?;
        let confirmed = fly_path(
            &template,
            &format!("coverage tour from node {start_id}"),
            &graph.nodes,
            start,
            &path.legs,
            path.estimate,
            DEMO_VALIDATION_DISTANCE_M,
            vehicle,
            Environment::new(&sea, &sea),
        )?;
        tours.push(DemoTour {
            start: start_id,
            order: path.order.iter().map(|&i| graph.nodes[i].id).collect(),
            path,
            confirmed,
        });
    }
    Ok(PlanningDemo {
        graph,
        matrix,
        tours,
    })
}
