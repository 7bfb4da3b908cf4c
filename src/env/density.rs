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

/// Densities a profile takes, kg/m³: fresh water at 40 °C to the densest brine at 6000 m.
const PLAUSIBLE_KG_M3: std::ops::Range<f64> = 990.0..1080.0;

/// A density profile: the in-situ density in 10 m depth bins, the same everywhere and at all
/// times (a glider's recent dives or one cast, not a 4-D field).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DensityProfile {
    /// `[bin depth m, density kg/m³]`, depth ascending.
    pub bins: Vec<[f64; 2]>,
    /// Where it came from, for run summaries (empty: the glider's CTD).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

/// Why a density profile could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DensityProfileError {
    #[error("{origin}: line {line}: {message}")]
    Line {
        origin: String,
        line: usize,
        message: String,
    },
    #[error("{origin}: no density samples (give `depth_m,density_kg_m3` rows)")]
    Empty { origin: String },
}

impl DensityProfile {
    /// The profile of (depth m, density kg/m³) samples at any spacing (a cast every metre, a
    /// climatology every 50 m, a glider's CTD samples): the median depth and density of each
    /// 10 m bin, so that a spike in one sample moves nothing. Samples that are not finite, above
    /// the surface or outside 990–1080 kg/m³ are left out; `None` when none is left.
    pub fn from_samples(samples: &[(f64, f64)], source: &str) -> Option<Self> {
        let mut by_bin: std::collections::BTreeMap<i64, (Vec<f64>, Vec<f64>)> = Default::default();
        for &(depth_m, density_kg_m3) in samples {
            if depth_m.is_finite() && depth_m >= 0.0 && PLAUSIBLE_KG_M3.contains(&density_kg_m3) {
                let bin = by_bin.entry((depth_m / BIN_M).floor() as i64).or_default();
                bin.0.push(depth_m);
                bin.1.push(density_kg_m3);
            }
        }
        let bins: Vec<[f64; 2]> = by_bin
            .into_values()
            .map(|(mut z, mut d)| [crate::stats::median(&mut z), crate::stats::median(&mut d)])
            .collect();
        (!bins.is_empty()).then(|| Self {
            bins,
            source: source.to_string(),
        })
    }

    /// A profile written as text: one `depth_m,density_kg_m3` pair per line (comma, semicolon,
    /// tab or spaces between them), `#` comments and one header line allowed. Unlike
    /// [`DensityProfile::from_samples`], a row that is not a plausible sample is an error that
    /// names its line: a file given by hand should say what it means.
    pub fn read_table(text: &str, origin: &str) -> Result<Self, DensityProfileError> {
        let mut samples = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
            let bad = |message: String| DensityProfileError::Line {
                origin: origin.to_string(),
                line: k + 1,
                message,
            };
            match numbers.as_slice() {
                // A header: words only, before any sample.
                _ if samples.is_empty() && numbers.iter().all(Option::is_none) => continue,
                [Some(depth_m), Some(density_kg_m3)] => {
                    if !(depth_m.is_finite() && *depth_m >= 0.0) {
                        return Err(bad(format!(
                            "depth {depth_m} m: give metres below the surface (≥ 0)"
                        )));
                    }
                    if !PLAUSIBLE_KG_M3.contains(density_kg_m3) {
                        return Err(bad(format!(
                            "density {density_kg_m3} kg/m³ is not sea water's (990–1080): give in-situ density in kg/m³, not σ or g/cm³"
                        )));
                    }
                    samples.push((*depth_m, *density_kg_m3));
                }
                _ => {
                    return Err(bad(format!(
                        "`{line}`: expected two numbers, depth_m and density_kg_m3"
                    )));
                }
            }
        }
        Self::from_samples(&samples, origin).ok_or_else(|| DensityProfileError::Empty {
            origin: origin.to_string(),
        })
    }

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
                "density profile from {} ({:.1} kg/m³ at {:.0} m to {:.1} kg/m³ at {:.0} m)",
                if self.source.is_empty() {
                    "the glider's CTD"
                } else {
                    self.source.as_str()
                },
                a[1],
                a[0],
                b[1],
                b[0]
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

    #[test]
    fn samples_become_bin_medians_whatever_their_spacing() {
        // A cast every metre with one spike, and a climatology point every 50 m below.
        let mut samples: Vec<(f64, f64)> = (0..20)
            .map(|z| (z as f64, 1027.0 + 0.01 * z as f64))
            .collect();
        samples[4].1 = 1060.0;
        samples.extend([
            (50.0, 1028.0),
            (100.0, 1028.5),
            (f64::NAN, 1028.0),
            (120.0, 5.0),
        ]);
        let p = DensityProfile::from_samples(&samples, "cast.csv").unwrap();
        assert_eq!(p.bins.len(), 4);
        // 0–9 m: the median of ten samples, the spike at 4 m left behind.
        assert_eq!(p.bins[0][0], 4.5);
        assert!((p.bins[0][1] - 1027.055).abs() < 1e-9, "{:?}", p.bins[0]);
        assert_eq!(p.bins[2], [50.0, 1028.0]);
        assert!((p.at(75.0) - 1028.25).abs() < 1e-9);
        assert!(p.describe().contains("cast.csv"));
        assert!(DensityProfile::from_samples(&[(-1.0, 1027.0)], "x").is_none());
    }

    #[test]
    fn a_table_is_read_or_refused_with_its_line() {
        let text = "# CTD cast, station 4\ndepth_m,density_kg_m3\n0,1026.1\n10;1026.4\n200\t1028.9 # bottom\n";
        let p = DensityProfile::read_table(text, "cast.csv").unwrap();
        assert_eq!(p.bins, vec![[0.0, 1026.1], [10.0, 1026.4], [200.0, 1028.9]]);
        let err = |t: &str| {
            DensityProfile::read_table(t, "cast.csv")
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err("0,1026\n10,26.4\n"),
            "cast.csv: line 2: density 26.4 kg/m³ is not sea water's (990–1080): give in-situ density in kg/m³, not σ or g/cm³"
        );
        assert!(err("0,1026\n-5,1026\n").starts_with("cast.csv: line 2: depth -5 m"));
        assert!(err("0,1026\nten,1026\n").contains("line 2: `ten,1026`: expected two numbers"));
        assert!(err("0,1026,3\n").contains("line 1"));
        assert!(err("depth,density\n").contains("no density samples"));
        assert!(err("").contains("no density samples"));
    }
}
