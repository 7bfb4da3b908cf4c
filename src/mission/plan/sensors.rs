//! The sensors of a payload profile, in their three forms (a name, a name with phases, a name
//! with depth zones), read by hand so that an error inside a table names its own path, and the
//! checks of a zone's numbers and phases.

use crate::vehicle::ActivePhases;
use serde::{Deserialize, Serialize};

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
    pub(super) fn check(&self, previous_m: f64) -> Result<ActivePhases, (String, String)> {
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

#[cfg(test)]
mod tests {
    use super::super::fixtures::with_sensors;
    use super::*;
    use crate::mission::plan::{MissionPlan, PlanFormat};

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
        let mut plan = crate::mission::scenarios::nice_calvi();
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
}
