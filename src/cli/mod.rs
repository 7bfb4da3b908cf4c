//! Command-line front end: the arguments (this file) and one module per command. All I/O and
//! clocks live here; the simulation is the library's. The children share this module's imports
//! (`use super::*`).

pub mod alloc;
mod bench;
mod bench_planning;
mod calibrate;
mod client;
mod compare;
mod data;
mod ensemble;
mod environment;
mod fetch;
mod flight;
mod plan;
mod plans;
mod provenance;
mod reports;
mod service;
mod simulate;
mod subset;

use calibrate::calibrate;
use compare::compare;
use data::data;
use environment::*;
use flight::flight;
use plans::*;
use reports::*;
use simulate::*;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand};
use glidepath::dive::{StepRecord, TimeStep};
use glidepath::env::grid::Interpolation;
use glidepath::env::spec::OutsidePolicy;
use glidepath::mission::scenarios;
use glidepath::mission::{
    MissionPlan, MissionResult, MissionState, PlanFormat, ResolvedPlan, run_mission,
};
use glidepath::report;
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
        /// Also write the variants side by side as an HTML report to this file.
        #[arg(long, value_name = "FILE")]
        report: Option<PathBuf>,
    },
    /// Write the HTML report of a run from the folder `simulate --out` wrote.
    Report {
        /// The run's output folder (steps.csv, result.json, report-context.json).
        dir: PathBuf,
        /// The HTML file to write (default: report.html in the folder).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// The dive drawn in 2-D and 3-D (default: the worst, closest to the seabed).
        #[arg(long, value_name = "N")]
        dive: Option<u32>,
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
    /// Which plan is best: adjacency matrices flown with the simulator, coverage tours,
    /// time-dependent routes and fleet tours, each answer a plan flown to confirm it.
    Plan {
        #[command(subcommand)]
        command: plan::PlanCommand,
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
    /// Download a dataset over HTTP(S) into a local cache (resumable), or with --plan the part
    /// of a remote ERDDAP or OPeNDAP dataset a mission needs.
    Fetch {
        /// HTTP(S) address of the file (an OPeNDAP/ERDDAP subset URL, say); or give --plan and
        /// --dataset instead.
        #[arg(required_unless_present = "plan", conflicts_with = "plan")]
        url: Option<String>,
        /// A mission plan (.toml, .json): fetch the part of --dataset it needs, around its
        /// points, from the surface to its deepest dive, a day either side of its time window.
        #[arg(long, requires = "dataset")]
        plan: Option<PathBuf>,
        /// The remote dataset to subset for --plan: an ERDDAP griddap address
        /// (https://…/erddap/griddap/ID) or an OPeNDAP one (Hyrax: https://…/opendap/…/file.nc).
        #[arg(long, requires = "plan")]
        dataset: Option<String>,
        /// The dataset's protocol (default: erddap for a /griddap/ address, otherwise opendap).
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(
            glidepath::env::subset::Protocol::NAMES
        ), requires = "plan")]
        protocol: Option<String>,
        /// Variables to fetch, comma-separated (default: the current components found in the
        /// dataset by standard_name or name).
        #[arg(long, value_delimiter = ',', requires = "plan")]
        vars: Vec<String>,
        /// Degrees added on every side of the plan's points.
        #[arg(long, default_value_t = 0.5, value_name = "DEG")]
        margin_deg: f64,
        /// Days from the plan's start to cover (default: its max_duration_days), with a day
        /// added on either side.
        #[arg(long, value_name = "N", requires = "plan")]
        days: Option<f64>,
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
    #[arg(long, default_value = "error", value_parser = outside_policy_parser())]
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

/// `--outside` takes the library's policy names, listed in the help and in clap's errors.
fn outside_policy_parser() -> impl clap::builder::TypedValueParser<Value = OutsidePolicy> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(OutsidePolicy::NAMES)
        .map(|name| name.parse().expect("one of OutsidePolicy::NAMES"))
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
    #[command(flatten)]
    ensemble: ensemble::EnsembleOptions,
    /// Also write the run's HTML report (map, plots, dives, tables) to this file.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// The dive the report draws in 2-D and 3-D (default: the worst, closest to the seabed).
    #[arg(long, value_name = "N")]
    dive: Option<u32>,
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
        Command::Compare {
            plans,
            env,
            json,
            report,
        } => compare(&plans, &env, json, report.as_deref()),
        Command::Report { dir, out, dive } => report_from_folder(&dir, out.as_deref(), dive),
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
        Command::Plan { command } => plan::run(command),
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
