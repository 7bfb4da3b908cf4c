//! The plan file's schema: the serde types a pilot writes (TOML or JSON), their defaults, and
//! nothing else. What the values must be is checked in `rules`, and what they become in
//! `resolved`; the sensors of a payload profile, with their own forms, are in `sensors`.

use super::SensorUse;
use crate::dive::TimeStep;
use crate::geo::{GeoPoint, PositionUpdate};
use chrono::{DateTime, Utc};
use serde::{Deserialize, Serialize};

/// A mission plan, as written by a pilot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionPlan {
    pub name: String,
    /// Launch time (RFC 3339, UTC).
    pub start_time: DateTime<Utc>,
    /// Launch position; defaults to the first segment's `from` waypoint. Needed when a segment
    /// flies `from = "start"`, and when the plan has no segments and fewer than two waypoints.
    #[serde(default)]
    pub start: Option<GeoPoint>,
    /// Name of a battery pack of the vehicle configuration.
    pub battery_pack: String,
    /// Charge at launch, percent of the pack.
    #[serde(default = "default_charge")]
    pub initial_charge_percent: f64,
    /// Seed of the random surface headings.
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub time_step: TimeStep,
    /// How steps move positions on the ellipsoid: `local-radii` (default) or `geodesic`.
    #[serde(default)]
    pub position_update: PositionUpdate,
    #[serde(default)]
    pub current_compensation: CurrentCompensation,
    #[serde(default)]
    pub limits: Limits,
    pub waypoints: Vec<Waypoint>,
    pub navigation_profiles: Vec<NavigationProfile>,
    pub payload_profiles: Vec<PayloadProfile>,
    /// The legs, in order. Without any, the plan flies from `start` through every waypoint in
    /// order (or, with no `start`, from the first waypoint through the others) with its only
    /// navigation and payload profiles: see [`MissionPlan::segments_to_fly`].
    #[serde(default)]
    pub segments: Vec<Segment>,
}

/// The reserved waypoint name of the launch position (`start`): a segment may fly
/// `from = "start"`, and no waypoint may be called so.
pub const START_WAYPOINT: &str = "start";

fn default_charge() -> f64 {
    100.0
}

/// `[lat, lon, validation distance]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    #[serde(default)]
    pub name: Option<String>,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// The waypoint is hit when the real track comes this close, m.
    pub validation_distance_m: f64,
}

impl Waypoint {
    pub fn position(&self) -> GeoPoint {
        GeoPoint::new(self.lat_deg, self.lon_deg)
    }
}

/// `[Vz, pitch, z_top, z_bottom, z_surface, sr, t_surface]`, or a SeaExplorer `saw(...)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavigationProfile {
    pub name: String,
    /// Target vertical speed, m/s (or give the ballast volumes instead).
    #[serde(default)]
    pub vertical_speed_mps: Option<f64>,
    /// Target pitch magnitude, degrees, both ways unless `ascent_pitch_deg` is given.
    #[serde(default)]
    pub pitch_deg: Option<f64>,
    #[serde(default)]
    pub ascent_pitch_deg: Option<f64>,
    /// Ballast commands instead of a vertical speed, cc (dive negative, climb positive).
    #[serde(default)]
    pub descent_ballast_cc: Option<f64>,
    #[serde(default)]
    pub ascent_ballast_cc: Option<f64>,
    /// A SeaExplorer profile, e.g. `saw(PU-20; PD+20; ZT10; ZB1000; BU+200; BD-250)`, which sets
    /// the pitches, turn-around depths and ballasts.
    #[serde(default)]
    pub saw: Option<String>,
    /// Minimum immersion: the top turn-around between yos, m.
    #[serde(default)]
    pub z_top_m: Option<f64>,
    /// Maximum immersion: the bottom turn-around, m.
    #[serde(default)]
    pub z_bottom_m: Option<f64>,
    /// Depth at which surfacing (115) starts, m.
    #[serde(default = "default_z_surface")]
    pub z_surface_m: f64,
    /// Yos per surfacing (sr).
    #[serde(default = "default_sr")]
    pub yos_per_surfacing: u32,
    /// Time at the surface (116), s.
    #[serde(default = "default_surface_time")]
    pub surface_time_s: f64,
    /// Altitude above the seabed at which the altimeter turns the glider, m.
    #[serde(default = "default_altimeter_safety")]
    pub altimeter_safety_m: f64,
}

fn default_z_surface() -> f64 {
    10.0
}
fn default_sr() -> u32 {
    1
}
fn default_surface_time() -> f64 {
    // The SEA046 logs show about 5.4 min at the surface; SEA035 about 14.5 min.
    600.0
}
fn default_altimeter_safety() -> f64 {
    // sea.msn: msn.inflection.altitude=30
    30.0
}

/// Which devices are on, and in which phases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadProfile {
    pub name: String,
    #[serde(default = "yes")]
    pub altimeter: bool,
    #[serde(default = "yes")]
    pub radio: bool,
    #[serde(default)]
    pub sensors: Vec<SensorUse>,
}

fn yes() -> bool {
    true
}

/// A leg of the plan: from one waypoint (or, for the first, the launch position `"start"`) to
/// another with a flight and a payload profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    pub from: WaypointRef,
    pub to: WaypointRef,
    pub navigation_profile: String,
    pub payload_profile: String,
}

/// A waypoint by name or by index (0-based) in `waypoints`; the name `"start"` is the plan's
/// launch position (only as the first segment's `from`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum WaypointRef {
    Index(usize),
    Name(String),
}

impl std::fmt::Display for WaypointRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WaypointRef::Index(i) => write!(f, "#{i}"),
            WaypointRef::Name(n) => write!(f, "'{n}'"),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentCompensation {
    pub enabled: bool,
    /// First dive (1-based) whose heading is corrected.
    #[serde(default = "default_from_dive")]
    pub from_dive: u32,
    /// The speed through water the correction divides by: `glide` (default) or `cycle-mean`.
    #[serde(default)]
    pub speed: CompensationSpeed,
}

/// Which speed through water the heading correction `ΔH = asin(Vc sin β / V)` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CompensationSpeed {
    /// The glide's horizontal speed, as the reference design and a glider's own steering
    /// compute it: the glider holds its track while it glides and drifts while at the surface.
    #[default]
    Glide,
    /// The mean speed through water over the whole cycle, surface time and inflections
    /// included: the time-optimal constant heading in a uniform current, holding the track
    /// over the whole cycle (a larger correction).
    CycleMean,
}

fn default_from_dive() -> u32 {
    2
}

impl Default for CurrentCompensation {
    fn default() -> Self {
        Self {
            enabled: true,
            from_dive: default_from_dive(),
            speed: CompensationSpeed::default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    #[serde(default = "default_max_days")]
    pub max_duration_days: f64,
    /// Below this charge a glider is at risk of being lost.
    #[serde(default = "default_critical")]
    pub critical_battery_percent: f64,
    /// Stop at the critical level (true), or fly on to see where the plan would end (false).
    #[serde(default = "yes")]
    pub stop_at_critical_battery: bool,
    /// Cycles in a row whose heading correction has no solution before the waypoint is
    /// declared unreachable.
    #[serde(default = "default_unreachable")]
    pub unreachable_after_cycles: u32,
}

fn default_max_days() -> f64 {
    120.0
}
fn default_critical() -> f64 {
    15.0
}
fn default_unreachable() -> u32 {
    3
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_duration_days: default_max_days(),
            critical_battery_percent: default_critical(),
            stop_at_critical_battery: true,
            unreachable_after_cycles: default_unreachable(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn omitted_keys_take_the_same_defaults_as_the_default_values() {
        let limits: Limits = serde_json::from_str("{}").unwrap();
        assert_eq!(limits, Limits::default());
        let compensation: CurrentCompensation =
            serde_json::from_str(r#"{ "enabled": true }"#).unwrap();
        assert_eq!(compensation, CurrentCompensation::default());
        let profile: NavigationProfile = serde_json::from_str(r#"{ "name": "p" }"#).unwrap();
        assert_eq!(
            (
                profile.z_surface_m,
                profile.yos_per_surfacing,
                profile.surface_time_s,
                profile.altimeter_safety_m
            ),
            (10.0, 1, 600.0, 30.0)
        );
        let payload: PayloadProfile = serde_json::from_str(r#"{ "name": "p" }"#).unwrap();
        assert!(payload.altimeter && payload.radio && payload.sensors.is_empty());
    }

    #[test]
    fn waypoints_are_referred_to_by_index_or_name() {
        let refs: Vec<WaypointRef> = serde_json::from_str(r#"[0, "Calvi"]"#).unwrap();
        assert_eq!(
            refs,
            [WaypointRef::Index(0), WaypointRef::Name("Calvi".into())]
        );
        assert_eq!(refs[0].to_string(), "#0");
        assert_eq!(refs[1].to_string(), "'Calvi'");
    }
}
