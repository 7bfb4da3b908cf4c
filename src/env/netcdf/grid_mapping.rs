//! A variable's `grid_mapping`: which CF grid mappings glidepath reads (rotated pole, Lambert
//! conformal conic, polar stereographic, Mercator, transverse Mercator) and their parameters.

use super::{NetcdfError, Source, attr_f64, attr_string, content};
use netcdf_reader::types::NcVariable;

/// The grid a variable's `grid_mapping` names: `None` for plain latitude/longitude, the pole
/// of a rotated-pole grid, or a map projection (Lambert conformal conic, polar stereographic,
/// Mercator, transverse Mercator); an error for others.
pub(crate) fn grid_mapping(
    src: &Source,
    var: &NcVariable,
) -> Result<Option<crate::env::projection::GridMapping>, NetcdfError> {
    use crate::env::projection::{GridMapping, MapProjection};
    let axis_standard = |want: &str| {
        var.dimensions().iter().any(|d| {
            src.file
                .variable(&d.name)
                .ok()
                .and_then(|v| attr_string(v, "standard_name"))
                .is_some_and(|s| s.starts_with(want))
        })
    };
    let Some(name) = attr_string(var, "grid_mapping") else {
        if axis_standard("grid_l") {
            return Err(content(
                &src.path,
                format!(
                    "'{}' is on grid_latitude/grid_longitude axes but names no grid_mapping giving the rotated pole",
                    var.name()
                ),
            ));
        }
        return Ok(None);
    };
    let mapping = src.file.variable(&name).map_err(|_| {
        content(
            &src.path,
            format!(
                "grid_mapping '{name}' of '{}' is not in the file",
                var.name()
            ),
        )
    })?;
    let get = |k: &str| attr_f64(mapping, k).filter(|v| v.is_finite());
    let list = |k: &str| {
        mapping
            .attribute(k)
            .and_then(|a| a.value.as_f64_vec())
            .unwrap_or_default()
    };
    let kind = attr_string(mapping, "grid_mapping_name").unwrap_or_default();
    let need = |k: &str| {
        get(k).ok_or_else(|| {
            content(
                &src.path,
                format!("grid_mapping '{name}' ({kind}) lacks '{k}'"),
            )
        })
    };
    // The figure of the Earth: a sphere, an ellipsoid, or WGS84 when the file is silent.
    let earth = match (
        get("earth_radius"),
        get("semi_major_axis"),
        get("inverse_flattening"),
        get("semi_minor_axis"),
    ) {
        (Some(r), _, _, _) => format!("+R={r}"),
        (None, Some(a), Some(rf), _) if rf > 0.0 => format!("+a={a} +rf={rf}"),
        (None, Some(a), _, Some(b)) => format!("+a={a} +b={b}"),
        (None, Some(a), _, None) => format!("+R={a}"),
        _ => "+ellps=WGS84".to_string(),
    };
    let offsets = format!(
        "+x_0={} +y_0={}",
        get("false_easting").unwrap_or(0.0),
        get("false_northing").unwrap_or(0.0)
    );
    let definition = match kind.as_str() {
        "latitude_longitude" => return Ok(None),
        "rotated_latitude_longitude" => {
            return Ok(Some(GridMapping::RotatedPole(crate::geo::RotatedPole {
                pole_lat_deg: need("grid_north_pole_latitude")?,
                pole_lon_deg: need("grid_north_pole_longitude")?,
                north_pole_grid_lon_deg: get("north_pole_grid_longitude").unwrap_or(0.0),
            })));
        }
        "lambert_conformal_conic" => {
            let sp = list("standard_parallel");
            let (sp1, sp2) = match sp.as_slice() {
                [a] => (*a, *a),
                [a, b, ..] => (*a, *b),
                [] => {
                    return Err(content(
                        &src.path,
                        format!(
                            "grid_mapping '{name}' (lambert_conformal_conic) lacks 'standard_parallel'"
                        ),
                    ));
                }
            };
            format!(
                "+proj=lcc +lat_1={sp1} +lat_2={sp2} +lat_0={} +lon_0={} {offsets} {earth} +units=m +no_defs",
                need("latitude_of_projection_origin")?,
                need("longitude_of_central_meridian")?
            )
        }
        "polar_stereographic" => {
            let lat_0 = need("latitude_of_projection_origin")?;
            let lon_0 = get("straight_vertical_longitude_from_pole")
                .or(get("longitude_of_projection_origin"))
                .unwrap_or(0.0);
            match (
                list("standard_parallel").first(),
                get("scale_factor_at_projection_origin"),
            ) {
                (Some(ts), _) => format!(
                    "+proj=stere +lat_0={lat_0} +lat_ts={ts} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs"
                ),
                (None, k) => format!(
                    "+proj=stere +lat_0={lat_0} +lon_0={lon_0} +k_0={} {offsets} {earth} +units=m +no_defs",
                    k.unwrap_or(1.0)
                ),
            }
        }
        "mercator" => {
            let lon_0 = get("longitude_of_projection_origin").unwrap_or(0.0);
            match (
                list("standard_parallel").first(),
                get("scale_factor_at_projection_origin"),
            ) {
                (Some(ts), _) => format!(
                    "+proj=merc +lat_ts={ts} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs"
                ),
                (None, k) => format!(
                    "+proj=merc +k_0={} +lon_0={lon_0} {offsets} {earth} +units=m +no_defs",
                    k.unwrap_or(1.0)
                ),
            }
        }
        "transverse_mercator" => format!(
            "+proj=tmerc +lat_0={} +lon_0={} +k_0={} {offsets} {earth} +units=m +no_defs",
            get("latitude_of_projection_origin").unwrap_or(0.0),
            need("longitude_of_central_meridian")?,
            get("scale_factor_at_central_meridian").unwrap_or(1.0)
        ),
        other => {
            return Err(content(
                &src.path,
                format!(
                    "'{}' is on a '{other}' grid: glidepath reads latitude/longitude, rotated-pole, Lambert conformal, polar stereographic, Mercator and transverse Mercator grids; regrid first (e.g. `cdo remapbil`)",
                    var.name()
                ),
            ));
        }
    };
    // Projected axes in metres or kilometres.
    let units_per_m = var
        .dimensions()
        .iter()
        .filter_map(|d| src.file.variable(&d.name).ok())
        .find(|v| {
            attr_string(v, "standard_name").is_some_and(|s| s == "projection_x_coordinate")
                || v.name() == "x"
        })
        .and_then(|v| attr_string(v, "units"))
        .map_or(1.0, |u| {
            if u.eq_ignore_ascii_case("km") {
                0.001
            } else {
                1.0
            }
        });
    let projection =
        MapProjection::new(&definition, units_per_m).map_err(|e| content(&src.path, e))?;
    Ok(Some(GridMapping::Projected(Box::new(projection))))
}
