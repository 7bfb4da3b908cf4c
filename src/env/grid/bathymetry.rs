//! Seabed depth on a regular 2-D grid, interpolated bilinearly over the valid cells.

use super::{Axis, GridError, LonWrap};
use crate::env::Bathymetry;
use crate::geo::GeoPoint;

/// Seabed depth on a regular 2-D grid (m, positive down; land ≤ 0; NaN = no data).
#[derive(Debug, Clone)]
pub struct GridBathymetry {
    lat_deg: Axis,
    lon_deg: Axis,
    depth_m: Vec<f32>,
    label: String,
    lon_wrap: LonWrap,
}

impl GridBathymetry {
    /// `depth_m` is indexed `[lat][lon]`.
    pub fn new(lat_deg: Axis, lon_deg: Axis, depth_m: Vec<f32>) -> Result<Self, GridError> {
        let expected = lat_deg.len() * lon_deg.len();
        if depth_m.len() != expected {
            return Err(GridError::WrongLength {
                name: "depth_m",
                expected,
                got: depth_m.len(),
            });
        }
        let lon_wrap = LonWrap::for_axis(&lon_deg);
        Ok(Self {
            lat_deg,
            lon_deg,
            depth_m,
            label: "gridded bathymetry".into(),
            lon_wrap,
        })
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub fn lat_axis(&self) -> &Axis {
        &self.lat_deg
    }

    pub fn lon_axis(&self) -> &Axis {
        &self.lon_deg
    }

    /// The stored depth (m, positive down; land negative; NaN missing) at a node.
    pub fn node(&self, iy: usize, ix: usize) -> f32 {
        self.depth_m[iy * self.lon_deg.len() + ix]
    }
}

impl Bathymetry for GridBathymetry {
    fn seabed_depth_m(&self, position: GeoPoint) -> Option<f64> {
        let by = self.lat_deg.bracket(position.lat_deg);
        let bx = self.lon_wrap.bracket(&self.lon_deg, position.lon_deg);
        let nx = self.lon_deg.len();
        let mut sum = 0.0;
        let mut weight = 0.0;
        for (iy, wy) in [
            (by.lower, 1.0 - by.upper_weight),
            (by.upper, by.upper_weight),
        ] {
            for (ix, wx) in [
                (bx.lower, 1.0 - bx.upper_weight),
                (bx.upper, bx.upper_weight),
            ] {
                let d = self.depth_m[iy * nx + ix];
                let w = wy * wx;
                if w > 0.0 && !d.is_nan() {
                    sum += w * d as f64;
                    weight += w;
                }
            }
        }
        (weight > 1e-12).then(|| sum / weight)
    }

    fn describe(&self) -> String {
        format!(
            "{}: {} × {}",
            self.label,
            self.lat_deg.summary("lat", "°", 3),
            self.lon_deg.summary("lon", "°", 3)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bathymetry_is_bilinear_and_skips_missing_cells() {
        let lat = Axis::regular("lat", 0.0, 1.0, 2).unwrap();
        let lon = Axis::regular("lon", 0.0, 1.0, 2).unwrap();
        let b = GridBathymetry::new(lat, lon, vec![100.0, 200.0, 300.0, f32::NAN]).unwrap();
        assert_eq!(b.seabed_depth_m(GeoPoint::new(0.0, 0.5)), Some(150.0));
        let all_nan = GridBathymetry::new(
            Axis::regular("lat", 0.0, 1.0, 1).unwrap(),
            Axis::regular("lon", 0.0, 1.0, 1).unwrap(),
            vec![f32::NAN],
        )
        .unwrap();
        assert_eq!(all_nan.seabed_depth_m(GeoPoint::new(0.0, 0.0)), None);
    }
}
