//! `glidepath plan` as a user runs it: the demo beside the reference's Table 3, matrices as
//! JSON and files, tours and routes written as plans that `simulate` flies and a `.msn` the
//! reader takes back, fleets sharing the nodes, and clear errors for bad input.

mod common;

use common::glidepath;
use serde_json::Value;

/// A 3 × 3 grid in deep water across the Northern Current, about 10 km apart.
const GRID: &str = "43.40,7.27,43.58,7.58,3,3";
const ENV: [&str; 4] = [
    "--currents",
    "ligurian-analytic",
    "--bathymetry",
    "ligurian",
];

fn json_of(args: &[&str]) -> Value {
    let (ok, out, err) = glidepath(args);
    assert!(ok, "glidepath {}: {err}", args.join(" "));
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

fn ids(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

#[test]
fn the_demo_compares_two_start_nodes_beside_table_3() {
    let v = json_of(&["plan", "demo", "--json"]);
    let tours = v["tours"].as_array().unwrap();
    assert_eq!(tours.len(), 2);
    for (t, start) in tours.iter().zip([0, 29]) {
        assert_eq!(t["start"], start);
        let mut order = ids(&t["order"]);
        assert_eq!(order[0], start);
        order.sort_unstable();
        assert_eq!(order, (0..30).collect::<Vec<_>>());
        let left = t["energy_left_percent"].as_f64().unwrap();
        assert!(left > 50.0 && left < 100.0, "{t}");
        assert!(t["duration_days"].as_f64().unwrap() > 1.0);
        assert!(t["lower_bound"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(v["reference_table_3"][0]["distance_km"], 86.93);
    let winner = v["winner"].as_u64().unwrap();
    let best = tours
        .iter()
        .max_by(|a, b| {
            a["energy_left_percent"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["energy_left_percent"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(best["start"].as_u64().unwrap(), winner);
    assert!(
        v["why"].as_str().unwrap().contains("current"),
        "{}",
        v["why"]
    );
    let (ok, out, err) = glidepath(&["plan", "demo"]);
    assert!(ok, "{err}");
    assert!(out.contains("5.67") && out.contains("84.61"), "{out}");
}

#[test]
fn a_matrix_lists_nodes_from_the_north_west_and_every_leg_per_departure() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("m");
    let mut args = vec![
        "plan",
        "matrix",
        "--grid",
        GRID,
        "--neighbours",
        "4",
        "--departures",
        "2",
        "--every",
        "6",
        "--json",
        "--out-dir",
    ];
    args.push(out_dir.to_str().unwrap());
    args.extend(ENV);
    let v = json_of(&args);
    let nodes = v["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 9);
    assert_eq!(nodes[0]["id"], 0);
    assert!(nodes[0]["lat_deg"].as_f64().unwrap() > nodes[8]["lat_deg"].as_f64().unwrap());
    assert!(nodes[0]["lon_deg"].as_f64().unwrap() < nodes[2]["lon_deg"].as_f64().unwrap());
    let edges = v["edges"].as_array().unwrap();
    // 12 neighbour pairs, both ways, two departures.
    assert_eq!(edges.len(), 12 * 2 * 2);
    let e = &edges[0];
    for key in [
        "from",
        "to",
        "profile",
        "departure",
        "time_s",
        "energy_wh",
        "distance_water_m",
        "distance_ground_m",
    ] {
        assert!(e.get(key).is_some(), "{key} missing: {e}");
    }
    assert!(e["departure"].as_str().unwrap().ends_with('Z'));
    // One square CSV per criterion, profile and slot.
    let csvs: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    assert_eq!(csvs.len(), 4 * 2, "{csvs:?}");
    let time = std::fs::read_to_string(out_dir.join("time_s-deep-slot0.csv")).unwrap();
    let rows: Vec<Vec<&str>> = time.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10);
    assert!(rows.iter().all(|r| r.len() == 10));
    assert_eq!(rows[0][1], "n0");
    assert!(
        rows[1][1].is_empty() && !rows[1][2].is_empty() && rows[1][3].is_empty(),
        "{:?}",
        rows[1]
    );
    let geo: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("matrix.geojson")).unwrap())
            .unwrap();
    let features = geo["features"].as_array().unwrap();
    assert_eq!(features.len(), 9 + 48);
}

#[test]
fn a_tour_is_written_as_a_plan_that_simulates_and_as_a_msn() {
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("tour.toml");
    let msn = dir.path().join("tour.msn");
    let mut args = vec![
        "plan", "tour", "--grid", GRID, "--start", "4", "--method", "exact", "--json",
    ];
    args.extend([
        "--out",
        toml.to_str().unwrap(),
        "--out",
        msn.to_str().unwrap(),
    ]);
    args.extend(ENV);
    let v = json_of(&args);
    let mut order = ids(&v["order"]);
    assert_eq!(order[0], 4);
    order.sort_unstable();
    assert_eq!(order, (0..9).collect::<Vec<_>>());
    assert!(v["gap"].as_f64().unwrap().abs() < 1e-9, "exact: {v}");
    for key in [
        "duration_days",
        "distance_km",
        "energy_left_percent",
        "lower_bound",
    ] {
        assert!(v[key].as_f64().is_some(), "{key}: {v}");
    }
    let mut sim = vec!["simulate", toml.to_str().unwrap(), "--json"];
    sim.extend(ENV);
    let flown = json_of(&sim);
    assert_eq!(
        flown["metrics"]["stop_reason"]["reason"], "plan_complete",
        "{flown}"
    );
    let days = flown["metrics"]["duration_days"].as_f64().unwrap();
    assert!((days - v["duration_days"].as_f64().unwrap()).abs() < 1e-6);
    let text = std::fs::read_to_string(&msn).unwrap();
    assert!(text.contains("[path]") && text.contains("saw("), "{text}");
    let mut sim = vec![
        "simulate",
        msn.to_str().unwrap(),
        "--start",
        "43.49,7.425",
        "--json",
    ];
    sim.extend(ENV);
    let from_msn = json_of(&sim);
    assert_eq!(from_msn["metrics"]["segments"], 8);
}

#[test]
fn tours_from_several_starts_are_compared_side_by_side() {
    let mut args = vec!["plan", "tour", "--grid", GRID, "--start", "0,8", "--json"];
    args.extend(ENV);
    let v = json_of(&args);
    let tours = v["tours"].as_array().unwrap();
    assert_eq!(tours.len(), 2);
    assert_eq!(ids(&tours[0]["order"])[0], 0);
    assert_eq!(ids(&tours[1]["order"])[0], 8);
    let mut args = vec!["plan", "tour", "--grid", GRID, "--start", "0,8"];
    args.extend(ENV);
    let (ok, out, err) = glidepath(&args);
    assert!(ok, "{err}");
    assert!(
        out.contains("node 0") && out.contains("node 8") && out.contains("energy left"),
        "{out}"
    );
}

#[test]
fn a_route_avoids_a_no_go_zone_and_is_compared_with_the_great_circle() {
    let dir = tempfile::tempdir().unwrap();
    let zone = dir.path().join("lane.geojson");
    // A shipping lane across the middle of the way, open at its north end.
    std::fs::write(
        &zone,
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"name":"lane"},
        "geometry":{"type":"Polygon","coordinates":[[[7.40,43.25],[7.46,43.25],[7.46,43.46],[7.40,43.46],[7.40,43.25]]]}}]}"#,
    )
    .unwrap();
    let mut args = vec![
        "plan",
        "route",
        "--from",
        "43.42,7.30",
        "--to",
        "43.42,7.58",
        "--spacing-km",
        "6",
        "--neighbours",
        "8",
        "--json",
        "--no-go",
    ];
    args.push(zone.to_str().unwrap());
    args.extend(ENV);
    let v = json_of(&args);
    for key in ["route", "great_circle", "chosen", "order", "profiles"] {
        assert!(v.get(key).is_some(), "{key}: {v}");
    }
    assert!(v["route"]["duration_days"].as_f64().unwrap() > 0.0);
    assert_eq!(v["route"]["stop_reason"]["reason"], "plan_complete");
    assert!(v["great_circle"]["distance_km"].as_f64().unwrap() > 0.0);
    // The lane blocks the straight way: the route goes round it, longer than the straight line.
    let straight_km = 22.6;
    assert!(
        v["route"]["distance_km"].as_f64().unwrap() > straight_km,
        "{v}"
    );
}

#[test]
fn a_fleet_shares_every_node_once() {
    let mut args = vec![
        "plan",
        "fleet",
        "--grid",
        GRID,
        "--gliders",
        "2",
        "--launch",
        "43.40,7.27;43.58,7.58",
        "--json",
    ];
    args.extend(ENV);
    let v = json_of(&args);
    let gliders = v["gliders"].as_array().unwrap();
    assert_eq!(gliders.len(), 2);
    let mut seen: Vec<u64> = gliders
        .iter()
        .flat_map(|g| ids(&g["order"]).into_iter().skip(1))
        .collect();
    seen.sort_unstable();
    assert_eq!(seen, (0..9).collect::<Vec<_>>(), "{v}");
    for g in gliders {
        assert_eq!(g["flown"]["stop_reason"]["reason"], "plan_complete", "{g}");
    }
}

#[test]
fn bad_planning_input_gets_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let nodes = dir.path().join("nodes.csv");
    std::fs::write(&nodes, "name,lat_deg,lon_deg\na,43.4,7.3\nb,NaN,7.4\n").unwrap();
    let bad_zone = dir.path().join("zone.geojson");
    std::fs::write(
        &bad_zone,
        r#"{"type":"LineString","coordinates":[[7,43],[8,43]]}"#,
    )
    .unwrap();
    let nodes = nodes.to_str().unwrap().to_string();
    let bad_zone = bad_zone.to_str().unwrap().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["plan", "matrix", "--grid", "43,7,44"],
            "LAT_MIN,LON_MIN",
        ),
        (
            vec!["plan", "matrix", "--grid", "44,7,43,8,3,3"],
            "north of",
        ),
        (vec!["plan", "matrix", "--nodes", &nodes], "row 3"),
        (vec!["plan", "matrix"], "give the nodes"),
        (
            vec!["plan", "matrix", "--grid", GRID, "--neighbours", "6"],
            "4, 8 or all",
        ),
        (
            vec!["plan", "tour", "--grid", GRID, "--start", "99"],
            "no node 99",
        ),
        (
            vec!["plan", "tour", "--grid", GRID, "--method", "magic"],
            "lawnmower, exact or heuristic",
        ),
        (
            vec!["plan", "matrix", "--grid", GRID, "--no-go", &bad_zone],
            "LineString",
        ),
        (
            vec![
                "plan",
                "route",
                "--from",
                "43.75,7.27",
                "--to",
                "43.42,7.58",
            ],
            "on land",
        ),
        (
            vec!["plan", "route", "--from", "95,7", "--to", "43.42,7.58"],
            "not a position",
        ),
        (
            vec![
                "plan",
                "fleet",
                "--grid",
                GRID,
                "--gliders",
                "3",
                "--launch",
                "43.4,7.3;43.5,7.4",
            ],
            "one per glider",
        ),
        (
            vec![
                "plan",
                "matrix",
                "--grid",
                "43.0,7.5,43.4,8.3,300,300",
                "--neighbours",
                "8",
                "--departures",
                "2000",
                "--currents",
                "ligurian-analytic",
            ],
            "more than 50000000",
        ),
    ];
    for (args, says) in cases {
        let (ok, _, err) = glidepath(&args);
        assert!(!ok, "glidepath {} succeeded", args.join(" "));
        assert!(err.contains(says), "glidepath {}: {err}", args.join(" "));
        assert!(!err.contains("panicked"), "{err}");
    }
}
