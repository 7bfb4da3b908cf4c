//! A mission holds up against misuse and races: hostile reports cannot poison it, racing starts
//! fly one mission per glider, a dataset whose file is gone is passed over, a waypoint flown
//! twice gets its own arrivals, and a revoked admin token in the environment is refused.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::{Value, json};

fn first_reports() -> Vec<Value> {
    truth(
        &scenarios::nice_calvi(),
        Current {
            east_mps: 0.03,
            north_mps: 0.0,
        },
        1.0,
    )
    .surfacings
    .iter()
    .map(report)
    .collect()
}

on_both_databases!(
    hostile_reports_cannot_poison_a_mission,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-R").await;
        let mission = s.started_mission("SEA-R", &scenarios::nice_calvi()).await;
        let path = "/v1/gliders/SEA-R/surfacings";
        let r = first_reports();
        let refused = |patch: Value, field: &'static str| {
            let mut body = r[0].clone();
            for (k, v) in patch.as_object().unwrap() {
                body[k] = v.clone();
            }
            (body, field)
        };
        for (body, field) in [
            refused(json!({"energy_used_wh": 4e304}), "energy_used_wh"),
            refused(json!({"energy_used_wh": 3001.0}), "energy_used_wh"),
            refused(json!({"time": "2034-03-01T09:10:00Z"}), "time"),
            refused(json!({"time": "2023-03-01T09:10:00Z"}), "time"),
            refused(json!({"segment": 7}), "segment"),
            refused(json!({"dive": 4_294_967_295u64}), "dive"),
        ] {
            let (st, p) = s.post(&ingest, path, &body).await;
            assert_eq!(
                (st.as_u16(), p["field"].as_str()),
                (422, Some(field)),
                "{body}: {p}"
            );
        }
        // Lat and lon swapped on the first report: implausible against the launch, not used.
        let mut swapped = r[0].clone();
        swapped["lat_deg"] = r[0]["lon_deg"].clone();
        swapped["lon_deg"] = r[0]["lat_deg"].clone();
        let a = s.ok_post(&ingest, path, &swapped).await;
        assert_eq!(a["surfacing"]["status"], "rejected", "{a}");
        // The genuine reports after it are used.
        let a = s.ok_post(&ingest, path, &r[1]).await;
        assert_eq!(a["surfacing"]["status"], "used", "{a}");
        // A second fix of the same surfacing a few minutes later is not a new cycle.
        let mut again = r[1].clone();
        let t = chrono::DateTime::parse_from_rfc3339(r[1]["time"].as_str().unwrap()).unwrap()
            + chrono::Duration::minutes(4);
        again["time"] = json!(t.to_rfc3339());
        again["lat_deg"] = json!(r[1]["lat_deg"].as_f64().unwrap() + 0.0002);
        let b = s.ok_post(&ingest, path, &again).await;
        assert_eq!(b["surfacing"]["status"], "repeat", "{b}");
        assert_eq!(b["forecast"]["id"], a["forecast"]["id"]);
        // An unchanged battery percent (coarse readings) is no information, not a zero factor.
        let mut flat = r[2].clone();
        flat["battery_percent"] = json!(100.0);
        let c = s.ok_post(&ingest, path, &flat).await;
        let factor = c["forecast"]["energy_calibration"]["factor"]
            .as_f64()
            .unwrap();
        assert!(factor >= 0.2, "{factor}");
        assert!(
            c["forecast"]["end"]["energy_left_percent"]
                .as_f64()
                .unwrap()
                <= 100.0
        );
        // Everything is still readable.
        s.ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        s.ok_get(ADMIN, &format!("/v1/missions/{mission}/forecasts"))
            .await;
        s.ok_get(ADMIN, &format!("/v1/missions/{mission}/track"))
            .await;
        // An ingest token learns nothing of other gliders, not even whether they exist.
        let (st, _) = s
            .post(&ingest, "/v1/gliders/NO-SUCH-GLIDER/surfacings", &r[3])
            .await;
        assert_eq!(st.as_u16(), 403);
        s.stop().await;
    }
);

on_both_databases!(
    a_glider_flies_one_mission_however_many_starts_race,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-RACE").await;
        let mut ids = Vec::new();
        for _ in 0..6 {
            let m = s
                .ok_post(
                    ADMIN,
                    "/v1/missions",
                    &json!({"plan": scenarios::nice_calvi(), "glider": "SEA-RACE"}),
                )
                .await;
            ids.push(m["id"].as_str().unwrap().to_string());
        }
        let mut tasks = Vec::new();
        for id in &ids {
            let (http, url) = (s.http.clone(), format!("{}/v1/missions/{id}/start", s.base));
            tasks.push(tokio::spawn(async move {
                http.post(url)
                    .bearer_auth(ADMIN)
                    .send()
                    .await
                    .unwrap()
                    .status()
                    .as_u16()
            }));
        }
        let mut codes = Vec::new();
        for t in tasks {
            codes.push(t.await.unwrap());
        }
        assert_eq!(codes.iter().filter(|c| **c == 200).count(), 1, "{codes:?}");
        assert!(codes.iter().all(|c| *c == 200 || *c == 409), "{codes:?}");
        let active = s.ok_get(ADMIN, "/v1/missions?status=active").await;
        assert_eq!(active.as_array().unwrap().len(), 1);
        s.stop().await;
    }
);

on_both_databases!(
    a_dataset_whose_file_is_gone_is_failed_and_passed_over,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-GONE").await;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("currents.nc");
        let plan = scenarios::nice_calvi();
        let field = scenarios::ligurian_sea_for(&plan)
            .gridded_currents(2)
            .unwrap();
        glidepath::env::netcdf::export::write_currents(&field, &path, "SYNTHETIC test").unwrap();
        let d = s
            .ok_post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "currents", "name": "soon gone", "path": path,
            "valid_from": "2024-03-01T00:00:00Z"}),
            )
            .await;
        std::fs::remove_file(&path).unwrap();
        // The start still forecasts (in still water) and the dataset says why it is not used.
        let m = s.started_mission("SEA-GONE", &plan).await;
        let f = s.ok_get(ADMIN, &format!("/v1/missions/{m}/forecast")).await;
        assert!(f["inputs"]["currents_dataset"].is_null(), "{}", f["inputs"]);
        let d = s
            .ok_get(
                ADMIN,
                &format!("/v1/datasets/{}", d["id"].as_str().unwrap()),
            )
            .await;
        assert_eq!(d["status"], "failed");
        assert!(
            d["error"].as_str().unwrap().contains("cannot be loaded"),
            "{d}"
        );
        // An empty observed track has no geometry (an empty LineString is not GeoJSON).
        let track = s.ok_get(ADMIN, &format!("/v1/missions/{m}/track")).await;
        assert!(track["features"][0]["geometry"].is_null(), "{track}");
        s.stop().await;
    }
);

on_both_databases!(
    waypoints_flown_twice_get_their_own_arrivals,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-TWICE").await;
        let mut plan = scenarios::nice_calvi();
        let leg = plan.segments[0].clone();
        let mut back = leg.clone();
        std::mem::swap(&mut back.from, &mut back.to);
        plan.segments = vec![leg.clone(), back, leg];
        let m = s.started_mission("SEA-TWICE", &plan).await;
        let f = s.ok_get(ADMIN, &format!("/v1/missions/{m}/forecast")).await;
        let times: Vec<f64> = f["waypoints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["arrival_time_s"].as_f64().unwrap())
            .collect();
        assert_eq!(times.len(), 3);
        assert!(times[0] < times[1] && times[1] < times[2], "{times:?}");
        // The last arrival is within the last cycle (which then ends at the surface).
        let end = f["end"]["time_s"].as_f64().unwrap();
        assert!(
            times[2] <= end && end - times[2] < 3.0 * 3600.0,
            "{times:?} {end}"
        );
        s.stop().await;
    }
);

on_both_databases!(
    a_revoked_admin_token_in_the_environment_is_refused_at_start,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let other = s
            .ok_post(ADMIN, "/v1/tokens", &json!({"role": "admin"}))
            .await;
        let tokens = s.ok_get(ADMIN, "/v1/tokens").await;
        let env_id = tokens
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["label"] == "GLIDEPATH_ADMIN_TOKEN")
            .unwrap()["id"]
            .as_str()
            .unwrap()
            .to_string();
        let other = other["token"].as_str().unwrap();
        let (st, _) = s
            .send(
                reqwest::Method::DELETE,
                Some(other),
                &format!("/v1/tokens/{env_id}"),
                None,
            )
            .await;
        assert_eq!(st.as_u16(), 204);
        s.stop().await;
        let e = glidepath::service::start(test_config(&db), Some(ADMIN.into()))
            .await
            .err()
            .expect("a revoked token must not come back");
        assert!(e.to_string().contains("revoked"), "{e}");
    }
);
