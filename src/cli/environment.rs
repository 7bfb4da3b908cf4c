//! The environment a CLI run flies through: `--currents`, `--bathymetry` and `--density` parsed
//! and loaded by the library (`env::spec`), with the two things only the binary's layer can add:
//! the SeaExplorer payload logs' CTD as density, and the refusal of waypoints on land.

use super::*;
pub(super) use glidepath::env::spec::coverage::MissionWindow;
use glidepath::env::spec::load::{DensityLogReader, DensitySamples};
use glidepath::env::spec::{BathymetrySpec, CurrentsSpec, DensitySpec, EnvironmentSpec};

pub(super) use glidepath::env::spec::load::LoadedEnvironment;

impl EnvOptions {
    fn spec(&self) -> Result<EnvironmentSpec> {
        Ok(EnvironmentSpec {
            currents: self.currents.parse::<CurrentsSpec>()?,
            east_var: self.east_var.clone(),
            north_var: self.north_var.clone(),
            interpolation: self.interpolation,
            outside: self.outside,
            bathymetry: self.bathymetry.parse::<BathymetrySpec>()?,
            bathymetry_var: self.bathymetry_var.clone(),
            density: self.density.parse::<DensitySpec>()?,
        })
    }
}

/// SeaExplorer payload logs (`*.pld1.*`): their CTD samples as densities (TEOS-10).
struct SeaExplorerPayloadLogs;

impl DensityLogReader for SeaExplorerPayloadLogs {
    fn density_samples(&self, paths: &[PathBuf]) -> DensitySamples {
        use glidepath::vehicle::seaexplorer::formats::{
            LogKind, decode_log, log_name, parse_pld1_ctd,
        };
        use glidepath::vehicle::seaexplorer::telemetry::payload_densities;
        let is_payload = |p: &PathBuf| {
            p.file_name()
                .and_then(|n| n.to_str())
                .and_then(log_name)
                .is_some_and(|n| n.kind == LogKind::Payload)
        };
        if !paths.iter().all(is_payload) {
            return Ok(None);
        }
        let mut samples = Vec::new();
        for p in paths {
            let origin = p.display().to_string();
            let bytes =
                std::fs::read(p).with_context(|| format!("--density: cannot read {origin}"))?;
            let text = decode_log(&origin, &bytes)?;
            samples.extend(
                payload_densities(&parse_pld1_ctd(&text, &origin)?)
                    .into_iter()
                    .map(|d| (d.depth_m, d.density_kg_m3)),
            );
        }
        Ok(Some(samples))
    }
}

/// The environment named on the command line, loaded for a plan, with the plan's waypoints
/// checked against its seabed (land and too-shallow waypoints are refused).
pub(super) fn load_environment(
    opts: &EnvOptions,
    plan: &MissionPlan,
    resolved: &ResolvedPlan,
    origin: &str,
) -> Result<LoadedEnvironment> {
    let mut points: Vec<_> = plan.waypoints.iter().map(|w| w.position()).collect();
    points.extend(plan.start);
    let window = MissionWindow {
        points,
        start_s: plan.start_time.timestamp() as f64,
        max_duration_days: plan.limits.max_duration_days,
    };
    let env = load_environment_over(opts, &window, plan)?;
    // Waypoints outside the bathymetry are flown as over deep water (the run summary names it).
    glidepath::mission::seabed::check_waypoints_against(resolved, env.bathymetry.as_ref(), origin)?;
    Ok(env)
}

/// The environment named on the command line, loaded over a window (every place and time a
/// run may reach), with no check of the places against the seabed: planners leave out nodes on
/// land themselves. `plan` sets the synthetic sea's time origin.
pub(super) fn load_environment_over(
    opts: &EnvOptions,
    window: &MissionWindow,
    plan: &MissionPlan,
) -> Result<LoadedEnvironment> {
    Ok(opts.spec()?.load(
        window,
        scenarios::ligurian_sea_for(plan),
        &SeaExplorerPayloadLogs,
    )?)
}

/// What a run flew through, as the summaries print it.
pub(super) struct DescribedEnvironment {
    pub(super) currents: String,
    pub(super) bathymetry: String,
    pub(super) density: String,
    pub(super) notes: Vec<String>,
}

impl DescribedEnvironment {
    /// Call after the run: the notes include the current samples that fell back to zero.
    pub(super) fn of(env: &LoadedEnvironment) -> Self {
        let mut notes = env.notes.clone();
        notes.extend(env.fallback_note());
        Self {
            currents: env.currents.describe(),
            bathymetry: env.bathymetry.describe(),
            density: env.density.describe(),
            notes,
        }
    }

    pub(super) fn lines(&self) -> [(&'static str, &str); 3] {
        [
            ("currents", self.currents.as_str()),
            ("bathymetry", self.bathymetry.as_str()),
            ("density", self.density.as_str()),
        ]
    }
}
