//! Current products: finding the eastward and northward components, checking a series of
//! files forms one grid, and reading the part a mission needs into a [`GridCurrentField`].

use super::{
    AxisRole, NetcdfError, Region, Source, attr_f64, attr_string, axis_role, content, index_range,
    into_turn, lon_extent, normalised_lon_edges, read_axis, read_time_axis, regular_step,
};
use crate::env::grid::{Axis, GridCurrentField};
use netcdf_reader::types::{NcSliceInfo, NcSliceInfoElem, NcVariable};
use serde::Serialize;
use std::path::PathBuf;

/// `standard_name`s of the eastward component, best first, and their northward twins.
const EAST_STANDARD: [&str; 3] = [
    "eastward_sea_water_velocity",
    "eastward_sea_water_velocity_assuming_no_tide",
    "surface_eastward_sea_water_velocity",
];
const NORTH_STANDARD: [&str; 3] = [
    "northward_sea_water_velocity",
    "northward_sea_water_velocity_assuming_no_tide",
    "surface_northward_sea_water_velocity",
];
/// Grid-relative components: east/north only on a grid of 1-D longitudes and latitudes.
const X_STANDARD: [&str; 2] = ["x_sea_water_velocity", "sea_water_x_velocity"];
const Y_STANDARD: [&str; 2] = ["y_sea_water_velocity", "sea_water_y_velocity"];
/// Common names when no standard_name says.
const NAME_PAIRS: [(&str, &str); 7] = [
    ("uo", "vo"),
    ("u", "v"),
    ("water_u", "water_v"),
    ("u_sur", "v_sur"),
    ("uvel", "vvel"),
    ("U", "V"),
    ("ucur", "vcur"),
];

/// How a component was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundVariable {
    pub name: String,
    pub found_by: String,
}

fn standard_name(v: &NcVariable) -> String {
    attr_string(v, "standard_name")
        .unwrap_or_default()
        .to_ascii_lowercase()
}

/// Finds the components in one file: (east, north), either of which may be absent (a file of
/// a series that ships them separately). Errors when neither is there.
pub(crate) fn find_velocity_variables(
    src: &Source,
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<(Option<FoundVariable>, Option<FoundVariable>), NetcdfError> {
    let vars = src.variables()?;
    let by_name = |n: &str| vars.iter().any(|v| v.name() == n);
    let found = |name: &str, how: String| FoundVariable {
        name: name.to_string(),
        found_by: how,
    };
    let pick = |explicit: Option<&str>,
                standards: &[&str],
                grid: &[&str],
                names: &[&str],
                long_word: &str|
     -> Option<FoundVariable> {
        if let Some(n) = explicit {
            return by_name(n).then(|| found(n, "named on the command line".into()));
        }
        for s in standards {
            if let Some(v) = vars.iter().find(|v| standard_name(v) == *s) {
                return Some(found(v.name(), format!("standard_name {s}")));
            }
        }
        for s in grid {
            if let Some(v) = vars.iter().find(|v| standard_name(v) == *s) {
                return Some(found(
                    v.name(),
                    format!("standard_name {s} (grid-relative)"),
                ));
            }
        }
        for n in names {
            if by_name(n) {
                return Some(found(n, format!("variable name '{n}'")));
            }
        }
        vars.iter()
            .find(|v| {
                attr_string(v, "long_name")
                    .unwrap_or_default()
                    .to_ascii_lowercase()
                    .contains(long_word)
            })
            .map(|v| found(v.name(), format!("long_name mentioning {long_word}")))
    };
    let east_names: Vec<&str> = NAME_PAIRS.iter().map(|p| p.0).collect();
    let north_names: Vec<&str> = NAME_PAIRS.iter().map(|p| p.1).collect();
    let east = pick(
        east_name,
        &EAST_STANDARD,
        &X_STANDARD,
        &east_names,
        "eastward_sea_water_velocity",
    );
    let north = pick(
        north_name,
        &NORTH_STANDARD,
        &Y_STANDARD,
        &north_names,
        "northward_sea_water_velocity",
    );
    if let (Some(n), None) = (east_name, &east) {
        return Err(content(
            &src.path,
            format!(
                "no variable '{n}' (given as the eastward component); variables are: {}",
                src.variable_names()
            ),
        ));
    }
    if let (Some(n), None) = (north_name, &north) {
        return Err(content(
            &src.path,
            format!(
                "no variable '{n}' (given as the northward component); variables are: {}",
                src.variable_names()
            ),
        ));
    }
    if east.is_none() && north.is_none() {
        return Err(content(
            &src.path,
            format!(
                "no current components: looked for standard_name eastward/northward_sea_water_velocity and the names uo/vo, u/v, water_u/water_v, u_sur/v_sur; variables are: {}. Name them with --east-var/--north-var",
                src.variable_names()
            ),
        ));
    }
    Ok((east, north))
}

/// The grid one velocity variable lives on.
#[derive(Debug, Clone)]
struct VariableGrid {
    /// Role of each of the variable's dimensions, in file order (`None`: a size-1 extra dim).
    roles: Vec<Option<AxisRole>>,
    sizes: Vec<usize>,
    lon: Vec<f64>,
    lat: Vec<f64>,
    lat_descending: bool,
    /// Depth positive down, as in the file's order.
    depth: Vec<f64>,
    depth_descending: bool,
    /// No depth dimension: a surface product.
    surface_only: bool,
    times: Vec<f64>,
    /// Axes in rotated-pole or projected coordinates.
    mapping: Option<crate::env::projection::GridMapping>,
}

fn variable_grid(src: &Source, var_name: &str) -> Result<VariableGrid, NetcdfError> {
    let var = src.variable(var_name)?;
    let mut roles = Vec::new();
    let mut sizes = Vec::new();
    let mut grid = VariableGrid {
        roles: Vec::new(),
        sizes: Vec::new(),
        lon: vec![],
        lat: vec![],
        lat_descending: false,
        depth: vec![0.0],
        depth_descending: false,
        surface_only: true,
        times: vec![],
        mapping: super::grid_mapping(src, var)?,
    };
    for dim in var.dimensions() {
        let size = dim.size as usize;
        if size == 0 {
            return Err(content(
                &src.path,
                format!(
                    "'{var_name}' has an empty dimension '{}': no data",
                    dim.name
                ),
            ));
        }
        let role = match axis_role(src, &dim.name) {
            // Projected axes take the place of longitude (x) and latitude (y).
            Some(AxisRole::Projected)
                if matches!(
                    grid.mapping,
                    Some(crate::env::projection::GridMapping::Projected(_))
                ) =>
            {
                let coord = src.file.variable(&dim.name).ok();
                let standard = coord
                    .and_then(|v| attr_string(v, "standard_name"))
                    .unwrap_or_default();
                let axis = coord
                    .and_then(|v| attr_string(v, "axis"))
                    .unwrap_or_default();
                if standard == "projection_x_coordinate"
                    || axis.eq_ignore_ascii_case("x")
                    || dim.name == "x"
                {
                    Some(AxisRole::Longitude)
                } else {
                    Some(AxisRole::Latitude)
                }
            }
            r => r,
        };
        match role {
            Some(AxisRole::Projected) => {
                return Err(content(
                    &src.path,
                    format!(
                        "'{var_name}' is on a projected or curvilinear grid (dimension '{}'): only regular latitude/longitude grids are supported; regrid first (e.g. `cdo remapbil`)",
                        dim.name
                    ),
                ));
            }
            None if size > 1 => {
                return Err(content(
                    &src.path,
                    format!(
                        "'{var_name}' has a dimension '{}' of size {size} that is not time, depth, latitude or longitude",
                        dim.name
                    ),
                ));
            }
            _ => {}
        }
        match role {
            Some(AxisRole::Longitude) => grid.lon = read_axis(src, &dim.name, size)?.0,
            Some(AxisRole::Latitude) => {
                (grid.lat, grid.lat_descending) = read_axis(src, &dim.name, size)?
            }
            Some(AxisRole::Depth) => {
                let (mut z, _) = read_axis(src, &dim.name, size)?;
                let positive_up = src
                    .file
                    .variable(&dim.name)
                    .ok()
                    .and_then(|v| attr_string(v, "positive"))
                    .is_some_and(|p| p.eq_ignore_ascii_case("up"));
                // Depths given as heights (positive up, or all negative) become depths.
                if positive_up || z.iter().all(|&d| d <= 0.0) && z.iter().any(|&d| d < 0.0) {
                    z.iter_mut().for_each(|d| *d = -*d);
                }
                grid.depth_descending = z.len() > 1 && z[1] < z[0];
                grid.depth = z;
                grid.surface_only = size == 1;
            }
            Some(AxisRole::Time) => grid.times = read_time_axis(src, &dim.name)?,
            _ => {}
        }
        roles.push(role);
        sizes.push(size);
    }
    if grid.lon.is_empty() || grid.lat.is_empty() {
        // Curvilinear products carry 2-D latitude/longitude variables instead of 1-D axes.
        let two_d = src.variables()?.iter().any(|v| {
            v.ndim() == 2 && matches!(standard_name(v).as_str(), "latitude" | "longitude")
        });
        return Err(content(
            &src.path,
            if two_d {
                format!(
                    "'{var_name}' is on a curvilinear grid (2-D latitude/longitude): not supported yet; regrid to a regular grid first (e.g. `cdo remapbil`)"
                )
            } else {
                format!("'{var_name}' has no latitude and longitude dimensions")
            },
        ));
    }
    if grid.times.is_empty() {
        // No time dimension: a single (static) field.
        grid.times = vec![0.0];
    }
    grid.roles = roles;
    grid.sizes = sizes;
    Ok(grid)
}

/// What glidepath understood of a current product.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurrentsReport {
    pub files: Vec<String>,
    pub east: FoundVariable,
    pub north: FoundVariable,
    /// Dimension order of the components in the file.
    pub dimensions: Vec<String>,
    /// Western and eastern edges in −180..180 (the eastern one west of the western one across
    /// the antimeridian): read them with [`CurrentsReport::extent`].
    pub lon_min: f64,
    pub lon_max: f64,
    pub lat_min: f64,
    pub lat_max: f64,
    pub lon_step_deg: Option<f64>,
    pub lat_step_deg: Option<f64>,
    pub lon_count: usize,
    pub lat_count: usize,
    /// Longitudes stored 0..360 in the file.
    pub lon_0_360: bool,
    pub lat_descending: bool,
    pub depth_levels_m: Vec<f64>,
    /// No depth dimension: the field applies at every depth.
    pub surface_only: bool,
    pub time_start: String,
    pub time_end: String,
    pub time_count: usize,
    pub time_step_s: Option<f64>,
    pub time_units: String,
    pub calendar: String,
    /// Integer storage unpacked with scale_factor/add_offset.
    pub packing: Option<String>,
    pub fill_value: Option<f64>,
    pub missing_value: Option<f64>,
    /// The grid mapping of a rotated-pole or projected grid (then the extents above are
    /// geographic, and the axes' own values are grid coordinates).
    pub grid_mapping: Option<String>,
    /// Whether a simulation can run on it, and if not why.
    pub usable: bool,
    pub notes: Vec<String>,
}

impl CurrentsReport {
    /// The box the data cover (`None` only for a report with no finite edges).
    pub fn extent(&self) -> Option<crate::geo::LonLatBox> {
        crate::geo::LonLatBox::new(self.lon_min, self.lon_max, self.lat_min, self.lat_max)
    }
}

use crate::time::rfc3339;

/// One component's series: files in time order with their grids.
struct Series {
    var: String,
    parts: Vec<(Source, VariableGrid)>,
}

impl Series {
    fn times(&self) -> Vec<f64> {
        self.parts
            .iter()
            .flat_map(|(_, g)| g.times.iter().copied())
            .collect()
    }
}

fn same_axis(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-6 * (1.0 + x.abs()))
}

/// Groups files into the eastward and northward series and checks they form one grid.
fn build_series(
    sources: Vec<Source>,
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<(Series, Series, FoundVariable, FoundVariable), NetcdfError> {
    let mut east: Vec<(Source, VariableGrid, FoundVariable)> = Vec::new();
    let mut north: Vec<(Source, VariableGrid, FoundVariable)> = Vec::new();
    for src in sources {
        let (e, n) = find_velocity_variables(&src, east_name, north_name)?;
        let ge = e
            .as_ref()
            .map(|e| variable_grid(&src, &e.name))
            .transpose()?;
        let gn = n
            .as_ref()
            .map(|n| variable_grid(&src, &n.name))
            .transpose()?;
        match (e, ge, n, gn) {
            (Some(e), Some(ge), Some(n), Some(gn)) => {
                // Both in one file: the file is opened twice so each series owns its part.
                let again = Source::open(std::path::Path::new(&src.path))?;
                east.push((src, ge, e));
                north.push((again, gn, n));
            }
            (Some(e), Some(ge), _, _) => east.push((src, ge, e)),
            (_, _, Some(n), Some(gn)) => north.push((src, gn, n)),
            _ => unreachable!("find_velocity_variables returns at least one component"),
        }
    }
    if east.is_empty() || north.is_empty() {
        let missing = if east.is_empty() {
            "eastward"
        } else {
            "northward"
        };
        return Err(NetcdfError::Inconsistent {
            message: format!(
                "no file holds the {missing} component; give the files of both components"
            ),
        });
    }
    let reference = east[0].1.clone();
    let ref_path = east[0].0.path.clone();
    let finish = |mut parts: Vec<(Source, VariableGrid, FoundVariable)>| -> Result<(Series, FoundVariable), NetcdfError> {
        parts.sort_by(|a, b| a.1.times[0].total_cmp(&b.1.times[0]));
        for (src, g, _) in &parts {
            for (what, a, b) in [("longitudes", &g.lon, &reference.lon), ("latitudes", &g.lat, &reference.lat), ("depth levels", &g.depth, &reference.depth)] {
                if !same_axis(a, b) {
                    return Err(NetcdfError::Inconsistent {
                        message: format!("{} and {ref_path} are not on the same grid: their {what} differ ({} against {} values)", src.path, a.len(), b.len()),
                    });
                }
            }
        }
        for w in parts.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if b.1.times[0] <= *a.1.times.last().unwrap_or(&f64::NEG_INFINITY) {
                return Err(NetcdfError::Inconsistent {
                    message: format!("{} (to {}) and {} (from {}) overlap in time", a.0.path, rfc3339(*a.1.times.last().unwrap_or(&0.0)), b.0.path, rfc3339(b.1.times[0])),
                });
            }
        }
        let found = parts[0].2.clone();
        let var = found.name.clone();
        Ok((Series { var, parts: parts.into_iter().map(|(s, g, _)| (s, g)).collect() }, found))
    };
    let (east_series, east_found) = finish(east)?;
    let (north_series, north_found) = finish(north)?;
    if !same_axis(&east_series.times(), &north_series.times()) {
        return Err(NetcdfError::Inconsistent {
            message: "the eastward and northward components do not have the same times".into(),
        });
    }
    Ok((east_series, north_series, east_found, north_found))
}

/// Reads the last value of a variable: a file cut short fails here, not halfway through a run.
fn probe_last_value(src: &Source, var: &str, g: &VariableGrid) -> Result<(), NetcdfError> {
    let selections = g
        .sizes
        .iter()
        .map(|&n| NcSliceInfoElem::Index(n.saturating_sub(1) as u64))
        .collect();
    src.file
        .read_variable_slice_unpacked_masked(var, &NcSliceInfo { selections })
        .map(|_| ())
        .map_err(|e| {
            content(
                &src.path,
                format!("'{var}' cannot be read to its end (a truncated file?): {e}"),
            )
        })
}

fn report(
    east: &Series,
    north: &Series,
    ef: FoundVariable,
    nf: FoundVariable,
) -> Result<CurrentsReport, NetcdfError> {
    for series in [east, north] {
        for (src, g) in &series.parts {
            probe_last_value(src, &series.var, g)?;
        }
    }
    let (src, g) = &east.parts[0];
    let var = src.variable(&east.var)?;
    let times = east.times();
    // Geographic extents: of the axes, or of a rotated grid's outline.
    let outline: Vec<crate::geo::GeoPoint> = match &g.mapping {
        Some(m) => {
            let mut pts = Vec::new();
            for &la in &[g.lat[0], g.lat[g.lat.len() - 1]] {
                pts.extend(g.lon.iter().filter_map(|&lo| m.to_geographic(la, lo)));
            }
            for &lo in &[g.lon[0], g.lon[g.lon.len() - 1]] {
                pts.extend(g.lat.iter().filter_map(|&la| m.to_geographic(la, lo)));
            }
            pts
        }
        None => vec![],
    };
    let (lon_min, lon_max) = if outline.is_empty() {
        lon_extent(&g.lon)
    } else {
        let r = super::Region::around(&outline, 0.0).expect("an outline has points");
        normalised_lon_edges(r.lon_min, r.lon_max)
    };
    let (geo_lat_min, geo_lat_max) = if outline.is_empty() {
        (
            g.lat.iter().cloned().fold(f64::INFINITY, f64::min),
            g.lat.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    } else {
        (
            outline
                .iter()
                .map(|p| p.lat_deg)
                .fold(f64::INFINITY, f64::min),
            outline
                .iter()
                .map(|p| p.lat_deg)
                .fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let time_var = var
        .dimensions()
        .iter()
        .find(|d| axis_role(src, &d.name) == Some(AxisRole::Time))
        .and_then(|d| src.file.variable(&d.name).ok());
    let packing = match (attr_f64(var, "scale_factor"), attr_f64(var, "add_offset")) {
        (None, None) => None,
        (s, o) => Some(format!(
            "{:?} stored, × {} + {}",
            var.dtype(),
            s.unwrap_or(1.0),
            o.unwrap_or(0.0)
        )),
    };
    let mut notes = Vec::new();
    if g.surface_only {
        notes.push("surface-only product: its currents apply at every depth".to_string());
    }
    if ef.found_by.contains("grid-relative") && g.mapping.is_none() {
        notes.push(
            "x/y components on a grid of 1-D longitudes and latitudes: taken as east/north".into(),
        );
    }
    if times.len() == 1 {
        notes.push("a single time: the field is held constant in time".into());
    }
    if let Some(m) = &g.mapping {
        notes.push(format!(
            "{} grid: positions are mapped onto it{}",
            m.describe(),
            if ef.found_by.contains("grid-relative") && g.mapping.is_none() {
                " and the grid-relative components turned to east/north"
            } else {
                ""
            }
        ));
    }
    let mut depth = g.depth.clone();
    depth.sort_by(|a, b| a.total_cmp(b));
    let mut files: Vec<String> = east.parts.iter().map(|(s, _)| s.path.clone()).collect();
    files.extend(north.parts.iter().map(|(s, _)| s.path.clone()));
    files.sort();
    files.dedup();
    Ok(CurrentsReport {
        files,
        east: ef,
        north: nf,
        dimensions: var.dimensions().iter().map(|d| d.name.clone()).collect(),
        lon_min,
        lon_max,
        lat_min: geo_lat_min,
        lat_max: geo_lat_max,
        // Steps in degrees only where the axes are degrees of longitude and latitude.
        lon_step_deg: regular_step(&g.lon).filter(|_| g.mapping.is_none()),
        lat_step_deg: regular_step(&g.lat).filter(|_| g.mapping.is_none()),
        lon_count: g.lon.len(),
        lat_count: g.lat.len(),
        lon_0_360: g.lon.iter().any(|&l| l > 180.0),
        lat_descending: g.lat_descending,
        depth_levels_m: depth,
        surface_only: g.surface_only,
        time_start: rfc3339(times[0]),
        time_end: rfc3339(*times.last().unwrap_or(&times[0])),
        time_count: times.len(),
        time_step_s: regular_step(&times),
        time_units: time_var
            .and_then(|v| attr_string(v, "units"))
            .unwrap_or_default(),
        calendar: time_var
            .and_then(|v| attr_string(v, "calendar"))
            .unwrap_or_else(|| "standard".into()),
        packing,
        fill_value: attr_f64(var, "_FillValue"),
        missing_value: attr_f64(var, "missing_value"),
        grid_mapping: g.mapping.as_ref().map(|m| m.describe()),
        usable: true,
        notes,
    })
}

/// The part of a product a simulation needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub region: Option<Region>,
    /// Unix seconds.
    pub time: Option<(f64, f64)>,
}

/// What was loaded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadedCurrents {
    pub report: CurrentsReport,
    /// Values the file marks missing (land, below the seabed) among those loaded.
    pub missing_cells: usize,
    /// Values over 50 m/s taken as undeclared fill values.
    pub implausible_cells: usize,
    pub loaded_cells: usize,
    pub loaded_bytes: usize,
}

/// Which indices of an axis to read: contiguous ranges, in file order.
fn selection_for(values: &[f64], window: Option<(f64, f64)>) -> (usize, usize) {
    match window {
        Some((a, b)) => index_range(values, a, b).unwrap_or((0, values.len() - 1)),
        None => (0, values.len() - 1),
    }
}

/// Reads one part's hyperslab into `(t, z, y, x)` order with latitude and depth ascending.
fn read_part(
    src: &Source,
    var: &str,
    g: &VariableGrid,
    t: (usize, usize),
    y: (usize, usize),
    x: (usize, usize),
    out: &mut Vec<f32>,
) -> Result<(), NetcdfError> {
    let mut selections = Vec::new();
    for (role, size) in g.roles.iter().zip(&g.sizes) {
        let (a, b) = match role {
            Some(AxisRole::Time) => t,
            Some(AxisRole::Latitude) => y,
            Some(AxisRole::Longitude) => x,
            _ => (0, size - 1),
        };
        selections.push(NcSliceInfoElem::Slice {
            start: a as u64,
            end: b as u64 + 1,
            step: 1,
        });
    }
    let data = src
        .file
        .read_variable_slice_unpacked_masked(var, &NcSliceInfo { selections })
        .map_err(|e| content(&src.path, format!("cannot read '{var}': {e}")))?;
    let shape = data.shape().to_vec();
    let strides: Vec<usize> = (0..shape.len())
        .map(|i| shape[i + 1..].iter().product())
        .collect();
    let flat = data.as_standard_layout();
    let flat = flat
        .as_slice()
        .ok_or_else(|| content(&src.path, "unexpected memory layout"))?;
    let axis_of = |r: AxisRole| g.roles.iter().position(|x| *x == Some(r));
    let (at, az, ay, ax) = (
        axis_of(AxisRole::Time),
        axis_of(AxisRole::Depth),
        axis_of(AxisRole::Latitude),
        axis_of(AxisRole::Longitude),
    );
    let len = |a: Option<usize>| a.map_or(1, |i| shape[i]);
    let (nt, nz, ny, nx) = (len(at), len(az), len(ay), len(ax));
    let stride = |a: Option<usize>| a.map_or(0, |i| strides[i]);
    let (st, sz, sy, sx) = (stride(at), stride(az), stride(ay), stride(ax));
    out.reserve(nt * nz * ny * nx);
    for it in 0..nt {
        for iz in 0..nz {
            let iz_file = if g.depth_descending { nz - 1 - iz } else { iz };
            for iy in 0..ny {
                let iy_file = if g.lat_descending { ny - 1 - iy } else { iy };
                let row = it * st + iz_file * sz + iy_file * sy;
                for ix in 0..nx {
                    out.push(flat[row + ix * sx] as f32);
                }
            }
        }
    }
    Ok(())
}

/// Opens one or more current files (a time series, or the two components in separate files)
/// and reads the window a simulation needs into a gridded field.
pub fn load_currents(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
    window: Window,
) -> Result<(GridCurrentField, LoadedCurrents), NetcdfError> {
    let sources: Vec<Source> = paths
        .iter()
        .map(|p| Source::open(p))
        .collect::<Result<_, _>>()?;
    let (east, north, ef, nf) = build_series(sources, east_name, north_name)?;
    let report = report(&east, &north, ef, nf)?;
    let g0 = east.parts[0].1.clone();

    // Horizontal window, in file index space. Latitude indices are found on the file's values
    // (either order); longitudes are moved into the file's turn first.
    // A rotated grid's axes are not geographic: read it whole rather than cut it wrongly.
    let window = if g0.mapping.is_some() {
        Window {
            region: None,
            ..window
        }
    } else {
        window
    };
    let lat_range = selection_for(&g0.lat, window.region.map(|r| (r.lat_min, r.lat_max)));
    let lon_first = g0.lon[0].min(*g0.lon.last().unwrap_or(&g0.lon[0]));
    let lon_last = g0.lon.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let lon_range = match window.region {
        Some(r) => {
            let a = into_turn(r.lon_min, lon_first);
            let b = a + (r.lon_max - r.lon_min);
            if b <= lon_last {
                selection_for(&g0.lon, Some((a, b)))
            } else {
                // The region runs across the file's seam: read every longitude.
                (0, g0.lon.len() - 1)
            }
        }
        None => (0, g0.lon.len() - 1),
    };
    let (y0, y1) = lat_range;
    let (x0, x1) = lon_range;
    let mut lat: Vec<f64> = g0.lat[y0..=y1].to_vec();
    if g0.lat_descending {
        lat.reverse();
    }
    let lon: Vec<f64> = g0.lon[x0..=x1].to_vec();
    let mut depth = g0.depth.clone();
    if g0.depth_descending {
        depth.reverse();
    }

    let mut times = Vec::new();
    let mut east_values = Vec::new();
    let mut north_values = Vec::new();
    for (series, values) in [(&east, &mut east_values), (&north, &mut north_values)] {
        let mut series_times = Vec::new();
        for (src, g) in &series.parts {
            let (t0, t1) = match window.time {
                Some((a, b)) => {
                    let last = *g.times.last().unwrap_or(&g.times[0]);
                    if g.times.len() > 1 && (last < a || g.times[0] > b) {
                        // This file is outside the window; keep the nearest time of a file that
                        // borders it so interpolation up to the window's edge has both sides.
                        continue;
                    }
                    selection_for(&g.times, Some((a, b)))
                }
                None => (0, g.times.len() - 1),
            };
            read_part(src, &series.var, g, (t0, t1), (y0, y1), (x0, x1), values)?;
            series_times.extend_from_slice(&g.times[t0..=t1]);
        }
        if series_times.is_empty() {
            // The window misses every file: take the last time (the coverage check reports it).
            let (src, g) = series.parts.last().expect("a series has files");
            let n = g.times.len() - 1;
            read_part(src, &series.var, g, (n, n), (y0, y1), (x0, x1), values)?;
            series_times.push(g.times[n]);
        }
        times = series_times;
    }
    let mut missing_cells = 0;
    let mut implausible_cells = 0;
    for v in east_values.iter_mut().chain(north_values.iter_mut()) {
        if v.is_nan() {
            missing_cells += 1;
        } else if v.abs() > 50.0 {
            *v = f32::NAN;
            implausible_cells += 1;
        }
    }
    let loaded_cells = east_values.len();
    let axis = |name: &'static str, v: Vec<f64>, path: &str| {
        Axis::new(name, v).map_err(|e| content(path, e.to_string()))
    };
    let path = east.parts[0].0.path.clone();
    let field = GridCurrentField::new(
        axis("time", times, &path)?,
        axis("depth", depth, &path)?,
        axis("latitude", lat, &path)?,
        axis("longitude", lon, &path)?,
        east_values,
        north_values,
    )
    .map_err(|e| content(&path, e.to_string()))?;
    let field = match &g0.mapping {
        // Projected x is metres, not a longitude: no wrap there.
        Some(m @ crate::env::projection::GridMapping::Projected(_)) => {
            field.with_grid_mapping(m.clone(), report.east.found_by.contains("grid-relative"))
        }
        Some(m) => field
            .with_longitude_wrap()
            .with_grid_mapping(m.clone(), report.east.found_by.contains("grid-relative")),
        None => field.with_longitude_wrap(),
    };
    let field = field.with_label(format!(
        "{} ({}/{}{})",
        report
            .files
            .iter()
            .map(|f| f.rsplit('/').next().unwrap_or(f))
            .collect::<Vec<_>>()
            .join(", "),
        report.east.name,
        report.north.name,
        if report.surface_only {
            ", surface-only: applied at every depth"
        } else {
            ""
        }
    ));
    Ok((
        field,
        LoadedCurrents {
            report,
            missing_cells,
            implausible_cells,
            loaded_cells,
            loaded_bytes: loaded_cells * 8,
        },
    ))
}

/// Opens files and reports what they hold, reading no velocity data.
pub fn inspect_currents(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<CurrentsReport, NetcdfError> {
    let sources: Vec<Source> = paths
        .iter()
        .map(|p| Source::open(p))
        .collect::<Result<_, _>>()?;
    let (east, north, ef, nf) = build_series(sources, east_name, north_name)?;
    report(&east, &north, ef, nf)
}
