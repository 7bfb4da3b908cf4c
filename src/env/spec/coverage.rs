//! Whether data cover a mission: its points inside the data's box, its start inside the
//! currents' time range. Currents a plan reaches beyond are refused or, with
//! [`OutsidePolicy::Hold`], held at their edges with a note saying so; a bathymetry that does not
//! cover the plan is always refused (holding a seabed at its edge would invent the coast).

use super::OutsidePolicy;
use crate::geo::GeoPoint;
use crate::geo::extent::LonLatBox;
use crate::time::rfc3339;

/// A mission's place and time, as far as its environment must cover it.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionWindow {
    /// The points the glider must reach (waypoints and start).
    pub points: Vec<GeoPoint>,
    /// Launch, Unix seconds.
    pub start_s: f64,
    /// The longest the mission may run, days.
    pub max_duration_days: f64,
}

impl MissionWindow {
    /// The latest the mission may end, Unix seconds.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.max_duration_days * 86_400.0
    }

    /// The smallest box around the points (`None` without points).
    pub fn lon_lat_box(&self) -> Option<LonLatBox> {
        LonLatBox::around(&self.points)
    }
}

/// What a current product covers, as read.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentsCoverage {
    /// The product's box (`None` when its edges make no box).
    pub extent: Option<LonLatBox>,
    /// How many times the product holds; a single field is valid at any time.
    pub time_count: usize,
    /// The first and last time of the loaded part, Unix seconds.
    pub loaded_first_s: f64,
    pub loaded_last_s: f64,
    /// The product's first and last time, as its report writes them.
    pub time_start: String,
    pub time_end: String,
}

/// A plan beyond the data it was given, saying what to do instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct NotCovered {
    pub message: String,
}

/// The notes a run through these currents needs, or the refusal when the plan reaches beyond
/// them and the policy is [`OutsidePolicy::Error`].
pub fn currents_coverage_notes(
    window: &MissionWindow,
    data: &CurrentsCoverage,
    policy: OutsidePolicy,
) -> Result<Vec<String>, NotCovered> {
    let start_s = window.start_s;
    let mut outside = Vec::new();
    if let (Some(plan), Some(extent)) = (window.lon_lat_box(), data.extent) {
        if !extent.covers(&plan) {
            outside.push(format!(
                "the plan spans {plan} but the currents cover {extent}"
            ));
        }
    }
    let over_time = data.time_count > 1;
    if over_time && (start_s < data.loaded_first_s || start_s > data.loaded_last_s) {
        outside.push(format!(
            "the plan starts at {} but the currents run from {} to {}",
            rfc3339(start_s),
            data.time_start,
            data.time_end
        ));
    }
    if !outside.is_empty() && policy == OutsidePolicy::Error {
        return Err(NotCovered {
            message: format!(
                "{}; use data that covers the plan, or --outside hold to hold the field at its edges",
                outside.join("; ")
            ),
        });
    }
    let mut notes: Vec<String> = outside
        .into_iter()
        .map(|o| format!("{o}: field held at its edges (--outside hold)"))
        .collect();
    if over_time && window.end_s() > data.loaded_last_s {
        notes.push(format!(
            "the currents end at {}; a mission running longer sees the last field held",
            data.time_end
        ));
    }
    Ok(notes)
}

/// Refuses a bathymetry grid (named `file` in the message) whose box does not hold the plan.
pub fn check_bathymetry_coverage(
    window: &MissionWindow,
    extent: Option<LonLatBox>,
    file: &str,
) -> Result<(), NotCovered> {
    match (window.lon_lat_box(), extent) {
        (Some(plan), Some(data)) if !data.covers(&plan) => Err(NotCovered {
            message: format!("the plan spans {plan} but the bathymetry {file} covers {data}"),
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DAY_S: f64 = 86_400.0;
    /// 2024-03-01T00:00:00Z.
    const MARCH_1_S: f64 = 1_709_251_200.0;

    fn window(points: &[(f64, f64)], start_s: f64, days: f64) -> MissionWindow {
        MissionWindow {
            points: points
                .iter()
                .map(|&(lat, lon)| GeoPoint::new(lat, lon))
                .collect(),
            start_s,
            max_duration_days: days,
        }
    }

    /// A Ligurian product: 6.5..9.8 °E, 42..44.5 °N, ten daily fields from March 1.
    fn ligurian(first_s: f64, days: usize) -> CurrentsCoverage {
        let last_s = first_s + (days - 1) as f64 * DAY_S;
        CurrentsCoverage {
            extent: LonLatBox::new(6.5, 9.8, 42.0, 44.5),
            time_count: days,
            loaded_first_s: first_s,
            loaded_last_s: last_s,
            time_start: rfc3339(first_s),
            time_end: rfc3339(last_s),
        }
    }

    fn nice_calvi(start_s: f64, days: f64) -> MissionWindow {
        window(&[(43.695, 7.27), (42.567, 8.757)], start_s, days)
    }

    #[test]
    fn a_plan_inside_the_data_flies_without_notes() {
        let data = ligurian(MARCH_1_S, 10);
        for policy in [OutsidePolicy::Error, OutsidePolicy::Hold] {
            let notes =
                currents_coverage_notes(&nice_calvi(MARCH_1_S + 3600.0, 5.0), &data, policy);
            assert_eq!(notes, Ok(vec![]), "{policy:?}");
        }
    }

    #[test]
    fn a_plan_outside_the_box_is_refused_with_what_to_do() {
        let data = ligurian(MARCH_1_S, 10);
        let to_sardinia = window(&[(43.695, 7.27), (41.0, 9.0)], MARCH_1_S, 5.0);
        let err = currents_coverage_notes(&to_sardinia, &data, OutsidePolicy::Error).unwrap_err();
        assert!(
            err.message.starts_with("the plan spans 7.270..9.000 °E, 41.000..43.695 °N but the currents cover 6.500..9.800 °E, 42.000..44.500 °N"),
            "{err}"
        );
        assert!(
            err.message.ends_with(
                "; use data that covers the plan, or --outside hold to hold the field at its edges"
            ),
            "{err}"
        );
    }

    #[test]
    fn a_plan_starting_outside_the_time_range_is_refused_for_both_reasons() {
        let data = ligurian(MARCH_1_S, 10);
        let late = window(&[(43.0, 20.0)], MARCH_1_S + 20.0 * DAY_S, 1.0);
        let err = currents_coverage_notes(&late, &data, OutsidePolicy::Error).unwrap_err();
        let reasons: Vec<&str> = err.message.split("; ").collect();
        assert_eq!(reasons.len(), 3, "{err}");
        assert!(reasons[0].contains("but the currents cover"), "{err}");
        assert_eq!(
            reasons[1],
            "the plan starts at 2024-03-21T00:00:00Z but the currents run from 2024-03-01T00:00:00Z to 2024-03-10T00:00:00Z"
        );
    }

    #[test]
    fn holding_at_the_edges_flies_with_a_note_per_reason() {
        let data = ligurian(MARCH_1_S, 10);
        let early = window(&[(43.695, 7.27), (41.0, 9.0)], MARCH_1_S - DAY_S, 3.0);
        let notes = currents_coverage_notes(&early, &data, OutsidePolicy::Hold).unwrap();
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(notes[0].starts_with("the plan spans"), "{notes:?}");
        assert!(
            notes[1].starts_with("the plan starts at 2024-02-29T00:00:00Z"),
            "{notes:?}"
        );
        for note in &notes {
            assert!(
                note.ends_with(": field held at its edges (--outside hold)"),
                "{note}"
            );
        }
    }

    #[test]
    fn a_mission_outlasting_the_data_is_told_the_last_field_is_held() {
        let data = ligurian(MARCH_1_S, 10);
        let long = nice_calvi(MARCH_1_S, 30.0);
        let notes = currents_coverage_notes(&long, &data, OutsidePolicy::Error).unwrap();
        assert_eq!(
            notes,
            vec![
                "the currents end at 2024-03-10T00:00:00Z; a mission running longer sees the last field held"
                    .to_string()
            ]
        );
    }

    #[test]
    fn a_single_field_is_valid_at_any_time() {
        let data = ligurian(MARCH_1_S, 1);
        let years_later = nice_calvi(MARCH_1_S + 800.0 * DAY_S, 30.0);
        assert_eq!(
            currents_coverage_notes(&years_later, &data, OutsidePolicy::Error),
            Ok(vec![])
        );
    }

    #[test]
    fn data_across_the_antimeridian_cover_a_plan_across_it() {
        // 170 °E to 170 °W, as a 0..360 file writes it.
        let fiji = CurrentsCoverage {
            extent: LonLatBox::new(170.0, 190.0, -25.0, -10.0),
            ..ligurian(MARCH_1_S, 10)
        };
        let across = window(
            &[(-17.0, 178.5), (-16.0, -179.0), (-18.0, 179.9)],
            MARCH_1_S,
            2.0,
        );
        assert_eq!(
            currents_coverage_notes(&across, &fiji, OutsidePolicy::Error),
            Ok(vec![])
        );
        // Data on one side only do not.
        let west_side = CurrentsCoverage {
            extent: LonLatBox::new(170.0, 180.0, -25.0, -10.0),
            ..fiji.clone()
        };
        let err = currents_coverage_notes(&across, &west_side, OutsidePolicy::Error).unwrap_err();
        assert!(err.message.contains("(across the antimeridian)"), "{err}");
        assert_eq!(
            check_bathymetry_coverage(&across, fiji.extent, "fiji.nc"),
            Ok(())
        );
    }

    #[test]
    fn a_bathymetry_that_misses_the_plan_is_refused_whatever_the_policy() {
        let grid = LonLatBox::new(7.0, 8.0, 43.0, 44.0);
        assert_eq!(
            check_bathymetry_coverage(&window(&[(43.5, 7.5)], MARCH_1_S, 1.0), grid, "g.nc"),
            Ok(())
        );
        let err = check_bathymetry_coverage(&nice_calvi(MARCH_1_S, 1.0), grid, "g.nc").unwrap_err();
        assert_eq!(
            err.message,
            "the plan spans 7.270..8.757 °E, 42.567..43.695 °N but the bathymetry g.nc covers 7.000..8.000 °E, 43.000..44.000 °N"
        );
    }
}
