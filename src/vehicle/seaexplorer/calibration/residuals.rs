//! A model against the windows: the net buoyancy each window has beyond its ballast, and the
//! depth rate, speed and angle of attack the model gives for the logged pitch and ballast.

use super::REFERENCE_DENSITY_KG_M3;
use super::windows::SteadySegment;
use crate::vehicle::flight::{FlightModel, SteadyGlideModel, VerticalTarget};
use serde::Serialize;

/// The buoyancy the glider has beyond its ballast, per window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BuoyancyTerms {
    /// Trim per mission: net buoyancy at zero ballast, at 1025 kg/m³ and the surface, cc.
    pub trims_cc: Vec<(String, f64)>,
    /// Buoyancy gained per kg/m³ of denser water, cc (the hull volume over ρ); `None` when
    /// the fit ran without CTD density.
    pub density_cc_per_kg_m3: Option<f64>,
    /// Buoyancy change with depth, cc/m: `*`, one value shared by the missions with CTD
    /// density, and one per mission without (where it also absorbs the stratification).
    pub depth_cc_per_m: Vec<(String, f64)>,
}

impl BuoyancyTerms {
    /// A mission's own entry, else the shared `*` one, else 0.
    fn lookup(table: &[(String, f64)], mission: &str) -> f64 {
        table
            .iter()
            .find(|(m, _)| m == mission)
            .or_else(|| table.iter().find(|(m, _)| m == "*"))
            .map_or(0.0, |(_, v)| *v)
    }

    /// Net buoyancy beyond the ballast for a window, cc.
    pub fn offset_cc(&self, s: &SteadySegment) -> f64 {
        let density = match (self.density_cc_per_kg_m3, s.density_kg_m3) {
            (Some(k), Some(rho)) => k * (rho - REFERENCE_DENSITY_KG_M3),
            _ => 0.0,
        };
        Self::lookup(&self.trims_cc, &s.mission)
            + density
            + Self::lookup(&self.depth_cc_per_m, &s.mission) * s.depth_m
    }
}

/// One window against the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationRow {
    pub segment: SteadySegment,
    /// Depth rate the model gives for the logged pitch and ballast.
    pub modelled_vertical_speed_mps: Option<f64>,
    /// Horizontal speed through water the model gives for the logged pitch and depth rate.
    pub modelled_horizontal_speed_mps: Option<f64>,
    pub modelled_angle_of_attack_deg: Option<f64>,
    /// Net buoyancy (cc) the model needs for the logged pitch and depth rate.
    pub modelled_net_buoyancy_cc: Option<f64>,
    /// Net buoyancy (cc) the logged ballast gives with the fitted buoyancy terms.
    pub net_buoyancy_cc: f64,
}

/// Compares a model with buoyancy terms to windows.
pub fn evaluate(
    model: &SteadyGlideModel,
    terms: &BuoyancyTerms,
    segments: &[SteadySegment],
) -> Vec<CalibrationRow> {
    segments
        .iter()
        .map(|s| {
            let mut m = *model;
            m.ballast_limit_cc = f64::INFINITY;
            m.trim_cc = terms.offset_cc(s);
            let forward = m
                .solve(
                    s.pitch_deg,
                    s.direction,
                    VerticalTarget::Ballast { cc: s.ballast_cc },
                )
                .ok();
            m.trim_cc = 0.0;
            let inverse = m
                .solve(
                    s.pitch_deg,
                    s.direction,
                    VerticalTarget::VerticalSpeed {
                        mps: s.vertical_speed_mps,
                    },
                )
                .ok();
            CalibrationRow {
                segment: s.clone(),
                modelled_vertical_speed_mps: forward.map(|f| f.vertical_speed_mps),
                modelled_horizontal_speed_mps: inverse.map(|f| f.horizontal_speed_mps),
                modelled_angle_of_attack_deg: inverse.map(|f| f.angle_of_attack_deg),
                modelled_net_buoyancy_cc: inverse.map(|f| f.ballast_cc),
                net_buoyancy_cc: s.ballast_cc + terms.offset_cc(s),
            }
        })
        .collect()
}
