//! Ensemble forecasts: the rest of the mission flown by many members, each with its own draw of
//! what the model is unsure of, and what a pilot decides on from their spread.
//!
//! Every member starts from the forecast's own state ([`super::forecast`]) and perturbs, seeded
//! and deterministic:
//! - **the currents:** the field's bias and a correlated error in space and time, conditioned
//!   on what the model's cycles measured ([`ConditionedCurrents`]); σ is stated, or the
//!   scatter of the cycles' residuals about the model's fit, or its prior; the members fly the
//!   fitted tide; with several datasets, member `k` flies dataset `k mod n` (a multi-model
//!   ensemble);
//! - **the consumption factor**, from its posterior (mean and σ), and the energy used so far,
//!   from the battery's own uncertainty;
//! - **the trim**, from the buoyancy fit's σ (or the prior's before any logged dive);
//! - **the surface time** of every profile and **the GPS fix** the forecast starts from.
//!
//! Members fly their cycles from templates ([`crate::mission::TemplateCycles`], within 1 % of
//! the full loop) in parallel. The answer ([`EnsembleForecast`]) has P10, P50 and P90 of every
//! waypoint's arrival and of the end, the end battery's distribution, the probabilities of
//! ending below the low-battery level and of completing the plan, the per-time quantiles that
//! fan charts need, how much more payload power and distance the plan could take at P90, and,
//! given recovery points, the point of no return.

pub mod no_return;
mod summary;

pub use no_return::{PointOfNoReturn, RecoveryPoint};

pub use summary::{
    EndSpread, EnsembleForecast, FanPoint, FeasibilityEnvelope, Quantiles, WaypointSpread,
    summarise,
};

use super::ForecastInputs;
use super::forecast::prepare;
use super::{FACTOR_RANGE, ModelState, field_mean_over_cycle};
use crate::dive::NoSteps;
use crate::env::perturbation::{
    ConditionedCurrents, CurrentError, ErrorObservation, Measurements, MemberDraws,
};
use crate::env::{Current, CurrentField, Environment};
use crate::geo::offset_ned;
use crate::mission::guidance::Guidance;
use crate::mission::{MissionResult, MissionState, ResolvedPlan, TemplateCycles};
use crate::supervision::current::WithFittedTide;
use crate::vehicle::calibrated::AsObserved;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How an ensemble is drawn; every field has a default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct EnsembleConfig {
    /// Members flown (1 to [`MAX_MEMBERS`]).
    pub members: usize,
    /// Seed of the draws: the same seed, model and inputs give the same ensemble.
    pub seed: u64,
    /// A stated σ of the current error, m/s per component; without it the model's residuals
    /// (or its prior, before three cycles) set it.
    pub current_sigma_mps: Option<f64>,
    /// Correlation length and time of the current error, km and hours.
    pub current_length_km: f64,
    pub current_time_h: f64,
    /// One standard deviation of the time at the surface, s, and of a GPS fix, m.
    pub surface_time_sigma_s: f64,
    pub gps_sigma_m: f64,
    /// The battery level the pilot must not go below, percent.
    pub low_battery_percent: f64,
    /// Spacing of the fan charts' quantiles, hours.
    pub fan_interval_h: f64,
}

/// The most members one ensemble flies.
pub const MAX_MEMBERS: usize = 10_000;

impl Default for EnsembleConfig {
    fn default() -> Self {
        // Forecast errors of ocean models decorrelate over tens of kilometres and a few days
        // (mesoscale eddies); a glider's surface time varies by about a minute with the GPS and
        // Iridium; a fix is good to about 10 m.
        Self {
            members: 100,
            seed: 1,
            current_sigma_mps: None,
            current_length_km: 30.0,
            current_time_h: 48.0,
            surface_time_sigma_s: 60.0,
            gps_sigma_m: 10.0,
            low_battery_percent: 15.0,
            fan_interval_h: 6.0,
        }
    }
}

impl EnsembleConfig {
    /// Refuses settings that make no ensemble, naming the field.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=MAX_MEMBERS).contains(&self.members) {
            return Err(format!(
                "members: {} is outside 1 to {MAX_MEMBERS}",
                self.members
            ));
        }
        let positive = [
            ("current_length_km", self.current_length_km),
            ("current_time_h", self.current_time_h),
            ("fan_interval_h", self.fan_interval_h),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name}: {v} must be a positive number"));
            }
        }
        let non_negative = [
            ("current_sigma_mps", self.current_sigma_mps.unwrap_or(0.0)),
            ("surface_time_sigma_s", self.surface_time_sigma_s),
            ("gps_sigma_m", self.gps_sigma_m),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name}: {v} must be zero or a positive number"));
            }
        }
        if !(self.low_battery_percent.is_finite()
            && (0.0..100.0).contains(&self.low_battery_percent))
        {
            return Err(format!(
                "low_battery_percent: {} must be from 0 to under 100",
                self.low_battery_percent
            ));
        }
        Ok(())
    }
}

/// What each member drew.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MemberDraw {
    /// The seed of the member's correlated current error.
    pub current_seed: u64,
    pub factor: f64,
    pub trim_cc: f64,
    pub energy_used_j: f64,
    /// Standard normal draws of the field's bias (east, north), before the measurements.
    #[serde(default)]
    pub bias_draw: [f64; 2],
    pub surface_time_offset_s: f64,
    pub gps_offset_m: [f64; 2],
    pub dataset: usize,
}

/// The spreads an ensemble was drawn with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EnsembleSpreads {
    /// The correlated current error, m/s, km and hours.
    pub current_sigma_mps: f64,
    pub current_length_km: f64,
    pub current_time_h: f64,
    /// Where σ came from: `configured`, `residuals` or `prior`.
    pub current_sigma_source: String,
    /// Prior spread of the field's bias (its mean error over the area), m/s.
    #[serde(default)]
    pub current_bias_sigma_mps: f64,
    /// The cycles' measured errors the members are conditioned on, and their noise, m/s.
    #[serde(default)]
    pub current_measurements: usize,
    #[serde(default)]
    pub current_measurement_noise_mps: f64,
    /// The members fly the tide the model fitted (after its first cycle).
    #[serde(default)]
    pub fitted_tide: bool,
    pub factor: f64,
    pub factor_sigma: f64,
    pub trim_sigma_cc: f64,
    pub energy_used_sigma_j: f64,
    pub surface_time_sigma_s: f64,
    pub gps_sigma_m: f64,
    pub datasets: usize,
}

/// One member's run and what it drew.
pub struct Member {
    pub draw: MemberDraw,
    pub plan: ResolvedPlan,
    pub result: MissionResult,
    pub start: MissionState,
    /// Cycles flown from templates, and through the full loop.
    pub template_cycles: u32,
    pub full_cycles: u32,
    /// The member's point of no return, when recovery points were given.
    pub no_return: Option<no_return::MemberNoReturn>,
}

/// The datasets an ensemble flies: the forecast's own first, then others as members.
pub struct EnsembleInputs<'a> {
    pub forecast: ForecastInputs<'a>,
    pub other_currents: &'a [&'a dyn CurrentField],
    /// The water the members fly in, when known better than the model's (a loaded density
    /// field); otherwise the CTD profile the model learned, or the standard ocean.
    pub density: Option<&'a dyn crate::env::density::WaterDensity>,
    /// Where the glider could be recovered: with any, every member finds its point of no
    /// return.
    pub recovery: &'a [RecoveryPoint],
}

/// A standard normal draw.
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller: two uniforms in (0, 1].
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The scatter of the cycles' measured errors about the model's mean correction, m/s per
/// component, if it has seen enough cycles to say.
fn residual_scatter_mps(errors: &[ErrorObservation], correction: Current) -> Option<f64> {
    if errors.len() < 3 {
        return None;
    }
    let sum: f64 = errors
        .iter()
        .map(|o| {
            let de = o.error.east_mps - correction.east_mps;
            let dn = o.error.north_mps - correction.north_mps;
            de * de + dn * dn
        })
        .sum();
    Some((sum / (2.0 * errors.len() as f64)).sqrt())
}

/// The errors of the field each of the model's cycles measured: observed current minus the
/// field's mean over the cycle and minus the tide the model fitted (the members fly the tide
/// itself; left in, its phase at the last cycles would be carried forward).
fn measured_errors(
    model: &ModelState,
    currents: &dyn CurrentField,
    fit: &crate::supervision::CurrentFit,
) -> Vec<ErrorObservation> {
    model
        .currents
        .cycles
        .iter()
        .map(|c| {
            let f = field_mean_over_cycle(currents, c.start_s, c.start, c.end_s, c.end, c.depth_m)
                + fit.tide_over(c.start_s, c.end_s);
            ErrorObservation {
                time_s: 0.5 * (c.start_s + c.end_s),
                position: {
                    let (north_m, east_m) = crate::geo::ned_between(c.start, c.end);
                    offset_ned(c.start, 0.5 * north_m, 0.5 * east_m)
                },
                error: Current {
                    east_mps: c.observed.east_mps - f.east_mps,
                    north_mps: c.observed.north_mps - f.north_mps,
                },
            }
        })
        .collect()
}

/// Flies the members of an ensemble from the model's last fix and returns each with its draw.
pub fn fly_members(
    inputs: &EnsembleInputs<'_>,
    model: &ModelState,
    config: &EnsembleConfig,
    guidance: &dyn Guidance,
) -> Result<(Vec<Member>, EnsembleSpreads), String> {
    config.check()?;
    let f = &inputs.forecast;
    let prepared = prepare(f, model, guidance)?;
    let capacity_j = prepared.plan.battery_energy_j;
    // The errors every cycle measured, once: their scatter may set σ, and the last 16
    // condition the members.
    let errors = measured_errors(model, f.currents, &prepared.fit);
    let (sigma_mps, source) = match config.current_sigma_mps {
        Some(s) => (s, "configured"),
        None => match residual_scatter_mps(&errors, prepared.fit.mean_residual) {
            Some(s) => (s, "residuals"),
            None => (model.priors.current.noise_mps, "prior"),
        },
    };
    let error = CurrentError {
        sigma_mps,
        length_m: config.current_length_km * 1000.0,
        time_s: config.current_time_h * 3600.0,
    };
    error.check()?;
    // What the last 16 cycles measured conditions the members' errors (`ConditionedCurrents`):
    // a bias of the field's (the model's prior spread of its mean error) and the correlated
    // error, each measurement good to the model's cycle noise. The members fly the tides the
    // model fitted (none before a cycle it still weighs).
    let tide = (prepared.fit.cycles > 0).then_some(&prepared.fit);
    let observations = &errors[errors.len().saturating_sub(16)..];
    let measured = Measurements {
        observations,
        noise_mps: model.priors.current.noise_mps,
        // A stated error is the whole error; otherwise the field may be biased by as much as
        // the model's prior says.
        bias_sigma_mps: if config.current_sigma_mps.is_some() {
            0.0
        } else {
            model.priors.current.mean_sigma_mps
        },
    };
    let terms = prepared
        .buoyancy
        .as_ref()
        .map_or_else(|| f.vehicle.buoyancy_terms(), |b| b.terms);
    let trim_sigma_cc = prepared
        .buoyancy
        .as_ref()
        .map_or(model.priors.buoyancy.trim_sigma_cc, |b| b.trim_sigma_cc);
    let factor_sigma = prepared.consumption.factor_sigma();
    let spreads = EnsembleSpreads {
        current_sigma_mps: sigma_mps,
        current_length_km: config.current_length_km,
        current_time_h: config.current_time_h,
        current_sigma_source: source.to_string(),
        current_bias_sigma_mps: measured.bias_sigma_mps,
        current_measurements: observations.len(),
        current_measurement_noise_mps: measured.noise_mps,
        fitted_tide: tide.is_some(),
        factor: prepared.factor,
        factor_sigma,
        trim_sigma_cc,
        energy_used_sigma_j: prepared.used_sigma_j,
        surface_time_sigma_s: config.surface_time_sigma_s,
        gps_sigma_m: config.gps_sigma_m,
        datasets: 1 + inputs.other_currents.len(),
    };
    let datasets: Vec<&dyn CurrentField> = std::iter::once(f.currents)
        .chain(inputs.other_currents.iter().copied())
        .collect();

    let member = |k: usize| -> Member {
        let mut rng = ChaCha8Rng::seed_from_u64(
            config.seed ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        // The member's own current error: a seed from its stream, so that no two members (of
        // this ensemble or of another seed's) share one.
        let current_seed: u64 = rng.random();
        let mut z = || normal(&mut rng);
        let draw = MemberDraw {
            current_seed,
            factor: (prepared.factor + factor_sigma * z()).clamp(FACTOR_RANGE.0, FACTOR_RANGE.1),
            trim_cc: terms.trim_cc + trim_sigma_cc * z(),
            energy_used_j: (prepared.start_state.glider.energy.total_j()
                + prepared.used_sigma_j * z())
            .clamp(0.0, capacity_j),
            bias_draw: [z(), z()],
            surface_time_offset_s: config.surface_time_sigma_s * z(),
            gps_offset_m: [config.gps_sigma_m * z(), config.gps_sigma_m * z()],
            dataset: k % datasets.len(),
        };
        let mut plan = prepared.plan.with_buoyancy(
            f.vehicle,
            crate::vehicle::BuoyancyTerms {
                trim_cc: draw.trim_cc,
                ..terms
            },
        );
        for c in &mut plan.cycle_plans {
            c.surface_time_s = (c.surface_time_s + draw.surface_time_offset_s).max(0.0);
        }
        let plan = plan.with_payload_power_scaled(draw.factor);
        let vehicle = AsObserved {
            inner: f.vehicle,
            factor: draw.factor,
            glides: prepared.glides,
        };
        let mut start = prepared.start_state.clone();
        start.glider.position = offset_ned(
            start.glider.position,
            draw.gps_offset_m[0],
            draw.gps_offset_m[1],
        );
        start.glider.energy.prior_j += draw.energy_used_j - start.glider.energy.total_j();
        // The errors the cycles measured hold near where they were measured; what they put
        // down to the field's bias holds everywhere, and the rest fades, as the error model's
        // correlation does, into the member's own error. (The deterministic forecast's mean
        // correction is not added: the measurements carry it.)
        let noise_draws: Vec<[f64; 2]> = observations
            .iter()
            .map(|_| [normal(&mut rng), normal(&mut rng)])
            .collect();
        let tidal = tide.map(|fit| WithFittedTide {
            field: datasets[draw.dataset],
            fit,
        });
        let currents = ConditionedCurrents::new(
            match &tidal {
                Some(t) => t,
                None => datasets[draw.dataset],
            },
            error,
            draw.current_seed,
            start.glider.position,
            &measured,
            &MemberDraws {
                bias: draw.bias_draw,
                noise: &noise_draws,
            },
        );
        let env = Environment::new(&currents, f.bathymetry)
            .with_density(inputs.density.unwrap_or(prepared.density));
        let mut kernel = TemplateCycles::new();
        let result = crate::mission::run_mission_with(
            &plan,
            &vehicle,
            env,
            start.clone(),
            &mut NoSteps,
            None,
            guidance,
            &mut kernel,
        );
        let mut member = Member {
            draw,
            plan,
            result,
            start,
            template_cycles: kernel.from_template,
            full_cycles: kernel.full,
            no_return: None,
        };
        if !inputs.recovery.is_empty() {
            member.no_return = Some(no_return::member_no_return(
                &member,
                &vehicle,
                env,
                guidance,
                inputs.recovery,
            ));
        }
        member
    };
    use rayon::prelude::*;
    let members = (0..config.members).into_par_iter().map(member).collect();
    Ok((members, spreads))
}

/// The ensemble forecast from the model's last fix.
pub fn ensemble_forecast(
    inputs: &EnsembleInputs<'_>,
    model: &ModelState,
    config: &EnsembleConfig,
    guidance: &dyn Guidance,
) -> Result<EnsembleForecast, String> {
    let (members, spreads) = fly_members(inputs, model, config, guidance)?;
    Ok(summarise(&members, spreads, config, inputs.recovery))
}
