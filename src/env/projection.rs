//! Horizontal grids that are not plain latitude/longitude: rotated-pole grids and map
//! projections (CF `grid_mapping`). A field on such a grid is sampled at the position's grid
//! coordinates, and grid-relative components are turned to east/north with the local bearing
//! of the grid's north.

use crate::geo::{GeoPoint, RotatedPole, wrap_lon_deg};

/// PROJ parameters that fix the figure of the Earth and its datum. The geographic side of a
/// [`MapProjection`] copies them, so that latitudes and longitudes are on the projection's own
/// figure (`+pm` is not copied: longitudes stay reckoned from Greenwich).
pub(crate) const FIGURE_KEYS: [&str; 11] = [
    "R", "a", "b", "rf", "f", "e", "es", "ellps", "datum", "towgs84", "R_A",
];

/// Those of them that give the shape alone (no `+towgs84`), as taken from a file's PROJ string.
pub(crate) const SHAPE_KEYS: [&str; 8] = ["R", "a", "b", "rf", "f", "es", "ellps", "datum"];

/// The CF `grid_mapping_name` and PROJ `+proj=` name of the map projections glidepath reads.
pub(crate) const CF_PROJECTIONS: [(&str, &str); 4] = [
    ("lambert_conformal_conic", "lcc"),
    ("polar_stereographic", "stere"),
    ("mercator", "merc"),
    ("transverse_mercator", "tmerc"),
];

/// The `+key=value` (or `+flag`, value "") parameters of a PROJ string, in order.
pub(crate) fn proj_params(definition: &str) -> Vec<(&str, &str)> {
    definition
        .split_whitespace()
        .filter_map(|t| t.strip_prefix('+'))
        .map(|t| t.split_once('=').unwrap_or((t, "")))
        .collect()
}

/// The value of a PROJ string's parameter (`""` for a flag).
pub(crate) fn proj_param<'a>(definition: &'a str, key: &str) -> Option<&'a str> {
    proj_params(definition)
        .into_iter()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| v)
}

/// The first of `keys` a PROJ string gives as a finite number.
pub(crate) fn proj_number(definition: &str, keys: &[&str]) -> Option<f64> {
    keys.iter()
        .find_map(|k| proj_param(definition, k)?.parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

/// A PROJ string's parameters among `keys` as a PROJ fragment (`"+a=6371000 +b=6371000"`);
/// empty when it gives none (for the figure: PROJ's default, WGS84).
pub(crate) fn figure_params(definition: &str, keys: &[&str]) -> String {
    proj_params(definition)
        .into_iter()
        .filter(|(k, _)| keys.contains(k))
        .map(|(k, v)| match v {
            "" => format!("+{k}"),
            v => format!("+{k}={v}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The semi-major and semi-minor axes (m) of a PROJ figure fragment such as `"+R=6371000"`.
pub(crate) fn figure_axes(figure: &str) -> Option<(f64, f64)> {
    proj4rs::proj::Proj::from_proj_string(&format!("+proj=longlat {figure} +no_defs"))
        .ok()
        .map(|p| p.ellipse_parameters())
}

/// A map projection from CF `grid_mapping` attributes, through the pure-Rust `proj4rs`.
///
/// Latitudes and longitudes are taken on the projection's own figure of the Earth, with no
/// datum shift: an ocean model gives its latitude/longitude arrays on the figure its grid was
/// projected with (as `pyproj.Proj(definition)(lon, lat)` does). `proj4rs` itself, measured
/// (see the tests): from `+proj=longlat +datum=WGS84` to a sphere with no `+towgs84` it passes
/// latitudes unchanged; with `+towgs84=0,0,0` on the sphere it shifts them through geocentric
/// coordinates (70 °N became 69.876 °N). Taking the geographic side on the same figure makes
/// that impossible whatever the definition holds.
#[derive(Clone)]
pub struct MapProjection {
    /// The PROJ definition it was built from, for messages and summaries.
    pub definition: String,
    proj: proj4rs::proj::Proj,
    geographic: proj4rs::proj::Proj,
    /// Grid coordinate units per metre (1 for m, 0.001 for km).
    units_per_m: f64,
    /// Metres per unit of the definition's own output (`+units`, `+to_meter`; 1 for metres).
    definition_m: f64,
}

impl std::fmt::Debug for MapProjection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MapProjection({})", self.definition)
    }
}

impl PartialEq for MapProjection {
    fn eq(&self, other: &Self) -> bool {
        self.definition == other.definition && self.units_per_m == other.units_per_m
    }
}

impl MapProjection {
    /// From a PROJ string; `units_per_m` converts metres to the axis units (0.001 for km axes),
    /// whatever `+units` the definition names (`+units=km` with 0.001 gives km, as with
    /// `+units=m`).
    pub fn new(definition: &str, units_per_m: f64) -> Result<Self, String> {
        let proj = proj4rs::proj::Proj::from_proj_string(definition)
            .map_err(|e| format!("projection '{definition}': {e:?}"))?;
        let figure = figure_params(definition, &FIGURE_KEYS);
        let geographic_definition = if figure.is_empty() {
            "+proj=longlat +ellps=WGS84 +datum=WGS84 +no_defs".to_string()
        } else {
            format!("+proj=longlat {figure} +no_defs")
        };
        let geographic = proj4rs::proj::Proj::from_proj_string(&geographic_definition)
            .map_err(|e| format!("projection '{definition}', figure '{figure}': {e:?}"))?;
        let definition_m = proj.to_meter();
        Ok(Self {
            definition: definition.to_string(),
            proj,
            geographic,
            units_per_m,
            definition_m,
        })
    }

    /// (y, x) grid coordinates of a position, in the axis units.
    pub fn to_grid(&self, p: GeoPoint) -> Option<(f64, f64)> {
        let mut pt = (p.lon_deg.to_radians(), p.lat_deg.to_radians(), 0.0);
        proj4rs::transform::transform(&self.geographic, &self.proj, &mut pt).ok()?;
        let k = self.definition_m * self.units_per_m;
        (pt.0.is_finite() && pt.1.is_finite()).then_some((pt.1 * k, pt.0 * k))
    }

    /// The position of grid coordinates (axis units).
    pub fn to_geographic(&self, y: f64, x: f64) -> Option<GeoPoint> {
        let k = self.definition_m * self.units_per_m;
        let mut pt = (x / k, y / k, 0.0);
        proj4rs::transform::transform(&self.proj, &self.geographic, &mut pt).ok()?;
        (pt.0.is_finite() && pt.1.is_finite())
            .then(|| GeoPoint::new(pt.1.to_degrees(), wrap_lon_deg(pt.0.to_degrees())))
    }

    /// The figure of the Earth in words: "sphere of radius 6371000 m", "WGS84 ellipsoid
    /// (a = 6378137 m, 1/f = 298.257223563)".
    pub fn earth_description(&self) -> String {
        let (a, b) = self.proj.ellipse_parameters();
        if (a - b).abs() < 1e-9 * a {
            return format!("sphere of radius {a} m");
        }
        let params = proj_params(&self.definition);
        let named = ["ellps", "datum"]
            .iter()
            .find_map(|k| params.iter().find(|(p, _)| p == k).map(|(_, v)| *v));
        let rf = a / (a - b);
        let axes = format!("a = {a} m, 1/f = {}", (rf * 1e9).round() / 1e9);
        match named {
            Some(n) => format!("{n} ellipsoid ({axes})"),
            None if figure_params(&self.definition, &FIGURE_KEYS).is_empty() => {
                format!("WGS84 ellipsoid (PROJ's default; {axes})")
            }
            None => format!("ellipsoid {axes}"),
        }
    }

    /// Bearing of the grid's y axis at a position, degrees clockwise from true north, in
    /// (−180, 180]: a step of a metre along y, turned to an azimuth with the meridian and
    /// prime-vertical radii of the projection's own figure (equal on a sphere).
    pub fn grid_north_bearing_deg(&self, p: GeoPoint) -> Option<f64> {
        let (y, x) = self.to_grid(p)?;
        let q = self.to_geographic(y + self.units_per_m, x)?;
        let (a, b) = self.proj.ellipse_parameters();
        let es = 1.0 - (b / a).powi(2);
        let phi = p.lat_deg.to_radians();
        let w = 1.0 - es * phi.sin().powi(2);
        let (meridian, prime_vertical) = (a * (1.0 - es) / w.powf(1.5), a / w.sqrt());
        let north = meridian * (q.lat_deg - p.lat_deg).to_radians();
        let east = prime_vertical * phi.cos() * wrap_lon_deg(q.lon_deg - p.lon_deg).to_radians();
        let bearing = east.atan2(north).to_degrees();
        Some(if bearing <= -180.0 { 180.0 } else { bearing })
    }
}

/// How a grid's axes relate to latitude and longitude.
#[derive(Debug, Clone, PartialEq)]
pub enum GridMapping {
    RotatedPole(RotatedPole),
    Projected(Box<MapProjection>),
}

impl GridMapping {
    /// (y, x) on the grid: rotated latitude/longitude, or projected northing/easting.
    pub fn to_grid(&self, p: GeoPoint) -> Option<(f64, f64)> {
        match self {
            GridMapping::RotatedPole(r) => Some(r.to_rotated(p)),
            GridMapping::Projected(m) => m.to_grid(p),
        }
    }

    pub fn to_geographic(&self, y: f64, x: f64) -> Option<GeoPoint> {
        match self {
            GridMapping::RotatedPole(r) => Some(r.to_geographic(y, x)),
            GridMapping::Projected(m) => m.to_geographic(y, x),
        }
    }

    /// Bearing of the grid's y axis at a position, degrees clockwise from true north.
    pub fn grid_north_bearing_deg(&self, p: GeoPoint) -> Option<f64> {
        match self {
            GridMapping::RotatedPole(r) => Some(r.grid_north_bearing_deg(p)),
            GridMapping::Projected(m) => m.grid_north_bearing_deg(p),
        }
    }

    /// The figure of the Earth a projection is on, in words; `None` for a rotated pole (a
    /// rotation of latitude and longitude, whatever the figure).
    pub fn earth_description(&self) -> Option<String> {
        match self {
            GridMapping::RotatedPole(_) => None,
            GridMapping::Projected(m) => Some(m.earth_description()),
        }
    }

    /// Grid-relative components (along x and y) as (east, north).
    pub fn to_east_north(&self, p: GeoPoint, x: f64, y: f64) -> Option<(f64, f64)> {
        Some(crate::geo::grid_to_east_north(
            self.grid_north_bearing_deg(p)?,
            x,
            y,
        ))
    }

    pub fn describe(&self) -> String {
        match self {
            GridMapping::RotatedPole(r) => format!(
                "rotated pole at {:.3} °N, {:.3} °E",
                r.pole_lat_deg, r.pole_lon_deg
            ),
            GridMapping::Projected(m) => format!("projection {}", m.definition),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn lambert_conformal_matches_proj() {
        // Expected values from PROJ (pyproj 3): `Transformer.from_crs("EPSG:4326", "+proj=lcc
        // +lat_1=38.5 +lat_2=38.5 +lat_0=38.5 +lon_0=-97.5 +x_0=0 +y_0=0 +ellps=WGS84 +units=m",
        // always_xy=True).transform(lon, lat)`; grid north as `Geod(ellps="WGS84").inv(lon, lat,
        // *inv.transform(x, y + 10))[0]`.
        let m = GridMapping::Projected(Box::new(
            MapProjection::new("+proj=lcc +lat_1=38.5 +lat_2=38.5 +lat_0=38.5 +lon_0=-97.5 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs", 1.0).unwrap(),
        ));
        for (lat, lon, x, y, bearing) in [
            (38.5, -97.5, 0.0, 0.0, 0.0),
            (
                45.0,
                -80.0,
                1380649.8428103335,
                855183.8021403879,
                10.894005138214267,
            ),
            (
                30.0,
                -120.0,
                -2172270.239809828,
                -679401.6676411631,
                -14.006580832838495,
            ),
        ] {
            let p = GeoPoint::new(lat, lon);
            let (gy, gx) = m.to_grid(p).unwrap();
            assert!(
                (gx - x).abs() < 1e-3 && (gy - y).abs() < 1e-3,
                "({lat}, {lon}) -> ({gx}, {gy})"
            );
            let back = m.to_geographic(gy, gx).unwrap();
            assert!((back.lat_deg - lat).abs() < 1e-9 && (back.lon_deg - lon).abs() < 1e-9);
            let g = m.grid_north_bearing_deg(p).unwrap();
            assert!(
                (g - bearing).abs() < 0.01,
                "({lat}, {lon}): grid north {g} vs {bearing}"
            );
        }
    }

    /// The polar stereographic grid of a sphere, in km (a sea-ice/ocean-model grid).
    const SPHERE_KM: &str = "+proj=stere +lat_0=90 +lat_ts=70 +lon_0=-45 +x_0=0 +y_0=0 +a=6371000 +b=6371000 +units=km +no_defs";
    const WGS84_KM: &str =
        "+proj=stere +lat_0=90 +lat_ts=70 +lon_0=-45 +x_0=0 +y_0=0 +ellps=WGS84 +units=km +no_defs";

    /// (lat, lon, x km, y km) from pyproj 3.7.2 (PROJ 9.5.1): `pyproj.Proj(SPHERE_KM)(lon, lat)`
    /// (km, as the string says). `Transformer.from_crs("EPSG:4326", SPHERE_KM)` gives the same
    /// numbers: PROJ makes no datum shift to a sphere without `+towgs84` either.
    pub(crate) const SPHERE_POINTS: [(f64, f64, f64, f64); 4] = [
        (70.0, 20.0, 1974.8540329470825, -920.8895593015085),
        (72.0, 25.0, 1839.2418886919404, -669.4293010994184),
        (74.0, 32.0, 1692.2595750872117, -390.68890701529887),
        (76.0, 40.0, 1511.5708431195906, -132.24531288928705),
    ];
    /// The same positions through `pyproj.Proj(WGS84_KM)(lon, lat)`: 6–8 km away.
    pub(crate) const WGS84_POINTS: [(f64, f64, f64, f64); 4] = [
        (70.0, 20.0, 1982.9358660143694, -924.6581799527146),
        (72.0, 25.0, 1846.9100892678528, -672.2202978594333),
        (74.0, 32.0, 1699.4317859529651, -392.34474236424643),
        (76.0, 40.0, 1518.069633552257, -132.81388337877613),
    ];

    #[test]
    fn polar_stereographic_sphere_in_km_matches_proj_without_a_datum_shift() {
        // The two reference tables differ by kilometres, so agreeing to a metre with one of
        // them tells the figures apart.
        for (s, w) in SPHERE_POINTS.iter().zip(&WGS84_POINTS) {
            assert!(((s.2 - w.2).powi(2) + (s.3 - w.3).powi(2)).sqrt() > 5.0);
        }
        for (definition, points) in [(SPHERE_KM, &SPHERE_POINTS), (WGS84_KM, &WGS84_POINTS)] {
            let m = MapProjection::new(definition, 0.001).unwrap();
            // `+units=m` with the same axis units gives the same grid.
            let in_m =
                MapProjection::new(&definition.replace("+units=km", "+units=m"), 0.001).unwrap();
            for &(lat, lon, x, y) in points {
                let p = GeoPoint::new(lat, lon);
                let (gy, gx) = m.to_grid(p).unwrap();
                assert!(
                    (gx - x).abs() < 1e-3 && (gy - y).abs() < 1e-3,
                    "{definition}: ({lat}, {lon}) -> ({gx}, {gy}) km, PROJ ({x}, {y})"
                );
                let (my, mx) = in_m.to_grid(p).unwrap();
                assert!((mx - gx).abs() < 1e-9 && (my - gy).abs() < 1e-9);
                let back = m.to_geographic(gy, gx).unwrap();
                assert!(
                    (back.lat_deg - lat).abs() < 1e-9 && (back.lon_deg - lon).abs() < 1e-9,
                    "{back:?}"
                );
                // Grid north from pyproj: `Geod(a=6371000, b=6371000)` (or `Geod(ellps=
                // "WGS84")`) `.inv(lon, lat, *P(x, y + 0.001, inverse=True))[0]` gave
                // lon + 45 to within 1.1e-6°, on both figures (meridians are straight here).
                let g = GridMapping::Projected(Box::new(m.clone()))
                    .grid_north_bearing_deg(p)
                    .unwrap();
                assert!((g - (lon + 45.0)).abs() < 1e-4, "grid north {g}");
            }
        }
        assert_eq!(
            MapProjection::new(SPHERE_KM, 0.001)
                .unwrap()
                .earth_description(),
            "sphere of radius 6371000 m"
        );
        assert!(
            MapProjection::new(WGS84_KM, 0.001)
                .unwrap()
                .earth_description()
                .starts_with("WGS84 ellipsoid (a = 6378137 m, 1/f = 298.257223563")
        );
    }

    #[test]
    fn latitudes_stay_on_the_projections_figure_even_with_a_datum() {
        // What proj4rs itself does, measured: from WGS84 (with its datum) to a sphere it shifts
        // latitudes only when the sphere carries `+towgs84`, through geocentric coordinates.
        let wgs84 =
            proj4rs::proj::Proj::from_proj_string("+proj=longlat +ellps=WGS84 +datum=WGS84")
                .unwrap();
        let lat_on = |sphere: &str| {
            let to = proj4rs::proj::Proj::from_proj_string(sphere).unwrap();
            let mut pt = (20f64.to_radians(), 70f64.to_radians(), 0.0);
            proj4rs::transform::transform(&wgs84, &to, &mut pt).unwrap();
            pt.1.to_degrees()
        };
        assert!((lat_on("+proj=longlat +a=6371000 +b=6371000") - 70.0).abs() < 1e-12);
        let shifted = lat_on("+proj=longlat +a=6371000 +b=6371000 +towgs84=0,0,0");
        assert!((shifted - 69.876).abs() < 1e-3, "{shifted}");
        // A MapProjection takes the file's latitudes on its own figure: a `+towgs84` in the
        // definition changes nothing.
        let m =
            MapProjection::new(&SPHERE_KM.replace("+no_defs", "+towgs84=0,0,0"), 0.001).unwrap();
        for &(lat, lon, x, y) in &SPHERE_POINTS {
            let (gy, gx) = m.to_grid(GeoPoint::new(lat, lon)).unwrap();
            assert!((gx - x).abs() < 1e-3 && (gy - y).abs() < 1e-3);
        }
        assert_eq!(
            figure_params(SPHERE_KM, &FIGURE_KEYS),
            "+a=6371000 +b=6371000"
        );
        assert_eq!(figure_axes("+R=6371000"), Some((6371000.0, 6371000.0)));
    }
}
