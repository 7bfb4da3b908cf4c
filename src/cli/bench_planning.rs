//! `glidepath bench` planning scenarios: the demo's 30-node matrix, its heuristic tour with
//! time-dependent re-evaluation, a 10,000-node matrix with 24 departure slots, and a
//! time-dependent route across it. One JSON object per scenario.

use anyhow::{Result, anyhow};
use glidepath::env::Environment;
use glidepath::mission::{MissionPlan, PlanFormat, scenarios};
use glidepath::planning::cost::{Criterion, SimulatedCost};
use glidepath::planning::demo::{demo_matrix, demo_matrix_slots};
use glidepath::planning::graph::{DepthNeed, Graph, GridSpec, Neighbourhood};
use glidepath::planning::matrix::CostMatrix;
use glidepath::planning::nogo::NoGoZones;
use glidepath::planning::planner::{TourMethod, plan_tour};
use glidepath::planning::route::fastest_route;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::json;
use std::time::Instant;

/// The 10,000-node grid: 100 × 100 nodes about 550 m apart, all in the deep middle of the
/// synthetic Ligurian basin.
const GRID_10K: GridSpec = GridSpec {
    lat_min_deg: 42.90,
    lon_min_deg: 7.70,
    lat_max_deg: 43.40,
    lon_max_deg: 8.38,
    rows: 100,
    cols: 100,
};

/// The 10k matrix's glider: the SEA041-like payload and pack on a 100 m saw-tooth (about
/// 500 m per cycle), so legs of one grid step take a cycle or two; 150 m validation distance.
const SHALLOW_TEMPLATE: &str = r#"
name = "bench shallow survey"
start_time = "2024-03-01T06:00:00Z"
battery_pack = "li-ion-standard"
seed = 41
[limits]
max_duration_days = 30.0
stop_at_critical_battery = false
[[waypoints]]
name = "a"
lat_deg = 43.0
lon_deg = 8.0
validation_distance_m = 150.0
[[waypoints]]
name = "b"
lat_deg = 43.1
lon_deg = 8.0
validation_distance_m = 150.0
[[navigation_profiles]]
name = "survey-100m"
vertical_speed_mps = 0.15
pitch_deg = 20.0
z_top_m = 10.0
z_bottom_m = 100.0
surface_time_s = 300.0
[[payload_profiles]]
name = "science"
sensors = ["FLBBCD", "GPCTD", "Legato", "Rinko"]
"#;
const SHALLOW_VALIDATION_M: f64 = 150.0;

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let started = Instant::now();
    let out = f();
    (out, started.elapsed().as_secs_f64() * 1e3)
}

fn wanted(name: &str, filter: Option<&str>) -> bool {
    filter.is_none_or(|f| name.contains(f))
}

pub fn run(repeats: usize, filter: Option<&str>) -> Result<()> {
    let vehicle = SeaExplorer::default_config();
    if wanted("planning-matrix-30", filter) {
        let mut times = Vec::new();
        let mut legs = 0;
        for _ in 0..repeats {
            let (r, ms) = time_ms(|| demo_matrix(&vehicle));
            let (_, m) = r.map_err(|e| anyhow!("{e}"))?;
            legs = m.len();
            times.push(ms);
        }
        let wall_ms = glidepath::stats::median(&mut times);
        println!(
            "{}",
            json!({"scenario": "planning-matrix-30", "wall_ms": wall_ms, "repeats": repeats,
            "nodes": 30, "edges": legs, "target_ms": 50})
        );
    }
    if wanted("planning-tour-30", filter) {
        let (graph, m) = demo_matrix_slots(&vehicle, 24, 3600.0).map_err(|e| anyhow!("{e}"))?;
        let depart = m.departures_s[0] + 1800.0;
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..repeats {
            let (r, ms) = time_ms(|| {
                plan_tour(
                    &graph,
                    &m,
                    0,
                    TourMethod::Heuristic,
                    Criterion::Energy,
                    depart,
                )
            });
            last = Some(r.map_err(|e| anyhow!("{e}"))?);
            times.push(ms);
        }
        let path = last.expect("one repeat");
        let wall_ms = glidepath::stats::median(&mut times);
        println!(
            "{}",
            json!({"scenario": "planning-tour-30-time-dependent", "wall_ms": wall_ms,
            "repeats": repeats, "nodes": graph.nodes.len(), "departure_slots": m.departures_s.len(),
            "cost_wh": path.cost, "gap": path.gap, "target_ms": 100})
        );
    }
    if wanted("planning-matrix-10k", filter) || wanted("planning-route-10k", filter) {
        let template = MissionPlan::parse(SHALLOW_TEMPLATE, PlanFormat::Toml, "bench template")?;
        let resolved = template.validate(&vehicle, "bench template")?;
        let sea = scenarios::ligurian_sea_for(&template);
        let field = sea.gridded_currents(3)?;
        let need = DepthNeed {
            min_depth_m: 60.0,
            leg_sample_m: 500.0,
        };
        let graph = Graph::build(
            GRID_10K.nodes(),
            Neighbourhood::Eight,
            &sea,
            need,
            &NoGoZones::default(),
        );
        let cost = SimulatedCost::new(
            &vehicle,
            Environment::new(&field, &sea),
            &resolved,
            SHALLOW_VALIDATION_M,
        );
        let departs: Vec<f64> = (0..24)
            .map(|k| resolved.start_time_s + k as f64 * 3600.0)
            .collect();
        // One run: it is long, and its legs are its own repeats.
        let (m, matrix_ms) = time_ms(|| CostMatrix::fly(&graph, &cost, &departs, &|_| {}));
        let steps_note = "each leg is a one-segment mission flown with the full simulator";
        if wanted("planning-matrix-10k", filter) {
            println!(
                "{}",
                json!({"scenario": "planning-matrix-10k", "wall_ms": matrix_ms, "repeats": 1,
                "nodes": graph.nodes.len(), "nodes_left_out": graph.excluded.len(),
                "edges": m.len(), "failed": m.failures.len(), "departure_slots": departs.len(),
                "us_per_leg_per_core": matrix_ms * 1e3 * rayon::current_num_threads() as f64 / m.len().max(1) as f64,
                "target_ms": 60_000, "note": steps_note})
            );
        }
        if wanted("planning-route-10k", filter) {
            let adj = m.adjacency();
            let (from, to) = (0, graph.nodes.len() - 1);
            let mut times = Vec::new();
            let mut arrival = 0.0;
            let mut legs = 0;
            for k in 0..repeats {
                let depart = departs[0] + k as f64 * 600.0;
                let (r, ms) = time_ms(|| fastest_route(&adj, &m, from, to, depart, |_| 0.0));
                let r = r.ok_or_else(|| anyhow!("no route across the 10k grid"))?;
                arrival = r.arrival_s - depart;
                legs = r.legs.len();
                times.push(ms);
            }
            let wall_ms = glidepath::stats::median(&mut times);
            println!(
                "{}",
                json!({"scenario": "planning-route-10k-time-dependent", "wall_ms": wall_ms,
                "repeats": repeats, "nodes": graph.nodes.len(), "edges": m.edges.len(),
                "route_legs": legs, "route_days": arrival / 86_400.0, "target_ms": 1000})
            );
        }
    }
    Ok(())
}
