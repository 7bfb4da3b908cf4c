//! The part of a remote gridded dataset a mission needs, as one request URL: the region of
//! the plan's points grown by a margin, depths from the surface to the deepest dive, and the
//! mission's time window with a day either side, so that interpolation has nodes on both sides
//! of every place and time the glider may reach.
//!
//! Two protocols, both planned from the dataset's own DAP2 description (the DDS for the
//! dimensions and their order, the DAS for their roles and the time units, the coordinates as
//! ASCII) and both answered as NetCDF:
//!
//! - ERDDAP griddap: `DATASET.nc?uo[(t0):1:(t1)][(z0):1:(z1)][(y0):1:(y1)][(x0):1:(x1)],...`,
//!   value constraints in the dataset's order of each axis (north first when latitudes
//!   descend), times as ISO 8601;
//! - OPeNDAP (Hyrax's NetCDF answer): `URL.nc?uo[t0:1:t1][z0:1:z1][y0:1:y1][x0:1:x1],...`,
//!   index constraints.
//!
//! Either way the range runs from the node before the window to the node after it; dimensions
//! of no known role are taken whole. Longitudes are matched in the dataset's turn (−180..180
//! or 0..360); a region across the seam of a global dataset takes every longitude, and says so.
//! Pure: the caller fetches the three answers and the subset.

mod dap;
mod ranges;

pub use dap::{Das, DdsArray, parse_ascii, parse_das, parse_dds};

use ranges::{Range, deg, depth_range, lon_range, node_values, time_range, window_range};

use crate::env::spec::coverage::MissionWindow;
use crate::geo::extent::LonLatBox;
use std::collections::BTreeMap;

const DAY_S: f64 = 86_400.0;

/// ERDDAP's time axes are always in these units.
const ERDDAP_TIME_UNITS: &str = "seconds since 1970-01-01T00:00:00Z";

/// Why a subset cannot be planned, saying what the dataset has.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SubsetError(pub String);

/// The server's protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    Erddap,
    Opendap,
}

impl Protocol {
    pub const NAMES: &'static [&'static str] = &["erddap", "opendap"];

    /// ERDDAP for a `/griddap/` URL, OPeNDAP otherwise.
    pub fn guess(dataset_url: &str) -> Protocol {
        if dataset_url.contains("/griddap/") {
            Protocol::Erddap
        } else {
            Protocol::Opendap
        }
    }
}

impl std::str::FromStr for Protocol {
    type Err = SubsetError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "erddap" | "griddap" => Ok(Protocol::Erddap),
            "opendap" | "dap" | "dap2" => Ok(Protocol::Opendap),
            _ => Err(SubsetError(format!(
                "unknown protocol `{s}`: use erddap or opendap"
            ))),
        }
    }
}

/// Where and when a mission needs data, and which variables (empty: the current components,
/// found in the dataset).
#[derive(Debug, Clone, PartialEq)]
pub struct SubsetRequest {
    pub region: LonLatBox,
    /// Shallowest and deepest, m, positive down.
    pub depth_m: (f64, f64),
    /// First and last time, Unix seconds.
    pub time_s: (f64, f64),
    pub variables: Vec<String>,
}

impl SubsetRequest {
    /// The request around a mission: its points grown by `margin_deg`, 0 to `deepest_m`, and
    /// a day before its start to a day after its longest end.
    pub fn around(
        window: &MissionWindow,
        margin_deg: f64,
        deepest_m: f64,
        variables: Vec<String>,
    ) -> Result<SubsetRequest, SubsetError> {
        if !(margin_deg.is_finite() && margin_deg >= 0.0) {
            return Err(SubsetError(format!(
                "the margin must be 0 or more degrees, got {margin_deg}"
            )));
        }
        if !(deepest_m.is_finite() && deepest_m >= 0.0) {
            return Err(SubsetError(format!(
                "the deepest dive must be 0 m or more, got {deepest_m}"
            )));
        }
        let plan = window
            .lon_lat_box()
            .ok_or_else(|| SubsetError("the plan has no waypoints to fetch data around".into()))?;
        let west = plan.lon_west_deg() - margin_deg;
        let region = LonLatBox::new(
            west,
            west + plan.lon_span_deg() + 2.0 * margin_deg,
            (plan.lat_south_deg() - margin_deg).max(-90.0),
            (plan.lat_north_deg() + margin_deg).min(90.0),
        )
        .ok_or_else(|| SubsetError(format!("the plan's points make no box: {plan}")))?;
        Ok(SubsetRequest {
            region,
            depth_m: (0.0, deepest_m),
            time_s: (window.start_s - DAY_S, window.end_s() + DAY_S),
            variables,
        })
    }
}

/// What a dimension stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Time,
    Depth,
    Latitude,
    Longitude,
    Other,
}

/// A dimension of the variables to fetch.
#[derive(Debug, Clone, PartialEq)]
pub struct Dimension {
    pub name: String,
    pub len: usize,
    pub role: Role,
}

/// The variables to fetch and their dimensions, from the dataset's DDS and DAS.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Each variable with its dimensions, in storage order, and whether it is a DAP2 Grid
    /// (whose coordinates come with it).
    pub variables: Vec<(String, Vec<Dimension>, bool)>,
    pub das: Das,
}

/// The current components glidepath looks for, by name, when no variables are given.
const COMPONENT_NAMES: &[(&str, &str)] = &[
    ("uo", "vo"),
    ("u", "v"),
    ("water_u", "water_v"),
    ("u_sur", "v_sur"),
    ("ugos", "vgos"),
    (
        "eastward_sea_water_velocity",
        "northward_sea_water_velocity",
    ),
];

impl Grid {
    /// The variables `wanted` (or, with none, the current components by `standard_name` or
    /// name) as the DDS and DAS describe them. Every variable needs a latitude and a longitude.
    pub fn describe(dds: &str, das: &str, wanted: &[String]) -> Result<Grid, SubsetError> {
        let arrays = parse_dds(dds)?;
        let das = parse_das(das);
        let gridded: Vec<&DdsArray> = arrays.iter().filter(|a| a.dims.len() >= 2).collect();
        let listed = || {
            let names: Vec<&str> = gridded.iter().map(|a| a.name.as_str()).collect();
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        };
        let names: Vec<String> = if wanted.is_empty() {
            components(&gridded, &das).ok_or_else(|| {
                SubsetError(format!(
                    "no current components found by standard_name or name: give --vars (the \
                     dataset's gridded variables: {})",
                    listed()
                ))
            })?
        } else {
            wanted.to_vec()
        };
        let mut variables = Vec::new();
        for name in names {
            let array = gridded.iter().find(|a| a.name == name).ok_or_else(|| {
                SubsetError(format!(
                    "the dataset has no gridded variable `{name}` (it has: {})",
                    listed()
                ))
            })?;
            let dims: Vec<Dimension> = array
                .dims
                .iter()
                .map(|(d, len)| Dimension {
                    name: d.clone(),
                    len: *len,
                    role: role_of(d, das.get(d)),
                })
                .collect();
            for (role, what) in [(Role::Latitude, "latitude"), (Role::Longitude, "longitude")] {
                if !dims.iter().any(|d| d.role == role) {
                    let all: Vec<&str> = dims.iter().map(|d| d.name.as_str()).collect();
                    return Err(SubsetError(format!(
                        "the dataset's DDS gives `{name}` the dimensions {} and none is a \
                         {what}: only latitude/longitude grids can be subset",
                        all.join(", ")
                    )));
                }
            }
            variables.push((name, dims, array.in_grid));
        }
        Ok(Grid { variables, das })
    }

    /// The dimensions with a role, each once, in the order of the first variable.
    pub fn coordinates(&self) -> Vec<&Dimension> {
        let mut seen: Vec<&Dimension> = Vec::new();
        for d in self.variables.iter().flat_map(|(_, dims, _)| dims) {
            if d.role != Role::Other && !seen.iter().any(|s| s.name == d.name) {
                seen.push(d);
            }
        }
        seen
    }
}

/// The first pair of current components, by standard name then by name.
fn components(gridded: &[&DdsArray], das: &Das) -> Option<Vec<String>> {
    let standard = |a: &&&DdsArray, prefix: &str| {
        das.get(&a.name)
            .and_then(|attrs| attrs.get("standard_name"))
            .is_some_and(|s| {
                let s = s.strip_prefix("surface_").unwrap_or(s);
                s.starts_with(prefix)
            })
    };
    let east = gridded
        .iter()
        .find(|a| standard(a, "eastward_sea_water_velocity"));
    let north = gridded
        .iter()
        .find(|a| standard(a, "northward_sea_water_velocity"));
    if let (Some(e), Some(n)) = (east, north) {
        return Some(vec![e.name.clone(), n.name.clone()]);
    }
    COMPONENT_NAMES.iter().find_map(|(e, n)| {
        let has = |name: &str| gridded.iter().any(|a| a.name == name);
        (has(e) && has(n)).then(|| vec![e.to_string(), n.to_string()])
    })
}

/// A dimension's role from its coordinate's attributes (standard_name, units, axis, THREDDS's
/// `_CoordinateAxisType`), or else its name.
fn role_of(name: &str, attrs: Option<&BTreeMap<String, String>>) -> Role {
    let attr = |k: &str| {
        attrs
            .and_then(|a| a.get(k))
            .map(|v| v.trim().to_ascii_lowercase())
            .unwrap_or_default()
    };
    let by_attributes = match (
        attr("standard_name").as_str(),
        attr("units").as_str(),
        attr("axis").as_str(),
        attr("_coordinateaxistype").as_str(),
    ) {
        ("latitude", ..) | (_, "degrees_north" | "degree_north" | "degrees_n", ..) => {
            Some(Role::Latitude)
        }
        ("longitude", ..) | (_, "degrees_east" | "degree_east" | "degrees_e", ..) => {
            Some(Role::Longitude)
        }
        ("time", ..) | (_, _, "t", _) | (.., "time") => Some(Role::Time),
        (_, units, ..) if units.contains(" since ") => Some(Role::Time),
        ("depth", ..) | (_, _, "z", _) | (.., "height" | "geoz") => Some(Role::Depth),
        _ => None,
    };
    by_attributes.unwrap_or_else(|| match name.to_ascii_lowercase().as_str() {
        "lat" | "latitude" | "nav_lat" => Role::Latitude,
        "lon" | "longitude" | "nav_lon" => Role::Longitude,
        "time" | "t" | "time_counter" | "ocean_time" => Role::Time,
        "depth" | "deptht" | "depthu" | "depthv" | "lev" | "z" => Role::Depth,
        _ => Role::Other,
    })
}

/// The dataset's address without a suffix or query pasted with it (`.html`, `.dds`, ...; for
/// ERDDAP, whose dataset ids have no dots, any suffix).
pub fn dataset_base(url: &str, protocol: Protocol) -> String {
    let base = url.split(['?', '#']).next().unwrap_or(url);
    let cut = base.rfind('/').map_or(0, |k| k + 1);
    let (dir, last) = base.split_at(cut);
    let last = match protocol {
        Protocol::Erddap => last.split('.').next().unwrap_or(last),
        Protocol::Opendap => {
            const DAP_SUFFIXES: &[&str] = &[
                ".html", ".dds", ".das", ".ascii", ".asc", ".dods", ".info", ".ver",
            ];
            DAP_SUFFIXES
                .iter()
                .find_map(|s| last.strip_suffix(s))
                .unwrap_or(last)
        }
    };
    format!("{dir}{last}")
}

/// The URL of the coordinate values the subset is planned from.
pub fn coordinates_url(base: &str, protocol: Protocol, grid: &Grid) -> String {
    let names: Vec<&str> = grid.coordinates().iter().map(|d| d.name.as_str()).collect();
    let suffix = match protocol {
        Protocol::Erddap => "asc",
        Protocol::Opendap => "ascii",
    };
    format!("{base}.{suffix}?{}", names.join(","))
}

/// A planned subset: its URL and what it could not give as asked.
#[derive(Debug, Clone, PartialEq)]
pub struct Subset {
    pub url: String,
    pub notes: Vec<String>,
}

/// The subset URL of `request` from a dataset described by `grid` with these coordinate
/// values (by dimension name, as [`parse_ascii`] reads them).
pub fn subset_url(
    base: &str,
    protocol: Protocol,
    grid: &Grid,
    coordinates: &BTreeMap<String, Vec<f64>>,
    request: &SubsetRequest,
) -> Result<Subset, SubsetError> {
    let mut notes = Vec::new();
    let mut ranges: BTreeMap<String, Range> = BTreeMap::new();
    for dim in grid.coordinates() {
        let values = coordinates
            .get(&dim.name)
            .filter(|v| !v.is_empty())
            .ok_or_else(|| {
                SubsetError(format!(
                    "the dataset's coordinates answer has no values for `{}`",
                    dim.name
                ))
            })?;
        if values.len() != dim.len {
            return Err(SubsetError(format!(
                "the dataset's `{}` has {} values, its DDS says {}",
                dim.name,
                values.len(),
                dim.len
            )));
        }
        let range = match dim.role {
            Role::Time => time_range(dim, values, grid, protocol, request, &mut notes)?,
            Role::Depth => depth_range(dim, values, grid, request, &mut notes)?,
            Role::Latitude => {
                let (south, north) = (
                    request.region.lat_south_deg(),
                    request.region.lat_north_deg(),
                );
                let (lo, hi) = window_range(values, south, north, "latitudes", &deg, &mut notes)?;
                node_values(lo, hi, values)
            }
            Role::Longitude => lon_range(values, &request.region, &mut notes)?,
            Role::Other => continue,
        };
        ranges.insert(dim.name.clone(), range);
    }
    let constraint = |dims: &[Dimension]| -> String {
        dims.iter()
            .map(|d| match (ranges.get(&d.name), protocol) {
                (Some(r), Protocol::Erddap) => match &r.values {
                    Some((a, b)) => format!("[({a}):1:({b})]"),
                    None => format!("[{}:1:{}]", r.lo, r.hi),
                },
                (Some(r), Protocol::Opendap) => format!("[{}:1:{}]", r.lo, r.hi),
                (None, _) => format!("[0:1:{}]", d.len.saturating_sub(1)),
            })
            .collect()
    };
    let mut parts: Vec<String> = grid
        .variables
        .iter()
        .map(|(name, dims, _)| format!("{name}{}", constraint(dims)))
        .collect();
    if protocol == Protocol::Erddap {
        let first = &grid.variables[0];
        if let Some((other, _, _)) = grid.variables.iter().find(|(_, d, _)| d != &first.1) {
            return Err(SubsetError(format!(
                "ERDDAP subsets variables of one grid only: `{}` and `{other}` have different \
                 dimensions: fetch them separately",
                first.0
            )));
        }
    } else if grid.variables.iter().any(|(_, _, in_grid)| !in_grid) {
        // Plain arrays come without their coordinates: ask for them too.
        for d in grid.coordinates() {
            parts.push(format!("{}{}", d.name, constraint(std::slice::from_ref(d))));
        }
    }
    Ok(Subset {
        url: format!("{base}.nc?{}", parts.join(",")),
        notes,
    })
}

#[cfg(test)]
mod tests;
