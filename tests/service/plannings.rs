//! Planning jobs over HTTP: a matrix flown in blocks equals the library's matrix of the same
//! request (JSON, CSV, GeoJSON), a tour visits every node once and becomes a mission, bad
//! requests are refused naming the field, and two servers sharing one PostgreSQL fly the blocks
//! of one planning between them, each block once.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Environment;
use glidepath::env::analytic::{DeepOcean, still_water};
use glidepath::mission::{MissionPlan, scenarios};
use glidepath::planning::cost::SimulatedCost;
use glidepath::planning::export::matrix_json;
use glidepath::planning::graph::{Graph, GridSpec, Neighbourhood};
use glidepath::planning::matrix::CostMatrix;
use glidepath::planning::nogo::NoGoZones;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::{Value, json};
use std::time::{Duration, Instant};

/// 3 × 3 nodes about 5 km apart off Nice, in deep water.
const SMALL_GRID: &str = "43.40,7.27,43.49,7.40,3,3";
/// 6 × 6 nodes about 5 km apart.
const LARGE_GRID: &str = "43.33,7.20,43.555,7.51,6,6";

/// The template the service flies by default: the SEA041-like plan with its first navigation
/// and payload profiles, as `glidepath plan` takes it.
fn template() -> MissionPlan {
    let mut plan = scenarios::sea041();
    plan.navigation_profiles.truncate(1);
    plan.payload_profiles.truncate(1);
    let (nav, payload) = (
        plan.navigation_profiles[0].name.clone(),
        plan.payload_profiles[0].name.clone(),
    );
    plan.segments.retain(|s| s.navigation_profile == nav);
    for s in &mut plan.segments {
        s.payload_profile = payload.clone();
    }
    plan
}

/// The library's matrix of a grid in still water over a deep ocean (no dataset registered),
/// `departures` a day apart from the template's start.
fn library_matrix(
    grid: &str,
    neighbourhood: Neighbourhood,
    departures: usize,
) -> (Graph, CostMatrix) {
    let template = template();
    let vehicle = SeaExplorer::default_config();
    let resolved = template.validate(&vehicle, "template").unwrap();
    let graph = Graph::build(
        grid.parse::<GridSpec>().unwrap().nodes(),
        neighbourhood,
        &DeepOcean,
        glidepath::planning::graph::DepthNeed::of_template(&template),
        &NoGoZones::default(),
    );
    let water = still_water();
    let cost = SimulatedCost::new(
        &vehicle,
        Environment::new(&water, &DeepOcean),
        &resolved,
        2500.0,
    );
    let slots: Vec<f64> = (0..departures)
        .map(|k| resolved.start_time_s + k as f64 * 86_400.0)
        .collect();
    let m = CostMatrix::fly(&graph, &cost, &slots, &|_| {});
    (graph, m)
}

/// Polls a planning until it is no longer queued or running.
async fn finished(s: &TestServer, id: &str, limit: Duration) -> Value {
    let started = Instant::now();
    loop {
        let p = s.ok_get(ADMIN, &format!("/v1/plannings/{id}")).await;
        if !matches!(p["state"].as_str(), Some("queued" | "running")) {
            return p;
        }
        assert!(
            started.elapsed() < limit,
            "planning {id} not finished after {limit:?}: {p}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// A GET answered as text, with its content type.
async fn get_text(s: &TestServer, path: &str) -> (u16, String, String) {
    let resp = s
        .http
        .get(format!("{}{path}", s.base))
        .bearer_auth(ADMIN)
        .send()
        .await
        .unwrap();
    let status = resp.status().as_u16();
    let kind = resp
        .headers()
        .get(reqwest::header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default()
        .to_string();
    (status, kind, resp.text().await.unwrap())
}

on_both_databases!(
    a_matrix_flown_in_blocks_is_the_librarys,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (status, p) = s
            .post(
                ADMIN,
                "/v1/plannings",
                &json!({"kind": "matrix", "grid": SMALL_GRID, "neighbours": "4", "block_rows": 2}),
            )
            .await;
        assert_eq!(status.as_u16(), 202, "{p}");
        assert_eq!(p["blocks_total"], 5, "9 rows in blocks of 2: {p}");
        assert_eq!(p["legs_total"], 24, "12 neighbour pairs both ways: {p}");
        let id = p["id"].as_str().unwrap().to_string();
        assert_eq!(p["links"]["matrix"], format!("/v1/plannings/{id}/matrix"));
        let done = finished(&s, &id, Duration::from_secs(300)).await;
        assert_eq!(done["state"], "done", "{done}");
        assert_eq!(done["blocks_done"], 5, "{done}");
        assert_eq!(done["result"]["legs"], 24, "{done}");
        assert_eq!(done["result"]["failed_legs"], 0, "{done}");

        let (graph, m) = library_matrix(SMALL_GRID, Neighbourhood::Four, 1);
        let served = s
            .ok_get(ADMIN, &format!("/v1/plannings/{id}/matrix?format=json"))
            .await;
        assert_eq!(served["edges"].as_array().unwrap().len(), 24);
        assert_eq!(
            served,
            matrix_json(&graph, &m),
            "the served matrix is the library's, leg for leg"
        );

        let (status, kind, csv_text) = get_text(
            &s,
            &format!("/v1/plannings/{id}/matrix?format=csv&criterion=energy"),
        )
        .await;
        assert_eq!(
            (status, kind.starts_with("text/csv")),
            (200, true),
            "{csv_text}"
        );
        let rows: Vec<Vec<String>> = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(csv_text.as_bytes())
            .records()
            .map(|r| r.unwrap().iter().map(str::to_string).collect())
            .collect();
        assert_eq!(rows.len(), 10, "a header and one row per node: {csv_text}");
        assert!(rows.iter().all(|r| r.len() == 10), "{csv_text}");
        assert_eq!(rows[0][0], "energy_wh");
        // Node 0 to node 1 (east), as the library computed it.
        let e01 = m.edge_between(0, 1).unwrap();
        let expected = format!("{:.3}", m.get(e01, 0, 0).unwrap().energy_wh);
        assert_eq!(rows[1][2], expected, "{csv_text}");
        assert_eq!(rows[1][1], "", "no leg from a node to itself");

        let (status, kind, geo) =
            get_text(&s, &format!("/v1/plannings/{id}/matrix?format=geojson")).await;
        assert_eq!((status, kind.as_str()), (200, "application/geo+json"));
        let geo: Value = serde_json::from_str(&geo).unwrap();
        assert_eq!(geo["type"], "FeatureCollection");
        let features = geo["features"].as_array().unwrap();
        let points = features
            .iter()
            .filter(|f| f["geometry"]["type"] == "Point")
            .count();
        let lines = features
            .iter()
            .filter(|f| f["geometry"]["type"] == "LineString")
            .count();
        assert_eq!((points, lines), (9, 24), "a Feature per node and per leg");

        for (query, field) in [
            ("format=xml", "format"),
            ("format=csv&criterion=speed", "criterion"),
            ("format=csv&profile=none", "profile"),
            ("format=csv&slot=1", "slot"),
        ] {
            let (status, p) = s
                .get(ADMIN, &format!("/v1/plannings/{id}/matrix?{query}"))
                .await;
            assert_eq!(
                (status.as_u16(), p["field"].as_str()),
                (422, Some(field)),
                "{query}: {p}"
            );
        }

        let blocks = s.ok_get(ADMIN, &format!("/v1/plannings/{id}/blocks")).await;
        let blocks = blocks.as_array().unwrap();
        assert_eq!(blocks.len(), 5);
        for b in blocks {
            assert_eq!(
                (b["state"].as_str(), b["attempts"].as_i64()),
                (Some("done"), Some(1)),
                "{b}"
            );
        }
        // The matrix was assembled by one job.
        let jobs = s.ok_get(ADMIN, "/v1/jobs?kind=planning").await;
        assert_eq!(jobs.as_array().unwrap().len(), 1, "{jobs}");
        assert_eq!(jobs[0]["state"], "done", "{jobs}");
        // A matrix has no path to fly.
        let (status, p) = s
            .post(ADMIN, &format!("/v1/plannings/{id}/mission"), &json!({}))
            .await;
        assert_eq!(status.as_u16(), 409, "{p}");
        s.stop().await;
    }
);

on_both_databases!(
    a_tour_visits_every_node_once_and_becomes_a_mission,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-PLAN").await;
        let p = s
            .ok_post(
                ADMIN,
                "/v1/plannings",
                &json!({"kind": "tour", "grid": SMALL_GRID, "start": 8, "objective": "energy",
                        "block_rows": 4, "glider": "SEA-PLAN"}),
            )
            .await;
        let id = p["id"].as_str().unwrap().to_string();
        assert_eq!(p["links"]["mission"], format!("/v1/plannings/{id}/mission"));
        let done = finished(&s, &id, Duration::from_secs(300)).await;
        assert_eq!(done["state"], "done", "{done}");
        let path = &done["result"]["path"];
        let mut order: Vec<u64> = path["order"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(order[0], 8, "from the start node: {path}");
        order.sort_unstable();
        assert_eq!(
            order,
            (0..9).collect::<Vec<u64>>(),
            "every node once: {path}"
        );
        assert!(path["cost"].as_f64().unwrap() > 0.0, "{path}");
        assert!(path["lower_bound"].as_f64().unwrap() <= path["cost"].as_f64().unwrap() + 1e-9);
        assert_eq!(
            path["flown"]["stop_reason"]["reason"], "plan_complete",
            "{path}"
        );
        assert_eq!(path["plan"]["waypoints"].as_array().unwrap().len(), 9);

        let (status, mission) = s
            .post(
                ADMIN,
                &format!("/v1/plannings/{id}/mission"),
                &json!({"glider": "SEA-PLAN", "name": "tour from the south-east"}),
            )
            .await;
        assert_eq!(status.as_u16(), 201, "{mission}");
        let mid = mission["id"].as_str().unwrap();
        let stored = s.ok_get(ADMIN, &format!("/v1/missions/{mid}")).await;
        assert_eq!(stored["status"], "planned");
        assert_eq!(stored["name"], "tour from the south-east");
        assert_eq!(stored["plan"]["waypoints"], path["plan"]["waypoints"]);
        assert!(stored["glider_id"].is_string(), "{stored}");

        // A route across the grid, corner to corner.
        let r = s
            .ok_post(
                ADMIN,
                "/v1/plannings",
                &json!({"kind": "route", "grid": SMALL_GRID, "from": 0, "to": 8, "objective": "time"}),
            )
            .await;
        let rid = r["id"].as_str().unwrap().to_string();
        let done = finished(&s, &rid, Duration::from_secs(300)).await;
        assert_eq!(done["state"], "done", "{done}");
        let route = &done["result"]["path"];
        let order: Vec<u64> = route["order"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(
            (order.first(), order.last()),
            (Some(&0), Some(&8)),
            "{route}"
        );
        assert_eq!(route["profiles"].as_array().unwrap().len(), order.len() - 1);
        assert_eq!(
            route["flown"]["stop_reason"]["reason"], "plan_complete",
            "{route}"
        );
        let (status, m) = s
            .post(ADMIN, &format!("/v1/plannings/{rid}/mission"), &json!({}))
            .await;
        assert_eq!(status.as_u16(), 201, "{m}");
        // The answer is the better, as flown, of the route and the great circle: the mission
        // flies the chosen plan.
        let chosen = route["chosen"].as_str().unwrap();
        let expected = if chosen == "route" { order.len() } else { 2 };
        assert_eq!(
            route["plan"]["waypoints"].as_array().unwrap().len(),
            expected,
            "{route}"
        );
        assert_eq!(m["plan"]["waypoints"], route["plan"]["waypoints"]);
        let (route_days, straight_days) = (
            route["route_flown"]["duration_days"].as_f64().unwrap(),
            route["great_circle_flown"]["duration_days"]
                .as_f64()
                .unwrap(),
        );
        assert_eq!(chosen == "route", route_days <= straight_days, "{route}");
        s.stop().await;
    }
);

on_both_databases!(
    bad_plannings_are_refused_naming_the_field,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let grid = |extra: Value| {
            let mut b = json!({"kind": "matrix", "grid": SMALL_GRID});
            b.as_object_mut()
                .unwrap()
                .extend(extra.as_object().unwrap().clone());
            b
        };
        let mut unknown_pack = scenarios::sea041();
        unknown_pack.battery_pack = "nope".into();
        let cases: Vec<(Value, &str, &str)> = vec![
            (
                json!({"kind": "matrix", "grid": "43.5,7.2,43.4,7.4,3,3"}),
                "grid",
                "north",
            ),
            (
                json!({"kind": "matrix", "grid": "43.4,7.2,43.5,7.4,3"}),
                "grid",
                "LAT_MIN",
            ),
            (json!({"kind": "matrix"}), "grid", "give the nodes"),
            (
                json!({"kind": "bogus", "grid": SMALL_GRID}),
                "kind",
                "bogus",
            ),
            (
                grid(json!({"neighbours": "5"})),
                "neighbours",
                "4, 8 or all",
            ),
            (
                json!({"kind": "matrix", "grid": "43.0,7.0,44.0,8.0,40,40", "neighbours": "all"}),
                "neighbours",
                "1000000",
            ),
            (
                json!({"kind": "matrix", "grid": "43.0,7.0,44.0,8.0,100,100", "neighbours": 8, "departures": 20}),
                "grid",
                "1000000",
            ),
            (
                json!({"kind": "matrix", "nodes": [{"name": "a", "lat_deg": 43.4, "lon_deg": 7.3}, {"name": "a", "lat_deg": 43.5, "lon_deg": 7.3}]}),
                "nodes[1].name",
                "twice",
            ),
            (
                json!({"kind": "matrix", "nodes": [{"name": "a", "lat_deg": 95.0, "lon_deg": 7.3}]}),
                "nodes[0].lat_deg",
                "95",
            ),
            (
                json!({"kind": "matrix", "nodes": [{"name": "a", "lat_deg": "NaN", "lon_deg": 7.3}]}),
                "nodes[0].lat_deg",
                "invalid type",
            ),
            (json!({"kind": "matrix", "nodes": []}), "nodes", "no nodes"),
            (grid(json!({"block_rows": 0})), "block_rows", "1 to 10000"),
            (
                grid(json!({"validation_distance_m": -1.0})),
                "validation_distance_m",
                "above 0",
            ),
            (grid(json!({"departures": 0})), "departures", "1 to 1000"),
            (grid(json!({"every_hours": 0.0})), "every_hours", "positive"),
            (grid(json!({"depart": "yesterday"})), "depart", "RFC 3339"),
            (grid(json!({"glider": "SEA-NONE"})), "glider", "SEA-NONE"),
            (
                grid(json!({"currents_dataset": "nope"})),
                "currents_dataset",
                "nope",
            ),
            (grid(json!({"environment": "mars"})), "environment", "mars"),
            (
                grid(json!({"no_go": {"type": "Point", "coordinates": [7.3, 43.4]}})),
                "no_go",
                "",
            ),
            (grid(json!({"start": 3})), "start", "tour"),
            (
                grid(json!({"kind": "tour", "start": 99})),
                "start",
                "no node 99",
            ),
            (
                grid(json!({"kind": "tour", "method": "random"})),
                "method",
                "heuristic",
            ),
            (
                grid(json!({"kind": "tour", "objective": "fun"})),
                "objective",
                "energy",
            ),
            (grid(json!({"kind": "route", "to": 2})), "from", "from"),
            (
                grid(json!({"kind": "route", "from": 1, "to": 1})),
                "to",
                "node 1",
            ),
            (
                grid(json!({"kind": "route", "from": 0, "to": 2, "objective": "distance"})),
                "objective",
                "time or energy",
            ),
            (
                grid(json!({"plan": unknown_pack})),
                "plan.battery_pack",
                "nope",
            ),
        ];
        for (body, field, words) in &cases {
            let (status, p) = s.post(ADMIN, "/v1/plannings", body).await;
            assert_eq!(
                (status.as_u16(), p["field"].as_str()),
                (422, Some(*field)),
                "{body}: {p}"
            );
            assert_eq!(p["type"], "https://glidepath.dev/problems/invalid-field");
            let detail = p["detail"].as_str().unwrap();
            assert!(detail.contains(words), "{body}: `{words}` not in {detail}");
        }
        assert_eq!(
            s.ok_get(ADMIN, "/v1/plannings").await,
            json!([]),
            "nothing stored"
        );

        // Without a token, or with an unknown one.
        let (status, _) = s
            .send(
                reqwest::Method::POST,
                None,
                "/v1/plannings",
                Some(&grid(json!({}))),
            )
            .await;
        assert_eq!(status.as_u16(), 401);
        let (status, _) = s
            .get("gp_unknown_token_000000000000", "/v1/plannings")
            .await;
        assert_eq!(status.as_u16(), 401);

        // A cancelled planning flies no more blocks and has no matrix.
        let p = s
            .ok_post(
                ADMIN,
                "/v1/plannings",
                &json!({"kind": "tour", "grid": LARGE_GRID, "neighbours": "8", "block_rows": 1}),
            )
            .await;
        let id = p["id"].as_str().unwrap().to_string();
        let c = s
            .ok_post(ADMIN, &format!("/v1/plannings/{id}/cancel"), &json!({}))
            .await;
        assert_eq!(c["state"], "cancelled", "{c}");
        tokio::time::sleep(Duration::from_millis(1500)).await;
        let after = s.ok_get(ADMIN, &format!("/v1/plannings/{id}")).await;
        assert_eq!(after["state"], "cancelled", "{after}");
        assert!(
            after["blocks_done"].as_i64().unwrap() <= 1,
            "at most the block being flown when it was cancelled: {after}"
        );
        for (method, path) in [
            (reqwest::Method::GET, format!("/v1/plannings/{id}/matrix")),
            (reqwest::Method::POST, format!("/v1/plannings/{id}/mission")),
            (reqwest::Method::POST, format!("/v1/plannings/{id}/cancel")),
        ] {
            let (status, p) = s.send(method, Some(ADMIN), &path, Some(&json!({}))).await;
            assert_eq!(status.as_u16(), 409, "{path}: {p}");
        }
        s.stop().await;
    }
);

/// Two servers on one PostgreSQL share the blocks of one planning: each block is flown once,
/// both servers fly some, and the assembled matrix is the one a single process flies. 36 blocks
/// of 24 to 64 legs (8 neighbours, 8 departures): both servers are
/// busy at once well before the last block (they poll every 50 ms).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_servers_fly_the_blocks_of_one_planning_between_them() {
    let Some(db) = TestDb::new(Backend::Postgres).await else {
        crate::common::skip_or_fail(
            "no PostgreSQL (set GLIDEPATH_TEST_POSTGRES_URL): two servers sharing one planning not run",
        );
        return;
    };
    let mut a = TestServer::start(&db).await;
    let mut b = TestServer::start(&db).await;
    let started = Instant::now();
    let p = a
        .ok_post(
            ADMIN,
            "/v1/plannings",
            &json!({"kind": "matrix", "grid": LARGE_GRID, "neighbours": "8", "block_rows": 1,
                    "departures": 8, "every_hours": 24}),
        )
        .await;
    assert_eq!(
        (p["blocks_total"].as_i64(), p["legs_total"].as_i64()),
        (Some(36), Some(1760)),
        "{p}"
    );
    let id = p["id"].as_str().unwrap().to_string();
    let done = finished(&b, &id, Duration::from_secs(600)).await;
    let seconds = started.elapsed().as_secs_f64();
    assert_eq!(done["state"], "done", "{done}");

    let blocks = b.ok_get(ADMIN, &format!("/v1/plannings/{id}/blocks")).await;
    let blocks = blocks.as_array().unwrap();
    assert_eq!(blocks.len(), 36);
    let mut per_server = std::collections::BTreeMap::<String, usize>::new();
    for blk in blocks {
        assert_eq!(blk["state"], "done", "{blk}");
        assert_eq!(blk["attempts"], 1, "claimed once: {blk}");
        *per_server
            .entry(blk["claimed_by"].as_str().unwrap().to_string())
            .or_default() += 1;
    }
    eprintln!("36 blocks (1760 legs) in {seconds:.1} s, per server: {per_server:?}");
    assert_eq!(
        per_server.len(),
        2,
        "both servers flew blocks: {per_server:?}"
    );

    // The table itself, read directly: one claim per block, by one of the two servers.
    let pool = sqlx::PgPool::connect(&db.url).await.unwrap();
    let (claims, claimers): (i64, i64) = sqlx::query_as(
        "SELECT COALESCE(SUM(attempts), 0)::BIGINT, COUNT(DISTINCT claimed_by) FROM planning_blocks WHERE planning_id = $1",
    )
    .bind(&id)
    .fetch_one(&pool)
    .await
    .unwrap();
    assert_eq!((claims, claimers), (36, 2));
    let assemblies: i64 =
        sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE kind = 'planning' AND payload LIKE $1")
            .bind(format!("%{id}%"))
            .fetch_one(&pool)
            .await
            .unwrap();
    assert_eq!(assemblies, 1, "assembled once");
    pool.close().await;

    let served = a.ok_get(ADMIN, &format!("/v1/plannings/{id}/matrix")).await;
    let (graph, m) = library_matrix(LARGE_GRID, Neighbourhood::Eight, 8);
    assert_eq!(m.len(), 1760);
    assert_eq!(served, matrix_json(&graph, &m), "the single-process matrix");
    a.stop().await;
    b.stop().await;
}
