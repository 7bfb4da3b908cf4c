//! A SeaExplorer's files as the internal model reads them.
//!
//! The glider writes one navigation file per cycle and sends it at the next surfacing. File N
//! opens with the end of dive N−1's ascent and the surface phase after it (where the GPS fixes
//! come in), then holds dive N, up to the moment the glider reaches the surface again and
//! starts file N+1. So file N carries:
//! - the surfacing after dive N−1: its last good GPS fix, the battery voltage, the time spent
//!   at the surface, and (on firmware that logs `DeadReckoning`) the glider's own dead-reckoned
//!   position just before that fix;
//! - dive N as flown: its phases, its steady glides, and where its logged headings and
//!   pitches took it through water.
//!
//! Headings are logged magnetic by some firmware and true by others; the reference is found by
//! comparing the steady-glide headings with the commanded `DesiredH` (true) with and without
//! the logged declination.

use super::calibration::in_situ_density_kg_m3;
use super::formats::{CtdSample, NavRecord};
use crate::geo::{GeoPoint, wrap_bearing_deg};
use crate::stats::median;
use crate::vehicle::telemetry::{DensitySample, FlightSample, MeasuredDive, WindowOptions};
use crate::vehicle::{Phase, Vehicle};
use serde::{Deserialize, Serialize};

/// A GPS fix from the logs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GpsFix {
    pub time_s: f64,
    pub position: GeoPoint,
}

/// Whether the logged `Heading` is magnetic (the declination must be added) or true.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingReference {
    Magnetic,
    True,
}

/// What one navigation file says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NavigationCycle {
    /// The file's cycle number.
    pub cycle: u32,
    /// The last good GPS fix of the surface phase that opens the file (after dive
    /// `cycle − 1`), if the glider got one.
    pub fix: Option<GpsFix>,
    /// GPS fixes logged in that surface phase.
    pub fixes_in_surface: usize,
    /// The glider's own dead-reckoned position just before the fix, when the firmware logs one.
    pub dead_reckoned_before_fix: Option<GeoPoint>,
    /// Median battery voltage at the surface (or, without surface samples, in steady glide), V.
    pub voltage_v: Option<f64>,
    /// From reaching the surface (116) to diving again (110), s.
    pub surface_time_s: Option<f64>,
    /// Median ballast position at the surface (116), cc: the surface setting the glider flies.
    pub surface_ballast_cc: Option<f64>,
    pub heading_reference: HeadingReference,
    /// The dive the file then holds.
    pub dive: Option<MeasuredDive>,
}

/// Which positions count as a GPS fix: a real one, in range, not the null island the logs
/// hold before the first fix.
fn usable_position(lat: Option<f64>, lon: Option<f64>) -> Option<GeoPoint> {
    let (lat, lon) = (lat?, lon?);
    let p = GeoPoint::new(lat, lon);
    (p.is_valid() && lon.abs() <= 180.0 && (lat.abs() > 1e-6 || lon.abs() > 1e-6)).then_some(p)
}

/// Whether the file's headings are magnetic, from the steady glides' agreement with `DesiredH`.
fn heading_reference(records: &[NavRecord]) -> HeadingReference {
    let mut raw = Vec::new();
    let mut corrected = Vec::new();
    for r in records
        .iter()
        .filter(|r| matches!(r.phase(), Some(Phase::Descent | Phase::Ascent)))
    {
        let (Some(h), Some(d), Some(decl)) =
            (r.heading_deg, r.desired_heading_deg, r.declination_deg)
        else {
            continue;
        };
        let diff = |a: f64| crate::geo::heading_difference_deg(a, d).abs();
        raw.push(diff(h));
        corrected.push(diff(h + decl));
    }
    if raw.is_empty() {
        // Without a commanded heading to compare with, a logged declination says the headings
        // are magnetic (the older firmware's convention).
        return if records
            .iter()
            .any(|r| r.declination_deg.is_some_and(|d| d != 0.0))
        {
            HeadingReference::Magnetic
        } else {
            HeadingReference::True
        };
    }
    if median(&mut corrected) < median(&mut raw) {
        HeadingReference::Magnetic
    } else {
        HeadingReference::True
    }
}

/// The records as the vehicle-independent samples of [`crate::vehicle::telemetry`], headings
/// turned true.
pub fn flight_samples(records: &[NavRecord], reference: HeadingReference) -> Vec<FlightSample> {
    records
        .iter()
        .map(|r| FlightSample {
            time_s: r.time_s,
            phase: r.phase(),
            depth_m: r.depth_m,
            pitch_deg: r.pitch_deg,
            heading_deg: r.heading_deg.map(|h| match reference {
                HeadingReference::Magnetic => {
                    wrap_bearing_deg(h + r.declination_deg.unwrap_or(0.0))
                }
                HeadingReference::True => wrap_bearing_deg(h),
            }),
            ballast_cc: r.ballast_pos_cc,
            ballast_command_cc: r.ballast_cmd_cc,
            roll_deg: r.roll_deg,
        })
        .collect()
}

/// Reads a navigation file's records (time order) for the model. `densities` are the cycle's
/// CTD densities `(time, kg/m³)` if its payload file came first (else empty).
pub fn navigation_cycle(
    records: &[NavRecord],
    cycle: u32,
    densities: &[(f64, f64)],
    vehicle: &dyn Vehicle,
) -> NavigationCycle {
    let reference = heading_reference(records);
    let first_dive = records
        .iter()
        .position(|r| r.phase() == Some(Phase::InflectDown));
    let surface = &records[..first_dive.unwrap_or(records.len())];

    // The fixes: where the held position changes at the surface.
    let mut fixes = Vec::new();
    let mut held: Option<GeoPoint> = None;
    for r in surface {
        let Some(p) = usable_position(r.lat_deg, r.lon_deg) else {
            continue;
        };
        if r.dead_reckoning == Some(true) {
            continue;
        }
        if matches!(r.nav_state, 115 | 116) && held.is_some_and(|h| h != p) {
            fixes.push(GpsFix {
                time_s: r.time_s,
                position: p,
            });
        }
        held = Some(p);
    }
    let fix = fixes.last().copied();
    let dead_reckoned_before_fix = fix.and_then(|f| {
        surface
            .iter()
            .rev()
            .filter(|r| r.time_s < f.time_s && r.dead_reckoning == Some(true))
            .find_map(|r| usable_position(r.lat_deg, r.lon_deg))
    });

    let volts = |rows: &mut dyn Iterator<Item = &NavRecord>| {
        let mut v: Vec<f64> = rows
            .filter_map(|r| r.voltage_v)
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
        (v.len() >= 3).then(|| median(&mut v))
    };
    let voltage_v = volts(&mut surface.iter().filter(|r| r.phase() == Some(Phase::Surface)))
        .or_else(|| {
            volts(
                &mut records
                    .iter()
                    .filter(|r| matches!(r.phase(), Some(Phase::Descent | Phase::Ascent))),
            )
        });
    let surface_time_s = match (
        surface.iter().find(|r| r.phase() == Some(Phase::Surface)),
        first_dive.map(|i| &records[i]),
    ) {
        (Some(a), Some(b)) if b.time_s > a.time_s => Some(b.time_s - a.time_s),
        _ => None,
    };

    let surface_ballast_cc = {
        let mut b: Vec<f64> = surface
            .iter()
            .filter(|r| r.phase() == Some(Phase::Surface))
            .filter_map(|r| r.ballast_pos_cc)
            .filter(|b| b.is_finite())
            .collect();
        (b.len() >= 3).then(|| median(&mut b))
    };
    let dive = first_dive.and_then(|i| {
        let rows = &records[i..];
        let samples = flight_samples(rows, reference);
        let mut d = MeasuredDive::from_samples(
            cycle,
            &samples,
            densities,
            vehicle,
            &WindowOptions::default(),
        )?;
        d.glider_dead_reckoned_end = rows
            .iter()
            .rev()
            .filter(|r| r.dead_reckoning == Some(true) && r.time_s <= d.end_s)
            .find_map(|r| usable_position(r.lat_deg, r.lon_deg));
        d.voltage_v = volts(
            &mut rows
                .iter()
                .filter(|r| matches!(r.phase(), Some(Phase::Descent | Phase::Ascent))),
        );
        Some(d)
    });

    NavigationCycle {
        cycle,
        fix,
        fixes_in_surface: fixes.len(),
        dead_reckoned_before_fix,
        voltage_v,
        surface_time_s,
        surface_ballast_cc,
        heading_reference: reference,
        dive,
    }
}

/// Metres of sea water per decibar: 10⁴ Pa over ρ g with ρ ≈ 1027 kg/m³.
const METRES_PER_DBAR: f64 = 0.9926;

/// The in-situ densities of a payload file's pumped-CTD samples (TEOS-10).
pub fn payload_densities(samples: &[CtdSample]) -> Vec<DensitySample> {
    samples
        .iter()
        .filter_map(|s| {
            in_situ_density_kg_m3(s).map(|density_kg_m3| DensitySample {
                time_s: s.time_s,
                depth_m: s.pressure_dbar.max(0.0) * METRES_PER_DBAR,
                density_kg_m3,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;
    use crate::vehicle::seaexplorer::formats::parse_gli;

    /// A file written for the test: the end of an ascent, a surface phase with two fixes, then
    /// a 100 m dive heading east, logged every 20 s, headings magnetic (declination 10°).
    fn file(dead_reckoning: bool) -> String {
        let mut out = String::from(
            "Timestamp;NavState;Heading;Declination;Pitch;Roll;Depth;Lat;Lon;DesiredH;BallastPos;Voltage;",
        );
        if dead_reckoning {
            out.push_str("DeadReckoning;");
        }
        out.push('\n');
        let mut t = 0;
        let mut row = |state: u16,
                       heading: f64,
                       pitch: f64,
                       depth: f64,
                       lat: &str,
                       lon: &str,
                       dr: u8,
                       volts: f64| {
            let (h, m, s) = (t / 3600, (t / 60) % 60, t % 60);
            out.push_str(&format!(
                "01/06/2024 {h:02}:{m:02}:{s:02};{state};{heading};10;{pitch};0;{depth};{lat};{lon};90;{};{volts};",
                if pitch < 0.0 { -300 } else { 300 }
            ));
            if dead_reckoning {
                out.push_str(&format!("{dr};"));
            }
            out.push('\n');
            t += 20;
        };
        row(117, 80.0, 20.0, 9.0, "4300.100", "-03000.100", 1, 28.9);
        row(115, 80.0, -40.0, 5.0, "4300.100", "-03000.100", 1, 28.5);
        for k in 0..10 {
            // A first fix after 40 s, a better one after 120 s, then held.
            let (lat, lon) = match k {
                0 | 1 => ("4300.100", "-03000.100"),
                2..=5 => ("4300.500", "-03000.500"),
                _ => ("4300.520", "-03000.510"),
            };
            row(116, 80.0, -50.0, 2.0, lat, lon, 0, 28.8);
        }
        for k in 0..3 {
            row(
                110,
                80.0,
                -20.0,
                2.0 + 3.0 * k as f64,
                "4300.520",
                "-03000.510",
                1,
                28.7,
            );
        }
        let mut z = 10.0;
        while z < 100.0 {
            row(100, 80.0, -20.0, z, "4300.520", "-03000.510", 1, 28.8);
            z += 3.0;
        }
        for _ in 0..3 {
            row(118, 80.0, 10.0, 100.0, "4300.520", "-03000.510", 1, 27.8);
        }
        let mut z = 100.0;
        while z > 10.0 {
            row(117, 80.0, 20.0, z, "4300.600", "-02959.000", 1, 28.8);
            z -= 4.0;
        }
        out
    }

    #[test]
    fn the_fix_the_voltage_and_the_dive_come_out_of_a_file() {
        let records = parse_gli(&file(true), "test.gli").unwrap();
        let g = SeaExplorer::default_config();
        let c = navigation_cycle(&records, 5, &[], &g);
        assert_eq!(c.cycle, 5);
        let fix = c.fix.expect("a fix");
        assert!((fix.position.lat_deg - (43.0 + 0.52 / 60.0)).abs() < 1e-9);
        assert!((fix.position.lon_deg + (30.0 + 0.51 / 60.0)).abs() < 1e-9);
        // The row where the last position first appears.
        assert_eq!(fix.time_s - records[0].time_s, 40.0 + 6.0 * 20.0);
        assert_eq!(c.fixes_in_surface, 2);
        assert_eq!(c.voltage_v, Some(28.8));
        assert_eq!(c.surface_time_s, Some(200.0));
        assert_eq!(c.heading_reference, HeadingReference::Magnetic);
        // The glider's dead reckoning before the fix, and at the end of the dive.
        assert!(c.dead_reckoned_before_fix.is_some());
        let d = c.dive.expect("a dive");
        assert_eq!(d.dive, 5);
        assert!(d.glider_dead_reckoned_end.is_some());
        assert!(d.max_depth_m >= 97.0);
        // Headed 80° magnetic plus 10° declination: due east through water.
        let [n, e] = d.through_water_m.unwrap();
        assert!(e > 100.0 && n.abs() < 0.02 * e, "{n} {e}");
    }

    #[test]
    fn a_file_without_fix_or_dead_reckoning_still_gives_its_dive() {
        let text: String = file(false)
            .lines()
            .map(|l| {
                l.replace("4300.500", "4300.100")
                    .replace("4300.520", "4300.100")
                    .replace("-03000.500", "-03000.100")
                    .replace("-03000.510", "-03000.100")
            })
            .collect::<Vec<_>>()
            .join("\n");
        let records = parse_gli(&text, "test.gli").unwrap();
        let c = navigation_cycle(&records, 6, &[], &SeaExplorer::default_config());
        assert!(c.fix.is_none() && c.dead_reckoned_before_fix.is_none());
        assert!(c.dive.is_some_and(|d| d.glider_dead_reckoned_end.is_none()));
    }
}
