//! The index range of each dimension of a subset: the nodes from the one before the window
//! to the one after, with the refusal of a window that misses the axis and a note for one it
//! only partly covers; times decoded from CF units, depths either way up, longitudes in the
//! dataset's turn.

use super::{Dimension, ERDDAP_TIME_UNITS, Grid, Protocol, SubsetError, SubsetRequest};
use crate::geo::extent::LonLatBox;
use crate::time::rfc3339;

/// A dimension's inclusive index range, and how to write it.
pub(super) struct Range {
    pub(super) lo: usize,
    pub(super) hi: usize,
    /// The values at `lo` and `hi` as ERDDAP takes them; `None` for a dimension taken by index.
    pub(super) values: Option<(String, String)>,
}

/// A figure for messages: at most four decimals, no trailing zeros (14.8, not
/// 14.799999999999999).
fn figure(v: f64) -> String {
    let text = format!("{v:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

pub(super) fn deg(v: f64) -> String {
    format!("{}°", figure(v))
}

/// The nodes from the one before `[a, b]` to the one after, refusing a window that misses the
/// axis and noting one it only partly covers. `shown` writes a value for messages.
pub(super) fn window_range(
    values: &[f64],
    a: f64,
    b: f64,
    what: &str,
    shown: &dyn Fn(f64) -> String,
    notes: &mut Vec<String>,
) -> Result<(usize, usize), SubsetError> {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let covers = format!("{} to {}", shown(min), shown(max));
    if b < min || a > max {
        return Err(SubsetError(format!(
            "the plan needs {what} from {} to {}, outside the dataset's {what}, {covers}",
            shown(a),
            shown(b)
        )));
    }
    if a < min || b > max {
        notes.push(format!(
            "the plan needs {what} from {} to {}; the dataset covers {covers}",
            shown(a),
            shown(b)
        ));
    }
    crate::env::netcdf::index_range(values, a.max(min), b.min(max))
        .ok_or_else(|| SubsetError(format!("the dataset's {what} are empty")))
}

pub(super) fn node_values(lo: usize, hi: usize, values: &[f64]) -> Range {
    Range {
        lo,
        hi,
        values: Some((values[lo].to_string(), values[hi].to_string())),
    }
}

pub(super) fn time_range(
    dim: &Dimension,
    values: &[f64],
    grid: &Grid,
    protocol: Protocol,
    request: &SubsetRequest,
    notes: &mut Vec<String>,
) -> Result<Range, SubsetError> {
    let attrs = grid.das.get(&dim.name);
    let units = match (attrs.and_then(|a| a.get("units")), protocol) {
        (Some(u), _) => u.clone(),
        (None, Protocol::Erddap) => ERDDAP_TIME_UNITS.to_string(),
        (None, Protocol::Opendap) => {
            return Err(SubsetError(format!(
                "the dataset's time `{}` has no units in its DAS",
                dim.name
            )));
        }
    };
    let calendar = attrs
        .and_then(|a| a.get("calendar"))
        .map_or("standard", String::as_str);
    let times = unix_times(values, &units, calendar, &dim.name)?;
    let (t0, t1) = request.time_s;
    let (lo, hi) = window_range(&times, t0, t1, "times", &rfc3339, notes)?;
    Ok(Range {
        lo,
        hi,
        values: Some((rfc3339(times[lo]), rfc3339(times[hi]))),
    })
}

/// CF times (`UNIT since DATE`, in a calendar) as Unix seconds.
fn unix_times(
    values: &[f64],
    units: &str,
    calendar: &str,
    name: &str,
) -> Result<Vec<f64>, SubsetError> {
    use netcdf_reader::cf::time::{CfCalendar, decode_time, parse_time_units};
    // ERDDAP writes its epoch as ISO 8601 in UTC (`1970-01-01T00:00:00Z`), which the CF
    // reader takes without the zone.
    let plain = units.trim();
    let plain = plain
        .strip_suffix(" UTC")
        .or_else(|| plain.strip_suffix(['Z', 'z']))
        .unwrap_or(plain);
    let time_ref = parse_time_units(plain, CfCalendar::parse(calendar)).map_err(|e| {
        SubsetError(format!(
            "time units `{units}` of `{name}` are not CF `UNIT since DATE`: {e}"
        ))
    })?;
    values
        .iter()
        .map(|&v| {
            let t = decode_time(v, &time_ref).map_err(|e| {
                SubsetError(format!("time `{name}` = {v} {units} ({calendar}): {e}"))
            })?;
            Ok(t.timestamp() as f64 + f64::from(t.timestamp_subsec_nanos()) * 1e-9)
        })
        .collect()
}

pub(super) fn depth_range(
    dim: &Dimension,
    values: &[f64],
    grid: &Grid,
    request: &SubsetRequest,
    notes: &mut Vec<String>,
) -> Result<Range, SubsetError> {
    let positive = grid
        .das
        .get(&dim.name)
        .and_then(|a| a.get("positive"))
        .map(|p| p.to_ascii_lowercase());
    let up = match positive.as_deref() {
        Some("up") => true,
        Some("down") => false,
        // Without the attribute, levels below the surface written negative are positive up.
        _ => values.iter().all(|&v| v <= 0.0) && values.iter().any(|&v| v < 0.0),
    };
    let (top, bottom) = request.depth_m;
    let (min, max) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    // The first level stands for the surface above it: a window from 0 m is no gap to note.
    let (a, b) = if up {
        (-bottom, (-top).min(max))
    } else {
        (top.max(min), bottom)
    };
    let metres = |v: f64| format!("{} m", figure(v));
    let (lo, hi) = window_range(values, a, b, "depths", &metres, notes)?;
    Ok(node_values(lo, hi, values))
}

/// Longitudes in the dataset's turn: the region moved into the axis's turn (or the one before,
/// whichever overlaps more); across the seam of a global axis, every longitude.
pub(super) fn lon_range(
    values: &[f64],
    region: &LonLatBox,
    notes: &mut Vec<String>,
) -> Result<Range, SubsetError> {
    let n = values.len();
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let step = if n > 1 {
        (values[1] - values[0]).abs()
    } else {
        0.0
    };
    let global = max - min + step >= LonLatBox::WHOLE_CIRCLE_DEG;
    let span = region.lon_span_deg();
    let west = crate::env::netcdf::into_turn(region.lon_west_deg(), min);
    let overlap = |w: f64| (w + span).min(max) - w.max(min);
    let west = [west, west - 360.0]
        .into_iter()
        .max_by(|a, b| overlap(*a).total_cmp(&overlap(*b)))
        .unwrap_or(west);
    if global && (span >= 360.0 || west < min || west + span > max) {
        notes.push(format!(
            "the region {region} crosses the dataset's longitude seam (its longitudes run from \
             {} to {}): every longitude is requested",
            deg(min),
            deg(max)
        ));
        return Ok(node_values(0, n - 1, values));
    }
    let (lo, hi) = window_range(values, west, west + span, "longitudes", &deg, notes)?;
    Ok(node_values(lo, hi, values))
}
