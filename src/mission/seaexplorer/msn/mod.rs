//! SeaExplorer mission files (`.msn`), read into a [`MissionPlan`], and plans written as one
//! ([`write_msn`], so a planned path goes to the glider's management system).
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
//! [`read_seapayload`](crate::mission::seaexplorer::seapayload::read_seapayload)), or
//! by default the altimeter and the radio alone. Every error names the line and what is
//! wrong; no input makes the reader panic (a property test feeds it random and mutated files).
//!
//! The parts: `lines` reads each line of the file (settings, profiles, path entries), `options`
//! holds what the caller fills in and checks it, `build` puts both together into the plan, and
//! `write` is the way back.

mod build;
mod lines;
mod options;
mod write;

#[cfg(test)]
mod fixtures;

pub use options::{DEFAULT_PAYLOAD_PROFILE, DEFAULT_VALIDATION_DISTANCE_M, MsnOptions};
pub use write::{WrittenMsn, write_msn};

use crate::mission::plan::MissionPlan;
use build::build_plan;
use lines::{PathEntry, ProfileEntry, Settings, read_path_entry, read_profile, read_setting};
use options::check_options;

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

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Settings,
    Profiles,
    Path,
    /// A section glidepath does not read.
    Other,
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

#[cfg(test)]
mod tests {
    use super::fixtures::{EXAMPLE, options, read};
    use super::*;
    use crate::geo::GeoPoint;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use proptest::prelude::*;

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
