//! The constraint builder against small hand-written datasets: ERDDAP value constraints in the
//! axes' order, OPeNDAP index constraints from CF times, longitudes in either turn, refusals.

use super::*;
use crate::geo::GeoPoint;

const MARCH_1_2024_S: f64 = 1_709_251_200.0;

fn dds(lat: usize, lon: usize) -> String {
    format!(
        "Dataset {{\n  Float64 time[time = 5];\n  Float64 depth[depth = 4];\n  \
         Float32 latitude[latitude = {lat}];\n  Float32 longitude[longitude = {lon}];\n  \
         GRID {{\n    ARRAY:\n      Float32 uo[time = 5][depth = 4][latitude = {lat}][longitude = {lon}];\n    \
         MAPS:\n      Float64 time[time = 5];\n  }} uo;\n  \
         GRID {{\n    ARRAY:\n      Float32 vo[time = 5][depth = 4][latitude = {lat}][longitude = {lon}];\n  }} vo;\n}} med;\n"
    )
}

/// Axes: 5 daily times from 2024-02-28, depths 0.5, 10, 100, 1000, latitudes from 40 by 0.5,
/// longitudes from `lon0` by 0.5.
fn coordinates(
    lat_descending: bool,
    lat_n: usize,
    lon0: f64,
    lon_n: usize,
) -> BTreeMap<String, Vec<f64>> {
    let mut lat: Vec<f64> = (0..lat_n).map(|i| 40.0 + 0.5 * i as f64).collect();
    if lat_descending {
        lat.reverse();
    }
    BTreeMap::from([
        (
            "time".to_string(),
            (0..5)
                .map(|i| MARCH_1_2024_S + (i as f64 - 2.0) * DAY_S)
                .collect(),
        ),
        ("depth".to_string(), vec![0.5, 10.0, 100.0, 1000.0]),
        ("latitude".to_string(), lat),
        (
            "longitude".to_string(),
            (0..lon_n).map(|i| lon0 + 0.5 * i as f64).collect(),
        ),
    ])
}

/// A mission at 42.2..42.8 °N, `lon0`..`lon1`, launched on 2024-03-01T00:00Z for half a day.
fn request(lon0: f64, lon1: f64, deepest_m: f64) -> SubsetRequest {
    let window = MissionWindow {
        points: vec![GeoPoint::new(42.2, lon0), GeoPoint::new(42.8, lon1)],
        start_s: MARCH_1_2024_S,
        max_duration_days: 0.5,
    };
    SubsetRequest::around(&window, 0.3, deepest_m, Vec::new()).unwrap()
}

fn grid(lat: usize, lon: usize) -> Grid {
    Grid::describe(&dds(lat, lon), "Attributes {\n}\n", &[]).unwrap()
}

#[test]
fn a_mission_asks_for_its_box_grown_and_a_day_either_side() {
    let r = request(7.2, 7.9, 500.0);
    assert!((r.region.lat_south_deg() - 41.9).abs() < 1e-9);
    assert!((r.region.lat_north_deg() - 43.1).abs() < 1e-9);
    assert!((r.region.lon_west_deg() - 6.9).abs() < 1e-9);
    assert!((r.region.lon_span_deg() - 1.3).abs() < 1e-9);
    assert_eq!(r.depth_m, (0.0, 500.0));
    assert_eq!(
        r.time_s,
        (MARCH_1_2024_S - DAY_S, MARCH_1_2024_S + 1.5 * DAY_S)
    );
    let empty = MissionWindow {
        points: Vec::new(),
        start_s: 0.0,
        max_duration_days: 1.0,
    };
    let e = SubsetRequest::around(&empty, 0.5, 100.0, Vec::new()).unwrap_err();
    assert!(e.0.contains("no waypoints"), "{e}");
}

#[test]
fn erddap_constraints_are_node_values_in_the_axes_order() {
    // Latitudes 40..44.5, longitudes 5..9.5: the box 41.9..43.1, 6.9..8.2 takes the nodes from
    // 41.5 to 43.5 and from 6.5 to 8.5; times 2024-02-29..03-02 lie within 02-28..03-03.
    let g = grid(10, 10);
    let s = subset_url(
        "https://e.org/erddap/griddap/med",
        Protocol::Erddap,
        &g,
        &coordinates(false, 10, 5.0, 10),
        &request(7.2, 7.9, 500.0),
    )
    .unwrap();
    let each = "[(2024-02-28T00:00:00Z):1:(2024-03-03T00:00:00Z)][(0.5):1:(1000)]\
                [(41.5):1:(43.5)][(6.5):1:(8.5)]";
    assert_eq!(
        s.url,
        format!("https://e.org/erddap/griddap/med.nc?uo{each},vo{each}")
    );
    assert!(s.notes.is_empty(), "{:?}", s.notes);
    // Descending latitudes are written north first.
    let s = subset_url(
        "https://e.org/erddap/griddap/med",
        Protocol::Erddap,
        &g,
        &coordinates(true, 10, 5.0, 10),
        &request(7.2, 7.9, 500.0),
    )
    .unwrap();
    assert!(s.url.contains("[(43.5):1:(41.5)]"), "{}", s.url);
}

#[test]
fn opendap_constraints_are_indices_from_cf_times() {
    let das =
        "Attributes {\n  time {\n    String units \"days since 2024-02-28 00:00:00\";\n  }\n}\n";
    let g = Grid::describe(&dds(10, 720), das, &["vo".to_string()]).unwrap();
    let mut c = coordinates(false, 10, 0.0, 720);
    c.insert("time".into(), vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    // Depth to 50 m: nodes 0.5, 10 and the one after, 100 m.
    let s = subset_url(
        "https://h.org/opendap/m.nc",
        Protocol::Opendap,
        &g,
        &c,
        &request(7.2, 7.9, 50.0),
    )
    .unwrap();
    // 0..359.5 by 0.5: 6.9..8.2 is between nodes 14 (7.0) and 16 (8.0), padded to 13..17.
    assert_eq!(
        s.url,
        "https://h.org/opendap/m.nc.nc?vo[0:1:4][0:1:2][3:1:7][13:1:17]"
    );
    // West of Greenwich in a 0..360 file: -3.1..-2.1 is 356.9..357.9 there, between nodes
    // 714 (357.0) and 715 (357.5).
    let s = subset_url(
        "https://h.org/m.nc",
        Protocol::Opendap,
        &g,
        &c,
        &request(-2.8, -2.4, 50.0),
    )
    .unwrap();
    assert!(s.url.ends_with("[713:1:716]"), "{}", s.url);
    // Across the seam: every longitude, said so.
    let s = subset_url(
        "https://h.org/m.nc",
        Protocol::Opendap,
        &g,
        &c,
        &request(-0.2, 0.2, 50.0),
    )
    .unwrap();
    assert!(s.url.ends_with("[0:1:719]"), "{}", s.url);
    assert!(s.notes.iter().any(|n| n.contains("seam")), "{:?}", s.notes);
}

#[test]
fn plain_arrays_bring_their_coordinates_and_partial_cover_is_noted() {
    let plain = "Dataset {\n  Float64 time[time = 5];\n  Float64 depth[depth = 4];\n  \
        Float32 latitude[latitude = 10];\n  Float32 longitude[longitude = 10];\n  \
        Float32 u[time = 5][depth = 4][latitude = 10][longitude = 10];\n  \
        Float32 v[time = 5][depth = 4][latitude = 10][longitude = 10];\n} x;\n";
    let das = "Attributes {\n time {\n String units \"seconds since 1970-01-01\";\n }\n}\n";
    let g = Grid::describe(plain, das, &[]).unwrap();
    assert_eq!(g.variables.len(), 2);
    let s = subset_url(
        "https://h.org/x",
        Protocol::Opendap,
        &g,
        &coordinates(false, 10, 5.0, 10),
        &request(4.9, 5.5, 2000.0),
    )
    .unwrap();
    assert!(
        s.url
            .ends_with(",time[0:1:4],depth[0:1:3],latitude[3:1:7],longitude[0:1:2]"),
        "{}",
        s.url
    );
    assert_eq!(
        s.notes.len(),
        2,
        "depth and longitude partly covered: {:?}",
        s.notes
    );
}

#[test]
fn windows_outside_the_axes_and_grids_without_latitude_are_refused() {
    let g = grid(10, 10);
    let e = subset_url(
        "https://e.org/erddap/griddap/med",
        Protocol::Erddap,
        &g,
        &coordinates(false, 10, 20.0, 10),
        &request(7.2, 7.9, 500.0),
    )
    .unwrap_err();
    assert!(
        e.0.contains("longitudes") && e.0.contains("20° to 24.5°"),
        "{e}"
    );
    let mut late = coordinates(false, 10, 5.0, 10);
    late.insert(
        "time".into(),
        (0..5)
            .map(|i| MARCH_1_2024_S + (10 + i) as f64 * DAY_S)
            .collect(),
    );
    let e = subset_url(
        "https://e.org/erddap/griddap/med",
        Protocol::Erddap,
        &g,
        &late,
        &request(7.2, 7.9, 500.0),
    )
    .unwrap_err();
    assert!(
        e.0.contains("times") && e.0.contains("2024-03-11T00:00:00Z"),
        "{e}"
    );
    let xy = "Dataset {\n  Float32 uo[time = 2][y = 3][x = 4];\n  Float32 vo[time = 2][y = 3][x = 4];\n} s;\n";
    let e = Grid::describe(xy, "", &[]).unwrap_err();
    assert!(e.0.contains("none is a latitude"), "{e}");
    let e = Grid::describe(&dds(3, 3), "", &["temp".into()]).unwrap_err();
    assert!(
        e.0.contains("no gridded variable `temp`") && e.0.contains("uo, vo"),
        "{e}"
    );
}

#[test]
fn dataset_addresses_lose_what_was_pasted_with_them() {
    assert_eq!(
        dataset_base(
            "https://e.org/erddap/griddap/med.html?uo[0]",
            Protocol::Erddap
        ),
        "https://e.org/erddap/griddap/med"
    );
    assert_eq!(
        dataset_base("https://h.org/thredds/dodsC/a/b.nc.dds", Protocol::Opendap),
        "https://h.org/thredds/dodsC/a/b.nc"
    );
    assert_eq!(
        Protocol::guess("https://e.org/erddap/griddap/med"),
        Protocol::Erddap
    );
    let g = grid(3, 3);
    assert_eq!(
        coordinates_url("https://e.org/erddap/griddap/med", Protocol::Erddap, &g),
        "https://e.org/erddap/griddap/med.asc?time,depth,latitude,longitude"
    );
}
