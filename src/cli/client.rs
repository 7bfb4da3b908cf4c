//! `glidepath client`: talks to a running service. Post a surfacing, read a forecast, replay a
//! simulated mission surfacing by surfacing, and the load generator (many gliders at once).

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use glidepath::dive::NoSteps;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::env::{Current, Environment};
use glidepath::mission::{MissionPlan, MissionState, SurfacingRecord, run_mission};
use glidepath::report::rfc3339;
use glidepath::scenarios;
use glidepath::vehicle::calibrated::AsObserved;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::{Value, json};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(Args, Clone)]
pub struct Connection {
    /// Service URL.
    #[arg(
        long,
        env = "GLIDEPATH_SERVER",
        default_value = "http://127.0.0.1:8080"
    )]
    server: String,
    /// API token.
    #[arg(long, env = "GLIDEPATH_TOKEN", hide_env_values = true)]
    token: String,
}

#[derive(Subcommand)]
pub enum ClientCommand {
    /// Post one surfacing and print the answer (JSON).
    Surfacing {
        #[command(flatten)]
        conn: Connection,
        /// Glider id or name.
        #[arg(long)]
        glider: String,
        /// GPS fix time, RFC 3339.
        #[arg(long)]
        time: String,
        /// GPS latitude, degrees north.
        #[arg(long, allow_hyphen_values = true)]
        lat: f64,
        /// GPS longitude, degrees east.
        #[arg(long, allow_hyphen_values = true)]
        lon: f64,
        /// Number of the dive (cycle) just finished.
        #[arg(long)]
        dive: u32,
        /// Battery left as the glider reports it, percent.
        #[arg(long)]
        battery_percent: Option<f64>,
        /// Energy used since launch as the glider counts it, Wh.
        #[arg(long)]
        energy_used_wh: Option<f64>,
        /// Battery voltage (read through the pack's voltage curve when nothing better is given).
        #[arg(long)]
        voltage: Option<f64>,
    },
    /// Post SeaExplorer telemetry files as the glider sent them (`*.gli.sub.N`,
    /// `*.pld1.sub.N`, raw variants, gzipped or not), in dive order, printing each answer.
    Ingest {
        #[command(flatten)]
        conn: Connection,
        /// Glider id or name (its mission must be started).
        #[arg(long)]
        glider: String,
        /// The files; each cycle's navigation file goes before its payload file.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print each answer whole (JSON) instead of one line per file.
        #[arg(long)]
        json: bool,
    },
    /// Exit 0 when the service answers that it is ready (its database reachable), 1 otherwise:
    /// a container health check.
    Health {
        /// Service URL.
        #[arg(
            long,
            env = "GLIDEPATH_SERVER",
            default_value = "http://127.0.0.1:8080"
        )]
        server: String,
        /// Seconds to wait for the answer.
        #[arg(long, default_value_t = 5.0)]
        timeout_s: f64,
    },
    /// Print the newest forecast of a mission (JSON).
    Forecast {
        #[command(flatten)]
        conn: Connection,
        /// Mission id.
        #[arg(long)]
        mission: String,
    },
    /// Simulate a "true" mission (through a current and with a consumption the service does not
    /// know) and post its surfacings one by one to a started mission, printing how each
    /// forecast compares with the truth.
    Replay {
        #[command(flatten)]
        conn: Connection,
        /// Glider id or name (its mission must be started).
        #[arg(long)]
        glider: String,
        #[command(flatten)]
        truth: TruthOptions,
        /// Post at most this many surfacings.
        #[arg(long)]
        limit: Option<usize>,
        /// Leave out the glider's own dead-reckoned position (the service then dead-reckons).
        #[arg(long)]
        no_dead_reckoning: bool,
    },
    /// Load test: registers gliders, starts their missions, and has them all post surfacings
    /// concurrently. Prints one JSON object (throughput, latency percentiles, errors).
    Load {
        #[command(flatten)]
        conn: Connection,
        /// Simulated gliders.
        #[arg(long, default_value_t = 200)]
        gliders: usize,
        /// Surfacings posted by each glider.
        #[arg(long, default_value_t = 5)]
        surfacings: usize,
        /// Total surfacings per second across all gliders (0: as fast as answers come).
        #[arg(long, default_value_t = 0.0)]
        rate: f64,
        /// A current dataset (NetCDF on the server) to register first, so that forecasts run on
        /// a gridded field (e.g. from `glidepath data export-scenario`).
        #[arg(long)]
        dataset: Option<String>,
        /// Label for the output (e.g. the database).
        #[arg(long, default_value = "")]
        label: String,
        #[command(flatten)]
        truth: TruthOptions,
    },
}

#[derive(Args, Clone)]
pub struct TruthOptions {
    /// Plan file of the true mission (default: the SEA041-like plan flown 3 times, ~35 days).
    #[arg(long)]
    plan: Option<PathBuf>,
    /// True current, `EAST,NORTH` m/s.
    #[arg(long, default_value = "-0.05,0.07", allow_hyphen_values = true)]
    current: String,
    /// True consumption against the model's.
    #[arg(long, default_value_t = 1.2)]
    energy_factor: f64,
}

impl TruthOptions {
    fn plan(&self) -> Result<MissionPlan> {
        match &self.plan {
            Some(p) => super::read_plan(p),
            None => Ok(scenarios::sea041_repeated(3)),
        }
    }

    /// The surfacings of the true mission.
    fn simulate(&self, plan: &MissionPlan) -> Result<Vec<SurfacingRecord>> {
        Ok(self.true_mission(plan)?.surfacings)
    }

    /// The true mission: its surfacings, and its end to judge the forecasts by.
    fn true_mission(&self, plan: &MissionPlan) -> Result<glidepath::mission::MissionResult> {
        let (e, n) = self
            .current
            .split_once(',')
            .context("--current takes EAST,NORTH in m/s")?;
        let current = Current {
            east_mps: e.trim().parse().context("--current east")?,
            north_mps: n.trim().parse().context("--current north")?,
        };
        if !(self.energy_factor.is_finite() && self.energy_factor > 0.0) {
            bail!("--energy-factor must be positive");
        }
        let vehicle = SeaExplorer::default_config();
        let resolved = plan.validate(&vehicle, "replay plan")?;
        let truth = AsObserved {
            inner: &vehicle,
            factor: self.energy_factor,
            glides: None,
        };
        let field = UniformCurrent(current);
        let result = run_mission(
            &resolved.with_payload_power_scaled(self.energy_factor),
            &truth,
            Environment::new(&field, &DeepOcean),
            MissionState::at_launch(&resolved),
            &mut NoSteps,
        );
        eprintln!(
            "true mission: {} dives, ends {} with {:.2} % left ({})",
            result.metrics.dives,
            rfc3339(result.metrics.end_time_s),
            result.metrics.energy_left_percent,
            result.metrics.stop_reason
        );
        Ok(result)
    }
}

fn surfacing_body(s: &SurfacingRecord, dead_reckoning: bool) -> Value {
    let mut body = json!({
        "time": glidepath::time::rfc3339_millis(s.time_s),
        "lat_deg": s.position.lat_deg,
        "lon_deg": s.position.lon_deg,
        "dive": s.dive,
        "battery_percent": s.energy_left_percent,
        "heading_deg": s.commanded_heading_deg,
    });
    if dead_reckoning {
        body["dead_reckoned"] =
            json!({"lat_deg": s.dead_reckoned.lat_deg, "lon_deg": s.dead_reckoned.lon_deg});
    }
    body
}

struct Api {
    http: reqwest::Client,
    base: String,
    token: String,
}

impl Api {
    fn new(conn: &Connection) -> Result<Self> {
        glidepath::service::install_crypto_provider();
        Ok(Self {
            http: reqwest::Client::builder()
                .timeout(Duration::from_secs(120))
                .build()?,
            base: conn.server.trim_end_matches('/').to_string(),
            token: conn.token.clone(),
        })
    }

    async fn call(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<&Value>,
    ) -> Result<Value> {
        let (status, value) = self.request(method, path, body).await?;
        if !status.is_success() {
            bail!("{path}: {status}: {value}");
        }
        Ok(value)
    }

    /// The answer's status and body, whatever the status.
    async fn request(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<&Value>,
    ) -> Result<(reqwest::StatusCode, Value)> {
        let mut req = self
            .http
            .request(method, format!("{}{path}", self.base))
            .bearer_auth(&self.token);
        if let Some(b) = body {
            req = req.json(b);
        }
        let resp = req
            .send()
            .await
            .with_context(|| format!("cannot reach {}", self.base))?;
        let status = resp.status();
        let text = resp.text().await?;
        Ok((
            status,
            serde_json::from_str(&text).unwrap_or(Value::String(text)),
        ))
    }
}

/// The files in the order the glider sent them: by cycle, each navigation file before the
/// payload file of its cycle. Names that are not SeaExplorer logs are refused together.
pub fn telemetry_order(files: &[PathBuf]) -> Result<Vec<PathBuf>> {
    use glidepath::vehicle::seaexplorer::formats::log_name;
    let mut named = Vec::new();
    let mut bad = Vec::new();
    for f in files {
        match f.file_name().and_then(|n| n.to_str()).and_then(log_name) {
            Some(n) => named.push(((n.cycle, n.kind), f.clone())),
            None => bad.push(f.display().to_string()),
        }
    }
    if !bad.is_empty() {
        bail!(
            "not SeaExplorer navigation or payload logs (NAME.gli.sub.N, NAME.pld1.sub.N, .raw., optionally .gz): {}",
            bad.join(", ")
        );
    }
    named.sort_by_key(|a| a.0);
    Ok(named.into_iter().map(|(_, f)| f).collect())
}

/// A query-string value: unreserved characters as they are, every other byte `%XX`.
fn percent_encoded(value: &str) -> String {
    value
        .bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect()
}

async fn ingest(conn: Connection, glider: String, files: Vec<PathBuf>, json: bool) -> Result<()> {
    let api = Api::new(&conn)?;
    let mut latencies_ms = Vec::new();
    for path in telemetry_order(&files)? {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let bytes =
            std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let started = Instant::now();
        let resp = api
            .http
            .post(format!(
                "{}/v1/gliders/{glider}/telemetry?file={}",
                api.base,
                percent_encoded(&name)
            ))
            .bearer_auth(&api.token)
            .header(reqwest::header::CONTENT_TYPE, "application/octet-stream")
            .body(bytes)
            .send()
            .await
            .with_context(|| format!("cannot reach {}", api.base))?;
        let status = resp.status();
        let duplicate = resp
            .headers()
            .get("glidepath-duplicate")
            .is_some_and(|v| v == "true");
        let text = resp.text().await?;
        latencies_ms.push(started.elapsed().as_secs_f64() * 1e3);
        if !status.is_success() {
            bail!("{name}: {status}: {text}");
        }
        let a: Value = serde_json::from_str(&text).unwrap_or(Value::String(text));
        if json {
            println!("{}", serde_json::to_string_pretty(&a)?);
            continue;
        }
        let f = &a["forecast"];
        println!(
            "{name:<28} {:<9} surfacing {:<8} heading {:>7}  start {}  end {} ({})  battery {:.1} %  factor {:.3}",
            if duplicate { "duplicate" } else { "stored" },
            a["surfacing"]["status"].as_str().unwrap_or("-"),
            // No steering once the plan is complete.
            f["steering"]["heading_deg"]
                .as_f64()
                .map_or("–".into(), |h| format!("{h:.1}°")),
            f["start"]["time_s"].as_f64().map_or("?".into(), rfc3339),
            f["end"]["time"].as_str().unwrap_or("?"),
            f["end"]["stop_reason"].as_str().unwrap_or("?"),
            f["end"]["energy_left_percent"].as_f64().unwrap_or(f64::NAN),
            f["energy_calibration"]["factor"]
                .as_f64()
                .unwrap_or(f64::NAN),
        );
    }
    if !json && latencies_ms.len() > 1 {
        latencies_ms.sort_by(|a, b| a.total_cmp(b));
        let pick = |q: f64| latencies_ms[((latencies_ms.len() - 1) as f64 * q).round() as usize];
        println!(
            "{} files, answer time p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
            latencies_ms.len(),
            pick(0.5),
            pick(0.99),
            latencies_ms[latencies_ms.len() - 1]
        );
    }
    Ok(())
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

pub fn run(command: ClientCommand) -> Result<()> {
    runtime()?.block_on(async move {
        match command {
            ClientCommand::Surfacing {
                conn,
                glider,
                time,
                lat,
                lon,
                dive,
                battery_percent,
                energy_used_wh,
                voltage,
            } => {
                let api = Api::new(&conn)?;
                let body = json!({"time": time, "lat_deg": lat, "lon_deg": lon, "dive": dive,
                    "battery_percent": battery_percent, "energy_used_wh": energy_used_wh,
                    "voltage_v": voltage});
                let answer = api
                    .call(
                        reqwest::Method::POST,
                        &format!("/v1/gliders/{glider}/surfacings"),
                        Some(&body),
                    )
                    .await?;
                println!("{}", serde_json::to_string_pretty(&answer)?);
                Ok(())
            }
            ClientCommand::Ingest {
                conn,
                glider,
                files,
                json,
            } => ingest(conn, glider, files, json).await,
            ClientCommand::Health { server, timeout_s } => {
                glidepath::service::install_crypto_provider();
                if !(timeout_s.is_finite() && timeout_s > 0.0) {
                    bail!("--timeout-s must be a positive number of seconds");
                }
                let url = format!("{}/readyz", server.trim_end_matches('/'));
                let resp = reqwest::Client::builder()
                    .timeout(Duration::from_secs_f64(timeout_s))
                    .build()?
                    .get(&url)
                    .send()
                    .await
                    .with_context(|| format!("cannot reach {url}"))?;
                let status = resp.status();
                let text = resp.text().await.unwrap_or_default();
                if !status.is_success() {
                    bail!("{url}: {status}: {}", text.trim());
                }
                println!("{}", text.trim());
                Ok(())
            }
            ClientCommand::Forecast { conn, mission } => {
                let api = Api::new(&conn)?;
                let f = api
                    .call(
                        reqwest::Method::GET,
                        &format!("/v1/missions/{mission}/forecast"),
                        None,
                    )
                    .await?;
                println!("{}", serde_json::to_string_pretty(&f)?);
                Ok(())
            }
            ClientCommand::Replay {
                conn,
                glider,
                truth,
                limit,
                no_dead_reckoning,
            } => {
                let api = Api::new(&conn)?;
                let plan = truth.plan()?;
                let truth = truth.true_mission(&plan)?;
                replay(&api, &glider, &truth, limit, !no_dead_reckoning).await
            }
            ClientCommand::Load {
                conn,
                gliders,
                surfacings,
                rate,
                dataset,
                label,
                truth,
            } => load(conn, gliders, surfacings, rate, dataset, label, truth).await,
        }
    })
}

/// Posts a true mission's surfacings one by one and prints how each forecast compares with the
/// truth's end. A replay is a mission from launch: a glider whose mission already took reports
/// is refused before anything is posted, and a report the service already had (or did not use)
/// stops the replay, since the comparison would then mix two missions.
async fn replay(
    api: &Api,
    glider: &str,
    truth: &glidepath::mission::MissionResult,
    limit: Option<usize>,
    dead_reckoning: bool,
) -> Result<()> {
    let reports_path = format!("/v1/gliders/{glider}/surfacings");
    // Pilot and admin tokens may read what the mission holds; an ingest token may not, and its
    // replay is checked on the answers instead.
    let (status, held) = api
        .request(reqwest::Method::GET, &reports_path, None)
        .await?;
    if status.is_success() {
        if let Some(last) = held.as_array().and_then(|a| a.last()) {
            bail!(
                "glider {glider}'s mission {} already holds {} surfacings (the last: dive {} at {}); a replay flies a true mission from launch and would mix the two: start a new mission for the glider first",
                last["mission_id"].as_str().unwrap_or("?"),
                held.as_array().map_or(0, Vec::len),
                last["dive"],
                last["time"].as_str().unwrap_or("?"),
            );
        }
    }
    let end_s = truth.metrics.end_time_s;
    let end_energy = truth.metrics.energy_left_percent;
    for s in truth.surfacings.iter().take(limit.unwrap_or(usize::MAX)) {
        let (status, a) = api
            .request(
                reqwest::Method::POST,
                &reports_path,
                Some(&surfacing_body(s, dead_reckoning)),
            )
            .await?;
        if !status.is_success() {
            bail!("{reports_path}: {status}: {a}");
        }
        let used = a["surfacing"]["status"].as_str().unwrap_or("?");
        if status == reqwest::StatusCode::OK || used != "used" {
            bail!(
                "dive {}: the service {} this report (status {used}, mission {}): the glider's mission holds reports of another run; start a new mission for the glider first",
                s.dive,
                if status == reqwest::StatusCode::OK {
                    "already had"
                } else {
                    "did not use"
                },
                a["surfacing"]["mission_id"].as_str().unwrap_or("?"),
            );
        }
        let f = &a["forecast"];
        let end = f["end"]["time"].as_str().unwrap_or("?");
        let t = chrono::DateTime::parse_from_rfc3339(end)
            .map(|t| t.timestamp() as f64)
            .unwrap_or(f64::NAN);
        let energy = f["end"]["energy_left_percent"].as_f64().unwrap_or(f64::NAN);
        // No heading once the plan is done: the mission ends with this report.
        let heading = f["steering"]["heading_deg"]
            .as_f64()
            .map_or("    —".to_string(), |h| format!("{h:>5.1}°"));
        println!(
            "dive {:>4}  heading {heading}  end {end} ({:+.1} h against the truth)  energy left {energy:.2} % ({:+.2})  factor {:.3}",
            s.dive,
            (t - end_s) / 3600.0,
            energy - end_energy,
            f["energy_calibration"]["factor"]
                .as_f64()
                .unwrap_or(f64::NAN),
        );
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
async fn load(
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
