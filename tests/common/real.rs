//! Real SeaExplorer missions for the tests: the shared files read as the glider sent them,
//! what really happened in them, and the plans a pilot would have had for them.
#![allow(dead_code)]

use glidepath::geo::GeoPoint;
use glidepath::mission::MissionPlan;
use glidepath::mission::plan::{
    CurrentCompensation, Limits, NavigationProfile, PayloadProfile, SensorUse, Waypoint,
};
use glidepath::vehicle::Vehicle;
use glidepath::vehicle::seaexplorer::formats::{
    LogKind, NavRecord, decode_log, log_name, parse_gli, parse_pld1_ctd,
};
use glidepath::vehicle::seaexplorer::telemetry::{
    NavigationCycle, navigation_cycle, payload_densities,
};
use glidepath::vehicle::telemetry::DensitySample;
use std::path::{Path, PathBuf};

/// One cycle's files, read.
pub struct CycleFiles {
    pub cycle: u32,
    pub nav: Vec<NavRecord>,
    pub densities: Vec<DensitySample>,
    /// The files' names and bytes as the glider sent them.
    pub raw: Vec<(String, Vec<u8>)>,
}

pub fn read_mission(dir: &Path) -> Vec<CycleFiles> {
    let mut navs = std::collections::BTreeMap::new();
    let mut plds = std::collections::BTreeMap::new();
    let mut raw: std::collections::BTreeMap<u32, Vec<(String, Vec<u8>)>> = Default::default();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let Some(n) = log_name(&name) else { continue };
        let bytes = std::fs::read(&path).unwrap();
        let text = decode_log(&name, &bytes).unwrap();
        raw.entry(n.cycle).or_default().push((name.clone(), bytes));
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
        .map(|(cycle, nav)| {
            let mut files = raw.remove(&cycle).unwrap_or_default();
            // The navigation file first, as the glider sends them.
            files.sort_by_key(|(n, _)| !n.contains(".gli."));
            CycleFiles {
                cycle,
                nav,
                densities: plds.remove(&cycle).unwrap_or_default(),
                raw: files,
            }
        })
        .collect()
}

/// The mission's directory, or `None` (said) without the shared data; under `CI=true` a
/// missing directory fails.
pub fn data(mission: &str) -> Option<PathBuf> {
    super::shared_data_or_skip("real-mission replays").map(|d| d.join("seaexplorer").join(mission))
}

/// A plan as the pilot would have had it.
pub fn plan(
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
pub struct Truth {
    pub cycles: Vec<(u32, NavigationCycle, Option<f64>)>,
}

impl Truth {
    pub fn new(files: &[CycleFiles], vehicle: &dyn Vehicle) -> Truth {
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

    pub fn file(&self, cycle: u32) -> Option<&(u32, NavigationCycle, Option<f64>)> {
        self.cycles.iter().find(|(c, _, _)| *c == cycle)
    }

    /// Arrival at the surface after a dive (its next file's first surface sample).
    pub fn arrival_after(&self, dive: u32) -> Option<f64> {
        self.file(dive + 1).and_then(|(_, _, a)| *a)
    }

    pub fn fix_after(&self, dive: u32) -> Option<GeoPoint> {
        self.file(dive + 1)
            .and_then(|(_, c, _)| c.fix)
            .map(|f| f.position)
    }

    /// The fix a file carries (after dive `cycle − 1`).
    pub fn fix_in(&self, cycle: u32) -> glidepath::vehicle::seaexplorer::telemetry::GpsFix {
        self.file(cycle).and_then(|(_, c, _)| c.fix).unwrap()
    }
}

/// A real mission, its plan, and when the plan really ended.
pub struct RealMission {
    pub name: &'static str,
    pub files: Vec<CycleFiles>,
    pub truth: Truth,
    pub plan: MissionPlan,
    /// Arrival at the surface after the dive that ended the plan, Unix s.
    pub real_end_s: f64,
}

/// SEA035 mission 12: from the fix after dive 35, west to where it turned after dive 41, then
/// south-east to where its mission ended after dive 47 (it then waited at the surface to be
/// recovered). 700 m yos at −500/+150 cc.
pub fn sea035(vehicle: &dyn Vehicle) -> Option<RealMission> {
    let files = read_mission(&data("sea035-m12-realtime")?);
    let truth = Truth::new(&files, vehicle);
    let start = truth.fix_in(36);
    let plan = plan(
        "SEA035 M12 replay",
        (start.time_s, start.position),
        &[truth.fix_in(42).position, truth.fix_in(48).position],
        2500.0,
        "saw(PU+20; PD-18; ZT10; ZB700; BU+150; BD-500)",
        &["GPCTD", "FLBBCD", "Rinko"],
    );
    let real_end_s = truth.arrival_after(47).unwrap();
    Some(RealMission {
        name: "SEA035 M12",
        files,
        truth,
        plan,
        real_end_s,
    })
}

/// SEA046 mission 45: its first file holds no fix, so the plan starts at the fix after dive
/// 10 and goes to the last one, after dive 13 (shallow yos of about half a kilometre).
pub fn sea046(vehicle: &dyn Vehicle) -> Option<RealMission> {
    let files = read_mission(&data("sea046-m45-delayed")?);
    let truth = Truth::new(&files, vehicle);
    assert!(truth.file(10).unwrap().1.fix.is_none());
    let start = truth.fix_in(11);
    let plan = plan(
        "SEA046 M45 replay",
        (start.time_s, start.position),
        &[truth.fix_in(14).position],
        250.0,
        "saw(PU+18; PD-20; ZT10; ZB135; BU+150; BD-250)",
        &["GPCTD", "FLBBCD", "Rinko"],
    );
    let real_end_s = truth.arrival_after(13).unwrap();
    Some(RealMission {
        name: "SEA046 M45",
        files,
        truth,
        plan,
        real_end_s,
    })
}
