//! Tokens and roles: every role against every kind of endpoint.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::mission::scenarios;
use reqwest::Method;
use serde_json::json;

on_both_databases!(
    every_role_against_every_endpoint_kind,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest_a) = s.glider("SEA-A").await;
        s.glider("SEA-B").await;
        let pilot = s
            .ok_post(
                ADMIN,
                "/v1/tokens",
                &json!({"role": "pilot", "label": "Ana"}),
            )
            .await;
        let pilot = pilot["token"].as_str().unwrap().to_string();
        let mission = s.started_mission("SEA-A", &scenarios::nice_calvi()).await;
        s.started_mission("SEA-B", &scenarios::nice_calvi()).await;
        let rec = truth(&scenarios::nice_calvi(), glidepath::env::Current::ZERO, 1.0).surfacings;
        let surfacing = report(&rec[0]);
        let plan = json!({"plan": scenarios::nice_calvi()});

        // (method, path, body, [admin, pilot, ingest of A, none] expected status)
        let cases: Vec<(Method, String, Option<serde_json::Value>, [u16; 4])> = vec![
            (Method::GET, "/v1/tokens".into(), None, [200, 403, 403, 401]),
            (
                Method::POST,
                "/v1/tokens".into(),
                Some(json!({"role": "pilot"})),
                [201, 403, 403, 401],
            ),
            (
                Method::POST,
                "/v1/gliders".into(),
                Some(json!({"name": "NEW"})),
                [201, 403, 403, 401],
            ),
            (
                Method::GET,
                "/v1/gliders".into(),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::GET,
                "/v1/gliders/SEA-A".into(),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::POST,
                "/v1/missions".into(),
                Some(plan.clone()),
                [201, 201, 403, 401],
            ),
            (
                Method::GET,
                "/v1/missions".into(),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::GET,
                format!("/v1/missions/{mission}"),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::GET,
                format!("/v1/missions/{mission}/forecast"),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::GET,
                format!("/v1/missions/{mission}/track"),
                None,
                [200, 200, 403, 401],
            ),
            (
                Method::POST,
                format!("/v1/missions/{mission}/pause"),
                None,
                [409, 200, 403, 401],
            ),
            (
                Method::POST,
                "/v1/simulations".into(),
                Some(plan.clone()),
                [202, 202, 403, 401],
            ),
            (
                Method::GET,
                "/v1/datasets".into(),
                None,
                [200, 200, 403, 401],
            ),
            (Method::GET, "/v1/jobs".into(), None, [200, 200, 403, 401]),
            (
                Method::GET,
                "/v1/gliders/SEA-A/surfacings".into(),
                None,
                [200, 200, 403, 401],
            ),
        ];
        // The pause by the admin comes first, so the pilot's pause meets a paused mission; make
        // the admin's a no-op on a mission that is not active.
        s.ok_post(ADMIN, &format!("/v1/missions/{mission}/pause"), &json!({}))
            .await;
        s.ok_post(ADMIN, &format!("/v1/missions/{mission}/start"), &json!({}))
            .await;
        let tokens = [
            Some(ADMIN),
            Some(pilot.as_str()),
            Some(ingest_a.as_str()),
            None,
        ];
        for (method, path, body, expected) in &cases {
            for (k, token) in tokens.iter().enumerate() {
                if path.ends_with("/pause") && k == 0 {
                    continue;
                }
                let (st, v) = s.send(method.clone(), *token, path, body.as_ref()).await;
                assert_eq!(
                    st.as_u16(),
                    expected[k],
                    "{method} {path} as {}: {v}",
                    ["admin", "pilot", "ingest", "none"][k]
                );
                if !st.is_success() {
                    assert!(v["detail"].is_string(), "problem+json body: {v}");
                }
                if path.ends_with("/pause") && st.is_success() {
                    s.ok_post(ADMIN, &format!("/v1/missions/{mission}/start"), &json!({}))
                        .await;
                }
            }
        }
        // Surfacings: an ingest token posts its own glider's, never another's.
        let (st, _) = s
            .post(&ingest_a, "/v1/gliders/SEA-A/surfacings", &surfacing)
            .await;
        assert_eq!(st.as_u16(), 201);
        let (st, p) = s
            .post(&ingest_a, "/v1/gliders/SEA-B/surfacings", &surfacing)
            .await;
        assert_eq!(st.as_u16(), 403, "{p}");
        let (st, _) = s
            .send(
                Method::POST,
                None,
                "/v1/gliders/SEA-A/surfacings",
                Some(&surfacing),
            )
            .await;
        assert_eq!(st.as_u16(), 401);
        let (st, _) = s
            .post("gp_not_a_token", "/v1/gliders/SEA-A/surfacings", &surfacing)
            .await;
        assert_eq!(st.as_u16(), 401);
        // A revoked token stops working at once.
        let t = s
            .ok_post(ADMIN, "/v1/tokens", &json!({"role": "pilot"}))
            .await;
        let (tid, tok) = (t["id"].as_str().unwrap(), t["token"].as_str().unwrap());
        s.ok_get(tok, "/v1/missions").await;
        let (st, _) = s
            .send(
                Method::DELETE,
                Some(ADMIN),
                &format!("/v1/tokens/{tid}"),
                None,
            )
            .await;
        assert_eq!(st.as_u16(), 204);
        let (st, _) = s.get(tok, "/v1/missions").await;
        assert_eq!(st.as_u16(), 401);
        // Tokens are stored hashed: no secret in the listing.
        let list = s.ok_get(ADMIN, "/v1/tokens").await;
        assert!(!list.to_string().contains(tok));
        assert!(!list.to_string().contains(&ingest_a));
        // An ingest token must name a glider, and only ingest tokens may.
        let (st, p) = s
            .post(ADMIN, "/v1/tokens", &json!({"role": "ingest"}))
            .await;
        assert_eq!((st.as_u16(), p["field"].as_str()), (422, Some("glider")));
        let (st, _) = s
            .post(
                ADMIN,
                "/v1/tokens",
                &json!({"role": "pilot", "glider": "SEA-A"}),
            )
            .await;
        assert_eq!(st.as_u16(), 422);
        s.stop().await;
    }
);
