//! The forecast's ensemble through the service: the surfacing's answer says it is pending (the
//! heading is not kept waiting), `GET …/forecast` has it once computed, with its quantiles in
//! order and its members as configured, stored beside the forecast (the same on every read
//! and after a restart); a server with ensembles off adds no section.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::Value;

async fn ready_ensemble(s: &TestServer, mission: &str, forecast_id: &str) -> Value {
    for _ in 0..600 {
        let f = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert_eq!(f["id"], forecast_id, "a newer forecast came: {f}");
        if f["ensemble"]["status"] == "ready" {
            return f["ensemble"].clone();
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
    panic!("the ensemble of {forecast_id} was not ready within 60 s");
}

on_both_databases!(
    a_surfacing_forecast_gets_its_ensemble_after_the_answer,
    |db: TestDb| async move {
        let config = glidepath::service::ServiceConfig {
            ensemble_members: 24,
            ..test_config(&db)
        };
        let mut s = TestServer::start_with(config.clone()).await;
        let (_, ingest) = s.glider("SEA-ENS").await;
        let plan = scenarios::nice_calvi();
        let truth = truth(
            &plan,
            Current {
                east_mps: 0.03,
                north_mps: -0.02,
            },
            1.1,
        );
        let mission = s.started_mission("SEA-ENS", &plan).await;
        let answer = s
            .ok_post(
                &ingest,
                "/v1/gliders/SEA-ENS/surfacings",
                &report(&truth.surfacings[2]),
            )
            .await;
        let forecast = &answer["forecast"];
        assert!(forecast["steering"]["heading_deg"].is_number(), "{answer}");
        assert_eq!(forecast["ensemble"]["status"], "pending", "{answer}");
        assert_eq!(forecast["ensemble"]["members"], 24);
        let id = forecast["id"].as_str().unwrap().to_string();

        let e = ready_ensemble(&s, &mission, &id).await;
        assert_eq!(e["members"], 24);
        let body = &e["forecast"];
        assert_eq!(body["members"], 24);
        let calvi = &body["waypoints"][0]["arrival_s"];
        let q = |v: &Value, k: &str| v[k].as_f64().unwrap();
        assert!(
            q(calvi, "p10") <= q(calvi, "p50") && q(calvi, "p50") <= q(calvi, "p90"),
            "{calvi}"
        );
        // The ensemble starts where the forecast does: its median end is near the forecast's.
        let spread_s = q(&body["end"]["time_s"], "p90") - q(&body["end"]["time_s"], "p10");
        assert!(
            (q(&body["end"]["time_s"], "p50") - end_time_s(forecast)).abs()
                <= spread_s.max(3.0 * 3600.0),
            "{body}"
        );
        let p = body["end"]["probability_complete"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p));
        assert!(!body["fan"].as_array().unwrap().is_empty());
        // Stored: the same on every read, and after a restart.
        let again = ready_ensemble(&s, &mission, &id).await;
        assert_eq!(again, e);
        s.stop().await;
        let s = TestServer::start_with(config).await;
        assert_eq!(ready_ensemble(&s, &mission, &id).await, e);
    }
);

on_both_databases!(
    a_server_with_ensembles_off_adds_no_section,
    |db: TestDb| async move {
        let s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-OFF").await;
        let plan = scenarios::nice_calvi();
        let truth = truth(&plan, Current::ZERO, 1.0);
        let mission = s.started_mission("SEA-OFF", &plan).await;
        let answer = s
            .ok_post(
                &ingest,
                "/v1/gliders/SEA-OFF/surfacings",
                &report(&truth.surfacings[1]),
            )
            .await;
        assert!(answer["forecast"].get("ensemble").is_none(), "{answer}");
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        let f = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert!(f.get("ensemble").is_none(), "{f}");
    }
);

async fn put_ensemble(s: &TestServer, token: &str, mission: &str, body: &Value) -> (u16, Value) {
    let (status, v) = s
        .send(
            reqwest::Method::PUT,
            Some(token),
            &format!("/v1/missions/{mission}/ensemble"),
            Some(body),
        )
        .await;
    (status.as_u16(), v)
}

on_both_databases!(
    a_mission_sets_its_members_recovery_points_and_datasets,
    |db: TestDb| async move {
        let data = tempfile::tempdir().unwrap();
        // The server's own ensembles are off: the mission turns its own on.
        let s = TestServer::start(&db).await;
        let mut ids = Vec::new();
        for name in ["older.nc", "newer.nc"] {
            let path = data.path().join(name);
            crate::dataset_sources::write_currents(&path);
            let d = s
                .ok_post(
                    ADMIN,
                    "/v1/datasets",
                    &serde_json::json!({"kind": "currents", "name": name,
                        "path": path.display().to_string(), "valid_from": "2024-03-01T00:00:00Z"}),
                )
                .await;
            ids.push(d["id"].as_str().unwrap().to_string());
        }
        let (_, ingest) = s.glider("SEA-SET").await;
        let plan = scenarios::nice_calvi();
        let truth = truth(&plan, Current::ZERO, 1.0);
        let mission = s.started_mission("SEA-SET", &plan).await;
        // Nothing set yet: the server's defaults.
        let empty = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/ensemble"))
            .await;
        assert_eq!(empty, serde_json::json!({}));

        // Settings that name what is not there are refused, naming it; nothing is stored.
        let refused = [
            (
                serde_json::json!({"recovery": [{"waypoint": "Bastia"}]}),
                422,
                "Bastia",
            ),
            (serde_json::json!({"members": 20000}), 422, "members"),
            (
                serde_json::json!({"current_sigma_mps": -0.1}),
                422,
                "current_sigma_mps",
            ),
            (
                serde_json::json!({"current_datasets": ["no-such-id"]}),
                422,
                "no-such-id",
            ),
            (
                serde_json::json!({"recovery": [{"harbour": {"name": "x", "lat_deg": 95.0, "lon_deg": 0.0}}]}),
                422,
                "latitude",
            ),
            (
                serde_json::json!({"member": 3}),
                422,
                "unknown field `member`",
            ),
        ];
        for (body, status, names) in &refused {
            let (got, answer) = put_ensemble(&s, ADMIN, &mission, body).await;
            assert_eq!(got, *status, "{body}: {answer}");
            assert!(answer.to_string().contains(names), "{body}: {answer}");
        }
        let (got, _) =
            put_ensemble(&s, &ingest, &mission, &serde_json::json!({"members": 3})).await;
        assert_eq!(got, 403);
        assert_eq!(
            s.ok_get(ADMIN, &format!("/v1/missions/{mission}/ensemble"))
                .await,
            empty
        );

        let settings = serde_json::json!({
            "members": 16,
            "current_sigma_mps": 0.05,
            "recovery": ["launch", {"waypoint": "Calvi"}],
            "current_datasets": [ids[0]],
        });
        let (got, answer) = put_ensemble(&s, ADMIN, &mission, &settings).await;
        assert_eq!(got, 200, "{answer}");
        assert_eq!(answer, settings);
        assert_eq!(
            s.ok_get(ADMIN, &format!("/v1/missions/{mission}/ensemble"))
                .await,
            settings
        );
        let answer = s
            .ok_post(
                &ingest,
                "/v1/gliders/SEA-SET/surfacings",
                &report(&truth.surfacings[2]),
            )
            .await;
        let forecast = &answer["forecast"];
        assert_eq!(forecast["ensemble"]["status"], "pending", "{answer}");
        assert_eq!(forecast["ensemble"]["members"], 16);
        let id = forecast["id"].as_str().unwrap();
        let e = ready_ensemble(&s, &mission, id).await;
        let body = &e["forecast"];
        assert_eq!(body["members"], 16);
        // The newest dataset covering the glider, and the older one named by the mission.
        assert_eq!(body["spreads"]["datasets"], 2, "{}", body["spreads"]);
        assert_eq!(body["spreads"]["current_sigma_source"], "configured");
        assert_eq!(body["spreads"]["current_sigma_mps"], 0.05);
        let p = &body["point_of_no_return"];
        let names: Vec<&str> = p["recovery_points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["launch", "Calvi"]);
        // Early in the mission with a full pack, home is far from out of reach.
        assert_eq!(p["can_return_now"], 1.0, "{p}");
        assert_eq!(p["next_cycle_crosses"], false, "{p}");
        let events = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/events"))
            .await;
        let actions: Vec<&str> = events
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["action"].as_str().unwrap())
            .collect();
        assert!(actions.contains(&"ensemble"), "{actions:?}");
        assert!(!actions.contains(&"point_of_no_return"), "{actions:?}");
    }
);

on_both_databases!(
    the_mission_is_warned_when_the_next_cycle_crosses_the_point_of_no_return,
    |db: TestDb| async move {
        let s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-PNR").await;
        // A third of a pack left, and the only harbour some 480 km south: out of reach.
        let mut plan = scenarios::nice_calvi();
        plan.initial_charge_percent = 30.0;
        let truth = truth(&plan, Current::ZERO, 1.0);
        let mission = s.started_mission("SEA-PNR", &plan).await;
        let settings = serde_json::json!({
            "members": 12,
            "recovery": [{"harbour": {"name": "Cagliari", "lat_deg": 39.2, "lon_deg": 9.1}}],
        });
        let (got, answer) = put_ensemble(&s, ADMIN, &mission, &settings).await;
        assert_eq!(got, 200, "{answer}");
        let answer = s
            .ok_post(
                &ingest,
                "/v1/gliders/SEA-PNR/surfacings",
                &report(&truth.surfacings[1]),
            )
            .await;
        let id = answer["forecast"]["id"].as_str().unwrap();
        let e = ready_ensemble(&s, &mission, id).await;
        let p = &e["forecast"]["point_of_no_return"];
        assert_eq!(p["next_cycle_crosses"], true, "{p}");
        assert_eq!(p["can_return_now"], 0.0, "{p}");
        assert_eq!(p["warning"]["code"], "point_of_no_return", "{p}");
        let events = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/events"))
            .await;
        let warned = events
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["action"] == "point_of_no_return")
            .unwrap_or_else(|| panic!("no warning event: {events}"));
        assert_eq!(warned["author"], "glidepath");
        let detail = warned["detail"].as_str().unwrap();
        assert!(
            detail.contains(id) && detail.contains("Cagliari"),
            "{detail}"
        );
    }
);
