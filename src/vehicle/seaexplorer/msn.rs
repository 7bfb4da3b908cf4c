//! SeaExplorer mission files (`.msn`), read into a [`MissionPlan`].
//!
//! A `.msn` is the file a pilot loads on a SeaExplorer. Reading it lets glidepath simulate the
//! mission the glider will actually fly, instead of a plan retyped from it. The format:
//!
//! - `key=value` settings (`msn.id=9`, `msn.inflection.altitude=30`, ...), `#` comments and
//!   blank lines;
//! - a `[profiles]` section of named flight profiles,
//!   `p1=saw(PU-10; PD+10; ZT10; ZB30; BU+200; BD-200)` (pitches up and down, top and bottom
//!   turn-around depths, ballasts up and down);
//! - a `[path]` section of waypoints, each with the profile flown towards it,
//!   `g1=wp(x552.277, y4349.2197);p1;`: x is the longitude and y the latitude in the glider's
//!   NMEA `DDMM.mmm` form, negative west and south.
//!
//! What is read into the plan:
//!
//! | `.msn` | plan |
//! |---|---|
//! | `[profiles]` entry | one navigation profile of the same name, `saw` set to its text |
//! | `msn.inflection.surfaceDepth` (m) | every profile's `z_surface_m` |
//! | `msn.inflection.altitude` (m, altimeter safety distance) | every profile's `altimeter_safety_m` |
//! | `msn.cycle.surfacingRate` (yos per surfacing) | every profile's `yos_per_surfacing` |
//! | `[path]` entry | a waypoint named after its key, and the segment towards it (from the launch position for the first) flown with the profile it names |
//! | `msn.id` | the plan name `msn <id>` (unless the options name it) |
//!
//! `msn.cycle.total` (the number of dives) is NOT applied: the plan schema has no dive limit,
//! so the simulated mission ends when the path is done or another limit stops it; a note says
//! so. Other settings (zero setup, surfacing actuator settings, default heading, and any key
//! glidepath does not know) are ignored and listed in [`MsnPlan::notes`] for the user to see.
//!
//! A `.msn` holds no launch position, time, battery pack, waypoint validation distance, surface
//! time or payload: those come from [`MsnOptions`]. The payload profile every segment flies is
//! the options' (for instance one read from the glider's `seapayload.cfg` by
//! [`read_seapayload`](crate::vehicle::seaexplorer::formats::seapayload::read_seapayload)), or
//! by default the altimeter and the radio alone. Every error names the line and what is
//! wrong; no input makes the reader panic (a property test feeds it random and mutated files).

use crate::geo::GeoPoint;
use crate::mission::plan::{
    MissionPlan, NavigationProfile, PayloadProfile, START_WAYPOINT, Segment, Waypoint, WaypointRef,
    parse_saw,
};
use crate::vehicle::seaexplorer::logs::nmea_to_degrees;
use chrono::{DateTime, Utc};

/// Validation distance given to every waypoint of a `.msn` unless the options say otherwise, m.
/// A `.msn` has none (the glider's own validation radius is a configuration setting).
pub const DEFAULT_VALIDATION_DISTANCE_M: f64 = 500.0;

/// Name of the payload profile of a plan read from a `.msn`, unless the options name another.
pub const DEFAULT_PAYLOAD_PROFILE: &str = "msn-payload";

/// What a `.msn` does not say, filled in by the caller.
#[derive(Debug, Clone, PartialEq)]
pub struct MsnOptions {
    /// Plan name; `None` for `msn <msn.id>`.
    pub name: Option<String>,
    /// Launch time.
    pub start_time: DateTime<Utc>,
    /// Launch position: required, a `.msn` has none.
    pub start: GeoPoint,
    /// A battery pack of the vehicle configuration.
    pub battery_pack: String,
    /// Validation distance of every waypoint, m ([`DEFAULT_VALIDATION_DISTANCE_M`], 500 m, by
    /// default).
    pub validation_distance_m: f64,
    /// Time at the surface, s; `None` for the plan schema's default (600 s).
    pub surface_time_s: Option<f64>,
    /// The payload profile every segment flies instead of the default
    /// ([`MsnOptions::default_payload`]: altimeter and radio on, no sensors); `None` (as
    /// `MsnOptions::new` sets it) for the default.
    pub payload: Option<PayloadProfile>,
}

impl MsnOptions {
    /// Options with the defaults: name from `msn.id`, 500 m validation distance, the schema's
    /// surface time, and the default payload (altimeter and radio only).
    pub fn new(
        start_time: DateTime<Utc>,
        start: GeoPoint,
        battery_pack: impl Into<String>,
    ) -> Self {
        Self {
            name: None,
            start_time,
            start,
            battery_pack: battery_pack.into(),
            validation_distance_m: DEFAULT_VALIDATION_DISTANCE_M,
            surface_time_s: None,
            payload: None,
        }
    }

    /// The payload flown without one in the options: [`DEFAULT_PAYLOAD_PROFILE`], altimeter
    /// and radio on, no sensors.
    pub fn default_payload() -> PayloadProfile {
        PayloadProfile {
            name: DEFAULT_PAYLOAD_PROFILE.into(),
            altimeter: true,
            radio: true,
            sensors: Vec::new(),
        }
    }

    /// The payload profile every segment flies: the options' own, or the default.
    pub fn payload_profile(&self) -> PayloadProfile {
        self.payload.clone().unwrap_or_else(Self::default_payload)
    }
}

/// A `.msn` read into a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct MsnPlan {
    pub plan: MissionPlan,
    /// What was not applied, or came from the options rather than the file, one sentence each
    /// (`line N: ...` when a line is concerned), for the user to read.
    pub notes: Vec<String>,
    /// The line (1-based) of each navigation profile of the plan.
    pub profile_lines: Vec<usize>,
    /// The line (1-based) of each waypoint of the plan; segment `i` leads to waypoint `i`.
    pub waypoint_lines: Vec<usize>,
}

impl MsnPlan {
    /// The `.msn` line behind a field of the converted plan (`navigation_profiles[0] ('p1').saw`,
    /// `waypoints[1]`, `segments[2].navigation_profile`), to point errors found when the plan is
    /// validated back at the file.
    pub fn source_line(&self, field: &str) -> Option<usize> {
        let index = |prefix: &str| -> Option<usize> {
            let rest = field.strip_prefix(prefix)?.strip_prefix('[')?;
            rest.split(']').next()?.parse().ok()
        };
        if let Some(i) = index("navigation_profiles") {
            return self.profile_lines.get(i).copied();
        }
        index("waypoints")
            .or_else(|| index("segments"))
            .and_then(|i| self.waypoint_lines.get(i).copied())
    }
}

/// A `.msn` that cannot be read, or options that do not make sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MsnError {
    /// A line of the file is wrong.
    #[error("{origin}: line {line}: {message}")]
    Line {
        origin: String,
        line: usize,
        message: String,
    },
    /// The file as a whole is wrong (it has no path).
    #[error("{origin}: {message}")]
    File { origin: String, message: String },
    /// An option is wrong; `option` is the [`MsnOptions`] field.
    #[error("{origin}: option {option}: {message}")]
    Option {
        origin: String,
        option: &'static str,
        message: String,
    },
}

/// One `[path]` entry.
struct PathEntry {
    name: String,
    lat_deg: f64,
    lon_deg: f64,
    profile: String,
    line: usize,
}

/// One `[profiles]` entry.
struct ProfileEntry {
    name: String,
    saw: String,
    line: usize,
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Settings,
    Profiles,
    Path,
    /// A section glidepath does not read.
    Other,
}

/// The settings that go into the plan, with their lines.
#[derive(Default)]
struct Settings {
    id: Option<String>,
    surface_depth_m: Option<f64>,
    altimeter_safety_m: Option<f64>,
    yos_per_surfacing: Option<u32>,
    /// Seen keys (lower case) and their lines, to refuse a key given twice.
    seen: Vec<(String, usize)>,
    /// Known settings the simulator does not use, as `key=value (line N)`.
    unused: Vec<String>,
}

/// Reads a `.msn` file's text into a plan. `origin` names it in errors.
pub fn read_msn(text: &str, origin: &str, options: &MsnOptions) -> Result<MsnPlan, MsnError> {
    check_options(options, origin)?;
    let line_error = |line: usize, message: String| MsnError::Line {
        origin: origin.into(),
        line,
        message,
    };
    let mut section = Section::Settings;
    let mut settings = Settings::default();
    let mut profiles: Vec<ProfileEntry> = Vec::new();
    let mut path: Vec<PathEntry> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let raw = if k == 0 {
            raw.strip_prefix('\u{feff}').unwrap_or(raw)
        } else {
            raw
        };
        // `#` starts a comment anywhere: no value of the format contains one.
        let content = raw.split('#').next().unwrap_or_default().trim();
        if content.is_empty() {
            continue;
        }
        if let Some(inner) = content.strip_prefix('[') {
            let name = inner.strip_suffix(']').map(str::trim).ok_or_else(|| {
                line_error(
                    line,
                    format!("'{content}' is not a section header: write [profiles] or [path]"),
                )
            })?;
            section = match name.to_ascii_lowercase().as_str() {
                "profiles" => Section::Profiles,
                "path" => Section::Path,
                _ => {
                    notes.push(format!(
                        "line {line}: section [{name}] is not read by glidepath; its lines are ignored"
                    ));
                    Section::Other
                }
            };
            continue;
        }
        let (key, value) = content.split_once('=').ok_or_else(|| {
            line_error(
                line,
                format!("'{content}' is not of the form key=value (or a [section])"),
            )
        })?;
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(line_error(
                line,
                format!("'{content}' has no key before '='"),
            ));
        }
        match section {
            Section::Settings => {
                read_setting(&mut settings, &mut notes, key, value, line)
                    .map_err(|m| line_error(line, m))?;
            }
            Section::Profiles => {
                if let Some(first) = profiles.iter().find(|p| p.name == key) {
                    return Err(line_error(
                        line,
                        format!(
                            "profile '{key}' is defined twice (first on line {})",
                            first.line
                        ),
                    ));
                }
                let saw = read_profile(key, value).map_err(|m| line_error(line, m))?;
                profiles.push(ProfileEntry {
                    name: key.into(),
                    saw,
                    line,
                });
            }
            Section::Path => {
                if let Some(first) = path.iter().find(|p| p.name == key) {
                    return Err(line_error(
                        line,
                        format!(
                            "waypoint '{key}' is in the path twice (first on line {})",
                            first.line
                        ),
                    ));
                }
                let entry = read_path_entry(key, value, line).map_err(|m| line_error(line, m))?;
                path.push(entry);
            }
            Section::Other => {}
        }
    }
    if path.is_empty() {
        return Err(MsnError::File {
            origin: origin.into(),
            message: "the file has no path: a [path] section with at least one \
                      g1=wp(x..., y...);p1; waypoint is needed"
                .into(),
        });
    }
    for entry in &path {
        if !profiles.iter().any(|p| p.name == entry.profile) {
            let defined: Vec<&str> = profiles.iter().map(|p| p.name.as_str()).collect();
            return Err(line_error(
                entry.line,
                format!(
                    "waypoint '{}' is flown with profile '{}', which [profiles] does not define ({})",
                    entry.name,
                    entry.profile,
                    if defined.is_empty() {
                        "it defines none".to_string()
                    } else {
                        format!("it defines {}", defined.join(", "))
                    }
                ),
            ));
        }
    }
    for p in &profiles {
        if !path.iter().any(|e| e.profile == p.name) {
            notes.push(format!(
                "line {}: profile '{}' is defined but no waypoint of the path flies it",
                p.line, p.name
            ));
        }
    }
    build_plan(origin, options, settings, profiles, path, notes)
}

fn check_options(options: &MsnOptions, origin: &str) -> Result<(), MsnError> {
    let err = |option: &'static str, message: String| MsnError::Option {
        origin: origin.into(),
        option,
        message,
    };
    let s = options.start;
    if !s.is_valid() || s.lon_deg.abs() > 180.0 {
        return Err(err(
            "start",
            format!(
                "({}, {}) is not a valid latitude/longitude",
                s.lat_deg, s.lon_deg
            ),
        ));
    }
    let d = options.validation_distance_m;
    if !(d.is_finite() && d > 0.0) {
        return Err(err(
            "validation_distance_m",
            format!("must be a positive distance in metres, got {d}"),
        ));
    }
    if let Some(t) = options.surface_time_s {
        if !(t.is_finite() && (0.0..=86_400.0).contains(&t)) {
            return Err(err(
                "surface_time_s",
                format!("must be 0 to 86400 s, got {t}"),
            ));
        }
    }
    if options.battery_pack.trim().is_empty() {
        return Err(err("battery_pack", "is empty: name a battery pack".into()));
    }
    if options.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(err("name", "is empty".into()));
    }
    if let Some(p) = &options.payload {
        if p.name.trim().is_empty() {
            return Err(err("payload", "the payload profile has no name".into()));
        }
    }
    Ok(())
}

fn number(key: &str, value: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{key}: '{value}' is not a number")),
    }
}

fn read_setting(
    settings: &mut Settings,
    notes: &mut Vec<String>,
    key: &str,
    value: &str,
    line: usize,
) -> Result<(), String> {
    let lower = key.to_ascii_lowercase();
    if let Some((_, first)) = settings.seen.iter().find(|(k, _)| *k == lower) {
        return Err(format!("{key} is given twice (first on line {first})"));
    }
    settings.seen.push((lower.clone(), line));
    let non_negative = |what: &str| -> Result<f64, String> {
        let v = number(key, value)?;
        if v < 0.0 {
            return Err(format!(
                "{key}: the {what} must be zero or positive, got {v}"
            ));
        }
        Ok(v)
    };
    let whole = || -> Result<u32, String> {
        value
            .parse::<u32>()
            .map_err(|_| format!("{key}: '{value}' is not a whole number"))
    };
    match lower.as_str() {
        "msn.id" => settings.id = Some(value.to_string()),
        "msn.inflection.surfacedepth" => {
            settings.surface_depth_m = Some(non_negative("depth where surfacing starts (m)")?);
        }
        "msn.inflection.altitude" => {
            settings.altimeter_safety_m = Some(non_negative("altimeter safety distance (m)")?);
        }
        "msn.cycle.surfacingrate" => {
            let n = whole()?;
            if n == 0 {
                return Err(format!(
                    "{key}: at least one yo per surfacing is needed, got 0"
                ));
            }
            settings.yos_per_surfacing = Some(n);
        }
        "msn.cycle.total" => {
            let n = whole()?;
            notes.push(format!(
                "line {line}: {key}={n} (dives) is not applied: the plan schema has no dive \
                 limit, so the simulation ends when the path is done or another limit stops it"
            ));
        }
        // Known settings the simulator has no use for: the default heading, the zero setup and
        // the surfacing actuator settings (the vehicle configuration models those).
        "msn.heading" | "msn.lin.base" | "msn.ang.desc.base" | "msn.ang.asc.base"
        | "msn.bal.base" | "msn.srf.lin" | "msn.srf.ang" | "msn.srf.bal" => {
            settings.unused.push(format!("{key}={value} (line {line})"));
        }
        _ if lower.starts_with("msn.") => {
            notes.push(format!("line {line}: unknown key {key}, ignored"));
        }
        _ => notes.push(format!(
            "line {line}: '{key}' is not a msn.* setting, ignored"
        )),
    }
    Ok(())
}

/// A `[profiles]` value: a `saw(...)` whose keys parse.
fn read_profile(name: &str, value: &str) -> Result<String, String> {
    let saw = value.trim_end_matches(';').trim();
    if !saw.get(..4).is_some_and(|p| p.eq_ignore_ascii_case("saw(")) {
        return Err(format!(
            "profile '{name}': only saw(PU..; PD..; ZT..; ZB..; BU..; BD..) profiles are read, got '{value}'"
        ));
    }
    // `parse_saw` wants the lower-case prefix.
    let saw = format!("saw({}", &saw[4..]);
    parse_saw(&saw).map_err(|m| format!("profile '{name}': {m}"))?;
    Ok(saw)
}

/// A `[path]` value: `wp(x..., y...);profile;`.
fn read_path_entry(name: &str, value: &str, line: usize) -> Result<PathEntry, String> {
    if name == START_WAYPOINT {
        return Err(format!(
            "'{START_WAYPOINT}' is reserved for the launch position: give this waypoint another name"
        ));
    }
    let mut parts = value.split(';').map(str::trim).filter(|p| !p.is_empty());
    let command = parts
        .next()
        .ok_or_else(|| format!("'{name}' has no path command: write {name}=wp(x..., y...);p1;"))?;
    let lower = command.to_ascii_lowercase();
    // ASCII lower-casing keeps byte offsets, so the arguments are cut from the original text.
    let args = (lower.starts_with("wp(") && lower.ends_with(')'))
        .then(|| &command[3..command.len() - 1])
        .ok_or_else(|| {
            let head = command.split('(').next().unwrap_or(command).trim();
            if head.eq_ignore_ascii_case("wp") {
                format!("'{command}' is not of the form wp(x..., y...)")
            } else {
                format!(
                    "unknown path command '{command}': glidepath reads wp(x..., y...) waypoints only"
                )
            }
        })?;
    let (mut x, mut y) = (None, None);
    for arg in args.split(',').map(str::trim).filter(|a| !a.is_empty()) {
        let mut chars = arg.chars();
        let axis = chars.next();
        let text = chars.as_str().trim();
        let slot = match axis {
            Some('x' | 'X') => &mut x,
            Some('y' | 'Y') => &mut y,
            _ => {
                return Err(format!(
                    "'{arg}' in '{command}': a waypoint has x (longitude) and y (latitude) only"
                ));
            }
        };
        let v = number(arg, text)?;
        if slot.replace(v).is_some() {
            return Err(format!("'{command}' gives {} twice", &arg[..1]));
        }
    }
    let lon_nmea = x.ok_or_else(|| format!("'{command}' has no x (longitude, DDDMM.mmm)"))?;
    let lat_nmea = y.ok_or_else(|| format!("'{command}' has no y (latitude, DDMM.mmm)"))?;
    let lon_deg = degrees(lon_nmea, 180.0, 'x', "longitude")?;
    let lat_deg = degrees(lat_nmea, 90.0, 'y', "latitude")?;
    let profile = parts.next().ok_or_else(|| {
        format!(
            "waypoint '{name}' names no profile to fly towards it: write {name}=wp(x..., y...);p1;"
        )
    })?;
    if let Some(extra) = parts.next() {
        return Err(format!(
            "waypoint '{name}': unexpected '{extra}' after the profile '{profile}'"
        ));
    }
    Ok(PathEntry {
        name: name.into(),
        lat_deg,
        lon_deg,
        profile: profile.into(),
        line,
    })
}

/// NMEA `[D]DDMM.mmm` (negative west/south) to degrees, refusing minutes of 60 or more and
/// positions beyond `limit`.
fn degrees(nmea: f64, limit: f64, axis: char, what: &str) -> Result<f64, String> {
    let magnitude = nmea.abs();
    let whole_degrees = (magnitude / 100.0).trunc();
    let minutes = magnitude - whole_degrees * 100.0;
    if minutes >= 60.0 {
        return Err(format!(
            "{axis}{nmea}: {minutes:.4} minutes is not below 60 (positions are DDMM.mmm)"
        ));
    }
    let deg = nmea_to_degrees(nmea);
    if !(deg.is_finite() && deg.abs() <= limit) {
        return Err(format!(
            "{axis}{nmea} is {deg}°, not a valid {what} (positions are DDMM.mmm)"
        ));
    }
    Ok(deg)
}

/// A navigation profile with the plan schema's defaults (taken from the schema itself, so they
/// cannot drift apart).
fn default_profile(name: &str) -> Result<NavigationProfile, String> {
    serde_json::from_value(serde_json::json!({ "name": name }))
        .map_err(|e| format!("the plan schema's navigation profile defaults: {e}"))
}

fn build_plan(
    origin: &str,
    options: &MsnOptions,
    settings: Settings,
    profiles: Vec<ProfileEntry>,
    path: Vec<PathEntry>,
    mut notes: Vec<String>,
) -> Result<MsnPlan, MsnError> {
    let file_error = |message: String| MsnError::File {
        origin: origin.into(),
        message,
    };
    let mut navigation_profiles = Vec::with_capacity(profiles.len());
    for p in &profiles {
        let mut profile = default_profile(&p.name).map_err(file_error)?;
        profile.saw = Some(p.saw.clone());
        if let Some(z) = settings.surface_depth_m {
            profile.z_surface_m = z;
        }
        if let Some(a) = settings.altimeter_safety_m {
            profile.altimeter_safety_m = a;
        }
        if let Some(sr) = settings.yos_per_surfacing {
            profile.yos_per_surfacing = sr;
        }
        if let Some(t) = options.surface_time_s {
            profile.surface_time_s = t;
        }
        navigation_profiles.push(profile);
    }
    if !settings.unused.is_empty() {
        notes.push(format!(
            "not used by the simulator (default heading, zero setup and surfacing actuator \
             settings: the vehicle configuration models trim and surfacing): {}",
            settings.unused.join(", ")
        ));
    }
    let defaults = default_profile("defaults").map_err(file_error)?;
    for (missing, key, value) in [
        (
            settings.surface_depth_m.is_none(),
            "msn.inflection.surfaceDepth",
            format!("{} m", defaults.z_surface_m),
        ),
        (
            settings.altimeter_safety_m.is_none(),
            "msn.inflection.altitude",
            format!("{} m", defaults.altimeter_safety_m),
        ),
        (
            settings.yos_per_surfacing.is_none(),
            "msn.cycle.surfacingRate",
            format!("{}", defaults.yos_per_surfacing),
        ),
    ] {
        if missing {
            notes.push(format!(
                "{key} is not given: the plan's default {value} applies"
            ));
        }
    }
    let surface_time_s = options.surface_time_s.unwrap_or(defaults.surface_time_s);
    let payload = options.payload_profile();
    notes.push(format!(
        "not in a .msn, from the options: launch at ({:.5}, {:.5}) on {}, battery pack {}, \
         {} m validation distance at every waypoint, {} s at the surface, payload '{}'{}",
        options.start.lat_deg,
        options.start.lon_deg,
        options
            .start_time
            .to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
        options.battery_pack,
        options.validation_distance_m,
        surface_time_s,
        payload.name,
        if options.payload.is_none() {
            " (altimeter and radio, no sensors)"
        } else {
            ""
        }
    ));
    let waypoints: Vec<Waypoint> = path
        .iter()
        .map(|e| Waypoint {
            name: Some(e.name.clone()),
            lat_deg: e.lat_deg,
            lon_deg: e.lon_deg,
            validation_distance_m: options.validation_distance_m,
        })
        .collect();
    let segments: Vec<Segment> = path
        .iter()
        .enumerate()
        .map(|(i, e)| Segment {
            from: if i == 0 {
                WaypointRef::Name(START_WAYPOINT.into())
            } else {
                WaypointRef::Name(path[i - 1].name.clone())
            },
            to: WaypointRef::Name(e.name.clone()),
            navigation_profile: e.profile.clone(),
            payload_profile: payload.name.clone(),
        })
        .collect();
    let name = options.name.clone().unwrap_or_else(|| match &settings.id {
        Some(id) if !id.is_empty() => format!("msn {id}"),
        _ => "msn".to_string(),
    });
    // The remaining keys take the schema's defaults, as a plan file that omits them would.
    let plan = MissionPlan {
        name,
        start_time: options.start_time,
        start: Some(options.start),
        battery_pack: options.battery_pack.clone(),
        initial_charge_percent: 100.0,
        seed: 0,
        time_step: Default::default(),
        position_update: Default::default(),
        current_compensation: Default::default(),
        limits: Default::default(),
        waypoints,
        navigation_profiles,
        payload_profiles: vec![payload],
        segments,
    };
    Ok(MsnPlan {
        plan,
        notes,
        profile_lines: profiles.iter().map(|p| p.line).collect(),
        waypoint_lines: path.iter().map(|e| e.line).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use proptest::prelude::*;

    /// A small mission written for these tests: two waypoints south of Toulon, two profiles.
    const EXAMPLE: &str = "\
# test mission for glidepath
msn.id=42
msn.inflection.altitude=20
msn.inflection.surfaceDepth=5   # start surfacing at 5 m
msn.cycle.total=12
msn.cycle.surfacingRate=2
msn.srf.bal=+450
msn.future.setting=7

[profiles]
shallow=saw(PU-15; PD+15; ZT8; ZB150; BU+250; BD-250)
deep=saw(PU-20; PD+20; ZT10; ZB500; BU+300; BD-300)

[path]
a=wp(x600.000, y4300.000);shallow;
b=wp(x610.500, y4245.300);deep;
";

    fn options() -> MsnOptions {
        MsnOptions::new(
            "2024-05-01T08:00:00Z".parse().unwrap(),
            GeoPoint::new(43.05, 5.95),
            "li-ion-standard",
        )
    }

    fn read(text: &str) -> Result<MsnPlan, MsnError> {
        read_msn(text, "test.msn", &options())
    }

    fn line_error(text: &str) -> (usize, String) {
        match read(text) {
            Err(MsnError::Line { line, message, .. }) => (line, message),
            other => panic!("expected a line error, got {other:?}"),
        }
    }

    #[test]
    fn the_example_reads_into_a_plan() {
        let r = read(EXAMPLE).unwrap();
        let p = &r.plan;
        assert_eq!(p.name, "msn 42");
        assert_eq!(p.start, Some(GeoPoint::new(43.05, 5.95)));
        assert_eq!(p.battery_pack, "li-ion-standard");
        let names: Vec<_> = p
            .waypoints
            .iter()
            .map(|w| w.name.clone().unwrap())
            .collect();
        assert_eq!(names, ["a", "b"]);
        assert!((p.waypoints[0].lat_deg - 43.0).abs() < 1e-12);
        assert!((p.waypoints[0].lon_deg - 6.0).abs() < 1e-12);
        assert!((p.waypoints[1].lat_deg - (42.0 + 45.3 / 60.0)).abs() < 1e-12);
        assert!((p.waypoints[1].lon_deg - (6.0 + 10.5 / 60.0)).abs() < 1e-12);
        assert!(p.waypoints.iter().all(|w| w.validation_distance_m == 500.0));
        assert_eq!(p.navigation_profiles.len(), 2);
        let deep = &p.navigation_profiles[1];
        assert_eq!(deep.name, "deep");
        assert_eq!(
            deep.saw.as_deref(),
            Some("saw(PU-20; PD+20; ZT10; ZB500; BU+300; BD-300)")
        );
        assert_eq!(
            (
                deep.z_surface_m,
                deep.altimeter_safety_m,
                deep.yos_per_surfacing
            ),
            (5.0, 20.0, 2)
        );
        assert_eq!(deep.surface_time_s, 600.0);
        assert_eq!(deep.pitch_deg, None);
        assert_eq!(p.payload_profiles.len(), 1);
        let payload = &p.payload_profiles[0];
        assert!(payload.altimeter && payload.radio && payload.sensors.is_empty());
        let legs: Vec<_> = p
            .segments
            .iter()
            .map(|s| {
                (
                    s.from.to_string(),
                    s.to.to_string(),
                    s.navigation_profile.as_str(),
                )
            })
            .collect();
        assert_eq!(
            legs,
            [
                ("'start'".to_string(), "'a'".to_string(), "shallow"),
                ("'a'".to_string(), "'b'".to_string(), "deep")
            ]
        );
        assert_eq!(r.profile_lines, [11, 12]);
        assert_eq!(r.waypoint_lines, [15, 16]);
        // It validates, and the segments fly from the launch position.
        let resolved = p
            .validate(&SeaExplorer::default_config(), "test.msn")
            .unwrap();
        assert_eq!(resolved.waypoint_names, ["a", "b", "start"]);
        assert_eq!(resolved.cycle_plans[0].z_bottom_m, 150.0);
        assert_eq!(resolved.cycle_plans[1].descent.pitch_deg, 20.0);
    }

    #[test]
    fn notes_report_what_is_not_applied() {
        let notes = read(EXAMPLE).unwrap().notes;
        let has = |needle: &str| notes.iter().any(|n| n.contains(needle));
        assert!(has("line 5: msn.cycle.total=12"), "{notes:?}");
        assert!(has("no dive limit"), "{notes:?}");
        assert!(has("msn.srf.bal=+450 (line 7)"), "{notes:?}");
        assert!(has("line 8: unknown key msn.future.setting"), "{notes:?}");
        assert!(has("500 m validation distance"), "{notes:?}");
        // Every profile is flown: no note about an unused one.
        assert!(!has("no waypoint of the path flies it"), "{notes:?}");
        let unused = EXAMPLE.replace("b=wp(x610.500, y4245.300);deep;", "");
        let notes = read(&unused).unwrap().notes;
        assert!(
            notes.iter().any(|n| n.contains("line 12: profile 'deep'")),
            "{notes:?}"
        );
    }

    #[test]
    fn options_fill_in_what_the_file_lacks() {
        let mut o = options();
        o.name = Some("trial".into());
        o.validation_distance_m = 1200.0;
        o.surface_time_s = Some(300.0);
        o.payload = Some(PayloadProfile {
            name: "ctd".into(),
            sensors: vec![crate::mission::plan::SensorUse::Default("GPCTD".into())],
            ..MsnOptions::default_payload()
        });
        let p = read_msn(EXAMPLE, "test.msn", &o).unwrap().plan;
        assert_eq!(p.name, "trial");
        assert!(
            p.waypoints
                .iter()
                .all(|w| w.validation_distance_m == 1200.0)
        );
        assert!(
            p.navigation_profiles
                .iter()
                .all(|n| n.surface_time_s == 300.0)
        );
        assert_eq!(p.payload_profiles.len(), 1);
        assert_eq!(p.payload_profiles[0].name, "ctd");
        assert_eq!(p.payload_profiles[0].sensors.len(), 1);
        assert!(p.segments.iter().all(|s| s.payload_profile == "ctd"));
        p.validate(&SeaExplorer::default_config(), "test.msn")
            .unwrap();
        // Without msn.id the name is plain.
        let p = read(&EXAMPLE.replace("msn.id=42", "")).unwrap().plan;
        assert_eq!(p.name, "msn");
    }

    #[test]
    fn bad_options_name_the_option() {
        let opt = |f: &dyn Fn(&mut MsnOptions)| {
            let mut o = options();
            f(&mut o);
            match read_msn(EXAMPLE, "test.msn", &o) {
                Err(MsnError::Option { option, .. }) => option,
                other => panic!("expected an option error, got {other:?}"),
            }
        };
        assert_eq!(opt(&|o| o.start = GeoPoint::new(95.0, 5.0)), "start");
        assert_eq!(opt(&|o| o.start = GeoPoint::new(43.0, 200.0)), "start");
        assert_eq!(
            opt(&|o| o.validation_distance_m = 0.0),
            "validation_distance_m"
        );
        assert_eq!(
            opt(&|o| o.validation_distance_m = f64::NAN),
            "validation_distance_m"
        );
        assert_eq!(opt(&|o| o.surface_time_s = Some(-1.0)), "surface_time_s");
        assert_eq!(opt(&|o| o.battery_pack = " ".into()), "battery_pack");
        assert_eq!(
            opt(&|o| {
                o.payload = Some(PayloadProfile {
                    name: "".into(),
                    ..MsnOptions::default_payload()
                })
            }),
            "payload"
        );
    }

    #[test]
    fn negative_positions_are_west_and_south() {
        let text = "[profiles]\np=saw(PU-20; PD+20; ZB200; BU+250; BD-250)\n[path]\nw=wp(x-130.5, y-3330.6);p;\n";
        let p = read(text).unwrap().plan;
        assert!((p.waypoints[0].lon_deg + (1.0 + 30.5 / 60.0)).abs() < 1e-12);
        assert!((p.waypoints[0].lat_deg + (33.0 + 30.6 / 60.0)).abs() < 1e-12);
    }

    #[test]
    fn line_errors_name_the_line_and_the_problem() {
        let swap = |from: &str, to: &str| {
            assert!(EXAMPLE.contains(from), "{from}");
            EXAMPLE.replace(from, to)
        };
        let (line, m) = line_error(&swap(";shallow;", ";shallow;\nc=yo(10, 20);deep;"));
        assert_eq!(line, 16);
        assert!(m.contains("unknown path command 'yo(10, 20)'"), "{m}");
        let (line, m) = line_error(&swap("x600.000, y4300.000", "x600.000"));
        assert_eq!(line, 15);
        assert!(m.contains("no y (latitude"), "{m}");
        let (line, m) = line_error(&swap("x610.500, ", ""));
        assert_eq!(line, 16);
        assert!(m.contains("no x (longitude"), "{m}");
        let (line, m) = line_error(&swap(";deep;", ";steep;"));
        assert_eq!(line, 16);
        assert!(
            m.contains("profile 'steep'") && m.contains("it defines shallow, deep"),
            "{m}"
        );
        let (line, m) = line_error(&swap("altitude=20", "altitude=twenty"));
        assert_eq!(line, 3);
        assert!(
            m.contains("msn.inflection.altitude: 'twenty' is not a number"),
            "{m}"
        );
        let (line, m) = line_error(&swap("surfacingRate=2", "surfacingRate=1.5"));
        assert_eq!(line, 6);
        assert!(m.contains("not a whole number"), "{m}");
        let (line, m) = line_error(&swap("surfaceDepth=5", "surfaceDepth=-5"));
        assert_eq!(line, 4);
        assert!(m.contains("zero or positive"), "{m}");
        let (line, m) = line_error(&swap("ZB150", "ZBdeep"));
        assert_eq!(line, 11);
        assert!(
            m.contains("profile 'shallow'") && m.contains("not a number"),
            "{m}"
        );
        let (line, m) = line_error(&swap("deep=saw(", "deep=yo("));
        assert_eq!(line, 12);
        assert!(m.contains("only saw("), "{m}");
        let (line, m) = line_error(&swap("y4245.300", "y4265.300"));
        assert_eq!(line, 16);
        assert!(m.contains("not below 60"), "{m}");
        let (line, m) = line_error(&swap("y4245.300", "y9245.300"));
        assert_eq!(line, 16);
        assert!(m.contains("not a valid latitude"), "{m}");
        let (line, m) = line_error(&swap("x610.500", "x18100.000"));
        assert_eq!(line, 16);
        assert!(m.contains("x18100 is 181°, not a valid longitude"), "{m}");
        let (line, m) = line_error(&swap("x610.500", "xNaN"));
        assert_eq!(line, 16);
        assert!(m.contains("not a number"), "{m}");
        let (line, m) = line_error(&swap(";deep;", ";"));
        assert_eq!(line, 16);
        assert!(m.contains("names no profile"), "{m}");
        let (line, m) = line_error(&swap(";deep;", ";deep;extra;"));
        assert_eq!(line, 16);
        assert!(m.contains("unexpected 'extra'"), "{m}");
        let (line, m) = line_error(&swap("b=wp", "a=wp"));
        assert_eq!(line, 16);
        assert!(m.contains("twice (first on line 15)"), "{m}");
        let (line, m) = line_error(&swap("b=wp", "start=wp"));
        assert_eq!(line, 16);
        assert!(m.contains("reserved"), "{m}");
        let (line, m) = line_error(&swap("msn.id=42", "msn.id=42\nmsn.ID=43"));
        assert_eq!(line, 3);
        assert!(m.contains("twice"), "{m}");
        let (line, m) = line_error(&swap("[path]", "[path"));
        assert_eq!(line, 14);
        assert!(m.contains("section header"), "{m}");
        let (line, m) = line_error(&swap("msn.id=42", "just words"));
        assert_eq!(line, 2);
        assert!(m.contains("key=value"), "{m}");
        let (line, m) = line_error(&swap("x600.000, y4300.000", "x600, y4300, z10"));
        assert_eq!(line, 15);
        assert!(m.contains("'z10'"), "{m}");
    }

    #[test]
    fn a_file_without_a_path_is_refused() {
        let no_path = &EXAMPLE[..EXAMPLE.find("[path]").unwrap()];
        match read(no_path) {
            Err(e @ MsnError::File { .. }) => {
                assert!(
                    e.to_string().starts_with("test.msn: the file has no path"),
                    "{e}"
                )
            }
            other => panic!("expected a file error, got {other:?}"),
        }
        assert!(matches!(read(""), Err(MsnError::File { .. })));
    }

    #[test]
    fn unread_sections_and_crlf_are_tolerated() {
        let text = EXAMPLE
            .replace("[profiles]", "[glider]\nfoo=bar\n\n[profiles]")
            .replace('\n', "\r\n");
        let r = read(&text).unwrap();
        assert_eq!(r.plan.waypoints.len(), 2);
        assert!(
            r.notes.iter().any(|n| n.contains("section [glider]")),
            "{:?}",
            r.notes
        );
    }

    #[test]
    fn validation_errors_map_back_to_their_line() {
        // A bottom deeper than the glider's rating is found by validation, on the converted plan.
        let r = read(&EXAMPLE.replace("ZB500", "ZB5000")).unwrap();
        let e = r
            .plan
            .validate(&SeaExplorer::default_config(), "test.msn")
            .unwrap_err();
        assert!(e.field.starts_with("navigation_profiles[1]"), "{e}");
        assert_eq!(r.source_line(&e.field), Some(12));
        assert_eq!(r.source_line("waypoints[1]"), Some(16));
        assert_eq!(r.source_line("segments[0].navigation_profile"), Some(15));
        assert_eq!(r.source_line("battery_pack"), None);
        assert_eq!(r.source_line("waypoints[9]"), None);
    }

    /// Lines a `.msn` could hold, right or wrong.
    fn any_line() -> impl Strategy<Value = String> {
        prop_oneof![
            "\\PC{0,40}",
            prop::sample::select(EXAMPLE.lines().map(String::from).collect::<Vec<_>>()),
            Just("[path]".to_string()),
            Just("[profiles]".to_string()),
            ("[a-zA-Z.]{0,24}", "[-+0-9.eNa]{0,8}").prop_map(|(k, v)| format!("{k}={v}")),
            (any::<f64>(), any::<f64>(), "[a-z]{0,3}")
                .prop_map(|(x, y, p)| format!("w=wp(x{x}, y{y});{p};")),
            ("[a-z]{1,3}", "[-+0-9.;A-Z ]{0,30}").prop_map(|(n, s)| format!("{n}=saw({s})")),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

        #[test]
        fn random_lines_give_a_plan_or_an_error(lines in prop::collection::vec(any_line(), 0..24)) {
            let text = lines.join("\n");
            if let Ok(r) = read(&text) {
                prop_assert!(!r.plan.waypoints.is_empty());
                prop_assert_eq!(r.plan.segments.len(), r.plan.waypoints.len());
                let _ = r.plan.validate(&SeaExplorer::default_config(), "random.msn");
            }
        }

        #[test]
        fn mutated_examples_give_a_plan_or_an_error(
            at in 0usize..600, insert in "\\PC{0,6}", cut in 0usize..12, drop in 0usize..20,
        ) {
            let chars: Vec<char> = EXAMPLE.chars().collect();
            let at = at.min(chars.len());
            let end = (at + cut).min(chars.len());
            let mutated: String = chars[..at]
                .iter()
                .chain(insert.chars().collect::<Vec<_>>().iter())
                .chain(chars[end..].iter())
                .collect();
            let dropped: String = mutated
                .lines()
                .enumerate()
                .filter(|(i, _)| *i != drop)
                .map(|(_, l)| format!("{l}\n"))
                .collect();
            for text in [mutated.as_str(), dropped.as_str()] {
                if let Ok(r) = read(text) {
                    let _ = r.plan.validate(&SeaExplorer::default_config(), "mutated.msn");
                }
            }
        }

        #[test]
        fn any_options_give_a_plan_or_an_error(
            lat in prop::num::f64::ANY, lon in prop::num::f64::ANY,
            radius in prop::num::f64::ANY, surface in prop::num::f64::ANY,
        ) {
            let mut o = options();
            o.start = GeoPoint::new(lat, lon);
            o.validation_distance_m = radius;
            o.surface_time_s = Some(surface);
            if let Ok(r) = read_msn(EXAMPLE, "test.msn", &o) {
                let _ = r.plan.validate(&SeaExplorer::default_config(), "test.msn");
            }
        }
    }
}
