//! How well a model matches the windows, summed up: the depth-rate errors over a set of rows,
//! the rows averaged by mission and direction, and the through-water speed the model gives a
//! dive (to set beside the speed over ground its GPS fixes measure).

use super::residuals::CalibrationRow;
use crate::vehicle::flight::GlideDirection;
use serde::Serialize;

/// The relative depth-rate error of each row, `(modelled − logged) / logged`. A row the model
/// has no steady glide for counts as 1 (100 %): the fit must not gain by losing a window.
pub fn relative_depth_rate_errors(rows: &[CalibrationRow]) -> Vec<f64> {
    rows.iter()
        .map(|r| match r.modelled_vertical_speed_mps {
            Some(w) => (w - r.segment.vertical_speed_mps) / r.segment.vertical_speed_mps,
            None => 1.0,
        })
        .collect()
}

/// Root mean square of [`relative_depth_rate_errors`], percent; 0 for no rows.
pub fn rms_relative_error_percent(rows: &[CalibrationRow]) -> f64 {
    100.0 * root_mean_square(&relative_depth_rate_errors(rows))
}

/// Largest magnitude of [`relative_depth_rate_errors`], percent; 0 for no rows.
pub fn max_relative_error_percent(rows: &[CalibrationRow]) -> f64 {
    100.0
        * relative_depth_rate_errors(rows)
            .iter()
            .fold(0.0f64, |a, e| a.max(e.abs()))
}

/// Root mean square of the depth-rate error (modelled − logged), m/s; a row the model has no
/// glide for counts its whole logged rate. 0 for no rows.
pub fn rms_depth_rate_error_mps(rows: &[CalibrationRow]) -> f64 {
    let errors: Vec<f64> = rows
        .iter()
        .map(|r| r.modelled_vertical_speed_mps.unwrap_or(0.0) - r.segment.vertical_speed_mps)
        .collect();
    root_mean_square(&errors)
}

fn root_mean_square(values: &[f64]) -> f64 {
    (values.iter().map(|x| x * x).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// The mean of values, `None` for none.
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The windows of one mission in one direction, averaged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowGroupMeans {
    pub mission: String,
    pub direction: GlideDirection,
    pub windows: usize,
    pub mean_pitch_deg: f64,
    pub mean_ballast_cc: f64,
    /// The logged depth rate, m/s.
    pub mean_logged_vertical_speed_mps: f64,
    /// The modelled values average the windows the model gives a steady glide; `None` when it
    /// gives none of the group's windows one.
    pub mean_modelled_vertical_speed_mps: Option<f64>,
    pub mean_modelled_horizontal_speed_mps: Option<f64>,
    pub mean_modelled_angle_of_attack_deg: Option<f64>,
}

/// The rows averaged by mission and direction: missions in name order, and within a mission
/// the ascents before the descents (the order of their names).
pub fn means_by_mission_and_direction(rows: &[CalibrationRow]) -> Vec<WindowGroupMeans> {
    let mut groups: Vec<(&str, &str, GlideDirection)> = rows
        .iter()
        .map(|r| {
            let d = r.segment.direction;
            (r.segment.mission.as_str(), d.name(), d)
        })
        .collect();
    groups.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
    groups.dedup();
    groups
        .into_iter()
        .map(|(mission, _, direction)| {
            let group: Vec<&CalibrationRow> = rows
                .iter()
                .filter(|r| r.segment.mission == mission && r.segment.direction == direction)
                .collect();
            let mean_of = |f: &dyn Fn(&CalibrationRow) -> Option<f64>| {
                mean(&group.iter().filter_map(|r| f(r)).collect::<Vec<f64>>())
            };
            // A group holds at least one row, so the logged means always exist.
            let logged =
                |f: &dyn Fn(&CalibrationRow) -> f64| mean_of(&|r| Some(f(r))).unwrap_or(0.0);
            WindowGroupMeans {
                mission: mission.to_string(),
                direction,
                windows: group.len(),
                mean_pitch_deg: logged(&|r| r.segment.pitch_deg),
                mean_ballast_cc: logged(&|r| r.segment.ballast_cc),
                mean_logged_vertical_speed_mps: logged(&|r| r.segment.vertical_speed_mps),
                mean_modelled_vertical_speed_mps: mean_of(&|r| r.modelled_vertical_speed_mps),
                mean_modelled_horizontal_speed_mps: mean_of(&|r| r.modelled_horizontal_speed_mps),
                mean_modelled_angle_of_attack_deg: mean_of(&|r| r.modelled_angle_of_attack_deg),
            }
        })
        .collect()
}

/// The horizontal speed through water the model gives one dive's windows, weighted by their
/// durations, m/s; `None` when the model gives none of them a glide (or the dive has none).
pub fn dive_mean_modelled_horizontal_speed_mps(
    rows: &[CalibrationRow],
    mission: &str,
    cycle: u32,
) -> Option<f64> {
    let speeds: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.segment.mission == mission && r.segment.cycle == cycle)
        .filter_map(|r| {
            r.modelled_horizontal_speed_mps
                .map(|u| (u, r.segment.duration_s))
        })
        .collect();
    let total_s: f64 = speeds.iter().map(|(_, d)| d).sum();
    (total_s > 0.0).then(|| speeds.iter().map(|(u, d)| u * d).sum::<f64>() / total_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::calibration::{DensitySource, SteadySegment};

    /// A row of a window logged at `logged` m/s that the model flies at `modelled`.
    fn row(
        mission: &str,
        cycle: u32,
        direction: GlideDirection,
        logged: f64,
        modelled: Option<f64>,
    ) -> CalibrationRow {
        CalibrationRow {
            segment: SteadySegment {
                mission: mission.into(),
                cycle,
                direction,
                pitch_deg: 20.0,
                ballast_cc: -200.0,
                vertical_speed_mps: logged,
                depth_m: 100.0,
                density_kg_m3: None,
                density_source: DensitySource::None,
                duration_s: 180.0,
            },
            modelled_vertical_speed_mps: modelled,
            modelled_horizontal_speed_mps: modelled.map(|w| 2.0 * w),
            modelled_angle_of_attack_deg: modelled.map(|_| 3.0),
            modelled_net_buoyancy_cc: None,
            net_buoyancy_cc: -200.0,
        }
    }

    #[test]
    fn depth_rate_errors_of_known_rows() {
        use GlideDirection::Descent;
        // +10 %, −20 %, and a window with no glide: 100 %.
        let rows = [
            row("a", 1, Descent, 0.2, Some(0.22)),
            row("a", 1, Descent, 0.1, Some(0.08)),
            row("a", 1, Descent, 0.15, None),
        ];
        let e = relative_depth_rate_errors(&rows);
        assert!((e[0] - 0.1).abs() < 1e-12 && (e[1] + 0.2).abs() < 1e-12 && e[2] == 1.0);
        let rms = rms_relative_error_percent(&rows);
        assert!((rms - 100.0 * (1.05f64 / 3.0).sqrt()).abs() < 1e-9, "{rms}");
        assert_eq!(max_relative_error_percent(&rows), 100.0);
        // 0.02, −0.02 and the whole 0.15 m/s.
        let mps = rms_depth_rate_error_mps(&rows);
        assert!((mps - ((0.0004f64 + 0.0004 + 0.0225) / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(rms_relative_error_percent(&[]), 0.0);
        assert_eq!(rms_depth_rate_error_mps(&[]), 0.0);
    }

    #[test]
    fn groups_are_averaged_by_mission_then_ascents_before_descents() {
        use GlideDirection::{Ascent, Descent};
        let rows = [
            row("b", 1, Descent, 0.2, Some(0.2)),
            row("a", 1, Descent, 0.1, Some(0.12)),
            row("a", 2, Ascent, 0.3, None),
            row("a", 2, Descent, 0.3, Some(0.2)),
        ];
        let g = means_by_mission_and_direction(&rows);
        let keys: Vec<(&str, GlideDirection, usize)> = g
            .iter()
            .map(|g| (g.mission.as_str(), g.direction, g.windows))
            .collect();
        assert_eq!(
            keys,
            [("a", Ascent, 1), ("a", Descent, 2), ("b", Descent, 1)]
        );
        assert!((g[1].mean_logged_vertical_speed_mps - 0.2).abs() < 1e-12);
        assert!((g[1].mean_modelled_vertical_speed_mps.unwrap() - 0.16).abs() < 1e-12);
        assert!((g[1].mean_modelled_horizontal_speed_mps.unwrap() - 0.32).abs() < 1e-12);
        assert_eq!(g[1].mean_pitch_deg, 20.0);
        assert_eq!(g[1].mean_ballast_cc, -200.0);
        // The model flies none of a's ascents: no modelled means, the logged ones still.
        assert_eq!(g[0].mean_modelled_vertical_speed_mps, None);
        assert_eq!(g[0].mean_modelled_angle_of_attack_deg, None);
        assert_eq!(g[0].mean_logged_vertical_speed_mps, 0.3);
        assert!(means_by_mission_and_direction(&[]).is_empty());
    }

    #[test]
    fn a_dives_speed_through_water_is_weighted_by_window_duration() {
        use GlideDirection::{Ascent, Descent};
        let mut long = row("a", 3, Ascent, 0.2, Some(0.2)); // 0.4 m/s for 540 s
        long.segment.duration_s = 540.0;
        let rows = [
            row("a", 3, Descent, 0.1, Some(0.1)), // 0.2 m/s for 180 s
            long,
            row("a", 3, Descent, 0.1, None), // no glide: not counted
            row("a", 4, Descent, 0.5, Some(0.5)),
            row("b", 3, Descent, 0.5, Some(0.5)),
        ];
        let u = dive_mean_modelled_horizontal_speed_mps(&rows, "a", 3).unwrap();
        assert!(
            (u - (0.2 * 180.0 + 0.4 * 540.0) / 720.0).abs() < 1e-12,
            "{u}"
        );
        assert_eq!(dive_mean_modelled_horizontal_speed_mps(&rows, "a", 5), None);
        assert_eq!(
            dive_mean_modelled_horizontal_speed_mps(&rows[2..3], "a", 3),
            None
        );
    }
}
