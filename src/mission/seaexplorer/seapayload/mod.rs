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
//!
//! The parts: `sections` splits the text into its sections, `device` reads one device's
//! section into a sensor; this module reads the global settings and the slots, and puts the
//! used slots' devices together into the profile.

mod device;
mod sections;

#[cfg(test)]
mod fixtures;

use crate::mission::plan::PayloadProfile;
use device::read_device;
use sections::{Entry, Section, is_slot, read_sections};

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
    let sections = read_sections(text, origin, &mut notes)?;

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

#[cfg(test)]
mod tests {
    use super::fixtures::{EXAMPLE, assert_line_errors, plan_with, read, swap, zones_of};
    use super::*;
    use crate::mission::plan::SensorZone;
    use crate::vehicle::Phase;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use proptest::prelude::*;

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
    fn slot_errors_name_the_line_and_the_problem() {
        assert_line_errors(&[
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
        ]);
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
