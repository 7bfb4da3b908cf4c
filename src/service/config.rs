//! Service configuration: built-in defaults, then a TOML file, then `GLIDEPATH_…` environment
//! variables, then command-line flags (each layer overrides the one before).

use figment::Figment;
use figment::providers::{Env, Format, Serialized, Toml};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Everything `glidepath serve` can be told; `config/glidepath.example.toml` documents it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServiceConfig {
    /// Address to listen on (`127.0.0.1:0` picks a free port).
    pub listen: String,
    /// `sqlite:PATH` (created on first start) or `postgres://user@host/db`.
    pub database_url: String,
    /// Largest request body accepted, bytes.
    pub max_body_bytes: usize,
    /// Largest telemetry file accepted, bytes (full-rate payload logs reach megabytes).
    pub max_telemetry_bytes: usize,
    /// A request still running after this long is answered 503, s.
    pub request_timeout_s: f64,
    /// A connection that has not sent a request's whole header this long after it began is
    /// closed (slow-loris), s.
    pub header_read_timeout_s: f64,
    /// A connection with no request in flight (a new one that sends nothing, or a kept-alive
    /// one between requests) is closed after this long, s.
    pub idle_timeout_s: f64,
    /// Connections open at once (0: derived from the file-descriptor limit). At the bound the
    /// longest-idle connection is closed to make room; busy ones are never closed.
    pub max_connections: usize,
    /// Backlog of the listening socket (0: the system's, `/proc/sys/net/core/somaxconn`).
    pub listen_backlog: u32,
    /// How often idle servers look for queued jobs, s.
    pub job_poll_interval_s: f64,
    /// Replan every active mission this often (0: only when a new dataset arrives), s.
    pub replan_interval_s: f64,
    /// A running job (or planning block) whose server has not finished it in this long is
    /// queued again, s.
    pub job_timeout_s: f64,
    /// A fix implying a faster ground speed since the previous one is flagged, m/s.
    pub max_ground_speed_mps: f64,
    /// Where downloaded datasets are kept.
    pub data_dir: PathBuf,
    /// `text` or `json` log lines.
    pub log_format: String,
    /// Log filter (`info`, `glidepath=debug,tower_http=info`, …); `RUST_LOG` overrides it.
    pub log_level: String,
    /// Worker threads for forecasts (0: one per core). Forecasts no glider waits for (all but
    /// surfacings) use one fewer, so that a surfacing always finds a thread.
    pub forecast_threads: usize,
    /// Steps one forecast or simulation may take; a plan that needs more is refused (422).
    pub max_forecast_steps: u64,
    /// Run queued jobs, planning blocks and the periodic replan on this server (`false`: an
    /// API-only server).
    pub run_jobs: bool,
    /// Spread of the consumption factor before any battery reading (the factor starts at 1).
    pub consumption_factor_sigma: f64,
    /// Spread of the charge at launch, percent of the pack.
    pub initial_charge_sigma_percent: f64,
    /// Spread of the current field's mean error, m/s.
    pub current_mean_sigma_mps: f64,
    /// Expected strength of each tidal constituent (M2, K1), m/s.
    pub tide_sigma_mps: f64,
    /// Noise of one cycle's current estimate, m/s.
    pub current_noise_mps: f64,
    /// How long an old cycle's current keeps its weight (falls by e), h.
    pub current_memory_h: f64,
    /// Spread of the glider's trim before its dives are seen, cc.
    pub trim_sigma_cc: f64,
    /// Members of the ensemble computed after every surfacing's forecast (0: none).
    pub ensemble_members: usize,

    // Where datasets may come from (issue 9): registered paths and downloads.
    /// Directories registered dataset paths must lie in, besides `data_dir`.
    pub dataset_dirs: Vec<PathBuf>,
    /// URL schemes datasets may be downloaded over.
    pub download_schemes: Vec<String>,
    /// Downloads from loopback addresses allowed (a local mirror; the tests).
    pub download_allow_loopback: bool,
    /// Downloads from private, link-local, unique-local and shared addresses allowed.
    pub download_allow_private_networks: bool,
    /// A download that receives nothing for this long fails, s.
    pub download_timeout_s: f64,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        Self {
            listen: "127.0.0.1:8080".into(),
            database_url: "sqlite:glidepath.db".into(),
            max_body_bytes: 1 << 20,
            max_telemetry_bytes: 32 << 20,
            request_timeout_s: 30.0,
            header_read_timeout_s: 10.0,
            idle_timeout_s: 60.0,
            max_connections: 0,
            listen_backlog: 0,
            job_poll_interval_s: 1.0,
            replan_interval_s: 6.0 * 3600.0,
            job_timeout_s: 600.0,
            max_ground_speed_mps: 3.0,
            data_dir: PathBuf::from("glidepath-data"),
            log_format: "text".into(),
            log_level: "info".into(),
            forecast_threads: 0,
            max_forecast_steps: 5_000_000,
            run_jobs: true,
            consumption_factor_sigma: 0.25,
            initial_charge_sigma_percent: 5.0,
            current_mean_sigma_mps: 0.2,
            tide_sigma_mps: 0.15,
            current_noise_mps: 0.04,
            current_memory_h: 72.0,
            trim_sigma_cc: 150.0,
            ensemble_members: 50,

            dataset_dirs: Vec::new(),
            download_schemes: vec!["https".into()],
            download_allow_loopback: false,
            download_allow_private_networks: false,
            download_timeout_s: 120.0,
        }
    }
}

/// The settings, as `GLIDEPATH_<KEY>` reads them.
const KEYS: [&str; 32] = [
    "listen",
    "database_url",
    "max_body_bytes",
    "max_telemetry_bytes",
    "request_timeout_s",
    "header_read_timeout_s",
    "idle_timeout_s",
    "max_connections",
    "listen_backlog",
    "job_poll_interval_s",
    "replan_interval_s",
    "job_timeout_s",
    "max_ground_speed_mps",
    "data_dir",
    "log_format",
    "log_level",
    "forecast_threads",
    "max_forecast_steps",
    "run_jobs",
    "consumption_factor_sigma",
    "initial_charge_sigma_percent",
    "current_mean_sigma_mps",
    "tide_sigma_mps",
    "current_noise_mps",
    "current_memory_h",
    "trim_sigma_cc",
    "ensemble_members",
    "dataset_dirs",
    "download_schemes",
    "download_allow_loopback",
    "download_allow_private_networks",
    "download_timeout_s",
];

#[derive(Debug, thiserror::Error)]
#[error("service configuration: {0}")]
pub struct ConfigError(String);

impl ServiceConfig {
    /// Defaults, then `file` (which must exist when given), then the environment.
    pub fn load(file: Option<&Path>) -> Result<Self, ConfigError> {
        Self::load_from(file, Env::prefixed("GLIDEPATH_"))
    }

    fn load_from(file: Option<&Path>, env: Env) -> Result<Self, ConfigError> {
        let mut figment = Figment::from(Serialized::defaults(ServiceConfig::default()));
        if let Some(path) = file {
            if !path.is_file() {
                return Err(ConfigError(format!(
                    "configuration file {} does not exist (copy config/glidepath.example.toml)",
                    path.display()
                )));
            }
            figment = figment.merge(Toml::file(path));
        }
        // Only the settings: other GLIDEPATH_ variables belong to the client, the tests or the
        // admin token (a secret read on its own).
        let config: ServiceConfig = figment
            .merge(env.only(&KEYS))
            .extract()
            .map_err(|e| ConfigError(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError(format!("`{name}` must be positive, got {v}")))
            }
        };
        positive("request_timeout_s", self.request_timeout_s)?;
        positive("header_read_timeout_s", self.header_read_timeout_s)?;
        positive("idle_timeout_s", self.idle_timeout_s)?;
        positive("job_poll_interval_s", self.job_poll_interval_s)?;
        positive("job_timeout_s", self.job_timeout_s)?;
        positive("max_ground_speed_mps", self.max_ground_speed_mps)?;
        positive("consumption_factor_sigma", self.consumption_factor_sigma)?;
        positive(
            "initial_charge_sigma_percent",
            self.initial_charge_sigma_percent,
        )?;
        positive("current_mean_sigma_mps", self.current_mean_sigma_mps)?;
        positive("tide_sigma_mps", self.tide_sigma_mps)?;
        positive("current_noise_mps", self.current_noise_mps)?;
        positive("current_memory_h", self.current_memory_h)?;
        positive("trim_sigma_cc", self.trim_sigma_cc)?;
        positive("download_timeout_s", self.download_timeout_s)?;
        let most = crate::supervision::ensemble::MAX_MEMBERS;
        if self.ensemble_members > most {
            return Err(ConfigError(format!(
                "`ensemble_members` must be from 0 (none) to {most}, got {}",
                self.ensemble_members
            )));
        }
        if let Some(s) = self
            .download_schemes
            .iter()
            .find(|s| !matches!(s.as_str(), "https" | "http"))
        {
            return Err(ConfigError(format!(
                "`download_schemes`: `{s}` cannot be downloaded (give `https` and/or `http`)"
            )));
        }
        if !(self.replan_interval_s.is_finite() && self.replan_interval_s >= 0.0) {
            return Err(ConfigError(format!(
                "`replan_interval_s` must be zero or positive, got {}",
                self.replan_interval_s
            )));
        }
        if self.max_telemetry_bytes < 1024 {
            return Err(ConfigError(format!(
                "`max_telemetry_bytes` must be at least 1024, got {}",
                self.max_telemetry_bytes
            )));
        }
        if self.max_body_bytes < 1024 {
            return Err(ConfigError(format!(
                "`max_body_bytes` must be at least 1024, got {}",
                self.max_body_bytes
            )));
        }
        if self.max_forecast_steps < 1000 {
            return Err(ConfigError(format!(
                "`max_forecast_steps` must be at least 1000, got {}",
                self.max_forecast_steps
            )));
        }
        if !matches!(self.log_format.as_str(), "text" | "json") {
            return Err(ConfigError(format!(
                "`log_format` must be `text` or `json`, got `{}`",
                self.log_format
            )));
        }
        Ok(())
    }
}

impl ServiceConfig {
    /// The directories dataset paths may name: `data_dir` (where downloads go) and
    /// `dataset_dirs`.
    pub fn data_dirs(&self) -> crate::env::data_dirs::DataDirs {
        crate::env::data_dirs::DataDirs::new(
            std::iter::once(self.data_dir.clone()).chain(self.dataset_dirs.iter().cloned()),
        )
    }

    /// Where dataset downloads may go, as configured.
    pub fn download_policy(&self) -> crate::env::fetch::DownloadPolicy {
        crate::env::fetch::DownloadPolicy {
            schemes: self.download_schemes.clone(),
            allow_loopback: self.download_allow_loopback,
            allow_private_networks: self.download_allow_private_networks,
            stall_timeout: std::time::Duration::from_secs_f64(self.download_timeout_s),
            connect_timeout: std::time::Duration::from_secs_f64(self.download_timeout_s.min(30.0)),
        }
    }

    /// The internal model's priors as configured.
    pub fn model_priors(&self) -> crate::supervision::ModelPriors {
        use crate::supervision::{BuoyancyPrior, ConsumptionPrior, CurrentPrior, ModelPriors};
        ModelPriors {
            consumption: ConsumptionPrior {
                factor_sigma: self.consumption_factor_sigma,
                initial_charge_sigma_percent: self.initial_charge_sigma_percent,
            },
            current: CurrentPrior {
                mean_sigma_mps: self.current_mean_sigma_mps,
                tide_sigma_mps: self.tide_sigma_mps,
                noise_mps: self.current_noise_mps,
                memory_s: self.current_memory_h * 3600.0,
            },
            buoyancy: BuoyancyPrior {
                trim_sigma_cc: self.trim_sigma_cc,
                ..BuoyancyPrior::default()
            },
            limits: crate::supervision::judge::JudgeLimits {
                max_ground_speed_mps: self.max_ground_speed_mps,
                ..Default::default()
            },
        }
    }
}

#[cfg(test)]
// figment's test jail returns its own large error type.
#[allow(clippy::result_large_err)]
mod tests {
    use super::*;

    #[test]
    fn layers_override_in_order() {
        figment::Jail::expect_with(|jail| {
            jail.create_file(
                "glidepath.toml",
                "listen = \"0.0.0.0:9000\"\nmax_ground_speed_mps = 2.5\n",
            )?;
            jail.set_env("GLIDEPATH_LISTEN", "127.0.0.1:7000");
            let c = ServiceConfig::load(Some(Path::new("glidepath.toml"))).unwrap();
            assert_eq!(c.listen, "127.0.0.1:7000");
            assert_eq!(c.max_ground_speed_mps, 2.5);
            assert_eq!(c.database_url, "sqlite:glidepath.db");
            jail.set_env("GLIDEPATH_ADMIN_TOKEN", "secret");
            jail.set_env("GLIDEPATH_TOKEN", "the client's");
            jail.set_env("GLIDEPATH_SERVER", "http://elsewhere");
            assert!(ServiceConfig::load(None).is_ok());
            jail.set_env("GLIDEPATH_REQUEST_TIMEOUT_S", "-1");
            let e = ServiceConfig::load(None).unwrap_err().to_string();
            assert!(e.contains("request_timeout_s"), "{e}");
            Ok(())
        });
    }

    #[test]
    fn every_setting_can_come_from_the_environment() {
        let defaults = serde_json::to_value(ServiceConfig::default()).unwrap();
        let keys: Vec<&String> = defaults.as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), KEYS.len());
        for k in keys {
            assert!(
                KEYS.contains(&k.as_str()),
                "{k} is not read from GLIDEPATH_{}",
                k.to_uppercase()
            );
        }
    }

    #[test]
    fn the_example_file_states_the_defaults() {
        let path = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/config/glidepath.example.toml"
        ));
        figment::Jail::expect_with(|_| {
            assert_eq!(
                ServiceConfig::load(Some(path)).unwrap(),
                ServiceConfig::default()
            );
            Ok(())
        });
    }

    #[test]
    fn unknown_keys_and_missing_files_are_named() {
        figment::Jail::expect_with(|jail| {
            jail.create_file("bad.toml", "listne = \"x\"\n")?;
            let e = ServiceConfig::load(Some(Path::new("bad.toml")))
                .unwrap_err()
                .to_string();
            assert!(e.contains("listne"), "{e}");
            let e = ServiceConfig::load(Some(Path::new("missing.toml")))
                .unwrap_err()
                .to_string();
            assert!(e.contains("missing.toml"), "{e}");
            Ok(())
        });
    }
}
