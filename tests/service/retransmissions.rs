//! A retransmission is the same report to the same mission: a glider's fix posted again after
//! its mission changed belongs to the new mission, and a glider's surfacings are those of one
//! mission.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use serde_json::json;

on_both_databases!(
    a_fix_posted_again_after_the_mission_changed_is_the_new_missions,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (glider, ingest) = s.glider("SEA-RETX").await;
        let plan = glidepath::mission::scenarios::nice_calvi();
        let rec = truth(&plan, Current::default(), 1.0).surfacings;
        let first = s.started_mission("SEA-RETX", &plan).await;
        let path = "/v1/gliders/SEA-RETX/surfacings";
        let a = s.ok_post(&ingest, path, &report(&rec[0])).await;
        assert_eq!(a["surfacing"]["mission_id"], first.as_str());
        s.ok_post(&ingest, path, &report(&rec[1])).await;
        s.ok_post(ADMIN, &format!("/v1/missions/{first}/end"), &json!({}))
            .await;
        // The same glider flies the plan again as a new mission, and the management system
        // posts the first fix again (a queue replayed after a restart, say).
        let second = s.started_mission("SEA-RETX", &plan).await;
        let (status, b) = s.post(&ingest, path, &report(&rec[0])).await;
        assert_eq!(
            status, 201,
            "matched with the first mission's copy: {}",
            b["surfacing"]
        );
        assert_eq!(b["surfacing"]["mission_id"], second.as_str(), "{b}");
        assert_eq!(b["forecast"]["mission_id"], second.as_str(), "{b}");
        // Within the new mission it is a retransmission like any other.
        let (status, again) = s.post(&ingest, path, &report(&rec[0])).await;
        assert_eq!(status, 200, "{again}");
        assert_eq!(again["surfacing"]["id"], b["surfacing"]["id"]);
        // The new mission's surfacings, not both missions' together.
        let listed = s
            .ok_get(ADMIN, &format!("/v1/gliders/{glider}/surfacings"))
            .await;
        let listed = listed.as_array().unwrap();
        assert_eq!(listed.len(), 1, "{listed:?}");
        assert_eq!(listed[0]["mission_id"], second.as_str());
        // Once that mission has ended too, its surfacings are still the glider's last ones.
        s.ok_post(ADMIN, &format!("/v1/missions/{second}/end"), &json!({}))
            .await;
        let listed = s
            .ok_get(ADMIN, &format!("/v1/gliders/{glider}/surfacings"))
            .await;
        let listed = listed.as_array().unwrap();
        assert_eq!(listed.len(), 1, "{listed:?}");
        assert_eq!(listed[0]["mission_id"], second.as_str());
        s.stop().await;
    }
);
