//! `POST /v1/gliders/{id}/telemetry` and the reports the model must not take at face value,
//! on files the tests write themselves: broken files get errors that name the problem, a
//! voltage alone is a battery reading, a wild dead-reckoned position and a clock a day off are
//! set aside without spoiling what comes after.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::geo::{GeoPoint, offset_ned};
use glidepath::mission::MissionPlan;
use serde_json::{Value, json};

/// A plan over deep water from `start`, starting `days_ago` days before now.
fn plan(start: GeoPoint, days_ago: f64) -> MissionPlan {
    let mut p = glidepath::mission::scenarios::nice_calvi();
    let t0 = chrono::Utc::now() - chrono::Duration::seconds((days_ago * 86_400.0) as i64);
    p.start_time = t0;
    p.start = Some(start);
    p.waypoints.truncate(1);
    let far = offset_ned(start, 0.0, 80_000.0);
    p.waypoints[0].lat_deg = far.lat_deg;
    p.waypoints[0].lon_deg = far.lon_deg;
    p.segments.clear();
    p.navigation_profiles.truncate(1);
    p.payload_profiles.truncate(1);
    p
}

/// `DDMM.mmm` for a position.
fn nmea(deg: f64) -> String {
    let a = deg.abs();
    let d = a.trunc();
    format!(
        "{}{:.4}",
        if deg < 0.0 { "-" } else { "" },
        d * 100.0 + (a - d) * 60.0
    )
}

/// A navigation file of one cycle written for the test: the end of an ascent, a surface phase
/// whose fix is `fix` at `t_fix`, and a 200 m dive.
fn gli(t_fix: f64, fix: GeoPoint, volts: f64) -> Vec<u8> {
    let mut out = String::from(
        "Timestamp;NavState;Heading;Declination;Pitch;Roll;Depth;Lat;Lon;DesiredH;BallastCmd;BallastPos;Voltage;\n",
    );
    let held = offset_ned(fix, -2000.0, 0.0);
    let mut t = t_fix - 120.0;
    let mut row = |t: f64, state: u16, pitch: f64, depth: f64, p: GeoPoint, ballast: f64| {
        let time = chrono::DateTime::from_timestamp(t as i64, 0)
            .unwrap()
            .format("%d/%m/%Y %H:%M:%S");
        out.push_str(&format!(
            "{time};{state};90;0;{pitch};0;{depth};{};{};90;{ballast};{ballast};{volts};\n",
            nmea(p.lat_deg),
            nmea(p.lon_deg)
        ));
    };
    row(t, 117, 20.0, 9.0, held, 150.0);
    t += 20.0;
    row(t, 115, -40.0, 4.0, held, 500.0);
    t += 20.0;
    for _ in 0..12 {
        let p = if t < t_fix { held } else { fix };
        row(t, 116, -50.0, 1.0, p, 500.0);
        t += 20.0;
    }
    for k in 0..3 {
        row(t, 110, -20.0, 2.0 + 3.0 * k as f64, fix, -250.0);
        t += 20.0;
    }
    let mut z = 10.0;
    while z < 200.0 {
        row(t, 100, -20.0, z, fix, -250.0);
        t += 20.0;
        z += 3.0;
    }
    for _ in 0..3 {
        row(t, 118, 10.0, 200.0, fix, 150.0);
        t += 20.0;
    }
    let mut z = 200.0;
    while z > 10.0 {
        row(t, 117, 20.0, z, fix, 150.0);
        t += 20.0;
        z -= 3.5;
    }
    out.into_bytes()
}

async fn post_file(
    s: &TestServer,
    token: &str,
    glider: &str,
    name: &str,
    bytes: Vec<u8>,
) -> (u16, Value) {
    let (status, v, _) = s
        .post_bytes(
            token,
            &format!("/v1/gliders/{glider}/telemetry?file={name}"),
            bytes,
        )
        .await;
    (status.as_u16(), v)
}

on_both_databases!(
    broken_telemetry_gets_clear_errors,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-T1").await;
        let (_, other) = s.glider("SEA-T2").await;
        let start = GeoPoint::new(43.0, 7.5);
        // No mission yet.
        let (code, v) = post_file(
            &s,
            &ingest,
            "SEA-T1",
            "sea.1.gli.sub.1",
            gli(0.0, start, 28.0),
        )
        .await;
        assert_eq!(code, 409, "{v}");
        let mission = s.started_mission("SEA-T1", &plan(start, 2.0)).await;
        let t = chrono::Utc::now().timestamp() as f64 - 86_400.0;
        for (name, body, needle) in [
            ("notes.txt", b"hello".to_vec(), "not a SeaExplorer"),
            ("../sea.1.gli.sub.1", gli(t, start, 28.0), "no directory"),
            ("sea.1.gli.sub.2", Vec::new(), "empty"),
            (
                "sea.1.gli.sub.2.gz",
                b"\x1f\x8b\x08\x00broken".to_vec(),
                "gzip",
            ),
            (
                "sea.1.gli.sub.2",
                b"Timestamp;Depth\n01/01/2024 00:00:00;3\n".to_vec(),
                "NavState",
            ),
            (
                "sea.1.gli.sub.2",
                b"Timestamp;NavState;Depth\n01/01/2024 00:00:00;116;deep\n".to_vec(),
                "line 2",
            ),
        ] {
            let (code, v) = post_file(&s, &ingest, "SEA-T1", name, body).await;
            assert_eq!(code, 422, "{name}: {v}");
            assert!(
                v["detail"].as_str().unwrap().contains(needle),
                "{name}: {v}"
            );
        }
        // Another glider's ingest token.
        let (code, _) =
            post_file(&s, &other, "SEA-T1", "sea.1.gli.sub.1", gli(t, start, 28.0)).await;
        assert_eq!(code, 403);
        // A good file is stored and answered; the same file again is the same answer.
        let (code, first) = post_file(
            &s,
            &ingest,
            "SEA-T1",
            "sea.1.gli.sub.1",
            gli(t, start, 28.0),
        )
        .await;
        assert_eq!(code, 201, "{first}");
        assert_eq!(first["surfacing"]["status"], "used");
        assert_eq!(first["surfacing"]["dive"], 0);
        assert_eq!(first["forecast"]["start"]["estimated"], true);
        assert!(
            first["forecast"]["energy_calibration"]["readings"]
                .as_u64()
                .unwrap()
                >= 1
        );
        let (code, again) = post_file(
            &s,
            &ingest,
            "SEA-T1",
            "sea.1.gli.sub.1",
            gli(t, start, 28.0),
        )
        .await;
        assert_eq!(code, 200);
        assert_eq!(again["forecast"]["id"], first["forecast"]["id"]);
        assert_eq!(again["file"]["id"], first["file"]["id"]);
        // The same file after the glider's mission changed is the new mission's.
        s.ok_post(ADMIN, &format!("/v1/missions/{mission}/end"), &json!({}))
            .await;
        let next = s.started_mission("SEA-T1", &plan(start, 2.0)).await;
        let (code, renewed) = post_file(
            &s,
            &ingest,
            "SEA-T1",
            "sea.1.gli.sub.1",
            gli(t, start, 28.0),
        )
        .await;
        assert_eq!(
            code, 201,
            "matched with the ended mission's copy: file {}",
            renewed["file"]["id"]
        );
        assert_ne!(renewed["file"]["id"], first["file"]["id"]);
        assert_eq!(renewed["surfacing"]["mission_id"], next.as_str());
        assert_eq!(renewed["forecast"]["mission_id"], next.as_str());
        s.stop().await;
    }
);

on_both_databases!(
    a_voltage_alone_is_a_battery_reading,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-V").await;
        let start = GeoPoint::new(43.0, 7.5);
        s.started_mission("SEA-V", &plan(start, 1.0)).await;
        let t0 = chrono::Utc::now() - chrono::Duration::hours(20);
        let body = json!({"time": t0.to_rfc3339(), "lat_deg": 43.0, "lon_deg": 7.51, "dive": 1, "voltage_v": 28.8});
        let a = s
            .ok_post(&ingest, "/v1/gliders/SEA-V/surfacings", &body)
            .await;
        assert_eq!(a["surfacing"]["status"], "used");
        // 28.8 V is about 93 % on the Li-ion pack's curve, to a couple of percent.
        let b = a["forecast"]["start"]["battery_percent"].as_f64().unwrap();
        let sigma = a["forecast"]["start"]["battery_sigma_percent"]
            .as_f64()
            .unwrap();
        assert!((88.0..97.0).contains(&b), "{b}");
        assert!(sigma > 0.5 && sigma < 5.0, "{sigma}");
        let bad = json!({"time": t0.to_rfc3339(), "lat_deg": 43.0, "lon_deg": 7.52, "dive": 2, "voltage_v": -3.0});
        let (code, v) = s.post(&ingest, "/v1/gliders/SEA-V/surfacings", &bad).await;
        assert_eq!(code, 422);
        assert_eq!(v["field"], "voltage_v", "{v}");
        let none = json!({"time": t0.to_rfc3339(), "lat_deg": 43.0, "lon_deg": 7.52, "dive": 2});
        let (code, v) = s.post(&ingest, "/v1/gliders/SEA-V/surfacings", &none).await;
        assert_eq!(code, 422);
        assert!(v["detail"].as_str().unwrap().contains("voltage_v"), "{v}");
        s.stop().await;
    }
);

on_both_databases!(
    wrong_reports_do_not_poison_the_model,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-W").await;
        let start = GeoPoint::new(43.0, 7.5);
        s.started_mission("SEA-W", &plan(start, 3.0)).await;
        let t0 = (chrono::Utc::now() - chrono::Duration::days(3)).timestamp() as f64;
        let at = |h: f64| {
            chrono::DateTime::from_timestamp((t0 + h * 3600.0) as i64, 0)
                .unwrap()
                .to_rfc3339()
        };
        let post = |body: Value| {
            let s = &s;
            let ingest = ingest.clone();
            async move {
                s.ok_post(&ingest, "/v1/gliders/SEA-W/surfacings", &body)
                    .await
            }
        };
        let p1 = offset_ned(start, 0.0, 3000.0);
        post(json!({"time": at(3.0), "lat_deg": p1.lat_deg, "lon_deg": p1.lon_deg, "dive": 1, "battery_percent": 99.5})).await;
        // A dead-reckoned position 7000 km away: the fix is used, the position is not.
        let p2 = offset_ned(p1, 300.0, 3000.0);
        let a = post(
            json!({"time": at(6.0), "lat_deg": p2.lat_deg, "lon_deg": p2.lon_deg, "dive": 2,
        "battery_percent": 99.0, "dead_reckoned": {"lat_deg": -10.0, "lon_deg": 60.0}}),
        )
        .await;
        assert_eq!(a["surfacing"]["status"], "used");
        let rejected = a["forecast"]["last_cycle"]["dead_reckoning_rejected"]
            .as_str()
            .unwrap();
        assert!(rejected.contains("beyond"), "{rejected}");
        let c = &a["forecast"]["last_cycle"]["current"];
        assert!(c["speed_mps"].as_f64().unwrap() < 1.0, "{c}");
        assert_ne!(
            a["forecast"]["last_cycle"]["current_source"],
            "glider_dead_reckoning"
        );
        // A fix with the glider's clock 23 h ahead is set aside...
        let p3 = offset_ned(p2, 0.0, 3000.0);
        let a = post(json!({"time": at(9.0 + 23.0), "lat_deg": p3.lat_deg, "lon_deg": p3.lon_deg, "dive": 3, "battery_percent": 98.5})).await;
        assert_eq!(a["surfacing"]["status"], "rejected", "{}", a["surfacing"]);
        assert!(
            a["surfacing"]["flag"]
                .as_str()
                .unwrap()
                .starts_with("time outlier")
        );
        // ...and the correct reports after it are used, not "late".
        for (k, h) in [(3u32, 9.0), (4, 12.0)] {
            let p = offset_ned(p2, 0.0, 3000.0 * (k - 2) as f64);
            let a = post(json!({"time": at(h), "lat_deg": p.lat_deg, "lon_deg": p.lon_deg, "dive": k, "battery_percent": 98.5 - 0.3 * (k - 3) as f64})).await;
            assert_eq!(
                a["surfacing"]["status"], "used",
                "dive {k}: {}",
                a["surfacing"]
            );
        }
        s.stop().await;
    }
);

on_both_databases!(
    forecasts_stored_before_the_new_fields_still_read,
    |db: TestDb| async move {
        // A forecast as the previous version stored it: without the fields this version added
        // (where it starts, the current model, the learned buoyancy, the surface time, the next
        // dive, the readings count) and with the model state of the time (a ratio-of-sums energy
        // calibration, fixes with `energy_used_j`).
        let mut s = TestServer::start(&db).await;
        s.glider("SEA-OLD").await;
        let mission = s
            .started_mission("SEA-OLD", &plan(GeoPoint::new(43.0, 7.5), 1.0))
            .await;
        let mut f: Value = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        for key in [
            "start",
            "current_model",
            "buoyancy",
            "surface_time_s",
            "next_dive",
        ] {
            assert!(f.as_object_mut().unwrap().remove(key).is_some(), "{key}");
        }
        f["energy_calibration"]
            .as_object_mut()
            .unwrap()
            .remove("readings");
        f["inputs"]["start"] = json!({"time_s": 1.7e9, "position": {"lat_deg": 43.0, "lon_deg": 7.5},
        "energy_used_j": 0.0, "dive": 0, "segment": null, "dead_reckoned": null, "glider_current": null});
        f["inputs"]["model"] = json!({"segment": 0, "last_fix": null, "next_cycle": null,
        "observed_current": null, "current_source": null, "last_cycle": null,
        "energy": {"observed_j": 0.0, "predicted_j": 0.0, "cycles": 0, "ratio_sum": 0.0, "ratio_sq_sum": 0.0}});
        let old: glidepath::service::api::forecasts::ForecastView =
            serde_json::from_value(f).expect("reads");
        assert_eq!(old.surface_time_s, 0.0);
        assert!(old.inputs.start.battery.is_none());
        assert!(old.inputs.model.consumption.is_none());
        s.stop().await;
    }
);
