//! Ocean-model files as they come, against values computed independently in Python
//! (`tests/fixtures/ocean_models/make_fixtures.py`, numpy/netCDF4/pyproj, with the ROMS and
//! NEMO vertical-coordinate formulas written out there): native ROMS (Vtransform 1 and 2,
//! staggered C-grid, `angle`, land masks holding 0), NEMO native (U and V files with partial
//! cells from `e3u`/`e3v`; T points with `gdept`), CF curvilinear, a polar-stereographic grid
//! on a sphere, and a projected grid whose stated projection disagrees with its own positions.
//! Each file's samples are flown through the library and compared with the oracle; its level
//! depths, and what `data inspect` reports, likewise.

use glidepath::env::CurrentField;
use glidepath::env::grid::curvilinear::CurvilinearCurrentField;
use glidepath::env::netcdf::currents::{CurrentsReport, Window};
use glidepath::env::netcdf::product::{FileCurrents, inspect_current_files, load_current_field};
use glidepath::geo::GeoPoint;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ocean_models")
}

fn expected() -> Value {
    let text = std::fs::read_to_string(fixtures().join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn paths(entry: &Value) -> Vec<PathBuf> {
    entry["paths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| fixtures().join(p.as_str().unwrap()))
        .collect()
}

fn load(entry: &Value) -> (FileCurrents, CurrentsReport) {
    let files = paths(entry);
    let window = Window {
        region: None,
        time: None,
    };
    let (field, loaded) =
        load_current_field(&files, None, None, window).unwrap_or_else(|e| panic!("{files:?}: {e}"));
    (field, loaded.report)
}

/// Every sample of an entry within `tolerance` m/s of the oracle; returns how many.
fn check_samples(name: &str, entry: &Value, field: &FileCurrents, tolerance: f64) -> usize {
    let mut worst = 0.0f64;
    let samples = entry["samples"].as_array().unwrap();
    for s in samples {
        let f = |k: &str| s[k].as_f64().unwrap();
        let c = field.current_at(
            f("time_unix_s"),
            f("depth_m"),
            GeoPoint::new(f("lat"), f("lon")),
        );
        let err = (c.east_mps - f("east_mps"))
            .abs()
            .max((c.north_mps - f("north_mps")).abs());
        worst = worst.max(err);
        if std::env::var("OCEAN_MODELS_DEBUG").is_ok() {
            eprintln!("{name} {} err {err:.2e} depth {}", s["kind"], f("depth_m"));
            continue;
        }
        assert!(
            err <= tolerance,
            "{name}: {} sample at ({}, {}) {} m {}: got ({:.6}, {:.6}), Python ({:.6}, {:.6})",
            s["kind"],
            f("lat"),
            f("lon"),
            f("depth_m"),
            s["time"],
            c.east_mps,
            c.north_mps,
            f("east_mps"),
            f("north_mps")
        );
    }
    eprintln!(
        "{name}: {} samples, worst difference {worst:.2e} m/s",
        samples.len()
    );
    samples.len()
}

fn curvilinear(field: &FileCurrents) -> &CurvilinearCurrentField {
    match field {
        FileCurrents::Curvilinear(f) => f,
        FileCurrents::Regular(_) => panic!("read as a regular grid"),
    }
}

/// The level depths of the oracle's columns, as the field has them.
fn check_columns(name: &str, entry: &Value, field: &CurvilinearCurrentField) {
    let columns = entry["column_depths"].as_array().unwrap();
    for c in columns {
        let component = match c["component"].as_str().unwrap() {
            "v" => field.v(),
            _ => field.u(),
        };
        let (j, i) = (
            c["j"].as_u64().unwrap() as usize,
            c["i"].as_u64().unwrap() as usize,
        );
        let node = j * component.grid().nx() + i;
        let t = c["time_index"].as_u64().unwrap() as usize;
        let got = component.column_depths_m(node, t);
        let want: Vec<f64> = c["depths_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d.as_f64().unwrap())
            .collect();
        assert_eq!(got.len(), want.len(), "{name} column {c}: {got:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() < 1e-3 + 1e-5 * w,
                "{name} column ({j}, {i}) at time {t}: {got:?} vs {want:?}"
            );
        }
    }
    assert!(!columns.is_empty(), "{name}: no columns to check");
}

fn check_report(name: &str, entry: &Value, report: &CurrentsReport) {
    let grid = entry["grid"].as_str().unwrap();
    assert!(
        report.grid_type.starts_with(grid),
        "{name}: grid type '{}', Python '{grid}'",
        report.grid_type
    );
    let staggering = entry["staggering"].as_str().unwrap();
    assert_eq!(
        report.staggering.starts_with("Arakawa C"),
        staggering == "C",
        "{name}: staggering '{}'",
        report.staggering
    );
    let vertical = match entry["vertical"].as_str().unwrap() {
        "roms_s_vtransform2" => "ROMS s-levels, Vtransform 2",
        "roms_s_vtransform1" => "ROMS s-levels, Vtransform 1",
        "nemo_e3" => "partial cells, depths from the thicknesses",
        "nemo_gdept" => "each cell's depth",
        "z" => "z-levels",
        "surface" => "none (surface only)",
        other => panic!("{other}"),
    };
    assert!(
        report.vertical_coordinate.contains(vertical),
        "{name}: vertical coordinate '{}'",
        report.vertical_coordinate
    );
    let range = entry["level_depth_range_m"].as_array().unwrap();
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    let (got_lo, got_hi) = (
        report.level_depth_min_m.unwrap(),
        report.level_depth_max_m.unwrap(),
    );
    assert!(
        (got_lo - lo).abs() < 1e-3 + 1e-4 * lo && (got_hi - hi).abs() < 1e-3 + 1e-4 * hi,
        "{name}: level depths {got_lo}..{got_hi} m, Python {lo}..{hi} m"
    );
}

#[test]
fn native_roms_files_answer_as_the_oracle() {
    let e = expected();
    for name in ["roms_vtransform2.nc", "roms_vtransform1.nc"] {
        let entry = &e["files"][name];
        let (field, report) = load(entry);
        check_report(name, entry, &report);
        let f = curvilinear(&field);
        assert!(
            !f.collocated(),
            "{name}: u and v must be on their own points"
        );
        check_columns(name, entry, f);
        assert!(check_samples(name, entry, &field, 1e-4) >= 25);
        // Land holds 0.0 in the file: only the masks can say it is land.
        assert!(
            report.notes.iter().any(|n| n.contains("land mask")),
            "{:?}",
            report.notes
        );
        assert!(
            report.notes.iter().any(|n| n.contains("'angle'")),
            "{:?}",
            report.notes
        );
    }
}

#[test]
fn native_nemo_files_answer_as_the_oracle() {
    let e = expected();
    for name in ["nemo_grid_U.nc+nemo_grid_V.nc", "nemo_gdept_T.nc"] {
        let entry = &e["files"][name];
        let (field, report) = load(entry);
        check_report(name, entry, &report);
        let f = curvilinear(&field);
        assert_eq!(f.collocated(), name == "nemo_gdept_T.nc", "{name}");
        // Collocated, with the same levels and sea: each column bracketed once for both.
        assert_eq!(f.shared_columns(), f.collocated(), "{name}");
        check_columns(name, entry, f);
        assert!(check_samples(name, entry, &field, 1e-4) >= 25);
    }
}

#[test]
fn a_cf_curvilinear_file_answers_as_the_oracle() {
    let e = expected();
    let name = "curvilinear_cf.nc";
    let entry = &e["files"][name];
    let (field, report) = load(entry);
    check_report(name, entry, &report);
    check_columns(name, entry, curvilinear(&field));
    assert!(check_samples(name, entry, &field, 1e-4) >= 25);
    assert_eq!(
        report
            .coordinates
            .as_deref()
            .map(|c| c.contains("latitude")),
        Some(true)
    );
}

#[test]
fn a_projected_grid_on_a_sphere_is_projected_on_that_sphere() {
    let e = expected();
    let name = "polar_stereo_km.nc";
    let entry = &e["files"][name];
    let (field, report) = load(entry);
    // Its projection agrees with its own positions: read as a projected grid.
    assert!(field.as_regular().is_some(), "{}", report.grid_type);
    check_report(name, entry, &report);
    let check = report.coordinate_check.as_deref().unwrap_or_default();
    assert!(check.contains("agree within 0.1 cell"), "{check}");
    // Projected on WGS84 the values would be 3.4e-3 m/s off (the oracle's figure): well
    // outside this tolerance.
    assert!(check_samples(name, entry, &field, 1e-4) >= 25);
}

#[test]
fn a_projected_grid_that_disagrees_with_its_positions_uses_its_positions() {
    let e = expected();
    let name = "projected_inconsistent.nc";
    let entry = &e["files"][name];
    let (field, report) = load(entry);
    curvilinear(&field);
    check_report(name, entry, &report);
    let check = report.coordinate_check.as_deref().unwrap_or_default();
    assert!(check.contains("more than 0.1 cell"), "{check}");
    // 30 km of false easting at 12.5 km a cell.
    let cells: f64 = check
        .split(" cells apart at most")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{check}"));
    assert!((cells - 2.4).abs() < 0.05, "{check}");
    assert!(check_samples(name, entry, &field, 1e-4) >= 25);
    // `inspect` says the same as the load.
    let inspected = inspect_current_files(&paths(entry), None, None).unwrap();
    assert_eq!(inspected.coordinate_check, report.coordinate_check);
}

/// A 60 km leg across the mission fixtures' area, 0–1000 m, from their first day.
const LEG: &str = r#"
name = "curvilinear against regular"
start_time = "2024-03-01T00:00:00Z"
battery_pack = "li-ion-standard"
seed = 7

[limits]
max_duration_days = 10.0

[[waypoints]]
name = "A"
lat_deg = 43.50
lon_deg = 7.60
validation_distance_m = 2000.0

[[waypoints]]
name = "B"
lat_deg = 43.10
lon_deg = 8.10
validation_distance_m = 2000.0

[[navigation_profiles]]
name = "deep"
saw = "saw(PU-20; PD+20; ZT10; ZB1000; BU+500; BD-500)"
z_surface_m = 10.0
yos_per_surfacing = 1
surface_time_s = 600.0

[[payload_profiles]]
name = "ctd"
sensors = ["GPCTD"]

[[segments]]
from = "A"
to = "B"
navigation_profile = "deep"
payload_profile = "ctd"
"#;

fn fly(field: &dyn CurrentField) -> glidepath::mission::MissionResult {
    use glidepath::mission::plan::{MissionPlan, PlanFormat};
    use glidepath::mission::{MissionState, run_mission};
    let vehicle = glidepath::vehicle::seaexplorer::SeaExplorer::default_config();
    let plan = MissionPlan::parse(LEG, PlanFormat::Toml, "leg.toml").unwrap();
    let resolved = plan.validate(&vehicle, "leg").unwrap();
    let seabed = glidepath::env::analytic::DeepOcean;
    run_mission(
        &resolved,
        &vehicle,
        glidepath::env::Environment::new(field, &seabed),
        MissionState::at_launch(&resolved),
        &mut glidepath::dive::NoSteps,
    )
}

/// The largest distance between the two runs' surfacings, dive by dive, km.
fn surfacing_gap_km(
    a: &glidepath::mission::MissionResult,
    b: &glidepath::mission::MissionResult,
) -> f64 {
    a.surfacings
        .iter()
        .zip(&b.surfacings)
        .map(|(x, y)| glidepath::geo::distance_and_bearing(x.position, y.position).0 / 1000.0)
        .fold(0.0, f64::max)
}

#[test]
fn a_mission_on_a_curvilinear_file_flies_as_on_the_field_regridded() {
    let e = expected();
    let (curved, _) = load(&e["files"]["mission_curvilinear.nc"]);
    let (regular, _) = load(&e["files"]["mission_regular.nc"]);
    assert!(matches!(curved, FileCurrents::Curvilinear(_)));
    assert!(regular.as_regular().is_some());
    let (a, b) = (fly(&curved), fly(&regular));
    let still = fly(&glidepath::env::analytic::UniformCurrent::new(0.0, 0.0));
    for r in [&a, &b, &still] {
        assert_eq!(
            r.metrics.stop_reason,
            glidepath::mission::StopReason::PlanComplete
        );
    }
    assert_eq!(curved.fallback_samples() + regular.fallback_samples(), 0);
    let gap = surfacing_gap_km(&a, &b);
    let duration = (a.metrics.duration_days - b.metrics.duration_days).abs();
    let energy = (a.metrics.energy_left_wh - b.metrics.energy_left_wh).abs();
    // The currents matter: without them the same leg ends elsewhere in time and place.
    let gap_still = surfacing_gap_km(&a, &still);
    let duration_still = (a.metrics.duration_days - still.metrics.duration_days).abs();
    eprintln!(
        "curvilinear against regular: surfacings {gap:.3} km apart at most, durations {:.4} and {:.4} days, energy left {:.2} and {:.2} Wh; against still water {gap_still:.2} km, {duration_still:.4} days",
        a.metrics.duration_days,
        b.metrics.duration_days,
        a.metrics.energy_left_wh,
        b.metrics.energy_left_wh
    );
    // The two files differ from the true field by 3.5e-3 m/s rms (the oracle's figure): over
    // three days, a kilometre of drift at most, and a small part of what the currents do.
    assert!(gap < 1.0, "{gap} km");
    assert!(duration < 0.01 * a.metrics.duration_days, "{duration} days");
    assert!(energy < 0.01 * a.metrics.energy_left_wh, "{energy} Wh");
    assert!(
        gap_still > 5.0 * gap.max(0.2),
        "{gap_still} km against {gap} km"
    );
    assert!(
        duration_still > 5.0 * duration,
        "{duration_still} against {duration}"
    );
}

#[test]
fn data_inspect_says_what_it_found_on_a_model_grid() {
    let run = |files: &[&str], json: bool| {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"));
        cmd.args(["data", "inspect"]);
        cmd.args(files.iter().map(|f| fixtures().join(f)));
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let text = run(&["roms_vtransform2.nc"], false);
    let row = |name: &str| {
        text.lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no '{name}' row in\n{text}"))
            .to_string()
    };
    assert!(
        row("grid").contains("curvilinear (2-D latitude/longitude, 22 × 25 nodes)"),
        "{text}"
    );
    assert!(row("staggering").contains("Arakawa C"), "{text}");
    assert!(
        row("vertical coordinate").contains("Vtransform 2"),
        "{text}"
    );
    // The oracle's range over the area: 0.424 to 725.599 m.
    assert!(
        row("depth levels").contains("from 0.424 to 725.599 m"),
        "{text}"
    );
    assert!(row("positions").contains("lat_u"), "{text}");
    // The NEMO pair, given together, and JSON for scripts.
    let json: Value =
        serde_json::from_str(&run(&["nemo_grid_U.nc", "nemo_grid_V.nc"], true)).unwrap();
    assert_eq!(json["kind"], "currents");
    assert!(
        json["staggering"]
            .as_str()
            .unwrap()
            .starts_with("Arakawa C")
    );
    assert!(
        json["vertical_coordinate"]
            .as_str()
            .unwrap()
            .contains("'e3u'"),
        "{json}"
    );
    // The projected file that disagrees with itself says so.
    let text = run(&["projected_inconsistent.nc"], false);
    assert!(text.contains("more than 0.1 cell"), "{text}");
}
