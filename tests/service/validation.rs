//! Nonsense an attack campaign got stored: every case is now refused by the library's rules,
//! with a problem naming the field, on both databases.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::mission::scenarios;
use serde_json::{Value, json};
use std::path::Path;

fn plan_with(patch: impl Fn(&mut Value)) -> Value {
    let mut plan = serde_json::to_value(scenarios::nice_calvi()).unwrap();
    patch(&mut plan);
    plan
}

/// Asserts a 422 problem+json naming `field`.
async fn refused(s: &TestServer, path: &str, body: Value, field: &str) {
    let (st, p) = s.post(ADMIN, path, &body).await;
    assert_eq!(
        (st.as_u16(), p["field"].as_str()),
        (422, Some(field)),
        "{path} {body}: {p}"
    );
}

on_both_databases!(
    nonsense_plans_and_vehicles_are_refused,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-V").await;
        for year in ["0001", "3000", "9999"] {
            let plan = plan_with(|p| p["start_time"] = json!(format!("{year}-03-01T06:00:00Z")));
            refused(&s, "/v1/missions", json!({"plan": plan}), "plan.start_time").await;
        }
        let plan = plan_with(|p| p["waypoints"][1]["validation_distance_m"] = json!(1.8e19));
        refused(
            &s,
            "/v1/missions",
            json!({"plan": plan, "glider": "SEA-V"}),
            "plan.waypoints[1].validation_distance_m",
        )
        .await;
        // A glider with a pack of its own still may not fly a plan naming a pack that is none.
        let plan = plan_with(|p| p["battery_pack"] = json!("%00"));
        refused(
            &s,
            "/v1/missions",
            json!({"plan": plan, "glider": "SEA-V"}),
            "plan.battery_pack",
        )
        .await;
        for calibration in [
            json!({"vehicle": {"mass_in_air_kg": -5.0}}),
            json!({"vehicle": {"mass_in_air_kg": 1e6}}),
            json!({"power": {"hotel_w": 1e308}}),
            json!({"power": {"pump_at_surface_w": 5000.0}}),
        ] {
            refused(
                &s,
                "/v1/gliders",
                json!({"name": "SEA-BAD", "calibration": calibration}),
                "calibration",
            )
            .await;
        }
        refused(
            &s,
            "/v1/gliders",
            json!({"name": "SEA-BAD", "battery_pack": "%00"}),
            "battery_pack",
        )
        .await;
        s.stop().await;
    }
);

on_both_databases!(
    names_with_control_characters_or_another_gliders_id_are_refused,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (id, _) = s.glider("SEA-N").await;
        for name in ["SEA\u{7}1", "SEA\n1", "\u{1b}[31mSEA", "SEA\u{0}"] {
            refused(&s, "/v1/gliders", json!({"name": name}), "name").await;
        }
        // A name that is another glider's id would make `/v1/gliders/{id}` ambiguous.
        refused(&s, "/v1/gliders", json!({"name": id}), "name").await;
        let (st, _) = s.get(ADMIN, "/v1/gliders").await;
        assert!(st.is_success());
        let plan = serde_json::to_value(scenarios::nice_calvi()).unwrap();
        refused(
            &s,
            "/v1/missions",
            json!({"plan": plan, "name": "M\r\n"}),
            "name",
        )
        .await;
        refused(
            &s,
            "/v1/tokens",
            json!({"role": "pilot", "label": "ops\u{8}\u{8}admin"}),
            "label",
        )
        .await;
        refused(
            &s,
            "/v1/datasets",
            json!({"kind": "currents", "name": "cur\u{7f}", "path": "/nonexistent.nc"}),
            "name",
        )
        .await;
        let gliders = s.ok_get(ADMIN, "/v1/gliders").await;
        assert_eq!(gliders.as_array().unwrap().len(), 1, "{gliders}");
        s.stop().await;
    }
);

/// A 0.5° Ligurian seabed, 2500 m deep, land north of 44 °N (the Italian coast).
fn write_ligurian_seabed(path: &Path) {
    let lat: Vec<f64> = (0..6).map(|i| 42.0 + 0.5 * i as f64).collect();
    let lon: Vec<f64> = (0..8).map(|i| 6.0 + 0.5 * i as f64).collect();
    crate::coverage::write_bathymetry(
        path,
        &lat,
        &lon,
        |la, _| if la >= 44.0 { 300.0 } else { -2500.0 },
    );
}

on_both_databases!(
    an_amendment_cannot_put_a_waypoint_on_land,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-LAND").await;
        let dir = tempfile::tempdir().unwrap();
        let seabed = dir.path().join("ligurian.nc");
        write_ligurian_seabed(&seabed);
        s.ok_post(
            ADMIN,
            "/v1/datasets",
            &json!({"kind": "bathymetry", "name": "ligurian", "path": seabed}),
        )
        .await;
        let m = s
            .started_mission("SEA-LAND", &scenarios::nice_calvi())
            .await;
        let path = format!("/v1/missions/{m}/amendments");
        let inland = json!({"operations": [{"op": "insert_waypoint", "segment": 0,
            "waypoint": {"name": "Alessandria", "lat_deg": 44.4, "lon_deg": 8.0,
                         "validation_distance_m": 2000.0}}]});
        let (st, p) = s.post(ADMIN, &path, &inland).await;
        assert_eq!(st.as_u16(), 422, "{p}");
        assert_eq!(p["field"], "plan.waypoints[2]", "{p}");
        assert!(p["detail"].as_str().unwrap().contains("on land"), "{p}");
        // At sea it is taken; beyond every bathymetry it is taken, and the answer says it was
        // not checked.
        let at_sea = json!({"operations": [{"op": "insert_waypoint", "segment": 0,
            "waypoint": {"name": "offshore", "lat_deg": 43.2, "lon_deg": 7.8,
                         "validation_distance_m": 2000.0}}]});
        let a = s.ok_post(ADMIN, &path, &at_sea).await;
        assert_eq!(a["unchecked_waypoints"], json!([]), "{a}");
        let beyond = json!({"operations": [{"op": "insert_waypoint", "segment": 0,
            "waypoint": {"name": "south", "lat_deg": 41.0, "lon_deg": 8.0,
                         "validation_distance_m": 2000.0}}]});
        let b = s.ok_post(ADMIN, &path, &beyond).await;
        let unchecked = b["unchecked_waypoints"].as_array().unwrap();
        assert!(
            unchecked
                .iter()
                .any(|w| w.as_str().unwrap().contains("south")),
            "{b}"
        );
        s.stop().await;
    }
);
