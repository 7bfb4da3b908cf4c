//! A mission ends with the surfacing that completes its plan, and says so in its events; the
//! glider is then free for its next mission.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use serde_json::json;

on_both_databases!(
    the_surfacing_that_completes_the_plan_ends_the_mission,
    |db: TestDb| async move {
        let s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-DONE").await;
        let plan = glidepath::mission::scenarios::nice_calvi();
        let rec = truth(&plan, Current::default(), 1.0).surfacings;
        let mission = s.started_mission("SEA-DONE", &plan).await;
        let path = "/v1/gliders/SEA-DONE/surfacings";
        let (last, before) = rec.split_last().unwrap();
        for r in before {
            let a = s.ok_post(&ingest, path, &report(r)).await;
            assert!(a["forecast"]["steering"].is_object(), "{a}");
        }
        let m = s.ok_get(ADMIN, &format!("/v1/missions/{mission}")).await;
        assert_eq!(m["status"], "active", "ended before its last waypoint");
        let a = s.ok_post(&ingest, path, &report(last)).await;
        assert!(a["forecast"]["steering"].is_null(), "{a}");
        let m = s.ok_get(ADMIN, &format!("/v1/missions/{mission}")).await;
        assert_eq!(m["status"], "ended", "{m}");
        let events = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/events"))
            .await;
        let complete = events
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["action"] == "complete")
            .unwrap_or_else(|| panic!("no complete event in {events}"));
        assert!(
            complete["detail"]
                .as_str()
                .unwrap()
                .contains(&format!("dive {}", last.dive)),
            "{complete}"
        );
        // The retransmission of that last fix still gets its answer.
        let (status, again) = s.post(&ingest, path, &report(last)).await;
        assert_eq!(status, 200, "{again}");
        // A fix while the glider waits for recovery is kept, with the completed mission.
        let mut waiting = *last;
        waiting.time_s += 3600.0;
        waiting.dive += 1;
        let (status, kept) = s.post(&ingest, path, &report(&waiting)).await;
        assert_eq!(status, 201, "{kept}");
        assert_eq!(kept["surfacing"]["mission_id"], mission.as_str());
        let m = s.ok_get(ADMIN, &format!("/v1/missions/{mission}")).await;
        assert_eq!(m["status"], "ended", "{m}");
        // And the glider can start its next mission, which takes its reports from then on.
        let next = s
            .ok_post(
                ADMIN,
                "/v1/missions",
                &json!({"plan": plan, "glider": "SEA-DONE"}),
            )
            .await;
        let id = next["id"].as_str().unwrap();
        let started = s
            .ok_post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
            .await;
        assert_eq!(started["status"], "active");
        let a = s.ok_post(&ingest, path, &report(&rec[0])).await;
        assert_eq!(a["surfacing"]["mission_id"], id);
    }
);
