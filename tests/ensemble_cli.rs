//! `glidepath demo --ensemble N`: the summary table, and `ensemble.json` with the quantiles,
//! probabilities, fan chart and envelope; the same seed gives the same file; bad settings are
//! refused naming the flag.

mod common;

use common::glidepath;

#[test]
fn an_ensemble_run_prints_its_table_and_writes_ensemble_json() {
    let dir = tempfile::tempdir().unwrap();
    let fly = |out: &std::path::Path| {
        glidepath(&[
            "demo",
            "--ensemble",
            "60",
            "--current-sigma",
            "0.05",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let out = dir.path().join("run");
    let (ok, stdout, err) = fly(&out);
    assert!(ok, "{err}");
    for says in [
        "ensemble     60 members",
        "arrive Calvi",
        "battery left",
        "below 15 %",
    ] {
        assert!(stdout.contains(says), "{says}: {stdout}");
    }
    let text = std::fs::read_to_string(out.join("ensemble.json")).unwrap();
    let e: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(e["members"], 60);
    assert_eq!(e["spreads"]["current_sigma_source"], "configured");
    let calvi = &e["waypoints"][0];
    assert_eq!(calvi["name"], "Calvi");
    let q = &calvi["arrival_s"];
    let (p10, p50, p90) = (
        q["p10"].as_f64().unwrap(),
        q["p50"].as_f64().unwrap(),
        q["p90"].as_f64().unwrap(),
    );
    assert!(p10 < p50 && p50 < p90, "{q}");
    let end = &e["end"];
    let histogram: f64 = end["energy_left_histogram"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b[2].as_f64().unwrap())
        .sum();
    assert_eq!(histogram, 60.0);
    let p = end["probability_complete"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    assert!(!e["fan"].as_array().unwrap().is_empty());
    assert!(e["envelope"]["extra_payload_w"].as_f64().unwrap() > 0.0);
    // The same seed, the same ensemble.
    let again = dir.path().join("again");
    let (ok, _, err) = fly(&again);
    assert!(ok, "{err}");
    assert_eq!(
        std::fs::read_to_string(again.join("ensemble.json")).unwrap(),
        text
    );
}

#[test]
fn ensemble_settings_that_make_no_ensemble_are_refused() {
    for (args, says) in [
        (vec!["demo", "--ensemble", "0"], "members"),
        (
            vec!["demo", "--ensemble", "10", "--current-sigma=-1"],
            "current_sigma_mps",
        ),
        (
            vec!["demo", "--ensemble", "10", "--current-length-km", "0"],
            "current_length_km",
        ),
    ] {
        let (ok, _, err) = glidepath(&args);
        assert!(!ok, "{args:?}");
        assert!(err.contains("--ensemble") && err.contains(says), "{err}");
    }
}

#[test]
fn recovery_points_that_are_not_there_are_refused_naming_them() {
    for (point, says) in [
        ("Bastia", "give `launch`, a waypoint of the plan"),
        ("reef=95,7", "is not a latitude and longitude"),
        ("reef=43,7,1", "takes two numbers"),
    ] {
        let (ok, _, err) = glidepath(&["demo", "--ensemble", "10", "--recovery", point]);
        assert!(!ok, "{point}");
        assert!(
            err.contains(&format!("--recovery {point}")) && err.contains(says),
            "{err}"
        );
    }
}
