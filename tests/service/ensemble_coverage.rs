//! The ensemble's spread is honest through the service, mid-mission: truths drawn from the
//! stated error model (a correlated current error, the consumption factor, the trim, the charge
//! at launch and the surface time) are replayed over HTTP, one surfacing after another, to a
//! point between a sixth and a half of their mission; the ensemble of the forecast answered
//! there (the internal model's posterior after those cycles) must hold the truth's arrival at
//! the end of the plan and its end battery inside P10–P90 in 80 % ± 5 % of the cases.
//!
//! The service is one server on SQLite: what is tested is the model and the ensemble, which
//! the database only stores (the ensemble tests run on both).

use crate::common::truths::{StatedError, fly_truth};
use crate::harness::*;
use glidepath::env::Current;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::mission::{MissionResult, StopReason, scenarios};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::{Value, json};

/// Cases replayed. With n cases a calibrated ensemble's coverage scatters by √(0.16 / n):
/// 1.4 % at 800, so the ± 5 % window is 3.5 σ of that noise.
const CASES: u64 = 800;
/// Cases replayed at once (the server's forecast pool has two slots).
const WORKERS: u64 = 3;

/// Where case `k` is replayed to: a surfacing between a sixth and a half of its mission.
fn replay_to(k: u64, surfacings: usize) -> usize {
    let lo = (surfacings / 6).max(2);
    let hi = (surfacings / 2).max(lo + 1);
    lo + (k as usize * 7919) % (hi - lo)
}

fn quantiles(v: &Value) -> (f64, f64) {
    (v["p10"].as_f64().unwrap(), v["p90"].as_f64().unwrap())
}

/// Replays one truth and says whether its end battery, and its arrival (when it arrived), fall
/// inside P10–P90.
async fn replay(
    s: &TestServer,
    k: u64,
    plan: &glidepath::mission::MissionPlan,
    truth: &MissionResult,
    settings: &Value,
) -> (bool, Option<bool>) {
    let glider = format!("SEA-COV-{k}");
    let (_, ingest) = s.glider(&glider).await;
    let mission = s.started_mission(&glider, plan).await;
    let last = replay_to(k, truth.surfacings.len());
    let path = format!("/v1/gliders/{glider}/surfacings");
    for sf in &truth.surfacings[..last] {
        s.ok_post(&ingest, &path, &report(sf)).await;
    }
    let mut settings = settings.clone();
    settings["seed"] = json!(50_000 + k);
    let (status, body) = s
        .send(
            reqwest::Method::PUT,
            Some(ADMIN),
            &format!("/v1/missions/{mission}/ensemble"),
            Some(&settings),
        )
        .await;
    assert!(status.is_success(), "{body}");
    let answer = s
        .ok_post(&ingest, &path, &report(&truth.surfacings[last]))
        .await;
    let id = answer["forecast"]["id"].as_str().unwrap().to_string();
    let e = loop {
        let f = s
            .ok_get(ADMIN, &format!("/v1/missions/{mission}/forecast"))
            .await;
        assert_eq!(f["id"], id.as_str());
        if f["ensemble"]["status"] == "ready" {
            break f["ensemble"]["forecast"].clone();
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    };
    let (lo, hi) = quantiles(&e["end"]["energy_left_percent"]);
    let battery = (lo..=hi).contains(&truth.metrics.energy_left_percent);
    let arrival = (truth.metrics.stop_reason == StopReason::PlanComplete).then(|| {
        let hit = truth.final_state.waypoints_hit.last().unwrap().time_s;
        let w = e["waypoints"].as_array().unwrap().last().unwrap();
        !w["arrival_s"].is_null() && {
            let (lo, hi) = quantiles(&w["arrival_s"]);
            (lo..=hi).contains(&hit)
        }
    });
    (battery, arrival)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn truths_replayed_mid_mission_fall_inside_p10_p90_four_times_in_five() {
    let Some(db) = TestDb::new(Backend::Sqlite).await else {
        return;
    };
    let error = StatedError::typical();
    // The service's priors are the stated error model.
    let config = glidepath::service::ServiceConfig {
        consumption_factor_sigma: error.factor_sigma,
        initial_charge_sigma_percent: error.charge_sigma_percent,
        trim_sigma_cc: error.trim_sigma_cc,
        // The stated error has no bias over the area and no tide.
        current_mean_sigma_mps: 0.005,
        tide_sigma_mps: 0.005,
        ..test_config(&db)
    };
    let s = TestServer::start_with(config).await;
    let mut plan = scenarios::nice_calvi();
    plan.limits.max_duration_days = 8.0;
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "coverage").unwrap();
    // No dataset is registered: the service forecasts through still water, and the truth's
    // water is still water plus the stated error.
    let still = UniformCurrent(Current::ZERO);
    let settings = json!({
        "members": 100,
        "current_sigma_mps": error.current.sigma_mps,
        "current_length_km": error.current.length_m / 1000.0,
        "current_time_h": error.current.time_s / 3600.0,
        "surface_time_sigma_s": error.surface_time_sigma_s,
        "gps_sigma_m": 0.0,
    });
    let worker = |w: u64| {
        let (s, plan, resolved, vehicle, settings) = (&s, &plan, &resolved, &vehicle, &settings);
        let still = &still;
        async move {
            let mut out = Vec::new();
            for k in (w..CASES).step_by(WORKERS as usize) {
                let truth = fly_truth(resolved, vehicle, still, &DeepOcean, &error, k);
                out.push(replay(s, k, plan, &truth, settings).await);
            }
            out
        }
    };
    let (a, b, c) = tokio::join!(worker(0), worker(1), worker(2));
    let cases: Vec<(bool, Option<bool>)> = a.into_iter().chain(b).chain(c).collect();
    let n = cases.len() as f64;
    let battery = cases.iter().filter(|c| c.0).count() as f64 / n;
    let arrived: Vec<bool> = cases.iter().filter_map(|c| c.1).collect();
    let arrival = arrived.iter().filter(|&&a| a).count() as f64 / arrived.len() as f64;
    eprintln!(
        "service coverage over {CASES} mid-mission replays: end battery {:.1} %, arrival {:.1} % (of {} that arrived)",
        100.0 * battery,
        100.0 * arrival,
        arrived.len()
    );
    assert!(arrived.len() as f64 > 0.9 * n, "{}", arrived.len());
    assert!((battery - 0.8).abs() <= 0.05, "battery coverage {battery}");
    assert!((arrival - 0.8).abs() <= 0.05, "arrival coverage {arrival}");
}
