//! A CLI run records what it was made from (version, command, every file read with its
//! SHA-256) in its `result.json`, and a run paused there resumes from it to the same end as a
//! run straight through.

mod common;

use common::glidepath;
use serde_json::Value;
use sha2::{Digest, Sha256};

fn result(dir: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap()
}

fn sha256(path: &str) -> String {
    let bytes = std::fs::read(path).unwrap();
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn result_json_records_the_version_and_every_file_read_with_its_hash() {
    let dir = tempfile::tempdir().unwrap();
    let cast = dir.path().join("cast.csv");
    std::fs::write(&cast, "depth_m,density_kg_m3\n0,1025.0\n1000,1030.0\n").unwrap();
    let out = dir.path().join("run");
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--vehicle",
        "config/seaexplorer.toml",
        "--density",
        cast.to_str().unwrap(),
        "--currents",
        "uniform:0.05,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let p = &result(&out)["provenance"];
    assert_eq!(p["glidepath_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(p["command"][0], "simulate");
    assert!(
        p["command"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a == "uniform:0.05,0"),
        "{p}"
    );
    let inputs = p["inputs"].as_array().unwrap();
    let input = |role: &str| {
        inputs
            .iter()
            .find(|i| i["role"] == role)
            .unwrap_or_else(|| panic!("no {role} in {p}"))
    };
    assert_eq!(
        input("plan")["sha256"],
        sha256("examples/nice-calvi.toml").as_str()
    );
    assert_eq!(
        input("vehicle")["sha256"],
        sha256("config/seaexplorer.toml").as_str()
    );
    assert_eq!(
        input("density")["sha256"],
        sha256(cast.to_str().unwrap()).as_str()
    );
    assert_eq!(input("density")["size_bytes"], 43);
    // Built-in data has no file to record.
    assert!(inputs.iter().all(|i| i["role"] != "currents"), "{p}");
}

#[test]
fn a_run_paused_and_resumed_from_its_result_json_ends_as_one_run_straight_through() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "simulate",
            "examples/nice-calvi.toml",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (ok, stdout, err) = glidepath(&args);
        assert!(ok, "{err}");
        (result(&out), stdout)
    };
    let (straight, _) = run("straight", &[]);
    let (first, _) = run("first", &["--pause-after-dives", "7"]);
    assert_eq!(first["metrics"]["dives"], 7);
    assert!(
        first["metrics"]["stop_reason"]
            .to_string()
            .contains("aused"),
        "{}",
        first["metrics"]["stop_reason"]
    );
    let saved = dir.path().join("first/result.json");
    let (resumed, stdout) = run("resumed", &["--resume", saved.to_str().unwrap()]);
    assert!(
        !stdout.contains("plan note"),
        "the same plan: no note\n{stdout}"
    );
    assert_eq!(resumed["final_state"], straight["final_state"]);
    for key in ["dives", "energy_left_percent", "end_time_s", "stop_reason"] {
        assert_eq!(resumed["metrics"][key], straight["metrics"][key], "{key}");
    }
    let recorded = resumed["provenance"]["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["role"] == "resumed_from")
        .cloned()
        .unwrap();
    assert_eq!(recorded["sha256"], sha256(saved.to_str().unwrap()).as_str());

    // A finished run has nothing left to resume, and the answer says so.
    let done = dir.path().join("straight/result.json");
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--resume",
        done.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("nothing is left to fly"), "{err}");
    // Another plan file is allowed (a pilot changes the plan mid-mission) and noted.
    let other = dir.path().join("other.toml");
    let text = std::fs::read_to_string("examples/nice-calvi.toml").unwrap();
    std::fs::write(&other, text.replace("seed = 41", "seed = 42")).unwrap();
    let (ok, out, err) = glidepath(&[
        "simulate",
        other.to_str().unwrap(),
        "--resume",
        saved.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("resumed with another plan file"), "{out}");
    // Not a result.json.
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--resume",
        "examples/nice-calvi.json",
    ]);
    assert!(!ok);
    assert!(err.contains("final_state"), "{err}");
}

/// A written GeoJSON layer's features.
fn layer(dir: &std::path::Path, name: &str) -> Vec<geojson::Feature> {
    let text = std::fs::read_to_string(dir.join(format!("{name}.geojson")))
        .unwrap_or_else(|e| panic!("{name}.geojson: {e}"));
    match text.parse::<geojson::GeoJson>().unwrap() {
        geojson::GeoJson::FeatureCollection(fc) => fc.features,
        other => panic!("{name}.geojson is not a feature collection: {other}"),
    }
}

#[test]
fn geojson_layers_hold_one_geometry_type_each_and_vertices_carry_time_battery_and_depth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let kinds = |features: &[geojson::Feature]| {
        let mut k: Vec<&str> = features
            .iter()
            .map(|f| f.geometry.as_ref().unwrap().value.type_name())
            .collect();
        k.sort();
        k.dedup();
        k
    };
    let track = layer(&out, "track");
    assert_eq!(kinds(&track), ["LineString", "MultiLineString"]);
    let real = track
        .iter()
        .find(|f| f.property("track").and_then(|v| v.as_str()) == Some("current-corrected"))
        .unwrap();
    let geojson::Value::LineString(coords) = &real.geometry.as_ref().unwrap().value else {
        panic!("the real track is not a line")
    };
    let per_vertex = &real.property("coordinateProperties").unwrap();
    for key in ["times", "battery_percent", "depth_m"] {
        assert_eq!(
            per_vertex[key].as_array().unwrap().len(),
            coords.len(),
            "{key}"
        );
    }
    // Elevation is −depth, and the glider dives to about 1000 m.
    let deepest = coords.iter().map(|c| c[2]).fold(0.0, f64::min);
    assert!(deepest < -900.0, "{deepest}");
    let battery: Vec<f64> = per_vertex["battery_percent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(battery[0], 100.0);
    assert!(battery.windows(2).all(|w| w[1] <= w[0]), "battery rises");
    let result = result(&out);
    let end = result["metrics"]["energy_left_percent"].as_f64().unwrap();
    assert!(
        (battery.last().unwrap() - end).abs() < 0.01,
        "{} vs {end}",
        battery.last().unwrap()
    );
    let points = layer(&out, "track-points");
    assert_eq!(kinds(&points), ["Point"]);
    assert_eq!(points.len() + 1, coords.len());
    assert!(
        points[10].property("time").is_some() && points[10].property("battery_percent").is_some()
    );
    assert_eq!(kinds(&layer(&out, "surfacings")), ["Point"]);
    let waypoints = layer(&out, "waypoints");
    assert_eq!(kinds(&waypoints), ["Point"]);
    // The launch waypoint is where the glider starts; the last one it reaches.
    let last = waypoints.last().unwrap();
    assert!(
        last.property("reached").is_some_and(|r| r.is_string()),
        "{last:?}"
    );
    let areas = layer(&out, "validation-areas");
    assert_eq!(kinds(&areas), ["Polygon"]);
    assert_eq!(areas.len(), waypoints.len());
    // Each ring is the validation circle: every vertex at its distance from the waypoint.
    for (area, wp) in areas.iter().zip(&waypoints) {
        let geojson::Value::Polygon(rings) = &area.geometry.as_ref().unwrap().value else {
            unreachable!()
        };
        let geojson::Value::Point(c) = &wp.geometry.as_ref().unwrap().value else {
            unreachable!()
        };
        let r = wp
            .property("validation_distance_m")
            .unwrap()
            .as_f64()
            .unwrap();
        let centre = glidepath::geo::GeoPoint::new(c[1], c[0]);
        for v in &rings[0] {
            let d = glidepath::geo::distance_m(centre, glidepath::geo::GeoPoint::new(v[1], v[0]));
            assert!((d - r).abs() < 1.0, "{d} vs {r}");
        }
    }
}
