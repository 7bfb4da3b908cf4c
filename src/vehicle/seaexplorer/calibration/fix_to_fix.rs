//! Speed over ground from the GPS fixes either side of each dive: the only horizontal speed
//! the logs measure (the current included).

use crate::vehicle::Phase;
use crate::vehicle::seaexplorer::formats::NavRecord;
use serde::Serialize;

/// Speed over ground of one dive, from the GPS fix before it to the first fix after it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixToFix {
    pub mission: String,
    pub cycle: u32,
    pub distance_m: f64,
    pub elapsed_s: f64,
    pub speed_over_ground_mps: f64,
    /// Bearing from the first fix to the second, degrees.
    pub bearing_deg: f64,
}

/// The GPS position of a record: `None` without one, or when the row's position is the
/// glider's dead reckoning (`DeadReckoning` = 1).
fn gps_fix(r: &NavRecord) -> Option<(f64, f64)> {
    match (r.lat_deg, r.lon_deg, r.dead_reckoning) {
        (Some(lat), Some(lon), None | Some(false)) => Some((lat, lon)),
        _ => None,
    }
}

/// Fix-to-fix speeds over ground: positions in the logs are held at the last GPS fix while
/// underwater, so the dive of cycle N runs from the position its descent holds to the first new
/// position logged in cycle N + 1. Rows without a position, or whose position is dead-reckoned,
/// are passed over. `cycles` are (mission, cycle, records) in cycle order.
pub fn fix_to_fix_speeds(cycles: &[(&str, u32, &[NavRecord])]) -> Vec<FixToFix> {
    let mut out = Vec::new();
    for pair in cycles.windows(2) {
        let ((mission, cycle, a), (next_mission, next_cycle, b)) = (pair[0], pair[1]);
        if mission != next_mission || next_cycle != cycle + 1 {
            continue;
        }
        // The dive starts at the first 110 after the surface phase; its position is the fix
        // the descent holds.
        let Some(dive_start) = a.iter().position(|r| r.phase() == Some(Phase::InflectDown)) else {
            continue;
        };
        let Some(descent) = a[dive_start..]
            .iter()
            .position(|r| r.phase() == Some(Phase::Descent))
        else {
            continue;
        };
        // The last GPS fix at or before the descent's start.
        let Some(start) = a[..=dive_start + descent].iter().rev().find_map(gps_fix) else {
            continue;
        };
        let Some((fix, end)) = b
            .iter()
            .find_map(|r| gps_fix(r).filter(|p| *p != start).map(|p| (r, p)))
        else {
            continue;
        };
        let p0 = crate::geo::GeoPoint::new(start.0, start.1);
        let p1 = crate::geo::GeoPoint::new(end.0, end.1);
        let elapsed_s = fix.time_s - a[dive_start].time_s;
        // A cycle file cut short (the first of a download, a recovery) is no dive.
        if elapsed_s < 1_800.0 {
            continue;
        }
        let (distance_m, bearing_deg) = crate::geo::distance_and_bearing(p0, p1);
        out.push(FixToFix {
            mission: mission.to_string(),
            cycle,
            distance_m,
            elapsed_s,
            speed_over_ground_mps: distance_m / elapsed_s,
            bearing_deg,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::record;
    use super::*;

    #[test]
    fn fix_to_fix_passes_over_dead_reckoned_positions() {
        let at = |t: f64, state: u16, lat: f64, lon: f64, dr: Option<bool>| NavRecord {
            lat_deg: Some(lat),
            lon_deg: Some(lon),
            dead_reckoning: dr,
            ..record(t, state, 0.0)
        };
        let a = vec![
            at(0.0, 116, 43.0, 7.0, Some(false)),
            at(10.0, 110, 43.0, 7.0, Some(false)),
            at(20.0, 100, 43.001, 7.001, Some(true)),
            at(3000.0, 117, 43.01, 7.02, Some(true)),
        ];
        let b = vec![
            at(3600.0, 115, 43.02, 7.03, Some(true)),
            record(3610.0, 116, 0.0),
            at(3620.0, 116, 43.01, 7.0, Some(false)),
        ];
        let f = fix_to_fix_speeds(&[("m", 1, &a), ("m", 2, &b)]);
        assert_eq!(f.len(), 1);
        // From the fix at 43.0 °N to the next real fix 0.01° north: about 1.11 km.
        assert!((f[0].distance_m - 1111.0).abs() < 5.0, "{:?}", f[0]);
        assert_eq!(f[0].elapsed_s, 3610.0);
        assert!(f[0].bearing_deg.abs() < 1.0 || f[0].bearing_deg > 359.0);
    }
}
