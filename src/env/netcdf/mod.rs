//! Reading CF-NetCDF ocean products: currents (Copernicus Marine, HYCOM, RTOFS, regional
//! models) and bathymetry (GEBCO, ETOPO, Copernicus `deptho`, EMODnet), NetCDF-3 and NetCDF-4,
//! with the pure-Rust `netcdf-reader`.
//!
//! Files are read as they come: variables are found by CF `standard_name` with the common
//! names as fallback, dimensions in any order and under any of the usual names, latitudes
//! either way, longitudes in −180..180 or 0..360, depths positive up or down, time in any CF
//! unit and calendar, packed integers and fill values. Only the sub-region and time window a
//! mission needs are read into memory.

pub mod bathymetry;
pub mod currents;
pub mod curvilinear;
pub mod export;
mod grid_mapping;
pub mod product;

use netcdf_reader::NcFile;
use netcdf_reader::types::NcVariable;
use serde::Serialize;
use std::path::Path;

/// A file that could not be used, with the reason.
#[derive(Debug, thiserror::Error)]
pub enum NetcdfError {
    #[error("{path}: cannot open as NetCDF: {reason}")]
    Open { path: String, reason: String },
    #[error("{path}: {message}")]
    Content { path: String, message: String },
    #[error("{message}")]
    Inconsistent { message: String },
    #[error("no files match '{pattern}'")]
    NoFiles { pattern: String },
}

pub(crate) fn content(path: &str, message: impl Into<String>) -> NetcdfError {
    NetcdfError::Content {
        path: path.to_string(),
        message: message.into(),
    }
}

/// An opened file and the name it goes by in messages.
pub(crate) struct Source {
    pub path: String,
    pub file: NcFile,
}

impl Source {
    pub fn open(path: &Path) -> Result<Self, NetcdfError> {
        let name = path.display().to_string();
        // A file that is not there or not readable is an I/O problem, not a format one.
        if let Err(e) = std::fs::metadata(path) {
            return Err(NetcdfError::Open {
                path: name,
                reason: e.to_string(),
            });
        }
        let file = NcFile::open(path).map_err(|e| NetcdfError::Open {
            path: name.clone(),
            reason: e.to_string(),
        })?;
        // Reading the metadata fully here turns a truncated file into an error now, not later.
        file.variables().map_err(|e| NetcdfError::Open {
            path: name.clone(),
            reason: e.to_string(),
        })?;
        Ok(Self { path: name, file })
    }

    pub fn variables(&self) -> Result<&[NcVariable], NetcdfError> {
        self.file
            .variables()
            .map_err(|e| content(&self.path, e.to_string()))
    }

    pub fn variable(&self, name: &str) -> Result<&NcVariable, NetcdfError> {
        self.file
            .variable(name)
            .map_err(|_| content(&self.path, format!("no variable '{name}'")))
    }

    /// A 1-D (or scalar) variable as f64 values, unpacked, fill values as NaN.
    pub fn read_1d(&self, name: &str) -> Result<Vec<f64>, NetcdfError> {
        let data = self
            .file
            .read_variable_unpacked_masked(name)
            .map_err(|e| content(&self.path, format!("cannot read '{name}': {e}")))?;
        Ok(data.iter().copied().collect())
    }

    pub fn variable_names(&self) -> String {
        self.variables()
            .map(|v| {
                v.iter()
                    .map(|v| v.name().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    }
}

pub(crate) fn attr_string(var: &NcVariable, name: &str) -> Option<String> {
    var.attribute(name)
        .and_then(|a| a.value.as_string())
        .map(|s| s.trim().to_string())
}

pub(crate) fn attr_f64(var: &NcVariable, name: &str) -> Option<f64> {
    var.attribute(name).and_then(|a| a.value.as_f64())
}

/// How a variable is packed ("Int16 stored, × 0.001 + 0"), `None` when it is not.
pub(crate) fn packing_text(var: &NcVariable) -> Option<String> {
    match (attr_f64(var, "scale_factor"), attr_f64(var, "add_offset")) {
        (None, None) => None,
        (s, o) => Some(format!(
            "{:?} stored, × {} + {}",
            var.dtype(),
            s.unwrap_or(1.0),
            o.unwrap_or(0.0)
        )),
    }
}

/// What a dimension is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisRole {
    Time,
    Depth,
    Latitude,
    Longitude,
    /// Projected or grid-index coordinates (metres, indices): not a regular lat/lon grid.
    Projected,
}

fn lower(s: &Option<String>) -> String {
    s.as_deref().unwrap_or("").to_ascii_lowercase()
}

/// Identifies a dimension from its coordinate variable's CF attributes, falling back on the
/// usual names. `None` when nothing says what it is.
pub(crate) fn axis_role(src: &Source, dim: &str) -> Option<AxisRole> {
    let var = src.file.variable(dim).ok();
    if let Some(v) = var {
        let axis = lower(&attr_string(v, "axis"));
        let standard = lower(&attr_string(v, "standard_name"));
        let units = lower(&attr_string(v, "units"));
        if axis == "t" || standard == "time" || units.contains(" since ") {
            return Some(AxisRole::Time);
        }
        if standard == "latitude"
            || matches!(
                units.as_str(),
                "degrees_north" | "degree_north" | "degrees_n" | "degree_n" | "degreen"
            )
        {
            return Some(AxisRole::Latitude);
        }
        if standard == "longitude"
            || matches!(
                units.as_str(),
                "degrees_east" | "degree_east" | "degrees_e" | "degree_e" | "degreee"
            )
        {
            return Some(AxisRole::Longitude);
        }
        if standard == "depth" || attr_string(v, "positive").is_some() || axis == "z" {
            return Some(AxisRole::Depth);
        }
        // Rotated-pole axes: latitude and longitude on the rotated sphere (see `grid_mapping`).
        if standard == "grid_latitude" {
            return Some(AxisRole::Latitude);
        }
        if standard == "grid_longitude" {
            return Some(AxisRole::Longitude);
        }
        if standard.starts_with("projection_")
            || (matches!(dim, "x" | "y") && matches!(units.as_str(), "m" | "km" | "meters" | "1"))
        {
            return Some(AxisRole::Projected);
        }
        if axis == "y" && units.starts_with("degree") {
            return Some(AxisRole::Latitude);
        }
        if axis == "x" && units.starts_with("degree") {
            return Some(AxisRole::Longitude);
        }
    }
    match dim.to_ascii_lowercase().as_str() {
        "time" | "t" | "time_counter" | "ocean_time" | "mt" => Some(AxisRole::Time),
        "depth" | "deptht" | "depthu" | "depthv" | "z" | "lev" | "level" | "zlev"
        | "depth_below_sea" => Some(AxisRole::Depth),
        "lat" | "latitude" | "y" | "nav_lat" | "lat_rho" => Some(AxisRole::Latitude),
        "lon" | "longitude" | "x" | "nav_lon" | "lon_rho" => Some(AxisRole::Longitude),
        _ => None,
    }
}

/// Reads a coordinate axis and checks it is finite and strictly monotonic. Returns the values
/// in file order and whether they descend.
pub(crate) fn read_axis(
    src: &Source,
    dim: &str,
    size: usize,
) -> Result<(Vec<f64>, bool), NetcdfError> {
    let values = match src.file.variable(dim) {
        Ok(_) => src.read_1d(dim)?,
        // No coordinate variable: a dimension of size 1 needs none; others do.
        Err(_) if size == 1 => vec![0.0],
        Err(_) => {
            return Err(content(
                &src.path,
                format!("dimension '{dim}' has no coordinate variable giving its values"),
            ));
        }
    };
    if values.len() != size {
        return Err(content(
            &src.path,
            format!(
                "coordinate '{dim}' has {} values for a dimension of {size}",
                values.len()
            ),
        ));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(content(
            &src.path,
            format!("coordinate '{dim}' has a missing or non-finite value at index {i}"),
        ));
    }
    let ascending = values.windows(2).all(|w| w[1] > w[0]);
    let descending = values.windows(2).all(|w| w[1] < w[0]);
    if values.len() > 1 && !ascending && !descending {
        return Err(content(
            &src.path,
            format!("coordinate '{dim}' is neither strictly increasing nor strictly decreasing"),
        ));
    }
    let descending = values.len() > 1 && descending;
    Ok((values, descending))
}

/// Decodes a CF time coordinate to Unix seconds.
pub(crate) fn read_time_axis(src: &Source, dim: &str) -> Result<Vec<f64>, NetcdfError> {
    use netcdf_reader::cf::time::{CfCalendar, decode_time, parse_time_units};
    let var = src.variable(dim)?;
    let units = attr_string(var, "units")
        .ok_or_else(|| content(&src.path, format!("time coordinate '{dim}' has no units")))?;
    let calendar = attr_string(var, "calendar").unwrap_or_else(|| "standard".into());
    let known = [
        "standard",
        "gregorian",
        "proleptic_gregorian",
        "noleap",
        "365_day",
        "all_leap",
        "366_day",
        "360_day",
        "julian",
    ];
    if !known.contains(&calendar.to_ascii_lowercase().as_str()) {
        return Err(content(
            &src.path,
            format!(
                "time coordinate '{dim}' uses calendar '{calendar}', which glidepath does not know"
            ),
        ));
    }
    let time_ref = parse_time_units(&units, CfCalendar::parse(&calendar)).map_err(|e| {
        content(
            &src.path,
            format!("time units '{units}' of '{dim}' are not CF 'UNIT since DATE': {e}"),
        )
    })?;
    let raw = src.read_1d(dim)?;
    raw.iter()
        .enumerate()
        .map(|(i, &v)| {
            if !v.is_finite() {
                return Err(content(
                    &src.path,
                    format!("time '{dim}' has a missing value at index {i}"),
                ));
            }
            let t = decode_time(v, &time_ref).map_err(|e| {
                content(
                    &src.path,
                    format!("time '{dim}'[{i}] = {v} {units} ({calendar}): {e}"),
                )
            })?;
            Ok(t.timestamp() as f64 + t.timestamp_subsec_nanos() as f64 * 1e-9)
        })
        .collect()
}

/// A horizontal region, degrees; `lon_max` may exceed 180 for a region across the antimeridian.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Region {
    pub lon_min: f64,
    pub lon_max: f64,
    pub lat_min: f64,
    pub lat_max: f64,
}

impl Region {
    /// The smallest region holding the points, unwrapping longitudes around the first so that
    /// a set across the antimeridian stays compact, grown by `margin_deg` on every side.
    pub fn around(points: &[crate::geo::GeoPoint], margin_deg: f64) -> Option<Region> {
        let first = points.first()?;
        let mut r = Region {
            lon_min: first.lon_deg,
            lon_max: first.lon_deg,
            lat_min: first.lat_deg,
            lat_max: first.lat_deg,
        };
        for p in points {
            let lon = first.lon_deg + crate::geo::wrap_lon_deg(p.lon_deg - first.lon_deg);
            r.lon_min = r.lon_min.min(lon);
            r.lon_max = r.lon_max.max(lon);
            r.lat_min = r.lat_min.min(p.lat_deg);
            r.lat_max = r.lat_max.max(p.lat_deg);
        }
        r.lon_min -= margin_deg;
        r.lon_max += margin_deg;
        r.lat_min = (r.lat_min - margin_deg).max(-90.0);
        r.lat_max = (r.lat_max + margin_deg).min(90.0);
        if r.lon_min < -180.0 {
            r.lon_min += 360.0;
            r.lon_max += 360.0;
        }
        Some(r)
    }
}

/// Index range `[lo, hi]` (inclusive) of an ascending or descending axis covering `[a, b]`,
/// one node beyond on each side so interpolation at the edges has both neighbours.
pub(crate) fn index_range(values: &[f64], a: f64, b: f64) -> Option<(usize, usize)> {
    let inside: Vec<usize> = (0..values.len())
        .filter(|&i| values[i] >= a && values[i] <= b)
        .collect();
    let n = values.len();
    let (lo, hi) = match (inside.first(), inside.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => {
            // The window falls between two nodes (or beyond): take the nearest pair.
            let nearest =
                (0..n).min_by(|&i, &j| (values[i] - a).abs().total_cmp(&(values[j] - a).abs()))?;
            (nearest, nearest)
        }
    };
    Some((lo.saturating_sub(1), (hi + 1).min(n - 1)))
}

/// Longitude `lon` moved into the turn that starts at `first` ([first, first + 360)).
pub(crate) fn into_turn(lon: f64, first: f64) -> f64 {
    first + (lon - first).rem_euclid(360.0)
}

/// The western and eastern edges of a longitude axis in file units (any turn), both in
/// −180..180: the eastern edge is west of the western one for an axis across the antimeridian,
/// and (−180, 180) is the whole circle. [`crate::geo::extent::LonLatBox::new`] reads them back.
pub(crate) fn lon_extent(values: &[f64]) -> (f64, f64) {
    let min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    normalised_lon_edges(min, max)
}

/// `lon_west..lon_east` (eastwards, any turn) as edges in −180..180, as [`lon_extent`] gives.
pub(crate) fn normalised_lon_edges(lon_west: f64, lon_east: f64) -> (f64, f64) {
    match crate::geo::extent::LonLatBox::new(lon_west, lon_east, 0.0, 0.0) {
        Some(b) => (b.lon_west_deg(), b.lon_east_deg()),
        None => (lon_west, lon_east),
    }
}

/// Regular spacing of an axis, if it has one (within 0.1 %).
pub(crate) fn regular_step(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let step = (values[values.len() - 1] - values[0]) / (values.len() - 1) as f64;
    values
        .windows(2)
        .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-3 * step.abs())
        .then_some(step.abs())
}

/// Expands a list of paths and glob patterns into files, sorted.
pub fn expand_paths(patterns: &[String]) -> Result<Vec<std::path::PathBuf>, NetcdfError> {
    let mut out = Vec::new();
    for p in patterns {
        if p.contains(['*', '?', '[']) {
            let matches: Vec<_> = glob::glob(p)
                .map_err(|e| NetcdfError::Inconsistent {
                    message: format!("'{p}' is not a valid glob pattern: {e}"),
                })?
                .filter_map(Result::ok)
                .collect();
            if matches.is_empty() {
                return Err(NetcdfError::NoFiles { pattern: p.clone() });
            }
            out.extend(matches);
        } else {
            out.push(std::path::PathBuf::from(p));
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// What a file is, for `glidepath data inspect`.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Inspection {
    Currents(Box<currents::CurrentsReport>),
    Bathymetry(Box<bathymetry::BathymetryReport>),
}

/// Says what glidepath understands of a file: currents or bathymetry.
pub fn inspect(path: &Path) -> Result<Inspection, NetcdfError> {
    let src = Source::open(path)?;
    if currents::variables::find_velocity_variables(&src, None, None).is_ok() {
        return Ok(Inspection::Currents(Box::new(
            product::inspect_current_files(&[path.to_path_buf()], None, None)?,
        )));
    }
    match bathymetry::find_bathymetry_variable(&src, None) {
        Ok(_) => Ok(Inspection::Bathymetry(Box::new(
            bathymetry::inspect_source(&src, None)?,
        ))),
        Err(_) => Err(content(
            &src.path,
            format!(
                "found neither current components nor a bathymetry variable; its variables are: {}",
                src.variable_names()
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::GeoPoint;

    #[test]
    fn regions_unwrap_across_the_antimeridian() {
        let r = Region::around(
            &[GeoPoint::new(10.0, 179.0), GeoPoint::new(12.0, -178.0)],
            0.5,
        )
        .unwrap();
        assert_eq!((r.lon_min, r.lon_max), (178.5, 182.5));
        let r = Region::around(&[GeoPoint::new(43.0, 7.0), GeoPoint::new(42.5, 8.7)], 1.0).unwrap();
        let got = [r.lon_min, r.lon_max, r.lat_min, r.lat_max];
        for (g, w) in got.iter().zip([6.0, 9.7, 41.5, 44.0]) {
            assert!((g - w).abs() < 1e-9, "{got:?}");
        }
    }

    #[test]
    fn axis_extents_are_in_minus_180_to_180_and_may_cross_the_antimeridian() {
        // A grid stored 170..190 runs from 170 °E to 170 °W.
        assert_eq!(
            lon_extent(&[170.0, 175.0, 180.0, 185.0, 190.0]),
            (170.0, -170.0)
        );
        // Stored 0..360 west of Greenwich and across it.
        assert_eq!(lon_extent(&[340.0, 350.0, 355.0]), (-20.0, -5.0));
        assert_eq!(lon_extent(&[350.0, 360.0, 370.0]), (-10.0, 10.0));
        // The whole circle, whichever turn it is stored in.
        assert_eq!(
            lon_extent(&[0.0, 90.0, 180.0, 270.0, 359.5]),
            (-180.0, 180.0)
        );
    }

    #[test]
    fn index_ranges_pad_by_one_node_either_way() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(index_range(&v, 1.5, 3.2), Some((1, 4)));
        let d = [5.0, 4.0, 3.0, 2.0, 1.0, 0.0];
        assert_eq!(index_range(&d, 1.5, 3.2), Some((1, 4)));
        assert_eq!(index_range(&v, 2.2, 2.4), Some((1, 3)));
        assert_eq!(into_turn(-10.0, 0.0), 350.0);
        assert_eq!(into_turn(190.0, -180.0), -170.0);
    }
}
