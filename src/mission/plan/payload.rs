//! A payload profile resolved against a vehicle: its sensors' power by phase and depth band
//! ([`PayloadPower`]), zones costed by their duty cycle and yo rate (see [`SensorZone`]).

#[cfg(doc)]
use super::SensorZone;
use super::{PayloadProfile, SensorUse};
use crate::dive::PayloadPower;
use crate::vehicle::{ActivePhases, Phase, Vehicle};

/// A payload profile's sensors resolved against a vehicle into power by phase and depth band.
/// Errors are `(field under the profile, message)`.
pub(super) fn resolve_payload(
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

#[cfg(test)]
mod tests {
    use super::super::fixtures::{GPCTD_W, payload_of, zone_error};
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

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
        for plan in [
            crate::mission::scenarios::nice_calvi(),
            crate::mission::scenarios::sea041(),
        ] {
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
}
