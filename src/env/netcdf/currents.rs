//! Current products: finding the eastward and northward components ([`variables`]), checking a
//! series of files forms one grid ([`series`]), and reading the part a mission needs into a
//! [`GridCurrentField`] (this file).

mod series;
pub mod variables;

use super::{AxisRole, NetcdfError, Region, Source, content, index_range, into_turn};
use crate::env::grid::Axis;
use crate::env::grid::currents::GridCurrentField;
use crate::geo::extent::Extent;
use netcdf_reader::types::{NcSliceInfo, NcSliceInfoElem};
use serde::Serialize;
use series::{build_series, report};
use std::path::PathBuf;
use variables::{FoundVariable, VariableGrid};

/// What glidepath understood of a current product.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurrentsReport {
    pub files: Vec<String>,
    pub east: FoundVariable,
    pub north: FoundVariable,
    /// Dimension order of the components in the file.
    pub dimensions: Vec<String>,
    /// Western and eastern edges in −180..180 (the eastern one west of the western one across
    /// the antimeridian), and the latitudes: `lon_min`, `lon_max`, `lat_min`, `lat_max` in JSON.
    #[serde(flatten)]
    pub extent: Extent,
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
    /// "regular latitude/longitude", "rotated pole", "projected" or "curvilinear (2-D
    /// latitude/longitude)".
    pub grid_type: String,
    /// "none", or "Arakawa C" when u and v are on their own points.
    pub staggering: String,
    /// "z-levels", "ROMS s-levels, Vtransform 2 …", "none (surface only)", …
    pub vertical_coordinate: String,
    /// The shallowest and deepest level node over the area (m, positive down), over all times
    /// for levels that move with the free surface.
    pub level_depth_min_m: Option<f64>,
    pub level_depth_max_m: Option<f64>,
    /// The variables that give the nodes' positions, on a model's own grid.
    pub coordinates: Option<String>,
    /// A projected or rotated grid against the file's own 2-D latitude/longitude.
    pub coordinate_check: Option<String>,
    /// Whether a simulation can run on it, and if not why.
    pub usable: bool,
    pub notes: Vec<String>,
}

impl CurrentsReport {
    /// The files' names without their folders, for labels.
    pub fn file_names(&self) -> String {
        self.files
            .iter()
            .map(|f| f.rsplit('/').next().unwrap_or(f))
            .collect::<Vec<_>>()
            .join(", ")
    }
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
        report.file_names(),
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
