//! A component's place on a model grid: which of its dimensions are time, level, j and i, its
//! 2-D latitude and longitude (named by its `coordinates` attribute, by ROMS's `lat_u`-style
//! names, by NEMO's `nav_lat`, or derived from the ROMS rho points half a cell away), its land
//! mask, and reading hyperslabs of it.

use super::super::{
    AxisRole, NetcdfError, Source, attr_string, axis_role, content, read_time_axis,
};
use netcdf_reader::types::{NcSliceInfo, NcSliceInfoElem};

/// What each dimension of a component is.
#[derive(Debug, Clone)]
pub(crate) struct ComponentDims {
    pub names: Vec<String>,
    pub sizes: Vec<usize>,
    pub time: Option<usize>,
    pub level: Option<usize>,
    /// The grid's j (rows) and i (columns) dimensions: the last two that are neither.
    pub j: usize,
    pub i: usize,
}

impl ComponentDims {
    pub fn ny(&self) -> usize {
        self.sizes[self.j]
    }

    pub fn nx(&self) -> usize {
        self.sizes[self.i]
    }

    pub fn levels(&self) -> usize {
        self.level.map_or(1, |d| self.sizes[d])
    }

    pub fn level_name(&self) -> Option<&str> {
        self.level.map(|d| self.names[d].as_str())
    }
}

/// Whether a dimension is a ROMS s-coordinate.
pub(crate) fn is_s_level(src: &Source, dim: &str) -> bool {
    let standard = src
        .file
        .variable(dim)
        .ok()
        .and_then(|v| attr_string(v, "standard_name"))
        .unwrap_or_default();
    matches!(dim, "s_rho" | "s_w") || standard.starts_with("ocean_s_coordinate")
}

/// The roles of a component's dimensions; an error when it has not two horizontal ones.
pub(crate) fn component_dims(src: &Source, var: &str) -> Result<ComponentDims, NetcdfError> {
    let v = src.variable(var)?;
    let mut dims = ComponentDims {
        names: v.dimensions().iter().map(|d| d.name.clone()).collect(),
        sizes: v.dimensions().iter().map(|d| d.size as usize).collect(),
        time: None,
        level: None,
        j: 0,
        i: 0,
    };
    let mut horizontal = Vec::new();
    for (k, name) in dims.names.iter().enumerate() {
        if dims.sizes[k] == 0 {
            return Err(content(
                &src.path,
                format!("'{var}' has an empty dimension '{name}': no data"),
            ));
        }
        if is_s_level(src, name) {
            dims.level = Some(k);
            continue;
        }
        match axis_role(src, name) {
            Some(AxisRole::Time) => dims.time = Some(k),
            Some(AxisRole::Depth) => dims.level = Some(k),
            _ => horizontal.push(k),
        }
    }
    // Extra dimensions of size 1 (a lone level without a coordinate) are not horizontal.
    let wide: Vec<usize> = horizontal
        .iter()
        .copied()
        .filter(|&k| dims.sizes[k] > 1)
        .collect();
    match wide.as_slice() {
        [j, i] => (dims.j, dims.i) = (*j, *i),
        _ => {
            return Err(content(
                &src.path,
                format!(
                    "'{var}' (dimensions {}) has not two horizontal dimensions",
                    dims.names.join(", ")
                ),
            ));
        }
    }
    Ok(dims)
}

/// Whether a variable is a latitude (`north`) or longitude: by standard name, units, or the
/// names ocean models use (`lat*`, `nav_lat`, NEMO's `gphi*`; `lon*`, `nav_lon`, `glam*`).
fn is_position(src: &Source, name: &str, north: bool) -> bool {
    let Ok(v) = src.file.variable(name) else {
        return false;
    };
    let standard = attr_string(v, "standard_name").unwrap_or_default();
    let units = attr_string(v, "units")
        .unwrap_or_default()
        .to_ascii_lowercase();
    let (word, unit, prefixes) = if north {
        (
            "latitude",
            ["degree_n", "degrees_n"],
            ["lat", "nav_lat", "gphi"],
        )
    } else {
        (
            "longitude",
            ["degree_e", "degrees_e"],
            ["lon", "nav_lon", "glam"],
        )
    };
    standard == word
        || unit.iter().any(|u| units.starts_with(u))
        || prefixes.iter().any(|p| name.starts_with(p))
}

fn is_lat(src: &Source, name: &str) -> bool {
    is_position(src, name, true)
}

fn is_lon(src: &Source, name: &str) -> bool {
    is_position(src, name, false)
}

/// A 2-D variable on exactly the component's horizontal dimensions (leading size-1 dimensions
/// allowed, as NEMO's `nav_lat(1, y, x)` or a time-stamped mask).
fn on_horizontal(src: &Source, name: &str, dims: &ComponentDims) -> bool {
    let Ok(v) = src.file.variable(name) else {
        return false;
    };
    let d: Vec<(&str, u64)> = v
        .dimensions()
        .iter()
        .map(|d| (d.name.as_str(), d.size))
        .filter(|(_, s)| *s > 1)
        .collect();
    d == [
        (dims.names[dims.j].as_str(), dims.ny() as u64),
        (dims.names[dims.i].as_str(), dims.nx() as u64),
    ]
}

/// Where the component's 2-D coordinates come from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Coordinates {
    /// Variables on the component's own points.
    Variables { lat: String, lon: String },
    /// Half a cell from ROMS's rho points: the means of neighbouring rho positions along
    /// i (`along_i`, u points) or j (v points).
    FromRho { along_i: bool },
}

/// The component's 2-D latitude and longitude, `None` when it has none (a regular grid).
pub(crate) fn find_coordinates(
    src: &Source,
    var: &str,
    dims: &ComponentDims,
) -> Result<Option<Coordinates>, NetcdfError> {
    let v = src.variable(var)?;
    let mut candidates: Vec<String> = attr_string(v, "coordinates")
        .unwrap_or_default()
        .split_whitespace()
        .map(str::to_string)
        .collect();
    let (jd, id) = (&dims.names[dims.j], &dims.names[dims.i]);
    // ROMS names its coordinates after the points' dimensions (eta_u → lat_u).
    if let Some(point) = jd.strip_prefix("eta_") {
        candidates.push(format!("lat_{point}"));
        candidates.push(format!("lon_{point}"));
    }
    candidates.extend(
        ["nav_lat", "nav_lon", "latitude", "longitude", "lat", "lon"]
            .iter()
            .map(|s| s.to_string()),
    );
    for other in src.variables()? {
        if other.ndim() >= 2 {
            candidates.push(other.name().to_string());
        }
    }
    let lat = candidates
        .iter()
        .find(|n| on_horizontal(src, n, dims) && is_lat(src, n) && !is_lon(src, n));
    let lon = candidates
        .iter()
        .find(|n| on_horizontal(src, n, dims) && is_lon(src, n) && !is_lat(src, n));
    if let (Some(lat), Some(lon)) = (lat, lon) {
        return Ok(Some(Coordinates::Variables {
            lat: lat.clone(),
            lon: lon.clone(),
        }));
    }
    // ROMS without u/v positions: derived from rho's.
    if src.file.variable("lat_rho").is_ok() && src.file.variable("lon_rho").is_ok() {
        if let Some(rho) = rho_dims(src) {
            if jd.as_str() == rho.0.0 && dims.nx() + 1 == rho.1.1 {
                return Ok(Some(Coordinates::FromRho { along_i: true }));
            }
            if id.as_str() == rho.1.0 && dims.ny() + 1 == rho.0.1 {
                return Ok(Some(Coordinates::FromRho { along_i: false }));
            }
            if dims.ny() + 1 == rho.0.1 && dims.nx() == rho.1.1 {
                return Ok(Some(Coordinates::FromRho { along_i: false }));
            }
            if dims.ny() == rho.0.1 && dims.nx() + 1 == rho.1.1 {
                return Ok(Some(Coordinates::FromRho { along_i: true }));
            }
        }
    }
    Ok(None)
}

/// The (j, i) dimensions of ROMS's `lat_rho`: names and sizes.
pub(crate) fn rho_dims(src: &Source) -> Option<((String, usize), (String, usize))> {
    let v = src.file.variable("lat_rho").ok()?;
    let d: Vec<(String, usize)> = v
        .dimensions()
        .iter()
        .filter(|d| d.size > 1)
        .map(|d| (d.name.clone(), d.size as usize))
        .collect();
    match d.as_slice() {
        [j, i] => Some((j.clone(), i.clone())),
        _ => None,
    }
}

/// An index box of the horizontal grid, inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct IndexBox {
    pub j: (usize, usize),
    pub i: (usize, usize),
}

impl IndexBox {
    pub fn ny(&self) -> usize {
        self.j.1 - self.j.0 + 1
    }

    pub fn nx(&self) -> usize {
        self.i.1 - self.i.0 + 1
    }

    /// This box on a grid of `ny × nx` (a staggered grid one smaller), clipped.
    pub fn clipped(&self, ny: usize, nx: usize) -> IndexBox {
        IndexBox {
            j: (self.j.0.min(ny - 1), self.j.1.min(ny - 1)),
            i: (self.i.0.min(nx - 1), self.i.1.min(nx - 1)),
        }
    }
}

/// Reads a variable's hyperslab, `ranges` per dimension (inclusive), in file order, unpacked,
/// fill values as NaN.
pub(crate) fn read_slab(
    src: &Source,
    var: &str,
    ranges: &[(usize, usize)],
) -> Result<Vec<f64>, NetcdfError> {
    let selections = ranges
        .iter()
        .map(|&(a, b)| NcSliceInfoElem::Slice {
            start: a as u64,
            end: b as u64 + 1,
            step: 1,
        })
        .collect();
    let data = src
        .file
        .read_variable_slice_unpacked_masked(var, &NcSliceInfo { selections })
        .map_err(|e| content(&src.path, format!("cannot read '{var}': {e}")))?;
    let flat = data.as_standard_layout();
    Ok(flat.iter().copied().collect())
}

/// A 2-D field on the horizontal dimensions `(jd, id)` over a box, `[j][i]`; leading size-1
/// dimensions are read at 0, and a dimension named like the time is read at `time_index`.
pub(crate) fn read_horizontal(
    src: &Source,
    var: &str,
    box_: IndexBox,
    time_index: usize,
) -> Result<Vec<f64>, NetcdfError> {
    let v = src.variable(var)?;
    let dims: Vec<(String, usize)> = v
        .dimensions()
        .iter()
        .map(|d| (d.name.clone(), d.size as usize))
        .collect();
    let wide: Vec<usize> = (0..dims.len()).filter(|&k| dims[k].1 > 1).collect();
    let ranges: Vec<(usize, usize)> = dims
        .iter()
        .enumerate()
        .map(|(k, (name, size))| {
            if Some(&k) == wide.last() {
                box_.i
            } else if wide.len() >= 2 && k == wide[wide.len() - 2] {
                box_.j
            } else if axis_role(src, name) == Some(AxisRole::Time) {
                let t = time_index.min(size - 1);
                (t, t)
            } else {
                (0, 0)
            }
        })
        .collect();
    if wide.len() < 2 {
        return Err(content(
            &src.path,
            format!("'{var}' is not a 2-D field of the grid"),
        ));
    }
    read_slab(src, var, &ranges)
}

/// The component's node positions over a box, `[j][i]` (lat, lon), degrees.
pub(crate) fn read_positions(
    src: &Source,
    coords: &Coordinates,
    box_: IndexBox,
) -> Result<(Vec<f64>, Vec<f64>), NetcdfError> {
    match coords {
        Coordinates::Variables { lat, lon } => Ok((
            read_horizontal(src, lat, box_, 0)?,
            read_horizontal(src, lon, box_, 0)?,
        )),
        Coordinates::FromRho { along_i } => {
            let lat = half_cell(src, "lat_rho", box_, *along_i, 0)?;
            let lon = half_cell_lon(src, box_, *along_i)?;
            Ok((lat, lon))
        }
    }
}

/// A rho-point field moved half a cell along i (u points) or j (v points): the mean of the two
/// neighbours, over a box of the staggered grid.
pub(crate) fn half_cell(
    src: &Source,
    rho_var: &str,
    box_: IndexBox,
    along_i: bool,
    time_index: usize,
) -> Result<Vec<f64>, NetcdfError> {
    half_cell_with(src, rho_var, box_, along_i, time_index, |a, b| {
        0.5 * (a + b)
    })
}

/// Longitudes half a cell on, averaged on the circle.
fn half_cell_lon(src: &Source, box_: IndexBox, along_i: bool) -> Result<Vec<f64>, NetcdfError> {
    half_cell_with(src, "lon_rho", box_, along_i, 0, |a, b| {
        a + 0.5 * crate::geo::wrap_lon_deg(b - a)
    })
}

/// Each node of the staggered box from its two rho neighbours, by `mean`.
fn half_cell_with(
    src: &Source,
    rho_var: &str,
    box_: IndexBox,
    along_i: bool,
    time_index: usize,
    mean: impl Fn(f64, f64) -> f64,
) -> Result<Vec<f64>, NetcdfError> {
    let wide = if along_i {
        IndexBox {
            i: (box_.i.0, box_.i.1 + 1),
            ..box_
        }
    } else {
        IndexBox {
            j: (box_.j.0, box_.j.1 + 1),
            ..box_
        }
    };
    let rho = read_horizontal(src, rho_var, wide, time_index)?;
    let (ny, nx, wnx) = (box_.ny(), box_.nx(), wide.nx());
    let mut out = Vec::with_capacity(ny * nx);
    for j in 0..ny {
        for i in 0..nx {
            let a = rho[j * wnx + i];
            let b = if along_i {
                rho[j * wnx + i + 1]
            } else {
                rho[(j + 1) * wnx + i]
            };
            out.push(mean(a, b));
        }
    }
    Ok(out)
}

/// The land mask on the component's points (`mask_u` for u, ...): a 2-D variable on its
/// dimensions named `mask*` or with `flag_meanings` of land and water. `None` without one.
pub(crate) fn find_mask(src: &Source, dims: &ComponentDims) -> Result<Option<String>, NetcdfError> {
    Ok(src
        .variables()?
        .iter()
        .map(|v| v.name().to_string())
        .find(|n| {
            (n.starts_with("mask") || n.ends_with("mask") || n == "tmask")
                && on_horizontal(src, n, dims)
        }))
}

/// The times of a component, Unix seconds (one time 0 without a time dimension).
pub(crate) fn times(src: &Source, dims: &ComponentDims) -> Result<Vec<f64>, NetcdfError> {
    match dims.time {
        Some(k) => read_time_axis(src, &dims.names[k]),
        None => Ok(vec![0.0]),
    }
}
