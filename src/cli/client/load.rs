//! `glidepath client load`: many gliders posting surfacings at once, measured (throughput,
//! latency percentiles, errors) and printed as one JSON object.

use super::api::{Api, Connection};
use super::truth::{TruthOptions, surfacing_body};
use anyhow::{Context, Result, bail};
use serde_json::json;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[allow(clippy::too_many_arguments)]
pub(super) async fn load(
    conn: Connection,
    gliders: usize,
    surfacings: usize,
    rate: f64,
    dataset: Option<String>,
    label: String,
    truth: TruthOptions,
) -> Result<()> {
    let api = Arc::new(Api::new(&conn)?);
    let plan = truth.plan()?;
    let records = Arc::new(truth.simulate(&plan)?);
    if records.len() < surfacings {
        bail!("the true mission has only {} surfacings", records.len());
    }
    if let Some(path) = &dataset {
        api.call(
            reqwest::Method::POST,
            "/v1/datasets",
            // Daily means are stamped at noon; the field holds for the whole first day.
            Some(
                &json!({"kind": "currents", "name": "load-test currents", "path": path,
                "valid_from": plan.start_time.to_rfc3339()}),
            ),
        )
        .await?;
    }
    let run_id = &glidepath::store::new_id()[..8];
    eprintln!("registering {gliders} gliders and starting their missions");
    let mut names = Vec::with_capacity(gliders);
    for i in 0..gliders {
        let name = format!("load-{run_id}-{i:04}");
        api.call(
            reqwest::Method::POST,
            "/v1/gliders",
            Some(&json!({"name": name})),
        )
        .await?;
        let m = api
            .call(
                reqwest::Method::POST,
                "/v1/missions",
                Some(&json!({"plan": plan, "glider": name})),
            )
            .await?;
        let id = m["id"].as_str().context("mission id")?.to_string();
        api.call(
            reqwest::Method::POST,
            &format!("/v1/missions/{id}/start"),
            None,
        )
        .await?;
        names.push(name);
    }
    eprintln!("posting {} surfacings", gliders * surfacings);
    let started = Instant::now();
    let interval = if rate > 0.0 {
        Some(Duration::from_secs_f64(gliders as f64 / rate))
    } else {
        None
    };
    let mut tasks = Vec::new();
    for (i, name) in names.into_iter().enumerate() {
        let api = api.clone();
        let records = records.clone();
        tasks.push(tokio::spawn(async move {
            let mut latencies = Vec::with_capacity(surfacings);
            let mut errors = Vec::new();
            if let Some(iv) = interval {
                // Spread the gliders' first surfacings over one interval.
                tokio::time::sleep(iv.mul_f64(i as f64 / gliders as f64)).await;
            }
            let mut next = Instant::now();
            for s in records.iter().take(surfacings) {
                if let Some(iv) = interval {
                    tokio::time::sleep_until(next.into()).await;
                    next += iv;
                }
                let t0 = Instant::now();
                let r = api
                    .call(
                        reqwest::Method::POST,
                        &format!("/v1/gliders/{name}/surfacings"),
                        Some(&surfacing_body(s, true)),
                    )
                    .await;
                latencies.push(t0.elapsed().as_secs_f64());
                if let Err(e) = r {
                    errors.push(e.to_string());
                }
            }
            (latencies, errors)
        }));
    }
    let mut latencies = Vec::new();
    let mut errors = Vec::new();
    for t in tasks {
        let (l, e) = t.await?;
        latencies.extend(l);
        errors.extend(e);
    }
    let wall = started.elapsed().as_secs_f64();
    latencies.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        let k = ((latencies.len() as f64 - 1.0) * p).round() as usize;
        latencies.get(k).copied().unwrap_or(f64::NAN) * 1000.0
    };
    let out = json!({
        "scenario": "service-load",
        "label": label,
        "gliders": gliders,
        "surfacings": latencies.len(),
        "errors": errors.len(),
        "first_error": errors.first(),
        "target_rate_per_s": if rate > 0.0 { Some(rate) } else { None },
        "wall_s": wall,
        "throughput_per_s": latencies.len() as f64 / wall,
        "p50_ms": pct(0.5),
        "p90_ms": pct(0.9),
        "p99_ms": pct(0.99),
        "max_ms": pct(1.0),
        "plan_days": records.last().map(|s| (s.time_s - records[0].time_s) / 86400.0),
        "gridded_dataset": dataset.is_some(),
    });
    println!("{out}");
    Ok(())
}
