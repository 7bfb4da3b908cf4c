//! The internal model on real SeaExplorer missions (`../shared/data/seaexplorer`, or
//! `$GLIDEPATH_SHARED_DATA/seaexplorer`): every navigation and payload file read as the glider
//! sent it, fed to the model file by file, and every forecast checked against what the glider
//! really did next. Without the data the tests say so and pass (and fail under `CI=true`).
//!
//! The plans are what the pilot would have had: the glider's logged profile (ballasts,
//! pitches, depths) towards waypoints where its logs show it turned and where its mission
//! ended. `tests/service/real_replay.rs` replays the same files through the running service.

use glidepath::env::Current;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::geo::{GeoPoint, distance_m};
use glidepath::io::shared_data_dir;
use glidepath::mission::plan::{
    CurrentCompensation, Limits, NavigationProfile, PayloadProfile, SensorUse, Waypoint,
};
use glidepath::mission::{MissionPlan, ResolvedPlan};
use glidepath::supervision::{
    BuoyancyEstimate, EnergyReading, Fix, Forecast, ForecastInputs, ModelState, forecast,
};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::seaexplorer::formats::{
    LogKind, NavRecord, decode_log, log_name, parse_gli, parse_pld1_ctd,
};
use glidepath::vehicle::seaexplorer::telemetry::{
    NavigationCycle, navigation_cycle, payload_densities,
};
use glidepath::vehicle::telemetry::DensitySample;
use glidepath::vehicle::{Phase, Vehicle};
use std::path::{Path, PathBuf};

/// One cycle's files, read.
struct CycleFiles {
    cycle: u32,
    nav: Vec<NavRecord>,
    densities: Vec<DensitySample>,
}

fn read_mission(dir: &Path) -> Vec<CycleFiles> {
    let mut navs = std::collections::BTreeMap::new();
    let mut plds = std::collections::BTreeMap::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let Some(n) = log_name(&name) else { continue };
        let text = decode_log(&name, &std::fs::read(&path).unwrap()).unwrap();
        match n.kind {
            LogKind::Navigation => {
                navs.insert(n.cycle, parse_gli(&text, &name).unwrap());
            }
            LogKind::Payload => {
                plds.insert(
                    n.cycle,
                    payload_densities(&parse_pld1_ctd(&text, &name).unwrap()),
                );
            }
        }
    }
    navs.into_iter()
        .map(|(cycle, nav)| CycleFiles {
            cycle,
            nav,
            densities: plds.remove(&cycle).unwrap_or_default(),
        })
        .collect()
}

/// The mission's directory, or `None` (said) without the shared data; under `CI=true` a
/// missing directory fails.
fn data(mission: &str) -> Option<PathBuf> {
    match shared_data_dir() {
        Some(d) => Some(d.join("seaexplorer").join(mission)),
        None => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI=true but the shared data directory is missing"
            );
            eprintln!("SKIPPED: no shared data directory; real-mission replays not run");
            None
        }
    }
}

/// A plan as the pilot would have had it.
fn plan(
    name: &str,
    start: (f64, GeoPoint),
    waypoints: &[GeoPoint],
    radius_m: f64,
    saw: &str,
    sensors: &[&str],
) -> MissionPlan {
    MissionPlan {
        name: name.into(),
        start_time: chrono::DateTime::from_timestamp(start.0 as i64 - 60, 0).unwrap(),
        start: Some(start.1),
        battery_pack: "li-ion-standard".into(),
        initial_charge_percent: 95.0,
        seed: 1,
        time_step: Default::default(),
        position_update: Default::default(),
        current_compensation: CurrentCompensation::default(),
        limits: Limits {
            max_duration_days: 10.0,
            ..Limits::default()
        },
        waypoints: waypoints
            .iter()
            .enumerate()
            .map(|(i, p)| Waypoint {
                name: Some(format!("W{}", i + 1)),
                lat_deg: p.lat_deg,
                lon_deg: p.lon_deg,
                validation_distance_m: radius_m,
            })
            .collect(),
        navigation_profiles: vec![NavigationProfile {
            name: "logged".into(),
            vertical_speed_mps: None,
            pitch_deg: None,
            ascent_pitch_deg: None,
            descent_ballast_cc: None,
            ascent_ballast_cc: None,
            saw: Some(saw.into()),
            z_top_m: None,
            z_bottom_m: None,
            z_surface_m: 10.0,
            yos_per_surfacing: 1,
            surface_time_s: 600.0,
            altimeter_safety_m: 30.0,
        }],
        payload_profiles: vec![PayloadProfile {
            name: "science".into(),
            altimeter: true,
            radio: true,
            sensors: sensors
                .iter()
                .map(|s| SensorUse::Default(s.to_string()))
                .collect(),
        }],
        segments: Vec::new(),
    }
}

/// What each file showed: its fix (after dive `cycle − 1`), the arrival at the surface that
/// opens it, and its dive as logged.
struct Truth {
    cycles: Vec<(u32, NavigationCycle, Option<f64>)>,
}

impl Truth {
    fn new(files: &[CycleFiles], vehicle: &dyn Vehicle) -> Truth {
        Truth {
            cycles: files
                .iter()
                .map(|f| {
                    let arrival = f
                        .nav
                        .iter()
                        .find(|r| matches!(r.nav_state, 115 | 116))
                        .map(|r| r.time_s);
                    (
                        f.cycle,
                        navigation_cycle(&f.nav, f.cycle, &[], vehicle),
                        arrival,
                    )
                })
                .collect(),
        }
    }

    fn file(&self, cycle: u32) -> Option<&(u32, NavigationCycle, Option<f64>)> {
        self.cycles.iter().find(|(c, _, _)| *c == cycle)
    }

    /// Arrival at the surface after a dive (its next file's first surface sample).
    fn arrival_after(&self, dive: u32) -> Option<f64> {
        self.file(dive + 1).and_then(|(_, _, a)| *a)
    }

    fn fix_after(&self, dive: u32) -> Option<GeoPoint> {
        self.file(dive + 1)
            .and_then(|(_, c, _)| c.fix)
            .map(|f| f.position)
    }
}

/// One forecast and how it fared.
struct Scored {
    file: u32,
    surfacings: usize,
    forecast: Forecast,
    /// End error, s, and the real time remaining from the forecast's start.
    end_error_s: f64,
    remaining_s: f64,
    /// Next arrival at the surface, s late (+) or early (−).
    next_arrival_error_s: Option<f64>,
    /// Next surfacing against the next real fix, m.
    next_position_error_m: Option<f64>,
    /// The next dive's underwater time and vertical speeds, relative errors.
    yo_error: Option<f64>,
    descent_speed_error: Option<f64>,
    ascent_speed_error: Option<f64>,
}

/// Feeds the files to the model as the service does (fix, surfacing, dive, CTD) and scores
/// every forecast. `real_end` is the real arrival at the surface of the dive that ended the
/// plan.
fn replay(
    plan: &ResolvedPlan,
    vehicle: &SeaExplorer,
    files: &[CycleFiles],
    truth: &Truth,
    real_end: f64,
) -> Vec<Scored> {
    let still = UniformCurrent(Current::ZERO);
    let inputs = ForecastInputs {
        plan,
        vehicle,
        currents: &still,
        bathymetry: &DeepOcean,
    };
    let mut model = ModelState::default();
    model.assimilate(plan, &Fix::launch(plan));
    model = forecast(&inputs, &model).unwrap().model;
    let pack = vehicle.battery_pack(&plan.battery_pack).unwrap().clone();
    let mut out = Vec::new();
    for f in files {
        let densities: Vec<(f64, f64)> = f
            .densities
            .iter()
            .map(|d| (d.time_s, d.density_kg_m3))
            .collect();
        let c = navigation_cycle(&f.nav, f.cycle, &densities, vehicle);
        let Some(fix) = c.fix else { continue };
        let battery = c
            .voltage_v
            .and_then(|v| pack.charge_from_voltage(v))
            .map(|r| EnergyReading::from_charge(r.percent, r.sigma_percent, plan.battery_energy_j));
        model.assimilate(
            plan,
            &Fix {
                time_s: fix.time_s,
                position: fix.position,
                battery,
                dive: f.cycle.saturating_sub(1),
                segment: None,
                dead_reckoned: c.dead_reckoned_before_fix,
                glider_current: None,
                heading_deg: None,
            },
        );
        let priors = model.priors.buoyancy;
        let learned = model
            .buoyancy
            .get_or_insert_with(|| BuoyancyEstimate::new(priors));
        learned.add_surfacing(c.surface_time_s, c.surface_ballast_cc);
        learned.add_densities(&f.densities);
        if let Some(d) = c.dive.clone() {
            model.record_dive(d);
        }
        let fc = forecast(&inputs, &model).unwrap();
        model = fc.model.clone();
        let start = fc.from.time_s;
        let next_dive = fc.from.dive + 1;
        let next = fc.track.get(1);
        let real_next = truth.file(next_dive).and_then(|(_, c, _)| c.dive.as_ref());
        let relative = |model: Option<f64>, real: Option<f64>| match (model, real) {
            (Some(m), Some(r)) if r > 0.0 => Some((m - r) / r),
            _ => None,
        };
        let real_underwater = real_next
            .zip(truth.arrival_after(next_dive))
            .map(|(d, a)| a - d.start_s);
        let logged_speed = |phase: Phase| {
            real_next.and_then(|d| {
                let p: Vec<_> = d.phases.iter().filter(|p| p.phase == phase).collect();
                let (dz, dt) = p.iter().fold((0.0, 0.0), |(z, t), p| {
                    (z + p.depth_change_m.abs(), t + p.duration_s)
                });
                (dt > 0.0).then(|| dz / dt)
            })
        };
        out.push(Scored {
            file: f.cycle,
            surfacings: out.len() + 1,
            end_error_s: fc.track.last().unwrap()[0] - real_end,
            remaining_s: real_end - start,
            next_arrival_error_s: next
                .zip(truth.arrival_after(next_dive))
                .map(|(n, r)| n[0] - r),
            next_position_error_m: next
                .zip(truth.fix_after(next_dive))
                .map(|(n, p)| distance_m(GeoPoint::new(n[1], n[2]), p)),
            yo_error: relative(fc.next_dive.map(|d| d.underwater_s), real_underwater),
            descent_speed_error: relative(
                fc.next_dive.and_then(|d| d.descent_mps),
                logged_speed(Phase::Descent),
            ),
            ascent_speed_error: relative(
                fc.next_dive.and_then(|d| d.ascent_mps),
                logged_speed(Phase::Ascent),
            ),
            forecast: fc,
        });
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    glidepath::stats::median(&mut v)
}

/// The table the README shows: the forecast's errors against the surfacings received.
fn print_table(mission: &str, scored: &[Scored]) {
    eprintln!("\n{mission}");
    eprintln!(
        "| surfacings | file | end error | of remaining | next arrival | next position | next yo | factor |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for s in scored {
        let f = &s.forecast;
        eprintln!(
            "| {} | {} | {:+.0} min | {} | {} | {} | {} | {:.2} ± {:.2} |",
            s.surfacings,
            s.file,
            s.end_error_s / 60.0,
            if s.remaining_s > 600.0 {
                format!("{:+.1} %", 100.0 * s.end_error_s / s.remaining_s)
            } else {
                "(at the end)".into()
            },
            s.next_arrival_error_s
                .map_or("–".into(), |e| format!("{:+.0} s", e)),
            s.next_position_error_m
                .map_or("–".into(), |e| format!("{:.2} km", e / 1000.0)),
            s.yo_error
                .map_or("–".into(), |e| format!("{:+.1} %", 100.0 * e)),
            f.energy_factor,
            f.energy_factor_sigma.unwrap_or(0.0),
        );
    }
}

/// The targets every real replay is held to.
fn check_common(mission: &str, scored: &[Scored]) {
    let mut sigma = f64::INFINITY;
    for s in scored {
        let f = &s.forecast;
        assert!(
            (0.5..=2.0).contains(&f.energy_factor),
            "{mission} file {}: consumption factor {}",
            s.file,
            f.energy_factor
        );
        let sg = f.energy_factor_sigma.unwrap();
        assert!(sg <= sigma + 1e-12, "{mission} file {}: sigma grew", s.file);
        sigma = sg;
        assert!(
            f.end.plan_complete,
            "{mission} file {}: the forecast stops with `{}`, which the real glider did not meet",
            s.file, f.end.stop_reason
        );
        assert!(
            f.warnings
                .iter()
                .all(|w| !matches!(w.code.as_str(), "waypoint_unreachable" | "battery_empty")),
            "{mission} file {}: {:?}",
            s.file,
            f.warnings
        );
    }
}

#[test]
fn sea035_mission_12_forecasts_hold() {
    let Some(dir) = data("sea035-m12-realtime") else {
        return;
    };
    let files = read_mission(&dir);
    let vehicle = SeaExplorer::default_config();
    let truth = Truth::new(&files, &vehicle);
    let fix_in = |file: u32| truth.file(file).and_then(|(_, c, _)| c.fix).unwrap();
    // From the fix after dive 35, west to where it turned after dive 41, then south-east to
    // where its mission ended after dive 47 (it then waited at the surface to be recovered).
    let start = fix_in(36);
    let p = plan(
        "SEA035 M12 replay",
        (start.time_s, start.position),
        &[fix_in(42).position, fix_in(48).position],
        2500.0,
        "saw(PU+20; PD-18; ZT10; ZB700; BU+150; BD-500)",
        &["GPCTD", "FLBBCD", "Rinko"],
    );
    let resolved = p.validate(&vehicle, "replay").unwrap();
    let real_end = truth.arrival_after(47).unwrap();
    let scored = replay(&resolved, &vehicle, &files, &truth, real_end);
    print_table("SEA035 M12", &scored);
    check_common("SEA035", &scored);
    // From the 10th surfacing on: the end within 3 % of the remaining time (median), never
    // worse than 15 % or an hour.
    let late: Vec<&Scored> = scored
        .iter()
        .filter(|s| s.surfacings >= 10 && s.remaining_s > 600.0)
        .collect();
    assert!(late.len() >= 2, "{} late forecasts", late.len());
    let rel: Vec<f64> = late
        .iter()
        .map(|s| (s.end_error_s / s.remaining_s).abs())
        .collect();
    assert!(median(rel.clone()) <= 0.03, "median end error {rel:?}");
    for s in &late {
        assert!(
            s.end_error_s.abs() <= (0.15 * s.remaining_s).max(3600.0),
            "file {}: end {:+.0} s of {:.0} s",
            s.file,
            s.end_error_s,
            s.remaining_s
        );
    }
    // With the trim and glides learned from five dives on: the yo within 2 %, the vertical
    // speeds within 5 % (medians over the dives that followed).
    let learned: Vec<&Scored> = scored.iter().filter(|s| s.surfacings >= 5).collect();
    let yo: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.yo_error)
        .map(f64::abs)
        .collect();
    let down: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.descent_speed_error)
        .map(f64::abs)
        .collect();
    let up: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.ascent_speed_error)
        .map(f64::abs)
        .collect();
    eprintln!("yo errors {yo:?}\ndescent {down:?}\nascent {up:?}");
    assert!(yo.len() >= 5 && median(yo.clone()) <= 0.02, "{yo:?}");
    assert!(median(down.clone()) <= 0.05 && median(up.clone()) <= 0.05);
    // The trim it learned is the one the calibration of this glider's logs found (+144 cc).
    let fit = scored.last().unwrap().forecast.buoyancy.unwrap();
    assert!(
        (110.0..180.0).contains(&fit.terms.trim_cc),
        "{:?}",
        fit.terms
    );
}

#[test]
fn sea046_mission_45_forecasts_hold() {
    let Some(dir) = data("sea046-m45-delayed") else {
        return;
    };
    let files = read_mission(&dir);
    let vehicle = SeaExplorer::default_config();
    let truth = Truth::new(&files, &vehicle);
    // Its first file holds no fix: the plan starts at the fix after dive 10 and goes to the
    // last one, after dive 13 (the shallow yos cover about half a kilometre each).
    let fix_in = |file: u32| truth.file(file).and_then(|(_, c, _)| c.fix).unwrap();
    assert!(truth.file(10).unwrap().1.fix.is_none());
    let start = fix_in(11);
    let p = plan(
        "SEA046 M45 replay",
        (start.time_s, start.position),
        &[fix_in(14).position],
        250.0,
        "saw(PU+18; PD-20; ZT10; ZB135; BU+150; BD-250)",
        &["GPCTD", "FLBBCD", "Rinko"],
    );
    let resolved = p.validate(&vehicle, "replay").unwrap();
    let real_end = truth.arrival_after(13).unwrap();
    let scored = replay(&resolved, &vehicle, &files, &truth, real_end);
    print_table("SEA046 M45", &scored);
    assert_eq!(scored.len(), 4, "four files carry a fix");
    check_common("SEA046", &scored);
    // Shallow yos: the next arrival within 5 % of the 45-minute cycle once a dive is logged.
    for s in scored.iter().skip(1) {
        if let Some(e) = s.next_arrival_error_s {
            assert!(
                e.abs() < 0.05 * 2700.0,
                "file {}: next arrival {e:+.0} s",
                s.file
            );
        }
    }
}
