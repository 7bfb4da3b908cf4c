//! Geodesy on the WGS84 ellipsoid.
//!
//! Positions are moved with Karney's geodesic algorithms (`geographiclib-rs`), not the spherical
//! destination formula of the reference simulator, which errs by up to 0.3 %. Bearings are
//! degrees clockwise from true north; distances are metres.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

pub mod extent;

/// A geographic position in degrees (WGS84).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

impl GeoPoint {
    pub const fn new(lat_deg: f64, lon_deg: f64) -> Self {
        Self { lat_deg, lon_deg }
    }

    /// True when both coordinates are finite and in range (longitudes in any turn are accepted).
    pub fn is_valid(&self) -> bool {
        self.lat_deg.is_finite()
            && self.lon_deg.is_finite()
            && (-90.0..=90.0).contains(&self.lat_deg)
            && self.lon_deg.abs() <= 540.0
    }
}

fn wgs84() -> &'static Geodesic {
    static WGS84: OnceLock<Geodesic> = OnceLock::new();
    WGS84.get_or_init(Geodesic::wgs84)
}

/// Wraps a longitude into [-180, 180).
pub fn wrap_lon_deg(lon_deg: f64) -> f64 {
    (lon_deg + 180.0).rem_euclid(360.0) - 180.0
}

/// Wraps a bearing into [0, 360).
pub fn wrap_bearing_deg(bearing_deg: f64) -> f64 {
    bearing_deg.rem_euclid(360.0)
}

/// Signed smallest turn from `from_deg` to `to_deg`, in (-180, 180]: positive is clockwise.
pub fn heading_difference_deg(from_deg: f64, to_deg: f64) -> f64 {
    let d = (to_deg - from_deg).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

/// The point reached from `start` after `distance_m` along the geodesic with initial `bearing_deg`.
pub fn destination(start: GeoPoint, bearing_deg: f64, distance_m: f64) -> GeoPoint {
    let (lat, lon) = wgs84().direct(start.lat_deg, start.lon_deg, bearing_deg, distance_m);
    GeoPoint::new(lat, wrap_lon_deg(lon))
}

/// Moves `start` by a local north/east displacement in metres, along the geodesic whose initial
/// direction is that of the displacement.
pub fn offset_ned(start: GeoPoint, north_m: f64, east_m: f64) -> GeoPoint {
    let distance_m = north_m.hypot(east_m);
    if distance_m == 0.0 {
        return start;
    }
    destination(start, east_m.atan2(north_m).to_degrees(), distance_m)
}

/// Geodesic distance (m) and initial bearing (degrees, [0, 360)) from `a` to `b`.
pub fn distance_and_bearing(a: GeoPoint, b: GeoPoint) -> (f64, f64) {
    let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
        wgs84().inverse(a.lat_deg, a.lon_deg, b.lat_deg, b.lon_deg);
    (s12, wrap_bearing_deg(azi1))
}

/// Geodesic distance from `a` to `b` in metres.
pub fn distance_m(a: GeoPoint, b: GeoPoint) -> f64 {
    distance_and_bearing(a, b).0
}

/// Local north/east offset (m) of `b` from `a` on the geodesic: the inverse of [`offset_ned`].
pub fn ned_between(a: GeoPoint, b: GeoPoint) -> (f64, f64) {
    let (d, bearing) = distance_and_bearing(a, b);
    let r = bearing.to_radians();
    (d * r.cos(), d * r.sin())
}

/// WGS84 radii of curvature at a latitude: (meridional M, prime vertical N), metres.
///
/// Used to turn small north/east steps into degrees without a full geodesic solve on the hot
/// path; over a 20 s step (< 20 m) the difference from the geodesic is far below a millimetre.
pub fn radii_of_curvature_m(lat_deg: f64) -> (f64, f64) {
    const A: f64 = 6_378_137.0;
    const F: f64 = 1.0 / 298.257_223_563;
    const E2: f64 = F * (2.0 - F);
    let s = lat_deg.to_radians().sin();
    let w2 = 1.0 - E2 * s * s;
    let w = w2.sqrt();
    (A * (1.0 - E2) / (w2 * w), A / w)
}

/// Moves `start` by a small north/east step using the ellipsoid's local radii of curvature at
/// the mid-point latitude. Exact to second order in the step length; for steps of tens of metres
/// it agrees with [`offset_ned`] to well under a millimetre (tested), at a fraction of the cost.
pub fn step_ned(start: GeoPoint, north_m: f64, east_m: f64) -> GeoPoint {
    let (m0, _) = radii_of_curvature_m(start.lat_deg);
    let mid_lat = start.lat_deg + 0.5 * (north_m / m0).to_degrees();
    let (m, n) = radii_of_curvature_m(mid_lat);
    let lat = start.lat_deg + (north_m / m).to_degrees();
    if lat.abs() > 89.9 || mid_lat.abs() > 89.9 {
        // Local radii break down at a pole: take the geodesic there.
        return offset_ned(start, north_m, east_m);
    }
    let lon = start.lon_deg + (east_m / (n * mid_lat.to_radians().cos())).to_degrees();
    GeoPoint::new(lat, wrap_lon_deg(lon))
}

/// How each integration step moves a position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PositionUpdate {
    /// [`step_ned`]: the ellipsoid's local radii of curvature (fast; sub-millimetre per step).
    #[default]
    LocalRadii,
    /// [`offset_ned`]: a full geodesic direct solution per step (a whole
    /// mission runs about 2.5 × slower: `glidepath bench`, sea041-adaptive-linear-geodesic-steps).
    Geodesic,
}

impl PositionUpdate {
    pub fn apply(self, start: GeoPoint, north_m: f64, east_m: f64) -> GeoPoint {
        match self {
            PositionUpdate::LocalRadii => step_ned(start, north_m, east_m),
            PositionUpdate::Geodesic => offset_ned(start, north_m, east_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_steps_agree_with_the_geodesic() {
        let p = GeoPoint::new(43.4, 7.6);
        for (n, e) in [(15.0, 3.0), (-8.0, 12.0), (0.0, -20.0), (30.0, 0.0)] {
            let a = step_ned(p, n, e);
            let b = offset_ned(p, n, e);
            let err = distance_m(a, b);
            assert!(err < 1e-4, "step ({n}, {e}) differs by {err} m");
        }
    }

    #[test]
    fn ned_round_trip() {
        let p = GeoPoint::new(-33.0, 151.0);
        let q = offset_ned(p, 5_000.0, -12_000.0);
        let (n, e) = ned_between(p, q);
        assert!(
            (n - 5_000.0).abs() < 1e-6 && (e + 12_000.0).abs() < 1e-6,
            "{n} {e}"
        );
    }

    #[test]
    fn one_degree_of_latitude_on_the_ellipsoid() {
        // A degree of latitude is 110.574 km at the equator and 111.694 km at the pole (WGS84),
        // not the sphere's constant 111.195 km.
        let d0 = distance_m(GeoPoint::new(0.0, 0.0), GeoPoint::new(1.0, 0.0));
        assert!((d0 - 110_574.4).abs() < 1.0, "{d0}");
        let d89 = distance_m(GeoPoint::new(89.0, 0.0), GeoPoint::new(90.0, 0.0));
        assert!((d89 - 111_693.9).abs() < 1.0, "{d89}");
    }

    #[test]
    fn heading_difference_takes_the_short_way() {
        assert_eq!(heading_difference_deg(350.0, 10.0), 20.0);
        assert_eq!(heading_difference_deg(10.0, 350.0), -20.0);
        assert_eq!(heading_difference_deg(0.0, 180.0), 180.0);
    }
}

/// A local tangent plane at an origin: fast approximate north/east offsets (m) of nearby
/// points, using the ellipsoid's radii of curvature at the origin. Within 20 km of the origin
/// distances agree with the geodesic to about 0.01 % (tested); used on the hot path for waypoint
/// validation and cross-track checks, never for moving the glider.
#[derive(Debug, Clone, Copy)]
pub struct LocalFrame {
    pub origin: GeoPoint,
    meridional_m: f64,
}

impl LocalFrame {
    pub fn new(origin: GeoPoint) -> Self {
        let (m, _) = radii_of_curvature_m(origin.lat_deg);
        Self {
            origin,
            meridional_m: m,
        }
    }

    /// (north, east) of `p` from the origin, m.
    pub fn to_ned(&self, p: GeoPoint) -> (f64, f64) {
        let dlon = wrap_lon_deg(p.lon_deg - self.origin.lon_deg);
        // The east scale at the mid-latitude keeps the error second order in the offset.
        let mid_lat = 0.5 * (p.lat_deg + self.origin.lat_deg);
        let (_, n) = radii_of_curvature_m(mid_lat);
        (
            (p.lat_deg - self.origin.lat_deg).to_radians() * self.meridional_m,
            dlon.to_radians() * n * mid_lat.to_radians().cos(),
        )
    }

    pub fn distance_m(&self, p: GeoPoint) -> f64 {
        let (n, e) = self.to_ned(p);
        n.hypot(e)
    }
}

#[cfg(test)]
mod frame_tests {
    use super::*;

    #[test]
    fn local_frame_distances_match_the_geodesic_nearby() {
        let o = GeoPoint::new(43.2, 7.9);
        let f = LocalFrame::new(o);
        for (b, d) in [(0.0, 2_500.0), (77.0, 10_000.0), (200.0, 20_000.0)] {
            let p = destination(o, b, d);
            let err = (f.distance_m(p) - d).abs() / d;
            assert!(err < 1e-4, "bearing {b}: relative error {err}");
        }
    }
}

/// A rotated-pole grid (CF `rotated_latitude_longitude`): coordinates on a sphere whose north
/// pole sits at `pole` in geographic coordinates, with the true north pole at rotated longitude
/// `north_pole_grid_lon_deg` (0 by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RotatedPole {
    pub pole_lat_deg: f64,
    pub pole_lon_deg: f64,
    #[serde(default)]
    pub north_pole_grid_lon_deg: f64,
}

impl RotatedPole {
    /// (rotated latitude, rotated longitude) of a geographic position, degrees.
    pub fn to_rotated(&self, p: GeoPoint) -> (f64, f64) {
        let (phi, lam) = (p.lat_deg.to_radians(), p.lon_deg.to_radians());
        let (x, y, z) = (phi.cos() * lam.cos(), phi.cos() * lam.sin(), phi.sin());
        let a = self.pole_lon_deg.to_radians();
        let t = (90.0 - self.pole_lat_deg).to_radians();
        // Turn the pole's meridian onto x, then tip the pole onto z.
        let (x1, y1, z1) = (x * a.cos() + y * a.sin(), -x * a.sin() + y * a.cos(), z);
        let (x2, y2, z2) = (x1 * t.cos() - z1 * t.sin(), y1, x1 * t.sin() + z1 * t.cos());
        let rlat = z2.clamp(-1.0, 1.0).asin().to_degrees();
        // There the true pole lies at rotated longitude 180°: shift to the grid's convention.
        let rlon = wrap_lon_deg(y2.atan2(x2).to_degrees() - 180.0 + self.north_pole_grid_lon_deg);
        (rlat, rlon)
    }

    /// The geographic position of rotated coordinates (degrees).
    pub fn to_geographic(&self, rlat_deg: f64, rlon_deg: f64) -> GeoPoint {
        let (phi, lam) = (
            rlat_deg.to_radians(),
            (rlon_deg + 180.0 - self.north_pole_grid_lon_deg).to_radians(),
        );
        let (x2, y2, z2) = (phi.cos() * lam.cos(), phi.cos() * lam.sin(), phi.sin());
        let a = self.pole_lon_deg.to_radians();
        let t = (90.0 - self.pole_lat_deg).to_radians();
        let (x1, y1, z1) = (
            x2 * t.cos() + z2 * t.sin(),
            y2,
            -x2 * t.sin() + z2 * t.cos(),
        );
        let (x, y, z) = (x1 * a.cos() - y1 * a.sin(), x1 * a.sin() + y1 * a.cos(), z1);
        GeoPoint::new(
            z.clamp(-1.0, 1.0).asin().to_degrees(),
            wrap_lon_deg(y.atan2(x).to_degrees()),
        )
    }

    /// Bearing of the grid's north (increasing rotated latitude) at a position, degrees
    /// clockwise from true north.
    pub fn grid_north_bearing_deg(&self, p: GeoPoint) -> f64 {
        let (rlat, rlon) = self.to_rotated(p);
        let q = self.to_geographic(rlat + 1e-4, rlon);
        let dn = q.lat_deg - p.lat_deg;
        let de = wrap_lon_deg(q.lon_deg - p.lon_deg) * p.lat_deg.to_radians().cos();
        de.atan2(dn).to_degrees()
    }

    /// Grid-relative components (along rotated longitude and latitude) as (east, north).
    pub fn to_east_north(&self, p: GeoPoint, x: f64, y: f64) -> (f64, f64) {
        grid_to_east_north(self.grid_north_bearing_deg(p), x, y)
    }
}

/// Components along a grid's x and y axes as (east, north), given the bearing of the grid's
/// y axis (degrees clockwise from true north); x points 90° clockwise from y.
pub fn grid_to_east_north(grid_north_bearing_deg: f64, x: f64, y: f64) -> (f64, f64) {
    let b = grid_north_bearing_deg.to_radians();
    (x * b.cos() + y * b.sin(), y * b.cos() - x * b.sin())
}

#[cfg(test)]
mod rotated_tests {
    use super::*;

    /// EURO-CORDEX's rotated pole. Expected values from PROJ (pyproj 3, Python):
    /// `Transformer.from_crs("+proj=longlat +R=6371000", "+proj=ob_tran +o_proj=longlat
    /// +o_lat_p=39.25 +o_lon_p=0 +lon_0=18 +R=6371000", always_xy=True).transform(lon, lat)`,
    /// and the grid-north bearing as `Geod(ellps="sphere").inv(lon, lat, *from_rot.transform(rlon,
    /// rlat + 0.01))[0]`.
    const CORDEX: RotatedPole = RotatedPole {
        pole_lat_deg: 39.25,
        pole_lon_deg: -162.0,
        north_pole_grid_lon_deg: 0.0,
    };

    #[test]
    fn rotated_coordinates_match_proj() {
        for (lat, lon, rlat, rlon, bearing) in [
            (50.75, 18.0, 0.0, 0.0, 0.0),
            (
                45.0,
                5.0,
                -4.942368414805473,
                -9.187048600557612,
                -10.069961772942854,
            ),
            (
                60.0,
                30.0,
                9.74152572000314,
                6.054632197999295,
                9.40202132780848,
            ),
            (
                40.0,
                -5.0,
                -8.011160504972242,
                -17.593830651330087,
                -17.791936391912525,
            ),
        ] {
            let p = GeoPoint::new(lat, lon);
            let (a, b) = CORDEX.to_rotated(p);
            assert!(
                (a - rlat).abs() < 1e-9 && (b - rlon).abs() < 1e-9,
                "({lat}, {lon}) -> ({a}, {b})"
            );
            let back = CORDEX.to_geographic(a, b);
            assert!((back.lat_deg - lat).abs() < 1e-9 && (back.lon_deg - lon).abs() < 1e-9);
            let g = CORDEX.grid_north_bearing_deg(p);
            assert!(
                (g - bearing).abs() < 0.01,
                "({lat}, {lon}): grid north {g} vs {bearing}"
            );
        }
        let (x, y) = (0.3, -0.1);
        let (e, n) = CORDEX.to_east_north(GeoPoint::new(45.0, 5.0), x, y);
        assert!(
            (e.hypot(n) - (0.1f64).hypot(0.3)).abs() < 1e-12,
            "speed is kept"
        );
    }
}
