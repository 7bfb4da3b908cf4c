//! Ocean-model output on the model's own grid: 2-D latitude/longitude (CF `coordinates`,
//! NEMO `nav_lat`/`nav_lon`, ROMS `lat_rho`/`lat_u`/`lat_v`), staggered C-grid components,
//! ROMS s-levels, NEMO cell depths and thicknesses, land masks. Read into a
//! [`CurvilinearCurrentField`] over the part of the grid and the times a mission needs.
//!
//! A projected or rotated grid that also carries 2-D latitude/longitude is checked against
//! them ([`agreement`]): when its projection puts the nodes within a tenth of a cell of the
//! file's own positions it is read as a regular grid in its projection; otherwise the file's
//! positions are authoritative and it is read here, and `data inspect` says by how much they
//! disagreed.

pub(crate) mod agreement;
mod coords;
mod report;
mod vertical;

use super::currents::{LoadedCurrents, Window};
use super::{NetcdfError, Region, Source, attr_string, content, into_turn};
use crate::env::grid::Axis;
use crate::env::grid::curvilinear::{
    ComponentAxes, CurvilinearCurrentField, CurvilinearGrid, StaggeredComponent,
};
use coords::{ComponentDims, Coordinates, IndexBox};
use std::path::PathBuf;
use std::sync::Arc;
use vertical::VerticalKind;

pub use report::inspect_curvilinear;

/// How glidepath reads a current component's grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Layout {
    /// 1-D latitude/longitude (or projected x/y agreeing with the file's own positions).
    Regular,
    /// 2-D positions: the model's own grid.
    Curvilinear,
}

/// Whether a component is on a grid with 2-D positions to be read as such.
pub(crate) fn layout(src: &Source, var: &str) -> Layout {
    let Ok(dims) = coords::component_dims(src, var) else {
        return Layout::Regular;
    };
    let Ok(Some(coordinates)) = coords::find_coordinates(src, var, &dims) else {
        return Layout::Regular;
    };
    let one_d = |k: usize| {
        src.file
            .variable(&dims.names[k])
            .is_ok_and(|v| v.ndim() == 1)
    };
    if !(one_d(dims.j) && one_d(dims.i)) {
        return Layout::Curvilinear;
    }
    // 1-D axes and 2-D positions: the axes are latitude/longitude, or projected or rotated
    // coordinates whose mapping must agree with the positions.
    match agreement::check(src, var, &dims, &coordinates) {
        Some(a) if !a.agrees() => Layout::Curvilinear,
        _ => Layout::Regular,
    }
}

/// One component: its files in time order, with their dimensions.
struct Component {
    var: String,
    parts: Vec<(Source, ComponentDims, Vec<f64>)>,
    coordinates: Coordinates,
    vertical: VerticalKind,
}

impl Component {
    fn first(&self) -> (&Source, &ComponentDims) {
        (&self.parts[0].0, &self.parts[0].1)
    }
}

/// Groups the files into the two components, each sorted by time.
fn components(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<
    (
        Component,
        Component,
        super::currents::variables::FoundVariable,
        super::currents::variables::FoundVariable,
    ),
    NetcdfError,
> {
    let mut found: [Option<(String, super::currents::variables::FoundVariable)>; 2] = [None, None];
    let mut parts: [Vec<(Source, ComponentDims, Vec<f64>)>; 2] = [Vec::new(), Vec::new()];
    for path in paths {
        let (e, n) = super::currents::variables::find_velocity_variables(
            &Source::open(path)?,
            east_name,
            north_name,
        )?;
        for (slot, f) in [(0, e), (1, n)] {
            let Some(f) = f else { continue };
            let src = Source::open(path)?;
            let dims = coords::component_dims(&src, &f.name)?;
            let times = coords::times(&src, &dims)?;
            parts[slot].push((src, dims, times));
            if found[slot].is_none() {
                found[slot] = Some((f.name.clone(), f));
            }
        }
    }
    let mut out = Vec::new();
    for (slot, mut p) in parts.into_iter().enumerate() {
        let Some((var, f)) = found[slot].take() else {
            return Err(NetcdfError::Inconsistent {
                message: format!(
                    "no file holds the {} component; give the files of both components",
                    if slot == 0 {
                        "eastward (u)"
                    } else {
                        "northward (v)"
                    }
                ),
            });
        };
        p.sort_by(|a, b| a.2[0].total_cmp(&b.2[0]));
        for w in p.windows(2) {
            if w[1].1.sizes != w[0].1.sizes {
                return Err(NetcdfError::Inconsistent {
                    message: format!(
                        "{} and {} are not on the same grid: '{var}' has dimensions {:?} and {:?}",
                        w[0].0.path, w[1].0.path, w[0].1.sizes, w[1].1.sizes
                    ),
                });
            }
            if w[1].2[0] <= *w[0].2.last().unwrap_or(&f64::NEG_INFINITY) {
                return Err(NetcdfError::Inconsistent {
                    message: format!("{} and {} overlap in time", w[0].0.path, w[1].0.path),
                });
            }
        }
        let (src, dims) = (&p[0].0, &p[0].1);
        let coordinates = coords::find_coordinates(src, &var, dims)?.ok_or_else(|| {
            content(
                &src.path,
                format!("'{var}' has no 2-D latitude/longitude to place its nodes"),
            )
        })?;
        let vertical = vertical::vertical_kind(src, dims)?;
        out.push((
            Component {
                var,
                parts: p,
                coordinates,
                vertical,
            },
            f,
        ));
    }
    let (north, nf) = out.pop().expect("two components");
    let (east, ef) = out.pop().expect("two components");
    let (te, tn): (Vec<f64>, Vec<f64>) = (
        east.parts
            .iter()
            .flat_map(|p| p.2.iter().copied())
            .collect(),
        north
            .parts
            .iter()
            .flat_map(|p| p.2.iter().copied())
            .collect(),
    );
    if te != tn {
        return Err(NetcdfError::Inconsistent {
            message: "the eastward and northward components do not have the same times".into(),
        });
    }
    Ok((east, north, ef, nf))
}

/// The index box of the nodes inside a region, two nodes wider each way; the whole grid
/// without a region or when no node falls in it.
fn region_box(lat: &[f64], lon: &[f64], ny: usize, nx: usize, region: Option<Region>) -> IndexBox {
    let whole = IndexBox {
        j: (0, ny - 1),
        i: (0, nx - 1),
    };
    let Some(r) = region else { return whole };
    let (mut j0, mut j1, mut i0, mut i1) = (usize::MAX, 0, usize::MAX, 0);
    for j in 0..ny {
        for i in 0..nx {
            let (a, o) = (lat[j * nx + i], lon[j * nx + i]);
            if !(a.is_finite() && o.is_finite()) || a < r.lat_min || a > r.lat_max {
                continue;
            }
            if into_turn(o, r.lon_min) > r.lon_max {
                continue;
            }
            (j0, j1, i0, i1) = (j0.min(j), j1.max(j), i0.min(i), i1.max(i));
        }
    }
    if j0 == usize::MAX {
        return whole;
    }
    IndexBox {
        j: (j0.saturating_sub(2), (j1 + 2).min(ny - 1)),
        i: (i0.saturating_sub(2), (i1 + 2).min(nx - 1)),
    }
}

/// The global time indices to read: a window's, one time beyond each side.
fn time_range(times: &[f64], window: Option<(f64, f64)>) -> (usize, usize) {
    match window {
        Some((a, b)) => super::index_range(times, a, b).unwrap_or((0, times.len() - 1)),
        None => (0, times.len() - 1),
    }
}

/// Reads one component's values over a box and global time range into `[t][k][node]`,
/// shallowest level first, masked cells NaN.
fn read_values(
    c: &Component,
    box_: IndexBox,
    range: (usize, usize),
    reversed: bool,
) -> Result<(Vec<f32>, usize, usize), NetcdfError> {
    let (src0, dims0) = c.first();
    let levels = dims0.levels();
    let nodes = box_.ny() * box_.nx();
    let mut out = Vec::new();
    let mut global = 0;
    let (mut masked, mut implausible) = (0, 0);
    let mask = match coords::find_mask(src0, dims0)? {
        Some(m) => Some(coords::read_horizontal(src0, &m, box_, 0)?),
        None => None,
    };
    for (src, dims, times) in &c.parts {
        let (first, last) = (global, global + times.len() - 1);
        global += times.len();
        if last < range.0 || first > range.1 {
            continue;
        }
        let (t0, t1) = (range.0.max(first) - first, range.1.min(last) - first);
        let ranges: Vec<(usize, usize)> = (0..dims.names.len())
            .map(|k| {
                if Some(k) == dims.time {
                    (t0, t1)
                } else if k == dims.j {
                    box_.j
                } else if k == dims.i {
                    box_.i
                } else if Some(k) == dims.level {
                    (0, levels - 1)
                } else {
                    (0, 0)
                }
            })
            .collect();
        let flat = coords::read_slab(src, &c.var, &ranges)?;
        let shape: Vec<usize> = ranges.iter().map(|r| r.1 - r.0 + 1).collect();
        let strides: Vec<usize> = (0..shape.len())
            .map(|k| shape[k + 1..].iter().product())
            .collect();
        let stride = |d: Option<usize>| d.map_or(0, |k| strides[k]);
        let (st, sz, sy, sx) = (
            stride(dims.time),
            stride(dims.level),
            strides[dims.j],
            strides[dims.i],
        );
        for t in 0..=(t1 - t0) {
            for k in 0..levels {
                let kf = if reversed { levels - 1 - k } else { k };
                for j in 0..box_.ny() {
                    for i in 0..box_.nx() {
                        let n = j * box_.nx() + i;
                        let mut v = flat[t * st + kf * sz + j * sy + i * sx] as f32;
                        if mask.as_ref().is_some_and(|m| m[n] == 0.0 || m[n].is_nan()) {
                            v = f32::NAN;
                        }
                        if v.is_nan() {
                            masked += 1;
                        } else if v.abs() > 50.0 {
                            v = f32::NAN;
                            implausible += 1;
                        }
                        out.push(v);
                    }
                }
            }
        }
    }
    debug_assert_eq!(out.len() % (levels * nodes).max(1), 0);
    Ok((out, masked, implausible))
}

/// The components' axes: east/north by their standard names, otherwise along the grid's
/// lines, turned by the file's `angle` or the grid's own orientation.
fn component_axes(
    east: &Component,
    found_by: &str,
    grid: &CurvilinearGrid,
    box_: IndexBox,
) -> Result<(ComponentAxes, String), NetcdfError> {
    let (src, dims) = east.first();
    let standard = src
        .variable(&east.var)
        .ok()
        .and_then(|v| attr_string(v, "standard_name"))
        .unwrap_or_default();
    if standard.starts_with("eastward") || found_by.contains("standard_name eastward") {
        return Ok((ComponentAxes::EastNorth, "eastward/northward".into()));
    }
    if src.file.variable("angle").is_ok() {
        let angle = match &east.coordinates {
            Coordinates::FromRho { along_i } => coords::half_cell(src, "angle", box_, *along_i, 0)?,
            Coordinates::Variables { .. } => match coords::rho_dims(src) {
                Some((rj, ri)) if dims.ny() == rj.1 && dims.nx() + 1 == ri.1 => {
                    coords::half_cell(src, "angle", box_, true, 0)?
                }
                Some((rj, ri)) if dims.ny() + 1 == rj.1 && dims.nx() == ri.1 => {
                    coords::half_cell(src, "angle", box_, false, 0)?
                }
                _ => coords::read_horizontal(src, "angle", box_, 0)?,
            },
        };
        let units = src
            .variable("angle")
            .ok()
            .and_then(|v| attr_string(v, "units"))
            .unwrap_or_default();
        let to_rad = if units.starts_with("deg") {
            1f64.to_radians()
        } else {
            1.0
        };
        let angle = angle
            .iter()
            .map(|a| if a.is_finite() { a * to_rad } else { 0.0 })
            .collect();
        return Ok((
            ComponentAxes::GridRelative { angle_rad: angle },
            "along the grid's lines, turned to east/north by the file's 'angle'".into(),
        ));
    }
    Ok((
        ComponentAxes::GridRelative {
            angle_rad: grid.i_axis_angle_rad(),
        },
        "along the grid's lines, turned to east/north by the grid's own orientation".into(),
    ))
}

/// Reads the part of a model-grid product a simulation needs.
pub fn load_curvilinear(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
    window: Window,
) -> Result<(CurvilinearCurrentField, LoadedCurrents), NetcdfError> {
    let (east, north, ef, nf) = components(paths, east_name, north_name)?;
    let found_by = ef.found_by.clone();
    let report = report::report_on(&east, &north, ef, nf)?;
    let (src, dims) = east.first();
    let whole = IndexBox {
        j: (0, dims.ny() - 1),
        i: (0, dims.nx() - 1),
    };
    let (lat, lon) = coords::read_positions(src, &east.coordinates, whole)?;
    let box_ = region_box(&lat, &lon, dims.ny(), dims.nx(), window.region);
    let times: Vec<f64> = east
        .parts
        .iter()
        .flat_map(|p| p.2.iter().copied())
        .collect();
    let range = time_range(&times, window.time);
    let mut grids: Vec<(Vec<f64>, Vec<f64>, Arc<CurvilinearGrid>)> = Vec::new();
    let mut built = Vec::new();
    let (mut masked, mut implausible, mut cells) = (0, 0, 0);
    for c in [&east, &north] {
        let (src, dims) = c.first();
        // A staggered component may have a row or column more than u: taken with it.
        let b = IndexBox {
            j: (box_.j.0, box_.j.1 + 1),
            i: (box_.i.0, box_.i.1 + 1),
        }
        .clipped(dims.ny(), dims.nx());
        let (lat, lon) = coords::read_positions(src, &c.coordinates, b)?;
        // Collocated components share one grid, so a sample locates once.
        let grid = match grids.iter().find(|g| g.0 == lat && g.1 == lon) {
            Some(g) => g.2.clone(),
            None => {
                let g = Arc::new(
                    CurvilinearGrid::new(b.ny(), b.nx(), lat.clone(), lon.clone())
                        .map_err(|e| content(&src.path, format!("'{}': {e}", c.var)))?,
                );
                grids.push((lat, lon, g.clone()));
                g
            }
        };
        let (levels, reversed) = vertical::read_levels(src, dims, &c.vertical, b, range)?;
        let (values, m, imp) = read_values(c, b, range, reversed)?;
        (masked, implausible, cells) = (masked + m, implausible + imp, cells + values.len());
        let component = StaggeredComponent::new(grid, levels, range.1 - range.0 + 1, values)
            .map_err(|e| content(&src.path, format!("'{}': {e}", c.var)))?;
        built.push((component, b));
    }
    let (v, _) = built.pop().expect("two components");
    let (u, ub) = built.pop().expect("two components");
    let (axes, _) = component_axes(&east, &found_by, u.grid(), ub)?;
    let time = Axis::new("time", times[range.0..=range.1].to_vec())
        .map_err(|e| content(&src.path, e.to_string()))?;
    let field = CurvilinearCurrentField::new(time, u, v, axes)
        .map_err(|e| content(&src.path, e.to_string()))?
        .with_label(format!(
            "{} ({}/{}, {} grid, {})",
            report.file_names(),
            report.east.name,
            report.north.name,
            report.grid_type,
            report.vertical_coordinate
        ));
    Ok((
        field,
        LoadedCurrents {
            report,
            missing_cells: masked,
            implausible_cells: implausible,
            loaded_cells: cells / 2,
            loaded_bytes: cells * 4,
        },
    ))
}
