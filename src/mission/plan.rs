//! The mission plan: waypoints, flight and payload profiles, segments, battery and options.
//!
//! One schema, read from TOML or JSON (`examples/` has both). Parsing checks the shape;
//! [`MissionPlan::validate`] checks the meaning against a vehicle (every reference resolves,
//! every profile has a steady glide, the segments chain) and names the field that is wrong.

use crate::dive::{CyclePlan, PayloadPower, TimeStep};
use crate::geo::{GeoPoint, PositionUpdate};
use crate::vehicle::{ActivePhases, GlideDirection, Phase, Vehicle, VerticalTarget};
use chrono::{DateTime, Utc};
use serde::{Deserialize, Serialize};

/// A mission plan, as written by a pilot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionPlan {
    pub name: String,
    /// Launch time (RFC 3339, UTC).
    pub start_time: DateTime<Utc>,
    /// Launch position; defaults to the first segment's `from` waypoint.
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
    pub segments: Vec<Segment>,
}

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

/// A sensor of the vehicle's catalogue, in its default phases or in the phases listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SensorUse {
    Default(String),
    Phases { name: String, phases: Vec<String> },
}

impl SensorUse {
    pub fn name(&self) -> &str {
        match self {
            SensorUse::Default(n) | SensorUse::Phases { name: n, .. } => n,
        }
    }
}

/// A leg of the plan: from one waypoint to another with a flight and a payload profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    pub from: WaypointRef,
    pub to: WaypointRef,
    pub navigation_profile: String,
    pub payload_profile: String,
}

/// A waypoint by name or by index (0-based) in `waypoints`.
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
}

fn default_from_dive() -> u32 {
    2
}

impl Default for CurrentCompensation {
    fn default() -> Self {
        Self {
            enabled: true,
            from_dive: default_from_dive(),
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

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a plan always serialises to TOML")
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
        if self.segments.is_empty() {
            return Err(err("segments".into(), "the plan has no segments".into()));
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
            if !w.position().is_valid() || w.lon_deg.abs() > 180.0 {
                return Err(err(
                    format!("waypoints[{i}]"),
                    format!(
                        "position ({}, {}) is not a valid latitude/longitude",
                        w.lat_deg, w.lon_deg
                    ),
                ));
            }
            if !(w.validation_distance_m.is_finite() && w.validation_distance_m > 0.0) {
                return Err(err(
                    format!("waypoints[{i}].validation_distance_m"),
                    format!(
                        "must be a positive distance in metres, got {}",
                        w.validation_distance_m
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
            let mut sensors_w = [0.0; 6];
            for (j, s) in p.sensors.iter().enumerate() {
                let field = || format!("payload_profiles[{i}] ('{}').sensors[{j}]", p.name);
                let sensor = vehicle.sensor(s.name()).ok_or_else(|| {
                    err(
                        field(),
                        format!(
                            "unknown sensor '{}'; the vehicle configuration lists {}",
                            s.name(),
                            vehicle
                                .sensors()
                                .iter()
                                .map(|s| s.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
                let phases = match s {
                    SensorUse::Default(_) => sensor.default_phases,
                    SensorUse::Phases { phases, .. } => {
                        ActivePhases::from_names(phases).map_err(|m| err(field(), m))?
                    }
                };
                for (k, &phase) in Phase::ALL.iter().enumerate() {
                    if phases.contains(phase) {
                        sensors_w[k] += sensor.power_w;
                    }
                }
            }
            payloads.push(PayloadPower {
                sensors_w,
                altimeter_on: p.altimeter,
                radio_on: p.radio,
            });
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
        let mut segments = Vec::with_capacity(self.segments.len());
        for (i, s) in self.segments.iter().enumerate() {
            let from = self.waypoint_index(&s.from).ok_or_else(|| {
                err(
                    format!("segments[{i}].from"),
                    format!("no waypoint {}", s.from),
                )
            })?;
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
        let start = self
            .start
            .unwrap_or_else(|| self.waypoints[segments[0].from].position());
        Ok(ResolvedPlan {
            name: self.name.clone(),
            start_time_s: self.start_time.timestamp_millis() as f64 / 1000.0,
            start,
            waypoints: self
                .waypoints
                .iter()
                .map(|w| (w.position(), w.validation_distance_m))
                .collect(),
            waypoint_names: self
                .waypoints
                .iter()
                .enumerate()
                .map(|(i, w)| w.name.clone().unwrap_or_else(|| format!("#{i}")))
                .collect(),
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
    Ok(CyclePlan {
        transitions: vehicle.transitions(&descent, &ascent),
        descent,
        ascent,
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
    /// Position and validation distance (m).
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
}

impl ResolvedPlan {
    /// The same plan with every payload power multiplied by `factor` (the observed
    /// consumption of a glider in operation against the model's).
    pub fn with_payload_power_scaled(&self, factor: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for payload in &mut plan.payloads {
            for w in &mut payload.sensors_w {
                *w *= factor;
            }
        }
        plan
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
