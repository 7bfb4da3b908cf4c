//! The water's in-situ density from the payload's CTD, and a mission's CTD profile for the
//! windows that have no sample of their own.

use crate::stats::median;
use crate::vehicle::seaexplorer::formats::{CtdSample, NavRecord};
use serde::Serialize;

/// In-situ density (TEOS-10, `gsw`) from a CTD sample. Absolute Salinity is taken as Reference
/// Salinity and Conservative Temperature as the in-situ temperature: both approximations change
/// the density by about 0.02 kg/m³ (about 1 cc of buoyancy) over these depths.
pub fn in_situ_density_kg_m3(s: &CtdSample) -> Option<f64> {
    let sp = gsw::practical_salinity::sp_from_c(
        s.conductivity_s_per_m * 10.0,
        s.temperature_c,
        s.pressure_dbar,
    )
    .ok()?;
    if !(2.0..=42.0).contains(&sp) {
        return None;
    }
    let sa = gsw::conversions::sr_from_sp(sp);
    gsw::volume::rho(sa, s.temperature_c, s.pressure_dbar)
        .ok()
        .filter(|r| r.is_finite())
}

/// A mission's CTD profile: the median in-situ density in depth bins, from that mission's
/// own CTD samples (all cycles together), for the windows that have no CTD sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DensityProfile {
    /// Width of the depth bins, m.
    pub bin_m: f64,
    /// (median depth in m, median density in kg/m³, samples) of each bin, shallowest first;
    /// only bins with at least [`DensityProfile::MIN_BIN_SAMPLES`] samples.
    pub bins: Vec<(f64, f64, usize)>,
}

impl DensityProfile {
    /// Default bin width, m: fine against the 15–20 m a 180 s window spans vertically.
    pub const BIN_M: f64 = 10.0;
    /// Fewer samples in a bin than this and it is left out (a spike, a sensor start-up).
    pub const MIN_BIN_SAMPLES: usize = 3;

    /// The profile of (depth m, density kg/m³) points; `None` when no bin has enough samples.
    pub fn from_points(points: &[(f64, f64)], bin_m: f64) -> Option<Self> {
        if !(bin_m.is_finite() && bin_m > 0.0) {
            return None;
        }
        let mut by_bin: std::collections::BTreeMap<i64, (Vec<f64>, Vec<f64>)> = Default::default();
        for &(depth_m, density) in points {
            if depth_m.is_finite() && density.is_finite() && depth_m >= 0.0 {
                let bin = by_bin.entry((depth_m / bin_m).floor() as i64).or_default();
                bin.0.push(depth_m);
                bin.1.push(density);
            }
        }
        let bins: Vec<(f64, f64, usize)> = by_bin
            .into_values()
            .filter(|(z, _)| z.len() >= Self::MIN_BIN_SAMPLES)
            .map(|(mut z, mut d)| (median(&mut z), median(&mut d), z.len()))
            .collect();
        (!bins.is_empty()).then_some(Self { bin_m, bins })
    }

    /// Density at a depth: linear between the bins' median depths, the outermost bin's value up
    /// to one bin width beyond it, `None` further out (the CTD never sampled there).
    pub fn density_at(&self, depth_m: f64) -> Option<f64> {
        let (first, last) = (self.bins.first()?, self.bins.last()?);
        if !depth_m.is_finite() || depth_m < first.0 - self.bin_m || depth_m > last.0 + self.bin_m {
            return None;
        }
        if depth_m <= first.0 {
            return Some(first.1);
        }
        if depth_m >= last.0 {
            return Some(last.1);
        }
        let upper = self.bins.partition_point(|b| b.0 < depth_m);
        let (a, b) = (self.bins[upper - 1], self.bins[upper]);
        Some(a.1 + (b.1 - a.1) * (depth_m - a.0) / (b.0 - a.0))
    }
}

/// The depth of each CTD sample (the navigation depth interpolated at its time, so that
/// profile and windows share one depth) and its in-situ density. Samples more than 60 s from
/// the nearest navigation record on either side are left out.
pub fn ctd_depth_density(records: &[NavRecord], ctd: &[CtdSample]) -> Vec<(f64, f64)> {
    let mut nav: Vec<(f64, f64)> = records.iter().map(|r| (r.time_s, r.depth_m)).collect();
    nav.sort_by(|a, b| a.0.total_cmp(&b.0));
    ctd.iter()
        .filter_map(|s| {
            let density = in_situ_density_kg_m3(s)?;
            let after = nav.partition_point(|(t, _)| *t < s.time_s);
            let (t1, z1) = *nav.get(after)?;
            if t1 == s.time_s {
                return Some((z1, density));
            }
            let (t0, z0) = *nav.get(after.checked_sub(1)?)?;
            if s.time_s - t0 > 60.0 || t1 - s.time_s > 60.0 {
                return None;
            }
            Some((z0 + (z1 - z0) * (s.time_s - t0) / (t1 - t0), density))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::density_at_depth;
    use super::*;

    #[test]
    fn density_profiles_take_bin_medians_and_stop_beyond_the_samples() {
        let mut points = Vec::new();
        for i in 0..100 {
            let z = 20.0 + i as f64;
            points.push((z, density_at_depth(z)));
        }
        points.push((55.0, 2000.0)); // a spike: the bin median ignores it
        points.push((400.0, 1030.0)); // a lone sample: too few for a bin
        let p = DensityProfile::from_points(&points, 10.0).unwrap();
        assert_eq!(p.bins.len(), 10, "{:?}", p.bins);
        assert_eq!(p.bins[0].0, 24.5, "the median depth of the bin's samples");
        for z in [30.0, 57.3, 99.0, 114.0] {
            let d = p.density_at(z).unwrap();
            assert!((d - density_at_depth(z)).abs() < 0.01, "{z}: {d}");
        }
        assert_eq!(
            p.density_at(15.0),
            Some(p.bins[0].1),
            "held one bin beyond the top"
        );
        assert_eq!(p.density_at(14.0), None);
        assert_eq!(p.density_at(125.0), None);
        assert_eq!(p.density_at(f64::NAN), None);
        assert!(DensityProfile::from_points(&[(10.0, 1025.0)], 10.0).is_none());
        assert!(DensityProfile::from_points(&points, 0.0).is_none());
    }

    #[test]
    fn density_of_standard_sea_water() {
        // C = 4.29140 S/m at 15 °C and 0 dbar is practical salinity 35 by definition.
        let s = CtdSample {
            time_s: 0.0,
            conductivity_s_per_m: 4.2914,
            temperature_c: 15.0,
            pressure_dbar: 0.0,
        };
        let rho = in_situ_density_kg_m3(&s).unwrap();
        assert!((rho - 1026.0).abs() < 0.2, "{rho}");
        let deep = CtdSample {
            pressure_dbar: 1000.0,
            ..s
        };
        assert!(in_situ_density_kg_m3(&deep).unwrap() > rho + 4.0);
    }
}
