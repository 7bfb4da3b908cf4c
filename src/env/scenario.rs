//! The built-in "Ligurian Sea" scenario. SYNTHETIC: an idealised basin between the French
//! Riviera and Corsica for demos, tests and benchmarks, not an ocean forecast.
//!
//! Both coasts are idealised as straight lines at 60° (the Riviera through Nice, the Balagne
//! coast through Calvi). The Northern Current flows south-west along the Riviera as a jet about
//! 25 km offshore (0.35 m/s at the surface, decaying over ~300 m, pulsing with a 6-day period and
//! meandering by ±5 km every 4 days); a weaker West Corsica Current flows north-east off Corsica.
//! The seabed deepens from each coast over ~10 km to a 2700 m abyssal plain.

use super::grid::currents::GridCurrentField;
use super::grid::{Axis, GridError};
use super::{Bathymetry, Current, CurrentField};
use crate::geo::{GeoPoint, LocalFrame};

/// Copernicus MEDSEA depth levels down to 1005 m (the first 74 of 141), m.
pub const MEDSEA_DEPTH_LEVELS_M: [f64; 74] = [
    1.018, 3.166, 5.465, 7.920, 10.537, 13.318, 16.271, 19.398, 22.706, 26.200, 29.886, 33.768,
    37.852, 42.145, 46.652, 51.380, 56.334, 61.522, 66.949, 72.624, 78.551, 84.740, 91.197, 97.929,
    104.944, 112.250, 119.855, 127.768, 135.996, 144.548, 153.433, 162.660, 172.237, 182.175,
    192.483, 203.170, 214.247, 225.723, 237.609, 249.916, 262.653, 275.833, 289.465, 303.561,
    318.134, 333.193, 348.752, 364.822, 381.415, 398.545, 416.222, 434.461, 453.274, 472.673,
    492.673, 513.287, 534.528, 556.409, 578.945, 602.149, 626.035, 650.618, 675.911, 701.929,
    728.686, 756.196, 784.474, 813.535, 843.392, 874.061, 905.555, 937.889, 971.078, 1005.135,
];

pub const NICE: GeoPoint = GeoPoint::new(43.695, 7.27);
pub const CALVI: GeoPoint = GeoPoint::new(42.567, 8.757);

/// Direction of both idealised coastlines, degrees.
const COAST_AZIMUTH_DEG: f64 = 60.0;

/// The synthetic Ligurian Sea, analytic in space and time.
#[derive(Debug, Clone, Copy)]
pub struct LigurianSea {
    /// Time origin of the pulsing and meanders, Unix seconds.
    pub epoch_s: f64,
    /// Surface speed of the Northern Current core, m/s.
    pub northern_current_mps: f64,
    /// Surface speed of the West Corsica Current core, m/s.
    pub west_corsica_current_mps: f64,
    frame: LocalFrame,
    /// Offshore distance of the Corsican coast from the Riviera coast, m.
    basin_width_m: f64,
}

impl LigurianSea {
    pub fn new(epoch_s: f64) -> Self {
        let frame = LocalFrame::new(NICE);
        let mut sea = Self {
            epoch_s,
            northern_current_mps: 0.35,
            west_corsica_current_mps: 0.15,
            frame,
            basin_width_m: 0.0,
        };
        sea.basin_width_m = sea.along_offshore_m(CALVI).1;
        sea
    }

    /// (along-coast towards the north-east, offshore towards the south-east) from Nice, m.
    fn along_offshore_m(&self, p: GeoPoint) -> (f64, f64) {
        let (n, e) = self.frame.to_ned(p);
        let a = COAST_AZIMUTH_DEG.to_radians();
        (n * a.cos() + e * a.sin(), -n * a.sin() + e * a.cos())
    }

    /// Distance from the Riviera and from Corsica, m (negative inland).
    fn coast_distances_m(&self, p: GeoPoint) -> (f64, f64) {
        let (_, offshore) = self.along_offshore_m(p);
        (offshore, self.basin_width_m - offshore)
    }

    /// Currents sampled on a 1/24° grid over 6.5–9.8 °E, 42.0–44.5 °N, at the MEDSEA depth
    /// levels, with daily fields for `days` days from the epoch: a MEDSEA-like product. Land and
    /// cells below the seabed are NaN, as in the real product.
    pub fn gridded_currents(&self, days: usize) -> Result<GridCurrentField, GridError> {
        self.gridded_currents_from(self.epoch_s + 43_200.0, days)
    }

    /// The same grid with daily samples from `first_time_s` on (daily means are stamped at noon,
    /// so an export that must cover a plan starting on the epoch day begins the day before).
    pub fn gridded_currents_from(
        &self,
        first_time_s: f64,
        days: usize,
    ) -> Result<GridCurrentField, GridError> {
        let step = 1.0 / 24.0;
        let lon = Axis::regular("longitude", 6.5, step, 80)?;
        let lat = Axis::regular("latitude", 42.0, step, 61)?;
        let depth = Axis::new("depth", MEDSEA_DEPTH_LEVELS_M.to_vec())?;
        let time = Axis::regular("time", first_time_s, 86_400.0, days.max(1))?;
        let size = time.len() * depth.len() * lat.len() * lon.len();
        let (mut east, mut north) = (Vec::with_capacity(size), Vec::with_capacity(size));
        for &t in time.values() {
            for &z in depth.values() {
                for &y in lat.values() {
                    for &x in lon.values() {
                        let p = GeoPoint::new(y, x);
                        let wet = self.seabed_depth_m(p).is_some_and(|d| d > z);
                        let c = if wet {
                            self.current_at(t, z, p)
                        } else {
                            Current {
                                east_mps: f64::NAN,
                                north_mps: f64::NAN,
                            }
                        };
                        east.push(c.east_mps as f32);
                        north.push(c.north_mps as f32);
                    }
                }
            }
        }
        Ok(GridCurrentField::new(time, depth, lat, lon, east, north)?
            .with_label("SYNTHETIC Ligurian Sea, 1/24° daily grid on MEDSEA depth levels"))
    }
}

impl CurrentField for LigurianSea {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        let (d_riviera, d_corsica) = self.coast_distances_m(position);
        if d_riviera <= 0.0 || d_corsica <= 0.0 {
            return Current::ZERO;
        }
        let days = (time_s - self.epoch_s) / 86_400.0;
        let tau = std::f64::consts::TAU;
        let pulse = 1.0 + 0.25 * (tau * days / 6.0).sin();
        let core_m = 25_000.0 + 5_000.0 * (tau * days / 4.0).sin();
        let nc = self.northern_current_mps
            * pulse
            * (-((d_riviera - core_m) / 12_000.0).powi(2)).exp()
            * (-depth_m / 300.0).exp();
        let wcc = self.west_corsica_current_mps
            * (-((d_corsica - 20_000.0) / 15_000.0).powi(2)).exp()
            * (-depth_m / 200.0).exp();
        // Northern Current towards 240°, West Corsica Current towards 60°.
        let along = wcc - nc;
        let a = COAST_AZIMUTH_DEG.to_radians();
        Current {
            east_mps: along * a.sin(),
            north_mps: along * a.cos(),
        }
    }

    fn describe(&self) -> String {
        "SYNTHETIC Ligurian Sea (analytic): Northern Current jet along the Riviera, West Corsica Current".into()
    }
}

impl Bathymetry for LigurianSea {
    fn seabed_depth_m(&self, position: GeoPoint) -> Option<f64> {
        let (d_riviera, d_corsica) = self.coast_distances_m(position);
        let nearest = d_riviera.min(d_corsica);
        if nearest <= 0.0 {
            // Land rises inland: a negative depth is an elevation.
            return Some(nearest * 0.02);
        }
        Some(2700.0 * (d_riviera / 10_000.0).tanh() * (d_corsica / 12_000.0).tanh())
    }

    fn describe(&self) -> String {
        "SYNTHETIC Ligurian basin: shelf-less margins off Nice and Calvi, 2700 m plain".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coasts_are_land_and_the_basin_is_deep() {
        let sea = LigurianSea::new(0.0);
        assert!(
            sea.seabed_depth_m(GeoPoint::new(43.75, 7.25)).unwrap() < 0.0,
            "inland of Nice"
        );
        assert!(
            sea.seabed_depth_m(GeoPoint::new(42.50, 8.85)).unwrap() < 0.0,
            "inland of Calvi"
        );
        let mid = sea.seabed_depth_m(GeoPoint::new(43.13, 8.0)).unwrap();
        assert!(mid > 2500.0, "{mid}");
        let off_nice = sea.seabed_depth_m(GeoPoint::new(43.62, 7.32)).unwrap();
        assert!(off_nice > 200.0 && off_nice < 2000.0, "{off_nice}");
    }

    #[test]
    fn the_northern_current_flows_south_west_near_the_riviera() {
        let sea = LigurianSea::new(0.0);
        // About 25 km offshore of Nice.
        let p = crate::geo::destination(NICE, 150.0, 25_000.0);
        let c = sea.current_at(0.0, 1.0, p);
        assert!(c.speed_mps() > 0.3, "{c:?}");
        assert!(
            (c.direction_deg() - 240.0).abs() < 1.0,
            "{}",
            c.direction_deg()
        );
        assert!(sea.current_at(0.0, 900.0, p).speed_mps() < 0.05 * c.speed_mps() / 0.3);
    }

    #[test]
    fn the_grid_reproduces_the_analytic_field_and_masks_land() {
        let sea = LigurianSea::new(0.0);
        let grid = sea.gridded_currents(2).unwrap();
        let p = GeoPoint::new(43.4, 7.55);
        let (a, g) = (
            sea.current_at(43_200.0, 10.537, p),
            grid.current_at(43_200.0, 10.537, p),
        );
        assert!(
            (a.east_mps - g.east_mps).abs() < 0.02 && (a.north_mps - g.north_mps).abs() < 0.02,
            "{a:?} {g:?}"
        );
        assert!(
            grid.current_at(0.0, 1.0, GeoPoint::new(44.3, 7.0))
                .speed_mps()
                == 0.0
        );
        assert_eq!(grid.depth_levels_m().len(), 74);
    }
}
