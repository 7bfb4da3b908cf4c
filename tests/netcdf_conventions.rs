//! NetCDF conventions, on files the tests write themselves (`netcdf-writer`): descending
//! latitude, 0..360 longitude, packed int16 with fill values, the noleap calendar, depth
//! positive up, scalar depth, several files in time, components in separate files; and broken
//! input: a truncated file, wrong variable names, NaN axes, grids that do not match.

use glidepath::env::CurrentField;
use glidepath::env::netcdf::{NetcdfError, Region, bathymetry, currents, inspect};
use glidepath::geo::GeoPoint;
use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteOptions};
use std::path::{Path, PathBuf};

/// What a fixture holds. Values are analytic so any cell can be checked: u = 0.01 lon + 0.1 lat
/// (lon as stored in the file), v = −0.01 depth + day (day = days since 2024-01-01), in m/s.
struct Fixture<'a> {
    lat: Vec<f64>,
    lon: Vec<f64>,
    /// `None`: no depth dimension.
    depth: Option<Vec<f64>>,
    depth_positive: &'a str,
    /// A scalar `depth` variable (surface products).
    scalar_depth: bool,
    times: Vec<f64>,
    time_units: &'a str,
    calendar: Option<&'a str>,
    /// (scale_factor, add_offset) for int16 storage.
    packed: Option<(f64, f64)>,
    names: (&'a str, &'a str),
    standard_names: bool,
    /// Write only the eastward (Some(true)), only the northward (Some(false)) or both.
    only: Option<bool>,
    /// Put longitude before latitude in the variables' dimensions.
    lon_first: bool,
    /// Cells (lat index, lon index) that are land: fill values at every time and depth.
    land: Vec<(usize, usize)>,
    /// Use the grid-relative standard names x/y_sea_water_velocity.
    grid_relative: bool,
}

impl Default for Fixture<'_> {
    fn default() -> Self {
        Self {
            lat: vec![42.0, 42.5, 43.0, 43.5],
            lon: vec![7.0, 7.5, 8.0, 8.5, 9.0],
            depth: Some(vec![1.0, 10.0, 100.0, 1000.0]),
            depth_positive: "down",
            scalar_depth: false,
            times: vec![0.0, 1.0, 2.0],
            time_units: "days since 2024-01-01 00:00:00",
            calendar: Some("standard"),
            packed: None,
            names: ("uo", "vo"),
            standard_names: true,
            only: None,
            lon_first: false,
            land: vec![],
            grid_relative: false,
        }
    }
}

fn expected(lat: f64, lon: f64, depth: f64, day: f64) -> (f64, f64) {
    (0.01 * lon + 0.1 * lat, -0.01 * depth + day)
}

const FILL_I16: i16 = -32767;
const FILL_F64: f64 = 1e20;

fn write(f: &Fixture, path: &Path) {
    let mut b = NcFileBuilder::new();
    let dt = b.add_dimension("time", f.times.len() as u64).unwrap();
    let dz = f
        .depth
        .as_ref()
        .map(|d| b.add_dimension("depth", d.len() as u64).unwrap());
    let dy = b.add_dimension("latitude", f.lat.len() as u64).unwrap();
    let dx = b.add_dimension("longitude", f.lon.len() as u64).unwrap();
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let t = b.add_variable::<f64>("time", &[dt]).unwrap();
    b.add_variable_attribute(t, "units", s(f.time_units))
        .unwrap();
    if let Some(c) = f.calendar {
        b.add_variable_attribute(t, "calendar", s(c)).unwrap();
    }
    b.write_variable(t, &f.times).unwrap();
    if let (Some(dz), Some(depth)) = (dz, &f.depth) {
        let z = b.add_variable::<f64>("depth", &[dz]).unwrap();
        b.add_variable_attribute(z, "positive", s(f.depth_positive))
            .unwrap();
        b.add_variable_attribute(z, "units", s("m")).unwrap();
        let sign = if f.depth_positive == "up" { -1.0 } else { 1.0 };
        b.write_variable(z, &depth.iter().map(|d| sign * d).collect::<Vec<_>>())
            .unwrap();
    }
    if f.scalar_depth {
        let z = b.add_variable::<f64>("depth", &[]).unwrap();
        b.add_variable_attribute(z, "positive", s("down")).unwrap();
        b.add_variable_attribute(z, "units", s("m")).unwrap();
        b.write_variable(z, &[0.494]).unwrap();
    }
    let y = b.add_variable::<f64>("latitude", &[dy]).unwrap();
    b.add_variable_attribute(y, "units", s("degrees_north"))
        .unwrap();
    b.write_variable(y, &f.lat).unwrap();
    let x = b.add_variable::<f64>("longitude", &[dx]).unwrap();
    b.add_variable_attribute(x, "units", s("degrees_east"))
        .unwrap();
    b.write_variable(x, &f.lon).unwrap();
    let mut dims = vec![dt];
    dims.extend(dz);
    if f.lon_first {
        dims.extend([dx, dy]);
    } else {
        dims.extend([dy, dx]);
    }
    let depth = f.depth.clone().unwrap_or(vec![0.0]);
    let standards = if f.grid_relative {
        ["x_sea_water_velocity", "y_sea_water_velocity"]
    } else {
        [
            "eastward_sea_water_velocity",
            "northward_sea_water_velocity",
        ]
    };
    for (component, name, standard) in [
        (0usize, f.names.0, standards[0]),
        (1, f.names.1, standards[1]),
    ] {
        if f.only.is_some_and(|east| east != (component == 0)) {
            continue;
        }
        let mut values = Vec::new();
        for &time in &f.times {
            let day = match f.time_units {
                u if u.starts_with("hours") => time / 24.0,
                _ => time,
            };
            for &z in &depth {
                let mut plane = vec![vec![0.0; f.lon.len()]; f.lat.len()];
                for (iy, &la) in f.lat.iter().enumerate() {
                    for (ix, &lo) in f.lon.iter().enumerate() {
                        let (u, v) = expected(la, lo, z, day);
                        plane[iy][ix] = if f.land.contains(&(iy, ix)) {
                            f64::NAN
                        } else if component == 0 {
                            u
                        } else {
                            v
                        };
                    }
                }
                if f.lon_first {
                    for ix in 0..f.lon.len() {
                        for row in &plane {
                            values.push(row[ix]);
                        }
                    }
                } else {
                    values.extend(plane.into_iter().flatten());
                }
            }
        }
        match f.packed {
            Some((scale, offset)) => {
                let var = b.add_variable::<i16>(name, &dims).unwrap();
                if f.standard_names {
                    b.add_variable_attribute(var, "standard_name", s(standard))
                        .unwrap();
                }
                b.add_variable_attribute(var, "scale_factor", NcAttrValue::Doubles(vec![scale]))
                    .unwrap();
                b.add_variable_attribute(var, "add_offset", NcAttrValue::Doubles(vec![offset]))
                    .unwrap();
                b.set_variable_fill_value(var, FILL_I16).unwrap();
                let packed: Vec<i16> = values
                    .iter()
                    .map(|v| {
                        if v.is_nan() {
                            FILL_I16
                        } else {
                            ((v - offset) / scale).round() as i16
                        }
                    })
                    .collect();
                b.write_variable(var, &packed).unwrap();
            }
            None => {
                let var = b.add_variable::<f64>(name, &dims).unwrap();
                if f.standard_names {
                    b.add_variable_attribute(var, "standard_name", s(standard))
                        .unwrap();
                }
                b.set_variable_fill_value(var, FILL_F64).unwrap();
                let filled: Vec<f64> = values
                    .iter()
                    .map(|v| if v.is_nan() { FILL_F64 } else { *v })
                    .collect();
                b.write_variable(var, &filled).unwrap();
            }
        }
    }
    b.write(
        std::fs::File::create(path).unwrap(),
        NcWriteOptions::default(),
    )
    .unwrap();
}

fn fixture(dir: &Path, name: &str, f: &Fixture) -> PathBuf {
    let p = dir.join(name);
    write(f, &p);
    p
}

fn load(paths: &[PathBuf]) -> glidepath::env::grid::currents::GridCurrentField {
    currents::load_currents(
        paths,
        None,
        None,
        currents::Window {
            region: None,
            time: None,
        },
    )
    .unwrap()
    .0
}

const DAY: f64 = 86_400.0;
const JAN1: f64 = 1_704_067_200.0; // 2024-01-01T00:00:00Z

fn assert_close(got: glidepath::env::Current, want: (f64, f64), what: &str) {
    assert!(
        (got.east_mps - want.0).abs() < 1e-4 && (got.north_mps - want.1).abs() < 1e-4,
        "{what}: got {got:?}, want {want:?}"
    );
}

#[test]
fn a_plain_file_reads_exactly_and_interpolates() {
    let dir = tempfile::tempdir().unwrap();
    let p = fixture(dir.path(), "plain.nc", &Fixture::default());
    let f = load(&[p]);
    assert_close(
        f.current_at(JAN1 + DAY, 100.0, GeoPoint::new(43.0, 8.0)),
        expected(43.0, 8.0, 100.0, 1.0),
        "node",
    );
    // Multilinear between nodes reproduces the (linear) analytic field.
    assert_close(
        f.current_at(JAN1 + 1.5 * DAY, 55.0, GeoPoint::new(42.7, 7.2)),
        expected(42.7, 7.2, 55.0, 1.5),
        "between nodes",
    );
    assert_eq!(f.depth_levels_m(), &[1.0, 10.0, 100.0, 1000.0]);
}

#[test]
fn descending_latitude_and_lon_lat_order_are_normalised() {
    let dir = tempfile::tempdir().unwrap();
    let p = fixture(
        dir.path(),
        "desc.nc",
        &Fixture {
            lat: vec![43.5, 43.0, 42.5, 42.0],
            lon_first: true,
            ..Fixture::default()
        },
    );
    let f = load(std::slice::from_ref(&p));
    assert_close(
        f.current_at(JAN1, 10.0, GeoPoint::new(43.5, 7.0)),
        expected(43.5, 7.0, 10.0, 0.0),
        "north-west corner",
    );
    assert_close(
        f.current_at(JAN1, 10.0, GeoPoint::new(42.25, 8.75)),
        expected(42.25, 8.75, 10.0, 0.0),
        "interior",
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&p).unwrap() else {
        panic!("currents")
    };
    assert!(r.lat_descending && r.dimensions == ["time", "depth", "longitude", "latitude"]);
}

#[test]
fn longitudes_0_to_360_answer_western_queries() {
    let dir = tempfile::tempdir().unwrap();
    // 350°..10° would not be monotonic; a product in 0..360 covering 340..355 is.
    let lon = vec![340.0, 345.0, 350.0, 355.0];
    let p = fixture(
        dir.path(),
        "east360.nc",
        &Fixture {
            lon,
            ..Fixture::default()
        },
    );
    let f = load(std::slice::from_ref(&p));
    // −12.5 °E is 347.5 °E.
    assert_close(
        f.current_at(JAN1, 1.0, GeoPoint::new(42.5, -12.5)),
        expected(42.5, 347.5, 1.0, 0.0),
        "−12.5°",
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&p).unwrap() else {
        panic!("currents")
    };
    assert!(r.lon_0_360);
    assert_eq!(
        (r.extent.lon_west_deg, r.extent.lon_east_deg),
        (-20.0, -5.0)
    );
}

#[test]
fn a_plan_across_the_antimeridian_reads_both_sides() {
    let dir = tempfile::tempdir().unwrap();
    let lon = vec![170.0, 175.0, 180.0, 185.0, 190.0];
    let p = fixture(
        dir.path(),
        "pacific.nc",
        &Fixture {
            lon,
            ..Fixture::default()
        },
    );
    let region = Region::around(
        &[GeoPoint::new(42.5, 176.0), GeoPoint::new(43.0, -176.0)],
        0.5,
    );
    let (f, _) =
        currents::load_currents(&[p], None, None, currents::Window { region, time: None }).unwrap();
    // −176 °E is 184 °E in the file.
    assert_close(
        f.current_at(JAN1, 1.0, GeoPoint::new(43.0, -176.0)),
        expected(43.0, 184.0, 1.0, 0.0),
        "east of the antimeridian",
    );
    assert_close(
        f.current_at(JAN1, 1.0, GeoPoint::new(42.5, 176.0)),
        expected(42.5, 176.0, 1.0, 0.0),
        "west of it",
    );
}

#[test]
fn packed_int16_with_fill_values_unpacks_and_masks() {
    let dir = tempfile::tempdir().unwrap();
    let p = fixture(
        dir.path(),
        "packed.nc",
        &Fixture {
            packed: Some((0.001, 5.0)),
            land: vec![(3, 4)],
            ..Fixture::default()
        },
    );
    let f = load(std::slice::from_ref(&p));
    // Packed to 0.001 m/s: unpacked values agree to half a step.
    let c = f.current_at(JAN1 + DAY, 10.0, GeoPoint::new(42.5, 7.5));
    let want = expected(42.5, 7.5, 10.0, 1.0);
    assert!(
        (c.east_mps - want.0).abs() <= 0.0005 + 1e-9
            && (c.north_mps - want.1).abs() <= 0.0005 + 1e-9,
        "{c:?} {want:?}"
    );
    // The land cell is NaN in storage and never reaches the glider.
    let (u, v) = f.node(0, 0, 3, 4);
    assert!(u.is_nan() && v.is_nan());
    let on_land = f.current_at(JAN1, 1.0, GeoPoint::new(43.5, 9.0));
    assert!(on_land.east_mps.is_finite());
    // Next to it, only the valid neighbours count: the result stays within their values.
    let near = f.current_at(JAN1, 1.0, GeoPoint::new(43.4, 8.9));
    let neighbours = [
        expected(43.0, 8.5, 1.0, 0.0).0,
        expected(43.0, 9.0, 1.0, 0.0).0,
        expected(43.5, 8.5, 1.0, 0.0).0,
    ];
    assert!(
        near.east_mps >= neighbours[0] - 1e-3 && near.east_mps <= neighbours[2] + 1e-3,
        "{near:?} {neighbours:?}"
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&p).unwrap() else {
        panic!("currents")
    };
    assert!(
        r.packing.as_deref().unwrap().contains("0.001"),
        "{:?}",
        r.packing
    );
}

#[test]
fn the_noleap_calendar_and_hours_decode() {
    let dir = tempfile::tempdir().unwrap();
    // In noleap, 2023-02-28 + 1 day is 2023-03-01 and there is no 29 February: day 59 of 2023
    // is 1 March. Hours since 2023-02-28, noleap: 24 h is 2023-03-01T00:00Z.
    let p = fixture(
        dir.path(),
        "noleap.nc",
        &Fixture {
            times: vec![0.0, 24.0, 48.0],
            time_units: "hours since 2023-02-28 00:00:00",
            calendar: Some("noleap"),
            ..Fixture::default()
        },
    );
    let f = load(&[p]);
    let times = f.time_axis().values();
    assert_eq!(times[1], 1_677_628_800.0, "2023-03-01T00:00:00Z");
    let p = fixture(
        dir.path(),
        "360.nc",
        &Fixture {
            times: vec![0.0, 30.0],
            time_units: "days since 2024-01-01",
            calendar: Some("360_day"),
            ..Fixture::default()
        },
    );
    // 30 days in a 360-day calendar is 1 February.
    let f = load(&[p]);
    assert_eq!(
        f.time_axis().values()[1],
        1_706_745_600.0,
        "2024-02-01T00:00:00Z"
    );
    let bad = fixture(
        dir.path(),
        "cal.nc",
        &Fixture {
            calendar: Some("martian"),
            ..Fixture::default()
        },
    );
    let err = currents::load_currents(
        &[bad],
        None,
        None,
        currents::Window {
            region: None,
            time: None,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("martian"), "{err}");
}

#[test]
fn depth_positive_up_and_surface_products() {
    let dir = tempfile::tempdir().unwrap();
    let up = fixture(
        dir.path(),
        "up.nc",
        &Fixture {
            depth_positive: "up",
            ..Fixture::default()
        },
    );
    let f = load(&[up]);
    assert_eq!(f.depth_levels_m(), &[1.0, 10.0, 100.0, 1000.0]);
    assert_close(
        f.current_at(JAN1, 100.0, GeoPoint::new(43.0, 8.0)),
        expected(43.0, 8.0, 100.0, 0.0),
        "depth 100 m",
    );
    let surface = fixture(
        dir.path(),
        "surface.nc",
        &Fixture {
            depth: None,
            scalar_depth: true,
            ..Fixture::default()
        },
    );
    let f = load(std::slice::from_ref(&surface));
    // A surface field applies at every depth.
    let (a, b) = (
        f.current_at(JAN1, 0.0, GeoPoint::new(43.0, 8.0)),
        f.current_at(JAN1, 900.0, GeoPoint::new(43.0, 8.0)),
    );
    assert_eq!(a, b);
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&surface).unwrap() else {
        panic!("currents")
    };
    assert!(r.surface_only && r.notes.iter().any(|n| n.contains("every depth")));
}

#[test]
fn several_files_form_one_series_and_components_may_be_apart() {
    let dir = tempfile::tempdir().unwrap();
    let a = fixture(
        dir.path(),
        "day-a.nc",
        &Fixture {
            times: vec![0.0, 1.0],
            ..Fixture::default()
        },
    );
    let b = fixture(
        dir.path(),
        "day-b.nc",
        &Fixture {
            times: vec![2.0, 3.0],
            ..Fixture::default()
        },
    );
    let pattern = format!("{}/day-*.nc", dir.path().display());
    let paths = glidepath::env::netcdf::expand_paths(&[pattern]).unwrap();
    assert_eq!(paths, vec![a.clone(), b.clone()]);
    let f = load(&paths);
    assert_eq!(f.time_axis().len(), 4);
    assert_close(
        f.current_at(JAN1 + 1.5 * DAY, 10.0, GeoPoint::new(43.0, 8.0)),
        expected(43.0, 8.0, 10.0, 1.5),
        "across the file boundary",
    );
    // A window reads only the files it needs (plus the neighbours for interpolation).
    let (w, _) = currents::load_currents(
        &paths,
        None,
        None,
        currents::Window {
            region: None,
            time: Some((JAN1 + 2.2 * DAY, JAN1 + 2.8 * DAY)),
        },
    )
    .unwrap();
    assert!(w.time_axis().len() <= 3 && w.time_axis().first() <= JAN1 + 2.0 * DAY);
    // Eastward and northward in separate files, with other names.
    let u = fixture(
        dir.path(),
        "u.nc",
        &Fixture {
            names: ("water_u", "water_v"),
            only: Some(true),
            standard_names: false,
            ..Fixture::default()
        },
    );
    let v = fixture(
        dir.path(),
        "v.nc",
        &Fixture {
            names: ("water_u", "water_v"),
            only: Some(false),
            standard_names: false,
            ..Fixture::default()
        },
    );
    let f = load(&[u, v]);
    assert_close(
        f.current_at(JAN1 + DAY, 10.0, GeoPoint::new(42.5, 8.5)),
        expected(42.5, 8.5, 10.0, 1.0),
        "split components",
    );
}

#[test]
fn explicit_variable_names_and_wrong_ones() {
    let dir = tempfile::tempdir().unwrap();
    let p = fixture(
        dir.path(),
        "odd.nc",
        &Fixture {
            names: ("east_c", "north_c"),
            standard_names: false,
            ..Fixture::default()
        },
    );
    let err = currents::load_currents(
        std::slice::from_ref(&p),
        None,
        None,
        currents::Window {
            region: None,
            time: None,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("no current components") && err.contains("east_c"),
        "{err}"
    );
    let (f, _) = currents::load_currents(
        std::slice::from_ref(&p),
        Some("east_c"),
        Some("north_c"),
        currents::Window {
            region: None,
            time: None,
        },
    )
    .unwrap();
    assert_close(
        f.current_at(JAN1, 1.0, GeoPoint::new(42.0, 7.0)),
        expected(42.0, 7.0, 1.0, 0.0),
        "named",
    );
    let err = currents::load_currents(
        &[p],
        Some("eastish"),
        None,
        currents::Window {
            region: None,
            time: None,
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("eastish"), "{err}");
}

fn expect_error(result: Result<impl std::fmt::Debug, NetcdfError>, needles: &[&str]) {
    let err = result.expect_err("should be refused").to_string();
    for n in needles {
        assert!(err.contains(n), "'{err}' does not mention '{n}'");
    }
}

#[test]
fn broken_input_gives_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let window = currents::Window {
        region: None,
        time: None,
    };
    // Truncated: half a good file.
    let good = fixture(dir.path(), "good.nc", &Fixture::default());
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.nc");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    expect_error(
        currents::load_currents(std::slice::from_ref(&cut), None, None, window),
        &["cut.nc"],
    );
    expect_error(inspect(&cut), &["cut.nc"]);
    // Not NetCDF at all, and not there.
    let text = dir.path().join("notes.nc");
    std::fs::write(&text, "hello").unwrap();
    expect_error(inspect(&text), &["notes.nc", "cannot open"]);
    expect_error(inspect(&dir.path().join("missing.nc")), &["missing.nc"]);
    // NaN in an axis.
    let nan = fixture(
        dir.path(),
        "nan.nc",
        &Fixture {
            lat: vec![42.0, f64::NAN, 43.0, 43.5],
            ..Fixture::default()
        },
    );
    expect_error(
        currents::load_currents(&[nan], None, None, window),
        &["latitude", "index 1"],
    );
    // Files that do not form one grid, or overlap in time.
    let other = fixture(
        dir.path(),
        "other.nc",
        &Fixture {
            lat: vec![40.0, 40.5, 41.0, 41.5],
            times: vec![5.0],
            ..Fixture::default()
        },
    );
    expect_error(
        currents::load_currents(&[good.clone(), other], None, None, window),
        &["same grid", "latitudes"],
    );
    let overlap = fixture(
        dir.path(),
        "overlap.nc",
        &Fixture {
            times: vec![2.0, 3.0],
            ..Fixture::default()
        },
    );
    expect_error(
        currents::load_currents(&[good.clone(), overlap], None, None, window),
        &["overlap in time"],
    );
    // Only one component.
    let u = fixture(
        dir.path(),
        "only-u.nc",
        &Fixture {
            only: Some(true),
            ..Fixture::default()
        },
    );
    expect_error(
        currents::load_currents(&[u], None, None, window),
        &["northward"],
    );
    // A bathymetry file given as currents and the other way round.
    expect_error(
        bathymetry::load_bathymetry(&good, None, None),
        &["good.nc", "bathymetry"],
    );
    expect_error(
        bathymetry::load_bathymetry(&good, Some("depthish"), None),
        &["depthish"],
    );
}

/// A GEBCO-like elevation grid (positive up, metres) or a `deptho`-like depth (positive down).
fn write_bathymetry(
    path: &Path,
    name: &str,
    standard: Option<&str>,
    units: &str,
    descending: bool,
    positive_down: bool,
) {
    let mut b = NcFileBuilder::new();
    let dy = b.add_dimension("lat", 3).unwrap();
    let dx = b.add_dimension("lon", 4).unwrap();
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let lat: Vec<f64> = if descending {
        vec![44.0, 43.0, 42.0]
    } else {
        vec![42.0, 43.0, 44.0]
    };
    let y = b.add_variable::<f64>("lat", &[dy]).unwrap();
    b.add_variable_attribute(y, "units", s("degrees_north"))
        .unwrap();
    b.write_variable(y, &lat).unwrap();
    let x = b.add_variable::<f64>("lon", &[dx]).unwrap();
    b.add_variable_attribute(x, "units", s("degrees_east"))
        .unwrap();
    b.write_variable(x, &[7.0, 8.0, 9.0, 10.0]).unwrap();
    let v = b.add_variable::<f32>(name, &[dy, dx]).unwrap();
    if let Some(st) = standard {
        b.add_variable_attribute(v, "standard_name", s(st)).unwrap();
    }
    b.add_variable_attribute(v, "units", s(units)).unwrap();
    let scale = if units == "km" { 0.001 } else { 1.0 };
    let mut values = Vec::new();
    for la in &lat {
        for lo in [7.0, 8.0, 9.0, 10.0] {
            // Depth 100·lat + lon metres, positive down; the first column is land (200 m up).
            let depth = if lo == 7.0 { -200.0 } else { 100.0 * la + lo };
            let stored = if positive_down { depth } else { -depth };
            values.push((stored * scale) as f32);
        }
    }
    b.write_variable(v, &values).unwrap();
    b.write(
        std::fs::File::create(path).unwrap(),
        NcWriteOptions::default(),
    )
    .unwrap();
}

#[test]
fn bathymetry_conventions() {
    let dir = tempfile::tempdir().unwrap();
    use glidepath::env::Bathymetry;
    for (name, standard, units, descending, down) in [
        ("elevation", None, "m", false, false),
        ("z", None, "km", true, false),
        (
            "deptho",
            Some("sea_floor_depth_below_geoid"),
            "m",
            false,
            true,
        ),
        ("Band1", None, "m", true, false),
    ] {
        let p = dir.path().join(format!("{name}.nc"));
        write_bathymetry(&p, name, standard, units, descending, down);
        let (grid, found) = bathymetry::load_bathymetry(&p, None, None).unwrap();
        let at = |lat, lon| grid.seabed_depth_m(GeoPoint::new(lat, lon)).unwrap();
        assert!(
            (at(43.0, 9.0) - 4309.0).abs() < 0.01,
            "{name}: {} ({found:?})",
            at(43.0, 9.0)
        );
        assert!(at(43.0, 7.0) < 0.0, "{name}: land is negative depth");
        let r = bathymetry::inspect_bathymetry(&p, None).unwrap();
        assert_eq!((r.depth_min_m, r.depth_max_m), (4208.0, 4410.0), "{name}");
        assert_eq!(r.land_cells, 3, "{name}");
    }
}

#[test]
fn the_exported_scenario_reads_back_and_flies_the_same_mission() {
    use glidepath::dive::NoSteps;
    use glidepath::env::Environment;
    use glidepath::mission::scenarios;
    use glidepath::mission::{MissionState, run_mission};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ligurian.nc");
    let plan = scenarios::nice_calvi();
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(6).unwrap();
    glidepath::env::netcdf::export::write_currents(&grid, &path, "test").unwrap();
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&path).unwrap() else {
        panic!("currents")
    };
    assert_eq!(
        (r.depth_levels_m.len(), r.time_count, r.time_step_s),
        (74, 6, Some(86_400.0))
    );
    let vehicle = glidepath::vehicle::seaexplorer::SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
    let points: Vec<_> = resolved.waypoints.iter().map(|w| w.0).collect();
    let window = currents::Window {
        region: Region::around(&points, 0.3),
        time: Some((
            resolved.start_time_s - DAY,
            resolved.start_time_s + 5.0 * DAY,
        )),
    };
    let (from_file, loaded) = currents::load_currents(&[path], None, None, window).unwrap();
    assert!(
        loaded.loaded_cells < 6 * 74 * 61 * 80,
        "a window reads less than the whole file"
    );
    let run = |f: &dyn glidepath::env::CurrentField| {
        run_mission(
            &resolved,
            &vehicle,
            Environment::new(f, &sea),
            MissionState::at_launch(&resolved),
            &mut NoSteps,
        )
        .metrics
    };
    let (a, b) = (run(&grid), run(&from_file));
    assert_eq!(a.dives, b.dives);
    assert_eq!(a.end_time_s, b.end_time_s);
    assert_eq!(a.energy_left_percent, b.energy_left_percent);
}

#[test]
fn grid_relative_components_on_a_lon_lat_grid_are_east_and_north() {
    let dir = tempfile::tempdir().unwrap();
    let p = fixture(
        dir.path(),
        "xy.nc",
        &Fixture {
            names: ("ux", "vy"),
            grid_relative: true,
            ..Fixture::default()
        },
    );
    let f = load(std::slice::from_ref(&p));
    assert_close(
        f.current_at(JAN1, 10.0, GeoPoint::new(43.0, 8.0)),
        expected(43.0, 8.0, 10.0, 0.0),
        "x/y as east/north",
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&p).unwrap() else {
        panic!("currents")
    };
    assert!(
        r.east.found_by.contains("grid-relative")
            && r.notes.iter().any(|n| n.contains("east/north")),
        "{r:?}"
    );
}

#[test]
fn projected_grids_are_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("projected.nc");
    let mut b = NcFileBuilder::new();
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let dy = b.add_dimension("y", 2).unwrap();
    let dx = b.add_dimension("x", 3).unwrap();
    for (name, dim, n) in [("y", dy, 2), ("x", dx, 3)] {
        let v = b.add_variable::<f64>(name, &[dim]).unwrap();
        b.add_variable_attribute(v, "units", s("m")).unwrap();
        b.write_variable(v, &(0..n).map(|i| 1000.0 * i as f64).collect::<Vec<_>>())
            .unwrap();
    }
    for (name, standard) in [("u", "x_sea_water_velocity"), ("v", "y_sea_water_velocity")] {
        let v = b.add_variable::<f64>(name, &[dy, dx]).unwrap();
        b.add_variable_attribute(v, "standard_name", s(standard))
            .unwrap();
        b.write_variable(v, &[0.1; 6]).unwrap();
    }
    b.write(
        std::fs::File::create(&path).unwrap(),
        NcWriteOptions::default(),
    )
    .unwrap();
    expect_error(
        currents::load_currents(
            &[path],
            None,
            None,
            currents::Window {
                region: None,
                time: None,
            },
        ),
        &["projected or curvilinear", "regrid"],
    );
}

#[test]
fn rotated_pole_grids_rotate_positions_and_grid_relative_components() {
    use glidepath::geo::RotatedPole;
    // EURO-CORDEX's pole; its rotation is checked against PROJ in geo.rs.
    let pole = RotatedPole {
        pole_lat_deg: 39.25,
        pole_lon_deg: -162.0,
        north_pole_grid_lon_deg: 0.0,
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rotated.nc");
    let rl: Vec<f64> = (-3..=3).map(|i| i as f64).collect();
    // A uniform true current, 0.3 m/s east and 0.1 m/s south, in grid-relative components.
    let (east, north) = (0.3, -0.1);
    let (u, v) = grid_relative(
        &glidepath::env::projection::GridMapping::RotatedPole(pole),
        &rl,
        &rl,
        east,
        north,
    );
    let d = |v: f64| NcAttrValue::Doubles(vec![v]);
    let mapping = [
        (
            "grid_mapping_name",
            NcAttrValue::Chars("rotated_latitude_longitude".into()),
        ),
        ("grid_north_pole_latitude", d(39.25)),
        ("grid_north_pole_longitude", d(-162.0)),
    ];
    mapped_file(
        &path,
        [
            ("rlat", "grid_latitude", "degrees"),
            ("rlon", "grid_longitude", "degrees"),
        ],
        &rl,
        &rl,
        &mapping,
        &u,
        &v,
    );

    let f = load(std::slice::from_ref(&path));
    assert_eq!(
        f.grid_mapping(),
        Some(&glidepath::env::projection::GridMapping::RotatedPole(pole))
    );
    // At every node the true current comes back (to f32 storage); between nodes to within the change of the
    // grid's orientation across a cell.
    for &(la, lo) in &[(0.0, 0.0), (2.0, -3.0), (-3.0, 1.0)] {
        let c = f.current_at(JAN1, 50.0, pole.to_geographic(la, lo));
        assert!(
            (c.east_mps - east).abs() < 1e-6 && (c.north_mps - north).abs() < 1e-6,
            "node ({la}, {lo}): {c:?}"
        );
    }
    // Rotated (0, 0) is 50.75 °N, 18 °E; halfway between nodes near there:
    let c = f.current_at(JAN1, 50.0, GeoPoint::new(51.0, 18.4));
    assert!(
        (c.east_mps - east).abs() < 5e-3 && (c.north_mps - north).abs() < 5e-3,
        "{c:?}"
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&path).unwrap() else {
        panic!("currents")
    };
    assert!(
        r.grid_mapping
            .as_deref()
            .is_some_and(|m| m.contains("rotated pole"))
            && r.notes.iter().any(|n| n.contains("rotated pole")),
        "{:?}",
        r.notes
    );
    // The extents are geographic: the grid spans about 47.7–53.8 °N around 18 °E.
    assert!(
        r.extent.lat_south_deg > 47.0
            && r.extent.lat_north_deg < 54.5
            && r.extent.lon_west_deg < 14.0
            && r.extent.lon_east_deg > 22.0,
        "{r:?}"
    );
}

#[test]
fn lambert_conformal_grids_map_positions_and_components() {
    use glidepath::env::projection::GridMapping;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lcc.nc");
    // A 3 km grid, axes in km, on a Lambert projection centred on −80°, its origin put 1500 km
    // west of that meridian with a false easting, where the grid is turned by about 10°.
    let xs: Vec<f64> = (-4..=4).map(|i| 3.0 * i as f64).collect();
    let projection = glidepath::env::projection::MapProjection::new(
        "+proj=lcc +lat_1=38.5 +lat_2=38.5 +lat_0=38.5 +lon_0=-80 +x_0=1500000 +y_0=0 +ellps=WGS84 +units=m +no_defs",
        0.001,
    )
    .unwrap();
    let mapping = GridMapping::Projected(Box::new(projection));
    let (east, north) = (0.25, 0.05);
    let (u, v) = grid_relative(&mapping, &xs, &xs, east, north);
    let d = |v: f64| NcAttrValue::Doubles(vec![v]);
    let attrs = [
        (
            "grid_mapping_name",
            NcAttrValue::Chars("lambert_conformal_conic".into()),
        ),
        ("standard_parallel", d(38.5)),
        ("latitude_of_projection_origin", d(38.5)),
        ("longitude_of_central_meridian", d(-80.0)),
        ("false_easting", d(1_500_000.0)),
    ];
    mapped_file(
        &path,
        [
            ("y", "projection_y_coordinate", "km"),
            ("x", "projection_x_coordinate", "km"),
        ],
        &xs,
        &xs,
        &attrs,
        &u,
        &v,
    );

    let f = load(std::slice::from_ref(&path));
    let node = mapping.to_geographic(6.0, -9.0).unwrap();
    // The grid sits 1500 km west of its central meridian: about −97 °E, where it is turned.
    assert!(
        node.lon_deg < -95.0 && mapping.grid_north_bearing_deg(node).unwrap() < -8.0,
        "{node:?}"
    );
    let c = f.current_at(JAN1, 5.0, node);
    assert!(
        (c.east_mps - east).abs() < 1e-6 && (c.north_mps - north).abs() < 1e-6,
        "{c:?}"
    );
    let glidepath::env::netcdf::Inspection::Currents(r) = inspect(&path).unwrap() else {
        panic!("currents")
    };
    assert!(
        r.grid_mapping
            .as_deref()
            .is_some_and(|m| m.contains("+proj=lcc")),
        "{:?}",
        r.grid_mapping
    );
    assert!(
        r.extent.lon_west_deg > -97.5
            && r.extent.lon_east_deg < -96.5
            && r.extent.lat_south_deg > 36.8
            && r.extent.lat_north_deg < 37.7,
        "{r:?}"
    );
    assert!(
        !r.notes.iter().any(|n| n.contains("taken as east/north")),
        "{:?}",
        r.notes
    );
    // A projection glidepath does not know is refused by name.
    let text_path = dir.path().join("sinu.nc");
    projected_file(
        &text_path,
        &[("grid_mapping_name", NcAttrValue::Chars("sinusoidal".into()))],
    );
    expect_error(
        currents::load_currents(
            &[text_path],
            None,
            None,
            currents::Window {
                region: None,
                time: None,
            },
        ),
        &["sinusoidal", "regrid"],
    );
}

/// The (name, standard_name, units) of a mapped grid's y and x axes.
type MappedAxes<'a> = [(&'a str, &'a str, &'a str); 2];

/// Writes one time of grid-relative components (`u` along x, `v` along y) on a grid whose
/// axes are tied to a `crs` variable holding the grid-mapping attributes.
fn mapped_file(
    path: &Path,
    axes: MappedAxes,
    ys: &[f64],
    xs: &[f64],
    mapping: &[(&str, NcAttrValue)],
    u: &[f64],
    v: &[f64],
) {
    let mut b = NcFileBuilder::new();
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let dt = b.add_dimension("time", 1).unwrap();
    let t = b.add_variable::<f64>("time", &[dt]).unwrap();
    b.add_variable_attribute(t, "units", s("days since 2024-01-01"))
        .unwrap();
    b.write_variable(t, &[0.0]).unwrap();
    let mut dims = vec![dt];
    for ((name, standard, units), values) in axes.into_iter().zip([ys, xs]) {
        let d = b.add_dimension(name, values.len() as u64).unwrap();
        let var = b.add_variable::<f64>(name, &[d]).unwrap();
        b.add_variable_attribute(var, "standard_name", s(standard))
            .unwrap();
        b.add_variable_attribute(var, "units", s(units)).unwrap();
        b.write_variable(var, values).unwrap();
        dims.push(d);
    }
    let m = b.add_variable::<i32>("crs", &[]).unwrap();
    for (k, val) in mapping {
        b.add_variable_attribute(m, *k, val.clone()).unwrap();
    }
    b.write_variable(m, &[0]).unwrap();
    for (name, standard, values) in [
        ("u", "x_sea_water_velocity", u),
        ("v", "y_sea_water_velocity", v),
    ] {
        let var = b.add_variable::<f64>(name, &dims).unwrap();
        b.add_variable_attribute(var, "standard_name", s(standard))
            .unwrap();
        b.add_variable_attribute(var, "grid_mapping", s("crs"))
            .unwrap();
        b.write_variable(var, values).unwrap();
    }
    b.write(
        std::fs::File::create(path).unwrap(),
        NcWriteOptions::default(),
    )
    .unwrap();
}

/// A uniform true current at every node of a mapped grid, as grid-relative (u, v).
fn grid_relative(
    mapping: &glidepath::env::projection::GridMapping,
    ys: &[f64],
    xs: &[f64],
    east: f64,
    north: f64,
) -> (Vec<f64>, Vec<f64>) {
    let (mut u, mut v) = (Vec::new(), Vec::new());
    for &y in ys {
        for &x in xs {
            let p = mapping.to_geographic(y, x).unwrap();
            let b = mapping.grid_north_bearing_deg(p).unwrap().to_radians();
            u.push(east * b.cos() - north * b.sin());
            v.push(east * b.sin() + north * b.cos());
        }
    }
    (u, v)
}

const METRE_AXES: MappedAxes = [
    ("y", "projection_y_coordinate", "m"),
    ("x", "projection_x_coordinate", "m"),
];

/// A 2×2 grid of x/y in metres with the given grid-mapping attributes.
fn projected_file(path: &Path, mapping: &[(&str, NcAttrValue)]) {
    mapped_file(
        path,
        METRE_AXES,
        &[0.0, 1000.0],
        &[0.0, 1000.0],
        mapping,
        &[0.1; 4],
        &[0.1; 4],
    );
}

/// (name, grid mapping attributes, (lat, lon), expected (x, y)).
type MappingCase<'a> = (&'a str, Vec<(&'a str, NcAttrValue)>, (f64, f64), (f64, f64));

#[test]
fn cf_grid_mappings_translate_to_the_right_projections() {
    // Expected (x, y) from PROJ (pyproj 3): `Transformer.from_crs("EPSG:4326", CRS,
    // always_xy=True).transform(lon, lat)` with CRS the PROJ string named in each case.
    let d = |v: f64| NcAttrValue::Doubles(vec![v]);
    let c = |v: &str| NcAttrValue::Chars(v.into());
    let cases: Vec<MappingCase> = vec![
        // +proj=stere +lat_0=90 +lat_ts=70 +lon_0=-45 +ellps=WGS84 (NSIDC polar stereographic)
        (
            "stere",
            vec![
                ("grid_mapping_name", c("polar_stereographic")),
                ("latitude_of_projection_origin", d(90.0)),
                ("standard_parallel", d(70.0)),
                ("straight_vertical_longitude_from_pole", d(-45.0)),
            ],
            (75.0, -30.0),
            (422879.13134797517, -1578206.403651236),
        ),
        // +proj=merc +lat_ts=0 +lon_0=0 +ellps=WGS84
        (
            "merc",
            vec![
                ("grid_mapping_name", c("mercator")),
                ("standard_parallel", d(0.0)),
                ("longitude_of_projection_origin", d(0.0)),
            ],
            (43.0, 7.0),
            (779236.435552915, 5282821.824192093),
        ),
        // +proj=tmerc +lat_0=0 +lon_0=9 +k_0=0.9996 +x_0=500000 +ellps=WGS84 (UTM zone 32)
        (
            "tmerc",
            vec![
                ("grid_mapping_name", c("transverse_mercator")),
                ("latitude_of_projection_origin", d(0.0)),
                ("longitude_of_central_meridian", d(9.0)),
                ("scale_factor_at_central_meridian", d(0.9996)),
                ("false_easting", d(500000.0)),
            ],
            (43.0, 7.0),
            (336980.9299187548, 4762755.641689336),
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, attrs, (lat, lon), (x, y)) in cases {
        let path = dir.path().join(format!("{name}.nc"));
        projected_file(&path, &attrs);
        let f = load(std::slice::from_ref(&path));
        let (gy, gx) = f
            .grid_mapping()
            .unwrap()
            .to_grid(GeoPoint::new(lat, lon))
            .unwrap();
        assert!(
            (gx - x).abs() < 0.01 && (gy - y).abs() < 0.01,
            "{name}: ({gx}, {gy}) vs ({x}, {y})"
        );
    }
}
