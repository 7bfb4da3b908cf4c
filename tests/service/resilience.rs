//! Bad input gets a problem+json naming the field; a restart in the middle of a mission loses
//! nothing.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::{Value, json};

on_both_databases!(
    bad_input_is_refused_naming_the_problem,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-BAD").await;
        s.started_mission("SEA-BAD", &scenarios::nice_calvi()).await;
        let rec = truth(&scenarios::nice_calvi(), Current::ZERO, 1.0).surfacings;
        let good = report(&rec[0]);
        let url = format!("{}/v1/gliders/SEA-BAD/surfacings", s.base);
        let raw = |body: &'static str, ctype: &'static str| {
            let (http, url, ingest) = (s.http.clone(), url.clone(), ingest.clone());
            async move {
                let r = http
                    .post(url)
                    .bearer_auth(ingest)
                    .header("content-type", ctype)
                    .body(body)
                    .send()
                    .await
                    .unwrap();
                let st = r.status().as_u16();
                let ct = r.headers()["content-type"].to_str().unwrap().to_string();
                (st, ct, r.json::<Value>().await.unwrap())
            }
        };
        let (st, ct, p) = raw("{\"time\": ", "application/json").await;
        assert_eq!(st, 400, "{p}");
        assert_eq!(ct, "application/problem+json");
        let (st, _, p) = raw(
        "{\"time\":\"2024-03-01T06:00:00Z\",\"lat_deg\":NaN,\"lon_deg\":7,\"dive\":1,\"battery_percent\":90}",
        "application/json",
    )
    .await;
        assert_eq!(st, 400, "NaN is not JSON: {p}");
        let (st, _, _) = raw("lat=43", "text/plain").await;
        assert_eq!(st, 415);
        let cases: Vec<(Value, &str)> = vec![
            (json!({"lat_deg": 95.0}), "lat_deg"),
            (json!({"lon_deg": -400.0}), "lon_deg"),
            (json!({"lat_deg": 1e308}), "lat_deg"),
            (json!({"time": "yesterday"}), "time"),
            (json!({"battery_percent": 140.0}), "battery_percent"),
            (json!({"dive": -3}), "dive"),
            (json!({"dive": "three"}), "dive"),
            (
                json!({"dead_reckoned": {"lat_deg": 43.0, "lon_deg": 999.0}}),
                "dead_reckoned.lon_deg",
            ),
            (json!({"heading_deg": 1e9}), "heading_deg"),
            (json!({"unexpected": 1}), "."),
        ];
        for (patch, field) in cases {
            let mut body = good.clone();
            for (k, v) in patch.as_object().unwrap() {
                body[k] = v.clone();
            }
            let (st, p) = s
                .post(&ingest, "/v1/gliders/SEA-BAD/surfacings", &body)
                .await;
            assert_eq!(st.as_u16(), 422, "{patch}: {p}");
            if field != "." {
                assert_eq!(p["field"], field, "{patch}: {p}");
            }
            assert!(p["detail"].as_str().unwrap().len() > 5);
        }
        let mut no_battery = good.clone();
        no_battery
            .as_object_mut()
            .unwrap()
            .remove("battery_percent");
        let (st, p) = s
            .post(&ingest, "/v1/gliders/SEA-BAD/surfacings", &no_battery)
            .await;
        assert_eq!(
            (st.as_u16(), p["field"].as_str()),
            (422, Some("battery_percent"))
        );
        // Oversized bodies.
        let big = json!({"plan": {"name": "x".repeat(100 * 1024)}});
        let (st, p) = s.post(ADMIN, "/v1/missions", &big).await;
        assert_eq!(st.as_u16(), 413, "{p}");
        // Unknown glider, mission, route.
        let (st, _) = s.post(ADMIN, "/v1/gliders/NOPE/surfacings", &good).await;
        assert_eq!(st.as_u16(), 404);
        let (st, _) = s.get(ADMIN, "/v1/missions/nope/forecast").await;
        assert_eq!(st.as_u16(), 404);
        let (st, p) = s.get(ADMIN, "/v1/missions/x/track?forecasts=-1").await;
        assert_eq!(st.as_u16(), 400);
        assert!(
            p["detail"].as_str().unwrap().contains("query string"),
            "{p}"
        );
        let (st, p) = s.get(ADMIN, "/v1/nothing-here").await;
        assert_eq!((st.as_u16(), p["status"].as_u64()), (404, Some(404)));
        // A plan error names the plan's field.
        let mut plan = serde_json::to_value(scenarios::nice_calvi()).unwrap();
        plan["waypoints"][1]["lat_deg"] = json!(123.0);
        let (st, p) = s.post(ADMIN, "/v1/missions", &json!({"plan": plan})).await;
        assert_eq!(st.as_u16(), 422, "{p}");
        assert!(
            p["field"].as_str().unwrap().starts_with("plan.waypoints"),
            "{p}"
        );
        let (st, p) = s
            .post(ADMIN, "/v1/missions", &json!({"plan_toml": "name = 3"}))
            .await;
        assert_eq!(st.as_u16(), 422, "{p}");
        // Nothing bad was stored, and the good report still goes through.
        let list = s.ok_get(ADMIN, "/v1/gliders/SEA-BAD/surfacings").await;
        assert_eq!(list.as_array().unwrap().len(), 0);
        s.ok_post(&ingest, "/v1/gliders/SEA-BAD/surfacings", &good)
            .await;
        s.stop().await;
    }
);

on_both_databases!(
    a_restart_in_the_middle_of_a_mission_loses_nothing,
    |db: TestDb| async move {
        let plan = scenarios::nice_calvi();
        let rec = truth(
            &plan,
            Current {
                east_mps: 0.04,
                north_mps: 0.06,
            },
            1.2,
        )
        .surfacings;
        // The same mission on a server that restarts after 5 surfacings …
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-RESTART").await;
        let mission = s.started_mission("SEA-RESTART", &plan).await;
        for r in rec.iter().take(5) {
            s.ok_post(&ingest, "/v1/gliders/SEA-RESTART/surfacings", &report(r))
                .await;
        }
        // A request in flight when the shutdown starts is finished.
        let in_flight = {
            let (http, url, body, ingest) = (
                s.http.clone(),
                format!("{}/v1/gliders/SEA-RESTART/surfacings", s.base),
                report(&rec[5]),
                ingest.clone(),
            );
            tokio::spawn(async move { http.post(url).bearer_auth(ingest).json(&body).send().await })
        };
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
        s.stop().await;
        let r = in_flight
            .await
            .unwrap()
            .expect("the request in flight was answered");
        assert!(r.status().is_success(), "{}", r.status());
        let mut s = TestServer::start(&db).await;
        for r in rec.iter().skip(6).take(4) {
            s.ok_post(&ingest, "/v1/gliders/SEA-RESTART/surfacings", &report(r))
                .await;
        }
        let after_restart = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        let list = s.ok_get(ADMIN, "/v1/gliders/SEA-RESTART/surfacings").await;
        assert_eq!(list.as_array().unwrap().len(), 10);
        s.stop().await;
        // … and on one that never stops, on a fresh database.
        let fresh = TestDb::new(Backend::Sqlite).await.unwrap();
        let mut t = TestServer::start(&fresh).await;
        let (_, ingest) = t.glider("SEA-RESTART").await;
        let mission2 = t.started_mission("SEA-RESTART", &plan).await;
        for r in rec.iter().take(10) {
            t.ok_post(&ingest, "/v1/gliders/SEA-RESTART/surfacings", &report(r))
                .await;
        }
        let straight = t
            .ok_get(ADMIN, &format!("/v1/missions/{mission2}/forecast"))
            .await;
        t.stop().await;
        for key in [
            "end",
            "energy_calibration",
            "current_estimate",
            "steering",
            "waypoints",
        ] {
            assert_eq!(
                after_restart[key], straight[key],
                "{key} differs after a restart"
            );
        }
    }
);

#[test]
fn serve_starts_with_no_configuration_and_prints_the_first_admin_token() {
    use std::io::{BufRead, BufReader};
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(["serve", "--listen", "127.0.0.1:0"])
        .current_dir(dir.path())
        .env_remove("GLIDEPATH_ADMIN_TOKEN")
        .env_remove("GLIDEPATH_DATABASE_URL")
        .env_remove("GLIDEPATH_LISTEN")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let listening = lines.next().unwrap().unwrap();
    let token_line = lines.next().unwrap().unwrap();
    let addr = listening.trim_start_matches("listening on ").to_string();
    let token = token_line.rsplit(' ').next().unwrap().to_string();
    assert!(
        token.starts_with("gp_") && token.len() == 67,
        "{token_line}"
    );
    let rt = tokio::runtime::Runtime::new().unwrap();
    let ok = rt.block_on(async {
        let c = reqwest::Client::new();
        let ready = c
            .get(format!("{addr}/readyz"))
            .send()
            .await
            .unwrap()
            .status();
        let me = c
            .get(format!("{addr}/v1/tokens"))
            .bearer_auth(&token)
            .send()
            .await
            .unwrap()
            .status();
        (ready.as_u16(), me.as_u16())
    });
    assert_eq!(ok, (200, 200));
    // The SQLite file was created where it was started.
    assert!(dir.path().join("glidepath.db").exists());
    // SIGTERM: a graceful stop.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    // A second start on the same database prints no new token.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
        .args(["token", "list"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let listing = String::from_utf8_lossy(&out.stdout);
    assert_eq!(listing.lines().count(), 1, "{listing}");
    assert!(!listing.contains(&token));
}
