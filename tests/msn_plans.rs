//! SeaExplorer mission files (`.msn`): the real `seaexplorer/sea035-config/sea.msn` of the
//! shared data (read where it is, never copied into the repository) gives the plan it says,
//! which validates and flies to completion, and `glidepath simulate FILE.msn` runs it.
//!
//! Without the shared data (`../shared/data` or `$GLIDEPATH_SHARED_DATA`) those tests print
//! `SKIPPED: ...` and pass, except under `CI=true`, where a skip fails. The CLI's option checks
//! use files written here and always run.

mod common;

use glidepath::dive::NoSteps;
use glidepath::env::Environment;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::geo::{GeoPoint, distance_and_bearing};
use glidepath::mission::seaexplorer::msn::{MsnOptions, MsnPlan, read_msn};
use glidepath::mission::{MissionState, StopReason, run_mission};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use std::path::PathBuf;
use std::process::{Command, Output};

/// The launch point of these tests: about 2.8 km south-west of sea.msn's waypoint.
const START: GeoPoint = GeoPoint::new(43.80, 5.85);

/// sea.msn's path and text, or `None` (with `SKIPPED` printed) when the shared data is absent.
fn sea_msn() -> Option<(PathBuf, String)> {
    let dir = common::shared_data_or_skip("the sea.msn checks")?;
    let path = dir.join("seaexplorer/sea035-config/sea.msn");
    match std::fs::read_to_string(&path) {
        Ok(text) => Some((path, text)),
        Err(e) => {
            common::skip_or_fail(&format!(
                "cannot read {}: {e}; the sea.msn checks not run",
                path.display()
            ));
            None
        }
    }
}

fn read_sea_msn(text: &str) -> MsnPlan {
    let options = MsnOptions::new(
        "2024-05-01T08:00:00Z".parse().unwrap(),
        START,
        "li-ion-standard",
    );
    read_msn(text, "sea.msn", &options).expect("sea.msn reads")
}

#[test]
fn sea_msn_gives_its_waypoint_and_profile() {
    let Some((_, text)) = sea_msn() else { return };
    let r = read_sea_msn(&text);
    let plan = &r.plan;
    assert_eq!(plan.name, "msn 9");
    // g1=wp(x552.277, y4349.2197): 43° 49.2197' N, 5° 52.277' E.
    assert_eq!(plan.waypoints.len(), 1);
    let g1 = &plan.waypoints[0];
    assert_eq!(g1.name.as_deref(), Some("g1"));
    assert!((g1.lat_deg - 43.82).abs() < 0.005, "{g1:?}");
    assert!((g1.lon_deg - 5.87).abs() < 0.005, "{g1:?}");
    assert!((g1.lat_deg - (43.0 + 49.2197 / 60.0)).abs() < 1e-9);
    assert!((g1.lon_deg - (5.0 + 52.277 / 60.0)).abs() < 1e-9);
    assert_eq!(g1.validation_distance_m, 500.0);
    // p1=saw(PU-10; PD+10; ZT10; ZB30; BU+200; BD-200), with the file's inflection settings.
    assert_eq!(plan.navigation_profiles.len(), 1);
    let p1 = &plan.navigation_profiles[0];
    assert_eq!(p1.name, "p1");
    assert_eq!(
        (p1.z_surface_m, p1.altimeter_safety_m, p1.yos_per_surfacing),
        (10.0, 30.0, 1)
    );
    assert_eq!(plan.segments.len(), 1);
    assert_eq!(plan.segments[0].navigation_profile, "p1");
    // It validates; the resolved profile is the saw's.
    let resolved = plan
        .validate(&SeaExplorer::default_config(), "sea.msn")
        .expect("the plan from sea.msn validates");
    let c = &resolved.cycle_plans[0];
    assert_eq!((c.descent.pitch_deg, c.ascent.pitch_deg), (10.0, 10.0));
    assert_eq!((c.z_top_m, c.z_bottom_m), (10.0, 30.0));
    assert!((c.descent.ballast_cc + 200.0).abs() < 1e-9, "{c:?}");
    assert!((c.ascent.ballast_cc - 200.0).abs() < 1e-9, "{c:?}");
    assert_eq!(resolved.start, START);
    assert_eq!(resolved.waypoint_names, ["g1", "start"]);
    // msn.cycle.total is reported, not applied; the zero setup and surfacing keys too.
    let has = |needle: &str| r.notes.iter().any(|n| n.contains(needle));
    assert!(has("msn.cycle.total=500"), "{:?}", r.notes);
    assert!(
        has("msn.srf.bal=+500 (line 20)") && has("msn.lin.base=55 (line 12)"),
        "{:?}",
        r.notes
    );
}

#[test]
fn sea_msn_flies_to_completion_in_still_water() {
    let Some((_, text)) = sea_msn() else { return };
    let plan = read_sea_msn(&text).plan;
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "sea.msn").unwrap();
    let water = UniformCurrent::new(0.0, 0.0);
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&water, &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics
    );
    assert_eq!(r.metrics.waypoints_hit, 1);
    assert_eq!(r.final_state.waypoints_hit[0].name, "g1");
    let g1 = plan.waypoints[0].position();
    let (launch_m, _) = distance_and_bearing(START, g1);
    assert!(
        (2000.0..4000.0).contains(&launch_m),
        "a start a few km away: {launch_m} m"
    );
    // Several shallow dives to get there, the last surfacing near the waypoint.
    assert!(r.metrics.dives >= 2, "{:?}", r.metrics);
    let last = r.surfacings.last().unwrap().position;
    assert!(distance_and_bearing(last, g1).0 < 1500.0, "{last:?}");
    assert!(r.metrics.distance_over_ground_km * 1e3 > launch_m - 600.0);
}

fn glidepath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(args)
        .output()
        .expect("the glidepath binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn the_cli_simulates_sea_msn_and_needs_a_start() {
    let Some((path, _)) = sea_msn() else { return };
    let path = path.to_str().unwrap();
    let out = glidepath(&[
        "simulate",
        path,
        "--currents",
        "none",
        "--bathymetry",
        "none",
        "--start",
        "43.80,5.85",
        "--start-time",
        "2024-05-01T08:00:00Z",
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains("plan complete"), "{stdout}");
    assert!(
        stdout.contains("msn.cycle.total"),
        "the notes are printed: {stdout}"
    );
    // Without --start: an error naming it.
    let out = glidepath(&[
        "simulate",
        path,
        "--currents",
        "none",
        "--bathymetry",
        "none",
    ]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("--start") && stderr.contains("no launch position"),
        "{stderr}"
    );
}

/// A .msn written for these tests (a waypoint off Toulon), in a temporary directory.
fn written_msn(body: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trial.msn");
    std::fs::write(&path, body).unwrap();
    let path = path.to_str().unwrap().to_string();
    (dir, path)
}

const TRIAL_MSN: &str = "msn.id=3\nmsn.inflection.surfaceDepth=8\n\n[profiles]\n\
    p=saw(PU-20; PD+20; ZT10; ZB200; BU+250; BD-250)\n\n[path]\nw=wp(x600.000, y4300.000);p;\n";

#[test]
fn the_cli_checks_the_msn_options() {
    let (_dir, path) = written_msn(TRIAL_MSN);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            path.as_str(),
            "--currents",
            "none",
            "--bathymetry",
            "none",
        ];
        args.extend_from_slice(extra);
        let out = glidepath(&args);
        (out.status.success(), text(&out.stdout), text(&out.stderr))
    };
    // The options apply: a named pack, a wider validation distance, a shorter surface time.
    let (ok, stdout, stderr) = run(&[
        "--start",
        "42.98,5.97",
        "--battery-pack",
        "li-ion-standard",
        "--validation-distance",
        "800",
        "--surface-time",
        "120",
        "--json",
    ]);
    assert!(ok, "{stdout}\n{stderr}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("--json prints JSON only");
    assert_eq!(
        json["metrics"]["stop_reason"]["reason"], "plan_complete",
        "{json}"
    );
    assert!(stderr.contains("800 m validation distance"), "{stderr}");
    assert!(stderr.contains("120 s at the surface"), "{stderr}");
    for (args, needle) in [
        (&["--start", "north"][..], "--start 'north' must be LAT,LON"),
        (&["--start", "95,5"][..], "--start: (95, 5) is not a valid"),
        (
            &["--start", "42.98,5.97", "--validation-distance", "-5"][..],
            "--validation-distance: must be a positive distance",
        ),
        (
            &["--start", "42.98,5.97", "--surface-time", "1e9"][..],
            "--surface-time: must be 0 to 86400 s",
        ),
        (
            &["--start", "42.98,5.97", "--battery-pack", "nuclear"][..],
            "--battery-pack 'nuclear'",
        ),
        (
            &["--start", "42.98,5.97", "--start-time", "yesterday"][..],
            "--start-time 'yesterday'",
        ),
    ] {
        let (ok, _, stderr) = run(args);
        assert!(!ok, "{args:?} should fail");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    // A bad line is named, with the file.
    let (_bad_dir, bad) = written_msn(&TRIAL_MSN.replace("x600.000, ", ""));
    let out = glidepath(&["simulate", &bad, "--start", "42.98,5.97"]);
    assert!(!out.status.success());
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("trial.msn: line 8:") && stderr.contains("no x (longitude"),
        "{stderr}"
    );
    // A profile the vehicle cannot fly is found on the converted plan, and still named by line.
    let (_deep_dir, deep) = written_msn(&TRIAL_MSN.replace("ZB200", "ZB5000"));
    let out = glidepath(&["simulate", &deep, "--start", "42.98,5.97"]);
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("trial.msn: line 5 (navigation_profiles[0]"),
        "{stderr}"
    );
    // The .msn options are refused with other plans, which carry their own.
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/nice-calvi.toml");
    let out = glidepath(&["simulate", example, "--start", "43.6,7.3"]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--start is only for SeaExplorer .msn plans"),
        "{}",
        text(&out.stderr)
    );
    // `compare` reads plans without the options: a .msn is refused with the way to run it.
    let out = glidepath(&[
        "compare",
        &path,
        "--currents",
        "none",
        "--bathymetry",
        "none",
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--start LAT,LON"),
        "{}",
        text(&out.stderr)
    );
}
