//! `glidepath client replay`: a true mission's surfacings posted one by one, each forecast
//! printed against the truth's end.

use super::api::Api;
use super::truth::surfacing_body;
use anyhow::{Result, bail};
use glidepath::mission::MissionResult;

/// Posts a true mission's surfacings one by one and prints how each forecast compares with the
/// truth's end. A replay is a mission from launch: a glider whose mission already took reports
/// is refused before anything is posted, and a report the service already had (or did not use)
/// stops the replay, since the comparison would then mix two missions.
pub(super) async fn replay(
    api: &Api,
    glider: &str,
    truth: &MissionResult,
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
