//! Helpers shared by the integration tests: small plans built in code, and vehicles.
#![allow(dead_code)]

pub mod browser;
pub mod http;
pub mod real;
pub mod truths;

use glidepath::dive::TimeStep;
use glidepath::geo::{GeoPoint, destination};
use glidepath::mission::MissionPlan;
use glidepath::mission::plan::{
    CurrentCompensation, Limits, NavigationProfile, PayloadProfile, Segment, SensorUse, Waypoint,
    WaypointRef,
};
use glidepath::vehicle::seaexplorer::{DEFAULT_CONFIG_TOML, SeaExplorer, SeaExplorerConfig};

pub const ORIGIN: GeoPoint = GeoPoint::new(10.0, -30.0);

/// The shipped SeaExplorer with another turning radius.
pub fn seaexplorer_with_turning_radius(radius_m: f64) -> SeaExplorer {
    let mut c = SeaExplorerConfig::from_toml(DEFAULT_CONFIG_TOML, "built-in").unwrap();
    c.heading.turning_radius_m = radius_m;
    SeaExplorer::new(c)
}

pub fn profile(name: &str, z_bottom_m: f64, sr: u32) -> NavigationProfile {
    NavigationProfile {
        name: name.into(),
        vertical_speed_mps: Some(0.18),
        pitch_deg: Some(20.0),
        ascent_pitch_deg: None,
        descent_ballast_cc: None,
        ascent_ballast_cc: None,
        saw: None,
        z_top_m: Some(10.0),
        z_bottom_m: Some(z_bottom_m),
        z_surface_m: 10.0,
        yos_per_surfacing: sr,
        surface_time_s: 600.0,
        altimeter_safety_m: 30.0,
    }
}

pub fn payload(name: &str, sensors: &[&str]) -> PayloadProfile {
    PayloadProfile {
        name: name.into(),
        altimeter: true,
        radio: true,
        sensors: sensors
            .iter()
            .map(|s| SensorUse::Default(s.to_string()))
            .collect(),
    }
}

/// A one-segment plan from `ORIGIN` to a point `distance_m` away on `bearing_deg`.
pub fn transect(distance_m: f64, bearing_deg: f64, radius_m: f64) -> MissionPlan {
    let to = destination(ORIGIN, bearing_deg, distance_m);
    MissionPlan {
        name: "test transect".into(),
        start_time: "2024-03-01T00:00:00Z".parse().unwrap(),
        start: None,
        battery_pack: "li-ion-standard".into(),
        initial_charge_percent: 100.0,
        seed: 1,
        time_step: TimeStep::default(),
        position_update: Default::default(),
        current_compensation: CurrentCompensation {
            enabled: true,
            from_dive: 2,
            speed: Default::default(),
        },
        limits: Limits::default(),
        waypoints: vec![
            Waypoint {
                name: Some("A".into()),
                lat_deg: ORIGIN.lat_deg,
                lon_deg: ORIGIN.lon_deg,
                validation_distance_m: radius_m,
            },
            Waypoint {
                name: Some("B".into()),
                lat_deg: to.lat_deg,
                lon_deg: to.lon_deg,
                validation_distance_m: radius_m,
            },
        ],
        navigation_profiles: vec![profile("deep", 1000.0, 1)],
        payload_profiles: vec![payload("science", &["FLBBCD", "GPCTD", "Legato", "Rinko"])],
        segments: vec![Segment {
            from: WaypointRef::Name("A".into()),
            to: WaypointRef::Name("B".into()),
            navigation_profile: "deep".into(),
            payload_profile: "science".into(),
        }],
    }
}

pub fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Runs the `glidepath` binary from the crate root: (success, stdout, stderr).
pub fn glidepath(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The shared data directory (`../shared/data` or `$GLIDEPATH_SHARED_DATA`), or `None` after
/// printing that `what` was skipped. Under `CI=true` a skip fails: CI must run the real-data
/// checks.
pub fn shared_data_or_skip(what: &str) -> Option<std::path::PathBuf> {
    let dir = glidepath::io::shared_data_dir();
    if dir.is_none() {
        skip_or_fail(&format!(
            "no shared data directory (../shared/data or $GLIDEPATH_SHARED_DATA); {what} not run"
        ));
    }
    dir
}

/// Says a test was skipped and why; under `CI=true` fails instead.
pub fn skip_or_fail(message: &str) {
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "CI=true, so a skipped test fails: {message}"
    );
    eprintln!("SKIPPED: {message}");
}
