//! One device section of a payload file into a sensor: its warm-up and phase switch, and its
//! acquisition zones `acq.N.*` (numbered from 1 without gaps, each deeper than the last) with
//! their periods, phases and yo rates.

use super::MAX_ZONES;
use super::sections::{Entry, Section};
use crate::mission::plan::{SensorUse, SensorZone};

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
pub(super) fn read_device(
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
    use super::super::fixtures::{assert_line_errors, read, swap, zones_of};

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
    fn zone_errors_name_the_line_and_the_problem() {
        assert_line_errors(&[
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
        ]);
        let e = read(&swap("acq.1.phase = 101", "acq.1.phase = 11")).unwrap_err();
        assert!(
            e.to_string().starts_with("test.cfg: line 22: acq.1.phase"),
            "{e}"
        );
    }
}
