//! The environment a glider flies through: ocean currents, the seabed and the water's density.
//!
//! Everything that moves through the ocean asks the environment through small traits,
//! [`CurrentField`], [`Bathymetry`] and [`density::WaterDensity`]; the dive loop does not know whether a field is analytic,
//! a gridded forecast or a file read lazily from disk. Times are seconds since the Unix epoch
//! (UTC), depths metres positive down, positions WGS84 degrees.

pub mod analytic;
pub mod data_dirs;
pub mod density;
pub mod fetch;
pub mod grid;
pub mod netcdf;
pub mod perturbation;
pub mod projection;
pub mod scenario;
pub mod spec;
pub mod subset;

use crate::geo::GeoPoint;
use serde::{Deserialize, Serialize};

/// A horizontal current velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Current {
    pub east_mps: f64,
    pub north_mps: f64,
}

impl Current {
    pub const ZERO: Current = Current {
        east_mps: 0.0,
        north_mps: 0.0,
    };

    pub fn speed_mps(&self) -> f64 {
        self.east_mps.hypot(self.north_mps)
    }

    /// Direction the current flows towards, degrees clockwise from north, [0, 360).
    pub fn direction_deg(&self) -> f64 {
        crate::geo::wrap_bearing_deg(self.east_mps.atan2(self.north_mps).to_degrees())
    }
}

/// Currents add component by component (a field and its correction, a member's error).
impl std::ops::Add for Current {
    type Output = Current;

    fn add(self, other: Current) -> Current {
        Current {
            east_mps: self.east_mps + other.east_mps,
            north_mps: self.north_mps + other.north_mps,
        }
    }
}

/// A time-varying 3-D field of horizontal ocean current.
pub trait CurrentField: Send + Sync {
    /// The current at a time (Unix seconds), depth (m, positive down) and position.
    /// Implementations never return NaN: where they have no data they return a documented
    /// fallback (usually zero).
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current;

    /// Depth levels (m, ascending) at which the field's data change, for the adaptive time step.
    /// Empty when the field is continuous in depth (then the fixed step is used between phases).
    fn depth_levels_m(&self) -> &[f64] {
        &[]
    }

    /// One line saying what this field is, for run summaries.
    fn describe(&self) -> String;

    /// The mean current over a stretch of a dive that spends the fractions `weights.weights`
    /// of its time at the depths `weights.nodes_m[weights.first..]`, at one time and place:
    /// what a cycle template ([`crate::dive::CycleTemplate`]) asks instead of one sample a
    /// step. A gridded field answers from its levels at once; the default asks
    /// [`CurrentField::current_at`] at every node.
    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &DepthWeights<'_>,
    ) -> Current {
        depth_mean_by_samples(self, time_s, position, weights)
    }
}

/// How a stretch of a dive spreads its time over depth: `weights[i]` of it (the weights sum to
/// one) at `nodes_m[first + i]`. The nodes are the field's own depth levels when it has them, so
/// that a depth between two levels, split linearly between them, is the field's own vertical
/// interpolation.
#[derive(Debug, Clone, Copy)]
pub struct DepthWeights<'a> {
    pub nodes_m: &'a [f64],
    pub first: usize,
    pub weights: &'a [f64],
}

impl DepthWeights<'_> {
    /// A depth mean plus a current the same at every depth, weighted as the nodes are.
    pub fn plus_uniform(&self, mean: Current, uniform: Current) -> Current {
        let total: f64 = self.weights.iter().sum();
        Current {
            east_mps: mean.east_mps + total * uniform.east_mps,
            north_mps: mean.north_mps + total * uniform.north_mps,
        }
    }
}

/// [`CurrentField::depth_mean_current`] one sample a node.
pub fn depth_mean_by_samples<F: CurrentField + ?Sized>(
    field: &F,
    time_s: f64,
    position: GeoPoint,
    weights: &DepthWeights<'_>,
) -> Current {
    let (mut east, mut north) = (0.0, 0.0);
    for (i, &w) in weights.weights.iter().enumerate() {
        if w == 0.0 {
            continue;
        }
        let c = field.current_at(time_s, weights.nodes_m[weights.first + i], position);
        east += w * c.east_mps;
        north += w * c.north_mps;
    }
    Current {
        east_mps: east,
        north_mps: north,
    }
}

/// A shared field is the field: a loaded file's grid is flown and its fallback samples read after.
impl<T: CurrentField + ?Sized> CurrentField for std::sync::Arc<T> {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        (**self).current_at(time_s, depth_m, position)
    }

    fn depth_levels_m(&self) -> &[f64] {
        (**self).depth_levels_m()
    }

    fn describe(&self) -> String {
        (**self).describe()
    }

    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &DepthWeights<'_>,
    ) -> Current {
        (**self).depth_mean_current(time_s, position, weights)
    }
}

/// Depth of the seabed below the sea surface.
pub trait Bathymetry: Send + Sync {
    /// Seabed depth in metres, positive down, at a position; negative or zero on land.
    /// `None` where the bathymetry has no data (treated as deep water by the dive).
    fn seabed_depth_m(&self, position: GeoPoint) -> Option<f64>;

    /// One line saying what this bathymetry is, for run summaries.
    fn describe(&self) -> String;
}

/// What an environment dataset holds, as the service registers, stores and serves it
/// (`currents`, `bathymetry`: the same words in JSON and in the database).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DatasetKind {
    Currents,
    Bathymetry,
}

impl DatasetKind {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Currents => "currents",
            Self::Bathymetry => "bathymetry",
        }
    }
}

impl std::fmt::Display for DatasetKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for DatasetKind {
    type Err = String;

    /// The kind a word names; the error says which words there are.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "currents" => Ok(Self::Currents),
            "bathymetry" => Ok(Self::Bathymetry),
            _ => Err(format!("`{s}`: give `currents` or `bathymetry`")),
        }
    }
}

/// What a simulation flies through: currents, seabed and the water's density.
#[derive(Clone, Copy)]
pub struct Environment<'a> {
    pub currents: &'a dyn CurrentField,
    pub bathymetry: &'a dyn Bathymetry,
    pub density: &'a dyn density::WaterDensity,
}

impl<'a> Environment<'a> {
    /// Currents and seabed in the [`density::StandardOcean`].
    pub fn new(currents: &'a dyn CurrentField, bathymetry: &'a dyn Bathymetry) -> Self {
        Self {
            currents,
            bathymetry,
            density: &density::StandardOcean,
        }
    }

    /// The same with a measured density.
    pub fn with_density(self, density: &'a dyn density::WaterDensity) -> Self {
        Self { density, ..self }
    }
}

/// A field plus a uniform correction: what a glider's dead reckoning showed the field to miss.
pub struct CurrentWithOffset<'a> {
    pub field: &'a dyn CurrentField,
    pub offset: Current,
}

impl CurrentField for CurrentWithOffset<'_> {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        self.field.current_at(time_s, depth_m, position) + self.offset
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.field.depth_levels_m()
    }

    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &DepthWeights<'_>,
    ) -> Current {
        self.field.depth_mean_current(time_s, position, weights) + self.offset
    }

    fn describe(&self) -> String {
        format!(
            "{} + ({:.3}, {:.3}) m/s east/north from the glider's fixes",
            self.field.describe(),
            self.offset.east_mps,
            self.offset.north_mps
        )
    }
}
