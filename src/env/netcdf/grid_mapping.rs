//! A variable's `grid_mapping`: which CF grid mappings glidepath reads (rotated pole, Lambert
//! conformal conic, polar stereographic, Mercator, transverse Mercator), their parameters, and
//! the figure of the Earth they are on: the CF attributes, else a PROJ string the file carries
//! (`proj4_string` and the like), else WGS84, saying which.

use super::{NetcdfError, Source, attr_f64, attr_string, content};
use crate::env::projection::{
    CF_PROJECTIONS, GridMapping, MapProjection, SHAPE_KEYS, figure_axes, figure_params,
    proj_number, proj_param,
};
use netcdf_reader::types::NcVariable;

/// Attributes, of the grid-mapping variable or global, that may hold a PROJ string.
const PROJ4_ATTRIBUTES: [&str; 6] = [
    "proj4_string",
    "proj4",
    "proj4text",
    "proj4_params",
    "proj_params",
    "crs_proj4",
];

/// Where the figure of the Earth of a grid mapping came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum EarthSource {
    /// `earth_radius`, or `semi_major_axis` with `inverse_flattening` or `semi_minor_axis` (or
    /// alone, a sphere).
    CfAttributes,
    /// A PROJ string in an attribute of the grid-mapping variable, or a global one.
    Proj4 { attribute: String, global: bool },
    /// The file gives none: WGS84 assumed.
    AssumedWgs84,
    /// A rotated pole, a rotation of latitude and longitude whatever the figure.
    NotNeeded,
}

/// "CF attributes", "proj4_string attribute", "global proj4 attribute", "assumed WGS84".
impl std::fmt::Display for EarthSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EarthSource::CfAttributes => write!(f, "CF attributes"),
            EarthSource::Proj4 { attribute, global } => {
                let global = if *global { "global " } else { "" };
                write!(f, "{global}{attribute} attribute")
            }
            EarthSource::AssumedWgs84 => write!(f, "assumed WGS84"),
            EarthSource::NotNeeded => write!(f, "not needed"),
        }
    }
}

/// A grid mapping and how its figure of the Earth was found.
#[derive(Debug, Clone, PartialEq)]
// Read by the callers of `grid_mapping_with_source` (currents and bathymetry reports) as they
// switch to it from `grid_mapping`.
#[allow(dead_code)]
pub(crate) struct GridMappingFound {
    pub mapping: GridMapping,
    /// The grid-mapping variable's name.
    pub variable: String,
    /// The figure in words ("sphere of radius 6371000 m"); empty for a rotated pole.
    pub earth: String,
    pub earth_source: EarthSource,
    /// What else is worth saying: PROJ strings not used and why, parameters taken from one.
    pub notes: Vec<String>,
}

#[allow(dead_code)]
impl GridMappingFound {
    /// True when the file gave no figure of the Earth and WGS84 was taken.
    pub fn assumed_wgs84(&self) -> bool {
        self.earth_source == EarthSource::AssumedWgs84
    }

    /// The figure, where it came from, and the notes, for a report: "sphere of radius 6371000 m
    /// (from the proj4_string attribute of 'crs')".
    pub fn earth_description(&self) -> String {
        let (v, source) = (&self.variable, &self.earth_source);
        let from = match source {
            EarthSource::NotNeeded => return self.notes.join("; "),
            EarthSource::Proj4 { global: true, .. } => format!("from the file's {source}"),
            EarthSource::AssumedWgs84 => format!("{source}: '{v}' and the file give no figure"),
            _ => format!("from the {source} of '{v}'"),
        };
        let notes = self
            .notes
            .iter()
            .map(|n| format!("; {n}"))
            .collect::<String>();
        format!("{} ({from}){notes}", self.earth)
    }
}

/// The grid a variable's `grid_mapping` names: `None` for plain latitude/longitude, the pole
/// of a rotated-pole grid, or a map projection (Lambert conformal conic, polar stereographic,
/// Mercator, transverse Mercator); an error for others. See [`grid_mapping_with_source`] for
/// where the figure of the Earth came from.
pub(crate) fn grid_mapping(
    src: &Source,
    var: &NcVariable,
) -> Result<Option<GridMapping>, NetcdfError> {
    Ok(grid_mapping_with_source(src, var)?.map(|f| f.mapping))
}

/// The PROJ `+proj=` name of a CF grid_mapping_name glidepath reads as a projection.
fn proj_name(kind: &str) -> Option<&'static str> {
    CF_PROJECTIONS
        .iter()
        .find(|(k, _)| *k == kind)
        .map(|(_, p)| *p)
}

/// A PROJ string found in the file.
struct Proj4 {
    attribute: &'static str,
    global: bool,
    text: String,
}

impl Proj4 {
    fn param(&self, key: &str) -> Option<&str> {
        proj_param(&self.text, key)
    }

    fn place(&self, variable: &str) -> String {
        if self.global {
            format!("the file's global {} attribute", self.attribute)
        } else {
            format!("the {} attribute of '{variable}'", self.attribute)
        }
    }
}

/// A grid mapping and where its figure of the Earth came from; see [`grid_mapping`].
pub(crate) fn grid_mapping_with_source(
    src: &Source,
    var: &NcVariable,
) -> Result<Option<GridMappingFound>, NetcdfError> {
    let axis_standard = |want: &str| {
        var.dimensions().iter().any(|d| {
            src.file
                .variable(&d.name)
                .ok()
                .and_then(|v| attr_string(v, "standard_name"))
                .is_some_and(|s| s.starts_with(want))
        })
    };
    let Some(name) = attr_string(var, "grid_mapping") else {
        if axis_standard("grid_l") {
            return Err(content(
                &src.path,
                format!(
                    "'{}' is on grid_latitude/grid_longitude axes but names no grid_mapping giving the rotated pole",
                    var.name()
                ),
            ));
        }
        return Ok(None);
    };
    let mapping = src.file.variable(&name).map_err(|_| {
        content(
            &src.path,
            format!(
                "grid_mapping '{name}' of '{}' is not in the file",
                var.name()
            ),
        )
    })?;
    let mut notes = Vec::new();
    // PROJ strings: the mapping variable's, then the file's global ones.
    let candidates = PROJ4_ATTRIBUTES
        .iter()
        .filter_map(|a| Some((*a, false, attr_string(mapping, a)?)))
        .chain(PROJ4_ATTRIBUTES.iter().filter_map(|a| {
            let text = src.file.global_attribute(a).ok()?.value.as_string()?;
            Some((*a, true, text.trim().to_string()))
        }))
        .map(|(attribute, global, text)| Proj4 {
            attribute,
            global,
            text,
        })
        .filter(|p| p.param("proj").is_some());
    let mut kind = attr_string(mapping, "grid_mapping_name").unwrap_or_default();
    // The first PROJ string of the same projection; those of others are only noted.
    let mut proj4: Option<Proj4> = None;
    for p in candidates {
        let named = p.param("proj").unwrap_or_default().to_string();
        if kind.is_empty() {
            if let Some((k, _)) = CF_PROJECTIONS.iter().find(|(_, p)| *p == named) {
                notes.push(format!("no grid_mapping_name: {k} from {}", p.place(&name)));
                kind = k.to_string();
            }
        }
        if proj4.is_none() && proj_name(&kind) == Some(named.as_str()) {
            proj4 = Some(p);
        } else if proj4.is_none() && proj_name(&kind).is_some() {
            notes.push(format!(
                "{} describes +proj={named}, not {kind}: not used, the CF attributes were",
                p.place(&name)
            ));
        }
    }
    let p4 = proj4.as_ref();
    // The PROJ parameters standing for a CF one, for what the CF attributes lack.
    let proj4_keys = |k: &str| -> &'static [&'static str] {
        match k {
            "latitude_of_projection_origin" => &["lat_0"],
            "longitude_of_central_meridian"
            | "straight_vertical_longitude_from_pole"
            | "longitude_of_projection_origin" => &["lon_0"],
            "scale_factor_at_projection_origin" | "scale_factor_at_central_meridian" => {
                &["k_0", "k"]
            }
            "false_easting" => &["x_0"],
            "false_northing" => &["y_0"],
            _ => &[],
        }
    };
    let taken = std::cell::RefCell::new(Vec::<String>::new());
    let from_proj4 = |keys: &[&str]| {
        let v = proj_number(&p4?.text, keys)?;
        let key = format!("+{}", keys[0]);
        if !taken.borrow().contains(&key) {
            taken.borrow_mut().push(key);
        }
        Some(v)
    };
    let cf = |k: &str| attr_f64(mapping, k).filter(|v| v.is_finite());
    let get = |k: &str| cf(k).or_else(|| from_proj4(proj4_keys(k)));
    let list = |k: &str| {
        mapping
            .attribute(k)
            .and_then(|a| a.value.as_f64_vec())
            .unwrap_or_default()
    };
    let need = |k: &str| {
        get(k).ok_or_else(|| {
            content(
                &src.path,
                format!("grid_mapping '{name}' ({kind}) lacks '{k}'"),
            )
        })
    };
    // The figure of the Earth: the CF attributes, a PROJ string's, or WGS84 when both are silent.
    let (a, rf, b) = (
        cf("semi_major_axis"),
        cf("inverse_flattening"),
        cf("semi_minor_axis"),
    );
    let cf_figure = match (cf("earth_radius"), a, rf, b) {
        (Some(r), _, _, _) => Some(format!("+R={r}")),
        (None, Some(a), Some(rf), _) if rf > 0.0 => Some(format!("+a={a} +rf={rf}")),
        (None, Some(a), _, Some(b)) => Some(format!("+a={a} +b={b}")),
        // inverse_flattening 0 is a sphere.
        (None, Some(a), Some(_), None) => Some(format!("+R={a}")),
        _ => None,
    };
    let proj4_figure = p4
        .map(|p| {
            let (attribute, global) = (p.attribute.to_string(), p.global);
            let source = EarthSource::Proj4 { attribute, global };
            (figure_params(&p.text, &SHAPE_KEYS), source)
        })
        .filter(|(f, _)| !f.is_empty());
    let (earth, earth_source) = match (cf_figure, proj4_figure) {
        (Some(c), p) => {
            let differ = |p: &String| match (figure_axes(&c), figure_axes(p)) {
                (Some((ca, cb)), Some((pa, pb))) => {
                    (ca - pa).abs() > 1e-3 || (cb - pb).abs() > 1e-3
                }
                _ => false,
            };
            if let Some((p, _)) = p.filter(|(p, _)| differ(p)) {
                notes.push(format!(
                    "{} gives another figure ({p}): the CF attributes' was used",
                    p4.map(|p| p.place(&name)).unwrap_or_default()
                ));
            }
            (c, EarthSource::CfAttributes)
        }
        (None, Some(found)) => found,
        // semi_major_axis alone: a sphere.
        (None, None) => match a {
            Some(a) => (format!("+R={a}"), EarthSource::CfAttributes),
            None => ("+ellps=WGS84".to_string(), EarthSource::AssumedWgs84),
        },
    };
    let offsets = format!(
        "+x_0={} +y_0={}",
        get("false_easting").unwrap_or(0.0),
        get("false_northing").unwrap_or(0.0)
    );
    // A standard parallel: the CF attribute's, else, when no scale factor stands for it,
    // the PROJ string's `+lat_ts`.
    let true_scale = |scale: &str| {
        list("standard_parallel").first().copied().or_else(|| {
            cf(scale)
                .is_none()
                .then(|| from_proj4(&["lat_ts"]))
                .flatten()
        })
    };
    let definition = match kind.as_str() {
        "latitude_longitude" => return Ok(None),
        "rotated_latitude_longitude" => {
            let pole = crate::geo::RotatedPole {
                pole_lat_deg: need("grid_north_pole_latitude")?,
                pole_lon_deg: need("grid_north_pole_longitude")?,
                north_pole_grid_lon_deg: get("north_pole_grid_longitude").unwrap_or(0.0),
            };
            return Ok(Some(GridMappingFound {
                mapping: GridMapping::RotatedPole(pole),
                variable: name,
                earth: String::new(),
                earth_source: EarthSource::NotNeeded,
                notes,
            }));
        }
        "lambert_conformal_conic" => {
            let sp = list("standard_parallel");
            let lat_1 = if sp.is_empty() {
                from_proj4(&["lat_1"])
            } else {
                None
            };
            let (sp1, sp2) = match (sp.as_slice(), lat_1) {
                ([a], _) => (*a, *a),
                ([a, b, ..], _) => (*a, *b),
                ([], Some(a)) => (a, from_proj4(&["lat_2"]).unwrap_or(a)),
                ([], None) => {
                    return Err(content(
                        &src.path,
                        format!(
                            "grid_mapping '{name}' (lambert_conformal_conic) lacks 'standard_parallel'"
                        ),
                    ));
                }
            };
            format!(
                "+proj=lcc +lat_1={sp1} +lat_2={sp2} +lat_0={} +lon_0={} {offsets} {earth} +units=m +no_defs",
                need("latitude_of_projection_origin")?,
                need("longitude_of_central_meridian")?
            )
        }
        "polar_stereographic" => {
            let lat_0 = need("latitude_of_projection_origin")?;
            let lon_0 = cf("straight_vertical_longitude_from_pole")
                .or_else(|| cf("longitude_of_projection_origin"))
                .or_else(|| from_proj4(&["lon_0"]))
                .unwrap_or(0.0);
            match true_scale("scale_factor_at_projection_origin") {
                Some(ts) => format!(
                    "+proj=stere +lat_0={lat_0} +lat_ts={ts} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs"
                ),
                None => format!(
                    "+proj=stere +lat_0={lat_0} +lon_0={lon_0} +k_0={} {offsets} {earth} +units=m +no_defs",
                    get("scale_factor_at_projection_origin").unwrap_or(1.0)
                ),
            }
        }
        "mercator" => {
            let lon_0 = get("longitude_of_projection_origin").unwrap_or(0.0);
            match true_scale("scale_factor_at_projection_origin") {
                Some(ts) => format!(
                    "+proj=merc +lat_ts={ts} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs"
                ),
                None => format!(
                    "+proj=merc +k_0={} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs",
                    get("scale_factor_at_projection_origin").unwrap_or(1.0)
                ),
            }
        }
        "transverse_mercator" => format!(
            "+proj=tmerc +lat_0={} +lon_0={} +k_0={} {offsets} {earth} +units=m +no_defs",
            get("latitude_of_projection_origin").unwrap_or(0.0),
            need("longitude_of_central_meridian")?,
            get("scale_factor_at_central_meridian").unwrap_or(1.0)
        ),
        other => {
            return Err(content(
                &src.path,
                format!(
                    "'{}' is on a '{other}' grid: glidepath reads latitude/longitude, rotated-pole, Lambert conformal, polar stereographic, Mercator and transverse Mercator grids; regrid first (e.g. `cdo remapbil`)",
                    var.name()
                ),
            ));
        }
    };
    // Projected axes in metres or kilometres: the x axis's units, else the PROJ string's.
    let axis_units = var
        .dimensions()
        .iter()
        .filter_map(|d| src.file.variable(&d.name).ok())
        .find(|v| {
            attr_string(v, "standard_name").is_some_and(|s| s == "projection_x_coordinate")
                || v.name() == "x"
        })
        .and_then(|v| attr_string(v, "units"))
        .map(|u| {
            let u = u.to_ascii_lowercase();
            if ["km", "kilometer", "kilometers", "kilometre", "kilometres"].contains(&u.as_str()) {
                0.001
            } else {
                1.0
            }
        });
    let proj4_units =
        p4.and_then(
            |p| match (p.param("units"), proj_number(&p.text, &["to_meter"])) {
                (Some("km"), _) => Some(0.001),
                (Some("m"), _) => Some(1.0),
                (_, Some(to_meter)) if to_meter > 0.0 => Some(1.0 / to_meter),
                _ => None,
            },
        );
    if axis_units
        .zip(proj4_units)
        .is_some_and(|(axis, p)| axis != p)
    {
        notes.push(format!(
            "the x axis's units differ from {}'s: the axis's were used",
            p4.map(|p| p.place(&name)).unwrap_or_default()
        ));
    }
    let units_per_m = axis_units.or(proj4_units).unwrap_or(1.0);
    let taken = taken.into_inner();
    if let (Some(p), false) = (p4, taken.is_empty()) {
        notes.push(format!("{} taken from {}", taken.join(" "), p.place(&name)));
    }
    let projection =
        MapProjection::new(&definition, units_per_m).map_err(|e| content(&src.path, e))?;
    Ok(Some(GridMappingFound {
        earth: projection.earth_description(),
        mapping: GridMapping::Projected(Box::new(projection)),
        variable: name,
        earth_source,
        notes,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::projection::tests::{SPHERE_POINTS, WGS84_POINTS};
    use crate::geo::GeoPoint;
    use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteOptions};

    /// The bug's file: a polar stereographic grid in km on a sphere, said only by PROJ.
    const PROJ4: &str = "+proj=stere +lat_0=90 +lat_ts=70 +lon_0=-45 +x_0=0 +y_0=0 +a=6371000 +b=6371000 +units=km +no_defs";

    /// Writes `u` on y/x axes (x in `x_units`) tied to a `crs` variable holding CF polar
    /// stereographic attributes with no figure (`standard_parallel` only if `parallel`), then
    /// `earth_radius` and the text attributes `extra`; the file's global attributes `global`.
    /// Reads `u`'s grid mapping back.
    fn found(
        extra: &[(&str, &str)],
        radius: Option<f64>,
        parallel: bool,
        global: &[(&str, &str)],
        x_units: Option<&str>,
    ) -> GridMappingFound {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mapped.nc");
        let mut b = NcFileBuilder::new();
        let (s, d) = (
            |v: &str| NcAttrValue::Chars(v.into()),
            |v: f64| NcAttrValue::Doubles(vec![v]),
        );
        let mut dims = vec![];
        for (name, standard) in [("y", "projection_y"), ("x", "projection_x")] {
            let dim = b.add_dimension(name, 2).unwrap();
            let v = b.add_variable::<f64>(name, &[dim]).unwrap();
            let standard = s(&format!("{standard}_coordinate"));
            b.add_variable_attribute(v, "standard_name", standard)
                .unwrap();
            if let Some(u) = x_units {
                b.add_variable_attribute(v, "units", s(u)).unwrap();
            }
            b.write_variable(v, &[0.0, 10.0]).unwrap();
            dims.push(dim);
        }
        let m = b.add_variable::<i32>("crs", &[]).unwrap();
        let mut attrs = vec![
            ("grid_mapping_name", s("polar_stereographic")),
            ("latitude_of_projection_origin", d(90.0)),
            ("straight_vertical_longitude_from_pole", d(-45.0)),
        ];
        attrs.extend(parallel.then(|| ("standard_parallel", d(70.0))));
        attrs.extend(radius.map(|r| ("earth_radius", d(r))));
        attrs.extend(extra.iter().map(|(k, v)| (*k, s(v))));
        for (k, val) in attrs {
            b.add_variable_attribute(m, k, val).unwrap();
        }
        b.write_variable(m, &[0]).unwrap();
        for (k, v) in global {
            b.add_attribute(*k, s(v)).unwrap();
        }
        let u = b.add_variable::<f64>("u", &dims).unwrap();
        b.add_variable_attribute(u, "grid_mapping", s("crs"))
            .unwrap();
        b.write_variable(u, &[0.0; 4]).unwrap();
        let file = std::fs::File::create(&path).unwrap();
        b.write(file, NcWriteOptions::default()).unwrap();
        let src = Source::open(&path).unwrap();
        let found = grid_mapping_with_source(&src, src.file.variable("u").unwrap());
        found.unwrap().unwrap()
    }

    /// The grid positions of the reference points against pyproj's (km; see projection.rs),
    /// and the start of the figure's description.
    fn assert_on(f: &GridMappingFound, points: &[(f64, f64, f64, f64)], description: &str) {
        let said = f.earth_description();
        assert!(said.starts_with(description), "{said}");
        for &(lat, lon, x, y) in points {
            let (gy, gx) = f.mapping.to_grid(GeoPoint::new(lat, lon)).unwrap();
            assert!(
                (gx - x).abs() < 1e-3 && (gy - y).abs() < 1e-3,
                "({lat}, {lon}) -> ({gx}, {gy}) km, PROJ ({x}, {y}): {said}"
            );
        }
    }

    #[test]
    fn the_figure_comes_from_cf_attributes_a_proj4_string_or_is_assumed() {
        // CF attributes alone, no figure: WGS84, said to be assumed.
        let f = found(&[], None, true, &[], Some("km"));
        assert!(f.assumed_wgs84(), "{f:?}");
        assert_eq!(f.earth_source.to_string(), "assumed WGS84");
        let wgs84 = "WGS84 ellipsoid (a = 6378137 m, 1/f = 298.257223563) \
                     (assumed WGS84: 'crs' and the file give no figure)";
        assert_on(&f, &WGS84_POINTS, wgs84);
        // earth_radius: the CF attributes' sphere.
        let f = found(&[], Some(6_371_000.0), true, &[], Some("km"));
        assert_eq!(f.earth_source, EarthSource::CfAttributes);
        let cf = "sphere of radius 6371000 m (from the CF attributes of 'crs')";
        assert_eq!(f.earth_description(), cf);
        assert_on(&f, &SPHERE_POINTS, cf);
        // The bug's file: the sphere of its proj4_string, at the file's own latitudes (its
        // +x_0 and +y_0 stand for the missing false easting and northing, which is noted).
        let f = found(&[("proj4_string", PROJ4)], None, true, &[], Some("km"));
        assert_eq!(f.earth_source.to_string(), "proj4_string attribute");
        assert!(!f.assumed_wgs84());
        let p4 = "sphere of radius 6371000 m (from the proj4_string attribute of 'crs')";
        assert_on(&f, &SPHERE_POINTS, p4);
    }

    #[test]
    fn a_global_proj4_string_fills_in_what_the_cf_attributes_lack() {
        // No standard_parallel and no x-axis units: +lat_ts and +units=km from the string.
        let f = found(&[], None, false, &[("proj4", PROJ4)], None);
        let (attribute, global) = ("proj4".to_string(), true);
        assert_eq!(f.earth_source, EarthSource::Proj4 { attribute, global });
        assert!(f.notes.iter().any(|n| n.contains("+lat_ts")), "{f:?}");
        let global = "sphere of radius 6371000 m (from the file's global proj4 attribute)";
        assert_on(&f, &SPHERE_POINTS, global);
        // The x axis's units win over the string's.
        let f = found(&[], None, true, &[("proj4", PROJ4)], Some("m"));
        let (y, _) = f.mapping.to_grid(GeoPoint::new(72.0, 25.0)).unwrap();
        assert!((y - SPHERE_POINTS[1].3 * 1000.0).abs() < 1.0, "{y}");
        assert!(f.earth_description().contains("units differ"));
        // A string of another projection is not used, and that is said.
        let merc = PROJ4.replace("+proj=stere", "+proj=merc");
        let f = found(&[("proj4text", &merc)], None, true, &[], Some("km"));
        assert!(f.assumed_wgs84());
        let said = f.earth_description();
        assert!(said.contains("; the proj4text attribute of 'crs' describes +proj=merc, not polar_stereographic: not used"), "{said}");
        assert_on(&f, &WGS84_POINTS, "WGS84 ellipsoid");
        // CF attributes and a string that disagree on the figure: the CF attributes', noted.
        let wgs84 = PROJ4.replace("+a=6371000 +b=6371000", "+ellps=WGS84");
        let f = found(
            &[("proj4_string", &wgs84)],
            Some(6_371_000.0),
            true,
            &[],
            Some("km"),
        );
        assert_eq!(f.earth_source, EarthSource::CfAttributes);
        assert!(f.earth_description().contains("gives another figure"));
        assert_on(
            &f,
            &SPHERE_POINTS,
            "sphere of radius 6371000 m (from the CF",
        );
    }
}
