//! A current product's files as one series per component: grouped, checked to form one grid
//! without overlapping in time, probed to their ends, and reported.

use super::super::{
    AxisRole, NetcdfError, Source, attr_f64, attr_string, axis_role, content, lon_extent,
    normalised_lon_edges, regular_step,
};
use super::CurrentsReport;
use super::variables::{FoundVariable, VariableGrid, find_velocity_variables, variable_grid};
use crate::geo::extent::Extent;
use crate::time::rfc3339;
use netcdf_reader::types::{NcSliceInfo, NcSliceInfoElem};

/// One component's series: files in time order with their grids.
pub(super) struct Series {
    pub(super) var: String,
    pub(super) parts: Vec<(Source, VariableGrid)>,
}

impl Series {
    pub(super) fn times(&self) -> Vec<f64> {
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
pub(super) fn build_series(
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

pub(super) fn report(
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
    let (lon_west_deg, lon_east_deg) = if outline.is_empty() {
        lon_extent(&g.lon)
    } else {
        let r = super::Region::around(&outline, 0.0).expect("an outline has points");
        normalised_lon_edges(r.lon_min, r.lon_max)
    };
    let (lat_south_deg, lat_north_deg) = if outline.is_empty() {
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
    let packing = super::super::packing_text(var);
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
        extent: Extent {
            lon_west_deg,
            lon_east_deg,
            lat_south_deg,
            lat_north_deg,
        },
        // Steps in degrees only where the axes are degrees of longitude and latitude.
        lon_step_deg: regular_step(&g.lon).filter(|_| g.mapping.is_none()),
        lat_step_deg: regular_step(&g.lat).filter(|_| g.mapping.is_none()),
        lon_count: g.lon.len(),
        lat_count: g.lat.len(),
        lon_0_360: g.lon.iter().any(|&l| l > 180.0),
        lat_descending: g.lat_descending,
        depth_levels_m: depth.clone(),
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
        grid_type: match &g.mapping {
            None => "regular latitude/longitude",
            Some(crate::env::projection::GridMapping::RotatedPole(_)) => "rotated pole",
            Some(crate::env::projection::GridMapping::Projected(_)) => "projected",
        }
        .into(),
        staggering: "none".into(),
        vertical_coordinate: if g.surface_only {
            "none (surface only)".into()
        } else {
            "z-levels".into()
        },
        level_depth_min_m: depth.first().copied(),
        level_depth_max_m: depth.last().copied(),
        coordinates: None,
        coordinate_check: coordinate_check(src, &east.var),
        usable: true,
        notes,
    })
}

/// A projected or rotated grid (or 1-D axes) that also carries 2-D latitude/longitude,
/// checked against them.
fn coordinate_check(src: &Source, var: &str) -> Option<String> {
    use super::super::curvilinear::agreement;
    agreement::check_variable(src, var).map(|a| a.describe())
}
