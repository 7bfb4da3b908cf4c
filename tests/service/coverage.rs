//! Which dataset covers a mission: one rule (the library's `LonLatBox`) for the API's replans
//! and the store's choice of dataset, across the antimeridian too.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::mission::MissionPlan;
use glidepath::mission::plan::{Segment, Waypoint, WaypointRef};
use netcdf_writer::{NcAttrValue, NcFileBuilder, NcWriteOptions};
use serde_json::json;
use std::path::Path;

/// A GEBCO-like `elevation` grid (m, positive up) on these axes, from `elevation_m(lat, lon)`.
pub fn write_bathymetry(
    path: &Path,
    lat: &[f64],
    lon: &[f64],
    elevation_m: impl Fn(f64, f64) -> f32,
) {
    let mut b = NcFileBuilder::new();
    let dy = b.add_dimension("lat", lat.len() as u64).unwrap();
    let dx = b.add_dimension("lon", lon.len() as u64).unwrap();
    let s = |v: &str| NcAttrValue::Chars(v.into());
    let y = b.add_variable::<f64>("lat", &[dy]).unwrap();
    b.add_variable_attribute(y, "units", s("degrees_north"))
        .unwrap();
    b.write_variable(y, lat).unwrap();
    let x = b.add_variable::<f64>("lon", &[dx]).unwrap();
    b.add_variable_attribute(x, "units", s("degrees_east"))
        .unwrap();
    b.write_variable(x, lon).unwrap();
    let v = b.add_variable::<f32>("elevation", &[dy, dx]).unwrap();
    b.add_variable_attribute(v, "units", s("m")).unwrap();
    let values: Vec<f32> = lat
        .iter()
        .flat_map(|&la| lon.iter().map(move |&lo| (la, lo)))
        .map(|(la, lo)| elevation_m(la, lo))
        .collect();
    b.write_variable(v, &values).unwrap();
    b.write(
        std::fs::File::create(path).unwrap(),
        NcWriteOptions::default(),
    )
    .unwrap();
}

/// A flat 3000 m seabed about the equator on these longitudes.
fn write_pacific_bathymetry(path: &Path, lon: &[f64]) {
    write_bathymetry(path, &[-5.0, 0.0, 5.0], lon, |_, _| -3000.0);
}

/// The Nice–Calvi plan's profiles flown on the equator from 179.8 °W across the antimeridian.
pub fn pacific_plan() -> MissionPlan {
    let mut plan = glidepath::mission::scenarios::nice_calvi();
    plan.name = "across the antimeridian".into();
    plan.waypoints = vec![
        Waypoint {
            name: Some("east".into()),
            lat_deg: 0.0,
            lon_deg: -179.8,
            validation_distance_m: 2000.0,
        },
        Waypoint {
            name: Some("west".into()),
            lat_deg: 0.1,
            lon_deg: 179.8,
            validation_distance_m: 2000.0,
        },
    ];
    plan.segments = vec![Segment {
        from: WaypointRef::Name("east".into()),
        to: WaypointRef::Name("west".into()),
        navigation_profile: "deep".into(),
        payload_profile: "science".into(),
    }];
    plan
}

on_both_databases!(
    a_dataset_across_the_antimeridian_covers_a_mission_there,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-PAC").await;
        let m = s.started_mission("SEA-PAC", &pacific_plan()).await;
        let dir = tempfile::tempdir().unwrap();
        let across = dir.path().join("pacific.nc");
        write_pacific_bathymetry(&across, &[170.0, 175.0, 180.0, 185.0, 190.0]);
        // A grid on the other side of the Earth covers nothing of it.
        let greenwich = dir.path().join("greenwich.nc");
        write_pacific_bathymetry(&greenwich, &[-10.0, 0.0, 10.0]);
        let g = s
            .ok_post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "bathymetry", "name": "greenwich", "path": greenwich}),
            )
            .await;
        assert_eq!(g["replan_jobs"].as_array().unwrap().len(), 0, "{g}");
        let d = s
            .ok_post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "bathymetry", "name": "pacific", "path": across}),
            )
            .await;
        assert_eq!(
            (d["lon_min_deg"].as_f64(), d["lon_max_deg"].as_f64()),
            (Some(170.0), Some(-170.0)),
            "longitudes in -180..180, the east edge west of the west one: {d}"
        );
        assert_eq!(
            d["replan_jobs"].as_array().unwrap().len(),
            1,
            "the mission at 179.8 °W is covered, so it is replanned: {d}"
        );
        let mut f = json!(null);
        for _ in 0..400 {
            f = s.ok_get(ADMIN, &format!("/v1/missions/{m}/forecast")).await;
            if f["trigger"] == "replan" {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
        assert_eq!(f["trigger"], "replan", "{f}");
        assert_eq!(
            f["inputs"]["bathymetry_dataset"], d["id"],
            "the forecast flies over the dataset covering 179.8 °W: {}",
            f["inputs"]
        );
        s.stop().await;
    }
);
