//! Calibrating the SeaExplorer flight model against real navigation logs.
//!
//! The logs give, every 10–20 s, the pitch, the ballast position and the depth; the payload's
//! pumped CTD gives the water's in-situ density. Steady descents (100) and ascents (117) are cut
//! into windows of a few minutes; in each, the depth rate is a straight-line fit of depth
//! against time. The fit adjusts the parasitic drag `C_D0` and the hull lift slope `a` of the
//! steady-glide model, with the glider's net buoyancy in each window modelled as
//!
//! `net (cc) = ballast + V0[mission] + K · (ρ_insitu − 1025) + c_z · depth`
//!
//! (`V0` the mission's trim; `K` = hull volume / ρ, the buoyancy gained in denser water; `c_z`
//! the hull's compressibility), so that the model, given the logged pitch and ballast,
//! reproduces the logged depth rate. It minimises the relative depth-rate error with
//! Levenberg–Marquardt. `C_D1` is held at its configured value: the logs cannot separate it
//! from `a` (any value from 0 to about 20 fits equally well).
//!
//! **CTD coverage.** The density term is fitted when at least [`MIN_CTD_WINDOWS`] windows and
//! at least [`MIN_CTD_FRACTION`] of them have a CTD sample of their own. A window without one
//! takes the density of its mission's CTD profile at its depth ([`DensityProfile`]: the median
//! in-situ density in depth bins of that mission's own samples); a mission with no CTD at all
//! gets a depth term of its own, which then also absorbs the stratification. Below the rule,
//! every mission gets its own depth term and the density is not used. [`FitSupport`] says how
//! many windows carried each fitted term.
//!
//! **Plausibility.** [`Plausibility`] checks the fit against physical bounds (angle of attack,
//! lift slope for the hull, `C_D0`, trim within the engine, depth-rate error) and the fit
//! lists, with the reason, every bound it breaks in [`Calibration::warnings`].
//!
//! One file a step: `windows` cuts the logs into steady glides, with the water's density from
//! `density`; `residuals` sets a model against the windows and `statistics` sums up how well
//! it matches; `fit` adjusts the model and `plausibility` checks what it found; `fix_to_fix`
//! measures the one horizontal speed the logs give, over ground from GPS fix to fix.

mod density;
mod fit;
mod fix_to_fix;
mod plausibility;
mod residuals;
mod statistics;
#[cfg(test)]
mod test_fixtures;
mod windows;

pub use density::{DensityProfile, ctd_depth_density, in_situ_density_kg_m3};
pub use fit::{
    Calibration, CalibrationError, FitSupport, MIN_CTD_FRACTION, MIN_CTD_WINDOWS, fit, fit_with,
};
pub use fix_to_fix::{FixToFix, fix_to_fix_speeds};
pub use plausibility::{Plausibility, SLOCUM_HULL_LIFT_M2_PER_RAD, SLOCUM_HULL_PLANFORM_M2};
pub use residuals::{BuoyancyTerms, CalibrationRow, evaluate};
pub use statistics::{
    WindowGroupMeans, dive_mean_modelled_horizontal_speed_mps, max_relative_error_percent,
    means_by_mission_and_direction, relative_depth_rate_errors, rms_depth_rate_error_mps,
    rms_relative_error_percent,
};
pub use windows::{CycleLog, DensitySource, SteadySegment, calibration_windows, steady_segments};

/// Reference density of the buoyancy terms, kg/m³.
pub use crate::vehicle::flight::REFERENCE_DENSITY_KG_M3;

/// How steady glides are cut out of a log (the same windows the internal model learns the
/// trim from).
pub use crate::vehicle::telemetry::WindowOptions;
