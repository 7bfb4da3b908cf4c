//! The `glidepath` binary, run as a user would.

mod common;

use common::glidepath;

#[test]
fn demo_prints_a_mission_summary() {
    let (ok, out, err) = glidepath(&["demo"]);
    assert!(ok, "{err}");
    for needle in [
        "SYNTHETIC",
        "stop reason",
        "plan complete",
        "dives / yos",
        "energy left",
        "compute time",
        "battery below 15 %",
    ] {
        assert!(out.contains(needle), "missing '{needle}' in\n{out}");
    }
}

#[test]
fn simulate_writes_csv_json_and_geojson() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let (ok, out, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.json",
        "--step",
        "20",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("fixed 20 s"), "{out}");
    let csv = std::fs::read_to_string(out_dir.join("steps.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    for col in [
        "time",
        "phase",
        "lat_deg",
        "dr_lat_deg",
        "x_east_m",
        "depth_m",
        "desired_heading_deg",
        "heading_deg",
        "navigation_energy_j",
        "payload_energy_j",
        "total_energy_j",
        "energy_left_percent",
    ] {
        assert!(header.split(',').any(|c| c == col), "no column {col}");
    }
    assert!(lines.count() > 1000);
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("result.json")).unwrap())
            .unwrap();
    assert_eq!(result["metrics"]["stop_reason"]["reason"], "plan_complete");
    assert!(result["metrics"]["dives"].as_u64().unwrap() > 10);
    assert!(
        result["surfacings"].as_array().unwrap().len() as u64
            == result["metrics"]["dives"].as_u64().unwrap()
    );
    let geo: geojson::GeoJson = std::fs::read_to_string(out_dir.join("track.geojson"))
        .unwrap()
        .parse()
        .unwrap();
    let geojson::GeoJson::FeatureCollection(fc) = geo else {
        panic!("not a feature collection")
    };
    assert!(
        fc.features
            .iter()
            .any(|f| f.property("track").and_then(|v| v.as_str()) == Some("current-corrected"))
    );
    let surfacings: geojson::GeoJson = std::fs::read_to_string(out_dir.join("surfacings.geojson"))
        .unwrap()
        .parse()
        .unwrap();
    let geojson::GeoJson::FeatureCollection(surfacings) = surfacings else {
        panic!("not a feature collection")
    };
    assert!(
        surfacings
            .features
            .iter()
            .filter(|f| f.property("kind").and_then(|v| v.as_str()) == Some("surfacing"))
            .count()
            > 10
    );
}

#[test]
fn flight_prints_the_steady_solution() {
    let (ok, out, err) = glidepath(&["flight", "--pitch", "20", "--vz", "0.18", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let down = &v[0];
    assert_eq!(down["direction"], "descent");
    assert!(down["horizontal_speed_mps"].as_f64().unwrap() > 0.2);
    assert!(down["ballast_cc"].as_f64().unwrap() < 0.0);
    let (ok, out, _) = glidepath(&["flight", "--pitch", "20", "--ballast", "-300"]);
    assert!(ok && out.contains("descent"), "{out}");
    let (ok, _, err) = glidepath(&["flight", "--pitch", "20", "--vz", "5"]);
    assert!(!ok && err.contains("ballast"), "{err}");
}

#[test]
fn bench_prints_one_json_object_per_scenario() {
    let (ok, out, err) = glidepath(&[
        "bench",
        "--repeats",
        "1",
        "--filter",
        "sea041-adaptive-linear",
    ]);
    assert!(ok, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(!lines.is_empty());
    for v in &lines {
        for key in [
            "scenario",
            "wall_ms",
            "repeats",
            "simulated_days",
            "dives",
            "steps",
        ] {
            assert!(v.get(key).is_some(), "missing {key} in {v}");
        }
        assert!(v["scenario"].as_str().unwrap().contains("sea041"));
        assert!(v["dives"].as_u64().unwrap() > 50);
    }
}

#[test]
fn compare_prints_the_table_2_variants() {
    let (ok, out, err) = glidepath(&["compare", "--currents", "ligurian-analytic"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("sr = 2") && out.contains("+4 sensors") && out.contains("energy left"),
        "{out}"
    );
}

#[test]
fn bad_input_gives_a_clear_error_and_a_failure_code() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("bad.toml");
    let text = include_str!("../examples/nice-calvi.toml")
        .replace("battery_pack = \"li-ion-standard\"", "battery_pack = 7");
    std::fs::write(&plan, text).unwrap();
    let (ok, _, err) = glidepath(&["simulate", plan.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("bad.toml") && err.contains("battery_pack"),
        "{err}"
    );
    let (ok, _, err) = glidepath(&["simulate", "does-not-exist.toml"]);
    assert!(!ok && err.contains("does-not-exist.toml"), "{err}");
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--currents",
        "uniform:abc",
    ]);
    assert!(!ok && err.contains("uniform"), "{err}");
    let (ok, _, err) = glidepath(&["simulate", "examples/nice-calvi.toml", "--step=-3"]);
    assert!(!ok && err.contains("step"), "{err}");
    assert!(!err.contains("panicked"));
}

/// The end time and dive count of `demo --json` with these extra arguments.
fn demo_end(extra: &[&str]) -> (f64, u64) {
    let mut args = vec!["demo", "--json"];
    args.extend_from_slice(extra);
    let (ok, out, err) = glidepath(&args);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    (
        v["metrics"]["end_time_s"].as_f64().unwrap(),
        v["metrics"]["dives"].as_u64().unwrap(),
    )
}

#[test]
fn a_density_profile_changes_how_the_glider_flies() {
    let dir = tempfile::tempdir().unwrap();
    let cast = dir.path().join("cast.csv");
    // Light surface water over a strong pycnocline: the glider, trimmed for 1025 kg/m³, sinks
    // fast near the surface and slowly below.
    std::fs::write(
        &cast,
        "depth_m,density_kg_m3\n0,1022.0\n50,1026.5\n200,1028.4\n1000,1031.0\n",
    )
    .unwrap();
    let cast = cast.to_str().unwrap();
    let (standard_end, standard_dives) = demo_end(&[]);
    let (cast_end, cast_dives) = demo_end(&["--density", cast]);
    assert_eq!(
        demo_end(&["--density", "standard"]),
        (standard_end, standard_dives)
    );
    assert!(
        (cast_end - standard_end).abs() > 600.0 || cast_dives != standard_dives,
        "the profile changed nothing: {cast_end} s, {cast_dives} dives"
    );
    let (ok, out, err) = glidepath(&["demo", "--density", cast]);
    assert!(ok, "{err}");
    assert!(
        out.contains(&format!("density      density profile from {cast} (1022.0 kg/m³ at 0 m to 1031.0 kg/m³ at 1000 m)")),
        "{out}"
    );
    // A profile in σ units, a missing file, and a payload glob that matches nothing are named.
    let sigma = dir.path().join("sigma.csv");
    std::fs::write(&sigma, "0,22.0\n100,27.1\n").unwrap();
    let (ok, _, err) = glidepath(&["demo", "--density", sigma.to_str().unwrap()]);
    assert!(
        !ok && err.contains("sigma.csv: line 1: density 22 kg/m³ is not sea water's"),
        "{err}"
    );
    let (ok, _, err) = glidepath(&["demo", "--density", "no-such-cast.csv"]);
    assert!(!ok && err.contains("no-such-cast.csv"), "{err}");
    let (ok, _, err) = glidepath(&["demo", "--density", "/nonexistent/*.pld1.raw.*"]);
    assert!(!ok && err.contains("--density"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn a_waypoint_on_land_is_refused_before_flying() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("land.toml");
    // 43.75 °N 7.25 °E is inland of Nice in the synthetic scenario.
    let text = include_str!("../examples/nice-calvi.toml").replacen(
        "lat_deg = 43.60\nlon_deg = 7.35",
        "lat_deg = 43.75\nlon_deg = 7.25",
        1,
    );
    std::fs::write(&plan, text).unwrap();
    let (ok, _, err) = glidepath(&["simulate", plan.to_str().unwrap()]);
    assert!(
        !ok && err.contains("on land") && err.contains("Nice"),
        "{err}"
    );
}
