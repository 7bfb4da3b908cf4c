//! Writing a gridded current field as a CF-NetCDF file (`glidepath data export-scenario`), so
//! the built-in scenario can feed any NetCDF tool, and glidepath's reader can be benchmarked on
//! a MEDSEA-like file.

use super::NetcdfError;
use crate::env::grid::currents::GridCurrentField;
use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteOptions};
use std::path::Path;

fn failed(path: &Path, e: impl std::fmt::Display) -> NetcdfError {
    NetcdfError::Content {
        path: path.display().to_string(),
        message: format!("cannot write: {e}"),
    }
}

/// Writes `field` to `path` as CF-1.8 (`uo`, `vo` float32, NaN fill; time in seconds since
/// 1970; depth positive down).
pub fn write_currents(
    field: &GridCurrentField,
    path: &Path,
    title: &str,
) -> Result<(), NetcdfError> {
    let e = |err: netcdf_writer::Error| failed(path, err);
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let (t, z, y, x) = (
        field.time_axis(),
        field.depth_axis(),
        field.lat_axis(),
        field.lon_axis(),
    );
    let mut b = NcFileBuilder::new();
    b.add_attribute("Conventions", s("CF-1.8")).map_err(e)?;
    b.add_attribute("title", s(title)).map_err(e)?;
    let dt = b.add_dimension("time", t.len() as u64).map_err(e)?;
    let dz = b.add_dimension("depth", z.len() as u64).map_err(e)?;
    let dy = b.add_dimension("latitude", y.len() as u64).map_err(e)?;
    let dx = b.add_dimension("longitude", x.len() as u64).map_err(e)?;
    for (name, dim, values, attrs) in [
        (
            "time",
            dt,
            t.values(),
            vec![
                ("standard_name", "time"),
                ("units", "seconds since 1970-01-01 00:00:00"),
                ("calendar", "standard"),
                ("axis", "T"),
            ],
        ),
        (
            "depth",
            dz,
            z.values(),
            vec![
                ("standard_name", "depth"),
                ("units", "m"),
                ("positive", "down"),
                ("axis", "Z"),
            ],
        ),
        (
            "latitude",
            dy,
            y.values(),
            vec![
                ("standard_name", "latitude"),
                ("units", "degrees_north"),
                ("axis", "Y"),
            ],
        ),
        (
            "longitude",
            dx,
            x.values(),
            vec![
                ("standard_name", "longitude"),
                ("units", "degrees_east"),
                ("axis", "X"),
            ],
        ),
    ] {
        let v = b.add_variable::<f64>(name, &[dim]).map_err(e)?;
        for (k, val) in attrs {
            b.add_variable_attribute(v, k, s(val)).map_err(e)?;
        }
        b.write_variable(v, values).map_err(e)?;
    }
    let n = t.len() * z.len() * y.len() * x.len();
    let (mut east, mut north) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for it in 0..t.len() {
        for iz in 0..z.len() {
            for iy in 0..y.len() {
                for ix in 0..x.len() {
                    let (u, v) = field.node(it, iz, iy, ix);
                    east.push(u);
                    north.push(v);
                }
            }
        }
    }
    for (name, standard, values) in [
        ("uo", "eastward_sea_water_velocity", east),
        ("vo", "northward_sea_water_velocity", north),
    ] {
        let v = b.add_variable::<f32>(name, &[dt, dz, dy, dx]).map_err(e)?;
        b.add_variable_attribute(v, "standard_name", s(standard))
            .map_err(e)?;
        b.add_variable_attribute(v, "units", s("m s-1"))
            .map_err(e)?;
        b.set_variable_fill_value(v, f32::NAN).map_err(e)?;
        b.write_variable(v, &values).map_err(e)?;
    }
    let tmp = path.with_extension("nc.tmp");
    let file = std::fs::File::create(&tmp).map_err(|err| failed(path, err))?;
    b.write(std::io::BufWriter::new(file), NcWriteOptions::default())
        .map_err(e)?;
    std::fs::rename(&tmp, path).map_err(|err| failed(path, err))?;
    Ok(())
}
