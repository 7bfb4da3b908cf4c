//! A current product whatever its grid: regular latitude/longitude (or a projection that
//! agrees with the file's own positions) read by [`super::currents`], a model's own grid by
//! [`super::curvilinear`]. Callers load and inspect through here and fly the result.

use super::currents::{self, CurrentsReport, LoadedCurrents, Window};
use super::curvilinear::{self, Layout};
use super::{NetcdfError, Source};
use crate::env::grid::currents::GridCurrentField;
use crate::env::grid::curvilinear::CurvilinearCurrentField;
use crate::env::grid::{Axis, Interpolation};
use crate::env::{Current, CurrentField, DepthWeights};
use crate::geo::GeoPoint;
use std::path::PathBuf;

/// Currents read from files.
#[derive(Debug)]
pub enum FileCurrents {
    Regular(Box<GridCurrentField>),
    Curvilinear(Box<CurvilinearCurrentField>),
}

impl FileCurrents {
    /// How many samples found no data around them and used zero current.
    pub fn fallback_samples(&self) -> u64 {
        match self {
            FileCurrents::Regular(f) => f.fallback_samples(),
            FileCurrents::Curvilinear(f) => f.fallback_samples(),
        }
    }

    /// The loaded times, Unix seconds.
    pub fn time_axis(&self) -> &Axis {
        match self {
            FileCurrents::Regular(f) => f.time_axis(),
            FileCurrents::Curvilinear(f) => f.time_axis(),
        }
    }

    /// Nearest or linear between nodes on a regular grid; a model's grid is always linear (its
    /// nearest node would jump between staggered points).
    pub fn with_interpolation(self, interpolation: Interpolation) -> Self {
        match self {
            FileCurrents::Regular(f) => {
                FileCurrents::Regular(Box::new(f.with_interpolation(interpolation)))
            }
            other => other,
        }
    }

    pub fn as_regular(&self) -> Option<&GridCurrentField> {
        match self {
            FileCurrents::Regular(f) => Some(f),
            FileCurrents::Curvilinear(_) => None,
        }
    }
}

impl CurrentField for FileCurrents {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        match self {
            FileCurrents::Regular(f) => f.current_at(time_s, depth_m, position),
            FileCurrents::Curvilinear(f) => f.current_at(time_s, depth_m, position),
        }
    }

    fn depth_levels_m(&self) -> &[f64] {
        match self {
            FileCurrents::Regular(f) => f.depth_levels_m(),
            FileCurrents::Curvilinear(f) => f.depth_levels_m(),
        }
    }

    fn describe(&self) -> String {
        match self {
            FileCurrents::Regular(f) => f.describe(),
            FileCurrents::Curvilinear(f) => f.describe(),
        }
    }

    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &DepthWeights<'_>,
    ) -> Current {
        match self {
            FileCurrents::Regular(f) => f.depth_mean_current(time_s, position, weights),
            FileCurrents::Curvilinear(f) => f.depth_mean_current(time_s, position, weights),
        }
    }
}

/// How the files' grid is to be read, from the first file holding a component.
fn layout_of(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<Layout, NetcdfError> {
    let Some(first) = paths.first() else {
        return Err(NetcdfError::Inconsistent {
            message: "no current files given".into(),
        });
    };
    let src = Source::open(first)?;
    let (e, n) = currents::variables::find_velocity_variables(&src, east_name, north_name)?;
    let var = e.or(n).map(|f| f.name).unwrap_or_default();
    Ok(curvilinear::layout(&src, &var))
}

/// Opens current files on any grid glidepath reads and loads the window a simulation needs.
pub fn load_current_field(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
    window: Window,
) -> Result<(FileCurrents, LoadedCurrents), NetcdfError> {
    Ok(match layout_of(paths, east_name, north_name)? {
        Layout::Regular => {
            let (f, l) = currents::load_currents(paths, east_name, north_name, window)?;
            (FileCurrents::Regular(Box::new(f)), l)
        }
        Layout::Curvilinear => {
            let (f, l) = curvilinear::load_curvilinear(paths, east_name, north_name, window)?;
            (FileCurrents::Curvilinear(Box::new(f)), l)
        }
    })
}

/// What current files on any grid hold, reading no velocity.
pub fn inspect_current_files(
    paths: &[PathBuf],
    east_name: Option<&str>,
    north_name: Option<&str>,
) -> Result<CurrentsReport, NetcdfError> {
    match layout_of(paths, east_name, north_name)? {
        Layout::Regular => currents::inspect_currents(paths, east_name, north_name),
        Layout::Curvilinear => curvilinear::inspect_curvilinear(paths, east_name, north_name),
    }
}
