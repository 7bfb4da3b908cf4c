//! `glidepath client ingest`: SeaExplorer telemetry files posted in the order the glider sent
//! them, one line (or the whole answer) printed per file.

use super::api::{Api, Connection};
use anyhow::{Context, Result, bail};
use glidepath::time::rfc3339;
use serde_json::Value;
use std::path::PathBuf;
use std::time::Instant;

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

pub(super) async fn ingest(
    conn: Connection,
    glider: String,
    files: Vec<PathBuf>,
    json: bool,
) -> Result<()> {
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
