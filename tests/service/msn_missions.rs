//! Missions from SeaExplorer mission files (`plan_msn` with `msn_options` on `POST
//! /v1/missions`), and plans that fly from their launch position.

use crate::harness::*;
use crate::on_both_databases;
use serde_json::{Value, json};

/// A `.msn` written for these tests: one waypoint (43° 30' N, 7° 25' E) about 6 km south-east of
/// the launch point below, 100 m dives.
const MSN: &str = "# service test mission
msn.id=7
msn.inflection.altitude=20
msn.inflection.surfaceDepth=5
msn.cycle.total=40
msn.cycle.surfacingRate=1
msn.brand.new=1

[profiles]
p1=saw(PU-20; PD+20; ZT5; ZB100; BU+250; BD-250)

[path]
g1=wp(x725.000, y4330.000);p1;
";

fn launch() -> Value {
    json!({"lat_deg": 43.55, "lon_deg": 7.38})
}

on_both_databases!(
    a_msn_becomes_a_mission_that_forecasts_to_its_end,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-MSN").await;
        let (status, m) = s
            .post(
                ADMIN,
                "/v1/missions",
                &json!({
                    "glider": "SEA-MSN",
                    "plan_msn": MSN,
                    "msn_options": {
                        "start": launch(),
                        "start_time": "2024-03-01T06:00:00Z",
                        "validation_distance_m": 800.0,
                        "surface_time_s": 300.0,
                    },
                }),
            )
            .await;
        assert_eq!(status.as_u16(), 201, "{m}");
        let plan = &m["plan"];
        assert_eq!(plan["name"], "msn 7");
        assert_eq!(m["name"], "msn 7");
        assert_eq!(plan["start_time"], "2024-03-01T06:00:00Z");
        assert_eq!(plan["start"], launch());
        assert_eq!(plan["battery_pack"], "li-ion-standard", "the glider's pack");
        let g1 = &plan["waypoints"][0];
        assert_eq!(g1["name"], "g1");
        assert!(
            (g1["lat_deg"].as_f64().unwrap() - 43.5).abs() < 1e-9,
            "{g1}"
        );
        assert!((g1["lon_deg"].as_f64().unwrap() - (7.0 + 25.0 / 60.0)).abs() < 1e-9);
        assert_eq!(g1["validation_distance_m"], 800.0);
        let p1 = &plan["navigation_profiles"][0];
        assert_eq!(p1["saw"], "saw(PU-20; PD+20; ZT5; ZB100; BU+250; BD-250)");
        assert_eq!(
            (
                &p1["z_surface_m"],
                &p1["altimeter_safety_m"],
                &p1["surface_time_s"]
            ),
            (&json!(5.0), &json!(20.0), &json!(300.0))
        );
        assert_eq!(
            plan["segments"],
            json!([{"from": "start", "to": "g1", "navigation_profile": "p1",
                    "payload_profile": "msn-payload"}])
        );
        let notes: Vec<&str> = m["notes"]
            .as_array()
            .expect("the reader's notes")
            .iter()
            .filter_map(Value::as_str)
            .collect();
        assert!(
            notes.iter().any(|n| n.contains("msn.cycle.total=40")),
            "{notes:?}"
        );
        assert!(
            notes
                .iter()
                .any(|n| n.contains("unknown key msn.brand.new")),
            "{notes:?}"
        );
        // The stored plan is the converted one; the notes were for the creation only.
        let id = m["id"].as_str().unwrap();
        let got = s.ok_get(ADMIN, &format!("/v1/missions/{id}")).await;
        assert_eq!(got["plan"], m["plan"]);
        assert!(got.get("notes").is_none(), "{got}");
        // Started, it forecasts the flight from the launch position to g1 and the end.
        s.ok_post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
            .await;
        let f = s
            .ok_get(ADMIN, &format!("/v1/missions/{id}/forecast"))
            .await;
        let ahead: Vec<&str> = f["waypoints"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|w| w["name"].as_str())
            .collect();
        assert_eq!(ahead, ["g1"], "{f}");
        let all = s
            .ok_get(ADMIN, &format!("/v1/missions/{id}/forecasts"))
            .await;
        assert_eq!(all[0]["plan_complete"], true, "{all}");
        s.stop().await;
    }
);

on_both_databases!(msn_errors_name_the_field, |db: TestDb| async move {
    let mut s = TestServer::start(&db).await;
    let post = |body: Value| {
        let s = &s;
        async move { s.post(ADMIN, "/v1/missions", &body).await }
    };
    let expect = |status: reqwest::StatusCode, p: &Value, field: &str, needle: &str| {
        assert_eq!(status.as_u16(), 422, "{p}");
        assert_eq!(p["field"], field, "{p}");
        assert!(
            p["detail"].as_str().unwrap_or_default().contains(needle),
            "{field}: {p}"
        );
    };
    let with = |msn: &str, options: Value| json!({"plan_msn": msn, "msn_options": options});
    let (st, p) = post(json!({"plan_msn": MSN})).await;
    expect(st, &p, "msn_options.start", "no launch position");
    let (st, p) = post(with(MSN, json!({"validation_distance_m": 300.0}))).await;
    expect(st, &p, "msn_options.start", "no launch position");
    let (st, p) = post(with(
        &MSN.replace("x725.000, ", ""),
        json!({"start": launch()}),
    ))
    .await;
    expect(st, &p, "plan_msn", "line 13: ");
    let (st, p) = post(with(
        &MSN.replace(";p1;", ";p2;"),
        json!({"start": launch()}),
    ))
    .await;
    expect(st, &p, "plan_msn", "profile 'p2'");
    let (st, p) = post(with(
        &MSN.replace("[path]\ng1=wp(x725.000, y4330.000);p1;\n", ""),
        json!({"start": launch()}),
    ))
    .await;
    expect(st, &p, "plan_msn", "no path");
    // Found on the converted plan, still named by its line.
    let (st, p) = post(with(
        &MSN.replace("ZB100", "ZB5000"),
        json!({"start": launch()}),
    ))
    .await;
    expect(st, &p, "plan_msn", "line 10 (navigation_profiles[0]");
    let (st, p) = post(with(
        MSN,
        json!({"start": {"lat_deg": 95.0, "lon_deg": 7.0}}),
    ))
    .await;
    expect(st, &p, "msn_options.start", "not a valid latitude");
    let (st, p) = post(with(
        MSN,
        json!({"start": launch(), "validation_distance_m": -1.0}),
    ))
    .await;
    expect(st, &p, "msn_options.validation_distance_m", "positive");
    let (st, p) = post(with(MSN, json!({"start": launch(), "surface_time_s": 1e6}))).await;
    expect(st, &p, "msn_options.surface_time_s", "86400");
    let (st, p) = post(with(
        MSN,
        json!({"start": launch(), "battery_pack": "nuclear"}),
    ))
    .await;
    expect(st, &p, "msn_options.battery_pack", "nuclear");
    let (st, p) = post(with(
        MSN,
        json!({"start": launch(), "start_time": "yesterday"}),
    ))
    .await;
    assert_eq!(st.as_u16(), 422, "{p}");
    assert_eq!(p["field"], "msn_options.start_time", "{p}");
    // Exactly one plan, and the options only with a .msn.
    let toml = glidepath::mission::scenarios::NICE_CALVI_TOML;
    let (st, p) = post(json!({"plan_msn": MSN, "plan_toml": toml,
                              "msn_options": {"start": launch()}}))
    .await;
    expect(st, &p, "plan_msn", "exactly one");
    let (st, p) = post(json!({"plan_toml": toml, "msn_options": {"start": launch()}})).await;
    expect(st, &p, "msn_options", "plan_msn");
    let (st, p) = post(json!({"name": "nothing"})).await;
    expect(st, &p, "plan", "plan_msn");
    // Nothing was stored.
    let list = s.ok_get(ADMIN, "/v1/missions").await;
    assert_eq!(list.as_array().unwrap().len(), 0, "{list}");
    s.stop().await;
});

on_both_databases!(
    a_plan_without_segments_flies_from_start_and_can_be_amended,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-GO").await;
        let mut plan = serde_json::to_value(glidepath::mission::scenarios::nice_calvi()).unwrap();
        plan["start"] = json!({"lat_deg": 43.65, "lon_deg": 7.30});
        plan["waypoints"] = json!([plan["waypoints"][1].clone()]);
        plan.as_object_mut().unwrap().remove("segments");
        let m = s
            .ok_post(
                ADMIN,
                "/v1/missions",
                &json!({"plan": plan, "glider": "SEA-GO"}),
            )
            .await;
        let id = m["id"].as_str().unwrap();
        assert_eq!(m["plan"]["segments"], json!([]), "stored as given");
        // A waypoint before Calvi: the implied segment is written out, then split.
        let amended = s
            .ok_post(
                ADMIN,
                &format!("/v1/missions/{id}/amendments"),
                &json!({"reason": "via a mooring", "operations": [
                    {"op": "insert_waypoint", "segment": 0,
                     "waypoint": {"name": "mooring", "lat_deg": 43.3, "lon_deg": 7.8,
                                  "validation_distance_m": 2000.0}}]}),
            )
            .await;
        let segments = &amended["mission"]["plan"]["segments"];
        let legs: Vec<(Value, Value)> = segments
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (s["from"].clone(), s["to"].clone()))
            .collect();
        assert_eq!(
            legs,
            [(json!("start"), json!(1)), (json!(1), json!(0))],
            "{segments}"
        );
        s.stop().await;
    }
);
