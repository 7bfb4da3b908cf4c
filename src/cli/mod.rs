//! Command-line front end. All I/O and clocks live here; the simulation is the library's.

pub mod alloc;
mod bench;
mod client;
mod fetch;
mod provenance;
mod service;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand};
use glidepath::dive::{StepRecord, TimeStep};
use glidepath::env::analytic::{DeepOcean, FlatSeabed, UniformCurrent, still_water};
use glidepath::env::density::WaterDensity;
use glidepath::env::grid::{GridCurrentField, Interpolation};
use glidepath::env::{Bathymetry, CurrentField, Environment};
use glidepath::mission::{
    MissionPlan, MissionResult, MissionState, PlanFormat, ResolvedPlan, run_mission,
};
use glidepath::report;
use glidepath::scenarios;
use glidepath::vehicle::seaexplorer::{SeaExplorer, SeaExplorerConfig};
use glidepath::vehicle::{GlideDirection, Vehicle, VerticalTarget};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "glidepath", version, about = "Underwater glider mission simulator", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly the built-in Nice → Calvi transect through the synthetic Ligurian Sea (no files needed).
    Demo {
        #[command(flatten)]
        run: RunOptions,
    },
    /// Simulate a mission plan (TOML, JSON, or a SeaExplorer mission file .msn) and write its logs.
    Simulate {
        /// The mission plan file (.toml or .json), or a SeaExplorer mission file (.msn, with
        /// --start).
        plan: PathBuf,
        #[command(flatten)]
        msn: MsnArgs,
        #[command(flatten)]
        run: RunOptions,
    },
    /// Simulate several plans (or, with none, the reference's Table 2 variants) side by side.
    Compare {
        /// Plan files; without any, the SEA041-like plan with sr = 1, sr = 2 and four more sensors.
        plans: Vec<PathBuf>,
        #[command(flatten)]
        env: EnvOptions,
        /// Print one JSON object per plan (its environment, notes and metrics) instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Print the steady-state flight of the vehicle model for a pitch and vertical speed or ballast.
    Flight {
        /// Pitch magnitude, degrees.
        #[arg(long)]
        pitch: f64,
        /// Vertical speed, m/s.
        #[arg(long, conflicts_with = "ballast", required_unless_present = "ballast")]
        vz: Option<f64>,
        /// Ballast, cc (signed: negative dives, positive climbs; the sign picks the direction).
        #[arg(long, allow_hyphen_values = true)]
        ballast: Option<f64>,
        /// Print the solutions as JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Vehicle configuration file (default: the built-in config/seaexplorer.toml).
        #[arg(long)]
        vehicle: Option<PathBuf>,
    },
    /// Fit the SeaExplorer flight model to real navigation logs (*.gli.sub.N, *.gli.raw.N, .gz).
    Calibrate {
        /// Directories of navigation and payload logs, searched with their sub-folders; one or
        /// more missions.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Seconds skipped at both ends of each steady glide.
        #[arg(long, default_value_t = 60.0)]
        edge_s: f64,
        /// Print the fit, its residuals and warnings as one JSON object instead of tables.
        #[arg(long)]
        json: bool,
        /// Vehicle configuration whose coefficients start the fit and are compared.
        #[arg(long)]
        vehicle: Option<PathBuf>,
    },
    /// Ocean data files: inspect them, fetch them.
    Data {
        #[command(subcommand)]
        command: DataCommand,
    },
    /// Run the supervision service (HTTP API; SQLite by default, PostgreSQL by URL).
    Serve {
        /// Configuration file (see config/glidepath.example.toml); GLIDEPATH_… variables
        /// override it.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Address to listen on, e.g. 127.0.0.1:8080 (overrides the configuration).
        #[arg(long)]
        listen: Option<String>,
        /// `sqlite:PATH` or `postgres://…` (overrides the configuration).
        #[arg(long)]
        database_url: Option<String>,
    },
    /// Manage the service's API tokens directly in its database.
    Token {
        #[command(subcommand)]
        command: service::TokenCommand,
    },
    /// Talk to a running service: post surfacings, read forecasts, replay, load-test.
    Client {
        #[command(subcommand)]
        command: client::ClientCommand,
    },
    /// Print (or write) the service's OpenAPI document.
    Openapi {
        /// Write it here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the benchmark scenarios and print one JSON object per line.
    Bench {
        /// Repeats per scenario (the median is reported).
        #[arg(long, default_value_t = 15)]
        repeats: usize,
        /// Only scenarios whose name contains this.
        #[arg(long)]
        filter: Option<String>,
    },
}

#[derive(Subcommand)]
enum DataCommand {
    /// Print what glidepath understands of a NetCDF file: variables, grid, depths, times.
    Inspect {
        /// One file, or several forming one current series (or the two components).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// One JSON object for scripts.
        #[arg(long)]
        json: bool,
    },
    /// Write the built-in SYNTHETIC Ligurian Sea currents as a CF-NetCDF file (MEDSEA-like:
    /// 1/24°, 74 depth levels, daily).
    ExportScenario {
        /// The NetCDF file to write.
        out: PathBuf,
        /// Days covered from 2024-03-01T00:00Z (daily means stamped at noon, from the noon before).
        #[arg(long, default_value_t = 15)]
        days: usize,
    },
    /// Download a dataset over HTTP(S) into a local cache (resumable).
    Fetch {
        /// HTTP(S) address of the file (an OPeNDAP/ERDDAP subset URL, say).
        url: String,
        /// Where to put the file (default: the cache, keyed by URL).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cache directory (default: $GLIDEPATH_CACHE or ~/.cache/glidepath).
        #[arg(long)]
        cache: Option<PathBuf>,
        /// The SHA-256 the file must have (64 hexadecimal digits); a different file is discarded.
        #[arg(long)]
        sha256: Option<String>,
    },
}

#[derive(Args, Clone)]
struct EnvOptions {
    /// Currents: NetCDF file(s) (comma-separated, globs allowed: a time series, or the two
    /// components in separate files), or `ligurian` (synthetic, gridded 1/24° on MEDSEA
    /// levels), `ligurian-analytic`, `uniform:EAST,NORTH` (m/s), `none`.
    #[arg(long, default_value = "ligurian")]
    currents: String,
    /// Name of the eastward component in the current files (found by standard_name otherwise).
    #[arg(long)]
    east_var: Option<String>,
    /// Name of the northward component in the current files.
    #[arg(long)]
    north_var: Option<String>,
    /// Bathymetry: a NetCDF grid (GEBCO, ETOPO, deptho, EMODnet), or `ligurian` (synthetic),
    /// `flat:DEPTH_M`, `none`.
    #[arg(long, default_value = "ligurian")]
    bathymetry: String,
    /// Name of the bathymetry variable (found by standard_name or usual names otherwise).
    #[arg(long)]
    bathymetry_var: Option<String>,
    /// When the plan reaches beyond the current data: `error` (default) or `hold` (the field
    /// is held at its edges and last time, and the run summary says so).
    #[arg(long, default_value = "error")]
    outside: OutsidePolicy,
    /// Interpolation of gridded currents: `linear` or `nearest`.
    #[arg(long, default_value = "linear")]
    interpolation: Interpolation,
    /// Vehicle configuration file (default: the built-in config/seaexplorer.toml).
    #[arg(long)]
    vehicle: Option<PathBuf>,
    /// Water density, which sets how the glider's buoyancy changes with depth: `standard`
    /// (1025 kg/m³ at the surface, compression only), a profile as text (`depth_m,density_kg_m3`
    /// rows, e.g. a CTD cast), or SeaExplorer payload logs (`*.pld1.*`, comma-separated, globs
    /// allowed) whose CTD samples make the profile (TEOS-10).
    #[arg(long, default_value = "standard", value_name = "standard|FILE")]
    density: String,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutsidePolicy {
    Error,
    Hold,
}

/// What a SeaExplorer `.msn` does not hold, for `simulate FILE.msn` (refused with other plans,
/// which say it themselves).
#[derive(Args, Clone, Default)]
#[command(next_help_heading = "SeaExplorer .msn plans")]
struct MsnArgs {
    /// Launch position LAT,LON in degrees, e.g. 43.80,5.84 (required: a .msn has none).
    #[arg(long, value_name = "LAT,LON", allow_hyphen_values = true)]
    start: Option<String>,
    /// Launch time, RFC 3339 (default: now, UTC).
    #[arg(long, value_name = "RFC3339")]
    start_time: Option<String>,
    /// Battery pack of the vehicle configuration (default: its first pack).
    #[arg(long, value_name = "NAME")]
    battery_pack: Option<String>,
    /// Validation distance of every waypoint, m (default 500).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    validation_distance: Option<f64>,
    /// Time at the surface after each dive, s (default: the plan schema's 600 s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    surface_time: Option<f64>,
    /// The glider's payload configuration (seapayload.cfg): its used slots' sensors, costed in
    /// their acquisition zones (default: altimeter and radio only, no sensors).
    #[arg(long, value_name = "FILE")]
    payload_cfg: Option<PathBuf>,
}

impl MsnArgs {
    /// The first `.msn` option given, as its flag.
    fn first_given(&self) -> Option<&'static str> {
        [
            (self.start.is_some(), "--start"),
            (self.start_time.is_some(), "--start-time"),
            (self.battery_pack.is_some(), "--battery-pack"),
            (self.validation_distance.is_some(), "--validation-distance"),
            (self.surface_time.is_some(), "--surface-time"),
            (self.payload_cfg.is_some(), "--payload-cfg"),
        ]
        .into_iter()
        .find_map(|(given, flag)| given.then_some(flag))
    }
}

#[derive(Args, Clone)]
struct RunOptions {
    #[command(flatten)]
    env: EnvOptions,
    /// Directory for steps.csv, result.json and the GeoJSON layers (track, track-points,
    /// surfacings, waypoints, validation-areas).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the plan's time step: `adaptive` or a fixed step in seconds, e.g. `20`.
    #[arg(long)]
    step: Option<String>,
    /// Print the metrics as JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Continue the run whose `result.json` this is, from the state it ended in (after
    /// `--pause-after-dives`, or with a longer plan after its maximum duration).
    #[arg(long, value_name = "RESULT_JSON")]
    resume: Option<PathBuf>,
    /// Stop after this many dives of this run, to `--resume` it later.
    #[arg(long, value_name = "N")]
    pause_after_dives: Option<u32>,
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Demo { run } => {
            // With --json, standard output is the JSON document alone.
            let banner = "glidepath demo: Nice → Calvi through the SYNTHETIC Ligurian Sea scenario";
            if run.json {
                eprintln!("{banner}");
            } else {
                println!("{banner}\n");
            }
            simulate(
                scenarios::nice_calvi(),
                "built-in plan examples/nice-calvi.toml",
                &run,
                &[],
                &[],
            )
        }
        Command::Simulate { plan, msn, run } => {
            let origin = plan.display().to_string();
            let vehicle = load_vehicle(run.env.vehicle.as_deref())?;
            let (read, notes) = read_plan_with(&plan, &msn, &vehicle)?;
            let mut files = vec![("plan", vec![plan.clone()])];
            files.extend(msn.payload_cfg.clone().map(|p| ("payload_cfg", vec![p])));
            simulate(read, &origin, &run, &notes, &files)
        }
        Command::Compare { plans, env, json } => compare(&plans, &env, json),
        Command::Flight {
            pitch,
            vz,
            ballast,
            json,
            vehicle,
        } => flight(pitch, vz, ballast, json, vehicle.as_deref()),
        Command::Calibrate {
            dirs,
            edge_s,
            json,
            vehicle,
        } => calibrate(&dirs, edge_s, json, vehicle.as_deref()),
        Command::Data { command } => data(command),
        Command::Bench { repeats, filter } => bench::run(repeats.max(1), filter.as_deref()),
        Command::Serve {
            config,
            listen,
            database_url,
        } => service::serve(config.as_deref(), listen, database_url),
        Command::Token { command } => service::token(command),
        Command::Client { command } => client::run(command),
        Command::Openapi { out } => service::openapi(out.as_deref()),
    }
}

fn load_vehicle(path: Option<&Path>) -> Result<SeaExplorer> {
    match path {
        None => Ok(SeaExplorer::default_config()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read vehicle configuration {}", p.display()))?;
            Ok(SeaExplorer::new(SeaExplorerConfig::from_toml(
                &text,
                &p.display().to_string(),
            )?))
        }
    }
}

fn is_msn(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("msn"))
}

/// Reads a TOML or JSON plan file. A `.msn` needs a launch position, which only `simulate`
/// takes (`read_plan_with`).
fn read_plan(path: &Path) -> Result<MissionPlan> {
    let origin = path.display().to_string();
    if is_msn(path) {
        bail!(
            "{origin}: a SeaExplorer .msn has no launch position: simulate it with \
             `glidepath simulate {origin} --start LAT,LON`, or write it as a .toml plan"
        );
    }
    let format = PlanFormat::from_path(&origin)
        .ok_or_else(|| anyhow!("{origin}: a plan file must end in .toml, .json or .msn"))?;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read plan {origin}"))?;
    Ok(MissionPlan::parse(&text, format, &origin)?)
}

/// Reads a plan file for `simulate`: TOML and JSON as they are, a SeaExplorer `.msn` converted
/// with the `.msn` options (`--start` is required). Returns the reader's notes (settings not
/// applied, values taken from the options) for the summary.
fn read_plan_with(
    path: &Path,
    msn: &MsnArgs,
    vehicle: &SeaExplorer,
) -> Result<(MissionPlan, Vec<String>)> {
    use glidepath::vehicle::seaexplorer::msn::{MsnError, MsnOptions, read_msn};
    let origin = path.display().to_string();
    if !is_msn(path) {
        if let Some(flag) = msn.first_given() {
            bail!(
                "{flag} is only for SeaExplorer .msn plans: {origin} gives its start, time, pack, \
                 validation distances, surface times and payload profiles itself"
            );
        }
        return Ok((read_plan(path)?, Vec::new()));
    }
    let start = msn.start.as_deref().ok_or_else(|| {
        anyhow!(
            "{origin}: a .msn has no launch position: give --start LAT,LON (degrees, e.g. \
             --start 43.80,5.84)"
        )
    })?;
    let (lat_deg, lon_deg) = {
        let mut parts = start.split(',').map(|p| p.trim().parse::<f64>());
        match (parts.next(), parts.next(), parts.next()) {
            (Some(Ok(lat)), Some(Ok(lon)), None) => (lat, lon),
            _ => bail!("--start '{start}' must be LAT,LON in degrees, e.g. --start 43.80,5.84"),
        }
    };
    let start_time = match msn.start_time.as_deref() {
        Some(t) => chrono::DateTime::parse_from_rfc3339(t)
            .map_err(|e| {
                anyhow!("--start-time '{t}': {e}: use RFC 3339, e.g. 2024-03-01T06:00:00Z")
            })?
            .with_timezone(&chrono::Utc),
        None => chrono::Utc::now(),
    };
    let packs: Vec<&str> = vehicle
        .battery_packs()
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    let battery_pack = match msn.battery_pack.as_deref() {
        Some(p) if packs.contains(&p) => p.to_string(),
        Some(p) => bail!(
            "--battery-pack '{p}': the {} has {}",
            vehicle.model_name(),
            packs.join(", ")
        ),
        None => packs
            .first()
            .ok_or_else(|| {
                anyhow!("the vehicle configuration has no battery pack: give --battery-pack")
            })?
            .to_string(),
    };
    let mut options = MsnOptions::new(
        start_time,
        glidepath::geo::GeoPoint::new(lat_deg, lon_deg),
        battery_pack,
    );
    if let Some(d) = msn.validation_distance {
        options.validation_distance_m = d;
    }
    options.surface_time_s = msn.surface_time;
    let mut payload_notes = Vec::new();
    if let Some(cfg) = &msn.payload_cfg {
        use glidepath::vehicle::seaexplorer::formats::seapayload::read_seapayload;
        let cfg_origin = cfg.display().to_string();
        let text = std::fs::read_to_string(cfg)
            .with_context(|| format!("--payload-cfg: cannot read {cfg_origin}"))?;
        let (profile, notes) = read_seapayload(&text, &cfg_origin)?;
        payload_notes.extend(notes.into_iter().map(|n| format!("{cfg_origin}: {n}")));
        options.payload = Some(profile);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read plan {origin}"))?;
    let read = read_msn(&text, &origin, &options).map_err(|e| match e {
        MsnError::Option {
            option, message, ..
        } => {
            let flag = match option {
                "start" => "--start",
                "validation_distance_m" => "--validation-distance",
                "surface_time_s" => "--surface-time",
                "battery_pack" => "--battery-pack",
                "payload" => "--payload-cfg",
                other => other,
            };
            anyhow!("{flag}: {message}")
        }
        other => anyhow!(other),
    })?;
    // Validation errors of the converted plan point back at the file's line.
    if let Err(e) = read.plan.validate(vehicle, &origin) {
        match (read.source_line(&e.field), &msn.payload_cfg) {
            (Some(line), _) => bail!("{origin}: line {line} ({}): {}", e.field, e.message),
            // The only payload profile is the one read from the payload file.
            (None, Some(cfg)) if e.field.starts_with("payload_profiles") => bail!(
                "{}: {} (in the plan: {})",
                cfg.display(),
                e.message,
                e.field
            ),
            (None, _) => bail!("{e}"),
        }
    }
    let mut notes = read.notes;
    notes.extend(payload_notes);
    Ok((read.plan, notes))
}

/// The environment named on the command line, built for a plan.
struct LoadedEnvironment {
    currents: Box<dyn CurrentField>,
    bathymetry: Box<dyn Bathymetry>,
    density: Box<dyn WaterDensity>,
    /// What the summary should say about the data (surface-only, masked cells, coverage).
    notes: Vec<String>,
    /// The gridded file field, to report its fallback samples after the run.
    file_currents: Option<std::sync::Arc<GridCurrentField>>,
}

impl LoadedEnvironment {
    fn environment(&self) -> Environment<'_> {
        Environment::new(self.currents.as_ref(), self.bathymetry.as_ref())
            .with_density(self.density.as_ref())
    }
}

/// The water density named by `--density`.
fn load_density(spec: &str) -> Result<Box<dyn WaterDensity>> {
    use glidepath::env::density::{DensityProfile, StandardOcean};
    use glidepath::vehicle::seaexplorer::formats::{LogKind, decode_log, log_name, parse_pld1_ctd};
    use glidepath::vehicle::seaexplorer::telemetry::payload_densities;
    if spec == "standard" {
        return Ok(Box::new(StandardOcean));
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
        return Ok(Box::new(profile));
    }
    match paths.as_slice() {
        [one] => {
            let origin = one.display().to_string();
            let text = std::fs::read_to_string(one)
                .with_context(|| format!("--density: cannot read {origin}"))?;
            Ok(Box::new(DensityProfile::read_table(&text, &origin)?))
        }
        _ => bail!(
            "--density '{spec}': give `standard`, one profile file (depth_m,density_kg_m3 rows) or SeaExplorer payload logs (*.pld1.*)"
        ),
    }
}

fn parse_pair(spec: &str, what: &str) -> Result<(f64, f64)> {
    let mut parts = spec.split(',').map(|p| p.trim().parse::<f64>());
    match (parts.next(), parts.next(), parts.next()) {
        (Some(Ok(a)), Some(Ok(b)), None) if a.is_finite() && b.is_finite() => Ok((a, b)),
        _ => bail!(
            "{what} '{spec}' must be two numbers separated by a comma, e.g. uniform:0.1,-0.05"
        ),
    }
}

/// A shared gridded field behind the `CurrentField` trait.
struct SharedField(std::sync::Arc<GridCurrentField>);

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

fn plan_points(plan: &MissionPlan) -> Vec<glidepath::geo::GeoPoint> {
    let mut points: Vec<_> = plan.waypoints.iter().map(|w| w.position()).collect();
    points.extend(plan.start);
    points
}

fn load_environment(env: &EnvOptions, plan: &MissionPlan) -> Result<LoadedEnvironment> {
    use glidepath::env::netcdf::{Region, bathymetry as nc_bathymetry, currents, expand_paths};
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
            Box::new(grid)
        }
    };
    Ok(LoadedEnvironment {
        currents,
        bathymetry,
        density: load_density(&env.density)?,
        notes,
        file_currents,
    })
}

fn parse_step(spec: &str) -> Result<TimeStep> {
    if spec == "adaptive" {
        return Ok(TimeStep::default());
    }
    let step_s: f64 = spec
        .parse()
        .map_err(|_| anyhow!("--step '{spec}': use 'adaptive' or a step in seconds"))?;
    let step = TimeStep::Fixed { step_s };
    step.validate().map_err(|m| anyhow!("--step: {m}"))?;
    Ok(step)
}

/// Simulates a plan and prints (or writes) the results; `plan_notes` are what reading the plan
/// file had to say (a `.msn`'s settings not applied), printed with the summary; `files` are the
/// files read before (the plan, a payload configuration), recorded with the run.
fn simulate(
    mut plan: MissionPlan,
    origin: &str,
    opts: &RunOptions,
    plan_notes: &[String],
    files: &[(&str, Vec<PathBuf>)],
) -> Result<()> {
    if let Some(step) = &opts.step {
        plan.time_step = parse_step(step)?;
    }
    let vehicle = load_vehicle(opts.env.vehicle.as_deref())?;
    let resolved = plan.validate(&vehicle, origin)?;
    let env = load_environment(&opts.env, &plan)?;
    // Waypoints outside the bathymetry are flown as over deep water (the run summary names it).
    glidepath::mission::seabed::check_waypoints_against(
        &resolved,
        env.bathymetry.as_ref(),
        origin,
    )?;
    let provenance = run_provenance(opts, files)?;
    let mut plan_notes = plan_notes.to_vec();
    let start = match &opts.resume {
        None => MissionState::at_launch(&resolved),
        Some(path) => {
            let (state, note) = resumed_state(path, &resolved, &provenance)?;
            plan_notes.extend(note);
            state
        }
    };
    let mut steps: Vec<StepRecord> = Vec::new();
    let started = Instant::now();
    let result = if opts.out.is_some() {
        glidepath::mission::run_mission_cycles(
            &resolved,
            &vehicle,
            env.environment(),
            start,
            &mut steps,
            opts.pause_after_dives,
        )
    } else {
        glidepath::mission::run_mission_cycles(
            &resolved,
            &vehicle,
            env.environment(),
            start,
            &mut glidepath::dive::NoSteps,
            opts.pause_after_dives,
        )
    };
    let compute_ms = started.elapsed().as_secs_f64() * 1e3;
    if opts.json {
        // Standard output is the JSON document alone.
        for note in &plan_notes {
            eprintln!("note: {note}");
        }
        let mut out = report::result_json(&result, Some(compute_ms));
        out["provenance"] = serde_json::to_value(&provenance)?;
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "  vehicle      {} ({})",
            vehicle.model_name(),
            opts.env
                .vehicle
                .as_ref()
                .map_or("built-in config/seaexplorer.toml".into(), |p| p
                    .display()
                    .to_string())
        );
        println!("  currents     {}", env.currents.describe());
        println!("  bathymetry   {}", env.bathymetry.describe());
        println!("  density      {}", env.density.describe());
        for note in &plan_notes {
            println!("  plan note    {note}");
        }
        for note in &env.notes {
            println!("  note         {note}");
        }
        println!(
            "  time step    {}\n",
            match resolved.time_step {
                TimeStep::Fixed { step_s } => format!("fixed {step_s} s"),
                TimeStep::Adaptive { max_step_s } =>
                    format!("adaptive (depth levels, phase ends, turns; at most {max_step_s} s)"),
            }
        );
        print!(
            "{}",
            report::metrics_table(&result.metrics, Some(compute_ms))
        );
        if let Some(f) = &env.file_currents {
            if f.fallback_samples() > 0 {
                println!(
                    "\n  note: {} current samples had no valid data around them (land) and used zero current",
                    f.fallback_samples()
                );
            }
        }
    }
    if let Some(dir) = &opts.out {
        write_outputs(dir, &resolved, &result, &steps, compute_ms, &provenance)?;
        if !opts.json {
            println!(
                "\n  wrote {}, result.json and GeoJSON layers (track, track-points, surfacings, waypoints, validation-areas)",
                dir.join("steps.csv").display()
            );
        }
    }
    Ok(())
}

fn write_outputs(
    dir: &Path,
    plan: &ResolvedPlan,
    result: &MissionResult,
    steps: &[StepRecord],
    compute_ms: f64,
    provenance: &provenance::Provenance,
) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    let write = |name: &str, bytes: Vec<u8>| -> Result<()> {
        // Write beside the target and rename, so a crash never leaves a half-written file.
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(())
    };
    let mut csv = Vec::new();
    report::steps_csv(plan, steps, &mut csv)?;
    write("steps.csv", csv)?;
    let mut result_json = report::result_json(result, Some(compute_ms));
    result_json["provenance"] = serde_json::to_value(provenance)?;
    write("result.json", serde_json::to_vec_pretty(&result_json)?)?;
    for layer in report::mission_layers(plan, result, steps) {
        write(
            &format!("{}.geojson", layer.name),
            layer.features.to_string().into_bytes(),
        )?;
    }
    Ok(())
}

fn compare(paths: &[PathBuf], env_opts: &EnvOptions, json: bool) -> Result<()> {
    let plans: Vec<(String, MissionPlan, String)> = if paths.is_empty() {
        scenarios::sea041_variants()
            .into_iter()
            .map(|(l, p)| (l, p, "built-in plan examples/sea041.toml".to_string()))
            .collect()
    } else {
        paths
            .iter()
            .map(|p| {
                Ok((
                    p.file_stem()
                        .map_or("plan".into(), |s| s.to_string_lossy().into_owned()),
                    read_plan(p)?,
                    p.display().to_string(),
                ))
            })
            .collect::<Result<_>>()?
    };
    let vehicle = load_vehicle(env_opts.vehicle.as_deref())?;
    let mut results = Vec::new();
    for (label, plan, origin) in &plans {
        let resolved = plan.validate(&vehicle, origin)?;
        let env = load_environment(env_opts, plan)?;
        // Waypoints outside the bathymetry are flown as over deep water (the run summary names it).
        glidepath::mission::seabed::check_waypoints_against(
            &resolved,
            env.bathymetry.as_ref(),
            origin,
        )?;
        let r = run_mission(
            &resolved,
            &vehicle,
            env.environment(),
            MissionState::at_launch(&resolved),
            &mut glidepath::dive::NoSteps,
        );
        let described = DescribedEnvironment::of(&env);
        results.push((label.clone(), resolved, r, described));
    }
    if json {
        for (label, _, r, e) in &results {
            println!(
                "{}",
                serde_json::json!({
                    "scenario": label,
                    "environment": {
                        "currents": e.currents, "bathymetry": e.bathymetry, "density": e.density,
                    },
                    "notes": e.notes,
                    "metrics": r.metrics,
                })
            );
        }
    } else {
        // The environment once when every variant flew the same one, else per variant: a
        // comparison is only as good as the water it was flown in.
        let same = results.windows(2).all(|w| w[0].3.lines() == w[1].3.lines());
        for (label, _, _, e) in &results {
            if !same {
                println!("  {label}");
            }
            for (key, value) in e.lines() {
                println!("  {key:<12} {value}");
            }
            if same {
                break;
            }
        }
        for (label, _, _, e) in &results {
            for note in &e.notes {
                println!("  note         {label}: {note}");
            }
        }
        println!();
        let cols: Vec<_> = results
            .iter()
            .map(|(l, p, r, _)| (l.clone(), p, &r.metrics))
            .collect();
        print!("{}", report::comparison_table(&cols));
    }
    Ok(())
}

/// What a run flew through, as the summaries print it.
struct DescribedEnvironment {
    currents: String,
    bathymetry: String,
    density: String,
    notes: Vec<String>,
}

impl DescribedEnvironment {
    /// Call after the run: the notes include the current samples that fell back to zero.
    fn of(env: &LoadedEnvironment) -> Self {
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

    fn lines(&self) -> [(&'static str, &str); 3] {
        [
            ("currents", self.currents.as_str()),
            ("bathymetry", self.bathymetry.as_str()),
            ("density", self.density.as_str()),
        ]
    }
}

fn flight(
    pitch: f64,
    vz: Option<f64>,
    ballast: Option<f64>,
    json: bool,
    vehicle_path: Option<&Path>,
) -> Result<()> {
    let vehicle = load_vehicle(vehicle_path)?;
    let solutions = match (vz, ballast) {
        (Some(mps), None) => [GlideDirection::Descent, GlideDirection::Ascent]
            .into_iter()
            .map(|d| vehicle.steady_flight(pitch, d, VerticalTarget::VerticalSpeed { mps }))
            .collect::<Vec<_>>(),
        (None, Some(cc)) => {
            let d = if cc < 0.0 {
                GlideDirection::Descent
            } else {
                GlideDirection::Ascent
            };
            vec![vehicle.steady_flight(pitch, d, VerticalTarget::Ballast { cc })]
        }
        _ => bail!("give either --vz or --ballast"),
    };
    let solutions: Vec<_> = match solutions.into_iter().collect::<Result<_, _>>() {
        Ok(s) => s,
        Err(e) => return Err(with_reachable_speed(e, &vehicle, pitch)),
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&solutions)?);
        return Ok(());
    }
    println!(
        "  {:<8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "", "pitch", "AoA", "glide", "speed", "u", "w", "ballast"
    );
    println!(
        "  {:<8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "", "deg", "deg", "deg", "m/s", "m/s", "m/s", "cc"
    );
    for s in &solutions {
        println!(
            "  {:<8} {:>7.2} {:>7.2} {:>7.2} {:>8.3} {:>8.3} {:>8.3} {:>+8.0}",
            format!("{:?}", s.direction).to_lowercase(),
            s.pitch_deg,
            s.angle_of_attack_deg,
            s.glide_angle_deg,
            s.speed_mps,
            s.horizontal_speed_mps,
            s.vertical_speed_mps,
            s.ballast_cc
        );
    }
    Ok(())
}

/// Every file the run reads, hashed: those read before (`files`), the vehicle, and the data.
fn run_provenance(
    opts: &RunOptions,
    files: &[(&str, Vec<PathBuf>)],
) -> Result<provenance::Provenance> {
    use provenance::data_files;
    let mut data: Vec<(&str, Vec<PathBuf>)> = files
        .iter()
        .filter(|(role, _)| *role != "plan")
        .cloned()
        .collect();
    let e = &opts.env;
    data.push((
        "currents",
        data_files(
            &e.currents,
            &["ligurian", "ligurian-analytic", "none", "uniform:"],
        ),
    ));
    data.push((
        "bathymetry",
        data_files(&e.bathymetry, &["ligurian", "none", "flat:"]),
    ));
    data.push(("density", data_files(&e.density, &["standard"])));
    if let Some(p) = &opts.resume {
        data.push(("resumed_from", vec![p.clone()]));
    }
    let plan = files
        .iter()
        .find(|(role, _)| *role == "plan")
        .and_then(|(_, p)| p.first());
    provenance::Provenance::new(plan.map(PathBuf::as_path), e.vehicle.as_deref(), &data)
}

/// The state a `result.json` ended in, to continue from; and a note when this run's plan is not
/// the file that run read.
fn resumed_state(
    path: &Path,
    plan: &ResolvedPlan,
    provenance: &provenance::Provenance,
) -> Result<(MissionState, Option<String>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--resume: cannot read {}", path.display()))?;
    let saved: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("--resume: {} is not JSON", path.display()))?;
    let state: MissionState = serde_json::from_value(saved["final_state"].clone())
        .with_context(|| {
            format!(
                "--resume: {} holds no mission state (`final_state`): is it a result.json of glidepath simulate?",
                path.display()
            )
        })?;
    if state.segment >= plan.segments.len() {
        bail!(
            "--resume: the run in {} flew the whole plan ({} segments): nothing is left to fly",
            path.display(),
            plan.segments.len()
        );
    }
    let before: Option<provenance::Provenance> =
        serde_json::from_value(saved["provenance"].clone()).ok();
    let note = match (
        before.as_ref().and_then(|p| p.plan_sha256()),
        provenance.plan_sha256(),
    ) {
        (Some(a), Some(b)) if a == b => None,
        (Some(a), Some(b)) => Some(format!(
            "resumed with another plan file than the run in {} read (sha256 {} then, {} now)",
            path.display(),
            &a[..12],
            &b[..12]
        )),
        _ => Some(format!(
            "resumed from {}, whose plan file is not recorded or not a file",
            path.display()
        )),
    };
    Ok((state, note))
}

/// A vertical speed beyond the buoyancy engine, with the speed the full engine gives at that
/// pitch: what the user can ask for instead.
fn with_reachable_speed(
    e: glidepath::vehicle::FlightError,
    vehicle: &dyn Vehicle,
    pitch: f64,
) -> anyhow::Error {
    let glidepath::vehicle::FlightError::BallastLimit {
        direction,
        limit_cc,
        ..
    } = &e
    else {
        return e.into();
    };
    let full_cc = -direction.depth_sign() * limit_cc;
    match vehicle.steady_flight(pitch, *direction, VerticalTarget::Ballast { cc: full_cc }) {
        Ok(s) => anyhow!(
            "{e}; at {pitch}° the full {full_cc:+.0} cc gives {:.3} m/s: ask for at most that, or change the pitch",
            // Rounded down, so that the speed printed is one the engine reaches.
            (s.vertical_speed_mps * 1e3).floor() / 1e3
        ),
        Err(_) => e.into(),
    }
}

fn calibrate(dirs: &[PathBuf], edge_s: f64, json: bool, vehicle_path: Option<&Path>) -> Result<()> {
    use glidepath::vehicle::FlightModel;
    use glidepath::vehicle::seaexplorer::Hydrodynamics;
    use glidepath::vehicle::seaexplorer::calibration::{
        CalibrationRow, CycleLog, Plausibility, WindowOptions, calibration_windows, evaluate,
        fit_with,
    };
    use glidepath::vehicle::seaexplorer::formats::{LogRate, NavRecord};
    let vehicle = load_vehicle(vehicle_path)?;
    let Hydrodynamics::SteadyGlide(configured) = vehicle.config().hydrodynamics.clone() else {
        bail!("calibration fits the steady-glide model; the vehicle configuration uses a table");
    };
    let hull = &vehicle.config().vehicle;
    let plausibility = Plausibility::for_hull(hull.hull_length_m, hull.hull_diameter_m);
    let opts = WindowOptions {
        edge_s,
        ..WindowOptions::default()
    };
    let set = glidepath::io::read_seaexplorer_logs_in(dirs)?;
    let logs = &set.logs;
    let cycle_logs: Vec<CycleLog> = logs
        .iter()
        .map(|l| CycleLog {
            mission: &l.mission,
            cycle: l.cycle,
            records: &l.records,
            ctd: &l.ctd,
        })
        .collect();
    let segments = calibration_windows(&cycle_logs, &opts);
    let cycles: Vec<(&str, u32, &[NavRecord])> = logs
        .iter()
        .map(|l| (l.mission.as_str(), l.cycle, l.records.as_slice()))
        .collect();
    let fixes = glidepath::vehicle::seaexplorer::calibration::fix_to_fix_speeds(&cycles);
    let c = fit_with(&configured, &segments, &plausibility)?;
    // The shipped coefficients with the fitted buoyancy terms, on the windows the fit used:
    // how well the configuration matches.
    let used: Vec<_> = c.rows.iter().map(|r| r.segment.clone()).collect();
    let shipped = evaluate(&configured, &c.buoyancy, &used);
    let rms_percent = |rows: &[CalibrationRow]| {
        let e: Vec<f64> = rows
            .iter()
            .map(|r| {
                r.modelled_vertical_speed_mps.map_or(1.0, |w| {
                    (w - r.segment.vertical_speed_mps) / r.segment.vertical_speed_mps
                })
            })
            .collect();
        100.0 * (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt()
    };
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "fit": c,
                "configured_rms_error_percent": rms_percent(&shipped),
                "fix_to_fix": fixes,
                "duplicates": set.duplicates,
                "unpaired_payloads": set.unpaired_payloads,
            }))?
        );
        return Ok(());
    }
    let raw = logs.iter().filter(|l| l.rate == LogRate::Raw).count();
    println!(
        "  {} navigation files ({} raw, {} sub; {} with CTD) from {} director{}",
        logs.len(),
        raw,
        logs.len() - raw,
        logs.iter().filter(|l| !l.ctd.is_empty()).count(),
        dirs.len(),
        if dirs.len() == 1 { "y" } else { "ies" }
    );
    for d in &set.duplicates {
        println!("  note: {d}");
    }
    for p in &set.unpaired_payloads {
        println!(
            "  note: {} has no navigation file of its cycle: not read",
            p.display()
        );
    }
    println!(
        "  {} steady-glide windows of up to {:.0} s\n",
        segments.len(),
        opts.window_s
    );
    if c.warnings.is_empty() {
        println!("  plausibility: no warnings\n");
    } else {
        for w in &c.warnings {
            println!("  WARNING: {w}");
        }
        println!();
    }
    println!(
        "  {:<10} {:<8} {:>4} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "mission", "phase", "n", "pitch", "ballast", "w log", "w model", "u model", "AoA"
    );
    println!(
        "  {:<10} {:<8} {:>4} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "", "", "", "deg", "cc", "m/s", "m/s", "m/s", "deg"
    );
    let mut groups: Vec<(String, String)> = c
        .rows
        .iter()
        .map(|r| {
            (
                r.segment.mission.clone(),
                format!("{:?}", r.segment.direction).to_lowercase(),
            )
        })
        .collect();
    groups.sort();
    groups.dedup();
    for (mission, phase) in &groups {
        let rows: Vec<_> = c
            .rows
            .iter()
            .filter(|r| {
                &r.segment.mission == mission
                    && &format!("{:?}", r.segment.direction).to_lowercase() == phase
            })
            .collect();
        let mean = |f: &dyn Fn(&CalibrationRow) -> Option<f64>| {
            let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        println!(
            "  {:<10} {:<8} {:>4} {:>6.1} {:>+8.0} {:>8.3} {:>8.3} {:>8.3} {:>8.2}",
            mission,
            phase,
            rows.len(),
            mean(&|r| Some(r.segment.pitch_deg)),
            mean(&|r| Some(r.segment.ballast_cc)),
            mean(&|r| Some(r.segment.vertical_speed_mps)),
            mean(&|r| r.modelled_vertical_speed_mps),
            mean(&|r| r.modelled_horizontal_speed_mps),
            mean(&|r| r.modelled_angle_of_attack_deg)
        );
    }
    let m = &c.model;
    println!(
        "\n  fitted: C_D0 = {:.4}, lift slope = {:.3} /rad (C_D1 held at {:.3}, S = {} m², ρ = {} kg/m³)",
        m.drag_coefficient_0,
        m.lift_slope_per_rad,
        m.drag_coefficient_1_per_rad2,
        m.reference_area_m2,
        m.water_density_kg_m3
    );
    for (mission, trim) in &c.buoyancy.trims_cc {
        println!("  trim {mission}: {trim:+.1} cc");
    }
    if let Some(k) = c.buoyancy.density_cc_per_kg_m3 {
        println!("  density term: {k:.2} cc per kg/m³ of in-situ density above 1025 (CTD)");
    }
    let depth_term_name = |mission: &str| {
        if mission == "*" {
            "(missions with CTD)".to_string()
        } else {
            mission.to_string()
        }
    };
    for (mission, cz) in &c.buoyancy.depth_cc_per_m {
        println!("  depth term {}: {cz:+.3} cc/m", depth_term_name(mission));
    }
    println!(
        "  depth-rate error: rms {:.2} % ({:.4} m/s), max {:.1} % ({} iterations)",
        c.rms_error_percent, c.rms_error_mps, c.max_error_percent, c.iterations
    );
    let sup = &c.support;
    println!("\n  support (windows behind each fitted term):");
    println!("    C_D0 and lift slope: {}", sup.drag_and_lift_windows);
    for (mission, n) in &sup.trim_windows {
        println!("    trim {mission}: {n}");
    }
    if sup.density_term_fitted {
        println!(
            "    density term: {} ({} with a CTD sample of their own, {} from their mission's CTD profile)",
            sup.density_from_ctd_windows + sup.density_from_profile_windows,
            sup.density_from_ctd_windows,
            sup.density_from_profile_windows
        );
    } else {
        println!(
            "    density term: not fitted ({} of {} windows have a CTD sample)",
            sup.ctd_windows, sup.windows
        );
    }
    for (mission, n) in &sup.depth_term_windows {
        println!("    depth term {}: {n}", depth_term_name(mission));
    }
    if sup.excluded_windows > 0 {
        println!(
            "    left out: {} (no CTD sample, beyond their mission's profile)",
            sup.excluded_windows
        );
    }
    let mut at20 = *m;
    at20.trim_cc = 0.0;
    at20.ballast_limit_cc = f64::INFINITY;
    if let Ok(s) = at20.solve(
        20.0,
        GlideDirection::Descent,
        VerticalTarget::VerticalSpeed { mps: 0.2 },
    ) {
        println!(
            "\n  at 20° and 0.20 m/s: AoA {:.2}°, glide {:.2}°, u {:.3} m/s, net buoyancy {:.0} cc",
            s.angle_of_attack_deg, s.glide_angle_deg, s.horizontal_speed_mps, -s.ballast_cc
        );
    }
    // Horizontal speed: the logs measure it only over ground, fix to fix (current included).
    println!("\n  speed over ground, GPS fix to fix (the through-water speed plus the current):");
    for f in &fixes {
        let u: Vec<(f64, f64)> = c
            .rows
            .iter()
            .filter(|r| r.segment.mission == f.mission && r.segment.cycle == f.cycle)
            .filter_map(|r| {
                r.modelled_horizontal_speed_mps
                    .map(|u| (u, r.segment.duration_s))
            })
            .collect();
        let total: f64 = u.iter().map(|(_, d)| d).sum();
        let mean_u = u.iter().map(|(u, d)| u * d).sum::<f64>() / total.max(1e-9);
        println!(
            "  {:<10} dive {:>3}: {:>6.2} km in {:>5.2} h towards {:>3.0}°: {:.3} m/s over ground; model {:.3} m/s through water in steady glide",
            f.mission,
            f.cycle,
            f.distance_m / 1e3,
            f.elapsed_s / 3600.0,
            f.bearing_deg,
            f.speed_over_ground_mps,
            mean_u
        );
    }
    println!(
        "  configured model (C_D0 = {:.4}, lift slope = {:.3}) with the fitted buoyancy terms: rms {:.2} %",
        configured.drag_coefficient_0,
        configured.lift_slope_per_rad,
        rms_percent(&shipped)
    );
    Ok(())
}

fn data(command: DataCommand) -> Result<()> {
    match command {
        DataCommand::Inspect { files, json } => {
            use glidepath::env::netcdf::{Inspection, currents, inspect};
            let inspection = if files.len() == 1 {
                inspect(&files[0])?
            } else {
                Inspection::Currents(Box::new(currents::inspect_currents(&files, None, None)?))
            };
            if json {
                println!("{}", serde_json::to_string_pretty(&inspection)?);
            } else {
                print!("{}", inspection_text(&inspection));
            }
            Ok(())
        }
        DataCommand::ExportScenario { out, days } => {
            if days == 0 || days > 400 {
                bail!("--days must be 1 to 400");
            }
            let plan = scenarios::sea041();
            let scenario = scenarios::ligurian_sea_for(&plan);
            // Daily means stamped at noon, from the noon before the first day: a plan starting at
            // any hour of 2024-03-01 is covered from its first step, and `--days N` covers N days.
            let noon_before_s = scenario.epoch_s - 43_200.0;
            let field = scenario.gridded_currents_from(noon_before_s, days + 1)?;
            glidepath::env::netcdf::export::write_currents(
                &field,
                &out,
                "SYNTHETIC Ligurian Sea scenario of glidepath (not a forecast)",
            )?;
            println!("{}", out.display());
            Ok(())
        }
        DataCommand::Fetch {
            url,
            out,
            cache,
            sha256,
        } => fetch::fetch(&url, out.as_deref(), cache.as_deref(), sha256.as_deref()),
    }
}

/// The file's fill markers as a reader of the file would write them (`9.97e36`, not Rust's debug
/// form of an option).
fn fill_text(fill_value: Option<f64>, missing_value: Option<f64>) -> String {
    let number = |v: f64| {
        if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
            format!("{v:.3e}")
        } else {
            format!("{v}")
        }
    };
    let marks: Vec<String> = [("_FillValue", fill_value), ("missing_value", missing_value)]
        .into_iter()
        .filter_map(|(name, v)| v.map(|v| format!("{name} {}", number(v))))
        .collect();
    if marks.is_empty() {
        "no _FillValue or missing_value; NaN is masked, never reaches the glider".into()
    } else {
        format!("{}: masked, never reaches the glider", marks.join(", "))
    }
}

fn inspection_text(i: &glidepath::env::netcdf::Inspection) -> String {
    use glidepath::env::netcdf::Inspection;
    let mut rows: Vec<(String, String)> = Vec::new();
    let step = |s: Option<f64>| s.map_or("irregular".to_string(), |s| format!("{s:.5}°"));
    match i {
        Inspection::Currents(r) => {
            rows.push(("kind".into(), "currents".into()));
            rows.push(("files".into(), r.files.join(", ")));
            rows.push((
                "eastward".into(),
                format!("{} ({})", r.east.name, r.east.found_by),
            ));
            rows.push((
                "northward".into(),
                format!("{} ({})", r.north.name, r.north.found_by),
            ));
            rows.push(("dimensions".into(), r.dimensions.join(", ")));
            rows.push((
                "longitude".into(),
                format!(
                    "{:.4}..{:.4} °E, {} values, step {}{}",
                    r.lon_min,
                    r.lon_max,
                    r.lon_count,
                    step(r.lon_step_deg),
                    if r.lon_0_360 { " (stored 0..360)" } else { "" }
                ),
            ));
            rows.push((
                "latitude".into(),
                format!(
                    "{:.4}..{:.4} °N, {} values, step {}{}",
                    r.lat_min,
                    r.lat_max,
                    r.lat_count,
                    step(r.lat_step_deg),
                    if r.lat_descending {
                        " (stored north to south)"
                    } else {
                        ""
                    }
                ),
            ));
            rows.push((
                "depth levels".into(),
                if r.surface_only {
                    "none: surface-only, applied at every depth".into()
                } else {
                    format!(
                        "{} from {:.3} to {:.3} m",
                        r.depth_levels_m.len(),
                        r.depth_levels_m[0],
                        r.depth_levels_m[r.depth_levels_m.len() - 1]
                    )
                },
            ));
            rows.push((
                "time".into(),
                format!(
                    "{} to {}, {} times, step {}",
                    r.time_start,
                    r.time_end,
                    r.time_count,
                    r.time_step_s
                        .map_or("irregular".into(), |s| format!("{s} s"))
                ),
            ));
            rows.push((
                "time units".into(),
                format!("{} ({})", r.time_units, r.calendar),
            ));
            rows.push((
                "packing".into(),
                r.packing.clone().unwrap_or_else(|| "none".into()),
            ));
            rows.push(("fill".into(), fill_text(r.fill_value, r.missing_value)));
            for n in &r.notes {
                rows.push(("note".into(), n.clone()));
            }
            rows.push((
                "simulation".into(),
                "usable: --currents with these files".into(),
            ));
        }
        Inspection::Bathymetry(r) => {
            rows.push(("kind".into(), "bathymetry".into()));
            rows.push(("file".into(), r.file.clone()));
            rows.push((
                "variable".into(),
                format!(
                    "{} ({}, {}, × {} to metres)",
                    r.variable.name,
                    r.variable.found_by,
                    match r.variable.sign {
                        glidepath::env::netcdf::bathymetry::Sign::PositiveUp =>
                            "elevation, negative below sea level",
                        glidepath::env::netcdf::bathymetry::Sign::PositiveDown =>
                            "depth, positive below sea level",
                    },
                    r.variable.to_metres
                ),
            ));
            rows.push((
                "longitude".into(),
                format!(
                    "{:.4}..{:.4} °E, {} values, step {}",
                    r.lon_min,
                    r.lon_max,
                    r.lon_count,
                    step(r.lon_step_deg)
                ),
            ));
            rows.push((
                "latitude".into(),
                format!(
                    "{:.4}..{:.4} °N, {} values, step {}",
                    r.lat_min,
                    r.lat_max,
                    r.lat_count,
                    step(r.lat_step_deg)
                ),
            ));
            rows.push(("registration".into(), r.registration.clone()));
            rows.push((
                "sea floor".into(),
                format!(
                    "{:.0} to {:.0} m deep ({} land cells, {} missing)",
                    r.depth_min_m, r.depth_max_m, r.land_cells, r.missing_cells
                ),
            ));
            rows.push((
                "packing".into(),
                r.packing.clone().unwrap_or_else(|| "none".into()),
            ));
            rows.push((
                "simulation".into(),
                "usable: --bathymetry with this file".into(),
            ));
        }
    }
    report::two_columns(&rows)
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::CommandFactory;

    /// Every subcommand and every option of every subcommand, with the path to it.
    fn options(cmd: &clap::Command, path: &str, out: &mut Vec<(String, clap::Arg)>) {
        for arg in cmd.get_arguments() {
            out.push((path.to_string(), arg.clone()));
        }
        for sub in cmd.get_subcommands() {
            options(sub, &format!("{path} {}", sub.get_name()), out);
        }
    }

    #[test]
    fn every_command_and_option_says_what_it_does() {
        let cmd = Cli::command();
        let mut args = Vec::new();
        options(&cmd, "glidepath", &mut args);
        assert!(args.len() > 50, "only {} options found", args.len());
        let silent: Vec<String> = args
            .iter()
            .filter(|(_, a)| !matches!(a.get_id().as_str(), "help" | "version"))
            .filter(|(_, a)| a.get_help().is_none_or(|h| h.to_string().trim().is_empty()))
            .map(|(path, a)| format!("{path} --{}", a.get_id()))
            .collect();
        assert!(silent.is_empty(), "options without help: {silent:?}");
        fn commands(cmd: &clap::Command, path: &str, out: &mut Vec<String>) {
            for sub in cmd.get_subcommands() {
                let here = format!("{path} {}", sub.get_name());
                if sub.get_about().is_none() && sub.get_name() != "help" {
                    out.push(here.clone());
                }
                commands(sub, &here, out);
            }
        }
        let mut quiet = Vec::new();
        commands(&cmd, "glidepath", &mut quiet);
        assert!(quiet.is_empty(), "commands without help: {quiet:?}");
    }
}
