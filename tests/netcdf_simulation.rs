//! Missions on real files: the ETOPO western-Mediterranean seabed and RTOFS surface currents,
//! through the library and through the command line.

use glidepath::dive::StepRecord;
use glidepath::env::netcdf::{Region, bathymetry};
use glidepath::env::{Bathymetry, Environment};
use glidepath::mission::scenarios;
use glidepath::mission::{MissionState, StopReason, run_mission};
use glidepath::vehicle::Phase;
use glidepath::vehicle::seaexplorer::SeaExplorer;

mod common;
use common::glidepath;

fn data() -> Option<std::path::PathBuf> {
    common::shared_data_or_skip("the simulations on real NetCDF files")
}

#[test]
fn nice_calvi_dives_near_the_coast_turn_above_the_etopo_seabed() {
    let Some(data) = data() else { return };
    let vehicle = SeaExplorer::default_config();
    let mut plan = scenarios::nice_calvi();
    // Start close in to Nice, where the slope is steep and the seabed shallower than 1000 m.
    plan.waypoints[0].lat_deg = 43.66;
    plan.waypoints[0].lon_deg = 7.30;
    let resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
    let region = Region::around(&[resolved.waypoints[0].0, resolved.waypoints[1].0], 0.5);
    let (seabed, _) = bathymetry::load_bathymetry(
        &data.join("bathymetry/etopo2-western-mediterranean.nc"),
        None,
        region,
    )
    .unwrap();
    let sea = scenarios::ligurian_sea_for(&plan);
    let mut steps: Vec<StepRecord> = Vec::new();
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&sea, &seabed),
        MissionState::at_launch(&resolved),
        &mut steps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics.stop_reason
    );
    let safety = resolved.cycle_plans[0].altimeter_safety_m;
    let mut turned_on_seabed = 0;
    for dive in 1..=r.metrics.dives {
        // The bottom turn-around: the last descent step of the dive.
        let Some(turn) = steps
            .iter()
            .rfind(|s| s.dive == dive && s.phase == Phase::Descent)
        else {
            continue;
        };
        let floor = seabed.seabed_depth_m(turn.position).unwrap();
        // Never deeper than the seabed less the altimeter distance.
        assert!(
            turn.depth_m <= floor - safety + 1e-6,
            "dive {dive} turned at {} m over a {floor} m seabed",
            turn.depth_m
        );
        if turn.depth_m < 990.0 {
            turned_on_seabed += 1;
        }
    }
    assert!(
        turned_on_seabed >= 1,
        "the first dives off Nice are shallower than 1000 m"
    );
    assert!(
        turned_on_seabed < r.metrics.dives,
        "the basin is deep: most dives reach z_bottom"
    );
}

const WASHINGTON_PLAN: &str = r#"
name = "off Washington on RTOFS surface currents"
start_time = "2023-03-02T13:00:00Z"
battery_pack = "li-ion-standard"
seed = 3
[limits]
max_duration_days = 1.9
[[waypoints]]
name = "A"
lat_deg = 47.6
lon_deg = -125.3
validation_distance_m = 2000.0
[[waypoints]]
name = "B"
lat_deg = 48.2
lon_deg = -125.0
validation_distance_m = 2000.0
[[navigation_profiles]]
name = "shallow"
vertical_speed_mps = 0.15
pitch_deg = 20.0
z_bottom_m = 200.0
[[payload_profiles]]
name = "ctd"
sensors = ["GPCTD"]
[[segments]]
from = "A"
to = "B"
navigation_profile = "shallow"
payload_profile = "ctd"
"#;

#[test]
fn a_mission_on_rtofs_surface_currents_from_the_command_line() {
    let Some(data) = data() else { return };
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("washington.toml");
    std::fs::write(&plan, WASHINGTON_PLAN).unwrap();
    let currents = data.join("currents/rtofs-washington/gridded_current.nc");
    let (ok, out, err) = glidepath(&[
        "simulate",
        plan.to_str().unwrap(),
        "--currents",
        currents.to_str().unwrap(),
        "--bathymetry",
        "none",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("water_u/water_v") && out.contains("surface-only"),
        "{out}"
    );
    assert!(out.contains("dives / yos"), "{out}");
    // The same through the 3-hourly RTOFS global extract, found by variable name.
    let other = data.join("currents/rtofs-washington/wa_RTOFS_global.nc");
    let late = WASHINGTON_PLAN.replace("2023-03-02T13:00:00Z", "2024-10-29T00:00:00Z");
    std::fs::write(&plan, late).unwrap();
    let (ok, out, err) = glidepath(&[
        "simulate",
        plan.to_str().unwrap(),
        "--currents",
        other.to_str().unwrap(),
        "--bathymetry",
        "none",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("stop reason"), "{out}");
}

#[test]
fn a_plan_outside_the_data_is_refused_with_both_extents() {
    let Some(data) = data() else { return };
    let currents = data.join("currents/rtofs-washington/gridded_current.nc");
    // The Nice–Calvi plan is nowhere near Washington.
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--currents",
        currents.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("the plan spans")
            && err.contains("the currents cover")
            && err.contains("-125.920"),
        "{err}"
    );
    assert!(err.contains("--outside hold"), "{err}");
    // A start outside the data's time span.
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("late.toml");
    std::fs::write(
        &plan,
        WASHINGTON_PLAN.replace("2023-03-02T13:00:00Z", "2025-01-01T00:00:00Z"),
    )
    .unwrap();
    let (ok, _, err) = glidepath(&[
        "simulate",
        plan.to_str().unwrap(),
        "--currents",
        currents.to_str().unwrap(),
        "--bathymetry",
        "none",
    ]);
    assert!(
        !ok && err.contains("2023-03-02T12:00:00Z") && err.contains("2023-03-04T12:00:00Z"),
        "{err}"
    );
    // With the stated fallback it runs and says so.
    let (ok, out, err) = glidepath(&[
        "simulate",
        plan.to_str().unwrap(),
        "--currents",
        currents.to_str().unwrap(),
        "--bathymetry",
        "none",
        "--outside",
        "hold",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("held"), "{out}");
    // Bathymetry that does not cover the plan.
    let tut = data.join("bathymetry/tut_bathy.nc");
    let (ok, _, err) = glidepath(&[
        "simulate",
        "examples/nice-calvi.toml",
        "--bathymetry",
        tut.to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("the bathymetry") && err.contains("covers"),
        "{err}"
    );
}

#[test]
fn inspect_json_describes_every_shared_file() {
    let Some(data) = data() else { return };
    let mut files = Vec::new();
    for dir in [
        "currents/cmems-glo-point-4d",
        "currents/cmems-glo-surface",
        "currents/rtofs-washington",
        "bathymetry",
    ] {
        for e in std::fs::read_dir(data.join(dir)).unwrap() {
            files.push(e.unwrap().path());
        }
    }
    files.sort();
    assert_eq!(files.len(), 12);
    for f in &files {
        let (ok, out, err) = glidepath(&["data", "inspect", f.to_str().unwrap(), "--json"]);
        assert!(ok, "{}: {err}", f.display());
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        for key in ["kind", "lon_min", "lon_max", "lat_min", "lat_max"] {
            assert!(v.get(key).is_some(), "{}: no {key}", f.display());
        }
        let lon_min = v["lon_min"].as_f64().unwrap();
        assert!(
            (-180.0..=180.0).contains(&lon_min),
            "{}: {lon_min}",
            f.display()
        );
        match v["kind"].as_str().unwrap() {
            "currents" => {
                for key in ["depth_levels_m", "time_start", "time_end", "time_step_s"] {
                    assert!(v.get(key).is_some(), "{}: no {key}", f.display());
                }
                chrono::DateTime::parse_from_rfc3339(v["time_start"].as_str().unwrap()).unwrap();
            }
            "bathymetry" => {
                assert!(
                    v["depth_min_m"].as_f64().unwrap() >= 0.0
                        && v["depth_max_m"].as_f64().unwrap() > 1000.0,
                    "{v}"
                );
            }
            other => panic!("kind {other}"),
        }
    }
    // Spot values from the Python reference (netCDF4: see tests/netcdf_real_files.rs).
    let (_, out, _) = glidepath(&[
        "data",
        "inspect",
        data.join("currents/rtofs-washington/wa_RTOFS_global.nc")
            .to_str()
            .unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["time_start"], "2024-10-28T03:00:00Z");
    assert_eq!(v["time_end"], "2024-11-05T00:00:00Z");
    assert_eq!(v["time_step_s"], 10800.0);
    let (_, out, _) = glidepath(&[
        "data",
        "inspect",
        data.join("bathymetry/etopo2-western-mediterranean.nc")
            .to_str()
            .unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["depth_min_m"].as_f64(), v["depth_max_m"].as_f64()),
        (Some(1.0), Some(5035.0))
    );
    let (_, out, _) = glidepath(&[
        "data",
        "inspect",
        data.join("currents/cmems-glo-point-4d/ship_uv.nc")
            .to_str()
            .unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let levels = v["depth_levels_m"].as_array().unwrap();
    assert_eq!(levels.len(), 50);
    assert!((levels[0].as_f64().unwrap() - 0.494025).abs() < 1e-6);
    // A file it cannot use: non-zero exit, the reason on stderr.
    let (ok, _, err) = glidepath(&["data", "inspect", "Cargo.toml"]);
    assert!(
        !ok && err.contains("Cargo.toml") && err.contains("NetCDF"),
        "{err}"
    );
}
