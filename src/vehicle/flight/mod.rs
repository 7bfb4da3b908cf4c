//! Steady-state flight: from a target pitch and vertical speed (or ballast) to the angle of
//! attack, glide angle, speed through water and the ballast the glide needs.
//!
//! Two models implement [`FlightModel`]: [`SteadyGlideModel`], the lift/quadratic-drag balance
//! of the public Slocum flight model (Merckelbach et al. 2019) with coefficients calibrated per
//! vehicle, and [`TableFlightModel`], speeds and ballast tabulated against pitch and vertical
//! speed as a manufacturer's model is.
//!
//! This file holds what both share: the glide's inputs and result, the buoyancy the glider has
//! beyond its ballast and how a glide's speeds follow it.

mod steady_glide;
mod table;

pub use steady_glide::SteadyGlideModel;
pub use table::{FlightTable, TableFlightModel};

use serde::{Deserialize, Serialize};

pub const GRAVITY_MPS2: f64 = 9.81;

/// Density at which a vehicle's trim is stated, kg/m³.
pub const REFERENCE_DENSITY_KG_M3: f64 = 1025.0;

/// The glider's net buoyancy beyond its ballast command:
/// `offset = trim + K · (ρ − 1025) + c_z · depth`, cc. The trim is the net buoyancy at zero
/// ballast at the surface in water of 1025 kg/m³; `K` (the hull volume over ρ) is the buoyancy
/// gained per kg/m³ of denser water; `c_z` the change with depth from the hull's compression
/// (negative: the hull loses volume). `glidepath calibrate` fits all three to real dives. A
/// trim learned at sea may differ between ascents and descents (`ascent_trim_offset_cc`): it
/// then also carries the flight model's error in each direction and how far the ballast
/// regulation stops from its command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BuoyancyTerms {
    pub trim_cc: f64,
    #[serde(default)]
    pub density_cc_per_kg_m3: f64,
    #[serde(default)]
    pub depth_cc_per_m: f64,
    /// The ascents' trim less the descents' (`trim_cc`), cc.
    #[serde(default)]
    pub ascent_trim_offset_cc: f64,
}

impl BuoyancyTerms {
    /// The trim of glides in one direction, cc.
    pub fn trim_for(&self, direction: GlideDirection) -> f64 {
        match direction {
            GlideDirection::Descent => self.trim_cc,
            GlideDirection::Ascent => self.trim_cc + self.ascent_trim_offset_cc,
        }
    }

    /// What depth and density add to the trim, cc.
    pub fn depth_offset_cc(&self, depth_m: f64, density_kg_m3: f64) -> f64 {
        self.density_cc_per_kg_m3 * (density_kg_m3 - REFERENCE_DENSITY_KG_M3)
            + self.depth_cc_per_m * depth_m
    }

    /// Net buoyancy beyond the ballast of a glide in one direction at a depth and in-situ
    /// density, cc.
    pub fn offset_cc(&self, direction: GlideDirection, depth_m: f64, density_kg_m3: f64) -> f64 {
        self.trim_for(direction) + self.depth_offset_cc(depth_m, density_kg_m3)
    }

    pub fn is_finite(&self) -> bool {
        self.trim_cc.is_finite()
            && self.density_cc_per_kg_m3.is_finite()
            && self.depth_cc_per_m.is_finite()
            && self.ascent_trim_offset_cc.is_finite()
    }
}

/// How a glide's speeds follow its net buoyancy at a fixed pitch. With quadratic drag and an
/// angle of attack set by the pitch alone, the speed through water grows as the square root
/// of the net buoyancy (`½ ρ S U² C_D = g ρ V_net sin γ`), along a fixed glide angle. Built
/// from one solved glide, it gives the glide for any other net buoyancy at that pitch: the
/// deeper, denser water of a dive, or an inflection while the oil moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GlideLaw {
    /// U² per cc of net buoyancy, m²/s².
    pub speed2_per_cc: f64,
    pub sin_glide: f64,
    pub cos_glide: f64,
}

impl GlideLaw {
    /// The law through a solved glide that holds at `net_cc` of net buoyancy (its magnitude is
    /// used). A glide of no buoyancy gives a law of no speed.
    pub fn through(solution: &FlightSolution, net_cc: f64) -> Self {
        let gamma = solution.glide_angle_deg.to_radians();
        let net = net_cc.abs();
        Self {
            speed2_per_cc: if net > 0.0 {
                solution.speed_mps.powi(2) / net
            } else {
                0.0
            },
            sin_glide: gamma.sin(),
            cos_glide: gamma.cos(),
        }
    }

    /// Horizontal and vertical speed (magnitudes, m/s) at a net buoyancy magnitude (cc).
    pub fn speeds_mps(&self, net_cc: f64) -> (f64, f64) {
        let u = (self.speed2_per_cc * net_cc.max(0.0)).sqrt();
        (u * self.cos_glide, u * self.sin_glide)
    }
}

/// Whether the glider is going down or up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GlideDirection {
    Descent,
    Ascent,
}

impl GlideDirection {
    /// `descent` or `ascent`, as JSON spells it.
    pub fn name(self) -> &'static str {
        match self {
            GlideDirection::Descent => "descent",
            GlideDirection::Ascent => "ascent",
        }
    }

    /// +1 going down, −1 going up (depth is positive down).
    pub fn depth_sign(self) -> f64 {
        match self {
            GlideDirection::Descent => 1.0,
            GlideDirection::Ascent => -1.0,
        }
    }
}

/// What fixes the vertical motion of a glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerticalTarget {
    /// Vertical speed magnitude, m/s.
    VerticalSpeed { mps: f64 },
    /// Ballast command, cc (ml), signed: negative to dive, positive to climb.
    Ballast { cc: f64 },
}

/// A steady glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlightSolution {
    pub direction: GlideDirection,
    /// Pitch magnitude, degrees from horizontal.
    pub pitch_deg: f64,
    /// Angle of attack, degrees (positive: the path is steeper than the pitch).
    pub angle_of_attack_deg: f64,
    /// Glide-path angle from horizontal, degrees.
    pub glide_angle_deg: f64,
    /// Speed through water along the path, m/s.
    pub speed_mps: f64,
    /// Horizontal speed through water, m/s.
    pub horizontal_speed_mps: f64,
    /// Vertical speed magnitude, m/s.
    pub vertical_speed_mps: f64,
    /// Ballast command that holds this glide, cc: negative diving, positive climbing.
    pub ballast_cc: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlightError {
    #[error("{what} must be a finite positive number, got {value}")]
    InvalidInput { what: &'static str, value: f64 },
    #[error("no steady glide at {pitch_deg:.1}° pitch: {reason}")]
    NoSteadyGlide { pitch_deg: f64, reason: String },
    #[error(
        "a {direction:?} at {pitch_deg:.1}° and {vertical_speed_mps:.3} m/s needs {needed_cc:.0} cc of ballast, beyond the ±{limit_cc:.0} cc the buoyancy engine can give"
    )]
    BallastLimit {
        direction: GlideDirection,
        pitch_deg: f64,
        vertical_speed_mps: f64,
        needed_cc: f64,
        limit_cc: f64,
    },
    #[error("{what} {value} is outside the flight table ({min}–{max})")]
    OutsideTable {
        what: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
}

/// A steady-state flight model.
pub trait FlightModel: Send + Sync {
    fn solve(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError>;
}

fn check_positive(what: &'static str, value: f64) -> Result<f64, FlightError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FlightError::InvalidInput { what, value })
    }
}
