//! Energy stores and consumers shared by all vehicles: battery packs and payload sensors.

use super::Phase;
use super::soc::{ChargeReading, VoltageCurve};
use serde::{Deserialize, Serialize};

/// A battery pack a vehicle can carry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryPack {
    pub name: String,
    /// e.g. "li-ion" (rechargeable) or "li-primary".
    pub chemistry: String,
    pub rechargeable: bool,
    /// Usable energy when full, Wh.
    pub energy_wh: f64,
    /// Where the figure comes from.
    #[serde(default)]
    pub source: String,
    /// State of charge against voltage, for gliders that report only their voltage.
    #[serde(default)]
    pub voltage_curve: Option<VoltageCurve>,
}

impl BatteryPack {
    pub fn energy_j(&self) -> f64 {
        self.energy_wh * 3600.0
    }

    /// The charge a voltage reading stands for, with its uncertainty; `None` when the pack has
    /// no voltage curve or the voltage is not a number.
    pub fn charge_from_voltage(&self, voltage_v: f64) -> Option<ChargeReading> {
        self.voltage_curve.as_ref()?.charge_at(voltage_v)
    }
}

/// Which navigation phases a sensor samples in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivePhases {
    /// 110 and 100.
    #[serde(default)]
    pub descent: bool,
    /// 118, 117 and 115.
    #[serde(default)]
    pub ascent: bool,
    /// 116.
    #[serde(default)]
    pub surface: bool,
}

impl ActivePhases {
    pub const NONE: ActivePhases = ActivePhases {
        descent: false,
        ascent: false,
        surface: false,
    };

    pub fn contains(&self, phase: Phase) -> bool {
        match phase {
            Phase::InflectDown | Phase::Descent => self.descent,
            Phase::InflectUp | Phase::Ascent | Phase::Surfacing => self.ascent,
            Phase::Surface => self.surface,
        }
    }

    /// Parses names such as `["descent", "ascent"]`, `["all"]` or `["underwater"]`.
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<Self, String> {
        let mut active = ActivePhases::NONE;
        for name in names {
            match name.as_ref().to_ascii_lowercase().as_str() {
                "descent" | "down" => active.descent = true,
                "ascent" | "up" => active.ascent = true,
                "surface" => active.surface = true,
                "underwater" | "dive" => {
                    active.descent = true;
                    active.ascent = true;
                }
                "all" => {
                    active = ActivePhases {
                        descent: true,
                        ascent: true,
                        surface: true,
                    };
                }
                "none" | "off" => {}
                other => {
                    return Err(format!(
                        "unknown phase group '{other}': use descent, ascent, surface, underwater, all or none"
                    ));
                }
            }
        }
        Ok(active)
    }
}

/// A payload sensor with its mean power while sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    pub name: String,
    /// Other names the sensor goes by, matched like the name (ignoring ASCII case): e.g. the
    /// device names of a SeaExplorer payload file (`AROD_FT` for the Rinko optode).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub aliases: Vec<String>,
    /// What it measures.
    #[serde(default)]
    pub kind: String,
    /// Mean electrical power while sampling, W.
    pub power_w: f64,
    /// Phases it samples in unless a payload profile says otherwise.
    pub default_phases: ActivePhases,
    /// Where the power figure comes from.
    #[serde(default)]
    pub source: String,
}

impl Sensor {
    /// Whether `name` is the sensor's name, ignoring ASCII case.
    pub fn is_named(&self, name: &str) -> bool {
        self.name.eq_ignore_ascii_case(name)
    }

    /// Whether `name` is one of the sensor's aliases, ignoring ASCII case.
    pub fn has_alias(&self, name: &str) -> bool {
        self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }

    /// The name with its aliases, for messages: `Rinko (AROD_FT)`.
    pub fn label(&self) -> String {
        if self.aliases.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.aliases.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Vehicle;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn phase_groups_map_to_navigation_states() {
        let a = ActivePhases::from_names(&["ascent"]).unwrap();
        assert!(a.contains(Phase::Ascent) && a.contains(Phase::InflectUp));
        assert!(a.contains(Phase::Surfacing) && !a.contains(Phase::Descent));
        let all = ActivePhases::from_names(&["all"]).unwrap();
        assert!(Phase::ALL.iter().all(|&p| all.contains(p)));
        assert!(
            ActivePhases::from_names(&["sideways"])
                .unwrap_err()
                .contains("sideways")
        );
    }

    #[test]
    fn sensors_answer_to_their_names_and_aliases_in_any_case() {
        let g = SeaExplorer::default_config();
        for (asked, found) in [
            ("AROD_FT", "Rinko"),
            ("arod_ft", "Rinko"),
            ("rinko", "Rinko"),
            ("METS", "Methane"),
            ("MFL", "MiniFluo"),
            ("FLNTU", "Turbidity"),
            ("GPCTD", "GPCTD"),
            ("flbbcd", "FLBBCD"),
            ("LEGATO", "Legato"),
        ] {
            let s = g
                .sensor(asked)
                .unwrap_or_else(|| panic!("no sensor for {asked}"));
            assert_eq!(s.name, found, "{asked}");
        }
        assert!(g.sensor("AROD").is_none() && g.sensor("").is_none());
        assert_eq!(g.sensor("AROD_FT").unwrap().label(), "Rinko (AROD_FT)");
    }

    #[test]
    fn a_name_wins_over_another_sensors_alias() {
        let sensor = |name: &str, aliases: &[&str], power_w: f64| Sensor {
            name: name.into(),
            aliases: aliases.iter().map(|a| a.to_string()).collect(),
            kind: String::new(),
            power_w,
            default_phases: ActivePhases::NONE,
            source: String::new(),
        };
        let mut config = SeaExplorer::default_config().config().clone();
        config.sensors = vec![sensor("A", &["B"], 1.0), sensor("B", &[], 2.0)];
        let g = SeaExplorer::new(config);
        assert_eq!(g.sensor("b").unwrap().power_w, 2.0);
        assert_eq!(g.sensor("a").unwrap().power_w, 1.0);
    }

    #[test]
    fn the_shipped_names_and_aliases_are_unique() {
        let g = SeaExplorer::default_config();
        let mut all: Vec<String> = g
            .sensors()
            .iter()
            .flat_map(|s| std::iter::once(&s.name).chain(&s.aliases))
            .map(|n| n.to_ascii_lowercase())
            .collect();
        let count = all.len();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), count, "a name or alias is given twice");
    }
}
