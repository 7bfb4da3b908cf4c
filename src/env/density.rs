//! The water's in-situ density, which sets how a glider's buoyancy changes with depth.
//!
//! A glider ballasted to sink at the surface sinks slower as the water grows denser below
//! (stratification and the water's own compression): on the shared SEA035 dives the descent
//! rate halves from the surface to 190 m. The dive level asks the environment for the density
//! at each step through [`WaterDensity`]; [`StandardOcean`] is the default when nothing better
//! is known (no stratification, only compression), and a [`DensityProfile`] holds one measured
//! by a glider's CTD.

use crate::geo::GeoPoint;
use serde::{Deserialize, Serialize};

/// In-situ density of sea water.
pub trait WaterDensity: Send + Sync {
    /// kg/m³ at a time (Unix s), depth (m, positive down) and position. Never NaN.
    fn density_kg_m3(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> f64;

    /// One line saying what this is, for run summaries.
    fn describe(&self) -> String;
}

/// 1025 kg/m³ at the surface, growing with pressure only: sea water's compressibility adds
/// about 4.5 kg/m³ per 1000 m (ρ/c² with c = 1500 m/s). No stratification.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StandardOcean;

/// Surface density of the standard ocean, kg/m³.
pub const STANDARD_SURFACE_DENSITY_KG_M3: f64 = 1025.0;
/// Its growth with depth from compression, kg/m³ per m.
pub const COMPRESSION_KG_M3_PER_M: f64 = 4.5e-3;

impl WaterDensity for StandardOcean {
    fn density_kg_m3(&self, _time_s: f64, depth_m: f64, _position: GeoPoint) -> f64 {
        STANDARD_SURFACE_DENSITY_KG_M3 + COMPRESSION_KG_M3_PER_M * depth_m.max(0.0)
    }

    fn describe(&self) -> String {
        "standard ocean (1025 kg/m³ at the surface, compression only)".into()
    }
}

/// Width of a profile's depth bins, m.
const BIN_M: f64 = 10.0;
/// Weight of a new sample against a bin's mean: the profile follows the water the glider
/// flies through now, over a few dives.
const NEW_SAMPLE_WEIGHT: f64 = 0.05;

/// A density profile measured over a mission: the mean in-situ density in 10 m depth bins,
/// the same everywhere and at all times (a glider's recent dives, not a 4-D field).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DensityProfile {
    /// `[bin centre depth m, mean density kg/m³]`, depth ascending.
    pub bins: Vec<[f64; 2]>,
}

impl DensityProfile {
    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// Takes in one CTD sample.
    pub fn add(&mut self, depth_m: f64, density_kg_m3: f64) {
        if !(depth_m.is_finite()
            && density_kg_m3.is_finite()
            && (990.0..1080.0).contains(&density_kg_m3))
        {
            return;
        }
        let centre = (depth_m.max(0.0) / BIN_M).floor() * BIN_M + 0.5 * BIN_M;
        let i = self.bins.partition_point(|b| b[0] < centre);
        match self.bins.get_mut(i) {
            Some(b) if (b[0] - centre).abs() < 1e-9 => {
                b[1] += NEW_SAMPLE_WEIGHT * (density_kg_m3 - b[1]);
            }
            _ => self.bins.insert(i, [centre, density_kg_m3]),
        }
    }

    /// The density at a depth: linear between bins, held beyond the shallowest; below the
    /// deepest, the deepest plus the water's compression.
    pub fn at(&self, depth_m: f64) -> f64 {
        let Some(first) = self.bins.first() else {
            return StandardOcean.density_kg_m3(0.0, depth_m, GeoPoint::new(0.0, 0.0));
        };
        let last = self.bins[self.bins.len() - 1];
        if depth_m <= first[0] {
            return first[1];
        }
        if depth_m >= last[0] {
            return last[1] + COMPRESSION_KG_M3_PER_M * (depth_m - last[0]);
        }
        let i = self.bins.partition_point(|b| b[0] <= depth_m);
        let ([z0, r0], [z1, r1]) = (self.bins[i - 1], self.bins[i]);
        r0 + (r1 - r0) * (depth_m - z0) / (z1 - z0)
    }
}

impl WaterDensity for DensityProfile {
    fn density_kg_m3(&self, _time_s: f64, depth_m: f64, _position: GeoPoint) -> f64 {
        self.at(depth_m)
    }

    fn describe(&self) -> String {
        match (self.bins.first(), self.bins.last()) {
            (Some(a), Some(b)) => format!(
                "density profile from the glider's CTD ({:.1} kg/m³ at {:.0} m to {:.1} kg/m³ at {:.0} m)",
                a[1], a[0], b[1], b[0]
            ),
            _ => StandardOcean.describe(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_ocean_compresses() {
        let p = GeoPoint::new(0.0, 0.0);
        assert_eq!(StandardOcean.density_kg_m3(0.0, 0.0, p), 1025.0);
        assert!((StandardOcean.density_kg_m3(0.0, 1000.0, p) - 1029.5).abs() < 1e-9);
        assert_eq!(StandardOcean.density_kg_m3(0.0, -5.0, p), 1025.0);
    }

    #[test]
    fn a_profile_is_binned_interpolated_and_extended() {
        let mut d = DensityProfile::default();
        assert!(d.is_empty());
        assert_eq!(
            d.at(100.0),
            StandardOcean.density_kg_m3(0.0, 100.0, GeoPoint::new(0.0, 0.0))
        );
        d.add(3.0, 1023.0);
        d.add(104.0, 1026.0);
        d.add(f64::NAN, 1026.0);
        d.add(50.0, 2000.0);
        assert_eq!(d.bins.len(), 2);
        assert_eq!(d.at(0.0), 1023.0);
        assert!((d.at(55.0) - 1024.5).abs() < 1e-9);
        assert!((d.at(205.0) - (1026.0 + 0.45)).abs() < 1e-9);
        // Later samples move a bin's mean a little at a time.
        d.add(6.0, 1024.0);
        assert!(d.at(0.0) > 1023.0 && d.at(0.0) < 1023.1);
        assert!(d.describe().contains("CTD"));
    }
}
