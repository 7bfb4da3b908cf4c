//! Bathymetry grids: GEBCO (`elevation`, up), ETOPO (`z`, up), Copernicus `deptho` (down),
//! EMODnet and GMT grids, in metres or kilometres, pixel- or grid-registered.

use super::{
    AxisRole, NetcdfError, Region, Source, attr_f64, attr_string, axis_role, content, index_range,
    into_turn, lon_extent, read_axis, regular_step,
};
use crate::env::grid::Axis;
use crate::env::grid::bathymetry::GridBathymetry;
use crate::geo::extent::Extent;
use netcdf_reader::types::{NcSliceInfo, NcSliceInfoElem, NcVariable};
use serde::Serialize;
use std::path::Path;

/// Whether a variable's values grow upwards (elevation) or downwards (depth).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sign {
    /// Elevation: negative below sea level.
    PositiveUp,
    /// Depth: positive below sea level.
    PositiveDown,
}

const DOWN_STANDARD: [&str; 4] = [
    "sea_floor_depth_below_geoid",
    "sea_floor_depth_below_sea_surface",
    "sea_floor_depth",
    "sea_floor_depth_below_mean_sea_level",
];
const UP_STANDARD: [&str; 5] = [
    "altitude",
    "height_above_mean_sea_level",
    "height",
    "height_above_reference_ellipsoid",
    "surface_altitude",
];
const UP_NAMES: [&str; 6] = ["elevation", "z", "topo", "topography", "altitude", "height"];
const DOWN_NAMES: [&str; 5] = ["deptho", "depth", "bathymetry", "bathy", "h"];
const EITHER_NAMES: [&str; 2] = ["Band1", "DEPTH"];

/// How the bathymetry variable was found and which way it points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundBathymetry {
    pub name: String,
    pub found_by: String,
    pub sign: Sign,
    /// Multiplier to metres (1 for m, 1000 for km).
    pub to_metres: f64,
}

fn two_d(v: &NcVariable) -> bool {
    v.dimensions().iter().filter(|d| d.size > 1).count() == 2 || v.ndim() == 2
}

/// Finds the bathymetry variable (or takes the one named).
pub(crate) fn find_bathymetry_variable(
    src: &Source,
    name: Option<&str>,
) -> Result<FoundBathymetry, NetcdfError> {
    let vars = src.variables()?;
    let candidates: Vec<&NcVariable> = vars.iter().filter(|v| two_d(v)).collect();
    let standard = |v: &NcVariable| {
        attr_string(v, "standard_name")
            .unwrap_or_default()
            .to_ascii_lowercase()
    };
    let (var, found_by, mut sign) = if let Some(n) = name {
        let v = candidates.iter().find(|v| v.name() == n).ok_or_else(|| {
            content(
                &src.path,
                format!(
                    "no 2-D variable '{n}'; variables are: {}",
                    src.variable_names()
                ),
            )
        })?;
        (*v, "named on the command line".to_string(), None)
    } else if let Some(v) = candidates
        .iter()
        .find(|v| DOWN_STANDARD.contains(&standard(v).as_str()))
    {
        (
            *v,
            format!("standard_name {}", standard(v)),
            Some(Sign::PositiveDown),
        )
    } else if let Some(v) = candidates
        .iter()
        .find(|v| UP_STANDARD.contains(&standard(v).as_str()))
    {
        (
            *v,
            format!("standard_name {}", standard(v)),
            Some(Sign::PositiveUp),
        )
    } else if let Some(v) = candidates.iter().find(|v| UP_NAMES.contains(&v.name())) {
        (
            *v,
            format!("variable name '{}'", v.name()),
            Some(Sign::PositiveUp),
        )
    } else if let Some(v) = candidates.iter().find(|v| DOWN_NAMES.contains(&v.name())) {
        (
            *v,
            format!("variable name '{}'", v.name()),
            Some(Sign::PositiveDown),
        )
    } else if let Some(v) = candidates.iter().find(|v| EITHER_NAMES.contains(&v.name())) {
        (*v, format!("variable name '{}'", v.name()), None)
    } else {
        return Err(content(
            &src.path,
            format!(
                "no bathymetry variable (elevation, z, deptho, depth, sea_floor_depth...); variables are: {}",
                src.variable_names()
            ),
        ));
    };
    // An explicit `positive` attribute overrides what names suggest.
    match attr_string(var, "positive").map(|p| p.to_ascii_lowercase()) {
        Some(p) if p == "up" => sign = Some(Sign::PositiveUp),
        Some(p) if p == "down" => sign = Some(Sign::PositiveDown),
        _ => {}
    }
    let units = attr_string(var, "units")
        .unwrap_or_else(|| "m".into())
        .to_ascii_lowercase();
    let to_metres = match units.as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" | "" => 1.0,
        "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => 1000.0,
        other => {
            return Err(content(
                &src.path,
                format!(
                    "bathymetry '{}' is in '{other}': glidepath reads metres or kilometres",
                    var.name()
                ),
            ));
        }
    };
    let sign = match sign {
        Some(s) => s,
        None => {
            // Nothing says: most of a bathymetry grid is sea, so most values tell the sign.
            let data = src.read_1d(var.name())?;
            let negative = data.iter().filter(|v| **v < 0.0).count();
            let positive = data.iter().filter(|v| **v > 0.0).count();
            if negative >= positive {
                Sign::PositiveUp
            } else {
                Sign::PositiveDown
            }
        }
    };
    Ok(FoundBathymetry {
        name: var.name().to_string(),
        found_by,
        sign,
        to_metres,
    })
}

/// What glidepath understood of a bathymetry file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BathymetryReport {
    pub file: String,
    pub variable: FoundBathymetry,
    /// Western and eastern edges in −180..180 (the eastern one west of the western one across
    /// the antimeridian), and the latitudes: `lon_min`, `lon_max`, `lat_min`, `lat_max` in JSON.
    #[serde(flatten)]
    pub extent: Extent,
    pub lon_count: usize,
    pub lat_count: usize,
    pub lon_step_deg: Option<f64>,
    pub lat_step_deg: Option<f64>,
    pub lat_descending: bool,
    /// "pixel" (cell centres) or "grid" (nodes), from GMT's node_offset when present.
    pub registration: String,
    /// Sea-floor depth, m, positive down, over sea cells only.
    pub depth_min_m: f64,
    pub depth_max_m: f64,
    pub land_cells: usize,
    pub missing_cells: usize,
    pub packing: Option<String>,
    pub fill_value: Option<f64>,
}

struct Layout {
    lat_dim: usize,
    lon_dim: usize,
    lat: Vec<f64>,
    lat_descending: bool,
    lon: Vec<f64>,
    sizes: Vec<usize>,
}

fn layout(src: &Source, var: &str) -> Result<Layout, NetcdfError> {
    let v = src.variable(var)?;
    if super::grid_mapping::grid_mapping(src, v)?.is_some() {
        return Err(content(
            &src.path,
            format!(
                "'{var}' is on a rotated-pole grid: bathymetry is read on latitude/longitude grids only"
            ),
        ));
    }
    let (mut lat_dim, mut lon_dim) = (None, None);
    let mut sizes = Vec::new();
    for (i, d) in v.dimensions().iter().enumerate() {
        if d.size == 0 {
            return Err(content(
                &src.path,
                format!("'{var}' has an empty dimension '{}': no data", d.name),
            ));
        }
        sizes.push(d.size as usize);
        match axis_role(src, &d.name) {
            Some(AxisRole::Latitude) => lat_dim = Some(i),
            Some(AxisRole::Longitude) => lon_dim = Some(i),
            Some(AxisRole::Projected) => {
                return Err(content(
                    &src.path,
                    format!(
                        "'{var}' is on a projected grid (dimension '{}'): only latitude/longitude grids are supported",
                        d.name
                    ),
                ));
            }
            _ if d.size > 1 => {
                return Err(content(
                    &src.path,
                    format!(
                        "'{var}' has a dimension '{}' that is neither latitude nor longitude",
                        d.name
                    ),
                ));
            }
            _ => {}
        }
    }
    let (Some(lat_dim), Some(lon_dim)) = (lat_dim, lon_dim) else {
        return Err(content(
            &src.path,
            format!("'{var}' needs latitude and longitude dimensions"),
        ));
    };
    let dims = v.dimensions();
    let (lat, lat_descending) = read_axis(src, &dims[lat_dim].name, sizes[lat_dim])?;
    let (lon, lon_descending) = read_axis(src, &dims[lon_dim].name, sizes[lon_dim])?;
    if lon_descending {
        return Err(content(
            &src.path,
            "longitudes decrease along the grid: not supported",
        ));
    }
    Ok(Layout {
        lat_dim,
        lon_dim,
        lat,
        lat_descending,
        lon,
        sizes,
    })
}

/// Reads rows of the grid, as depth positive down in metres, latitude ascending.
fn read_depths(
    src: &Source,
    found: &FoundBathymetry,
    l: &Layout,
    y: (usize, usize),
    x: (usize, usize),
) -> Result<Vec<f32>, NetcdfError> {
    let mut selections = vec![NcSliceInfoElem::Index(0); l.sizes.len()];
    selections[l.lat_dim] = NcSliceInfoElem::Slice {
        start: y.0 as u64,
        end: y.1 as u64 + 1,
        step: 1,
    };
    selections[l.lon_dim] = NcSliceInfoElem::Slice {
        start: x.0 as u64,
        end: x.1 as u64 + 1,
        step: 1,
    };
    let data = src
        .file
        .read_variable_slice_unpacked_masked(&found.name, &NcSliceInfo { selections })
        .map_err(|e| content(&src.path, format!("cannot read '{}': {e}", found.name)))?;
    let (ny, nx) = (y.1 - y.0 + 1, x.1 - x.0 + 1);
    let flat = data.as_standard_layout();
    let flat = flat
        .as_slice()
        .ok_or_else(|| content(&src.path, "unexpected memory layout"))?;
    let lat_first = l.lat_dim < l.lon_dim;
    let sign = match found.sign {
        Sign::PositiveUp => -found.to_metres,
        Sign::PositiveDown => found.to_metres,
    };
    let mut out = Vec::with_capacity(ny * nx);
    for iy in 0..ny {
        let fy = if l.lat_descending { ny - 1 - iy } else { iy };
        for ix in 0..nx {
            let v = if lat_first {
                flat[fy * nx + ix]
            } else {
                flat[ix * ny + fy]
            };
            out.push((v * sign) as f32);
        }
    }
    Ok(out)
}

fn registration(src: &Source) -> String {
    match src
        .file
        .global_attribute("node_offset")
        .ok()
        .and_then(|a| a.value.as_f64())
    {
        Some(1.0) => "pixel (cell centres)".into(),
        Some(_) => "grid (nodes)".into(),
        None => "not stated (coordinates taken as the sample points)".into(),
    }
}

pub(crate) fn inspect_source(
    src: &Source,
    name: Option<&str>,
) -> Result<BathymetryReport, NetcdfError> {
    let found = find_bathymetry_variable(src, name)?;
    let l = layout(src, &found.name)?;
    // Read in bands of rows so a large grid never sits in memory whole.
    let (mut depth_min, mut depth_max, mut land, mut missing) =
        (f64::INFINITY, f64::NEG_INFINITY, 0, 0);
    let ny = l.lat.len();
    let band = (4_000_000 / l.lon.len().max(1)).max(1);
    let mut y0 = 0;
    while y0 < ny {
        let y1 = (y0 + band).min(ny) - 1;
        for d in read_depths(src, &found, &l, (y0, y1), (0, l.lon.len() - 1))? {
            let d = d as f64;
            if d.is_nan() {
                missing += 1;
            } else if d <= 0.0 {
                land += 1;
            } else {
                depth_min = depth_min.min(d);
                depth_max = depth_max.max(d);
            }
        }
        y0 = y1 + 1;
    }
    let var = src.variable(&found.name)?;
    let (lon_west_deg, lon_east_deg) = lon_extent(&l.lon);
    Ok(BathymetryReport {
        file: src.path.clone(),
        extent: Extent {
            lon_west_deg,
            lon_east_deg,
            lat_south_deg: l.lat.iter().cloned().fold(f64::INFINITY, f64::min),
            lat_north_deg: l.lat.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        },
        lon_count: l.lon.len(),
        lat_count: l.lat.len(),
        lon_step_deg: regular_step(&l.lon),
        lat_step_deg: regular_step(&l.lat),
        lat_descending: l.lat_descending,
        registration: registration(src),
        depth_min_m: if depth_min.is_finite() {
            depth_min
        } else {
            f64::NAN
        },
        depth_max_m: if depth_max.is_finite() {
            depth_max
        } else {
            f64::NAN
        },
        land_cells: land,
        missing_cells: missing,
        packing: match (attr_f64(var, "scale_factor"), attr_f64(var, "add_offset")) {
            (None, None) => None,
            (s, o) => Some(format!(
                "{:?} stored, × {} + {}",
                var.dtype(),
                s.unwrap_or(1.0),
                o.unwrap_or(0.0)
            )),
        },
        fill_value: attr_f64(var, "_FillValue"),
        variable: found,
    })
}

/// Reports what a bathymetry file holds.
pub fn inspect_bathymetry(
    path: &Path,
    name: Option<&str>,
) -> Result<BathymetryReport, NetcdfError> {
    inspect_source(&Source::open(path)?, name)
}

/// Reads the part of a bathymetry a region needs (all of it without a region).
pub fn load_bathymetry(
    path: &Path,
    name: Option<&str>,
    region: Option<Region>,
) -> Result<(GridBathymetry, FoundBathymetry), NetcdfError> {
    let src = Source::open(path)?;
    let found = find_bathymetry_variable(&src, name)?;
    let l = layout(&src, &found.name)?;
    let y = match region {
        Some(r) => index_range(&l.lat, r.lat_min, r.lat_max).unwrap_or((0, l.lat.len() - 1)),
        None => (0, l.lat.len() - 1),
    };
    let lon_last = l.lon[l.lon.len() - 1];
    let x = match region {
        Some(r) => {
            let a = into_turn(r.lon_min, l.lon[0]);
            let b = a + (r.lon_max - r.lon_min);
            if b <= lon_last {
                index_range(&l.lon, a, b).unwrap_or((0, l.lon.len() - 1))
            } else {
                (0, l.lon.len() - 1)
            }
        }
        None => (0, l.lon.len() - 1),
    };
    let depths = read_depths(&src, &found, &l, y, x)?;
    let mut lat = l.lat[y.0..=y.1].to_vec();
    if l.lat_descending {
        lat.reverse();
    }
    let lon = l.lon[x.0..=x.1].to_vec();
    let axis = |n: &'static str, v: Vec<f64>| {
        Axis::new(n, v).map_err(|e| content(&src.path, e.to_string()))
    };
    let grid = GridBathymetry::new(axis("latitude", lat)?, axis("longitude", lon)?, depths)
        .map_err(|e| content(&src.path, e.to_string()))?
        .with_label(format!(
            "{} ('{}', {})",
            src.path.rsplit('/').next().unwrap_or(&src.path),
            found.name,
            registration(&src)
        ));
    Ok((grid, found))
}
