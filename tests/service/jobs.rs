//! Background jobs with several servers on one database: each job runs once.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::mission::scenarios;
use serde_json::{Value, json};

fn write_dataset(dir: &std::path::Path) -> String {
    let plan = scenarios::nice_calvi();
    let field = scenarios::ligurian_sea_for(&plan)
        .gridded_currents(3)
        .unwrap();
    let path = dir.join("currents.nc");
    glidepath::env::netcdf::export::write_currents(&field, &path, "SYNTHETIC test currents")
        .unwrap();
    path.display().to_string()
}

on_both_databases!(
    two_servers_run_each_replanning_job_once,
    |db: TestDb| async move {
        let mut a = TestServer::start(&db).await;
        let mut b = TestServer::start(&db).await;
        let plan = scenarios::nice_calvi();
        let mut missions = Vec::new();
        for i in 0..6 {
            let name = format!("SEA-J{i}");
            a.glider(&name).await;
            // Half the missions are created through each server: they share everything.
            let s = if i % 2 == 0 { &a } else { &b };
            missions.push(s.started_mission(&name, &plan).await);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = write_dataset(dir.path());
        let d = a
        .ok_post(ADMIN, "/v1/datasets", &json!({"kind": "currents", "name": "synthetic", "path": path, "valid_from": "2024-03-01T00:00:00Z"}))
        .await;
        assert_eq!(d["status"], "ready", "{d}");
        let jobs: Vec<String> = d["replan_jobs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap().to_string())
            .collect();
        assert_eq!(jobs.len(), 6, "one replanning job per active mission: {d}");
        let mut all: Vec<Value> = Vec::new();
        for _ in 0..400 {
            let list = b.ok_get(ADMIN, "/v1/jobs?kind=replan").await;
            all = list.as_array().unwrap().clone();
            if all.iter().all(|j| j["state"] == "done") {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
        assert_eq!(all.len(), 6);
        for j in &all {
            assert_eq!(j["state"], "done", "{j}");
            assert_eq!(j["attempts"], 1, "claimed once: {j}");
        }
        // Exactly one forecast per job, and it used the new dataset.
        for m in &missions {
            let history = a
                .ok_get(ADMIN, &format!("/v1/missions/{m}/forecasts"))
                .await;
            let replans: Vec<&Value> = history
                .as_array()
                .unwrap()
                .iter()
                .filter(|f| f["trigger"] == "replan")
                .collect();
            assert_eq!(replans.len(), 1, "mission {m}: {history}");
            let f = a.ok_get(ADMIN, &format!("/v1/missions/{m}/forecast")).await;
            assert_eq!(f["inputs"]["currents_dataset"], d["id"]);
        }
        let store = glidepath::store::Store::open(&db.url).await.unwrap();
        for j in &jobs {
            assert_eq!(store.count_forecasts_of_job(j).await.unwrap(), 1);
        }
        // The periodic replan fires once per period however many servers watch it.
        let now = 1.0e9;
        let (x, y) = tokio::join!(
            store.claim_schedule("test-period", now, 60.0),
            store.claim_schedule("test-period", now, 60.0)
        );
        assert!(
            !x.unwrap() && !y.unwrap(),
            "first sight only sets the next run"
        );
        let (x, y) = tokio::join!(
            store.claim_schedule("test-period", now + 61.0, 60.0),
            store.claim_schedule("test-period", now + 61.0, 60.0)
        );
        assert!(
            x.as_ref().unwrap() ^ y.as_ref().unwrap(),
            "exactly one claims it: {x:?} {y:?}"
        );
        store.close().await;
        a.stop().await;
        b.stop().await;
    }
);

on_both_databases!(
    datasets_that_cannot_be_read_are_refused,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let dir = tempfile::tempdir().unwrap();
        let junk = dir.path().join("junk.nc");
        std::fs::write(&junk, b"CDF\x01 truncated").unwrap();
        let (st, p) = s
            .post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "currents", "name": "junk", "path": junk}),
            )
            .await;
        assert_eq!(
            (st.as_u16(), p["field"].as_str()),
            (422, Some("path")),
            "{p}"
        );
        let (st, p) = s
            .post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "waves", "name": "x", "path": "/nope"}),
            )
            .await;
        assert_eq!((st.as_u16(), p["field"].as_str()), (422, Some("kind")));
        let (st, _) = s
            .post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "currents", "name": "x", "url": "ftp://host/x.nc"}),
            )
            .await;
        assert_eq!(st.as_u16(), 422);
        s.stop().await;
    }
);

on_both_databases!(
    datasets_by_url_are_downloaded_then_replanned,
    |db: TestDb| async move {
        // A loopback HTTP server stands in for the data provider.
        let dir = tempfile::tempdir().unwrap();
        let bytes = std::fs::read(write_dataset(dir.path())).unwrap();
        let app = axum::Router::new().route(
            "/currents.nc",
            axum::routing::get(move || {
                let b = bytes.clone();
                async move { b }
            }),
        );
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let provider = listener.local_addr().unwrap();
        tokio::spawn(async move { axum::serve(listener, app).await });
        let data = tempfile::tempdir().unwrap();
        let config = glidepath::service::ServiceConfig {
            data_dir: data.path().to_path_buf(),
            download_schemes: vec!["http".into()],
            download_allow_loopback: true,
            ..test_config(&db)
        };
        let mut s = TestServer::start_with(config).await;
        s.glider("SEA-URL").await;
        let mission = s.started_mission("SEA-URL", &scenarios::nice_calvi()).await;
        let d = s
        .ok_post(
            ADMIN,
            "/v1/datasets",
            &json!({"kind": "currents", "name": "remote", "url": format!("http://{provider}/currents.nc"),
                    "valid_from": "2024-03-01T00:00:00Z"}),
        )
        .await;
        assert_eq!(d["status"], "fetching");
        let id = d["id"].as_str().unwrap().to_string();
        let mut ready = Value::Null;
        for _ in 0..400 {
            ready = s.ok_get(ADMIN, &format!("/v1/datasets/{id}")).await;
            let f = s
                .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
                .await;
            if ready["status"] == "ready" && f["trigger"] == "replan" {
                assert_eq!(f["inputs"]["currents_dataset"], d["id"]);
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
        assert_eq!(ready["status"], "ready", "{ready}");
        assert!(data.path().join(format!("{id}.nc")).is_file());
        // A URL that fails marks the dataset failed, with the reason.
        let d = s
        .ok_post(ADMIN, "/v1/datasets", &json!({"kind": "currents", "name": "gone", "url": format!("http://{provider}/missing.nc")}))
        .await;
        let id = d["id"].as_str().unwrap().to_string();
        let mut failed = Value::Null;
        for _ in 0..200 {
            failed = s.ok_get(ADMIN, &format!("/v1/datasets/{id}")).await;
            if failed["status"] == "failed" {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
        assert_eq!(failed["status"], "failed");
        assert!(
            failed["error"].as_str().unwrap().contains("404"),
            "{failed}"
        );
        s.stop().await;
    }
);

on_both_databases!(
    the_schedule_fires_once_per_period_whichever_server_asks,
    |db: TestDb| async move {
        // Two servers sharing the database, asking at given times: no clock, no sleeping.
        let a = glidepath::store::Store::open(&db.url).await.unwrap();
        let b = glidepath::store::Store::open(&db.url).await.unwrap();
        let claims = [
            // The first ask sets the schedule one period ahead.
            (&a, 1000.0, false),
            (&b, 1005.0, false),
            (&b, 1010.0, true),
            (&a, 1010.0, false),
            (&a, 1019.9, false),
            (&a, 1020.0, true),
            (&b, 1020.0, false),
            // After a long silence the schedule fires once, not once per missed period.
            (&b, 1100.0, true),
            (&a, 1100.0, false),
            (&a, 1105.0, false),
            (&a, 1110.0, true),
        ];
        for (k, (store, now_s, fires)) in claims.iter().enumerate() {
            assert_eq!(
                store
                    .claim_schedule("replan-all", *now_s, 10.0)
                    .await
                    .unwrap(),
                *fires,
                "claim {k} at {now_s}"
            );
        }
        a.close().await;
        b.close().await;
    }
);

on_both_databases!(
    the_periodic_replan_runs_on_its_schedule,
    |db: TestDb| async move {
        let config = glidepath::service::ServiceConfig {
            replan_interval_s: 0.3,
            ..test_config(&db)
        };
        let mut a = TestServer::start_with(config.clone()).await;
        let mut b = TestServer::start_with(config).await;
        a.glider("SEA-TICK").await;
        let mission = a
            .started_mission("SEA-TICK", &scenarios::nice_calvi())
            .await;
        // How many periods pass depends on the machine's load; that each fires once is the
        // deterministic test above. Here: the servers' workers run the schedule at all.
        let store = glidepath::store::Store::open(&db.url).await.unwrap();
        let waited = std::time::Instant::now();
        while store
            .jobs(Some(glidepath::store::jobs::JobKind::Replan))
            .await
            .unwrap()
            .len()
            < 2
        {
            assert!(
                waited.elapsed().as_secs() < 60,
                "no second periodic replan in 60 s with a 0.3 s period"
            );
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        }
        a.stop().await;
        b.stop().await;
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        let jobs = store
            .jobs(Some(glidepath::store::jobs::JobKind::Replan))
            .await
            .unwrap();
        let forecasts = store.forecasts(&mission).await.unwrap();
        let replans = forecasts.iter().filter(|f| f.trigger == "replan").count();
        let done = jobs.iter().filter(|j| j.state == "done").count();
        assert_eq!(replans, done);
        store.close().await;
    }
);
