//! The environment a CLI run flies through, from `--currents`, `--bathymetry` and `--density`:
//! built-in scenarios, analytic fields or NetCDF files, with what the summary should say about them.

use super::*;

/// The environment named on the command line, built for a plan.
pub(super) struct LoadedEnvironment {
    pub(super) currents: Box<dyn CurrentField>,
    pub(super) bathymetry: Box<dyn Bathymetry>,
    pub(super) density: Box<dyn WaterDensity>,
    /// What the summary should say about the data (surface-only, masked cells, coverage).
    pub(super) notes: Vec<String>,
    /// The gridded file field, to report its fallback samples after the run.
    pub(super) file_currents: Option<std::sync::Arc<GridCurrentField>>,
    /// The files read, by role (`currents`, `bathymetry`, `density`), for the run's provenance.
    pub(super) files: Vec<(&'static str, Vec<PathBuf>)>,
}

impl LoadedEnvironment {
    pub(super) fn environment(&self) -> Environment<'_> {
        Environment::new(self.currents.as_ref(), self.bathymetry.as_ref())
            .with_density(self.density.as_ref())
    }
}

/// The water density named by `--density`.
/// The density a run flies in, and the files it was read from.
pub(super) fn load_density(spec: &str) -> Result<(Box<dyn WaterDensity>, Vec<PathBuf>)> {
    use glidepath::env::density::{DensityProfile, StandardOcean};
    use glidepath::vehicle::seaexplorer::formats::{LogKind, decode_log, log_name, parse_pld1_ctd};
    use glidepath::vehicle::seaexplorer::telemetry::payload_densities;
    if spec == "standard" {
        return Ok((Box::new(StandardOcean), Vec::new()));
    }
    let patterns: Vec<String> = spec.split(',').map(|p| p.trim().to_string()).collect();
    let paths =
        glidepath::env::netcdf::expand_paths(&patterns).map_err(|e| anyhow!("--density: {e}"))?;
    let is_payload = |p: &PathBuf| {
        p.file_name()
            .and_then(|n| n.to_str())
            .and_then(log_name)
            .is_some_and(|n| n.kind == LogKind::Payload)
    };
    if paths.iter().all(is_payload) {
        let mut samples = Vec::new();
        for p in &paths {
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
        let source = match paths.as_slice() {
            [one] => one.display().to_string(),
            many => format!("{} payload logs", many.len()),
        };
        let profile = DensityProfile::from_samples(&samples, &format!("the CTD of {source}"))
            .ok_or_else(|| {
                anyhow!("--density: {source} hold no CTD sample with temperature, conductivity and pressure")
            })?;
        return Ok((Box::new(profile), paths));
    }
    match paths.as_slice() {
        [one] => {
            let origin = one.display().to_string();
            let text = std::fs::read_to_string(one)
                .with_context(|| format!("--density: cannot read {origin}"))?;
            let profile = DensityProfile::read_table(&text, &origin)?;
            Ok((Box::new(profile), paths))
        }
        _ => bail!(
            "--density '{spec}': give `standard`, one profile file (depth_m,density_kg_m3 rows) or SeaExplorer payload logs (*.pld1.*)"
        ),
    }
}

pub(super) fn parse_pair(spec: &str, what: &str) -> Result<(f64, f64)> {
    let mut parts = spec.split(',').map(|p| p.trim().parse::<f64>());
    match (parts.next(), parts.next(), parts.next()) {
        (Some(Ok(a)), Some(Ok(b)), None) if a.is_finite() && b.is_finite() => Ok((a, b)),
        _ => bail!(
            "{what} '{spec}' must be two numbers separated by a comma, e.g. uniform:0.1,-0.05"
        ),
    }
}

/// A shared gridded field behind the `CurrentField` trait.
pub(super) struct SharedField(std::sync::Arc<GridCurrentField>);

impl CurrentField for SharedField {
    fn current_at(
        &self,
        time_s: f64,
        depth_m: f64,
        position: glidepath::geo::GeoPoint,
    ) -> glidepath::env::Current {
        self.0.current_at(time_s, depth_m, position)
    }
    fn depth_levels_m(&self) -> &[f64] {
        self.0.depth_levels_m()
    }
    fn describe(&self) -> String {
        self.0.describe()
    }
}

pub(super) fn plan_points(plan: &MissionPlan) -> Vec<glidepath::geo::GeoPoint> {
    let mut points: Vec<_> = plan.waypoints.iter().map(|w| w.position()).collect();
    points.extend(plan.start);
    points
}

pub(super) fn load_environment(env: &EnvOptions, plan: &MissionPlan) -> Result<LoadedEnvironment> {
    use glidepath::env::netcdf::{Region, bathymetry as nc_bathymetry, currents, expand_paths};
    let mut read_files: Vec<(&'static str, Vec<PathBuf>)> = Vec::new();
    let sea = scenarios::ligurian_sea_for(plan);
    // The synthetic grid covers the first 60 days; a longer mission sees the last day held.
    let days = (plan.limits.max_duration_days.ceil() as usize + 1).min(61);
    let mut notes = Vec::new();
    let mut file_currents = None;
    let points = plan_points(plan);
    // What the data must cover: decided by the library's one coverage rule.
    let plan_box = glidepath::geo::LonLatBox::around(&points);
    // Read a margin around the plan: the glider drifts, and interpolation needs neighbours.
    let read_region = Region::around(&points, 1.0);
    let start_s = plan.start_time.timestamp() as f64;
    let end_s = start_s + plan.limits.max_duration_days * 86_400.0;
    let currents: Box<dyn CurrentField> = match env.currents.as_str() {
        "none" => Box::new(still_water()),
        "ligurian" => Box::new(
            sea.gridded_currents(days)?
                .with_interpolation(env.interpolation),
        ),
        "ligurian-analytic" => Box::new(sea),
        s if s.starts_with("uniform:") => {
            let (e, n) = parse_pair(&s["uniform:".len()..], "uniform current")?;
            Box::new(UniformCurrent::new(e, n))
        }
        files => {
            let patterns: Vec<String> = files
                .split(',')
                .map(|p| p.trim().to_string())
                .filter(|p| !p.is_empty())
                .collect();
            let paths = expand_paths(&patterns)?;
            read_files.push(("currents", paths.clone()));
            let window = currents::Window {
                region: read_region,
                time: Some((start_s - 86_400.0, end_s + 86_400.0)),
            };
            let (field, loaded) = currents::load_currents(
                &paths,
                env.east_var.as_deref(),
                env.north_var.as_deref(),
                window,
            )?;
            let r = &loaded.report;
            // Coverage: the plan's area and start must be inside the data.
            let mut outside = Vec::new();
            if let (Some(p), Some(data)) = (plan_box, r.extent()) {
                if !data.covers(&p) {
                    outside.push(format!("the plan spans {p} but the currents cover {data}"));
                }
            }
            let first = field.time_axis().first();
            let last = field.time_axis().last();
            if r.time_count > 1 && (start_s < first || start_s > last) {
                outside.push(format!(
                    "the plan starts at {} but the currents run from {} to {}",
                    report::rfc3339(start_s),
                    r.time_start,
                    r.time_end
                ));
            }
            if !outside.is_empty() {
                if env.outside == OutsidePolicy::Error {
                    bail!(
                        "{}; use data that covers the plan, or --outside hold to hold the field at its edges",
                        outside.join("; ")
                    );
                }
                notes.extend(
                    outside
                        .into_iter()
                        .map(|o| format!("{o}: field held at its edges (--outside hold)")),
                );
            }
            if r.time_count > 1 && end_s > last {
                notes.push(format!(
                    "the currents end at {}; a mission running longer sees the last field held",
                    r.time_end
                ));
            }
            notes.extend(r.notes.iter().cloned());
            if loaded.missing_cells > 0 {
                notes.push(format!("{} of {} loaded values are missing (land, below the seabed): interpolation uses the valid neighbours", loaded.missing_cells, 2 * loaded.loaded_cells));
            }
            if loaded.implausible_cells > 0 {
                notes.push(format!(
                    "{} values above 50 m/s were taken as fill values",
                    loaded.implausible_cells
                ));
            }
            let shared = std::sync::Arc::new(field.with_interpolation(env.interpolation));
            file_currents = Some(shared.clone());
            Box::new(SharedField(shared))
        }
    };
    let bathymetry: Box<dyn Bathymetry> = match env.bathymetry.as_str() {
        "none" => Box::new(DeepOcean),
        "ligurian" => Box::new(sea),
        s if s.starts_with("flat:") => {
            let depth_m: f64 = s["flat:".len()..]
                .trim()
                .parse()
                .map_err(|_| anyhow!("--bathymetry '{s}': the depth must be a number of metres"))?;
            Box::new(FlatSeabed { depth_m })
        }
        file => {
            let (grid, found) = nc_bathymetry::load_bathymetry(
                Path::new(file),
                env.bathymetry_var.as_deref(),
                read_region,
            )?;
            let report = nc_bathymetry::inspect_bathymetry(Path::new(file), Some(&found.name))?;
            if let (Some(p), Some(data)) = (plan_box, report.extent()) {
                if !data.covers(&p) {
                    bail!("the plan spans {p} but the bathymetry {file} covers {data}");
                }
            }
            read_files.push(("bathymetry", vec![PathBuf::from(file)]));
            Box::new(grid)
        }
    };
    let (density, density_files) = load_density(&env.density)?;
    read_files.push(("density", density_files));
    Ok(LoadedEnvironment {
        currents,
        bathymetry,
        density,
        notes,
        file_currents,
        files: read_files,
    })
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
        if let Some(f) = &env.file_currents {
            if f.fallback_samples() > 0 {
                notes.push(format!(
                    "{} current samples had no valid data around them (land) and used zero current",
                    f.fallback_samples()
                ));
            }
        }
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
