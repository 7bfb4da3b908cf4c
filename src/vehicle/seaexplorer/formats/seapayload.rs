//! SeaExplorer payload configuration files (`seapayload.cfg`), read into a [`PayloadProfile`].
//!
//! The payload file is what a pilot loads on a SeaExplorer to say which science devices are
//! fitted and when each one acquires. Reading it lets glidepath cost the payload the glider will
//! actually run, instead of a list of sensors retyped from it. The format:
//!
//! - `key=value` lines (blanks around `=` allowed), `#` comment lines, blank lines;
//! - global settings before the first section (`id=sea035`, the data logger periods);
//! - slot sections `[J4]`, `[J5]`, ... (a connector each), with `used=yes|no` and
//!   `device=NAME`;
//! - one section per device, `[GPCTD]`, `[AROD_FT]`, ..., with `cfg.*` settings and up to five
//!   acquisition zones `acq.N.*` (N = 1 to 5).
//!
//! What is read, per device in a `used=yes` slot (in slot order):
//!
//! | `seapayload.cfg` | plan |
//! |---|---|
//! | `device=NAME` | a sensor named `NAME` (the vehicle configuration resolves device names as aliases: `AROD_FT` is the Rinko optode) |
//! | `cfg.WarmUpPeriod` (s, default 0) | every zone's `warm_up_s` |
//! | `cfg.phaseswitch` (0, the default: always on; 1: switched with the zones) | `always_on` for 0 |
//! | `acq.N.depth` (m) | zone N's `until_depth_m`: zone N acquires from zone N−1's depth (the surface for zone 1) down to it |
//! | `acq.N.period` (s, 0 = as fast as possible) | `period_s` |
//! | `acq.N.phase`, three digits going down / other / going up, 1 = acquire | `phases`: `descent`, `other`, `ascent` |
//! | `acq.N.yo` (every N yos) | `every_yos` |
//!
//! The profile keeps the altimeter and the radio on: a payload file does not set them.
//! Calibration coefficients and other `cfg.*` device settings do not change the power drawn:
//! they are ignored and listed in the notes, as are the global settings, unknown keys, devices
//! in no used slot and comments at the end of a line (which the glider's own reader does not
//! allow). A zone without a depth or a phase, a phase that is not three 0/1 digits, a number
//! that is not one, zones out of order and a used slot whose device has no section are errors
//! naming the line. No input makes the reader panic (a property test feeds it random and
//! mutated files).

use crate::mission::plan::{PayloadProfile, SensorUse, SensorZone};

/// The most acquisition zones a device may have.
pub const MAX_ZONES: usize = 5;

/// Name of the payload profile read from a file without an `id`.
pub const DEFAULT_PROFILE_NAME: &str = "seapayload";

/// A payload file that cannot be read: the line and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: line {line}: {message}")]
pub struct SeaPayloadError {
    /// The file.
    pub origin: String,
    /// 1-based.
    pub line: usize,
    pub message: String,
}

/// One `key=value` line.
struct Entry {
    key: String,
    value: String,
    line: usize,
}

/// A `[section]` with its lines; the global settings are the section before the first header.
struct Section {
    name: String,
    line: usize,
    entries: Vec<Entry>,
}

impl Section {
    fn get(&self, key: &str) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.key.eq_ignore_ascii_case(key))
    }
}

/// A slot section `[Jn]`.
fn is_slot(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('J' | 'j'))
        && !chars.as_str().is_empty()
        && chars.all(|c| c.is_ascii_digit())
}

/// Reads a `seapayload.cfg` file's text into a payload profile, with notes on what was not
/// applied. `origin` names the file in errors.
pub fn read_seapayload(
    text: &str,
    origin: &str,
) -> Result<(PayloadProfile, Vec<String>), SeaPayloadError> {
    let error = |line: usize, message: String| SeaPayloadError {
        origin: origin.into(),
        line,
        message,
    };
    let mut notes = Vec::new();
    let mut sections = vec![Section {
        name: String::new(),
        line: 0,
        entries: Vec::new(),
    }];
    let mut trailing_comments = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let raw = if k == 0 {
            raw.strip_prefix('\u{feff}').unwrap_or(raw)
        } else {
            raw
        };
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        // No name or value of the format holds a '#': what follows one is a comment.
        let content = match trimmed.split_once('#') {
            Some((before, _)) => {
                trailing_comments.push(line.to_string());
                before.trim()
            }
            None => trimmed,
        };
        if let Some(inner) = content.strip_prefix('[') {
            let name = inner
                .strip_suffix(']')
                .map(str::trim)
                .filter(|n| !n.is_empty() && !n.contains(['[', ']']))
                .ok_or_else(|| {
                    error(
                        line,
                        format!("'{content}' is not a section header: write [J4] or [DEVICE]"),
                    )
                })?;
            if let Some(first) = sections
                .iter()
                .skip(1)
                .find(|s| s.name.eq_ignore_ascii_case(name))
            {
                return Err(error(
                    line,
                    format!(
                        "section [{name}] is given twice (first on line {})",
                        first.line
                    ),
                ));
            }
            sections.push(Section {
                name: name.to_string(),
                line,
                entries: Vec::new(),
            });
            continue;
        }
        let (key, value) = content.split_once('=').ok_or_else(|| {
            error(
                line,
                format!("'{content}' is not of the form key=value (or a [section])"),
            )
        })?;
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(error(line, format!("'{content}' has no key before '='")));
        }
        // `sections` starts with the global section and only grows.
        let Some(section) = sections.last_mut() else {
            continue;
        };
        if let Some(first) = section.get(key) {
            return Err(error(
                line,
                format!("{key} is given twice (first on line {})", first.line),
            ));
        }
        section.entries.push(Entry {
            key: key.into(),
            value: value.into(),
            line,
        });
    }
    if !trailing_comments.is_empty() {
        notes.push(format!(
            "line {}: a comment after a value, which the glider's own reader does not allow \
             (\"do not add blanks or comments at end of line\"): glidepath ignored it",
            trailing_comments.join(", ")
        ));
    }

    let global = &sections[0];
    let mut name = DEFAULT_PROFILE_NAME.to_string();
    let mut unused_global = Vec::new();
    for e in &global.entries {
        match e.key.to_ascii_lowercase().as_str() {
            "id" if !e.value.is_empty() => name = format!("{} payload", e.value),
            "id" => {}
            "maindatalogger.period" | "subdatalogger.period" => {
                unused_global.push(format!("{}={} (line {})", e.key, e.value, e.line));
            }
            _ => notes.push(format!(
                "line {}: unknown setting {}, ignored",
                e.line, e.key
            )),
        }
    }
    if !unused_global.is_empty() {
        notes.push(format!(
            "not used (data logging periods do not change the power drawn): {}",
            unused_global.join(", ")
        ));
    }

    // The used slots, in file order: (slot, device, line of `device=`).
    let mut used: Vec<(&str, &Entry)> = Vec::new();
    for slot in sections.iter().skip(1).filter(|s| is_slot(&s.name)) {
        for e in &slot.entries {
            if !(e.key.eq_ignore_ascii_case("used") || e.key.eq_ignore_ascii_case("device")) {
                notes.push(format!(
                    "line {}: unknown slot key {} in [{}], ignored",
                    e.line, e.key, slot.name
                ));
            }
        }
        let Some(flag) = slot.get("used") else {
            notes.push(format!(
                "line {}: slot [{}] has no used=yes|no: taken as not used",
                slot.line, slot.name
            ));
            continue;
        };
        let is_used = match flag.value.to_ascii_lowercase().as_str() {
            "yes" => true,
            "no" => false,
            _ => {
                return Err(error(
                    flag.line,
                    format!(
                        "slot [{}]: used='{}' must be yes or no",
                        slot.name, flag.value
                    ),
                ));
            }
        };
        if !is_used {
            continue;
        }
        let device = slot
            .get("device")
            .filter(|d| !d.value.is_empty())
            .ok_or_else(|| {
                error(
                    flag.line,
                    format!(
                        "slot [{}] is used but names no device: write device=NAME",
                        slot.name
                    ),
                )
            })?;
        if let Some((other, _)) = used
            .iter()
            .find(|(_, d)| d.value.eq_ignore_ascii_case(&device.value))
        {
            notes.push(format!(
                "line {}: device {} is in slots [{other}] and [{}]: costed twice, with the one \
                 [{}] section",
                device.line, device.value, slot.name, device.value
            ));
        }
        used.push((slot.name.as_str(), device));
    }

    let devices: Vec<&Section> = sections
        .iter()
        .skip(1)
        .filter(|s| !is_slot(&s.name))
        .collect();
    let mut sensors = Vec::with_capacity(used.len());
    for (slot, device) in &used {
        let section = devices
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(&device.value))
            .ok_or_else(|| {
                error(
                    device.line,
                    format!(
                        "slot [{slot}] uses device {}, but the file has no [{}] section ({})",
                        device.value,
                        device.value,
                        if devices.is_empty() {
                            "it has no device section".to_string()
                        } else {
                            format!(
                                "it has {}",
                                devices
                                    .iter()
                                    .map(|s| format!("[{}]", s.name))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )
                        }
                    ),
                )
            })?;
        sensors
            .push(read_device(&device.value, section, &mut notes).map_err(|(l, m)| error(l, m))?);
    }
    for s in &devices {
        if !used
            .iter()
            .any(|(_, d)| d.value.eq_ignore_ascii_case(&s.name))
        {
            notes.push(format!(
                "line {}: device [{}] is in no used slot: not costed",
                s.line, s.name
            ));
        }
    }
    notes.push(if used.is_empty() {
        "no slot is used: the payload has no sensors (altimeter and radio on)".to_string()
    } else {
        format!(
            "payload '{name}': {}; altimeter and radio on (a payload file does not set them)",
            used.iter()
                .map(|(slot, d)| format!("{} in [{slot}]", d.value))
                .collect::<Vec<_>>()
                .join(", ")
        )
    });
    Ok((
        PayloadProfile {
            name,
            altimeter: true,
            radio: true,
            sensors,
        },
        notes,
    ))
}

/// The settings of one zone, with the line of each.
#[derive(Default)]
struct ZoneKeys<'a> {
    depth: Option<&'a Entry>,
    period: Option<&'a Entry>,
    phase: Option<&'a Entry>,
    yo: Option<&'a Entry>,
}

impl ZoneKeys<'_> {
    /// The first line of the zone, to name it.
    fn line(&self) -> usize {
        [self.depth, self.period, self.phase, self.yo]
            .iter()
            .flatten()
            .map(|e| e.line)
            .min()
            .unwrap_or(0)
    }
}

fn number(e: &Entry) -> Result<f64, (usize, String)> {
    match e.value.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err((e.line, format!("{}: '{}' is not a number", e.key, e.value))),
    }
}

fn non_negative(e: &Entry, what: &str) -> Result<f64, (usize, String)> {
    let v = number(e)?;
    if v < 0.0 {
        return Err((
            e.line,
            format!("{}: the {what} must be zero or positive, got {v}", e.key),
        ));
    }
    Ok(v)
}

/// A device section into a sensor. Errors are `(line, message)`.
fn read_device(
    device: &str,
    section: &Section,
    notes: &mut Vec<String>,
) -> Result<SensorUse, (usize, String)> {
    let mut warm_up_s = 0.0;
    let mut always_on = true;
    let mut zones: [ZoneKeys; MAX_ZONES] = Default::default();
    let mut ignored = Vec::new();
    for e in &section.entries {
        let lower = e.key.to_ascii_lowercase();
        if lower == "cfg.warmupperiod" {
            warm_up_s = non_negative(e, "warm-up period (s)")?;
        } else if lower == "cfg.phaseswitch" {
            always_on = match e.value.as_str() {
                "0" => true,
                "1" => false,
                other => {
                    return Err((
                        e.line,
                        format!(
                            "{}: '{other}' must be 0 (always on) or 1 (switched with the zones)",
                            e.key
                        ),
                    ));
                }
            };
        } else if lower.starts_with("cfg.") {
            ignored.push(format!("{} (line {})", e.key, e.line));
        } else if let Some(rest) = lower.strip_prefix("acq.") {
            let (n, field) = rest.split_once('.').ok_or_else(|| {
                (
                    e.line,
                    format!(
                        "{}: an acquisition key is acq.N.depth|period|phase|yo",
                        e.key
                    ),
                )
            })?;
            let n: usize = n
                .parse()
                .ok()
                .filter(|n| (1..=MAX_ZONES).contains(n))
                .ok_or_else(|| {
                    (
                        e.line,
                        format!(
                            "{}: '{n}' is not a zone number: a device has zones 1 to {MAX_ZONES}",
                            e.key
                        ),
                    )
                })?;
            let zone = &mut zones[n - 1];
            let slot = match field {
                "depth" => &mut zone.depth,
                "period" => &mut zone.period,
                "phase" => &mut zone.phase,
                "yo" => &mut zone.yo,
                _ => {
                    return Err((
                        e.line,
                        format!(
                            "{}: unknown acquisition key: a zone has acq.{n}.depth, \
                             acq.{n}.period, acq.{n}.phase and acq.{n}.yo",
                            e.key
                        ),
                    ));
                }
            };
            *slot = Some(e);
        } else {
            notes.push(format!(
                "line {}: unknown key {} in [{}], ignored",
                e.line, e.key, section.name
            ));
        }
    }
    if !ignored.is_empty() {
        notes.push(format!(
            "[{}]: not used (calibration coefficients and device settings do not change the \
             power drawn): {}",
            section.name,
            ignored.join(", ")
        ));
    }
    let given = zones
        .iter()
        .rposition(|z| z.line() > 0)
        .map_or(0, |i| i + 1);
    let mut read = Vec::with_capacity(given);
    let mut previous_m = 0.0;
    for (i, z) in zones.iter().take(given).enumerate() {
        let n = i + 1;
        if z.line() == 0 {
            return Err((
                zones[given - 1].line(),
                format!(
                    "[{}] has zone {given} but no zone {n}: zones are numbered from 1 without gaps",
                    section.name
                ),
            ));
        }
        let depth = z.depth.ok_or_else(|| {
            (
                z.line(),
                format!("[{}] zone {n} has no acq.{n}.depth", section.name),
            )
        })?;
        let until_depth_m = number(depth)?;
        if until_depth_m <= previous_m {
            return Err((
                depth.line,
                format!(
                    "{}: zone {n} must reach deeper than {} ({previous_m} m), got {until_depth_m}",
                    depth.key,
                    if n == 1 {
                        "the surface".to_string()
                    } else {
                        format!("zone {}", n - 1)
                    }
                ),
            ));
        }
        previous_m = until_depth_m;
        let phase = z.phase.ok_or_else(|| {
            (
                z.line(),
                format!(
                    "[{}] zone {n} has no acq.{n}.phase (three digits going down / other / \
                     going up, e.g. 111)",
                    section.name
                ),
            )
        })?;
        let digits: Vec<char> = phase.value.chars().collect();
        let phases = match digits.as_slice() {
            [down, other, up] if [down, other, up].iter().all(|c| matches!(c, '0' | '1')) => {
                [(*down, "descent"), (*other, "other"), (*up, "ascent")]
                    .into_iter()
                    .filter(|(c, _)| *c == '1')
                    .map(|(_, name)| name.to_string())
                    .collect()
            }
            _ => {
                return Err((
                    phase.line,
                    format!(
                        "{}: '{}' is not three 0/1 digits (going down / other / going up, \
                         e.g. 111 or 101)",
                        phase.key, phase.value
                    ),
                ));
            }
        };
        let period_s = match z.period {
            Some(e) => non_negative(e, "acquisition period (s)")?,
            None => {
                notes.push(format!(
                    "line {}: [{}] zone {n} has no acq.{n}.period: 0 (as fast as possible)",
                    z.line(),
                    section.name
                ));
                0.0
            }
        };
        let every_yos = match z.yo {
            Some(e) => e
                .value
                .parse::<u32>()
                .ok()
                .filter(|&y| y >= 1)
                .ok_or_else(|| {
                    (
                        e.line,
                        format!(
                            "{}: '{}' is not a whole number of yos, 1 or more",
                            e.key, e.value
                        ),
                    )
                })?,
            None => {
                notes.push(format!(
                    "line {}: [{}] zone {n} has no acq.{n}.yo: every yo",
                    z.line(),
                    section.name
                ));
                1
            }
        };
        read.push(SensorZone {
            until_depth_m,
            phases,
            period_s,
            every_yos,
            warm_up_s,
        });
    }
    if read.is_empty() {
        notes.push(format!(
            "line {}: [{}] defines no acquisition zone, so the glider records nothing from it: {}",
            section.line,
            section.name,
            if always_on {
                "cfg.phaseswitch is 0 (always on), so it is costed at full power everywhere"
            } else {
                "with cfg.phaseswitch=1 it is costed at nothing"
            }
        ));
    }
    Ok(SensorUse::Zones {
        name: device.to_string(),
        zones: read,
        always_on,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::plan::MissionPlan;
    use crate::vehicle::Phase;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use proptest::prelude::*;

    /// A small payload file written for these tests: a CTD in J2 sampling down to 200 m, an
    /// optode in J3 sampling every 10 s in two zones, a spare device in no used slot.
    const EXAMPLE: &str = "\
# test payload for glidepath
id=sea999
maindatalogger.period=0

[J2]
used=yes
device=GPCTD

[J3]
used=yes
device=AROD_FT

[J4]
used=no
device=METS

[GPCTD]
cfg.WarmUpPeriod = 2
cfg.phaseswitch = 1
acq.1.depth = 200
acq.1.period = 0
acq.1.phase = 101
acq.1.yo = 1

[AROD_FT]
cfg.WarmUpPeriod = 4
cfg.phaseswitch = 1
cfg.intervalMeasurement = 4
acq.1.depth = 100
acq.1.period = 10
acq.1.phase = 111
acq.1.yo = 1
acq.2.depth = 500
acq.2.period = 0
acq.2.phase = 001
acq.2.yo = 2

[METS]
cfg.phaseswitch = 0
acq.1.depth = 50
acq.1.phase = 111
";

    fn read(text: &str) -> Result<(PayloadProfile, Vec<String>), SeaPayloadError> {
        read_seapayload(text, "test.cfg")
    }

    fn line_error(text: &str) -> (usize, String) {
        match read(text) {
            Err(e) => (e.line, e.message),
            Ok(p) => panic!("expected a line error, got {p:?}"),
        }
    }

    fn swap(from: &str, to: &str) -> String {
        assert!(EXAMPLE.contains(from), "{from}");
        EXAMPLE.replacen(from, to, 1)
    }

    fn zones_of(s: &SensorUse) -> (&str, &[SensorZone], bool) {
        match s {
            SensorUse::Zones {
                name,
                zones,
                always_on,
            } => (name, zones, *always_on),
            other => panic!("expected zones, got {other:?}"),
        }
    }

    /// A Nice → Calvi plan flying `profile`.
    fn plan_with(profile: PayloadProfile) -> MissionPlan {
        let mut plan = crate::scenarios::nice_calvi();
        for s in &mut plan.segments {
            s.payload_profile = profile.name.clone();
        }
        plan.payload_profiles = vec![profile];
        plan
    }

    #[test]
    fn the_example_reads_into_a_profile() {
        let (p, notes) = read(EXAMPLE).unwrap();
        assert_eq!(p.name, "sea999 payload");
        assert!(p.altimeter && p.radio);
        assert_eq!(p.sensors.len(), 2);
        let (name, zones, always_on) = zones_of(&p.sensors[0]);
        assert_eq!((name, always_on), ("GPCTD", false));
        assert_eq!(
            zones,
            [SensorZone {
                until_depth_m: 200.0,
                phases: vec!["descent".into(), "ascent".into()],
                period_s: 0.0,
                every_yos: 1,
                warm_up_s: 2.0,
            }]
        );
        let (name, zones, always_on) = zones_of(&p.sensors[1]);
        assert_eq!((name, always_on), ("AROD_FT", false));
        assert_eq!(zones.len(), 2);
        assert_eq!(zones[0].phases, ["descent", "other", "ascent"]);
        assert_eq!((zones[0].period_s, zones[0].warm_up_s), (10.0, 4.0));
        assert_eq!(
            (
                zones[1].until_depth_m,
                zones[1].phases.as_slice(),
                zones[1].every_yos
            ),
            (500.0, &["ascent".to_string()][..], 2)
        );
        let has = |needle: &str| notes.iter().any(|n| n.contains(needle));
        assert!(has("cfg.intervalMeasurement (line 28)"), "{notes:?}");
        assert!(has("maindatalogger.period=0 (line 3)"), "{notes:?}");
        assert!(
            has("line 38: device [METS] is in no used slot"),
            "{notes:?}"
        );
        assert!(has("GPCTD in [J2], AROD_FT in [J3]"), "{notes:?}");
    }

    #[test]
    fn the_example_costs_its_zones() {
        let (p, _) = read(EXAMPLE).unwrap();
        let r = plan_with(p)
            .validate(&SeaExplorer::default_config(), "test.cfg")
            .unwrap();
        let w = &r.payloads[0];
        let (ctd, rinko) = (0.24, 0.1);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // 0–100 m: the CTD going down and up; the optode every 10 s, 4 s warm-up + 1 s: half.
        assert!(close(
            w.sensors_w_at(Phase::Descent, 50.0),
            ctd + rinko * 0.5
        ));
        assert!(close(w.sensors_w_at(Phase::Surface, 0.0), rinko * 0.5));
        // 100–200 m: the CTD; the optode continuous going up, every other yo.
        assert!(close(w.sensors_w_at(Phase::Descent, 150.0), ctd));
        assert!(close(
            w.sensors_w_at(Phase::Ascent, 150.0),
            ctd + rinko / 2.0
        ));
        // 200–500 m: the optode up only; beyond: nothing.
        assert!(close(w.sensors_w_at(Phase::Ascent, 300.0), rinko / 2.0));
        assert_eq!(w.sensors_w_at(Phase::Descent, 300.0), 0.0);
        assert_eq!(w.sensors_w_at(Phase::Ascent, 600.0), 0.0);
        let limits: Vec<f64> = w.bands().iter().map(|b| b.until_depth_m).collect();
        assert_eq!(limits, [100.0, 200.0, 500.0, f64::INFINITY]);
    }

    #[test]
    fn phaseswitch_zero_keeps_a_sensor_on() {
        let (p, _) = read(&swap(
            "cfg.phaseswitch = 1\nacq.1.depth = 200",
            "cfg.phaseswitch = 0\nacq.1.depth = 200",
        ))
        .unwrap();
        assert!(zones_of(&p.sensors[0]).2);
        // The default is always on, too.
        let (p, _) = read(&swap(
            "cfg.phaseswitch = 1\nacq.1.depth = 200",
            "acq.1.depth = 200",
        ))
        .unwrap();
        assert!(zones_of(&p.sensors[0]).2);
        // A device without zones: costed as its switch says, with a note.
        let text = "[J1]\nused=yes\ndevice=GPCTD\n[GPCTD]\ncfg.phaseswitch=1\n";
        let (p, notes) = read(text).unwrap();
        assert_eq!(zones_of(&p.sensors[0]), ("GPCTD", &[][..], false));
        assert!(
            notes.iter().any(|n| n.contains("costed at nothing")),
            "{notes:?}"
        );
    }

    #[test]
    fn line_errors_name_the_line_and_the_problem() {
        for (text, line, needle) in [
            (
                swap("acq.1.depth = 200\n", ""),
                20,
                "zone 1 has no acq.1.depth",
            ),
            (
                swap("acq.1.phase = 101", "acq.1.phase = 11"),
                22,
                "'11' is not three 0/1 digits",
            ),
            (
                swap("acq.1.phase = 101", "acq.1.phase = 121"),
                22,
                "not three 0/1 digits",
            ),
            (
                swap("acq.1.phase = 101", "acq.1.phase = 1010"),
                22,
                "not three 0/1 digits",
            ),
            (swap("acq.1.phase = 101\n", ""), 20, "no acq.1.phase"),
            (
                swap("acq.1.depth = 200", "acq.1.depth = deep"),
                20,
                "'deep' is not a number",
            ),
            (
                swap("acq.1.depth = 200", "acq.1.depth = NaN"),
                20,
                "not a number",
            ),
            (
                swap("acq.1.depth = 200", "acq.1.depth = 0"),
                20,
                "deeper than the surface",
            ),
            (
                swap("acq.2.depth = 500", "acq.2.depth = 80"),
                33,
                "deeper than zone 1 (100 m)",
            ),
            (
                swap("acq.1.period = 0", "acq.1.period = -1"),
                21,
                "zero or positive",
            ),
            (
                swap("acq.1.yo = 1", "acq.1.yo = 0"),
                23,
                "whole number of yos",
            ),
            (
                swap("acq.1.yo = 1", "acq.1.yo = 1.5"),
                23,
                "whole number of yos",
            ),
            (
                swap("cfg.WarmUpPeriod = 2", "cfg.WarmUpPeriod = soon"),
                18,
                "not a number",
            ),
            (
                swap("cfg.phaseswitch = 1", "cfg.phaseswitch = 2"),
                19,
                "must be 0 (always on) or 1",
            ),
            (swap("acq.2.depth", "acq.6.depth"), 33, "zones 1 to 5"),
            (swap("acq.2.depth", "acq.x.depth"), 33, "not a zone number"),
            (
                swap("acq.1.yo = 1", "acq.1.every = 1"),
                23,
                "unknown acquisition key",
            ),
            (
                swap("acq.1.yo = 1", "acq.1 = 1"),
                23,
                "acq.N.depth|period|phase|yo",
            ),
            (
                swap("acq.2.depth", "acq.3.depth").replace("acq.2.", "acq.3."),
                33,
                "no zone 2",
            ),
            (
                swap("[GPCTD]", "[CTD]"),
                7,
                "no [GPCTD] section (it has [CTD], [AROD_FT], [METS])",
            ),
            (
                swap("used=yes\ndevice=GPCTD", "used=yes\ndevice="),
                6,
                "names no device",
            ),
            (
                swap("used=yes\ndevice=GPCTD", "used=maybe\ndevice=GPCTD"),
                6,
                "must be yes or no",
            ),
            (swap("[J3]", "[J3"), 9, "not a section header"),
            (
                swap("[J3]", "[J2]"),
                9,
                "[J2] is given twice (first on line 5)",
            ),
            (
                swap("device=AROD_FT", "device=AROD_FT\nDEVICE=X"),
                12,
                "twice (first on line 11)",
            ),
            (swap("id=sea999", "just words"), 2, "key=value"),
            (swap("id=sea999", "=sea999"), 2, "no key"),
        ] {
            let (l, m) = line_error(&text);
            assert_eq!(l, line, "{needle}: {m}");
            assert!(
                m.contains(needle),
                "line {l}: '{m}' does not say '{needle}'"
            );
        }
        let e = read(&swap("acq.1.phase = 101", "acq.1.phase = 11")).unwrap_err();
        assert!(
            e.to_string().starts_with("test.cfg: line 22: acq.1.phase"),
            "{e}"
        );
    }

    #[test]
    fn unused_devices_are_not_checked_and_odd_lines_are_noted() {
        // The spare device's section may be wrong: it is not read.
        let (p, _) = read(&swap("acq.1.depth = 50", "acq.1.depth = shallow")).unwrap();
        assert_eq!(p.sensors.len(), 2);
        let text = EXAMPLE
            .replace(
                "acq.1.yo = 1\n\n[AROD_FT]",
                "acq.1.yo = 1   # every yo\nfoo = 3\n\n[AROD_FT]",
            )
            .replace("[J4]", "[J4]\nspeed=7")
            .replace("id=sea999", "id=sea999\nglider.colour=yellow")
            .replace('\n', "\r\n");
        let (p, notes) = read(&text).unwrap();
        assert_eq!(p.sensors.len(), 2);
        let has = |needle: &str| notes.iter().any(|n| n.contains(needle));
        assert!(has("comment after a value"), "{notes:?}");
        assert!(has("unknown key foo in [GPCTD]"), "{notes:?}");
        assert!(has("unknown slot key speed in [J4]"), "{notes:?}");
        assert!(has("unknown setting glider.colour"), "{notes:?}");
        // Without an id, the profile has the default name; without a used slot, no sensor.
        let (p, notes) = read("[J1]\nused=no\n").unwrap();
        assert_eq!(p.name, DEFAULT_PROFILE_NAME);
        assert!(p.sensors.is_empty());
        assert!(
            notes.iter().any(|n| n.contains("no slot is used")),
            "{notes:?}"
        );
        let (p, _) = read("").unwrap();
        assert!(p.sensors.is_empty());
        // Missing period and yo take their defaults, with notes.
        let (p, notes) =
            read(&swap("acq.1.period = 0\n", "").replacen("acq.1.yo = 1\n", "", 1)).unwrap();
        let z = &zones_of(&p.sensors[0]).1[0];
        assert_eq!((z.period_s, z.every_yos), (0.0, 1));
        assert!(
            notes.iter().any(|n| n.contains("no acq.1.period")),
            "{notes:?}"
        );
        assert!(notes.iter().any(|n| n.contains("no acq.1.yo")), "{notes:?}");
    }

    /// Lines a payload file could hold, right or wrong.
    fn any_line() -> impl Strategy<Value = String> {
        prop_oneof![
            "\\PC{0,40}",
            prop::sample::select(EXAMPLE.lines().map(String::from).collect::<Vec<_>>()),
            prop::sample::select(vec!["[J1]", "[J2]", "[GPCTD]", "[AROD_FT]", "[METS]", "[x"])
                .prop_map(String::from),
            prop::sample::select(vec![
                "used=yes",
                "used=no",
                "device=GPCTD",
                "device=AROD_FT",
                "device=METS"
            ])
            .prop_map(String::from),
            (
                0usize..8,
                prop::sample::select(vec!["depth", "period", "phase", "yo", "odd"]),
                "[-+0-9.eNa]{0,6}"
            )
                .prop_map(|(n, k, v)| format!("acq.{n}.{k} = {v}")),
            ("[a-zA-Z.]{0,20}", "[-+0-9.eNa#]{0,8}").prop_map(|(k, v)| format!("{k}={v}")),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

        #[test]
        fn random_lines_give_a_profile_or_an_error(lines in prop::collection::vec(any_line(), 0..30)) {
            let text = lines.join("\n");
            match read(&text) {
                Ok((p, _)) => {
                    for s in &p.sensors {
                        let (_, zones, _) = zones_of(s);
                        prop_assert!(zones.len() <= MAX_ZONES);
                        prop_assert!(zones.windows(2).all(|w| w[0].until_depth_m < w[1].until_depth_m));
                    }
                    let _ = plan_with(p).validate(&SeaExplorer::default_config(), "random.cfg");
                }
                Err(e) => prop_assert!(e.line >= 1 && e.line <= lines.len().max(1)),
            }
        }

        #[test]
        fn mutated_examples_give_a_profile_or_an_error(
            at in 0usize..800, insert in "\\PC{0,6}", cut in 0usize..12, drop in 0usize..45,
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
                if let Ok((p, _)) = read(text) {
                    let _ = plan_with(p).validate(&SeaExplorer::default_config(), "mutated.cfg");
                }
            }
        }
    }
}
