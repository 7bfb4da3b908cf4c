//! The internal model through the service: a "true" mission through a current and with a
//! consumption the service's model does not know, replayed surfacing by surfacing. The forecast
//! after a few surfacings must be far closer to the truth than the open-loop one from launch.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;
use glidepath::mission::scenarios;
use serde_json::Value;

on_both_databases!(
    forecasts_improve_on_the_open_loop,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-TRUTH").await;
        let plan = scenarios::nice_calvi();
        let current = Current {
            east_mps: -0.05,
            north_mps: 0.07,
        };
        let truth = truth(&plan, current, 1.25);
        let true_end = truth.metrics.end_time_s;
        let true_energy = truth.metrics.energy_left_percent;
        let mission = s.started_mission("SEA-TRUTH", &plan).await;
        let open: Value = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert_eq!(open["trigger"], "start");
        let open_time_err = (end_time_s(&open) - true_end).abs();
        let open_energy_err = (end_energy(&open) - true_energy).abs();
        let mut last = Value::Null;
        for (k, rec) in truth.surfacings.iter().take(10).enumerate() {
            let answer = s
                .ok_post(&ingest, "/v1/gliders/SEA-TRUTH/surfacings", &report(rec))
                .await;
            assert_eq!(
                answer["surfacing"]["status"], "used",
                "surfacing {k}: {answer}"
            );
            last = answer["forecast"].clone();
        }
        let time_err = (end_time_s(&last) - true_end).abs();
        let energy_err = (end_energy(&last) - true_energy).abs();
        eprintln!(
            "open loop: end {open_time_err:.0} s, energy {open_energy_err:.2} % off; after 10 surfacings: {time_err:.0} s, {energy_err:.2} % off; factor {}",
            last["energy_calibration"]["factor"]
        );
        assert!(
            open_time_err > 36_000.0,
            "the truth should be far from the open loop"
        );
        assert!(
            time_err < open_time_err / 10.0,
            "{time_err} vs {open_time_err}"
        );
        assert!(
            energy_err < open_energy_err / 5.0,
            "{energy_err} vs {open_energy_err}"
        );
        let factor = last["energy_calibration"]["factor"].as_f64().unwrap();
        assert!((factor - 1.25).abs() < 0.03, "{factor}");
        assert!(last["energy_calibration"]["sigma"].as_f64().unwrap() < 0.1);
        let c = &last["current_estimate"];
        assert!(
            (c["east_mps"].as_f64().unwrap() - current.east_mps).abs() < 0.01,
            "{c}"
        );
        assert!(
            (c["north_mps"].as_f64().unwrap() - current.north_mps).abs() < 0.01,
            "{c}"
        );
        assert_eq!(last["last_cycle"]["current_source"], "model_dead_reckoning");
        // The current flows towards the north-west, mostly against the south-easterly track
        // and a little across it from its left: the glider steers right of the bearing.
        let compensation = last["steering"]["compensation_deg"].as_f64().unwrap();
        assert!(compensation > 1.0, "{compensation}");
        // Every forecast is kept, with its inputs.
        let history = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecasts"))
            .await;
        assert_eq!(history.as_array().unwrap().len(), 11);
        assert_eq!(last["inputs"]["plan_version"], 1);
        assert!(
            last["inputs"]["simulator_version"]
                .as_str()
                .unwrap()
                .starts_with("glidepath ")
        );
        s.stop().await;
    }
);
