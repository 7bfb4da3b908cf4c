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
