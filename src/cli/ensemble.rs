//! `simulate --ensemble N` (and `demo --ensemble N`): the plan's ensemble forecast from its
//! launch, a summary table and `ensemble.json`.

use super::*;
use glidepath::supervision::ensemble::no_return::{Harbour, RecoverySpec};
use glidepath::supervision::ensemble::{
    EnsembleConfig, EnsembleForecast, EnsembleInputs, RecoveryPoint,
};
use glidepath::supervision::{Fix, ForecastInputs, ModelState};

/// The ensemble options of a run.
#[derive(Args, Clone, Default)]
pub(super) struct EnsembleOptions {
    /// Also fly an ensemble of N members from the launch (currents, consumption, trim,
    /// surface time and GPS perturbed) and write ensemble.json (into --out, or here).
    #[arg(long, value_name = "N")]
    pub ensemble: Option<usize>,
    /// Seed of the ensemble's draws.
    #[arg(long, default_value_t = 1)]
    pub ensemble_seed: u64,
    /// σ of the current error, m/s per component (default: the model's prior, 0.04 m/s).
    #[arg(long, value_name = "M_PER_S")]
    pub current_sigma: Option<f64>,
    /// Correlation length of the current error, km.
    #[arg(long, default_value_t = 30.0)]
    pub current_length_km: f64,
    /// Correlation time of the current error, hours.
    #[arg(long, default_value_t = 48.0)]
    pub current_time_h: f64,
    /// A recovery point for the point of no return: `launch`, a waypoint's name, or
    /// `NAME=LAT,LON` (a harbour, 1 km validation distance). Repeat for several.
    #[arg(long, value_name = "POINT")]
    pub recovery: Vec<String>,
}

/// The recovery points the options name, on this plan.
fn recovery_points(plan: &ResolvedPlan, specs: &[String]) -> Result<Vec<RecoveryPoint>> {
    specs
        .iter()
        .map(|spec| {
            recovery_spec(plan, spec)?
                .resolve(plan)
                .map_err(|e| anyhow!("--recovery {spec}: {e}"))
        })
        .collect()
}

/// `launch`, a waypoint's name or `NAME=LAT,LON`.
fn recovery_spec(plan: &ResolvedPlan, spec: &str) -> Result<RecoverySpec> {
    if spec == "launch" {
        return Ok(RecoverySpec::Launch);
    }
    if plan.waypoint_names.iter().any(|n| n == spec) {
        return Ok(RecoverySpec::Waypoint(spec.to_string()));
    }
    let (name, at) = spec.split_once('=').unwrap_or((spec, spec));
    let coords: Vec<f64> = at
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            anyhow!(
                "--recovery {spec}: give `launch`, a waypoint of the plan ({}) or NAME=LAT,LON",
                plan.waypoint_names.join(", ")
            )
        })?;
    match coords[..] {
        [lat_deg, lon_deg] => Ok(RecoverySpec::Harbour(Harbour {
            name: name.to_string(),
            lat_deg,
            lon_deg,
            validation_distance_m: 1000.0,
        })),
        _ => bail!("--recovery {spec}: NAME=LAT,LON takes two numbers"),
    }
}

/// Flies the ensemble of a plan from its launch.
pub(super) fn ensemble_from_launch(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: &LoadedEnvironment,
    options: &EnsembleOptions,
    members: usize,
) -> Result<(EnsembleForecast, f64)> {
    let config = EnsembleConfig {
        members,
        seed: options.ensemble_seed,
        current_sigma_mps: options.current_sigma,
        current_length_km: options.current_length_km,
        current_time_h: options.current_time_h,
        ..EnsembleConfig::default()
    };
    let recovery = recovery_points(plan, &options.recovery)?;
    let mut model = ModelState::default();
    model.assimilate(plan, &Fix::launch(plan));
    let inputs = EnsembleInputs {
        forecast: ForecastInputs {
            plan,
            vehicle,
            currents: env.currents.as_ref(),
            bathymetry: env.bathymetry.as_ref(),
        },
        other_currents: &[],
        density: Some(env.density.as_ref()),
        recovery: &recovery,
    };
    let started = Instant::now();
    let forecast = glidepath::supervision::ensemble::ensemble_forecast(
        &inputs,
        &model,
        &config,
        &glidepath::mission::guidance::BearingWithCompensation,
    )
    .map_err(|e| anyhow!("--ensemble: {e}"))?;
    Ok((forecast, started.elapsed().as_secs_f64() * 1e3))
}

/// The ensemble's summary table.
pub(super) fn ensemble_table(e: &EnsembleForecast, compute_ms: f64) -> String {
    use std::fmt::Write;
    let s = &e.spreads;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n  ensemble     {} members (seed {}) in {:.0} ms: currents ± {:.3} m/s over {:.0} km and {:.0} h ({}), consumption factor {:.2} ± {:.2}, trim ± {:.0} cc, surface time ± {:.0} s, GPS ± {:.0} m",
        e.members,
        e.seed,
        compute_ms,
        s.current_sigma_mps,
        s.current_length_km,
        s.current_time_h,
        s.current_sigma_source,
        s.factor,
        s.factor_sigma,
        s.trim_sigma_cc,
        s.surface_time_sigma_s,
        s.gps_sigma_m
    );
    let _ = writeln!(
        out,
        "  {:<20} {:<17} {:<17} {:<17} {:>8}",
        "", "P10", "P50", "P90", "members"
    );
    let short = |t: &str| t.get(..16).unwrap_or(t).replace('T', " ");
    for w in &e.waypoints {
        match &w.arrival {
            Some([a, b, c]) => {
                let _ = writeln!(
                    out,
                    "  {:<20} {:<17} {:<17} {:<17} {:>7.0} %",
                    format!("arrive {}", w.name),
                    short(a),
                    short(b),
                    short(c),
                    100.0 * w.probability
                );
            }
            None => {
                let _ = writeln!(out, "  {:<20} never reached", format!("arrive {}", w.name));
            }
        }
    }
    let [a, b, c] = &e.end.time;
    let _ = writeln!(
        out,
        "  {:<20} {:<17} {:<17} {:<17}",
        "end",
        short(a),
        short(b),
        short(c)
    );
    let q = e.end.energy_left_percent;
    let _ = writeln!(
        out,
        "  {:<20} {:<17} {:<17} {:<17}",
        "battery left",
        format!("{:.1} %", q.p10),
        format!("{:.1} %", q.p50),
        format!("{:.1} %", q.p90)
    );
    let _ = writeln!(
        out,
        "  below {:.0} % at the end: {:.1} % of members; plan completed: {:.1} %",
        e.end.low_battery_percent,
        100.0 * e.end.probability_below_low_battery,
        100.0 * e.end.probability_complete
    );
    if let Some(p) = &e.point_of_no_return {
        let names: Vec<&str> = p.recovery_points.iter().map(|r| r.name.as_str()).collect();
        let when = match (&p.time, p.never_past) {
            (_, f) if f >= 0.9 => {
                "beyond the forecast: nine members in ten can turn back at their last surfacing"
                    .to_string()
            }
            (Some(t), _) => short(t),
            (None, _) => {
                "already past: more than one member in ten cannot return from the start".into()
            }
        };
        let _ = writeln!(
            out,
            "  point of no return (to {} with {:.0} %, at P90): {when}",
            names.join(" or "),
            p.critical_percent
        );
    }
    let reasons: Vec<String> = e
        .stop_reasons
        .iter()
        .map(|(why, n)| format!("{why} {n}"))
        .collect();
    let _ = writeln!(out, "  members stopped by: {}", reasons.join(", "));
    let _ = writeln!(
        out,
        "  at P90 the plan still ends above {:.0} % with {:+.2} W more payload power or {:+.0} km more distance",
        e.end.low_battery_percent, e.envelope.extra_payload_w, e.envelope.extra_distance_km
    );
    out
}
