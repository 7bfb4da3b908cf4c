//! A forecast is stored as a versioned record, not as the answer the API gives: the answer is
//! built from the record on every read, and rows written before records had a format (the
//! answer of the time with its track and model, `tests/fixtures/forecast-format1.json`) still
//! answer, draw their track and let the mission go on.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::store::Store;
use glidepath::store::forecasts::ForecastRow;
use serde_json::{Value, json};

const FORMAT1: &str = include_str!("../fixtures/forecast-format1.json");

/// `a` and `b` are the same JSON, numbers equal to 1e-9 relative (a unit converted twice).
fn assert_same(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
                "{at}: {x} against {y}"
            );
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys = |o: &serde_json::Map<String, Value>| {
                let mut k: Vec<String> = o.keys().cloned().collect();
                k.sort();
                k
            };
            assert_eq!(keys(x), keys(y), "{at}: fields differ");
            for (k, v) in x {
                assert_same(v, &y[k], &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths differ");
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                assert_same(v, w, &format!("{at}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

on_both_databases!(
    forecasts_are_stored_as_records_and_answered_as_views,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-REC").await;
        let plan = glidepath::mission::scenarios::nice_calvi();
        let rec = truth(&plan, Current::default(), 1.0).surfacings;
        let mission = s.started_mission("SEA-REC", &plan).await;
        let path = "/v1/gliders/SEA-REC/surfacings";
        s.ok_post(&ingest, path, &report(&rec[0])).await;
        let answer = s.ok_post(&ingest, path, &report(&rec[1])).await;
        let store = Store::connect(&db.url)
            .await
            .expect("the test database opens");
        let rows = store.forecasts(&mission).await.unwrap();
        assert_eq!(rows.len(), 3, "the start and two surfacings");
        for r in &rows {
            let body: Value = serde_json::from_str(&r.body).unwrap();
            assert_eq!(body["format"], 2, "{}", r.body);
            assert!(body.get("view").is_none(), "the API view is not stored");
            assert_eq!(body["id"], r.id.as_str());
        }
        let last: Value = serde_json::from_str(&rows[2].body).unwrap();
        // What the glider was answered is what the record says, in the API's units.
        let f = &answer["forecast"];
        assert_eq!(f["id"], last["id"]);
        assert_eq!(
            f["last_cycle"]["energy_used_wh"].as_f64().unwrap() * 3600.0,
            last["last_cycle"]["energy_used_j"].as_f64().unwrap()
        );
        assert_eq!(f["target_waypoint"]["name"], last["target"]["name"]);
        assert_eq!(
            f["inputs"]["vehicle_model"], "SeaExplorer",
            "the vehicle's own model name"
        );
        let again = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert_same(&again, f, "forecast");
        store.close().await;
        s.stop().await;
    }
);

on_both_databases!(
    a_forecast_stored_before_records_had_a_format_still_answers,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-OLD").await;
        let plan = glidepath::mission::scenarios::nice_calvi();
        let rec = truth(&plan, Current::default(), 1.0).surfacings;
        let mission = s.started_mission("SEA-OLD", &plan).await;
        let mut old: Value = serde_json::from_str(FORMAT1).unwrap();
        assert!(old.get("format").is_none(), "the fixture is of format 1");
        old["view"]["mission_id"] = json!(mission);
        let id = old["view"]["id"].as_str().unwrap().to_string();
        // Stored after the start's forecast: the mission's newest.
        let store = Store::connect(&db.url)
            .await
            .expect("the test database opens");
        store
            .insert_forecast(&ForecastRow {
                id: id.clone(),
                mission_id: mission.clone(),
                trigger: "surfacing".into(),
                surfacing_id: None,
                job_id: None,
                plan_version: 1,
                created_at: "2999-01-01T00:00:00Z".into(),
                body: old.to_string(),
            })
            .await
            .unwrap();
        let answered = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert_same(&answered, &old["view"], "forecast");
        let listed = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecasts"))
            .await;
        let summary = listed
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["id"] == id.as_str())
            .expect("listed");
        assert_eq!(summary["end_time"], old["view"]["end"]["time"]);
        let track = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/track"))
            .await;
        let drawn = track["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["forecast_id"] == id.as_str())
            .expect("the old forecast's track is drawn");
        let points = old["track"].as_array().unwrap().len();
        let coordinates = &drawn["geometry"]["coordinates"];
        assert_eq!(
            coordinates.as_array().map_or(1, |c| c.len()),
            points,
            "{drawn}"
        );
        // The next surfacing is judged against, and starts from, the old row's model: its last
        // fix is the first surfacing's, so the second one is new and used.
        let (status, next) = s
            .post(&ingest, "/v1/gliders/SEA-OLD/surfacings", &report(&rec[1]))
            .await;
        assert_eq!(status, 201, "{next}");
        assert_eq!(next["surfacing"]["status"], "used", "{next}");
        assert_eq!(
            next["forecast"]["energy_calibration"]["cycles"],
            old["model"]["consumption"]["cycles"].as_u64().unwrap_or(0) + 1,
            "one more cycle than the old model had: {}",
            next["forecast"]["energy_calibration"]
        );
        store.close().await;
        s.stop().await;
    }
);
