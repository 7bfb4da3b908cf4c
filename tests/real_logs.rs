//! The SeaExplorer model against the real logs in `../shared/data/seaexplorer` (or
//! `$GLIDEPATH_SHARED_DATA/seaexplorer`). Without that directory the tests say `SKIPPED` and
//! pass, except under `CI=true`, where a skip fails. The logs are read where they are (or
//! rewritten into temporary directories), never copied into the repository.

use glidepath::io::{NavLog, read_seaexplorer_logs};
use glidepath::vehicle::seaexplorer::calibration::{
    Calibration, CycleLog, DensitySource, SteadySegment, WindowOptions, calibration_windows,
    evaluate, fit,
};
use glidepath::vehicle::seaexplorer::{Hydrodynamics, SeaExplorer};
use glidepath::vehicle::{GlideDirection, Vehicle, VerticalTarget};
use std::path::Path;

const MISSIONS: [&str; 2] = ["sea035-m12-realtime", "sea046-m45-delayed"];

mod common;

use common::shared_data_or_skip as shared_data;

/// The standard output of `glidepath ARGS`, which must succeed.
fn glidepath_stdout<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Vec<u8> {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn logs() -> Option<Vec<NavLog>> {
    let data = shared_data("real-log checks")?;
    let mut all = Vec::new();
    for mission in MISSIONS {
        all.extend(
            read_seaexplorer_logs(&data.join("seaexplorer").join(mission))
                .expect("the shared logs read")
                .logs,
        );
    }
    Some(all)
}

fn windows(logs: &[NavLog]) -> Vec<SteadySegment> {
    let cycles: Vec<CycleLog> = logs
        .iter()
        .map(|l| CycleLog {
            mission: &l.mission,
            cycle: l.cycle,
            records: &l.records,
            ctd: &l.ctd,
        })
        .collect();
    calibration_windows(&cycles, &WindowOptions::default())
}

fn shipped_model() -> glidepath::vehicle::flight::SteadyGlideModel {
    match SeaExplorer::default_config().config().hydrodynamics.clone() {
        Hydrodynamics::SteadyGlide(m) => m,
        Hydrodynamics::Table(_) => panic!("the shipped SeaExplorer uses the steady-glide model"),
    }
}

#[test]
fn every_log_file_reads_with_its_ctd() {
    let Some(logs) = logs() else { return };
    assert_eq!(logs.iter().filter(|l| l.mission == "sea035.12").count(), 14);
    assert_eq!(logs.iter().filter(|l| l.mission == "sea046.45").count(), 5);
    for l in &logs {
        assert!(!l.records.is_empty(), "{}", l.path.display());
        assert!(
            l.records.windows(2).all(|w| w[1].time_s >= w[0].time_s),
            "{} is not in time order",
            l.path.display()
        );
    }
    assert!(logs.iter().filter(|l| !l.ctd.is_empty()).count() >= 15);
    // SEA035 cycle 38 dives to about 700 m off British Columbia (48.9 °N, 130.6 °W).
    let c38 = logs
        .iter()
        .find(|l| l.mission == "sea035.12" && l.cycle == 38)
        .unwrap();
    let max_depth = c38.records.iter().map(|r| r.depth_m).fold(0.0, f64::max);
    assert!((680.0..710.0).contains(&max_depth), "{max_depth}");
    assert!(
        (c38.records[0].lat_deg.unwrap() - 48.91).abs() < 0.01
            && (c38.records[0].lon_deg.unwrap() + 130.60).abs() < 0.01
    );
    // Every column of these logs is there: the optional fields are filled where logged.
    assert!(c38.records.iter().all(|r| r.pitch_deg.is_some()
        && r.ballast_pos_cc.is_some()
        && r.declination_deg == Some(16.0)
        && r.dead_reckoning.is_none()));
    assert!(
        c38.records.iter().any(|r| r.altitude_m.is_none()),
        "-1: no bottom lock"
    );
    assert!(
        c38.payload_path
            .as_ref()
            .unwrap()
            .ends_with("sea035.12.pld1.sub.38")
    );
}

#[test]
fn the_shipped_flight_coefficients_are_the_fit_to_the_logs() {
    let Some(logs) = logs() else { return };
    let segments = windows(&logs);
    assert!(segments.len() > 400, "{} windows", segments.len());
    assert!(
        segments
            .iter()
            .all(|s| s.density_kg_m3.is_some() && s.density_source == DensitySource::Ctd),
        "every window has CTD density of its own"
    );
    let shipped = shipped_model();
    let c = fit(&shipped, &segments).unwrap();
    // Physically plausible: no warnings, and every window behind every term.
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let s = &c.support;
    assert!(s.density_term_fitted);
    assert_eq!(
        (s.windows, s.excluded_windows, s.drag_and_lift_windows),
        (segments.len(), 0, segments.len())
    );
    assert_eq!(
        (s.density_from_ctd_windows, s.density_from_profile_windows),
        (segments.len(), 0)
    );
    assert_eq!(s.depth_term_windows, [("*".to_string(), segments.len())]);
    assert_eq!(
        s.trim_windows.iter().map(|(_, n)| n).sum::<usize>(),
        segments.len()
    );
    // The configuration holds the fitted values (re-run `glidepath calibrate` when the data or
    // the method change).
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    assert!(
        rel(c.model.drag_coefficient_0, shipped.drag_coefficient_0) < 0.01,
        "fitted C_D0 {}",
        c.model.drag_coefficient_0
    );
    assert!(
        rel(c.model.lift_slope_per_rad, shipped.lift_slope_per_rad) < 0.01,
        "fitted lift slope {}",
        c.model.lift_slope_per_rad
    );
    // The fit reproduces the logged depth rates: rms 5.3 % (0.0064 m/s) over 573 windows.
    assert!(c.rms_error_percent < 6.0, "rms {} %", c.rms_error_percent);
    assert!(c.rms_error_mps < 0.0075, "rms {} m/s", c.rms_error_mps);
    // Physically sensible buoyancy terms: the trims the two gliders were ballasted with, a hull
    // volume of about 60 L (K = V/ρ), and a hull slightly less compressible than sea water.
    let trim = |m: &str| c.buoyancy.trims_cc.iter().find(|(n, _)| n == m).unwrap().1;
    assert!(
        (120.0..170.0).contains(&trim("sea035.12")),
        "{}",
        trim("sea035.12")
    );
    assert!(
        (0.0..40.0).contains(&trim("sea046.45")),
        "{}",
        trim("sea046.45")
    );
    let k = c.buoyancy.density_cc_per_kg_m3.unwrap();
    assert!((50.0..70.0).contains(&k), "{k}");
    assert!((-0.4..0.0).contains(&c.buoyancy.depth_cc_per_m[0].1));
    // Per mission and phase, the mean error stays small.
    let shipped_rows = evaluate(&shipped, &c.buoyancy, &segments);
    for mission in ["sea035.12", "sea046.45"] {
        for dir in [GlideDirection::Descent, GlideDirection::Ascent] {
            let rows: Vec<_> = shipped_rows
                .iter()
                .filter(|r| r.segment.mission == mission && r.segment.direction == dir)
                .collect();
            assert!(rows.len() >= 10, "{mission} {dir:?}");
            let bias = rows
                .iter()
                .map(|r| r.modelled_vertical_speed_mps.unwrap() - r.segment.vertical_speed_mps)
                .sum::<f64>()
                / rows.len() as f64;
            assert!(bias.abs() < 0.004, "{mission} {dir:?}: bias {bias} m/s");
        }
    }
}

/// Median duration (s) of the runs of a phase, from the first sample in it to the first after.
fn median_run_s(logs: &[NavLog], mission: &str, state: u16) -> f64 {
    let mut durations = Vec::new();
    for l in logs.iter().filter(|l| l.mission == mission) {
        let r = &l.records;
        let mut i = 0;
        while i < r.len() {
            if r[i].nav_state == state {
                let mut j = i;
                while j < r.len() && r[j].nav_state == state {
                    j += 1;
                }
                if j < r.len() && i > 0 {
                    durations.push(r[j].time_s - r[i].time_s);
                }
                i = j;
            } else {
                i += 1;
            }
        }
    }
    durations.sort_by(|a, b| a.total_cmp(b));
    durations[durations.len() / 2]
}

#[test]
fn modelled_transition_durations_match_the_logged_phases() {
    let Some(logs) = logs() else { return };
    let glider = SeaExplorer::default_config();
    // SEA035: −500 cc down, +150 cc up; SEA046: −250 / +150 (the logged commands). The model's
    // durations come from the ballast swing and the configured pump and valve flows.
    for (mission, down_cc, up_cc) in [("sea035.12", -500.0, 150.0), ("sea046.45", -250.0, 150.0)] {
        let down = glider
            .steady_flight(
                18.0,
                GlideDirection::Descent,
                VerticalTarget::Ballast { cc: down_cc },
            )
            .unwrap();
        let up = glider
            .steady_flight(
                20.0,
                GlideDirection::Ascent,
                VerticalTarget::Ballast { cc: up_cc },
            )
            .unwrap();
        let t = glider.transitions(&down, &up);
        let logged_110 = median_run_s(&logs, mission, 110);
        let logged_118 = median_run_s(&logs, mission, 118);
        // The logs sample every 10 s during inflections: allow one sample either way, plus 20 %.
        let close = |model: f64, logged: f64| (model - logged).abs() <= 10.0 + 0.2 * logged;
        assert!(
            close(t.inflect_down_at_surface_s, logged_110),
            "{mission} 110: model {} s, log {logged_110} s",
            t.inflect_down_at_surface_s
        );
        assert!(
            close(t.inflect_up_s, logged_118),
            "{mission} 118: model {} s, log {logged_118} s",
            t.inflect_up_s
        );
    }
}

#[test]
fn calibrate_command_reports_the_fit() {
    let Some(data) = shared_data("calibrate command") else {
        return;
    };
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .arg("calibrate")
        .arg(data.join("seaexplorer/sea035-m12-realtime"))
        .arg(data.join("seaexplorer/sea046-m45-delayed"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("fitted: C_D0 = 0.29") && text.contains("density term"),
        "{text}"
    );
    // No warnings, said before the numbers; the support of each term after them.
    let (plausible, fitted) = (
        text.find("plausibility: no warnings").unwrap(),
        text.find("fitted:").unwrap(),
    );
    assert!(plausible < fitted && !text.contains("WARNING"), "{text}");
    assert!(
        text.contains("density term: 573 (573 with a CTD sample of their own, 0 from their mission's CTD profile)")
            && text.contains("C_D0 and lift slope: 573"),
        "{text}"
    );
    let err = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(["calibrate", "/nonexistent"])
        .output()
        .unwrap();
    assert!(!err.status.success() && String::from_utf8_lossy(&err.stderr).contains("/nonexistent"));
}

#[test]
fn payload_logs_give_the_density_profile_a_simulation_flies_in() {
    let Some(data) = shared_data("density from payload logs") else {
        return;
    };
    let glob = data.join("seaexplorer/sea046-m45-delayed/*.pld1.raw.*");
    let run = |extra: &[&str]| {
        let mut args = vec!["demo"];
        args.extend_from_slice(extra);
        String::from_utf8_lossy(&glidepath_stdout(&args)).into_owned()
    };
    let glob = glob.to_str().unwrap();
    let text = run(&["--density", glob]);
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("density "))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("the CTD of 5 payload logs"), "{line}");
    // Flown in the water SEA046 sampled, the same mission ends at another time.
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["--json"];
        args.extend_from_slice(extra);
        serde_json::from_str(&run(&args)).unwrap()
    };
    let with_ctd = json(&["--density", glob]);
    let standard = json(&[]);
    assert_ne!(
        with_ctd["metrics"]["end_time_s"], standard["metrics"]["end_time_s"],
        "the CTD profile changed nothing"
    );
}

#[test]
fn fix_to_fix_speeds_bracket_the_modelled_through_water_speed() {
    use glidepath::vehicle::seaexplorer::calibration::fix_to_fix_speeds;
    let Some(logs) = logs() else { return };
    let cycles: Vec<_> = logs
        .iter()
        .map(|l| (l.mission.as_str(), l.cycle, l.records.as_slice()))
        .collect();
    let fixes: Vec<_> = fix_to_fix_speeds(&cycles)
        .into_iter()
        .filter(|f| f.mission == "sea035.12")
        .collect();
    assert_eq!(fixes.len(), 11, "dives 37–47");
    // SEA035 flew west (dives 37–41) then east (42–47) through the same eastward current: over
    // ground it made about 0.1 m/s one way and 0.5 m/s the other. Half their sum estimates the
    // mean speed through water over the whole cycle, which the calibrated model puts at about
    // 0.35 m/s in steady glide (0.33 m/s over the cycle with inflections and surfacing).
    let mean = |range: std::ops::RangeInclusive<u32>| {
        let v: Vec<f64> = fixes
            .iter()
            .filter(|f| range.contains(&f.cycle))
            .map(|f| f.speed_over_ground_mps)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (west, east) = (mean(37..=41), mean(42..=47));
    assert!(west < 0.15 && east > 0.45, "{west} {east}");
    let through_water = 0.5 * (west + east);
    let glider = SeaExplorer::default_config();
    let modelled = glider
        .steady_flight(
            20.0,
            GlideDirection::Ascent,
            VerticalTarget::Ballast { cc: 157.0 + 144.0 },
        )
        .unwrap()
        .horizontal_speed_mps;
    assert!((through_water - 0.30).abs() < 0.02, "{through_water}");
    assert!(
        modelled > through_water && modelled < 1.5 * through_water,
        "model {modelled} vs {through_water}"
    );
}

/// The shared logs with one cycle's CTD removed: its windows take the density of their
/// mission's CTD profile, and the fit hardly moves.
#[test]
fn windows_without_ctd_take_the_missions_profile_and_the_fit_holds() {
    let Some(mut logs) = logs() else { return };
    let full = fit(&shipped_model(), &windows(&logs)).unwrap();
    for (mission, cycle) in [("sea035.12", 40), ("sea046.45", 12)] {
        let log = logs
            .iter_mut()
            .find(|l| l.mission == mission && l.cycle == cycle)
            .unwrap();
        assert!(!log.ctd.is_empty());
        log.ctd.clear();
    }
    let segments = windows(&logs);
    let lost = segments
        .iter()
        .filter(|s| {
            (s.mission == "sea035.12" && s.cycle == 40)
                || (s.mission == "sea046.45" && s.cycle == 12)
        })
        .count();
    assert!(lost >= 40, "{lost} windows in the two cycles");
    let c = fit(&shipped_model(), &segments).unwrap();
    let s = &c.support;
    assert!(s.density_term_fitted && s.excluded_windows == 0);
    assert_eq!(s.density_from_profile_windows, lost, "{s:?}");
    assert_eq!(s.density_from_ctd_windows, segments.len() - lost);
    assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    let close = |what: &str, a: f64, b: f64| {
        assert!(
            (a - b).abs() <= 0.02 * b.abs(),
            "{what}: {a} against {b} with every CTD sample"
        );
    };
    close(
        "C_D0",
        c.model.drag_coefficient_0,
        full.model.drag_coefficient_0,
    );
    close(
        "lift slope",
        c.model.lift_slope_per_rad,
        full.model.lift_slope_per_rad,
    );
    close(
        "K",
        c.buoyancy.density_cc_per_kg_m3.unwrap(),
        full.buoyancy.density_cc_per_kg_m3.unwrap(),
    );
    // Trims in cc, not relative: SEA046's is only 14 cc.
    for (m, trim) in &full.buoyancy.trims_cc {
        let t = c.buoyancy.trims_cc.iter().find(|(n, _)| n == m).unwrap().1;
        assert!((t - trim).abs() < 2.0, "{m} trim {t} cc against {trim} cc");
    }
    eprintln!(
        "without the CTD of two cycles ({lost} windows from the profile): C_D0 {:.4} ({:.4}), a {:.3} ({:.3}) /rad, K {:.2} ({:.2}), trims {:?} ({:?}), rms {:.2} % ({:.2} %)",
        c.model.drag_coefficient_0,
        full.model.drag_coefficient_0,
        c.model.lift_slope_per_rad,
        full.model.lift_slope_per_rad,
        c.buoyancy.density_cc_per_kg_m3.unwrap(),
        full.buoyancy.density_cc_per_kg_m3.unwrap(),
        c.buoyancy.trims_cc,
        full.buoyancy.trims_cc,
        c.rms_error_percent,
        full.rms_error_percent
    );
    // The profile densities are close to what the CTD measured in those windows.
    let measured: Vec<_> = windows_by_cycle(&full, "sea035.12", 40);
    let filled: Vec<_> = windows_by_cycle(&c, "sea035.12", 40);
    assert_eq!(measured.len(), filled.len());
    let diffs: Vec<f64> = measured.iter().zip(&filled).map(|(a, b)| b - a).collect();
    let mean_abs = diffs.iter().map(|d| d.abs()).sum::<f64>() / diffs.len() as f64;
    let max_abs = diffs.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    eprintln!("profile against CTD in cycle 40: mean |Δρ| {mean_abs:.3}, max {max_abs:.3} kg/m³");
    assert!(mean_abs < 0.1 && max_abs < 0.5, "{diffs:?}");
}

fn windows_by_cycle(c: &Calibration, mission: &str, cycle: u32) -> Vec<f64> {
    c.rows
        .iter()
        .filter(|r| r.segment.mission == mission && r.segment.cycle == cycle)
        .map(|r| r.segment.density_kg_m3.unwrap())
        .collect()
}

/// A mission without any CTD keeps a depth term of its own; the one with CTD keeps the
/// density term.
#[test]
fn a_mission_without_ctd_gets_its_own_depth_term() {
    let Some(mut logs) = logs() else { return };
    for l in logs.iter_mut().filter(|l| l.mission == "sea046.45") {
        l.ctd.clear();
    }
    let c = fit(&shipped_model(), &windows(&logs)).unwrap();
    assert!(c.support.density_term_fitted);
    let names: Vec<&str> = c
        .buoyancy
        .depth_cc_per_m
        .iter()
        .map(|(m, _)| m.as_str())
        .collect();
    assert_eq!(names, ["*", "sea046.45"]);
    assert_eq!(
        c.support.depth_term_windows,
        [("*".to_string(), 528), ("sea046.45".to_string(), 45)]
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let shipped = shipped_model();
    assert!(rel(c.model.lift_slope_per_rad, shipped.lift_slope_per_rad) < 0.05);
}

/// Rewrites a log keeping only some columns, in a new order.
fn keep_columns(text: &str, keep: &[&str]) -> String {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(';').collect();
    let index: Vec<usize> = keep
        .iter()
        .map(|k| header.iter().position(|h| h == k).unwrap())
        .collect();
    let mut out = keep.join(";");
    out.push('\n');
    for line in lines {
        let fields: Vec<&str> = line.split(';').collect();
        if fields.len() < header.len() - 1 {
            continue;
        }
        let row: Vec<&str> = index.iter().map(|&i| fields[i]).collect();
        out.push_str(&row.join(";"));
        out.push('\n');
    }
    out
}

fn read_text(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    glidepath::vehicle::seaexplorer::formats::decode_log(&path.display().to_string(), &bytes)
        .unwrap()
}

/// The shared logs with only the columns the fit needs (no Declination, Heading, DesiredH,
/// Lat/Lon, Voltage, ...), rewritten into a temporary tree with the navigation files in one
/// folder and the payload files in another: the same fit.
#[test]
fn calibrate_needs_only_the_columns_it_uses_and_searches_sub_folders() {
    let Some(data) = shared_data("calibration from minimal logs") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    for mission in MISSIONS {
        let dir = data.join("seaexplorer").join(mission);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_str().unwrap().to_string();
            let name = name.strip_suffix(".gz").unwrap_or(&name).to_string();
            let text = read_text(&path);
            if name.contains(".gli.") {
                let sub = tmp.path().join("minimal").join(mission).join("nav");
                std::fs::create_dir_all(&sub).unwrap();
                let text = keep_columns(
                    &text,
                    &[
                        "Depth",
                        "Timestamp",
                        "NavState",
                        "Pitch",
                        "Roll",
                        "BallastPos",
                    ],
                );
                std::fs::write(sub.join(&name), text).unwrap();
            } else if name.contains(".pld1.") {
                let sub = tmp.path().join("minimal").join(mission).join("payload/ctd");
                std::fs::create_dir_all(&sub).unwrap();
                std::fs::write(sub.join(&name), text).unwrap();
            }
        }
    }
    let run = |dirs: &[&Path]| {
        let mut args = vec![std::ffi::OsStr::new("calibrate"), "--json".as_ref()];
        args.extend(dirs.iter().map(|d| d.as_os_str()));
        serde_json::from_slice::<serde_json::Value>(&glidepath_stdout(&args)).unwrap()
    };
    let minimal = run(&[&tmp.path().join("minimal")]);
    let full = run(&[
        &data.join("seaexplorer").join(MISSIONS[0]),
        &data.join("seaexplorer").join(MISSIONS[1]),
    ]);
    for key in ["drag_coefficient_0", "lift_slope_per_rad"] {
        assert_eq!(
            minimal["fit"]["model"][key], full["fit"]["model"][key],
            "{key}"
        );
    }
    assert_eq!(minimal["fit"]["buoyancy"], full["fit"]["buoyancy"]);
    assert_eq!(minimal["fit"]["support"], full["fit"]["support"]);
    assert_eq!(minimal["fit"]["warnings"], serde_json::json!([]));
    // Without Lat/Lon there are no fix-to-fix speeds; with them, SEA035's eleven dives.
    assert_eq!(minimal["fix_to_fix"], serde_json::json!([]));
    assert_eq!(full["fix_to_fix"].as_array().unwrap().len(), 15);
}

/// A log the test writes itself, with only the columns the fit needs (no Declination, Roll,
/// Heading, Lat/Lon, Voltage, no payload file): `glidepath calibrate` reads it from a
/// sub-folder and recovers the model that flew it. Needs no shared data.
#[test]
fn calibrate_fits_a_log_written_with_only_the_needed_columns() {
    use glidepath::vehicle::FlightModel;
    let mut truth = shipped_model();
    truth.drag_coefficient_0 = 0.35;
    truth.lift_slope_per_rad = 11.0;
    truth.trim_cc = 100.0;
    truth.ballast_limit_cc = f64::INFINITY;
    let start = chrono::NaiveDate::from_ymd_opt(2024, 3, 1)
        .unwrap()
        .and_hms_opt(0, 0, 0)
        .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("glider/raw");
    std::fs::create_dir_all(&dir).unwrap();
    let yos = [
        (18.0, -450.0, 22.0, 150.0),
        (21.0, -250.0, 19.0, 300.0),
        (24.0, -350.0, 16.0, 250.0),
    ];
    for (k, (down_pitch, down_cc, up_pitch, up_cc)) in yos.into_iter().enumerate() {
        let w = |pitch: f64, direction, cc: f64| {
            truth
                .solve(pitch, direction, VerticalTarget::Ballast { cc })
                .unwrap()
                .vertical_speed_mps
        };
        let (w_down, w_up) = (
            w(down_pitch, GlideDirection::Descent, down_cc),
            w(up_pitch, GlideDirection::Ascent, up_cc),
        );
        let mut text = String::from("Timestamp;NavState;Depth;Pitch;BallastPos\r\n");
        let mut row = |t: f64, state: u16, depth: f64, pitch: f64, ballast: f64| {
            let time = start + chrono::Duration::seconds(t as i64);
            text.push_str(&format!(
                "{};{state};{depth:.3};{pitch:.2};{ballast:.1}\r\n",
                time.format("%d/%m/%Y %H:%M:%S")
            ));
        };
        let t0 = 20_000.0 * k as f64;
        for i in 0..6 {
            row(t0 + 10.0 * i as f64, 116, 0.0, 0.0, 500.0);
        }
        let descent_s = 300.0 / w_down;
        let mut t = t0 + 60.0;
        while t < t0 + 60.0 + descent_s {
            row(t, 100, w_down * (t - t0 - 60.0), -down_pitch, down_cc);
            t += 10.0;
        }
        let bottom = t0 + 60.0 + descent_s;
        for i in 0..6 {
            row(bottom + 10.0 * i as f64, 118, 300.0, 0.0, 0.0);
        }
        let mut t = bottom + 60.0;
        while t < bottom + 60.0 + 295.0 / w_up {
            row(t, 117, 300.0 - w_up * (t - bottom - 60.0), up_pitch, up_cc);
            t += 10.0;
        }
        std::fs::write(dir.join(format!("syn.1.gli.sub.{}", k + 1)), text).unwrap();
    }
    let stdout = glidepath_stdout(&[
        "calibrate".as_ref(),
        "--json".as_ref(),
        tmp.path().as_os_str(),
    ]);
    let json: serde_json::Value = serde_json::from_slice(&stdout).unwrap();
    let fit = &json["fit"];
    let model = &fit["model"];
    let rel = |key: &str, expect: f64| (model[key].as_f64().unwrap() - expect).abs() / expect;
    assert!(rel("drag_coefficient_0", 0.35) < 0.01, "{model}");
    assert!(rel("lift_slope_per_rad", 11.0) < 0.01, "{model}");
    assert!(
        fit["rms_error_percent"].as_f64().unwrap() < 0.5,
        "{}",
        fit["rms_error_percent"]
    );
    assert!(
        fit["support"]["windows"].as_u64().unwrap() >= 30,
        "{}",
        fit["support"]
    );
    // Without a payload file there is no density term, and the fit says so.
    assert_eq!(fit["support"]["density_term_fitted"], false);
    let warnings = fit["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().starts_with("no density term")),
        "{warnings:?}"
    );
}

/// Median duration and depth change of a phase over a mission's logged dives (timed from its
/// first sample to the first sample after it).
fn logged_phase(logs: &[NavLog], mission: &str, phase: glidepath::vehicle::Phase) -> (f64, f64) {
    use glidepath::vehicle::seaexplorer::telemetry::{HeadingReference, flight_samples};
    use glidepath::vehicle::telemetry::phase_timings;
    let (mut durations, mut changes) = (Vec::new(), Vec::new());
    for l in logs.iter().filter(|l| l.mission == mission) {
        let samples = flight_samples(&l.records, HeadingReference::True);
        let timings = phase_timings(&samples);
        // Whole phases only: not the first or last run of a file (cut by the file boundary),
        // not the surface waits and aborts of a mission's end (shallower than 50 m).
        let max_depth = l.records.iter().map(|r| r.depth_m).fold(0.0, f64::max);
        if max_depth < 50.0 {
            continue;
        }
        for t in timings.iter().skip(1).take(timings.len().saturating_sub(2)) {
            if t.phase == phase {
                durations.push(t.duration_s);
                changes.push(t.depth_change_m);
            }
        }
    }
    assert!(
        durations.len() >= 3,
        "{mission} {phase:?}: {} runs",
        durations.len()
    );
    (
        glidepath::stats::median(&mut durations),
        glidepath::stats::median(&mut changes),
    )
}

#[test]
fn the_surfacing_the_first_inflection_and_the_bottom_turn_move_as_logged() {
    use glidepath::dive::{CycleCommand, GliderState, StepRecord, simulate_cycle};
    use glidepath::env::Environment;
    use glidepath::env::analytic::{DeepOcean, still_water};
    use glidepath::geo::GeoPoint;
    use glidepath::mission::{MissionPlan, PlanFormat};
    use glidepath::vehicle::Phase;
    let Some(logs) = logs() else { return };
    // Each mission's logged profile, trim (the calibration's) and surface setting (its 116
    // ballast): the shipped vehicle otherwise.
    for (mission, saw, trim_cc, surface_cc) in [
        (
            "sea035.12",
            "saw(PU+20; PD-18; ZT10; ZB700; BU+150; BD-500)",
            143.7,
            330.0,
        ),
        (
            "sea046.45",
            "saw(PU+18; PD-20; ZT10; ZB135; BU+150; BD-250)",
            14.0,
            505.0,
        ),
    ] {
        let mut config = SeaExplorer::default_config().config().clone();
        if let Hydrodynamics::SteadyGlide(m) = &mut config.hydrodynamics {
            m.trim_cc = trim_cc;
        }
        config.buoyancy.surface_ballast_cc = surface_cc;
        let glider = SeaExplorer::new(config);
        let plan = MissionPlan::parse(
            &format!(
                r#"name = "t"
start_time = "2024-01-01T00:00:00Z"
battery_pack = "li-ion-standard"
start = {{ lat_deg = 50.0, lon_deg = -130.0 }}
[[waypoints]]
lat_deg = 50.5
lon_deg = -130.0
validation_distance_m = 500.0
[[navigation_profiles]]
name = "logged"
saw = "{saw}"
[[payload_profiles]]
name = "p"
"#
            ),
            PlanFormat::Toml,
            "t",
        )
        .unwrap()
        .validate(&glider, "t")
        .unwrap();
        let water = still_water();
        let mut state = GliderState {
            time_s: 0.0,
            position: GeoPoint::new(50.0, -130.0),
            heading_deg: 0.0,
            energy: Default::default(),
            distance_through_water_m: 0.0,
            distance_over_ground_m: 0.0,
        };
        let mut steps: Vec<StepRecord> = Vec::new();
        simulate_cycle(
            &glider,
            Environment::new(&water, &DeepOcean),
            &plan.cycle_plans[0],
            &plan.payloads[0],
            glidepath::dive::TimeStep::Fixed { step_s: 10.0 },
            &CycleCommand {
                dive: 1,
                desired_heading_deg: 0.0,
                target: None,
                energy_thresholds_j: [f64::INFINITY; 2],
                position_update: Default::default(),
                deadline_s: f64::INFINITY,
            },
            &mut state,
            &mut steps,
        );
        // The simulated phases: duration, and depth at the phase's start and end.
        let simulated = |phase: Phase| {
            let i = steps.iter().position(|s| s.phase == phase).unwrap();
            let j = steps[i..].iter().position(|s| s.phase != phase).unwrap() + i;
            let (t0, z0) = if i == 0 {
                (0.0, 0.0)
            } else {
                (steps[i - 1].time_s, steps[i - 1].depth_m)
            };
            (steps[j - 1].time_s - t0, steps[j - 1].depth_m - z0)
        };
        for (phase, check_depth) in [
            (Phase::InflectDown, true),
            (Phase::InflectUp, true),
            (Phase::Surfacing, false),
        ] {
            let (log_s, log_dz) = logged_phase(&logs, mission, phase);
            let (sim_s, sim_dz) = simulated(phase);
            eprintln!(
                "{mission} {phase:?}: log {log_s:.0} s, {log_dz:+.1} m; model {sim_s:.0} s, {sim_dz:+.1} m"
            );
            // The logs sample every 10 s: one sample either way, plus 20 %.
            assert!(
                (sim_s - log_s).abs() <= 10.0 + 0.2 * log_s,
                "{mission} {phase:?}: model {sim_s:.0} s, log {log_s:.0} s"
            );
            if check_depth {
                // Sinking through the first inflection, rising through the bottom turn: the
                // sign and the size (a few metres: 2 m for the depth sensor and the sampling).
                assert!(
                    sim_dz.signum() == log_dz.signum()
                        && (sim_dz - log_dz).abs() <= 2.0 + 0.4 * log_dz.abs(),
                    "{mission} {phase:?}: model {sim_dz:+.1} m, log {log_dz:+.1} m"
                );
            }
        }
    }
}
