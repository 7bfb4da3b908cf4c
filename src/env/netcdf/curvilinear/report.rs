//! What `data inspect` says of a product on a model's own grid: the grid type, staggering,
//! vertical coordinate and level depths over the area, reading no velocity.

use super::super::currents::CurrentsReport;
use super::super::currents::variables::FoundVariable;
use super::super::{
    NetcdfError, Region, attr_f64, attr_string, normalised_lon_edges, regular_step,
};
use super::coords::{self, Coordinates, IndexBox};
use super::{Component, components};
use crate::geo::GeoPoint;
use crate::geo::extent::Extent;
use crate::time::rfc3339;
use std::path::PathBuf;

/// The depth range of a component's levels over its wet nodes (all times for s-levels).
fn level_range(c: &Component) -> Result<Option<(f64, f64)>, NetcdfError> {
    let (src, dims) = c.first();
    let whole = IndexBox {
        j: (0, dims.ny() - 1),
        i: (0, dims.nx() - 1),
    };
    let times = c.parts[0].2.len();
    let (levels, _) = super::vertical::read_levels(src, dims, &c.vertical, whole, (0, times - 1))?;
    let mask = match coords::find_mask(src, dims)? {
        Some(m) => Some(coords::read_horizontal(src, &m, whole, 0)?),
        None => None,
    };
    let nodes = (0..whole.ny() * whole.nx())
        .filter(|&n| mask.as_ref().is_none_or(|m| m[n] != 0.0 && !m[n].is_nan()));
    Ok(levels.depth_range_m(nodes, times))
}

fn describe_coordinates(c: &Component) -> String {
    match &c.coordinates {
        Coordinates::Variables { lat, lon } => format!("{lat}/{lon}"),
        Coordinates::FromRho { along_i: true } => {
            "lat_rho/lon_rho moved half a cell along xi".into()
        }
        Coordinates::FromRho { along_i: false } => {
            "lat_rho/lon_rho moved half a cell along eta".into()
        }
    }
}

/// Opens a model-grid product and reports what it holds.
pub fn inspect_curvilinear(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<CurrentsReport, NetcdfError> {
    let (east, north, ef, nf) = components(paths, east_name, north_name)?;
    report_on(&east, &north, ef, nf)
}

/// The report on components already grouped (a load reports on what it reads).
pub(super) fn report_on(
    east: &Component,
    north: &Component,
    ef: FoundVariable,
    nf: FoundVariable,
) -> Result<CurrentsReport, NetcdfError> {
    let (src, dims) = east.first();
    let var = src.variable(&east.var)?;
    let whole = IndexBox {
        j: (0, dims.ny() - 1),
        i: (0, dims.nx() - 1),
    };
    let (lat, lon) = coords::read_positions(src, &east.coordinates, whole)?;
    let nodes: Vec<GeoPoint> = lat
        .iter()
        .zip(&lon)
        .filter(|(a, o)| a.is_finite() && o.is_finite() && a.abs() <= 90.0)
        .map(|(&a, &o)| GeoPoint::new(a, o))
        .collect();
    let r = Region::around(&nodes, 0.0).ok_or_else(|| {
        super::content(
            &src.path,
            format!("'{}' has no node with a position", east.var),
        )
    })?;
    let (lon_west_deg, lon_east_deg) = normalised_lon_edges(r.lon_min, r.lon_max);
    let (ns, nd) = (north.first().0, north.first().1);
    let (nlat, nlon) = coords::read_positions(
        ns,
        &north.coordinates,
        IndexBox {
            j: (0, nd.ny() - 1),
            i: (0, nd.nx() - 1),
        },
    )?;
    let staggered = nlat != lat || nlon != lon;
    let (ur, vr) = (level_range(east)?, level_range(north)?);
    let range = match (ur, vr) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, b) => a.or(b),
    };
    let times: Vec<f64> = east
        .parts
        .iter()
        .flat_map(|p| p.2.iter().copied())
        .collect();
    let time_var = dims
        .time
        .and_then(|k| src.file.variable(&dims.names[k]).ok());
    let mut notes = Vec::new();
    let is_roms = matches!(east.vertical, super::VerticalKind::Roms(_));
    if staggered {
        notes.push(format!(
            "staggered grid: {} on {} nodes and {} on {} nodes, each interpolated on its own points",
            east.var,
            dims.ny() * dims.nx(),
            north.var,
            nd.ny() * nd.nx()
        ));
    }
    let grid_relative = !(attr_string(var, "standard_name")
        .is_some_and(|s| s.starts_with("eastward"))
        || ef.found_by.contains("standard_name eastward"));
    if grid_relative {
        notes.push(if src.file.variable("angle").is_ok() {
            "components along the grid's lines: turned to east/north with the file's 'angle'".into()
        } else {
            "components along the grid's lines: turned to east/north with the grid's own orientation".into()
        });
    }
    if coords::find_mask(src, dims)?.is_some() {
        notes.push("land mask: masked nodes are left out of the interpolation".into());
    }
    if is_roms && src.file.variable("zeta").is_err() {
        notes.push("no 'zeta': the levels are at their resting depths".into());
    }
    if times.len() == 1 {
        notes.push("a single time: the field is held constant in time".into());
    }
    let mut files: Vec<String> = east.parts.iter().map(|p| p.0.path.clone()).collect();
    files.extend(north.parts.iter().map(|p| p.0.path.clone()));
    files.sort();
    files.dedup();
    let packing = super::super::packing_text(var);
    // The levels themselves where they are the same everywhere.
    let depth_levels_m = match &east.vertical {
        super::VerticalKind::ZLevels | super::VerticalKind::Surface => {
            super::vertical::read_levels(
                src,
                dims,
                &east.vertical,
                IndexBox {
                    j: (0, 0),
                    i: (0, 0),
                },
                (0, 0),
            )?
            .0
            .uniform_m()
            .map(<[f64]>::to_vec)
            .unwrap_or_default()
        }
        _ => Vec::new(),
    };
    let coordinate_check = super::agreement::check_variable(src, &east.var).map(|a| a.describe());
    Ok(CurrentsReport {
        files,
        east: ef,
        north: nf,
        dimensions: dims.names.clone(),
        extent: Extent {
            lon_west_deg,
            lon_east_deg,
            lat_south_deg: r.lat_min,
            lat_north_deg: r.lat_max,
        },
        lon_step_deg: None,
        lat_step_deg: None,
        lon_count: dims.nx(),
        lat_count: dims.ny(),
        lon_0_360: lon.iter().any(|&l| l > 180.0),
        lat_descending: false,
        surface_only: dims.level.is_none(),
        depth_levels_m,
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
        grid_mapping: None,
        grid_type: format!(
            "curvilinear (2-D latitude/longitude, {} × {} nodes)",
            dims.ny(),
            dims.nx()
        ),
        staggering: if staggered {
            "Arakawa C: u and v on their own points".into()
        } else {
            "none".into()
        },
        vertical_coordinate: east.vertical.describe(),
        level_depth_min_m: range.map(|r| r.0),
        level_depth_max_m: range.map(|r| r.1),
        coordinates: Some(format!(
            "{}: {}; {}: {}",
            east.var,
            describe_coordinates(east),
            north.var,
            describe_coordinates(north)
        )),
        coordinate_check,
        usable: true,
        notes,
    })
}
