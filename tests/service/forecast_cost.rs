//! A forecast's cost is bounded: plans too costly to simulate are refused by the library's
//! validation (CLI and API alike), a forecast over the server's step budget is answered 422
//! problem+json, expensive forecasts cannot keep a glider waiting for its surfacing answer, and
//! a request that runs out of time is answered 503 problem+json, never an empty body.

use crate::common::glidepath;
use crate::harness::*;
use glidepath::dive::TimeStep;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::{Value, json};
use std::time::{Duration, Instant};

/// Nice and back, 60 legs at the smallest fixed step, flown until the battery is empty: about
/// 2.7 million steps, the most the default step budget lets through, some tenths of a second
/// of CPU each.
fn expensive() -> glidepath::mission::MissionPlan {
    let mut plan = with_step(TimeStep::Fixed { step_s: 1.0 }, 60.0);
    let leg = plan.segments[0].clone();
    let back = glidepath::mission::plan::Segment {
        from: leg.to.clone(),
        to: leg.from.clone(),
        ..leg.clone()
    };
    plan.segments = (0..60)
        .map(|i| {
            if i % 2 == 0 {
                leg.clone()
            } else {
                back.clone()
            }
        })
        .collect();
    plan.limits.stop_at_critical_battery = false;
    plan
}

fn with_step(step: TimeStep, days: f64) -> glidepath::mission::MissionPlan {
    let mut plan = scenarios::nice_calvi();
    plan.time_step = step;
    plan.limits.max_duration_days = days;
    plan
}

#[test]
fn the_cli_refuses_plans_too_costly_to_simulate_naming_the_field_and_the_limit() {
    let (ok, _, err) = glidepath(&["simulate", "examples/nice-calvi.toml", "--step", "0.1"]);
    assert!(!ok, "a 0.1 s step is accepted");
    assert!(
        err.contains("time_step.step_s") && err.contains("at least 1 s"),
        "{err}"
    );
    let dir = tempfile::tempdir().unwrap();
    let long = dir.path().join("long.toml");
    std::fs::write(
        &long,
        scenarios::NICE_CALVI_TOML
            .replace("max_duration_days = 30.0", "max_duration_days = 3650.0")
            .replace(
                "mode = \"adaptive\"        # or: mode = \"fixed\", step_s = 20.0\nmax_step_s = 300.0",
                "mode = \"fixed\"\nstep_s = 20.0",
            ),
    )
    .unwrap();
    let (ok, _, err) = glidepath(&["simulate", long.to_str().unwrap()]);
    assert!(!ok, "a 3650-day fixed-step plan is accepted");
    assert!(
        err.contains("limits.max_duration_days") && err.contains("365 days"),
        "{err}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_api_refuses_plans_too_costly_to_simulate_naming_the_field_and_the_limit() {
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = TestServer::start(&db).await;
    let cases = [
        (
            with_step(TimeStep::Fixed { step_s: 0.1 }, 30.0),
            "plan.time_step.step_s",
            "at least 1 s",
        ),
        (
            with_step(TimeStep::Fixed { step_s: 20.0 }, 3650.0),
            "plan.limits.max_duration_days",
            "365 days",
        ),
    ];
    for (plan, field, limit) in cases {
        let (st, p) = s.post(ADMIN, "/v1/missions", &json!({"plan": plan})).await;
        assert_eq!(st.as_u16(), 422, "{p}");
        assert_eq!(p["field"], field, "{p}");
        assert!(p["detail"].as_str().unwrap().contains(limit), "{p}");
    }
    // Adaptive steps may fly the longest plans.
    let (st, p) = s
        .post(
            ADMIN,
            "/v1/missions",
            &json!({"plan": with_step(TimeStep::default(), 3650.0)}),
        )
        .await;
    assert!(st.is_success(), "{p}");
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_forecast_over_the_step_budget_is_refused_as_problem_json() {
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = TestServer::start_with(ServiceConfigExt::with(&db, |c| {
        c.max_forecast_steps = 1000;
    }))
    .await;
    s.glider("SEA-COST").await;
    let m = s
        .ok_post(
            ADMIN,
            "/v1/missions",
            &json!({"plan": scenarios::nice_calvi(), "glider": "SEA-COST"}),
        )
        .await;
    let id = m["id"].as_str().unwrap();
    let r = s
        .http
        .post(format!("{}/v1/missions/{id}/start", s.base))
        .bearer_auth(ADMIN)
        .json(&json!({}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 422);
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    let p: Value = r.json().await.unwrap();
    assert!(
        p["type"]
            .as_str()
            .unwrap()
            .ends_with("/forecast-too-costly"),
        "{p}"
    );
    assert_eq!(p["field"], "plan.time_step", "{p}");
    assert!(
        p["detail"].as_str().unwrap().contains("max_forecast_steps"),
        "{p}"
    );
    // Nothing changed: the mission did not start.
    let m = s.ok_get(ADMIN, &format!("/v1/missions/{id}")).await;
    assert_ne!(m["status"], "active", "{m}");
    s.stop().await;
}

/// Test configurations with a change.
struct ServiceConfigExt;

impl ServiceConfigExt {
    fn with(
        db: &TestDb,
        change: impl FnOnce(&mut glidepath::service::ServiceConfig),
    ) -> glidepath::service::ServiceConfig {
        let mut config = test_config(db);
        change(&mut config);
        config
    }
}

/// A status, content type and body, as received.
async fn answer(r: reqwest::Response) -> (u16, String, String) {
    let status = r.status().as_u16();
    let ctype = r
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    (status, ctype, r.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cheap_surfacing_answers_while_expensive_forecasts_fill_the_pool() {
    const EXPENSIVE: usize = 8;
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = TestServer::start_with(ServiceConfigExt::with(&db, |c| {
        c.forecast_threads = 2;
        c.request_timeout_s = 10.0;
    }))
    .await;
    // The cheap mission flies before the expensive ones start.
    let (_, ingest) = s.glider("SEA-CHEAP").await;
    let cheap = scenarios::nice_calvi();
    s.started_mission("SEA-CHEAP", &cheap).await;
    let first = report(&truth(&cheap, Current::ZERO, 1.0).surfacings[0]);
    let mut expensive_ids = Vec::new();
    for i in 0..EXPENSIVE {
        let name = format!("SEA-COSTLY-{i}");
        s.glider(&name).await;
        let m = s
            .ok_post(
                ADMIN,
                "/v1/missions",
                &json!({"plan": expensive(), "glider": name}),
            )
            .await;
        expensive_ids.push(m["id"].as_str().unwrap().to_string());
    }
    let mut starts = Vec::new();
    for id in expensive_ids {
        let (http, url) = (s.http.clone(), format!("{}/v1/missions/{id}/start", s.base));
        starts.push(tokio::spawn(async move {
            answer(
                http.post(url)
                    .bearer_auth(ADMIN)
                    .json(&json!({}))
                    .send()
                    .await
                    .unwrap(),
            )
            .await
        }));
    }
    // Let the starts take the pool.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let asked = Instant::now();
    let (status, ctype, body) = answer(
        s.http
            .post(format!("{}/v1/gliders/SEA-CHEAP/surfacings", s.base))
            .bearer_auth(&ingest)
            .json(&first)
            .send()
            .await
            .unwrap(),
    )
    .await;
    let waited = asked.elapsed();
    let starts_unanswered = starts.iter().filter(|t| !t.is_finished()).count();
    eprintln!(
        "cheap surfacing: {status} after {waited:?}, {starts_unanswered} of {EXPENSIVE} expensive starts unanswered"
    );
    assert!(
        (200..300).contains(&status),
        "the cheap surfacing got {status} ({ctype}) after {waited:?}: {body:?}"
    );
    assert!(
        starts_unanswered >= EXPENSIVE / 2,
        "the cheap surfacing was answered after {waited:?}, once {} of the {EXPENSIVE} expensive starts were done",
        EXPENSIVE - starts_unanswered
    );
    // Every start is answered: a forecast, or (out of time) a 503 problem+json saying why.
    for start in starts {
        let (status, ctype, body) = start.await.unwrap();
        if status == 503 {
            assert_eq!(ctype, "application/problem+json", "503 with {body:?}");
            let p: Value = serde_json::from_str(&body).unwrap();
            assert!(
                p["detail"].as_str().unwrap().contains("request_timeout_s"),
                "{p}"
            );
        } else {
            assert!((200..300).contains(&status), "{status} {ctype} {body:?}");
        }
    }
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_request_out_of_time_is_answered_503_problem_json() {
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = TestServer::start(&db).await;
    s.glider("SEA-SLOW").await;
    let m = s
        .ok_post(
            ADMIN,
            "/v1/missions",
            &json!({"plan": expensive(), "glider": "SEA-SLOW"}),
        )
        .await;
    let id = m["id"].as_str().unwrap().to_string();
    s.stop().await;
    // Far shorter than the expensive plan's forecast, however fast the machine.
    let mut s = TestServer::start_with(ServiceConfigExt::with(&db, |c| {
        c.request_timeout_s = 0.05;
    }))
    .await;
    let (status, ctype, body) = answer(
        s.http
            .post(format!("{}/v1/missions/{id}/start", s.base))
            .bearer_auth(ADMIN)
            .json(&json!({}))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(status, 503, "{body:?}");
    assert_eq!(ctype, "application/problem+json", "503 with {body:?}");
    let p: Value = serde_json::from_str(&body).unwrap();
    assert!(
        p["detail"].as_str().unwrap().contains("request_timeout_s"),
        "{p}"
    );
    s.stop().await;
}
