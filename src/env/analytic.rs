//! Closed-form fields: the oracles that tests and benchmarks check the simulator against.

use super::{Bathymetry, Current, CurrentField};
use crate::geo::{GeoPoint, radii_of_curvature_m};

/// The same current everywhere, at every depth and time.
#[derive(Debug, Clone, Copy)]
pub struct UniformCurrent(pub Current);

impl UniformCurrent {
    pub fn new(east_mps: f64, north_mps: f64) -> Self {
        Self(Current {
            east_mps,
            north_mps,
        })
    }
}

impl CurrentField for UniformCurrent {
    fn current_at(&self, _time_s: f64, _depth_m: f64, _position: GeoPoint) -> Current {
        self.0
    }

    fn describe(&self) -> String {
        format!(
            "uniform current {:.3} m/s towards {:.1}°",
            self.0.speed_mps(),
            self.0.direction_deg()
        )
    }
}

/// No current at all.
pub fn still_water() -> UniformCurrent {
    UniformCurrent(Current::ZERO)
}

/// An eastward current growing linearly northward: `u = shear_per_s · y`, `v = 0`, where `y` is
/// the northward distance (m) from `origin` measured along the meridian. The time-optimal
/// heading in this flow is known in closed form (docs/models.md §4).
#[derive(Debug, Clone, Copy)]
pub struct LinearShearCurrent {
    pub origin: GeoPoint,
    pub shear_per_s: f64,
}

impl CurrentField for LinearShearCurrent {
    fn current_at(&self, _time_s: f64, _depth_m: f64, position: GeoPoint) -> Current {
        let mid = 0.5 * (position.lat_deg + self.origin.lat_deg);
        let (m, _) = radii_of_curvature_m(mid);
        let y_m = (position.lat_deg - self.origin.lat_deg).to_radians() * m;
        Current {
            east_mps: self.shear_per_s * y_m,
            north_mps: 0.0,
        }
    }

    fn describe(&self) -> String {
        format!("linear shear u = {:e} 1/s · y", self.shear_per_s)
    }
}

/// A bathymetry that never limits the dive.
#[derive(Debug, Clone, Copy, Default)]
pub struct DeepOcean;

impl Bathymetry for DeepOcean {
    fn seabed_depth_m(&self, _position: GeoPoint) -> Option<f64> {
        None
    }

    fn describe(&self) -> String {
        "no bathymetry (deep water everywhere)".into()
    }
}

/// A flat seabed at a fixed depth.
#[derive(Debug, Clone, Copy)]
pub struct FlatSeabed {
    pub depth_m: f64,
}

impl Bathymetry for FlatSeabed {
    fn seabed_depth_m(&self, _position: GeoPoint) -> Option<f64> {
        Some(self.depth_m)
    }

    fn describe(&self) -> String {
        format!("flat seabed at {:.0} m", self.depth_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shear_grows_northward() {
        let f = LinearShearCurrent {
            origin: GeoPoint::new(10.0, 0.0),
            shear_per_s: 1e-4,
        };
        let c0 = f.current_at(0.0, 0.0, GeoPoint::new(10.0, 0.3));
        assert_eq!(c0.east_mps, 0.0);
        let c1 = f.current_at(0.0, 0.0, GeoPoint::new(10.1, 0.0));
        // 0.1° of latitude at 10 °N is about 11.06 km.
        assert!((c1.east_mps - 1.106).abs() < 0.002, "{c1:?}");
    }

    #[test]
    fn current_direction_is_where_it_flows_to() {
        let c = Current {
            east_mps: -1.0,
            north_mps: 0.0,
        };
        assert!((c.direction_deg() - 270.0).abs() < 1e-12);
    }
}
