//! `glidepath client`: talks to a running service. Post a surfacing, read a forecast, replay a
//! simulated mission surfacing by surfacing, and the load generator (many gliders at once).

mod api;
mod ingest;
mod load;
mod replay;
mod truth;

use anyhow::{Context, Result, bail};
use api::{Api, Connection};
use clap::Subcommand;
use serde_json::json;
use std::path::PathBuf;
use std::time::Duration;
use truth::TruthOptions;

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
            } => ingest::ingest(conn, glider, files, json).await,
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
                replay::replay(&api, &glider, &truth, limit, !no_dead_reckoning).await
            }
            ClientCommand::Load {
                conn,
                gliders,
                surfacings,
                rate,
                dataset,
                label,
                truth,
            } => load::load(conn, gliders, surfacings, rate, dataset, label, truth).await,
        }
    })
}
