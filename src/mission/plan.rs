//! The mission plan: waypoints, flight and payload profiles, segments, battery and options.
//!
//! One schema, read from TOML or JSON (`examples/` has both). Parsing checks the shape;
//! [`MissionPlan::validate`] checks the meaning against a vehicle (every reference resolves,
//! every profile has a steady glide, the segments chain) and names the field that is wrong.
//!
//! A plan may start from its launch position rather than from a waypoint, so a single waypoint
//! ("go there") is a whole plan: a segment may say `from = "start"` (a reserved name meaning
//! the plan's `start`), and a plan without `segments` flies from its `start` through every
//! waypoint in order with its only navigation and payload profiles. Both are handled in
//! resolution: the [`ResolvedPlan`] then carries the launch position as one more waypoint at
//! the end of its lists, named `start`, so a [`ResolvedSegment`] is still a pair of indices.

use crate::dive::{CyclePlan, PayloadPower, TimeStep};
use crate::env::density::WaterDensity;
use crate::geo::{GeoPoint, PositionUpdate};
use crate::vehicle::{ActivePhases, GlideDirection, GlideLaw, Phase, Vehicle, VerticalTarget};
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

/// Launch years a plan may give: gliders have flown since the 1990s, and a plan for after 2100
/// (or the year 1) is a typo or an attack, not a mission; the bound keeps every time the
/// mission computes far inside what the date types hold.
pub const START_YEARS: std::ops::RangeInclusive<i32> = 1990..=2100;

/// The largest validation distance, m: a waypoint "hit" from 100 km away is no waypoint (the
/// usual radius is 0.5 to 5 km), and distances beyond it overflow nothing but mean nothing.
pub const MAX_VALIDATION_DISTANCE_M: f64 = 100_000.0;

/// Longest name of a plan, characters (waypoint and profile names too).
pub const MAX_PLAN_NAME_CHARS: usize = 200;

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

/// A sensor of the vehicle's catalogue (by name or alias), used in one of three forms:
///
/// - its name alone, `"GPCTD"`: on in its default phases, at full power;
/// - `{ name, phases = ["descent", "ascent", "surface"] }`: on in the phase groups listed, at
///   full power, at every depth;
/// - `{ name, zones = [...], always_on = false }`: on in depth zones, each with its phases,
///   sampling period, yo rate and warm-up (a SeaExplorer `seapayload.cfg` acquisition schedule;
///   see [`SensorZone`] for how it is costed). With `always_on` (the payload file's
///   `cfg.phaseswitch = 0`) the sensor stays powered everywhere, surface included, and costs its
///   full power whatever its zones say.
///
/// The forms are told apart by their keys (an untagged shape); a table with other keys, or with
/// both `phases` and `zones`, is refused naming the sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SensorUse {
    Default(String),
    Phases {
        name: String,
        phases: Vec<String>,
    },
    Zones {
        name: String,
        zones: Vec<SensorZone>,
        always_on: bool,
    },
}

impl SensorUse {
    pub fn name(&self) -> &str {
        match self {
            SensorUse::Default(n)
            | SensorUse::Phases { name: n, .. }
            | SensorUse::Zones { name: n, .. } => n,
        }
    }
}

/// One acquisition zone of a sensor: from the previous zone's `until_depth_m` (the surface for
/// the first zone; exclusive) down to its own (inclusive), acquiring in the phases listed.
///
/// Phases are those of a SeaExplorer payload file's `acq.N.phase` digits (going down / other /
/// going up), on the navigation states:
///
/// - `descent`: 110 and 100 (the inflection at the top of a dive already sinks);
/// - `ascent`: 118, 117 and 115 (the bottom inflection starts the climb, and surfacing climbs);
/// - `other`: 116, at the surface: the only state that neither goes down nor up. The
///   inflections are not "other": each one ends a glide by starting the next, so each goes with
///   the direction it turns to, as the plan's `phases` groups take them (SEA035's mission 12
///   logs, with `acq.1.phase = 111`, show its sensors sampling at the surface in 116, which only
///   "other" can ask for).
///
/// Cost, at each depth and phase the zone acquires in: `power_w × duty / every_yos`, where the
/// duty is 1 for a continuous sensor (`period_s = 0`, as fast as it can) and, for a sampled one,
/// `min(1, (warm_up_s + 1 s) / period_s)`: an estimate that each sample keeps the sensor on for
/// its warm-up plus one second of measuring, and that it is off in between. `every_yos = N`
/// acquires one yo in N, costed as its average, `1/N` of every yo. Outside every zone (and in a
/// zone's other phases) the sensor costs nothing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorZone {
    /// The zone's deepest depth, m: deeper than the previous zone's.
    pub until_depth_m: f64,
    /// `descent`, `ascent` and/or `other` (empty: the zone does not acquire).
    pub phases: Vec<String>,
    /// Time between samples, s; 0 (the default) for as fast as the sensor goes.
    #[serde(default)]
    pub period_s: f64,
    /// Acquire every N yos (1, the default: every yo).
    #[serde(default = "one_yo")]
    pub every_yos: u32,
    /// Time the sensor is on before each sample, s (0 by default); counts for sampled sensors.
    #[serde(default)]
    pub warm_up_s: f64,
}

fn one_yo() -> u32 {
    1
}

/// Largest `period_s`, `warm_up_s` (a day) and `every_yos` a zone may give.
const MAX_ZONE_PERIOD_S: f64 = 86_400.0;
const MAX_EVERY_YOS: u32 = 1000;

impl SensorZone {
    /// The fraction of full power the zone costs while it acquires: the duty cycle divided by
    /// `every_yos` (see [`SensorZone`]). For a checked zone, in [0, 1].
    pub fn duty(&self) -> f64 {
        let duty = if self.period_s == 0.0 {
            1.0
        } else {
            ((self.warm_up_s + 1.0) / self.period_s).min(1.0)
        };
        duty / f64::from(self.every_yos.max(1))
    }

    /// The phase groups of `phases`; an unknown name is an error naming its index.
    fn active_phases(&self) -> Result<ActivePhases, (String, String)> {
        let mut active = ActivePhases::NONE;
        for (m, name) in self.phases.iter().enumerate() {
            match name.to_ascii_lowercase().as_str() {
                "descent" => active.descent = true,
                "ascent" => active.ascent = true,
                "other" => active.surface = true,
                _ => {
                    return Err((
                        format!("phases[{m}]"),
                        format!(
                            "unknown zone phase '{name}': use descent (110, 100), ascent (118, \
                             117, 115) or other (116, at the surface)"
                        ),
                    ));
                }
            }
        }
        Ok(active)
    }

    /// Checks the numbers; `previous_m` is the previous zone's limit (0 for the first).
    fn check(&self, previous_m: f64) -> Result<ActivePhases, (String, String)> {
        let f = |field: &str, message: String| (field.to_string(), message);
        let d = self.until_depth_m;
        if !(d.is_finite() && d > previous_m) {
            return Err(f(
                "until_depth_m",
                if previous_m > 0.0 {
                    format!(
                        "must be deeper than the previous zone's {previous_m} m (each zone starts \
                         where the previous one ends), got {d}"
                    )
                } else {
                    format!("must be a depth below the surface, m, got {d}")
                },
            ));
        }
        if !(self.period_s.is_finite() && (0.0..=MAX_ZONE_PERIOD_S).contains(&self.period_s)) {
            return Err(f(
                "period_s",
                format!(
                    "must be 0 (as fast as possible) to {MAX_ZONE_PERIOD_S} s, got {}",
                    self.period_s
                ),
            ));
        }
        if !(1..=MAX_EVERY_YOS).contains(&self.every_yos) {
            return Err(f(
                "every_yos",
                format!("must be 1 to {MAX_EVERY_YOS}, got {}", self.every_yos),
            ));
        }
        if !(self.warm_up_s.is_finite() && (0.0..=MAX_ZONE_PERIOD_S).contains(&self.warm_up_s)) {
            return Err(f(
                "warm_up_s",
                format!("must be 0 to {MAX_ZONE_PERIOD_S} s, got {}", self.warm_up_s),
            ));
        }
        self.active_phases()
    }
}

/// The keys a sensor table may hold, before the form is chosen.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorTable {
    name: String,
    #[serde(default)]
    phases: Option<Vec<String>>,
    #[serde(default)]
    zones: Option<Vec<SensorZone>>,
    #[serde(default)]
    always_on: Option<bool>,
}

impl SensorTable {
    fn into_use(self) -> Result<SensorUse, String> {
        let name = self.name;
        match (self.phases, self.zones, self.always_on) {
            (Some(phases), None, None) => Ok(SensorUse::Phases { name, phases }),
            (None, Some(zones), always_on) => Ok(SensorUse::Zones {
                name,
                zones,
                always_on: always_on.unwrap_or(false),
            }),
            (Some(_), Some(_), _) => Err(format!(
                "sensor '{name}': give either phases (on at full power in those phases) or \
                 zones (depth zones with their phases), not both"
            )),
            (Some(_), None, Some(_)) => Err(format!(
                "sensor '{name}': always_on goes with zones = [...], not with phases"
            )),
            (None, None, _) => Err(format!(
                "sensor '{name}': give phases = [...] (the phases it is on in) or zones = [...] \
                 (depth zones), or write the name alone for its default phases"
            )),
        }
    }
}

impl<'de> Deserialize<'de> for SensorUse {
    /// A string or a table, told apart by hand rather than by serde's untagged matching, so
    /// that a wrong key or number inside a table is reported at its own path.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Form;
        impl<'de> serde::de::Visitor<'de> for Form {
            type Value = SensorUse;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "a sensor name, { name, phases = [...] } or { name, zones = [...], always_on }",
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<SensorUse, E> {
                Ok(SensorUse::Default(v.to_owned()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<SensorUse, A::Error> {
                let table =
                    SensorTable::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                table.into_use().map_err(serde::de::Error::custom)
            }
        }
        deserializer.deserialize_any(Form)
    }
}

/// A payload profile's sensors resolved against a vehicle into power by phase and depth band.
/// Errors are `(field under the profile, message)`.
fn resolve_payload(
    p: &PayloadProfile,
    vehicle: &dyn Vehicle,
) -> Result<PayloadPower, (String, String)> {
    /// One sensor's watts per phase in each of its zones, and beyond the last.
    struct Schedule {
        zones: Vec<(f64, [f64; 6])>,
        beyond_w: [f64; 6],
    }
    let watts = |phases: ActivePhases, w: f64| -> [f64; 6] {
        let mut out = [0.0; 6];
        for (k, &phase) in Phase::ALL.iter().enumerate() {
            if phases.contains(phase) {
                out[k] = w;
            }
        }
        out
    };
    let mut schedules = Vec::with_capacity(p.sensors.len());
    for (j, s) in p.sensors.iter().enumerate() {
        let field = |rest: &str| format!("sensors[{j}]{rest}");
        let sensor = vehicle.sensor(s.name()).ok_or_else(|| {
            (
                field(""),
                format!(
                    "unknown sensor '{}'; the vehicle configuration lists {}",
                    s.name(),
                    vehicle
                        .sensors()
                        .iter()
                        .map(|s| s.label())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        let schedule = match s {
            SensorUse::Default(_) => Schedule {
                zones: Vec::new(),
                beyond_w: watts(sensor.default_phases, sensor.power_w),
            },
            SensorUse::Phases { phases, .. } => Schedule {
                zones: Vec::new(),
                beyond_w: watts(
                    ActivePhases::from_names(phases).map_err(|m| (field(""), m))?,
                    sensor.power_w,
                ),
            },
            SensorUse::Zones {
                zones, always_on, ..
            } => {
                let mut resolved = Vec::with_capacity(zones.len());
                let mut previous_m = 0.0;
                for (k, z) in zones.iter().enumerate() {
                    let phases = z
                        .check(previous_m)
                        .map_err(|(f, m)| (field(&format!(".zones[{k}].{f}")), m))?;
                    previous_m = z.until_depth_m;
                    resolved.push((z.until_depth_m, watts(phases, sensor.power_w * z.duty())));
                }
                if *always_on {
                    Schedule {
                        zones: Vec::new(),
                        beyond_w: [sensor.power_w; 6],
                    }
                } else {
                    Schedule {
                        zones: resolved,
                        beyond_w: [0.0; 6],
                    }
                }
            }
        };
        schedules.push(schedule);
    }
    // The bands: every zone limit of every sensor, and beyond them all. Within a band each
    // sensor is in one of its zones (or beyond its last), so its watts at the band's limit are
    // its watts throughout. Sensors add up in the profile's order, so that a profile without
    // zones gives, in its one band, the very sums it always gave.
    let mut limits: Vec<f64> = schedules
        .iter()
        .flat_map(|s| s.zones.iter().map(|z| z.0))
        .collect();
    limits.sort_by(f64::total_cmp);
    limits.dedup();
    limits.push(f64::INFINITY);
    let bands = limits.into_iter().map(|limit| {
        let mut sum = [0.0; 6];
        for s in &schedules {
            let w = s
                .zones
                .iter()
                .find(|z| limit <= z.0)
                .map_or(&s.beyond_w, |z| &z.1);
            for (total, w) in sum.iter_mut().zip(w) {
                *total += w;
            }
        }
        (limit, sum)
    });
    PayloadPower::banded(bands, p.altimeter, p.radio).map_err(|m| ("sensors".to_string(), m))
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

/// The smallest fixed step, s. The glider itself samples every 20 s; the finest step any test
/// or example flies is 1 s (turns at speed over the turning radius). A 0.1 s step over a long
/// plan cost 13.7 s of CPU per forecast for no better track.
pub const MIN_FIXED_STEP_S: f64 = 1.0;
/// The longest plan with a fixed step, days: a year, three times the longest example (120-day
/// default limit), and at a 1 s step still a bounded run.
pub const MAX_FIXED_STEP_DURATION_DAYS: f64 = 365.0;
/// The longest plan with adaptive steps, days (steps grow to the plan's `max_step_s` where the
/// water does not change, so a long plan stays cheap).
pub const MAX_ADAPTIVE_DURATION_DAYS: f64 = 3650.0;

/// A plan that could not be read or does not make sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {field}: {message}")]
pub struct PlanError {
    /// The file (or "built-in plan").
    pub origin: String,
    /// Where in the plan, e.g. `segments[2].navigation_profile`.
    pub field: String,
    pub message: String,
}

/// Plan file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanFormat {
    Toml,
    Json,
}

impl PlanFormat {
    /// From a file name's extension (`.toml`, `.json`).
    pub fn from_path(path: &str) -> Option<Self> {
        let lower = path.to_ascii_lowercase();
        if lower.ends_with(".toml") {
            Some(Self::Toml)
        } else if lower.ends_with(".json") {
            Some(Self::Json)
        } else {
            None
        }
    }
}

impl MissionPlan {
    /// Parses a plan's text. `origin` names it in errors.
    pub fn parse(text: &str, format: PlanFormat, origin: &str) -> Result<Self, PlanError> {
        let error = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        match format {
            PlanFormat::Toml => {
                let de = toml::Deserializer::new(text);
                serde_path_to_error::deserialize(de).map_err(|e| {
                    let path = e.path().to_string();
                    let inner = e.into_inner();
                    let line = inner
                        .span()
                        .map(|span| text[..span.start.min(text.len())].matches('\n').count() + 1);
                    let field = match (path.as_str(), line) {
                        ("." | "", Some(line)) => format!("line {line}"),
                        ("." | "", None) => "plan".into(),
                        (path, Some(line)) => format!("{path} (line {line})"),
                        (path, None) => path.to_string(),
                    };
                    error(field, inner.message().to_string())
                })
            }
            PlanFormat::Json => {
                let de = &mut serde_json::Deserializer::from_str(text);
                serde_path_to_error::deserialize(de).map_err(|e| {
                    let path = e.path().to_string();
                    let inner = e.into_inner();
                    let field = if path == "." || path.is_empty() {
                        format!("line {}", inner.line())
                    } else {
                        format!("{path} (line {})", inner.line())
                    };
                    error(field, inner.to_string())
                })
            }
        }
    }

    /// The segments the plan flies: its own `segments`, or, when it gives none, the ones it
    /// implies: from `start` (when given, else from the first waypoint) through every waypoint
    /// in order, with its only navigation and payload profiles. Errors name `segments` (or
    /// `start`) and say what is missing.
    pub fn segments_to_fly(&self, origin: &str) -> Result<Vec<Segment>, PlanError> {
        if !self.segments.is_empty() {
            return Ok(self.segments.clone());
        }
        let err = |field: &str, message: String| PlanError {
            origin: origin.into(),
            field: field.into(),
            message,
        };
        if self.waypoints.is_empty() {
            return Err(err("waypoints", "the plan has no waypoints".into()));
        }
        if self.start.is_none() && self.waypoints.len() < 2 {
            return Err(err(
                "start",
                "the plan has one waypoint and no segments, so it flies there from its launch \
                 position: give start = { lat_deg, lon_deg } (or segments between waypoints)"
                    .into(),
            ));
        }
        let only = |kind: &str, names: Vec<&str>| -> Result<String, PlanError> {
            match names.as_slice() {
                [name] => Ok(name.to_string()),
                _ => Err(err(
                    "segments",
                    format!(
                        "the plan has no segments, so it flies through its waypoints in order with \
                         its only {kind} profile, but it has {}: give segments to say which \
                         profile flies where",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            format!("{} ({})", names.len(), names.join(", "))
                        }
                    ),
                )),
            }
        };
        let navigation = only(
            "navigation",
            self.navigation_profiles
                .iter()
                .map(|p| p.name.as_str())
                .collect(),
        )?;
        let payload = only(
            "payload",
            self.payload_profiles
                .iter()
                .map(|p| p.name.as_str())
                .collect(),
        )?;
        let mut stops = Vec::with_capacity(self.waypoints.len() + 1);
        if self.start.is_some() {
            stops.push(WaypointRef::Name(START_WAYPOINT.into()));
        }
        stops.extend((0..self.waypoints.len()).map(WaypointRef::Index));
        Ok(stops
            .windows(2)
            .map(|w| Segment {
                from: w[0].clone(),
                to: w[1].clone(),
                navigation_profile: navigation.clone(),
                payload_profile: payload.clone(),
            })
            .collect())
    }

    fn waypoint_index(&self, r: &WaypointRef) -> Option<usize> {
        match r {
            WaypointRef::Index(i) => (*i < self.waypoints.len()).then_some(*i),
            WaypointRef::Name(n) => self
                .waypoints
                .iter()
                .position(|w| w.name.as_deref() == Some(n.as_str())),
        }
    }

    /// Refuses plans that would cost far more to simulate than any mission needs (the cost of a
    /// run grows as its duration over its step): a fixed step no smaller than
    /// [`MIN_FIXED_STEP_S`], and no longer than [`MAX_FIXED_STEP_DURATION_DAYS`] with one
    /// ([`MAX_ADAPTIVE_DURATION_DAYS`] with adaptive steps, which grow where nothing changes).
    /// Returns the field at fault and why.
    fn check_cost_limits(&self) -> Result<(), (String, String)> {
        let days = self.limits.max_duration_days;
        match self.time_step {
            TimeStep::Fixed { step_s } => {
                if step_s < MIN_FIXED_STEP_S {
                    return Err((
                        "time_step.step_s".into(),
                        format!(
                            "a fixed step must be at least {MIN_FIXED_STEP_S} s (finer steps cost \
                             CPU without changing the track: use mode = \"adaptive\"), got {step_s}"
                        ),
                    ));
                }
                if days > MAX_FIXED_STEP_DURATION_DAYS {
                    return Err((
                        "limits.max_duration_days".into(),
                        format!(
                            "with a fixed step a plan lasts at most \
                             {MAX_FIXED_STEP_DURATION_DAYS} days ({MAX_ADAPTIVE_DURATION_DAYS} \
                             with mode = \"adaptive\"), got {days}"
                        ),
                    ));
                }
            }
            TimeStep::Adaptive { .. } => {
                if days > MAX_ADAPTIVE_DURATION_DAYS {
                    return Err((
                        "limits.max_duration_days".into(),
                        format!(
                            "a plan lasts at most {MAX_ADAPTIVE_DURATION_DAYS} days, got {days}"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks the plan against a vehicle and returns what the simulation runs on.
    pub fn validate(&self, vehicle: &dyn Vehicle, origin: &str) -> Result<ResolvedPlan, PlanError> {
        let err = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        if self.waypoints.is_empty() {
            return Err(err("waypoints".into(), "the plan has no waypoints".into()));
        }
        // Names follow the library's one rule (no control characters: they reach tables and logs).
        let named = [("name".to_string(), Some(self.name.as_str()))]
            .into_iter()
            .chain(
                self.waypoints
                    .iter()
                    .enumerate()
                    .map(|(i, w)| (format!("waypoints[{i}].name"), w.name.as_deref())),
            )
            .chain(self.navigation_profiles.iter().enumerate().map(|(i, p)| {
                (
                    format!("navigation_profiles[{i}].name"),
                    Some(p.name.as_str()),
                )
            }))
            .chain(
                self.payload_profiles
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (format!("payload_profiles[{i}].name"), Some(p.name.as_str()))),
            );
        for (field, name) in named {
            if let Some(name) = name {
                crate::names::checked_name(name, MAX_PLAN_NAME_CHARS)
                    .map_err(|e| err(field, e.message))?;
            }
        }
        let mut names: Vec<&str> = self
            .waypoints
            .iter()
            .filter_map(|w| w.name.as_deref())
            .collect();
        names.sort_unstable();
        if let Some(d) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(err(
                "waypoints".into(),
                format!("the name '{}' is given to more than one waypoint", d[0]),
            ));
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            if w.name.as_deref() == Some(START_WAYPOINT) {
                return Err(err(
                    format!("waypoints[{i}].name"),
                    format!(
                        "'{START_WAYPOINT}' is reserved for the launch position (a segment may \
                         fly from = \"{START_WAYPOINT}\"): give this waypoint another name"
                    ),
                ));
            }
            if !w.position().is_valid() || w.lon_deg.abs() > 180.0 {
                return Err(err(
                    format!("waypoints[{i}]"),
                    format!(
                        "position ({}, {}) is not a valid latitude/longitude",
                        w.lat_deg, w.lon_deg
                    ),
                ));
            }
            if !(w.validation_distance_m.is_finite()
                && w.validation_distance_m > 0.0
                && w.validation_distance_m <= MAX_VALIDATION_DISTANCE_M)
            {
                return Err(err(
                    format!("waypoints[{i}].validation_distance_m"),
                    format!(
                        "must be a distance in metres in (0, {MAX_VALIDATION_DISTANCE_M}], got {}",
                        w.validation_distance_m
                    ),
                ));
            }
        }
        {
            use chrono::Datelike;
            let year = self.start_time.year();
            if !START_YEARS.contains(&year) {
                return Err(err(
                    "start_time".into(),
                    format!(
                        "{} is in the year {year}: a launch must be in {} to {}",
                        self.start_time.to_rfc3339(),
                        START_YEARS.start(),
                        START_YEARS.end()
                    ),
                ));
            }
        }
        if let Some(start) = self.start {
            if !start.is_valid() || start.lon_deg.abs() > 180.0 {
                return Err(err(
                    "start".into(),
                    format!(
                        "({}, {}) is not a valid position",
                        start.lat_deg, start.lon_deg
                    ),
                ));
            }
        }
        let pack = vehicle.battery_pack(&self.battery_pack).ok_or_else(|| {
            let known: Vec<&str> = vehicle
                .battery_packs()
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            err(
                "battery_pack".into(),
                format!(
                    "unknown pack '{}'; the {} has {}",
                    self.battery_pack,
                    vehicle.model_name(),
                    known.join(", ")
                ),
            )
        })?;
        if !(self.initial_charge_percent.is_finite()
            && self.initial_charge_percent > 0.0
            && self.initial_charge_percent <= 100.0)
        {
            return Err(err(
                "initial_charge_percent".into(),
                format!("must be in (0, 100], got {}", self.initial_charge_percent),
            ));
        }
        self.time_step
            .validate()
            .map_err(|m| err("time_step".into(), m))?;
        let l = &self.limits;
        if !(l.max_duration_days.is_finite()
            && l.max_duration_days > 0.0
            && l.max_duration_days <= 3650.0)
        {
            return Err(err(
                "limits.max_duration_days".into(),
                format!("must be in (0, 3650], got {}", l.max_duration_days),
            ));
        }
        self.check_cost_limits()
            .map_err(|(field, message)| err(field, message))?;
        if !(l.critical_battery_percent.is_finite()
            && (0.0..100.0).contains(&l.critical_battery_percent))
        {
            return Err(err(
                "limits.critical_battery_percent".into(),
                format!("must be in [0, 100), got {}", l.critical_battery_percent),
            ));
        }
        if l.unreachable_after_cycles == 0 {
            return Err(err(
                "limits.unreachable_after_cycles".into(),
                "must be at least 1".into(),
            ));
        }

        let mut cycle_plans = Vec::with_capacity(self.navigation_profiles.len());
        for (i, p) in self.navigation_profiles.iter().enumerate() {
            let plan = resolve_profile(p, vehicle).map_err(|(field, message)| {
                err(
                    format!("navigation_profiles[{i}] ('{}').{field}", p.name),
                    message,
                )
            })?;
            cycle_plans.push(plan);
        }
        let mut payloads = Vec::with_capacity(self.payload_profiles.len());
        for (i, p) in self.payload_profiles.iter().enumerate() {
            let payload = resolve_payload(p, vehicle).map_err(|(field, message)| {
                err(
                    format!("payload_profiles[{i}] ('{}').{field}", p.name),
                    message,
                )
            })?;
            payloads.push(payload);
        }
        let find_unique = |kind: &str,
                           names: Vec<&str>,
                           wanted: &str,
                           field: String|
         -> Result<usize, PlanError> {
            let hits: Vec<usize> = names
                .iter()
                .enumerate()
                .filter(|(_, n)| **n == wanted)
                .map(|(i, _)| i)
                .collect();
            match hits.as_slice() {
                [i] => Ok(*i),
                [] => Err(err(
                    field,
                    format!(
                        "no {kind} named '{wanted}' (the plan has {})",
                        names.join(", ")
                    ),
                )),
                _ => Err(err(
                    field,
                    format!("{kind} name '{wanted}' is used more than once"),
                )),
            }
        };
        let to_fly = self.segments_to_fly(origin)?;
        // The launch position, when a segment flies from it, is resolved as one more waypoint
        // after the plan's own.
        let start_index = self.waypoints.len();
        let is_start = |r: &WaypointRef| matches!(r, WaypointRef::Name(n) if n == START_WAYPOINT);
        let mut segments = Vec::with_capacity(to_fly.len());
        for (i, s) in to_fly.iter().enumerate() {
            let from = if is_start(&s.from) {
                if i > 0 {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "'{START_WAYPOINT}' is the launch position: only the first segment \
                             can fly from it"
                        ),
                    ));
                }
                if self.start.is_none() {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "'{START_WAYPOINT}' is the launch position, but the plan has no \
                             `start`: give start = {{ lat_deg, lon_deg }}"
                        ),
                    ));
                }
                start_index
            } else {
                self.waypoint_index(&s.from).ok_or_else(|| {
                    err(
                        format!("segments[{i}].from"),
                        format!("no waypoint {}", s.from),
                    )
                })?
            };
            if is_start(&s.to) {
                return Err(err(
                    format!("segments[{i}].to"),
                    format!(
                        "'{START_WAYPOINT}' is the launch position, which a segment cannot go \
                         to: add a waypoint there to come back"
                    ),
                ));
            }
            let to = self
                .waypoint_index(&s.to)
                .ok_or_else(|| err(format!("segments[{i}].to"), format!("no waypoint {}", s.to)))?;
            if from == to {
                return Err(err(
                    format!("segments[{i}]"),
                    "a segment must go to another waypoint".into(),
                ));
            }
            if let Some(prev) = segments.last().map(|p: &ResolvedSegment| p.to) {
                if prev != from {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "segment {i} starts at waypoint {} but segment {} ended at waypoint #{prev}",
                            s.from,
                            i - 1
                        ),
                    ));
                }
            }
            let navigation = find_unique(
                "navigation profile",
                self.navigation_profiles
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect(),
                &s.navigation_profile,
                format!("segments[{i}].navigation_profile"),
            )?;
            let payload = find_unique(
                "payload profile",
                self.payload_profiles
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect(),
                &s.payload_profile,
                format!("segments[{i}].payload_profile"),
            )?;
            segments.push(ResolvedSegment {
                from,
                to,
                navigation,
                payload,
            });
        }
        let mut waypoints: Vec<(GeoPoint, f64)> = self
            .waypoints
            .iter()
            .map(|w| (w.position(), w.validation_distance_m))
            .collect();
        let mut waypoint_names: Vec<String> = self
            .waypoints
            .iter()
            .enumerate()
            .map(|(i, w)| w.name.clone().unwrap_or_else(|| format!("#{i}")))
            .collect();
        if let (Some(first), Some(start)) = (segments.first(), self.start) {
            if first.from == start_index {
                // Its position passed the `start` check above, the same as a waypoint's. It is
                // never a target: its validation distance is that of the waypoint it leads to
                // (checked above too), so every entry has a valid one.
                waypoints.push((start, waypoints[first.to].1));
                waypoint_names.push(START_WAYPOINT.into());
            }
        }
        // `segments` is never empty here: `segments_to_fly` gives at least one or an error.
        let start = self.start.unwrap_or_else(|| waypoints[segments[0].from].0);
        Ok(ResolvedPlan {
            name: self.name.clone(),
            start_time_s: self.start_time.timestamp_millis() as f64 / 1000.0,
            start,
            waypoints,
            waypoint_names,
            cycle_plans,
            profile_names: self
                .navigation_profiles
                .iter()
                .map(|p| p.name.clone())
                .collect(),
            payloads,
            segments,
            battery_energy_j: pack.energy_j(),
            battery_pack: pack.name.clone(),
            initial_energy_used_j: pack.energy_j() * (1.0 - self.initial_charge_percent / 100.0),
            seed: self.seed,
            time_step: self.time_step,
            position_update: self.position_update,
            compensation: self.current_compensation,
            limits: self.limits,
            step_budget: None,
        })
    }
}

/// Parses a SeaExplorer `saw(PU..; PD..; ZT..; ZB..; BU..; BD..)` profile into
/// (ascent pitch, descent pitch, z_top, z_bottom, ascent ballast, descent ballast); missing
/// keys are `None`. Pitches are taken as magnitudes: the mission file's sign convention is the
/// moving-mass direction.
pub fn parse_saw(text: &str) -> Result<[Option<f64>; 6], String> {
    let t = text.trim();
    let inner = t
        .strip_prefix("saw(")
        .and_then(|r| r.strip_suffix(')'))
        .ok_or_else(|| {
            format!("'{t}' is not of the form saw(PU..; PD..; ZT..; ZB..; BU..; BD..)")
        })?;
    let mut out = [None; 6];
    for part in inner.split(';').map(str::trim).filter(|p| !p.is_empty()) {
        // Keys are two ASCII letters; anything else (even a multi-byte letter) is refused.
        let split = part.char_indices().nth(2).map_or(part.len(), |(i, _)| i);
        let (key, value) = part.split_at(split);
        let slot = match key.to_ascii_uppercase().as_str() {
            "PU" => 0,
            "PD" => 1,
            "ZT" => 2,
            "ZB" => 3,
            "BU" => 4,
            "BD" => 5,
            _ => {
                return Err(format!(
                    "unknown saw key '{part}': expected PU, PD, ZT, ZB, BU or BD"
                ));
            }
        };
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("'{part}': '{value}' is not a number"))?;
        if !v.is_finite() {
            return Err(format!("'{part}' is not finite"));
        }
        if out[slot].replace(v).is_some() {
            return Err(format!("saw key '{key}' is given twice"));
        }
    }
    Ok(out)
}

fn resolve_profile(
    p: &NavigationProfile,
    vehicle: &dyn Vehicle,
) -> Result<CyclePlan, (String, String)> {
    let f = |field: &str, message: String| (field.to_string(), message);
    let saw = match &p.saw {
        Some(s) => parse_saw(s).map_err(|m| f("saw", m))?,
        None => [None; 6],
    };
    let pick = |field: &str,
                explicit: Option<f64>,
                from_saw: Option<f64>|
     -> Result<Option<f64>, (String, String)> {
        match (explicit, from_saw) {
            (Some(_), Some(_)) => Err(f(
                field,
                "is given both directly and in saw(...): keep one".to_string(),
            )),
            (a, b) => Ok(a.or(b)),
        }
    };
    let descent_pitch = pick("pitch_deg", p.pitch_deg, saw[1].map(f64::abs))?.ok_or_else(|| {
        f(
            "pitch_deg",
            "a target pitch is needed (pitch_deg or saw PD)".into(),
        )
    })?;
    let ascent_pitch = match (p.ascent_pitch_deg, saw[0].map(f64::abs)) {
        (Some(_), Some(_)) => {
            return Err(f(
                "ascent_pitch_deg",
                "is given both directly and in saw(...)".into(),
            ));
        }
        (a, b) => a.or(b).unwrap_or(descent_pitch),
    };
    let z_top = pick("z_top_m", p.z_top_m, saw[2])?.unwrap_or(p.z_surface_m);
    let z_bottom = pick("z_bottom_m", p.z_bottom_m, saw[3])?.ok_or_else(|| {
        f(
            "z_bottom_m",
            "the maximum immersion is needed (z_bottom_m or saw ZB)".into(),
        )
    })?;
    let ballast_up = pick("ascent_ballast_cc", p.ascent_ballast_cc, saw[4])?;
    let ballast_down = pick("descent_ballast_cc", p.descent_ballast_cc, saw[5])?;
    for (field, v) in [
        ("pitch_deg", descent_pitch),
        ("ascent_pitch_deg", ascent_pitch),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 60.0) {
            return Err(f(
                field,
                format!("pitch must be in (0, 60] degrees, got {v}"),
            ));
        }
    }
    if !(p.z_surface_m.is_finite() && p.z_surface_m >= 0.0) {
        return Err(f(
            "z_surface_m",
            format!("must be zero or positive, got {}", p.z_surface_m),
        ));
    }
    if z_bottom > vehicle.depth_rating_m() {
        return Err(f(
            "z_bottom_m",
            format!(
                "{z_bottom} m is deeper than the {}'s {} m depth rating",
                vehicle.model_name(),
                vehicle.depth_rating_m()
            ),
        ));
    }
    if !(z_bottom.is_finite() && z_bottom > p.z_surface_m) {
        return Err(f(
            "z_bottom_m",
            format!(
                "must be deeper than z_surface_m ({} m), got {z_bottom}",
                p.z_surface_m
            ),
        ));
    }
    if !(z_top.is_finite() && z_top >= p.z_surface_m && z_top < z_bottom) {
        return Err(f(
            "z_top_m",
            format!(
                "must be between z_surface_m ({} m) and z_bottom_m ({z_bottom} m), got {z_top}",
                p.z_surface_m
            ),
        ));
    }
    if p.yos_per_surfacing == 0 || p.yos_per_surfacing > 1000 {
        return Err(f(
            "yos_per_surfacing",
            format!("must be 1 to 1000, got {}", p.yos_per_surfacing),
        ));
    }
    if !(p.surface_time_s.is_finite() && p.surface_time_s >= 0.0 && p.surface_time_s <= 86_400.0) {
        return Err(f(
            "surface_time_s",
            format!("must be 0 to 86400 s, got {}", p.surface_time_s),
        ));
    }
    if !(p.altimeter_safety_m.is_finite() && p.altimeter_safety_m >= 0.0) {
        return Err(f(
            "altimeter_safety_m",
            format!("must be zero or positive, got {}", p.altimeter_safety_m),
        ));
    }
    let targets = match (p.vertical_speed_mps, ballast_down, ballast_up) {
        (Some(w), None, None) => {
            if !(w.is_finite() && (0.01..2.0).contains(&w)) {
                return Err(f(
                    "vertical_speed_mps",
                    format!("must be in [0.01, 2) m/s, got {w}"),
                ));
            }
            (
                VerticalTarget::VerticalSpeed { mps: w },
                VerticalTarget::VerticalSpeed { mps: w },
            )
        }
        (None, Some(d), Some(u)) => (
            VerticalTarget::Ballast { cc: d },
            VerticalTarget::Ballast { cc: u },
        ),
        (None, None, None) => {
            return Err(f(
                "vertical_speed_mps",
                "give a vertical speed or both descent and ascent ballasts".into(),
            ));
        }
        (Some(_), _, _) => {
            return Err(f(
                "vertical_speed_mps",
                "give either a vertical speed or ballast volumes, not both".into(),
            ));
        }
        (None, _, _) => {
            return Err(f(
                "descent_ballast_cc",
                "both descent and ascent ballasts are needed".into(),
            ));
        }
    };
    let descent = vehicle
        .steady_flight(descent_pitch, GlideDirection::Descent, targets.0)
        .map_err(|e| f("descent", e.to_string()))?;
    let ascent = vehicle
        .steady_flight(ascent_pitch, GlideDirection::Ascent, targets.1)
        .map_err(|e| f("ascent", e.to_string()))?;
    // The glides follow their net buoyancy down the dive: a profile set by ballast must still
    // sink (and climb) at its deepest in the standard ocean.
    let buoyancy = vehicle.buoyancy_terms();
    let rho_bottom =
        crate::env::density::StandardOcean.density_kg_m3(0.0, z_bottom, GeoPoint::new(0.0, 0.0));
    let depth_offset = buoyancy.depth_offset_cc(z_bottom, rho_bottom);
    for (field, target, direction) in [
        ("descent_ballast_cc", targets.0, GlideDirection::Descent),
        ("ascent_ballast_cc", targets.1, GlideDirection::Ascent),
    ] {
        if let VerticalTarget::Ballast { cc } = target {
            let trim = buoyancy.trim_for(direction);
            let net = cc + trim + depth_offset;
            if net * -direction.depth_sign() <= 0.0 {
                return Err(f(
                    field,
                    format!(
                        "at {z_bottom} m this ballast leaves the glider {net:+.0} cc buoyant (trim {trim:+.0} cc, {depth_offset:+.0} cc from depth and density): it would no longer {}",
                        if direction == GlideDirection::Descent {
                            "sink"
                        } else {
                            "climb"
                        }
                    ),
                ));
            }
        }
    }
    let transitions = vehicle.transitions(&descent, &ascent);
    let descent_law = GlideLaw::through(
        &descent,
        descent.ballast_cc + buoyancy.trim_for(GlideDirection::Descent),
    );
    // Through the first inflection the glider sinks at its inflection pitch, at the descent's
    // ballast, when the vehicle says how steep that is.
    let first_inflection_law = transitions
        .first_inflection_pitch_deg
        .and_then(|pitch| {
            vehicle
                .steady_flight(
                    pitch,
                    GlideDirection::Descent,
                    VerticalTarget::Ballast {
                        cc: descent.ballast_cc,
                    },
                )
                .ok()
        })
        .map_or(descent_law, |s| {
            GlideLaw::through(
                &s,
                descent.ballast_cc + buoyancy.trim_for(GlideDirection::Descent),
            )
        });
    Ok(CyclePlan {
        transitions,
        first_inflection_law,
        descent_law,
        ascent_law: GlideLaw::through(
            &ascent,
            ascent.ballast_cc + buoyancy.trim_for(GlideDirection::Ascent),
        ),
        descent,
        ascent,
        descent_target: targets.0,
        ascent_target: targets.1,
        buoyancy,
        z_top_m: z_top,
        z_bottom_m: z_bottom,
        z_surface_m: p.z_surface_m,
        yos_per_surfacing: p.yos_per_surfacing,
        surface_time_s: p.surface_time_s,
        altimeter_safety_m: p.altimeter_safety_m,
    })
}

/// A segment with its references resolved to indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResolvedSegment {
    pub from: usize,
    pub to: usize,
    pub navigation: usize,
    pub payload: usize,
}

/// A validated plan, in the form the mission loop runs on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedPlan {
    pub name: String,
    pub start_time_s: f64,
    pub start: GeoPoint,
    /// Position and validation distance (m), in the plan's order; when the first segment flies
    /// from the launch position, that position comes last, named `start` (it is never a target).
    pub waypoints: Vec<(GeoPoint, f64)>,
    pub waypoint_names: Vec<String>,
    pub cycle_plans: Vec<CyclePlan>,
    pub profile_names: Vec<String>,
    pub payloads: Vec<PayloadPower>,
    pub segments: Vec<ResolvedSegment>,
    pub battery_pack: String,
    pub battery_energy_j: f64,
    pub initial_energy_used_j: f64,
    pub seed: u64,
    pub time_step: TimeStep,
    pub position_update: PositionUpdate,
    pub compensation: CurrentCompensation,
    pub limits: Limits,
    /// Steps one run may take before it stops with [`crate::mission::StopReason::StepBudgetSpent`]
    /// (`None`: no bound). Not part of the plan: what a caller (the service) can afford.
    pub step_budget: Option<u64>,
}

impl ResolvedPlan {
    /// The same plan, its runs stopped after `steps` steps.
    pub fn with_step_budget(&self, steps: u64) -> ResolvedPlan {
        ResolvedPlan {
            step_budget: Some(steps),
            ..self.clone()
        }
    }

    /// The same plan flown by a glider with other buoyancy terms (a trim learned at sea).
    pub fn with_buoyancy(
        &self,
        vehicle: &dyn Vehicle,
        terms: crate::vehicle::BuoyancyTerms,
    ) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            *c = c.with_buoyancy(vehicle, terms);
        }
        plan
    }

    /// The same plan with the surface ballast the glider's logs show (a mission's own setting).
    pub fn with_surface_ballast(&self, surface_ballast_cc: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            *c = c.with_surface_ballast(surface_ballast_cc);
        }
        plan
    }

    /// The same plan with every profile's surface time set (as the glider's logs show it).
    pub fn with_surface_time(&self, surface_time_s: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            c.surface_time_s = surface_time_s;
        }
        plan
    }

    /// The same plan with every payload power multiplied by `factor` (the observed
    /// consumption of a glider in operation against the model's).
    pub fn with_payload_power_scaled(&self, factor: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for payload in &mut plan.payloads {
            *payload = payload.scaled(factor);
        }
        plan
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

    /// Nice → Calvi with its segments taken away: Calvi alone, launched off Nice.
    fn to_calvi_from_launch() -> MissionPlan {
        let mut plan = crate::scenarios::nice_calvi();
        let nice = plan.waypoints.remove(0);
        plan.start = Some(nice.position());
        plan.segments.clear();
        plan
    }

    fn refused(plan: &MissionPlan) -> PlanError {
        plan.validate(&SeaExplorer::default_config(), "test")
            .expect_err("the plan should be refused")
    }

    fn segment(from: WaypointRef, to: WaypointRef) -> Segment {
        Segment {
            from,
            to,
            navigation_profile: "deep".into(),
            payload_profile: "science".into(),
        }
    }

    fn name(n: &str) -> WaypointRef {
        WaypointRef::Name(n.into())
    }

    #[test]
    fn a_single_waypoint_flies_from_the_launch_position() {
        let plan = to_calvi_from_launch();
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let launch = plan.start.unwrap();
        assert_eq!(r.start, launch);
        assert_eq!(r.waypoint_names, vec!["Calvi", START_WAYPOINT]);
        assert_eq!(
            r.waypoints[1],
            (launch, plan.waypoints[0].validation_distance_m)
        );
        assert_eq!(
            r.segments,
            vec![ResolvedSegment {
                from: 1,
                to: 0,
                navigation: 0,
                payload: 0
            }]
        );
    }

    #[test]
    fn without_segments_the_plan_flies_every_waypoint_in_order() {
        // With a start: start → Nice → Calvi.
        let mut plan = crate::scenarios::nice_calvi();
        plan.segments.clear();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let pairs: Vec<(usize, usize)> = r.segments.iter().map(|s| (s.from, s.to)).collect();
        assert_eq!(pairs, vec![(2, 0), (0, 1)]);
        assert_eq!(r.waypoint_names[2], START_WAYPOINT);
        // Without: Nice → Calvi from Nice, as a plan with that one segment, and no start entry.
        plan.start = None;
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let explicit = crate::scenarios::nice_calvi()
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!(r, explicit);
        assert_eq!(r.waypoints.len(), 2);
    }

    #[test]
    fn a_plan_without_segments_parses_and_keeps_the_omission() {
        let text = crate::scenarios::NICE_CALVI_TOML;
        let cut = &text[..text.find("[[segments]]").unwrap()];
        let plan = MissionPlan::parse(cut, PlanFormat::Toml, "cut.toml").unwrap();
        assert!(plan.segments.is_empty());
        assert_eq!(
            plan.segments_to_fly("cut.toml").unwrap(),
            vec![segment(WaypointRef::Index(0), WaypointRef::Index(1))]
        );
        let again = MissionPlan::parse(
            &toml::to_string_pretty(&plan).unwrap(),
            PlanFormat::Toml,
            "again.toml",
        )
        .unwrap();
        assert_eq!(again, plan);
    }

    #[test]
    fn implied_segments_need_a_start_or_two_waypoints_and_one_profile_of_each() {
        let mut plan = to_calvi_from_launch();
        plan.start = None;
        let e = refused(&plan);
        assert_eq!(e.field, "start");
        assert!(e.message.contains("give start"), "{e}");

        let mut plan = to_calvi_from_launch();
        let mut shallow = plan.navigation_profiles[0].clone();
        shallow.name = "shallow".into();
        plan.navigation_profiles.push(shallow);
        let e = refused(&plan);
        assert_eq!(e.field, "segments");
        assert!(
            e.message.contains("navigation") && e.message.contains("deep, shallow"),
            "{e}"
        );

        let mut plan = to_calvi_from_launch();
        plan.payload_profiles.clear();
        let e = refused(&plan);
        assert_eq!(e.field, "segments");
        assert!(
            e.message.contains("payload profile, but it has none"),
            "{e}"
        );
    }

    #[test]
    fn a_segment_may_fly_from_start_first_only() {
        let mut plan = crate::scenarios::nice_calvi();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        plan.segments = vec![
            segment(name(START_WAYPOINT), name("Nice")),
            segment(name("Nice"), name("Calvi")),
        ];
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!((r.segments[0].from, r.segments[0].to), (2, 0));
        assert_eq!(r.waypoints[2].0, plan.start.unwrap());

        // Later than first: refused, naming the segment.
        let mut later = plan.clone();
        later.segments = vec![
            segment(name("Nice"), name("Calvi")),
            segment(name(START_WAYPOINT), name("Nice")),
        ];
        let e = refused(&later);
        assert_eq!(e.field, "segments[1].from");
        assert!(e.message.contains("first segment"), "{e}");

        // Without a start.
        let mut no_start = plan.clone();
        no_start.start = None;
        let e = refused(&no_start);
        assert_eq!(e.field, "segments[0].from");
        assert!(e.message.contains("give start"), "{e}");

        // As a destination.
        let mut back = plan.clone();
        back.segments
            .push(segment(name("Calvi"), name(START_WAYPOINT)));
        let e = refused(&back);
        assert_eq!(e.field, "segments[2].to");

        // A start that is not a position.
        let mut bad = plan.clone();
        bad.start = Some(GeoPoint::new(91.0, 7.3));
        assert_eq!(refused(&bad).field, "start");

        // The chaining check still holds after a start segment.
        let mut broken = plan.clone();
        broken.segments[1] = segment(name("Calvi"), name("Nice"));
        assert_eq!(refused(&broken).field, "segments[1].from");
    }

    #[test]
    fn launch_years_and_validation_distances_out_of_range_are_refused() {
        for year in [1, 1989, 2101, 3000, 9999] {
            let mut plan = to_calvi_from_launch();
            plan.start_time = format!("{year:04}-03-01T06:00:00Z").parse().unwrap();
            let e = refused(&plan);
            assert_eq!(e.field, "start_time", "{year}: {e}");
            assert!(e.message.contains(&format!("year {year}")), "{e}");
        }
        for year in [1990, 2100] {
            let mut plan = to_calvi_from_launch();
            plan.start_time = format!("{year}-03-01T06:00:00Z").parse().unwrap();
            plan.validate(&SeaExplorer::default_config(), "test")
                .unwrap();
        }
        for d in [1.8e19, 100_001.0, 0.0, -1.0, f64::NAN] {
            let mut plan = to_calvi_from_launch();
            plan.waypoints[0].validation_distance_m = d;
            assert_eq!(
                refused(&plan).field,
                "waypoints[0].validation_distance_m",
                "{d}"
            );
        }
    }

    #[test]
    fn start_is_a_reserved_waypoint_name() {
        let mut plan = crate::scenarios::nice_calvi();
        plan.waypoints[1].name = Some(START_WAYPOINT.into());
        plan.segments[0].to = name(START_WAYPOINT);
        let e = refused(&plan);
        assert_eq!(e.field, "waypoints[1].name");
        assert!(e.message.contains("reserved"), "{e}");
    }

    #[test]
    fn a_start_that_no_segment_uses_adds_no_waypoint() {
        let mut plan = crate::scenarios::nice_calvi();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!(r.waypoints.len(), 2);
        assert_eq!(r.start, plan.start.unwrap());
    }

    #[test]
    fn saw_profiles_parse() {
        let v = parse_saw("saw(PU-10; PD+10; ZT10; ZB30; BU+200; BD-200)").unwrap();
        assert_eq!(
            v,
            [
                Some(-10.0),
                Some(10.0),
                Some(10.0),
                Some(30.0),
                Some(200.0),
                Some(-200.0)
            ]
        );
        assert!(parse_saw("saw(PU-10; XX3)").unwrap_err().contains("XX3"));
        assert!(parse_saw("wp(1,2)").is_err());
        assert!(
            parse_saw("saw(PU-10; PU-12)")
                .unwrap_err()
                .contains("twice")
        );
        assert!(
            parse_saw("saw(ZBdeep)")
                .unwrap_err()
                .contains("not a number")
        );
    }

    /// Nice → Calvi with `sensors` as its payload profile's, in TOML.
    fn with_sensors(sensors: &str) -> Result<MissionPlan, PlanError> {
        let text = crate::scenarios::NICE_CALVI_TOML;
        let line = "sensors = [\"FLBBCD\", \"GPCTD\", \"Legato\", \"Rinko\"]";
        assert!(text.contains(line));
        MissionPlan::parse(
            &text.replace(line, &format!("sensors = {sensors}")),
            PlanFormat::Toml,
            "zones.toml",
        )
    }

    fn payload_of(sensors: &str) -> PayloadPower {
        with_sensors(sensors)
            .unwrap()
            .validate(&SeaExplorer::default_config(), "zones.toml")
            .unwrap()
            .payloads[0]
            .clone()
    }

    fn zone_error(sensors: &str) -> PlanError {
        let plan = with_sensors(sensors).unwrap();
        refused(&plan)
    }

    const GPCTD_W: f64 = 0.24;

    #[test]
    fn a_continuous_zone_costs_full_power_down_to_its_limit_only() {
        let p = payload_of(
            r#"[{ name = "GPCTD", zones = [{ until_depth_m = 100, phases = ["descent", "ascent"] }] }]"#,
        );
        assert_eq!(p.bands().len(), 2, "{p:?}");
        for phase in [
            Phase::InflectDown,
            Phase::Descent,
            Phase::InflectUp,
            Phase::Ascent,
            Phase::Surfacing,
        ] {
            assert_eq!(p.sensors_w_at(phase, 0.0), GPCTD_W, "{phase:?}");
            assert_eq!(p.sensors_w_at(phase, 100.0), GPCTD_W, "{phase:?}");
            assert_eq!(p.sensors_w_at(phase, 100.01), 0.0, "{phase:?}");
            assert_eq!(p.sensors_w_at(phase, 900.0), 0.0, "{phase:?}");
        }
        // At the surface ("other", not listed): nothing.
        assert_eq!(p.sensors_w_at(Phase::Surface, 0.0), 0.0);
        // The summary is the most it draws.
        assert_eq!(p.sensors_w(Phase::Descent), GPCTD_W);
    }

    #[test]
    fn zone_phases_map_onto_the_navigation_states() {
        let at = |phases: &str| {
            let p = payload_of(&format!(
                r#"[{{ name = "GPCTD", zones = [{{ until_depth_m = 500, phases = {phases} }}] }}]"#
            ));
            Phase::ALL.map(|phase| p.sensors_w_at(phase, 10.0) > 0.0)
        };
        // Phase::ALL: 110, 100, 118, 117, 115, 116.
        assert_eq!(
            at(r#"["descent"]"#),
            [true, true, false, false, false, false]
        );
        assert_eq!(at(r#"["ascent"]"#), [false, false, true, true, true, false]);
        assert_eq!(
            at(r#"["other"]"#),
            [false, false, false, false, false, true]
        );
        assert_eq!(at(r#"["Descent", "other", "ascent"]"#), [true; 6]);
        assert_eq!(at("[]"), [false; 6]);
    }

    #[test]
    fn a_sampled_zone_costs_its_duty_cycle_and_yo_rate() {
        let w = |zone: &str| {
            payload_of(&format!(
                r#"[{{ name = "GPCTD", zones = [{{ until_depth_m = 500, phases = ["descent"], {zone} }}] }}]"#
            ))
            .sensors_w_at(Phase::Descent, 10.0)
        };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // One second of measuring every 10 s.
        assert!(close(w("period_s = 10"), GPCTD_W * 0.1));
        // Warm-up plus the second, every 10 s.
        assert!(close(w("period_s = 10, warm_up_s = 4"), GPCTD_W * 0.5));
        // A period shorter than warm-up and sample is continuous.
        assert!(close(w("period_s = 3, warm_up_s = 7"), GPCTD_W));
        assert!(close(w("period_s = 0.5"), GPCTD_W));
        // Every other yo: half, on average; with a duty cycle, both.
        assert!(close(w("every_yos = 2"), GPCTD_W / 2.0));
        assert!(close(
            w("every_yos = 4, period_s = 20, warm_up_s = 1"),
            GPCTD_W * 0.1 / 4.0
        ));
        // A continuous sensor's warm-up does not matter.
        assert!(close(w("warm_up_s = 30"), GPCTD_W));
    }

    #[test]
    fn zones_of_several_sensors_make_sorted_bands() {
        let p = payload_of(
            r#"["Legato", { name = "GPCTD", zones = [
                  { until_depth_m = 100, phases = ["descent", "ascent"] },
                  { until_depth_m = 300, phases = ["ascent"], period_s = 10 },
               ] },
               { name = "FLBBCD", zones = [{ until_depth_m = 200, phases = ["ascent"] }] }]"#,
        );
        let limits: Vec<f64> = p.bands().iter().map(|b| b.until_depth_m).collect();
        assert_eq!(limits, [100.0, 200.0, 300.0, f64::INFINITY]);
        let legato = 0.02;
        let flbbcd = 0.6;
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let up = |z: f64| p.sensors_w_at(Phase::Ascent, z);
        let down = |z: f64| p.sensors_w_at(Phase::Descent, z);
        assert!(close(up(50.0), legato + GPCTD_W + flbbcd));
        assert!(close(up(150.0), legato + GPCTD_W * 0.1 + flbbcd));
        assert!(close(up(250.0), legato + GPCTD_W * 0.1));
        assert!(close(up(400.0), legato));
        assert!(close(down(50.0), legato + GPCTD_W));
        assert!(close(down(150.0), legato));
        // Neighbours drawing the same merge: a zone that costs what lies beyond adds no band.
        let p =
            payload_of(r#"[{ name = "GPCTD", zones = [{ until_depth_m = 100, phases = [] }] }]"#);
        assert_eq!(p.bands().len(), 1, "{p:?}");
        assert_eq!(p.sensors_w_at(Phase::Descent, 50.0), 0.0);
    }

    #[test]
    fn an_always_on_sensor_costs_full_power_everywhere() {
        let p = payload_of(
            r#"[{ name = "GPCTD", always_on = true, zones = [{ until_depth_m = 100, phases = ["descent"], period_s = 60 }] }]"#,
        );
        assert_eq!(p.bands().len(), 1);
        for phase in Phase::ALL {
            for z in [0.0, 50.0, 500.0] {
                assert_eq!(p.sensors_w_at(phase, z), GPCTD_W, "{phase:?} at {z} m");
            }
        }
        // Its zones are still checked.
        let e = zone_error(
            r#"[{ name = "GPCTD", always_on = true, zones = [{ until_depth_m = -1, phases = [] }] }]"#,
        );
        assert!(e.field.ends_with("zones[0].until_depth_m"), "{e}");
    }

    #[test]
    fn plans_without_zones_keep_one_band_and_their_costs() {
        let vehicle = SeaExplorer::default_config();
        for plan in [crate::scenarios::nice_calvi(), crate::scenarios::sea041()] {
            let r = plan.validate(&vehicle, "test").unwrap();
            for (p, profile) in r.payloads.iter().zip(&plan.payload_profiles) {
                assert_eq!(p.bands().len(), 1);
                assert_eq!(p.bands()[0].until_depth_m, f64::INFINITY);
                // The sums the resolution always made: each sensor's power, in order, in its
                // phases.
                for (k, phase) in Phase::ALL.iter().enumerate() {
                    let mut expected = 0.0;
                    for s in &profile.sensors {
                        let sensor = vehicle.sensor(s.name()).unwrap();
                        let phases = match s {
                            SensorUse::Default(_) => sensor.default_phases,
                            SensorUse::Phases { phases, .. } => {
                                ActivePhases::from_names(phases).unwrap()
                            }
                            SensorUse::Zones { .. } => unreachable!(),
                        };
                        if phases.contains(*phase) {
                            expected += sensor.power_w;
                        }
                    }
                    assert_eq!(p.bands()[0].sensors_w[k], expected, "{phase:?}");
                    assert_eq!(p.sensors_w_at(*phase, 1e4), expected);
                }
            }
        }
        // The phases form is unchanged.
        let p = payload_of(r#"[{ name = "GPCTD", phases = ["surface"] }]"#);
        assert_eq!(p.sensors_w_at(Phase::Surface, 0.0), GPCTD_W);
        assert_eq!(p.sensors_w_at(Phase::Descent, 10.0), 0.0);
    }

    #[test]
    fn sensors_resolve_by_alias() {
        let p = payload_of(
            r#"["AROD_FT", { name = "mets", zones = [{ until_depth_m = 50, phases = ["other"] }] }]"#,
        );
        assert_eq!(p.sensors_w_at(Phase::Descent, 10.0), 0.1);
        assert_eq!(p.sensors_w_at(Phase::Surface, 0.0), 1.3);
        let e = zone_error(r#"["AROD"]"#);
        assert!(e.message.contains("Rinko (AROD_FT)"), "{e}");
    }

    #[test]
    fn zone_numbers_and_names_are_checked_naming_the_field() {
        let prefix = "payload_profiles[0] ('science').sensors[1].zones";
        let zones = |z: &str| format!(r#"["Legato", {{ name = "GPCTD", zones = [{z}] }}]"#);
        for (z, field, needle) in [
            (
                r#"{ until_depth_m = 100, phases = [] }, { until_depth_m = 200, phases = [] }, { until_depth_m = 150, phases = [] }"#,
                "[2].until_depth_m",
                "deeper than the previous zone's 200 m",
            ),
            (
                r#"{ until_depth_m = 100, phases = [] }, { until_depth_m = 100, phases = [] }"#,
                "[1].until_depth_m",
                "deeper than",
            ),
            (
                r#"{ until_depth_m = 0, phases = [] }"#,
                "[0].until_depth_m",
                "below the surface",
            ),
            (
                r#"{ until_depth_m = nan, phases = [] }"#,
                "[0].until_depth_m",
                "NaN",
            ),
            (
                r#"{ until_depth_m = inf, phases = [] }"#,
                "[0].until_depth_m",
                "inf",
            ),
            (
                r#"{ until_depth_m = 100, phases = ["descent", "surface"] }"#,
                "[0].phases[1]",
                "unknown zone phase 'surface'",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], period_s = -1 }"#,
                "[0].period_s",
                "-1",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], period_s = 1e9 }"#,
                "[0].period_s",
                "86400",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], every_yos = 0 }"#,
                "[0].every_yos",
                "got 0",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], every_yos = 5000 }"#,
                "[0].every_yos",
                "1 to 1000",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], warm_up_s = -3 }"#,
                "[0].warm_up_s",
                "-3",
            ),
            (
                r#"{ until_depth_m = 100, phases = [], warm_up_s = nan }"#,
                "[0].warm_up_s",
                "NaN",
            ),
        ] {
            let e = zone_error(&zones(z));
            assert_eq!(e.field, format!("{prefix}{field}"), "{z}: {e}");
            assert!(e.message.contains(needle), "{z}: {e}");
        }
        // An unknown sensor is named as before.
        let e = zone_error(r#"[{ name = "Tricorder", zones = [] }]"#);
        assert_eq!(e.field, "payload_profiles[0] ('science').sensors[0]");
        assert!(e.message.contains("unknown sensor 'Tricorder'"), "{e}");
    }

    #[test]
    fn malformed_sensor_tables_are_refused_at_their_path() {
        let parse_error = |sensors: &str| with_sensors(sensors).unwrap_err().to_string();
        for (sensors, needles) in [
            (
                r#"[{ name = "GPCTD", phases = ["descent"], zones = [] }]"#,
                &["payload_profiles[0].sensors[0]", "not both"][..],
            ),
            (
                r#"[{ name = "GPCTD" }]"#,
                &["payload_profiles[0].sensors[0]", "name alone"][..],
            ),
            (
                r#"[{ name = "GPCTD", phases = ["descent"], always_on = true }]"#,
                &["always_on goes with zones"][..],
            ),
            (
                r#"[{ name = "GPCTD", zones = [], period_s = 3 }]"#,
                &["payload_profiles[0].sensors[0]", "unknown field `period_s`"][..],
            ),
            (
                r#"[{ name = "GPCTD", zones = [{ until_depth_m = "deep", phases = [] }] }]"#,
                &[
                    "payload_profiles[0].sensors[0].zones[0].until_depth_m",
                    "line",
                ][..],
            ),
            (
                r#"[{ name = "GPCTD", zones = [{ until_depth_m = 10, phase = [] }] }]"#,
                &["zones[0]", "unknown field `phase`"][..],
            ),
            (
                r#"[{ name = "GPCTD", zones = [{ until_depth_m = 10, phases = [], every_yos = -2 }] }]"#,
                &["zones[0].every_yos"][..],
            ),
            (
                r#"[3]"#,
                &["payload_profiles[0].sensors[0]", "a sensor name"][..],
            ),
        ] {
            let e = parse_error(sensors);
            for n in needles {
                assert!(e.contains(n), "{sensors}: '{e}' does not mention '{n}'");
            }
        }
        // JSON too, at the same path.
        let mut plan = crate::scenarios::nice_calvi();
        plan.payload_profiles[0].sensors = vec![SensorUse::Default("GPCTD".into())];
        let json = serde_json::to_string(&plan).unwrap().replace(
            "[\"GPCTD\"]",
            r#"[{"name": "GPCTD", "zones": [{"until_depth_m": true, "phases": []}]}]"#,
        );
        let e = MissionPlan::parse(&json, PlanFormat::Json, "zones.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("payload_profiles[0].sensors[0].zones[0].until_depth_m"),
            "{e}"
        );
    }

    #[test]
    fn the_three_forms_round_trip_through_toml_and_json() {
        let plan = with_sensors(
            r#"["Legato", { name = "GPCTD", phases = ["ascent"] },
               { name = "FLBBCD", zones = [{ until_depth_m = 200, phases = ["descent", "other"], period_s = 30, every_yos = 2, warm_up_s = 5 }] },
               { name = "Rinko", always_on = true, zones = [] }]"#,
        )
        .unwrap();
        let sensors = &plan.payload_profiles[0].sensors;
        assert_eq!(sensors[0], SensorUse::Default("Legato".into()));
        assert!(matches!(&sensors[1], SensorUse::Phases { phases, .. } if phases == &["ascent"]));
        assert_eq!(
            sensors[2],
            SensorUse::Zones {
                name: "FLBBCD".into(),
                zones: vec![SensorZone {
                    until_depth_m: 200.0,
                    phases: vec!["descent".into(), "other".into()],
                    period_s: 30.0,
                    every_yos: 2,
                    warm_up_s: 5.0,
                }],
                always_on: false,
            }
        );
        assert!(
            matches!(&sensors[3], SensorUse::Zones { always_on: true, zones, .. } if zones.is_empty())
        );
        let again = MissionPlan::parse(
            &toml::to_string_pretty(&plan).unwrap(),
            PlanFormat::Toml,
            "again.toml",
        )
        .unwrap();
        assert_eq!(again, plan);
        let json = serde_json::to_string(&plan).unwrap();
        assert_eq!(
            MissionPlan::parse(&json, PlanFormat::Json, "again.json").unwrap(),
            plan
        );
    }

    #[test]
    fn payload_bands_are_checked_and_merged() {
        let w = |x: f64| [x; 6];
        let p = PayloadPower::banded(
            [
                (f64::INFINITY, w(0.0)),
                (50.0, w(1.0)),
                (20.0, w(1.0)),
                (80.0, w(2.0)),
            ],
            true,
            true,
        )
        .unwrap();
        let limits: Vec<f64> = p.bands().iter().map(|b| b.until_depth_m).collect();
        assert_eq!(limits, [50.0, 80.0, f64::INFINITY]);
        assert_eq!(p.sensors_w_at(Phase::Descent, 10.0), 1.0);
        assert_eq!(p.sensors_w_at(Phase::Descent, 60.0), 2.0);
        assert_eq!(p.sensors_w_at(Phase::Descent, 81.0), 0.0);
        // A depth that is not a number reads the last band rather than failing.
        assert_eq!(p.sensors_w_at(Phase::Descent, f64::NAN), 0.0);
        assert_eq!(p.scaled(2.0).sensors_w_at(Phase::Descent, 60.0), 4.0);
        assert!(PayloadPower::banded([(10.0, w(1.0))], true, true).is_err());
        assert!(PayloadPower::banded([], true, true).is_err());
        assert!(
            PayloadPower::banded([(f64::NAN, w(1.0)), (f64::INFINITY, w(0.0))], true, true)
                .is_err()
        );
        assert!(
            PayloadPower::banded(
                [(5.0, w(1.0)), (5.0, w(2.0)), (f64::INFINITY, w(0.0))],
                true,
                true
            )
            .is_err()
        );
        // The unbounded band serialises as null, not as a number JSON cannot hold.
        let json = serde_json::to_value(&p).unwrap();
        assert!(json["bands"][2]["until_depth_m"].is_null(), "{json}");
        assert_eq!(json["bands"][0]["until_depth_m"], 50.0);
    }

    #[test]
    fn scaling_a_plan_scales_every_band() {
        let plan = with_sensors(
            r#"[{ name = "GPCTD", zones = [{ until_depth_m = 100, phases = ["descent"] }] }]"#,
        )
        .unwrap();
        let r = plan.validate(&SeaExplorer::default_config(), "t").unwrap();
        let scaled = r.with_payload_power_scaled(1.5);
        assert!(
            (scaled.payloads[0].sensors_w_at(Phase::Descent, 50.0) - 1.5 * GPCTD_W).abs() < 1e-15
        );
        assert_eq!(scaled.payloads[0].sensors_w_at(Phase::Descent, 150.0), 0.0);
    }
}
