//! Finding a current product's eastward and northward components (by `standard_name`, then
//! the usual names) and the grid each lives on.

use super::super::{
    AxisRole, NetcdfError, Source, attr_string, axis_role, content, read_axis, read_time_axis,
};
use netcdf_reader::types::NcVariable;
use serde::Serialize;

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
pub(super) struct VariableGrid {
    /// Role of each of the variable's dimensions, in file order (`None`: a size-1 extra dim).
    pub(super) roles: Vec<Option<AxisRole>>,
    pub(super) sizes: Vec<usize>,
    pub(super) lon: Vec<f64>,
    pub(super) lat: Vec<f64>,
    pub(super) lat_descending: bool,
    /// Depth positive down, as in the file's order.
    pub(super) depth: Vec<f64>,
    pub(super) depth_descending: bool,
    /// No depth dimension: a surface product.
    pub(super) surface_only: bool,
    pub(super) times: Vec<f64>,
    /// Axes in rotated-pole or projected coordinates.
    pub(super) mapping: Option<crate::env::projection::GridMapping>,
}

pub(super) fn variable_grid(src: &Source, var_name: &str) -> Result<VariableGrid, NetcdfError> {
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
        mapping: super::super::grid_mapping::grid_mapping(src, var)?,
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
