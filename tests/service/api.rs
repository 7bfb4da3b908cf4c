//! The surfacing → forecast loop and the resources around it.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::{Value, json};

fn truth_surfacings() -> Vec<glidepath::mission::SurfacingRecord> {
    truth(
        &scenarios::nice_calvi(),
        Current {
            east_mps: 0.05,
            north_mps: 0.0,
        },
        1.1,
    )
    .surfacings
}

on_both_databases!(
    concurrent_duplicates_are_stored_once_with_one_answer,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-DUP").await;
        let mission = s.started_mission("SEA-DUP", &scenarios::nice_calvi()).await;
        let rec = truth_surfacings();
        let body = report(&rec[0]);
        let mut tasks = Vec::new();
        for _ in 0..8 {
            let http = s.http.clone();
            let url = format!("{}/v1/gliders/SEA-DUP/surfacings", s.base);
            let (body, token) = (body.clone(), ingest.clone());
            tasks.push(tokio::spawn(async move {
                let r = http
                    .post(url)
                    .bearer_auth(token)
                    .json(&body)
                    .send()
                    .await
                    .unwrap();
                let status = r.status().as_u16();
                (status, r.json::<Value>().await.unwrap())
            }));
        }
        let mut answers = Vec::new();
        for t in tasks {
            answers.push(t.await.unwrap());
        }
        let created = answers.iter().filter(|(st, _)| *st == 201).count();
        assert_eq!(
            created,
            1,
            "exactly one copy is new: {:?}",
            answers.iter().map(|a| a.0).collect::<Vec<_>>()
        );
        assert!(answers.iter().all(|(st, _)| *st == 200 || *st == 201));
        let first = &answers[0].1;
        for (_, a) in &answers {
            assert_eq!(a["surfacing"]["id"], first["surfacing"]["id"]);
            assert_eq!(
                a["forecast"], first["forecast"],
                "same answer for every copy"
            );
        }
        let list = s.ok_get(ADMIN, "/v1/gliders/SEA-DUP/surfacings").await;
        assert_eq!(list.as_array().unwrap().len(), 1);
        // Later, a retransmission still gets the same answer.
        let (status, again) = s
            .post(&ingest, "/v1/gliders/SEA-DUP/surfacings", &body)
            .await;
        assert_eq!(status.as_u16(), 200);
        assert_eq!(again["forecast"], first["forecast"]);
        let forecasts = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecasts"))
            .await;
        assert_eq!(
            forecasts.as_array().unwrap().len(),
            2,
            "start + one surfacing"
        );
        s.stop().await;
    }
);

on_both_databases!(
    out_of_order_reports_are_placed_in_time_order,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-OOO").await;
        s.started_mission("SEA-OOO", &scenarios::nice_calvi()).await;
        let rec = truth_surfacings();
        let path = "/v1/gliders/SEA-OOO/surfacings";
        let a0 = s.ok_post(&ingest, path, &report(&rec[0])).await;
        let a2 = s.ok_post(&ingest, path, &report(&rec[2])).await;
        let a1 = s.ok_post(&ingest, path, &report(&rec[1])).await;
        assert_eq!(a0["surfacing"]["status"], "used");
        assert_eq!(a2["surfacing"]["status"], "used");
        assert_eq!(a1["surfacing"]["status"], "late");
        // The late report is answered with the forecast in force, from the newest fix.
        assert_eq!(a1["forecast"]["id"], a2["forecast"]["id"]);
        let list = s.ok_get(ADMIN, path).await;
        let dives: Vec<u64> = list
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["dive"].as_u64().unwrap())
            .collect();
        assert_eq!(
            dives,
            vec![rec[0].dive as u64, rec[1].dive as u64, rec[2].dive as u64]
        );
        s.stop().await;
    }
);

on_both_databases!(
    impossible_fixes_are_flagged_and_not_used,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-JUMP").await;
        s.started_mission("SEA-JUMP", &scenarios::nice_calvi())
            .await;
        let rec = truth_surfacings();
        let path = "/v1/gliders/SEA-JUMP/surfacings";
        s.ok_post(&ingest, path, &report(&rec[0])).await;
        let good = s.ok_post(&ingest, path, &report(&rec[1])).await;
        let mut jump = report(&rec[2]);
        jump["lat_deg"] = json!(rec[2].position.lat_deg + 1.0); // 111 km in one cycle
        let bad = s.ok_post(&ingest, path, &jump).await;
        assert_eq!(bad["surfacing"]["status"], "rejected");
        assert!(
            bad["surfacing"]["flag"].as_str().unwrap().contains("m/s"),
            "{bad}"
        );
        assert_eq!(
            bad["forecast"]["id"], good["forecast"]["id"],
            "the estimate is not moved"
        );
        // Stored all the same.
        let list = s.ok_get(ADMIN, path).await;
        assert_eq!(list.as_array().unwrap().len(), 3);
        // The next good fix is used and judged against the last good one.
        let next = s.ok_post(&ingest, path, &report(&rec[3])).await;
        assert_eq!(next["surfacing"]["status"], "used");
        let c = next["forecast"]["last_cycle"]["current"]["east_mps"]
            .as_f64()
            .unwrap();
        assert!(c.abs() < 0.2, "{next}");
        s.stop().await;
    }
);

on_both_databases!(amendments_keep_every_version, |db: TestDb| async move {
    let mut s = TestServer::start(&db).await;
    let (_, ingest) = s.glider("SEA-AMEND").await;
    let plan = scenarios::sea041();
    let mission = s.started_mission("SEA-AMEND", &plan).await;
    let segments = plan.segments.len();
    let r = s
        .ok_post(
            ADMIN,
            &format!("/v1/missions/{mission}/amendments"),
            &json!({"reason": "avoid a ship", "operations": [
                {"op": "insert_waypoint", "segment": 0,
                 "waypoint": {"name": "detour", "lat_deg": 43.5, "lon_deg": 7.7, "validation_distance_m": 1000.0}},
                {"op": "set_profiles", "from_segment": 1, "payload_profile": plan.payload_profiles[0].name},
            ]}),
        )
        .await;
    assert_eq!(r["mission"]["plan_version"], 2);
    assert_eq!(r["forecast"]["target_waypoint"]["name"], "detour");
    assert_eq!(r["forecast"]["trigger"], "amendment");
    let versions = s
        .ok_get(ADMIN, &format!("/v1/missions/{mission}/plans"))
        .await;
    let versions = versions.as_array().unwrap();
    assert_eq!(versions.len(), 2);
    assert_eq!(
        versions[0]["plan"]["segments"].as_array().unwrap().len(),
        segments
    );
    assert_eq!(
        versions[1]["plan"]["segments"].as_array().unwrap().len(),
        segments + 1
    );
    assert_eq!(versions[1]["amendment"]["reason"], "avoid a ship");
    assert!(versions[1]["author"].as_str().unwrap().contains("admin"));
    let v1 = s
        .ok_get(ADMIN, &format!("/v1/missions/{mission}/plans/1"))
        .await;
    assert_eq!(v1["plan"], versions[0]["plan"]);
    // Skip the detour again.
    let r = s
        .ok_post(
            ADMIN,
            &format!("/v1/missions/{mission}/amendments"),
            &json!({"operations": [{"op": "skip_waypoint", "segment": 0}]}),
        )
        .await;
    assert_eq!(r["mission"]["plan_version"], 3);
    assert_ne!(r["forecast"]["target_waypoint"]["name"], "detour");
    // A bad operation names itself and changes nothing.
    let (status, p) = s
        .post(
            ADMIN,
            &format!("/v1/missions/{mission}/amendments"),
            &json!({"operations": [{"op": "skip_waypoint", "segment": 99}]}),
        )
        .await;
    assert_eq!(status.as_u16(), 422);
    assert_eq!(p["field"], "operations[0].segment");
    let (status, p) = s
        .post(ADMIN, &format!("/v1/missions/{mission}/amendments"),
            &json!({"operations": [{"op": "set_profiles", "from_segment": 0, "navigation_profile": "nope"}]}))
        .await;
    assert_eq!(status.as_u16(), 422, "{p}");
    let events = s
        .ok_get(ADMIN, &format!("/v1/missions/{mission}/events"))
        .await;
    let actions: Vec<&str> = events
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["action"].as_str().unwrap())
        .collect();
    assert_eq!(actions, vec!["create", "start", "amend", "amend"]);
    // Surfacings still flow after amendments.
    let rec = truth(&plan, Current::ZERO, 1.0).surfacings;
    let a = s
        .ok_post(
            &ingest,
            "/v1/gliders/SEA-AMEND/surfacings",
            &report(&rec[0]),
        )
        .await;
    assert_eq!(a["forecast"]["inputs"]["plan_version"], 3);
    s.stop().await;
});

on_both_databases!(mission_life_cycle_and_track, |db: TestDb| async move {
    let mut s = TestServer::start(&db).await;
    let (_, ingest) = s.glider("SEA-LIFE").await;
    s.glider("SEA-OTHER").await;
    let plan = scenarios::nice_calvi();
    let m = s
        .ok_post(ADMIN, "/v1/missions", &json!({"plan": plan}))
        .await;
    let id = m["id"].as_str().unwrap();
    assert_eq!(m["status"], "planned");
    let (st, p) = s
        .post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
        .await;
    assert_eq!(st.as_u16(), 409, "no glider yet: {p}");
    s.ok_post(
        ADMIN,
        &format!("/v1/missions/{id}/assign"),
        &json!({"glider": "SEA-LIFE"}),
    )
    .await;
    // Surfacings before the start are refused, not silently dropped.
    let rec = truth_surfacings();
    let (st, _) = s
        .post(&ingest, "/v1/gliders/SEA-LIFE/surfacings", &report(&rec[0]))
        .await;
    assert_eq!(st.as_u16(), 409);
    s.ok_post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
        .await;
    // A second mission cannot start on the same glider.
    let other = s.started_mission("SEA-OTHER", &plan).await;
    let m2 = s
        .ok_post(
            ADMIN,
            "/v1/missions",
            &json!({"plan": plan, "glider": "SEA-LIFE"}),
        )
        .await;
    let (st, _) = s
        .post(
            ADMIN,
            &format!("/v1/missions/{}/start", m2["id"].as_str().unwrap()),
            &json!({}),
        )
        .await;
    assert_eq!(st.as_u16(), 409);
    for r in rec.iter().take(3) {
        s.ok_post(&ingest, "/v1/gliders/SEA-LIFE/surfacings", &report(r))
            .await;
    }
    let paused = s
        .ok_post(ADMIN, &format!("/v1/missions/{id}/pause"), &json!({}))
        .await;
    assert_eq!(paused["status"], "paused");
    // A paused mission still takes surfacings in.
    s.ok_post(&ingest, "/v1/gliders/SEA-LIFE/surfacings", &report(&rec[3]))
        .await;
    s.ok_post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
        .await;
    let track = s
        .ok_get(ADMIN, &format!("/v1/missions/{id}/track?forecasts=2"))
        .await;
    assert_eq!(track["type"], "FeatureCollection");
    let features = track["features"].as_array().unwrap();
    assert_eq!(features.len(), 3);
    assert_eq!(features[0]["properties"]["kind"], "observed");
    assert_eq!(
        features[0]["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
    assert_eq!(features[1]["properties"]["kind"], "forecast");
    let active = s.ok_get(ADMIN, "/v1/missions?status=active").await;
    assert_eq!(active.as_array().unwrap().len(), 2);
    let ended = s
        .ok_post(ADMIN, &format!("/v1/missions/{id}/end"), &json!({}))
        .await;
    assert_eq!(ended["status"], "ended");
    let (st, _) = s
        .post(&ingest, "/v1/gliders/SEA-LIFE/surfacings", &report(&rec[4]))
        .await;
    assert_eq!(st.as_u16(), 409, "an ended mission takes no surfacings");
    let _ = other;
    s.stop().await;
});

on_both_databases!(
    simulations_run_as_jobs_and_can_be_cancelled,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let job = s
            .ok_post(
                ADMIN,
                "/v1/simulations",
                &json!({"plan": scenarios::nice_calvi()}),
            )
            .await;
        let id = job["id"].as_str().unwrap().to_string();
        let mut done = Value::Null;
        for _ in 0..200 {
            done = s.ok_get(ADMIN, &format!("/v1/simulations/{id}")).await;
            if done["state"] == "done" {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
        assert_eq!(done["state"], "done", "{done}");
        assert_eq!(
            done["result"]["metrics"]["stop_reason"]["reason"],
            "plan_complete"
        );
        assert!(done["result"]["metrics"]["dives"].as_u64().unwrap() > 20);
        // An invalid plan is refused at once, naming the field.
        let (st, p) = s
            .post(ADMIN, "/v1/simulations", &json!({"plan": {"name": "x"}}))
            .await;
        assert_eq!(st.as_u16(), 422, "{p}");
        s.stop().await;
        let config = ServiceConfigExt::no_worker(&db);
        let mut s = TestServer::start_with(config).await;
        let job = s
            .ok_post(
                ADMIN,
                "/v1/simulations",
                &json!({"plan": scenarios::nice_calvi()}),
            )
            .await;
        let id = job["id"].as_str().unwrap();
        let c = s
            .ok_post(ADMIN, &format!("/v1/simulations/{id}/cancel"), &json!({}))
            .await;
        assert_eq!(c["state"], "cancelled");
        // A server that runs jobs does not run it.
        s.stop().await;
        let mut s = TestServer::start(&db).await;
        tokio::time::sleep(std::time::Duration::from_millis(300)).await;
        let after = s.ok_get(ADMIN, &format!("/v1/simulations/{id}")).await;
        assert_eq!(after["state"], "cancelled");
        assert!(after["result"].is_null());
        s.stop().await;
    }
);

/// A configuration for an API-only server (it runs no jobs).
pub struct ServiceConfigExt;

impl ServiceConfigExt {
    pub fn no_worker(db: &TestDb) -> glidepath::service::ServiceConfig {
        glidepath::service::ServiceConfig {
            run_jobs: false,
            ..test_config(db)
        }
    }
}

on_both_databases!(
    metrics_health_and_openapi_need_no_token,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-METRICS").await;
        let mission = s
            .started_mission("SEA-METRICS", &scenarios::nice_calvi())
            .await;
        s.ok_post(
            &ingest,
            "/v1/gliders/SEA-METRICS/surfacings",
            &report(&truth_surfacings()[0]),
        )
        .await;
        let (st, body) = s.send(reqwest::Method::GET, None, "/healthz", None).await;
        assert_eq!((st.as_u16(), body.as_str()), (200, Some("ok\n")));
        let (st, _) = s.send(reqwest::Method::GET, None, "/readyz", None).await;
        assert_eq!(st.as_u16(), 200);
        let (st, metrics) = s.send(reqwest::Method::GET, None, "/metrics", None).await;
        assert_eq!(st.as_u16(), 200);
        let text = metrics.as_str().unwrap();
        assert!(text.contains("glidepath_http_requests_total{"), "{text}");
        assert!(
            text.contains("route=\"/v1/gliders/{id}/surfacings\""),
            "{text}"
        );
        assert!(
            text.contains("glidepath_forecast_compute_seconds_count{trigger=\"surfacing\"} 1"),
            "{text}"
        );
        assert!(text.contains("glidepath_active_missions 1"), "{text}");
        assert!(!text.contains(&mission), "metrics carry no mission ids");
        assert!(
            !text.contains("SEA-METRICS"),
            "metrics carry no glider names"
        );
        let (st, yaml) = s
            .send(reqwest::Method::GET, None, "/openapi.yaml", None)
            .await;
        assert_eq!(st.as_u16(), 200);
        assert_eq!(yaml.as_str().unwrap(), glidepath::service::openapi::yaml());
        s.stop().await;
    }
);

#[test]
fn the_checked_in_openapi_document_is_what_the_code_generates() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml");
    let checked_in = std::fs::read_to_string(path).unwrap_or_default();
    let generated = glidepath::service::openapi::yaml();
    assert!(
        checked_in == generated,
        "openapi.yaml is stale: run `cargo run -- openapi --out openapi.yaml`"
    );
    // Every route of the router is documented.
    for path in [
        "/v1/gliders/{id}/surfacings",
        "/v1/missions/{id}/forecast",
        "/v1/missions/{id}/amendments",
        "/v1/simulations/{id}/cancel",
        "/v1/datasets",
        "/v1/tokens/{id}",
    ] {
        assert!(
            generated.contains(&format!("  {path}:")),
            "{path} is not documented"
        );
    }
    assert!(
        !generated.contains("description: ''"),
        "every response needs a description"
    );
}

on_both_databases!(
    warnings_name_what_threatens_the_mission,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-WARN").await;
        let mut plan = scenarios::nice_calvi();
        plan.initial_charge_percent = 16.0;
        plan.limits.stop_at_critical_battery = false;
        let mission = s.started_mission("SEA-WARN", &plan).await;
        let f = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        let codes: Vec<&str> = f["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap())
            .collect();
        assert!(codes.contains(&"battery_low"), "{codes:?}");
        // A cross-current stronger than the glider: no heading holds the track.
        let rec = truth(&plan, Current::ZERO, 1.0).surfacings;
        let mut body = report(&rec[1]);
        // The glider's dead reckoning puts it 19 km south-west of its fix after two cycles.
        body["dead_reckoned"] = json!({"lat_deg": rec[1].position.lat_deg - 0.12, "lon_deg": rec[1].position.lon_deg - 0.16});
        let a = s
            .ok_post(&ingest, "/v1/gliders/SEA-WARN/surfacings", &body)
            .await;
        assert_eq!(
            a["forecast"]["steering"]["solvable"], false,
            "{} {}",
            a["forecast"]["steering"], a["forecast"]["last_cycle"]
        );
        let codes: Vec<&str> = a["forecast"]["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap())
            .collect();
        assert!(codes.contains(&"waypoint_unreachable"), "{codes:?}");
        assert_eq!(
            a["forecast"]["last_cycle"]["current_source"],
            "glider_dead_reckoning"
        );
        s.stop().await;
    }
);
