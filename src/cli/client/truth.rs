//! The "true" mission a replay or a load test posts: simulated through a current and with a
//! consumption the service does not know, and its surfacings as the service takes them.

use anyhow::{Context, Result, bail};
use clap::Args;
use glidepath::dive::NoSteps;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::env::{Current, Environment};
use glidepath::mission::scenarios;
use glidepath::mission::{MissionPlan, MissionResult, MissionState, SurfacingRecord, run_mission};
use glidepath::time::{rfc3339, rfc3339_millis};
use glidepath::vehicle::calibrated::AsObserved;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::{Value, json};
use std::path::PathBuf;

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
    pub(super) fn plan(&self) -> Result<MissionPlan> {
        match &self.plan {
            Some(p) => crate::cli::plans::read_plan(p),
            None => Ok(scenarios::sea041_repeated(3)),
        }
    }

    /// The surfacings of the true mission.
    pub(super) fn simulate(&self, plan: &MissionPlan) -> Result<Vec<SurfacingRecord>> {
        Ok(self.true_mission(plan)?.surfacings)
    }

    /// The true mission: its surfacings, and its end to judge the forecasts by.
    pub(super) fn true_mission(&self, plan: &MissionPlan) -> Result<MissionResult> {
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

pub(super) fn surfacing_body(s: &SurfacingRecord, dead_reckoning: bool) -> Value {
    let mut body = json!({
        "time": rfc3339_millis(s.time_s),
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
