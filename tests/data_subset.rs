//! `glidepath data fetch --plan PLAN --dataset URL` against fake ERDDAP and OPeNDAP servers on
//! loopback: the data request's constraints are computed here from the plan's figures (its
//! waypoints grown by the margin, 0 m to its deepest dive, a day either side of its time
//! window, one node beyond each side) and compared with the query the server received.

mod common;

use common::http::{Reply, Seen, basic, fetch_in, files_holding, serve};
use std::collections::BTreeMap;

const DAY_S: i64 = 86_400;
/// 2024-03-01T06:00:00Z, the plans' launch.
const START_S: i64 = 1_709_272_800;
const DAYS: i64 = 3;
const DEEPEST_M: f64 = 700.0;
const MARGIN_DEG: f64 = 0.5;
/// What the fake servers answer a data request with.
const SUBSET_BODY: &[u8] = b"CDF\x01 a subset";

fn plan_toml(waypoints: &[(f64, f64)]) -> String {
    let mut t = format!(
        "name = \"subset test\"\nstart_time = \"2024-03-01T06:00:00Z\"\nbattery_pack = \"li-ion-standard\"\n{}\
         [limits]\nmax_duration_days = {DAYS}.0\n\n",
        if waypoints.is_empty() {
            "waypoints = []\n"
        } else {
            ""
        }
    );
    for (lat, lon) in waypoints {
        t.push_str(&format!(
            "[[waypoints]]\nlat_deg = {lat}\nlon_deg = {lon}\nvalidation_distance_m = 500.0\n\n"
        ));
    }
    t.push_str(&format!(
        "[[navigation_profiles]]\nname = \"deep\"\nvertical_speed_mps = 0.18\npitch_deg = 20.0\n\
         z_top_m = 10.0\nz_bottom_m = {DEEPEST_M}\n\n\
         [[navigation_profiles]]\nname = \"shallow\"\nvertical_speed_mps = 0.18\npitch_deg = 20.0\n\
         z_top_m = 10.0\nz_bottom_m = 200.0\n\n\
         [[payload_profiles]]\nname = \"p\"\n"
    ));
    t
}

/// One fake dataset: its axes (dimension name, values as served) in storage order.
struct Dataset {
    axes: Vec<(&'static str, Vec<f64>)>,
    /// Attributes by variable, as DAS lines.
    das: Vec<(&'static str, Vec<String>)>,
    /// The gridded variables.
    variables: Vec<&'static str>,
}

impl Dataset {
    fn dds(&self) -> String {
        let dims: String = self
            .axes
            .iter()
            .map(|(n, v)| format!("[{n} = {}]", v.len()))
            .collect();
        let mut t = String::from("Dataset {\n");
        for (n, v) in &self.axes {
            t.push_str(&format!("  Float64 {n}[{n} = {}];\n", v.len()));
        }
        for var in &self.variables {
            t.push_str(&format!(
                "  GRID {{\n    ARRAY:\n      Float32 {var}{dims};\n    MAPS:\n"
            ));
            for (n, v) in &self.axes {
                t.push_str(&format!("      Float64 {n}[{n} = {}];\n", v.len()));
            }
            t.push_str(&format!("  }} {var};\n"));
        }
        t.push_str("} fake;\n");
        t
    }

    fn das(&self) -> String {
        let mut t = String::from("Attributes {\n");
        for (var, lines) in &self.das {
            t.push_str(&format!("  {var} {{\n"));
            for l in lines {
                t.push_str(&format!("    {l};\n"));
            }
            t.push_str("  }\n");
        }
        t.push_str("}\n");
        t
    }

    /// The ASCII answer for the axes a query names, THREDDS's and ERDDAP's layout.
    fn ascii(&self, query: &str) -> String {
        let mut t = self.dds();
        t.push_str("---------------------------------------------\n");
        for name in query.split(',') {
            let (n, v) = self.axes.iter().find(|(n, _)| *n == name).unwrap();
            let values: Vec<String> = v.iter().map(|x| x.to_string()).collect();
            t.push_str(&format!("{n}[{}]\n{}\n\n", v.len(), values.join(", ")));
        }
        t
    }
}

fn steps(first: f64, step: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| first + step * i as f64).collect()
}

/// Serves the datasets by path (`/…/NAME.dds`, `.das`, `.asc`/`.ascii`, `.nc`); with `login`,
/// only to requests carrying it.
fn serve_datasets(
    datasets: BTreeMap<&'static str, Dataset>,
    login: Option<String>,
) -> common::http::Server {
    serve("127.0.0.1", move |r: &Seen| {
        if login
            .as_ref()
            .is_some_and(|l| r.header("authorization") != Some(l))
        {
            return Reply::unauthorized();
        }
        let path = r.path();
        let Some((name, suffix)) = path.rsplit_once('.') else {
            return Reply::status(404);
        };
        let Some(d) = datasets.get(name) else {
            return Reply::status(404);
        };
        match suffix {
            "dds" => Reply::ok(d.dds()),
            "das" => Reply::ok(d.das()),
            "asc" | "ascii" => Reply::ok(d.ascii(&r.query())),
            "nc" => Reply::ok(SUBSET_BODY.to_vec()),
            _ => Reply::status(404),
        }
    })
}

/// The nodes from the one before `[a, b]` to the one after, in storage order.
fn around(values: &[f64], a: f64, b: f64) -> (usize, usize) {
    let inside: Vec<usize> = (0..values.len())
        .filter(|&i| values[i] >= a && values[i] <= b)
        .collect();
    let (first, last) = (inside[0], inside[inside.len() - 1]);
    (first.saturating_sub(1), (last + 1).min(values.len() - 1))
}

fn iso(unix_s: f64) -> String {
    chrono::DateTime::from_timestamp(unix_s as i64, 0)
        .unwrap()
        .format("%Y-%m-%dT%H:%M:%SZ")
        .to_string()
}

/// The plan's window: its waypoints' box grown by the margin, and a day either side.
struct Window {
    lat: (f64, f64),
    lon: (f64, f64),
    time_s: (f64, f64),
}

fn window(waypoints: &[(f64, f64)]) -> Window {
    let lats = waypoints.iter().map(|w| w.0);
    let lons = waypoints.iter().map(|w| w.1);
    Window {
        lat: (
            lats.clone().fold(f64::INFINITY, f64::min) - MARGIN_DEG,
            lats.fold(f64::NEG_INFINITY, f64::max) + MARGIN_DEG,
        ),
        lon: (
            lons.clone().fold(f64::INFINITY, f64::min) - MARGIN_DEG,
            lons.fold(f64::NEG_INFINITY, f64::max) + MARGIN_DEG,
        ),
        time_s: (
            (START_S - DAY_S) as f64,
            (START_S + DAYS * DAY_S + DAY_S) as f64,
        ),
    }
}

/// ERDDAP's med: daily times at noon from 2024-02-25, six depths, 41..45 °N and 5..10 °E by
/// 0.25°, latitudes stored north to south when `descending`.
fn erddap_med(descending: bool) -> Dataset {
    let mut lat = steps(41.0, 0.25, 17);
    if descending {
        lat.reverse();
    }
    Dataset {
        axes: vec![
            ("time", steps(1_708_862_400.0, DAY_S as f64, 15)),
            ("depth", vec![0.5, 50.0, 200.0, 500.0, 1000.0, 2000.0]),
            ("latitude", lat),
            ("longitude", steps(5.0, 0.25, 21)),
        ],
        das: vec![(
            "time",
            vec!["String units \"seconds since 1970-01-01T00:00:00Z\"".into()],
        )],
        variables: vec!["uo", "vo"],
    }
}

fn run(
    home: &std::path::Path,
    env: &[(&str, &str)],
    waypoints: &[(f64, f64)],
    args: &[&str],
) -> (bool, String, String) {
    let plan = home.join("plan.toml");
    std::fs::write(&plan, plan_toml(waypoints)).unwrap();
    let cache = home.join("cache");
    let mut all = vec![
        "--plan",
        plan.to_str().unwrap(),
        "--cache",
        cache.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    fetch_in(home, env, &all)
}

/// The query of the data request (the one for `.nc`).
fn data_query(requests: &[Seen]) -> String {
    let data: Vec<&Seen> = requests
        .iter()
        .filter(|r| r.path().ends_with(".nc"))
        .collect();
    assert_eq!(data.len(), 1, "{requests:?}");
    data[0].query()
}

const LIGURIAN: &[(f64, f64)] = &[(42.9, 7.3), (43.2, 8.1)];

#[test]
fn erddap_gets_value_constraints_in_the_datasets_order() {
    let server = serve_datasets(
        BTreeMap::from([
            ("/erddap/griddap/med", erddap_med(false)),
            ("/erddap/griddap/medsouth", erddap_med(true)),
        ]),
        None,
    );
    let w = window(LIGURIAN);
    for (id, descending) in [("med", false), ("medsouth", true)] {
        let home = tempfile::tempdir().unwrap();
        let dataset = format!("{}/erddap/griddap/{id}", server.base);
        let before = server.requests().len();
        let (ok, out, err) = run(home.path(), &[], LIGURIAN, &["--dataset", &dataset]);
        assert!(ok, "{err}");
        let d = erddap_med(descending);
        let axis = |n: &str| &d.axes.iter().find(|(a, _)| *a == n).unwrap().1;
        let (t0, t1) = around(axis("time"), w.time_s.0, w.time_s.1);
        let (z0, z1) = around(axis("depth"), 0.0, DEEPEST_M);
        let (y0, y1) = around(axis("latitude"), w.lat.0, w.lat.1);
        let (x0, x1) = around(axis("longitude"), w.lon.0, w.lon.1);
        let (lat, lon) = (axis("latitude"), axis("longitude"));
        let (north, south) = (lat[y0].max(lat[y1]), lat[y0].min(lat[y1]));
        // North first where latitudes descend.
        let lat_constraint = if descending {
            format!("[({north}):1:({south})]")
        } else {
            format!("[({south}):1:({north})]")
        };
        let each = format!(
            "[({}):1:({})][({}):1:({})]{lat_constraint}[({}):1:({})]",
            iso(axis("time")[t0]),
            iso(axis("time")[t1]),
            axis("depth")[z0],
            axis("depth")[z1],
            lon[x0],
            lon[x1]
        );
        let requests = server.requests()[before..].to_vec();
        assert_eq!(data_query(&requests), format!("uo{each},vo{each}"));
        assert_eq!(
            (south, north, lon[x0], lon[x1]),
            (42.25, 43.75, 6.75, 8.75),
            "the figures of the plan, padded by a node"
        );
        let paths: Vec<&str> = requests.iter().map(|r| r.path()).collect();
        let base = format!("/erddap/griddap/{id}");
        assert_eq!(
            paths,
            [
                format!("{base}.dds"),
                format!("{base}.das"),
                format!("{base}.asc"),
                format!("{base}.nc")
            ]
        );
        assert!(
            err.contains(&format!("requesting {dataset}.nc?uo")),
            "{err}"
        );
        let received = format!("downloaded {} bytes", SUBSET_BODY.len());
        assert!(err.contains(&received), "{err}");
        assert_eq!(std::fs::read(out.trim()).unwrap(), SUBSET_BODY);
    }
}

#[test]
fn opendap_gets_indices_in_a_0_to_360_dataset_behind_a_login() {
    let password = "pw-Rk42-dugong";
    let lon = steps(0.0, 0.25, 1440);
    let lat = steps(40.0, 0.25, 25);
    let depth = vec![0.5, 10.0, 100.0, 1000.0];
    // Hours since 2024-01-01 of each day at midnight from 2024-02-29 (day 59).
    let hours = steps(59.0 * 24.0, 24.0, 12);
    let dataset = Dataset {
        axes: vec![
            ("time", hours.clone()),
            ("depth", depth.clone()),
            ("lat", lat.clone()),
            ("lon", lon.clone()),
        ],
        das: vec![
            (
                "time",
                vec![
                    "String units \"hours since 2024-01-01 00:00:00\"".into(),
                    "String calendar \"gregorian\"".into(),
                ],
            ),
            ("lat", vec!["String units \"degrees_north\"".into()]),
            ("lon", vec!["String units \"degrees_east\"".into()]),
        ],
        variables: vec!["uo", "vo", "so"],
    };
    let server = serve_datasets(
        BTreeMap::from([("/opendap/biscay.nc", dataset)]),
        Some(basic("bob", password)),
    );
    let biscay = [(43.6, -4.6), (44.1, -3.9)];
    let home = tempfile::tempdir().unwrap();
    let env = [
        ("GLIDEPATH_FETCH_USER", "bob"),
        ("GLIDEPATH_FETCH_PASSWORD", password),
    ];
    let url = format!("{}/opendap/biscay.nc", server.base);
    let (ok, out, err) = run(
        home.path(),
        &env,
        &biscay,
        &["--dataset", &url, "--vars", "uo,vo"],
    );
    assert!(ok, "{err}");
    let w = window(&biscay);
    let jan_1_2024_s = 1_704_067_200.0;
    let times: Vec<f64> = hours.iter().map(|h| jan_1_2024_s + h * 3600.0).collect();
    let (t0, t1) = around(&times, w.time_s.0, w.time_s.1);
    let (z0, z1) = around(&depth, 0.0, DEEPEST_M);
    let (y0, y1) = around(&lat, w.lat.0, w.lat.1);
    // West of Greenwich is 360 − x in this file.
    let (x0, x1) = around(&lon, w.lon.0 + 360.0, w.lon.1 + 360.0);
    assert!(lon[x0] > 354.0 && lon[x1] < 357.0, "{x0}..{x1}");
    let each = format!("[{t0}:1:{t1}][{z0}:1:{z1}][{y0}:1:{y1}][{x0}:1:{x1}]");
    let requests = server.requests();
    assert_eq!(data_query(&requests), format!("uo{each},vo{each}"));
    assert!(
        requests
            .iter()
            .any(|r| r.target == "/opendap/biscay.nc.ascii?time,depth,lat,lon"),
        "{requests:?}"
    );
    let refused = requests
        .iter()
        .filter(|r| r.header("authorization").is_none())
        .count();
    assert_eq!(refused, 0, "every request carried the login: {requests:?}");
    assert!(!out.contains(password) && !err.contains(password), "{err}");
    assert_eq!(files_holding(home.path(), password), Vec::<String>::new());
    // Without the login, the first request says where logins are read from.
    let home = tempfile::tempdir().unwrap();
    let (ok, _, err) = run(home.path(), &[], &biscay, &["--dataset", &url]);
    assert!(
        !ok && err.contains("127.0.0.1") && err.contains("~/.netrc"),
        "{err}"
    );
}

#[test]
fn plans_without_waypoints_grids_without_latitude_and_windows_outside_are_refused() {
    let xy = Dataset {
        axes: vec![
            ("time", steps(1_708_862_400.0, DAY_S as f64, 15)),
            ("y", steps(0.0, 1.0, 5)),
            ("x", steps(0.0, 1.0, 5)),
        ],
        das: Vec::new(),
        variables: vec!["uo", "vo"],
    };
    let server = serve_datasets(
        BTreeMap::from([
            ("/erddap/griddap/med", erddap_med(false)),
            ("/erddap/griddap/xy", xy),
        ]),
        None,
    );
    let med = format!("{}/erddap/griddap/med", server.base);
    let home = tempfile::tempdir().unwrap();
    let (ok, _, err) = run(home.path(), &[], &[], &["--dataset", &med]);
    assert!(!ok && err.contains("no waypoints"), "{err}");
    let xy = format!("{}/erddap/griddap/xy", server.base);
    let (ok, _, err) = run(home.path(), &[], LIGURIAN, &["--dataset", &xy]);
    assert!(!ok && err.contains("none is a latitude"), "{err}");
    // The Adriatic is east of what med covers, and the message says what it covers.
    let (ok, _, err) = run(
        home.path(),
        &[],
        &[(42.9, 15.3), (43.2, 16.1)],
        &["--dataset", &med],
    );
    assert!(
        !ok && err.contains("longitudes") && err.contains("5° to 10°"),
        "{err}"
    );
    let (ok, _, err) = run(
        home.path(),
        &[],
        LIGURIAN,
        &["--dataset", &med, "--vars", "thetao"],
    );
    assert!(!ok && err.contains("no gridded variable `thetao`"), "{err}");
    let data_requests = server
        .requests()
        .iter()
        .filter(|r| r.path().ends_with(".nc"))
        .count();
    assert_eq!(data_requests, 0, "no refused plan asked for data");
}
