//! Payload sensors costed with their acquisition zones and duty cycles: the plan schema's
//! `zones` form flown through whole missions, the real `seaexplorer/sea035-config/seapayload.cfg`
//! of the shared data (read where it is, never copied into the repository) read into the
//! profile it says, and `glidepath simulate FILE.msn --payload-cfg FILE`.
//!
//! Without the shared data (`../shared/data` or `$GLIDEPATH_SHARED_DATA`) the tests of the real
//! file print `SKIPPED: ...` and pass, except under `CI=true`, where a skip fails. The schema's
//! and the CLI's tests use plans and files written here and always run.

mod common;

use glidepath::dive::StepRecord;
use glidepath::env::Environment;
use glidepath::env::analytic::{DeepOcean, still_water};
use glidepath::mission::MissionState;
use glidepath::mission::plan::{PayloadProfile, SensorUse, SensorZone};
use glidepath::mission::seaexplorer::seapayload::read_seapayload;
use glidepath::mission::{MissionPlan, MissionResult, PlanFormat, StopReason, run_mission};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::{Phase, Vehicle};
use std::path::PathBuf;
use std::process::{Command, Output};

/// A few 300 m dives from a launch point to a waypoint ~5 km away, in 10 s steps (so that a
/// zone limit falls within a couple of metres of a step's middle).
const DIVES_TOML: &str = r#"
name = "payload zones"
start_time = "2024-03-01T06:00:00Z"
battery_pack = "li-ion-standard"
start = { lat_deg = 43.55, lon_deg = 7.30 }
time_step = { mode = "fixed", step_s = 10.0 }

[[waypoints]]
name = "target"
lat_deg = 43.51
lon_deg = 7.33
validation_distance_m = 800.0

[[navigation_profiles]]
name = "p300"
saw = "saw(PU-20; PD+20; ZT10; ZB300; BU+250; BD-300)"

[[payload_profiles]]
name = "placeholder"
"#;

/// The GPCTD's power in `config/seaexplorer.toml`, W.
const GPCTD_W: f64 = 0.24;

/// The dive plan with `profile` as its only payload profile.
fn dives_with(profile: PayloadProfile) -> MissionPlan {
    let mut plan = MissionPlan::parse(DIVES_TOML, PlanFormat::Toml, "dives.toml").unwrap();
    plan.payload_profiles = vec![profile];
    plan
}

/// A profile of one sensor use, altimeter and radio on.
fn profile(sensors: Vec<SensorUse>) -> PayloadProfile {
    PayloadProfile {
        name: "under test".into(),
        altimeter: true,
        radio: true,
        sensors,
    }
}

fn zone(until_depth_m: f64, phases: &[&str]) -> SensorZone {
    SensorZone {
        until_depth_m,
        phases: phases.iter().map(|p| p.to_string()).collect(),
        period_s: 0.0,
        every_yos: 1,
        warm_up_s: 0.0,
    }
}

/// Flies the plan in still, deep water and keeps every step.
fn fly(plan: &MissionPlan) -> (MissionResult, Vec<StepRecord>) {
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "dives.toml").unwrap();
    let water = still_water();
    let mut steps = Vec::new();
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&water, &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut steps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics
    );
    assert!(r.metrics.dives >= 2, "{:?}", r.metrics);
    (r, steps)
}

/// One step: its phase, duration, depths at its start and end, and the payload energy it used.
struct Step {
    phase: Phase,
    dt_s: f64,
    from_m: f64,
    to_m: f64,
    payload_j: f64,
}

fn steps_of(plan: &MissionPlan, records: &[StepRecord]) -> Vec<Step> {
    let mut t = plan.start_time.timestamp() as f64;
    let (mut z, mut e) = (0.0, 0.0);
    records
        .iter()
        .map(|s| {
            let step = Step {
                phase: s.phase,
                dt_s: s.time_s - t,
                from_m: z,
                to_m: s.depth_m,
                payload_j: s.energy.payload_j - e,
            };
            (t, z, e) = (s.time_s, s.depth_m, s.energy.payload_j);
            step
        })
        .collect()
}

fn underwater(phase: Phase) -> bool {
    phase != Phase::Surface
}

/// Time of a step spent at or above `limit_m`, s, with the depth linear through the step.
fn time_above(s: &Step, limit_m: f64) -> f64 {
    let (shallow, deep) = (s.from_m.min(s.to_m), s.from_m.max(s.to_m));
    if deep <= limit_m {
        s.dt_s
    } else if shallow >= limit_m {
        0.0
    } else {
        s.dt_s * (limit_m - shallow) / (deep - shallow)
    }
}

#[test]
fn a_zone_to_100_m_on_a_300_m_dive_costs_the_time_above_100_m() {
    let continuous = dives_with(profile(vec![SensorUse::Phases {
        name: "GPCTD".into(),
        phases: vec!["descent".into(), "ascent".into()],
    }]));
    let zoned = dives_with(profile(vec![SensorUse::Zones {
        name: "GPCTD".into(),
        zones: vec![zone(100.0, &["descent", "ascent"])],
        always_on: false,
    }]));
    let (all, all_records) = fly(&continuous);
    let (part, part_records) = fly(&zoned);
    // The payload does not change the flight.
    assert_eq!(all_records.len(), part_records.len());
    assert_eq!(all.metrics.dives, part.metrics.dives);
    let steps = steps_of(&zoned, &part_records);
    assert!(
        steps.iter().map(|s| s.to_m).fold(0.0, f64::max) > 290.0,
        "the dives reach 300 m"
    );
    let above_s: f64 = steps
        .iter()
        .filter(|s| underwater(s.phase))
        .map(|s| time_above(s, 100.0))
        .sum();
    let expected_j = GPCTD_W * above_s;
    let got_j = part.metrics.energy_used.payload_j;
    assert!(
        (got_j - expected_j).abs() < 0.02 * expected_j,
        "zone to 100 m: {got_j:.1} J, expected {expected_j:.1} J"
    );
    // About a third of the continuous sensor's energy (a little less: the bottom inflection
    // and the glides' slower ends are all below 100 m).
    let ratio = got_j / all.metrics.energy_used.payload_j;
    assert!((0.25..0.36).contains(&ratio), "ratio {ratio}");
    // Nothing at the surface, nothing in a step wholly below 100 m; full power in a step
    // wholly above it.
    for s in &steps {
        if !underwater(s.phase) || s.from_m.min(s.to_m) > 100.5 {
            assert_eq!(s.payload_j, 0.0, "{:?} {}–{} m", s.phase, s.from_m, s.to_m);
        } else if s.from_m.max(s.to_m) < 99.5 {
            assert!(
                (s.payload_j - GPCTD_W * s.dt_s).abs() < 1e-6,
                "{:?} at {} m: {} J in {} s",
                s.phase,
                s.to_m,
                s.payload_j,
                s.dt_s
            );
        }
    }
}

#[test]
fn sampled_every_other_yo_and_always_on_sensors_cost_what_they_say() {
    let continuous = dives_with(profile(vec![SensorUse::Zones {
        name: "GPCTD".into(),
        zones: vec![zone(1000.0, &["descent", "ascent"])],
        always_on: false,
    }]));
    let (all, records) = fly(&continuous);
    let steps = steps_of(&continuous, &records);
    let underwater_s: f64 = steps
        .iter()
        .filter(|s| underwater(s.phase))
        .map(|s| s.dt_s)
        .sum();
    let all_j = all.metrics.energy_used.payload_j;
    assert!((all_j - GPCTD_W * underwater_s).abs() < 1e-6 * all_j);
    // Every 30 s, with a 2 s warm-up, every other yo: (2 + 1) / 30 / 2 of it.
    let mut sampled = zone(1000.0, &["descent", "ascent"]);
    sampled.period_s = 30.0;
    sampled.warm_up_s = 2.0;
    sampled.every_yos = 2;
    let (r, _) = fly(&dives_with(profile(vec![SensorUse::Zones {
        name: "GPCTD".into(),
        zones: vec![sampled.clone()],
        always_on: false,
    }])));
    let got = r.metrics.energy_used.payload_j;
    assert!(
        (got - all_j * 0.05).abs() < 1e-6 * all_j,
        "{got} J against {all_j} J"
    );
    // Always on: full power everywhere, the surface included, whatever the zones.
    let on = dives_with(profile(vec![SensorUse::Zones {
        name: "GPCTD".into(),
        zones: vec![sampled],
        always_on: true,
    }]));
    let (r, records) = fly(&on);
    let steps = steps_of(&on, &records);
    let total_s: f64 = steps.iter().map(|s| s.dt_s).sum();
    let got = r.metrics.energy_used.payload_j;
    assert!((got - GPCTD_W * total_s).abs() < 1e-6 * got);
    assert!(
        steps
            .iter()
            .filter(|s| s.phase == Phase::Surface)
            .all(|s| (s.payload_j - GPCTD_W * s.dt_s).abs() < 1e-6)
    );
}

/// The shared seapayload.cfg's path and text, or `None` (with `SKIPPED` printed) when the shared
/// data is absent.
fn shared_cfg() -> Option<(PathBuf, String)> {
    let dir = common::shared_data_or_skip("the seapayload.cfg checks")?;
    let path = dir.join("seaexplorer/sea035-config/seapayload.cfg");
    match std::fs::read_to_string(&path) {
        Ok(text) => Some((path, text)),
        Err(e) => {
            common::skip_or_fail(&format!(
                "cannot read {}: {e}; the seapayload.cfg checks not run",
                path.display()
            ));
            None
        }
    }
}

#[test]
fn the_shared_seapayload_cfg_gives_its_used_slots_and_zones() {
    let Some((_, text)) = shared_cfg() else {
        return;
    };
    let (p, notes) = read_seapayload(&text, "seapayload.cfg").expect("seapayload.cfg reads");
    assert_eq!(p.name, "sea035 payload");
    assert!(p.altimeter && p.radio);
    // Slots J4, J5 and J7 are used; J6, J8 and J9 are not.
    let names: Vec<&str> = p.sensors.iter().map(|s| s.name()).collect();
    assert_eq!(names, ["AROD_FT", "FLBBCD", "GPCTD"]);
    for (s, warm_up_s) in p.sensors.iter().zip([7.0, 1.0, 1.0]) {
        let SensorUse::Zones {
            zones, always_on, ..
        } = s
        else {
            panic!("expected zones, got {s:?}");
        };
        // cfg.phaseswitch = 1; one zone to 750 m, phase 111, period 0, every yo.
        assert!(!always_on, "{s:?}");
        assert_eq!(
            zones,
            &[SensorZone {
                until_depth_m: 750.0,
                phases: vec!["descent".into(), "other".into(), "ascent".into()],
                period_s: 0.0,
                every_yos: 1,
                warm_up_s,
            }],
            "{}",
            s.name()
        );
    }
    let has = |needle: &str| notes.iter().any(|n| n.contains(needle));
    assert!(
        has("AROD_FT in [J4], FLBBCD in [J5], GPCTD in [J7]"),
        "{notes:?}"
    );
    for device in ["FLNTU", "METS", "MFL"] {
        assert!(
            has(&format!("device [{device}] is in no used slot")),
            "{device}: {notes:?}"
        );
    }
    assert!(
        has("cfg.Chl_DarkCounts") && has("cfg.intervalMeasurement"),
        "{notes:?}"
    );
    assert!(has("subdatalogger.period=30"), "{notes:?}");
    // It resolves against the vehicle (AROD_FT is the Rinko): the three sensors' power down to
    // 750 m in every phase, nothing deeper.
    let vehicle = SeaExplorer::default_config();
    let resolved = dives_with(p).validate(&vehicle, "seapayload.cfg").unwrap();
    let w: f64 = ["Rinko", "FLBBCD", "GPCTD"]
        .iter()
        .map(|n| vehicle.sensor(n).unwrap().power_w)
        .sum();
    let payload = &resolved.payloads[0];
    assert_eq!(payload.bands().len(), 2);
    for phase in Phase::ALL {
        assert!((payload.sensors_w_at(phase, 750.0) - w).abs() < 1e-12);
        assert_eq!(payload.sensors_w_at(phase, 751.0), 0.0);
    }
}

#[test]
fn the_shared_seapayload_cfg_costs_its_zones_in_flight() {
    let Some((_, text)) = shared_cfg() else {
        return;
    };
    let vehicle = SeaExplorer::default_config();
    let w: f64 = ["AROD_FT", "FLBBCD", "GPCTD"]
        .iter()
        .map(|n| vehicle.sensor(n).unwrap().power_w)
        .sum();
    // As it is: phase 111 to 750 m, so on a 300 m dive every step costs, at the surface too
    // ("other"; SEA035's own logs of mission 12 have payload samples in 116).
    let (p, _) = read_seapayload(&text, "seapayload.cfg").unwrap();
    let plan = dives_with(p);
    let (r, records) = fly(&plan);
    let steps = steps_of(&plan, &records);
    let total_s: f64 = steps.iter().map(|s| s.dt_s).sum();
    let got = r.metrics.energy_used.payload_j;
    assert!((got - w * total_s).abs() < 1e-6 * got, "{got} J");
    assert!(
        steps
            .iter()
            .filter(|s| s.phase == Phase::Surface)
            .all(|s| s.payload_j > 0.0)
    );
    // The same file with its zones cut to 100 m and going down and up only (phase 101): the
    // payload costs only underwater and above 100 m.
    let cut = text
        .replace("acq.1.depth = 750", "acq.1.depth = 100")
        .replace("acq.1.phase = 111", "acq.1.phase = 101");
    assert_ne!(cut, text);
    let (p, _) = read_seapayload(&cut, "seapayload.cfg (cut)").unwrap();
    let plan = dives_with(p);
    let (r, records) = fly(&plan);
    let steps = steps_of(&plan, &records);
    let above_s: f64 = steps
        .iter()
        .filter(|s| underwater(s.phase))
        .map(|s| time_above(s, 100.0))
        .sum();
    let got = r.metrics.energy_used.payload_j;
    assert!(
        (got - w * above_s).abs() < 0.02 * w * above_s,
        "{got:.1} J, expected {:.1} J",
        w * above_s
    );
    for s in &steps {
        if !underwater(s.phase) || s.from_m.min(s.to_m) > 100.5 {
            assert_eq!(s.payload_j, 0.0, "{:?} {}–{} m", s.phase, s.from_m, s.to_m);
        }
    }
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

/// A .msn (one 200 m profile, a waypoint off Toulon) and a payload file written for these
/// tests, in a temporary directory.
fn written_files(payload: &str) -> (tempfile::TempDir, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let msn = dir.path().join("trial.msn");
    std::fs::write(
        &msn,
        "msn.id=3\n[profiles]\np=saw(PU-20; PD+20; ZT10; ZB200; BU+250; BD-250)\n\n[path]\n\
         w=wp(x600.000, y4300.000);p;\n",
    )
    .unwrap();
    let cfg = dir.path().join("trial-payload.cfg");
    std::fs::write(&cfg, payload).unwrap();
    let path = |p: PathBuf| p.to_str().unwrap().to_string();
    (dir, path(msn), path(cfg))
}

const TRIAL_PAYLOAD: &str = "id=sea777\n[J1]\nused=yes\ndevice=GPCTD\n[J2]\nused=yes\n\
    device=AROD_FT\n[GPCTD]\ncfg.phaseswitch=1\nacq.1.depth=100\nacq.1.period=0\n\
    acq.1.phase=101\nacq.1.yo=1\n[AROD_FT]\ncfg.WarmUpPeriod=7\ncfg.phaseswitch=1\n\
    cfg.intervalMeasurement=4\nacq.1.depth=200\nacq.1.period=0\nacq.1.phase=111\nacq.1.yo=1\n";

fn payload_j(stdout: &str) -> f64 {
    let json: serde_json::Value = serde_json::from_str(stdout).expect("--json prints JSON only");
    json["metrics"]["energy_used"]["payload_j"]
        .as_f64()
        .unwrap_or_else(|| panic!("no payload energy in {json}"))
}

#[test]
fn the_cli_costs_a_payload_cfg_with_msn_plans_only() {
    let (_dir, msn, cfg) = written_files(TRIAL_PAYLOAD);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            msn.as_str(),
            "--currents",
            "none",
            "--bathymetry",
            "none",
            "--start",
            "42.98,5.97",
            "--start-time",
            "2024-05-01T08:00:00Z",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = glidepath(&args);
        (out.status.success(), text(&out.stdout), text(&out.stderr))
    };
    let (ok, stdout, stderr) = run(&[]);
    assert!(ok, "{stderr}");
    assert_eq!(
        payload_j(&stdout),
        0.0,
        "the default payload has no sensors"
    );
    let (ok, stdout, stderr) = run(&["--payload-cfg", &cfg]);
    assert!(ok, "{stderr}");
    assert!(payload_j(&stdout) > 0.0);
    // The reader's notes are printed, naming the file.
    assert!(
        stderr.contains(
            "trial-payload.cfg: payload 'sea777 payload': GPCTD in [J1], AROD_FT in [J2]"
        ),
        "{stderr}"
    );
    assert!(stderr.contains("cfg.intervalMeasurement"), "{stderr}");
    assert!(stderr.contains("payload 'sea777 payload'"), "{stderr}");
    // A bad line is named, with the file.
    let (_bad_dir, msn_b, bad) =
        written_files(&TRIAL_PAYLOAD.replace("acq.1.phase=101", "acq.1.phase=12"));
    let out = glidepath(&[
        "simulate",
        &msn_b,
        "--start",
        "42.98,5.97",
        "--payload-cfg",
        &bad,
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("trial-payload.cfg: line 12: acq.1.phase: '12' is not three 0/1 digits"),
        "{err}"
    );
    // A device the vehicle does not know is named with the payload file.
    let (_unknown_dir, msn_u, unknown) = written_files(&TRIAL_PAYLOAD.replace("AROD_FT", "SUNA_X"));
    let out = glidepath(&[
        "simulate",
        &msn_u,
        "--start",
        "42.98,5.97",
        "--payload-cfg",
        &unknown,
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("trial-payload.cfg: unknown sensor 'SUNA_X'") && err.contains("sensors[1]"),
        "{err}"
    );
    // A missing file.
    let out = glidepath(&[
        "simulate",
        &msn,
        "--start",
        "42.98,5.97",
        "--payload-cfg",
        "/nonexistent/seapayload.cfg",
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--payload-cfg: cannot read /nonexistent/seapayload.cfg"),
        "{}",
        text(&out.stderr)
    );
    // Refused with other plans, which carry their own payload profiles.
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/nice-calvi.toml");
    let out = glidepath(&["simulate", example, "--payload-cfg", &cfg]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("--payload-cfg is only for SeaExplorer .msn plans")
            && err.contains("payload profiles"),
        "{err}"
    );
}

#[test]
fn the_cli_flies_the_shared_msn_with_its_payload_cfg() {
    let Some((cfg, _)) = shared_cfg() else {
        return;
    };
    let msn = cfg.with_file_name("sea.msn");
    if !msn.is_file() {
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("CI=true but {} is missing", msn.display());
        }
        eprintln!("SKIPPED: no {}; the CLI check was not run", msn.display());
        return;
    }
    let out = glidepath(&[
        "simulate",
        msn.to_str().unwrap(),
        "--currents",
        "none",
        "--bathymetry",
        "none",
        "--start",
        "43.80,5.85",
        "--start-time",
        "2024-05-01T08:00:00Z",
        "--payload-cfg",
        cfg.to_str().unwrap(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", text(&out.stderr));
    assert!(stdout.contains("plan complete"), "{stdout}");
    assert!(
        stdout.contains("AROD_FT in [J4], FLBBCD in [J5], GPCTD in [J7]"),
        "{stdout}"
    );
    let payload_line = stdout
        .lines()
        .find(|l| l.contains("energy used: payload"))
        .unwrap_or_else(|| panic!("no payload energy in {stdout}"));
    assert!(
        !payload_line.trim_end().ends_with(" 0 Wh"),
        "{payload_line}"
    );
}
