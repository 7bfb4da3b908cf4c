//! Loading an [`EnvironmentSpec`] for one mission: the fields it flies through, what a run
//! summary should say about them (surface-only data, masked cells, coverage held at the edges)
//! and the files read, for the run's provenance.
//!
//! Files are read around the mission only (a margin for drift and interpolation) and over its
//! time window, and checked against it by the rules of [`super::coverage`].

use super::coverage::{
    CurrentsCoverage, MissionWindow, NotCovered, check_bathymetry_coverage, currents_coverage_notes,
};
use super::{BathymetrySpec, CurrentsSpec, DensitySpec, EnvironmentSpec, SpecError};
use crate::env::analytic::{DeepOcean, FlatSeabed, UniformCurrent, still_water};
use crate::env::density::{DensityProfile, DensityProfileError, StandardOcean, WaterDensity};
use crate::env::grid::GridError;
use crate::env::netcdf::product::{FileCurrents, load_current_field};
use crate::env::netcdf::{NetcdfError, Region, bathymetry, currents, expand_paths};
use crate::env::scenario::LigurianSea;
use crate::env::{Bathymetry, CurrentField, Environment};
use std::path::PathBuf;
use std::sync::Arc;

/// The synthetic grid covers the first 60 days; a longer mission sees the last day held.
const LIGURIAN_GRID_MAX_DAYS: usize = 61;
/// Margin read around the mission's points, degrees: the glider drifts, and interpolation
/// needs neighbours.
const READ_MARGIN_DEG: f64 = 1.0;
/// Time read beyond each end of the mission, s.
const READ_MARGIN_S: f64 = 86_400.0;

/// Why an environment could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    NotCovered(#[from] NotCovered),
    #[error(transparent)]
    Netcdf(#[from] NetcdfError),
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(transparent)]
    DensityProfile(#[from] DensityProfileError),
    /// A file that cannot be read.
    #[error("{what}")]
    Read {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// A `--density` that is not a profile.
    #[error("{0}")]
    Density(String),
    /// What a [`DensityLogReader`] could not read.
    #[error(transparent)]
    DensityLogs(Box<dyn std::error::Error + Send + Sync>),
}

/// `(depth_m, density_kg_m3)` samples read from logs, `None` when they are not logs the reader
/// knows, or why they could not be read.
pub type DensitySamples = Result<Option<Vec<(f64, f64)>>, Box<dyn std::error::Error + Send + Sync>>;

/// Reads density samples from logs env cannot parse itself (a vehicle's payload logs: their
/// parsers live above env).
pub trait DensityLogReader {
    /// `(depth_m, density_kg_m3)` samples from the files, or `None` when they are not logs
    /// this reader knows (then they are read as a profile table).
    fn density_samples(&self, paths: &[PathBuf]) -> DensitySamples;
}

/// For callers without logs: every density file is a profile table.
pub struct NoDensityLogs;

impl DensityLogReader for NoDensityLogs {
    fn density_samples(&self, _paths: &[PathBuf]) -> DensitySamples {
        Ok(None)
    }
}

/// An environment loaded for a mission.
pub struct LoadedEnvironment {
    pub currents: Box<dyn CurrentField>,
    pub bathymetry: Box<dyn Bathymetry>,
    pub density: Box<dyn WaterDensity>,
    /// What the summary should say about the data (surface-only, masked cells, coverage).
    pub notes: Vec<String>,
    /// The gridded file field, to report its fallback samples after the run.
    pub file_currents: Option<Arc<FileCurrents>>,
    /// The files read, by role (`currents`, `bathymetry`, `density`), for the run's provenance.
    pub files: Vec<(&'static str, Vec<PathBuf>)>,
}

impl LoadedEnvironment {
    pub fn environment(&self) -> Environment<'_> {
        Environment::new(self.currents.as_ref(), self.bathymetry.as_ref())
            .with_density(self.density.as_ref())
    }

    /// After a run: the note on current samples that found only land around them, if any did.
    pub fn fallback_note(&self) -> Option<String> {
        let samples = self.file_currents.as_ref()?.fallback_samples();
        (samples > 0).then(|| {
            format!(
                "{samples} current samples had no valid data around them (land) and used zero current"
            )
        })
    }
}

impl EnvironmentSpec {
    /// Loads the environment for a mission: `ligurian` is the synthetic sea `sea` (whose epoch
    /// the caller picks, the day of the launch say), and `logs` reads density logs.
    pub fn load(
        &self,
        window: &MissionWindow,
        sea: LigurianSea,
        logs: &dyn DensityLogReader,
    ) -> Result<LoadedEnvironment, EnvironmentError> {
        let mut files = Vec::new();
        let mut notes = Vec::new();
        let mut file_currents = None;
        let read_region = Region::around(&window.points, READ_MARGIN_DEG);
        let currents: Box<dyn CurrentField> = match &self.currents {
            CurrentsSpec::None => Box::new(still_water()),
            CurrentsSpec::LigurianGridded => {
                let days =
                    (window.max_duration_days.ceil() as usize + 1).min(LIGURIAN_GRID_MAX_DAYS);
                Box::new(
                    sea.gridded_currents(days)?
                        .with_interpolation(self.interpolation),
                )
            }
            CurrentsSpec::LigurianAnalytic => Box::new(sea),
            CurrentsSpec::Uniform {
                east_mps,
                north_mps,
            } => Box::new(UniformCurrent::new(*east_mps, *north_mps)),
            CurrentsSpec::Files(patterns) => {
                let paths = expand_paths(patterns)?;
                files.push(("currents", paths.clone()));
                let (field, file_notes) = self.load_current_files(&paths, window, read_region)?;
                notes.extend(file_notes);
                let shared = Arc::new(field);
                file_currents = Some(shared.clone());
                Box::new(shared)
            }
        };
        let bathymetry: Box<dyn Bathymetry> = match &self.bathymetry {
            BathymetrySpec::None => Box::new(DeepOcean),
            BathymetrySpec::Ligurian => Box::new(sea),
            BathymetrySpec::Flat { depth_m } => Box::new(FlatSeabed { depth_m: *depth_m }),
            BathymetrySpec::File(path) => {
                let (grid, found) =
                    bathymetry::load_bathymetry(path, self.bathymetry_var.as_deref(), read_region)?;
                let report = bathymetry::inspect_bathymetry(path, Some(&found.name))?;
                check_bathymetry_coverage(
                    window,
                    report.extent.lon_lat_box(),
                    &path.display().to_string(),
                )?;
                files.push(("bathymetry", vec![path.clone()]));
                Box::new(grid)
            }
        };
        let (density, density_files) = load_density(&self.density, logs)?;
        files.push(("density", density_files));
        Ok(LoadedEnvironment {
            currents,
            bathymetry,
            density,
            notes,
            file_currents,
            files,
        })
    }

    /// Current files read over the mission's window and checked against it, with their notes.
    fn load_current_files(
        &self,
        paths: &[PathBuf],
        window: &MissionWindow,
        read_region: Option<Region>,
    ) -> Result<(FileCurrents, Vec<String>), EnvironmentError> {
        let read_window = currents::Window {
            region: read_region,
            time: Some((
                window.start_s - READ_MARGIN_S,
                window.end_s() + READ_MARGIN_S,
            )),
        };
        let (field, loaded) = load_current_field(
            paths,
            self.east_var.as_deref(),
            self.north_var.as_deref(),
            read_window,
        )?;
        let report = &loaded.report;
        let coverage = CurrentsCoverage {
            extent: report.extent.lon_lat_box(),
            time_count: report.time_count,
            loaded_first_s: field.time_axis().first(),
            loaded_last_s: field.time_axis().last(),
            time_start: report.time_start.clone(),
            time_end: report.time_end.clone(),
        };
        let mut notes = currents_coverage_notes(window, &coverage, self.outside)?;
        notes.extend(report.notes.iter().cloned());
        if loaded.missing_cells > 0 {
            notes.push(format!(
                "{} of {} loaded values are missing (land, below the seabed): interpolation uses the valid neighbours",
                loaded.missing_cells,
                2 * loaded.loaded_cells
            ));
        }
        if loaded.implausible_cells > 0 {
            notes.push(format!(
                "{} values above 50 m/s were taken as fill values",
                loaded.implausible_cells
            ));
        }
        Ok((field.with_interpolation(self.interpolation), notes))
    }
}

/// The density a run flies in, and the files it was read from: logs `logs` knows, or one
/// profile table.
fn load_density(
    spec: &DensitySpec,
    logs: &dyn DensityLogReader,
) -> Result<(Box<dyn WaterDensity>, Vec<PathBuf>), EnvironmentError> {
    let patterns = match spec {
        DensitySpec::Standard => return Ok((Box::new(StandardOcean), Vec::new())),
        DensitySpec::Files(patterns) => patterns,
    };
    let paths =
        expand_paths(patterns).map_err(|e| EnvironmentError::Density(format!("--density: {e}")))?;
    if let Some(samples) = logs
        .density_samples(&paths)
        .map_err(EnvironmentError::DensityLogs)?
    {
        let source = match paths.as_slice() {
            [one] => one.display().to_string(),
            many => format!("{} payload logs", many.len()),
        };
        let profile = DensityProfile::from_samples(&samples, &format!("the CTD of {source}"))
            .ok_or_else(|| {
                EnvironmentError::Density(format!(
                    "--density: {source} hold no CTD sample with temperature, conductivity and pressure"
                ))
            })?;
        return Ok((Box::new(profile), paths));
    }
    match paths.as_slice() {
        [one] => {
            let origin = one.display().to_string();
            let text = std::fs::read_to_string(one).map_err(|source| EnvironmentError::Read {
                what: format!("--density: cannot read {origin}"),
                source,
            })?;
            let profile = DensityProfile::read_table(&text, &origin)?;
            Ok((Box::new(profile), paths))
        }
        _ => Err(EnvironmentError::Density(format!(
            "--density '{}': give `standard`, one profile file (depth_m,density_kg_m3 rows) or SeaExplorer payload logs (*.pld1.*)",
            patterns.join(",")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::GeoPoint;

    fn nice_calvi() -> MissionWindow {
        MissionWindow {
            points: vec![GeoPoint::new(43.695, 7.27), GeoPoint::new(42.567, 8.757)],
            start_s: 1_709_251_200.0,
            max_duration_days: 2.0,
        }
    }

    #[test]
    fn built_in_forms_load_without_files() {
        let spec = EnvironmentSpec::parse("uniform:0.1,0", "flat:80", "standard").unwrap();
        let sea = LigurianSea::new(1_709_251_200.0);
        let env = spec.load(&nice_calvi(), sea, &NoDensityLogs).unwrap();
        let c = env.currents.current_at(0.0, 10.0, GeoPoint::new(43.0, 8.0));
        assert_eq!((c.east_mps, c.north_mps), (0.1, 0.0));
        assert_eq!(
            env.bathymetry.seabed_depth_m(GeoPoint::new(43.0, 8.0)),
            Some(80.0)
        );
        assert!(env.notes.is_empty() && env.file_currents.is_none());
        assert_eq!(env.fallback_note(), None);
        // Only density has a role entry without files (the standard ocean reads none).
        assert_eq!(env.files, vec![("density", vec![])]);
    }

    #[test]
    fn a_density_profile_table_is_read_and_recorded() {
        let dir = tempfile::tempdir().unwrap();
        let cast = dir.path().join("cast.csv");
        std::fs::write(&cast, "depth_m,density_kg_m3\n0,1027.0\n500,1029.5\n").unwrap();
        let spec = DensitySpec::Files(vec![cast.display().to_string()]);
        let (density, files) = load_density(&spec, &NoDensityLogs).unwrap();
        assert_eq!(files, vec![cast]);
        let surface = density.density_kg_m3(0.0, 0.0, GeoPoint::new(43.0, 8.0));
        assert!((surface - 1027.0).abs() < 1e-9, "{surface}");
    }

    #[test]
    fn density_logs_are_read_by_the_reader_that_knows_them() {
        struct Ctd;
        impl DensityLogReader for Ctd {
            fn density_samples(&self, _paths: &[PathBuf]) -> DensitySamples {
                Ok(Some(vec![(1.0, 1027.0), (200.0, 1028.5)]))
            }
        }
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("sea041.3.pld1.sub.7");
        std::fs::write(&log, "").unwrap();
        let spec = DensitySpec::Files(vec![log.display().to_string()]);
        let (density, files) = load_density(&spec, &Ctd).unwrap();
        assert_eq!(files, vec![log.clone()]);
        assert!(density.describe().contains(&log.display().to_string()));
        let none = load_density(&DensitySpec::Files(vec!["/nonexistent/*.csv".into()]), &Ctd);
        assert!(
            none.err().unwrap().to_string().starts_with("--density: "),
            "expansion errors name the option"
        );
    }
}
