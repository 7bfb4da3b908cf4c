//! The README's commands, run as a new user runs them: every example works as printed, the
//! files one command writes are usable by the next, and the output reads as plain text.

mod common;

use common::glidepath;
use std::io::{BufRead, BufReader, Read};

/// The README's `glidepath …` example lines that start with `prefix`, without their comments.
fn readme_examples(prefix: &str) -> Vec<Vec<String>> {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    readme
        .lines()
        .filter(|l| l.starts_with(prefix))
        .map(|l| {
            l.split('#').next().unwrap()["glidepath".len()..]
                .split_whitespace()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

#[test]
fn every_flight_example_in_the_readme_runs() {
    let examples = readme_examples("glidepath flight");
    assert!(examples.len() >= 2, "{examples:?}");
    for args in examples {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, out, err) = glidepath(&args);
        assert!(ok, "glidepath {}: {err}", args.join(" "));
        assert!(out.contains("descent"), "{out}");
    }
}

#[test]
fn a_vertical_speed_beyond_the_engine_is_answered_with_the_reachable_one() {
    let (ok, _, err) = glidepath(&["flight", "--pitch", "20", "--vz", "0.2"]);
    assert!(!ok);
    // The full engine's speed at 20°, which the same command then accepts.
    let reachable = err
        .split("gives ")
        .nth(1)
        .and_then(|s| s.split(" m/s").next())
        .unwrap_or_else(|| panic!("no reachable speed in: {err}"));
    let v: f64 = reachable.parse().unwrap();
    assert!(v > 0.1 && v < 0.2, "{err}");
    let (ok, out, err) = glidepath(&["flight", "--pitch", "20", "--vz", reachable]);
    assert!(ok, "{err}");
    // Within the engine, and close to its limit: the speed given is the one the full engine reaches.
    let descent = out.lines().find(|l| l.contains("descent")).unwrap();
    let cc: f64 = descent.split_whitespace().last().unwrap().parse().unwrap();
    assert!((-500.0..=-480.0).contains(&cc), "{out}");
}

#[test]
fn the_exported_scenario_covers_the_example_plans_from_their_first_step() {
    let dir = tempfile::tempdir().unwrap();
    let nc = dir.path().join("ligurian.nc");
    let (ok, _, err) = glidepath(&[
        "data",
        "export-scenario",
        nc.to_str().unwrap(),
        "--days",
        "15",
    ]);
    assert!(ok, "{err}");
    // The README's example plan starts at 06:00 on the first day.
    let (ok, out, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--currents",
        nc.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("plan complete"), "{out}");
    assert!(!out.contains("held at"), "data held at its edges: {out}");
    let (ok, out, err) = glidepath(&["data", "inspect", nc.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("2024-02-29T12:00:00Z to 2024-03-15T12:00:00Z"),
        "{out}"
    );
    // Values, not the program's internal forms.
    assert!(!out.contains("Some(") && !out.contains("None"), "{out}");
    assert!(out.contains("_FillValue NaN"), "{out}");
}

#[test]
fn written_files_are_named_as_the_shell_would_name_them() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = format!("{}/run/", dir.path().display());
    let (ok, out, err) = glidepath(&["simulate", "examples/nice-calvi.toml", "--out", &out_dir]);
    assert!(ok, "{err}");
    assert!(out.contains(&format!("wrote {out_dir}steps.csv")), "{out}");
    assert!(!out.contains("//"), "{out}");
}

#[test]
fn service_logs_redirected_to_a_file_carry_no_terminal_colours() {
    let dir = tempfile::tempdir().unwrap();
    let db = format!("sqlite:{}/logs.db?mode=rwc", dir.path().display());
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(["serve", "--listen", "127.0.0.1:0", "--database-url", &db])
        .env("RUST_LOG", "info")
        .env_remove("GLIDEPATH_LOG_FORMAT")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    assert!(line.starts_with("listening on"), "{line}");
    let _ = child.kill();
    let _ = child.wait();
    let mut log = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut log)
        .unwrap();
    assert!(log.contains("glidepath serving"), "{log}");
    assert!(!log.contains('\u{1b}'), "escape codes in the log: {log:?}");
}

#[test]
fn compare_says_what_water_its_variants_flew_through() {
    let dir = tempfile::tempdir().unwrap();
    let nc = dir.path().join("short.nc");
    let (ok, _, err) = glidepath(&[
        "data",
        "export-scenario",
        nc.to_str().unwrap(),
        "--days",
        "2",
    ]);
    assert!(ok, "{err}");
    let nc = nc.to_str().unwrap();
    let (ok, out, err) = glidepath(&[
        "compare",
        "examples/nice-calvi.toml",
        "examples/payload-zones.toml",
        "--currents",
        nc,
    ]);
    assert!(ok, "{err}");
    let currents = out
        .lines()
        .find(|l| l.trim_start().starts_with("currents"))
        .unwrap_or_else(|| panic!("no currents line in\n{out}"));
    assert!(currents.contains("short.nc"), "{out}");
    assert!(
        out.contains("bathymetry") && out.contains("density"),
        "{out}"
    );
    // Both plans outlast the two days of data, and each says so.
    for label in ["nice-calvi", "payload-zones"] {
        assert!(
            out.lines()
                .any(|l| l.contains("note") && l.contains(label) && l.contains("currents end")),
            "no note for {label} in\n{out}"
        );
    }
    let (ok, out, err) = glidepath(&[
        "compare",
        "examples/nice-calvi.toml",
        "--currents",
        nc,
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.lines().next().unwrap()).unwrap();
    assert!(
        v["environment"]["currents"]
            .as_str()
            .unwrap()
            .contains("short.nc"),
        "{v}"
    );
    assert!(
        v["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("currents end")),
        "{v}"
    );
}

#[test]
fn every_planning_example_in_the_readme_runs() {
    let examples = readme_examples("glidepath plan");
    assert!(examples.len() >= 6, "{examples:?}");
    let dir = tempfile::tempdir().unwrap();
    for mut args in examples {
        // Outputs go to a scratch directory, not into the checkout.
        for k in 1..args.len() {
            if args[k - 1] == "--out" || args[k - 1] == "--out-dir" || args[k - 1] == "--report" {
                args[k] = dir.path().join(&args[k]).display().to_string();
            }
        }
        // The README's shell quoting of `;`-separated lists.
        let args: Vec<String> = args
            .iter()
            .map(|a| a.trim_matches('"').to_string())
            .collect();
        let shown = args.join(" ");
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, out, err) = glidepath(&args);
        assert!(ok, "glidepath {shown}: {err}");
        assert!(!out.trim().is_empty(), "glidepath {shown} printed nothing");
    }
    for written in [
        "matrices/time_s-deep-slot0.csv",
        "tour.toml",
        "tour.msn",
        "route.toml",
        "fleet/glider-2.toml",
        "planning.html",
    ] {
        assert!(dir.path().join(written).is_file(), "{written} not written");
    }
}
