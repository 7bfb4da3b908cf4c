//! A cost matrix as files: one square CSV matrix per criterion, profile and slot (labelled by
//! node), one JSON document of nodes and legs, and GeoJSON (nodes as points, legs as lines with
//! their costs) for a GIS. Pure formatting: callers write.

use super::cost::Criterion;
use super::graph::Graph;
use super::matrix::CostMatrix;
use serde_json::{Value, json};

/// RFC 3339 (UTC, seconds) of a Unix time.
pub fn rfc3339(time_s: f64) -> String {
    chrono::DateTime::from_timestamp(time_s.floor() as i64, 0)
        .map(|t| t.to_rfc3339_opts(chrono::SecondsFormat::Secs, true))
        .unwrap_or_else(|| format!("{time_s}"))
}

/// The square matrix of one criterion, profile and slot: a header row and column of node
/// names, the cost of the leg from the row's node to the column's, empty where there is none.
pub fn matrix_csv(m: &CostMatrix, criterion: Criterion, profile: usize, slot: usize) -> String {
    let n = m.nodes.len();
    let mut cells = vec![String::new(); n * n];
    for (e, &(a, b)) in m.edges.iter().enumerate() {
        if let Some(c) = m.get(e, profile, slot) {
            cells[a * n + b] = format!("{:.3}", criterion.of(&c));
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![criterion.column().to_string()];
    header.extend(m.nodes.iter().map(|x| x.name.clone()));
    let _ = w.write_record(&header);
    for (a, node) in m.nodes.iter().enumerate() {
        let mut row = vec![node.name.clone()];
        row.extend(cells[a * n..(a + 1) * n].iter().cloned());
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// Every square matrix, as (file name, CSV text): `time_s-<profile>-<slot>.csv` and so on.
pub fn matrix_csv_files(m: &CostMatrix) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for criterion in Criterion::ALL {
        for (p, profile) in m.profiles.iter().enumerate() {
            for s in 0..m.departures_s.len() {
                let safe: String = profile
                    .chars()
                    .map(|c| {
                        if c.is_ascii_alphanumeric() || c == '-' {
                            c
                        } else {
                            '_'
                        }
                    })
                    .collect();
                out.push((
                    format!("{}-{safe}-slot{s}.csv", criterion.column()),
                    matrix_csv(m, criterion, p, s),
                ));
            }
        }
    }
    out
}

/// The legs flown, one object per leg, profile and departure.
fn edges_json(m: &CostMatrix) -> Vec<Value> {
    let mut edges = Vec::with_capacity(m.len());
    for (e, &(a, b)) in m.edges.iter().enumerate() {
        for (p, profile) in m.profiles.iter().enumerate() {
            for (s, &t) in m.departures_s.iter().enumerate() {
                if let Some(c) = m.get(e, p, s) {
                    edges.push(json!({
                        "from": m.nodes[a].id,
                        "to": m.nodes[b].id,
                        "profile": profile,
                        "departure": rfc3339(t),
                        "time_s": c.time_s,
                        "energy_wh": c.energy_wh,
                        "distance_water_m": c.distance_water_m,
                        "distance_ground_m": c.distance_ground_m,
                    }));
                }
            }
        }
    }
    edges
}

/// The matrix as one JSON object: `nodes[]` (`id`, `name`, `lat_deg`, `lon_deg`), `edges[]`
/// (`from`, `to`, `profile`, `departure`, the four costs), and what was left out.
pub fn matrix_json(graph: &Graph, m: &CostMatrix) -> Value {
    json!({
        "nodes": m.nodes,
        "profiles": m.profiles,
        "departures": m.departures_s.iter().map(|&t| rfc3339(t)).collect::<Vec<_>>(),
        "edges": edges_json(m),
        "excluded_nodes": graph.excluded,
        "excluded_legs": graph.excluded_legs.iter().map(|(a, b, why)| json!({
            "from": a, "to": b, "why": why,
        })).collect::<Vec<_>>(),
        "failed_legs": m.failures,
        "neighbourhood": graph.neighbourhood,
    })
}

/// The matrix as a GeoJSON FeatureCollection: each node a Point, each leg (per profile and
/// departure) a LineString with its costs as properties; left-out nodes are Points with the
/// reason.
pub fn matrix_geojson(graph: &Graph, m: &CostMatrix) -> Value {
    let mut features = Vec::new();
    for node in &m.nodes {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [node.lon_deg, node.lat_deg]},
            "properties": {"kind": "node", "id": node.id, "name": node.name},
        }));
    }
    for x in &graph.excluded {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [x.node.lon_deg, x.node.lat_deg]},
            "properties": {"kind": "excluded-node", "id": x.node.id, "name": x.node.name,
                           "why": x.why.to_string()},
        }));
    }
    let edges = edges_json(m);
    let mut k = 0;
    for (e, &(a, b)) in m.edges.iter().enumerate() {
        let (na, nb) = (&m.nodes[a], &m.nodes[b]);
        for p in 0..m.profiles.len() {
            for s in 0..m.departures_s.len() {
                if m.get(e, p, s).is_none() {
                    continue;
                }
                let mut props = edges[k].clone();
                k += 1;
                props["kind"] = json!("leg");
                features.push(json!({
                    "type": "Feature",
                    "geometry": {"type": "LineString", "coordinates": [
                        [na.lon_deg, na.lat_deg], [nb.lon_deg, nb.lat_deg]]},
                    "properties": props,
                }));
            }
        }
    }
    json!({"type": "FeatureCollection", "features": features})
}
