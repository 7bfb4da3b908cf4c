//! The lines of a `.msn`, one at a time: the `msn.*` settings (refusing a key given twice,
//! noting those not applied), the `[profiles]` `saw(...)` entries and the `[path]`
//! `wp(x..., y...);profile;` entries with their NMEA positions.

use crate::mission::plan::START_WAYPOINT;
use crate::vehicle::seaexplorer::formats::nmea_to_degrees;
use crate::vehicle::seaexplorer::saw::parse_saw;

/// One `[path]` entry.
pub(super) struct PathEntry {
    pub(super) name: String,
    pub(super) lat_deg: f64,
    pub(super) lon_deg: f64,
    pub(super) profile: String,
    pub(super) line: usize,
}

/// One `[profiles]` entry.
pub(super) struct ProfileEntry {
    pub(super) name: String,
    pub(super) saw: String,
    pub(super) line: usize,
}

/// The settings that go into the plan, with their lines.
#[derive(Default)]
pub(super) struct Settings {
    pub(super) id: Option<String>,
    pub(super) surface_depth_m: Option<f64>,
    pub(super) altimeter_safety_m: Option<f64>,
    pub(super) yos_per_surfacing: Option<u32>,
    /// Seen keys (lower case) and their lines, to refuse a key given twice.
    seen: Vec<(String, usize)>,
    /// Known settings the simulator does not use, as `key=value (line N)`.
    pub(super) unused: Vec<String>,
}

/// A finite number, or an error naming `key`.
fn number(key: &str, value: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{key}: '{value}' is not a number")),
    }
}

/// A line before the first section: a `msn.*` setting into `settings`, or a note on why it
/// is not applied.
pub(super) fn read_setting(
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
pub(super) fn read_profile(name: &str, value: &str) -> Result<String, String> {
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
pub(super) fn read_path_entry(name: &str, value: &str, line: usize) -> Result<PathEntry, String> {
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

#[cfg(test)]
mod tests {
    use super::super::fixtures::{EXAMPLE, line_error, read};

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
}
