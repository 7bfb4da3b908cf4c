//! What a forecast's main run starts from, shared by the forecast and its ensemble: the plan
//! as flown, the glider as seen, the water, the current's correction, the next cycle's
//! prediction and the state the rest of the mission is flown from.

use super::flown;
use super::start::{AtFix, Start, forecast_start};
use super::{CurrentModelView, DEFAULT_CYCLE_S, ForecastInputs, ForecastStart};
use crate::dive::NoSteps;
use crate::env::analytic::UniformCurrent;
use crate::env::density::{StandardOcean, WaterDensity};
use crate::env::{Current, Environment};
use crate::geo::ned_between;
use crate::mission::guidance::Guidance;
use crate::mission::{MissionState, ResolvedPlan, SurfacingReport, run_mission_guided};
use crate::supervision::{ConsumptionEstimate, CyclePrediction, ModelState, field_mean_over_cycle};
use crate::vehicle::calibrated::AsObserved;

/// What a forecast's main run starts from: the plan as flown, the glider as seen, the water,
/// the current's correction and the state the rest of the mission is flown from. The ensemble
/// ([`super::ensemble`]) perturbs these members by member.
pub(crate) struct Prepared<'a> {
    pub fix: crate::supervision::Fix,
    pub consumption: ConsumptionEstimate,
    pub factor: f64,
    pub plan: ResolvedPlan,
    pub buoyancy: Option<crate::supervision::trim::BuoyancyFit>,
    pub glides: Option<&'a crate::vehicle::telemetry::LoggedGlides>,
    pub density: &'a dyn WaterDensity,
    /// The model's fit of the field's residual: its mean and tides.
    pub fit: crate::supervision::CurrentFit,
    pub correction: Current,
    pub next_cycle: Option<CyclePrediction>,
    pub speed_through_water_mps: Option<f64>,
    pub from: ForecastStart,
    pub start_position: crate::geo::GeoPoint,
    pub start_segment: usize,
    pub next_dive_s: f64,
    pub steering_current: Current,
    pub has_current: bool,
    pub current_model: CurrentModelView,
    pub start_state: MissionState,
    /// One standard deviation of the energy used at the fix, J.
    pub used_sigma_j: f64,
}

pub(crate) fn prepare<'a>(
    inputs: &ForecastInputs<'a>,
    model: &'a ModelState,
    guidance: &dyn Guidance,
) -> Result<Prepared<'a>, String> {
    let fix = model
        .last_fix
        .ok_or_else(|| "the model has no fix yet".to_string())?;
    let consumption = model.consumption.unwrap_or_else(|| {
        ConsumptionEstimate::prior(
            inputs.plan.initial_energy_used_j,
            inputs.plan.battery_energy_j,
            &model.priors.consumption,
        )
    });
    let factor = consumption.factor();

    let (plan, buoyancy) = flown::plan_as_flown(inputs, model);
    // The glider as seen: its logged glides (the consumption factor comes in below).
    let glides = model
        .buoyancy
        .as_ref()
        .map(|b| &b.glides)
        .filter(|g| g.dives > 0);
    let observed = AsObserved {
        inner: inputs.vehicle,
        factor: 1.0,
        glides,
    };
    let density: &dyn WaterDensity = match &model.buoyancy {
        Some(b) if !b.density_profile.is_empty() => &b.density_profile,
        _ => &StandardOcean,
    };

    // The current: the field corrected by the mean of what it missed.
    let fit = model
        .currents
        .fit(inputs.currents, fix.time_s, &model.priors.current);
    let correction = fit.mean_residual;
    let still = UniformCurrent(Current::ZERO);
    let capacity_j = plan.battery_energy_j;

    // The state at the fix; the glider dives again once its time at the surface is over (the
    // core's cycle starts with the dive and ends at the surface).
    let segment_at_fix = model.segment.min(plan.segments.len());
    let surface_time_at = |segment: usize| {
        plan.segments
            .get(segment)
            .map_or(0.0, |s| plan.cycle_plans[s.navigation].surface_time_s)
    };
    let (used_at_fix_j, used_sigma_j) = consumption.used_now_j();
    let used_at_fix_j = used_at_fix_j.clamp(0.0, capacity_j);
    let at_fix = MissionState::from_surfacing(
        &plan,
        &SurfacingReport {
            time_s: fix.time_s + surface_time_at(segment_at_fix),
            position: fix.position,
            energy_used_j: used_at_fix_j,
            segment: segment_at_fix,
            dives: fix.dive,
            current_estimate: None,
            yos: None,
            speed_through_water_mps: None,
        },
    )?;

    // The next cycle from the fix without any current (through water) and with the uncorrected
    // consumption: what the next surfacing's dead reckoning and energy are compared with.
    let one = run_mission_guided(
        &plan,
        &observed,
        Environment::new(&still, inputs.bathymetry).with_density(density),
        at_fix.clone(),
        &mut NoSteps,
        Some(1),
        guidance,
    );
    let next_cycle = one.surfacings.first().map(|s| {
        // Arrival to arrival at the surface, as the glider's reports are timed.
        let duration_s = s.time_s - fix.time_s;
        let (north_m, east_m) = ned_between(fix.position, s.position);
        CyclePrediction {
            start_time_s: fix.time_s,
            start: fix.position,
            duration_s,
            through_water: Current {
                east_mps: east_m / duration_s,
                north_mps: north_m / duration_s,
            },
            energy_j: one.final_state.glider.energy.total_j() - used_at_fix_j,
            heading_deg: s.commanded_heading_deg,
        }
    });
    let cycle_s = next_cycle.map_or(DEFAULT_CYCLE_S, |c| c.duration_s.max(600.0));
    let speed_through_water_mps = one.final_state.speed_through_water_estimate_mps;

    // Where the forecast starts: the fix, or the end of the dive logged after it.
    let Start {
        from,
        position: start_position,
        segment: start_segment,
        used_j: start_used_j,
    } = forecast_start(
        &plan,
        inputs.currents,
        &fit,
        &AtFix {
            fix,
            segment: segment_at_fix,
            used_j: used_at_fix_j,
            used_sigma_j,
        },
        model.dive_after_fix.as_ref(),
        next_cycle,
        factor,
    );

    // The current over the next cycle at the start: the field, its mean correction and the tide.
    let next_dive_s = from.time_s + surface_time_at(start_segment);
    let steering_current = {
        let f = field_mean_over_cycle(
            inputs.currents,
            next_dive_s,
            start_position,
            next_dive_s + cycle_s,
            start_position,
            plan.segments
                .get(start_segment)
                .map_or(0.0, |s| plan.cycle_plans[s.navigation].z_bottom_m),
        );
        f + fit.residual_over(next_dive_s, next_dive_s + cycle_s)
    };
    let has_current = fit.cycles > 0
        || inputs.currents.current_at(next_dive_s, 0.0, start_position) != Current::ZERO;
    let current_model = CurrentModelView {
        steering: steering_current,
        mean_correction: correction,
        mean_sigma_mps: fit.mean_sigma_mps,
        tide_next_cycle: fit.tide_over(next_dive_s, next_dive_s + cycle_s),
        tides: fit.tides.clone(),
        cycles: fit.cycles,
        span_h: fit.span_h,
        reason: fit.reason.clone(),
    };

    let start_state = MissionState::from_surfacing(
        &plan,
        &SurfacingReport {
            time_s: next_dive_s,
            position: start_position,
            energy_used_j: start_used_j,
            segment: start_segment,
            dives: from.dive,
            current_estimate: has_current.then_some(steering_current),
            yos: None,
            speed_through_water_mps,
        },
    )?;
    Ok(Prepared {
        fix,
        consumption,
        factor,
        plan,
        buoyancy,
        glides,
        density,
        fit,
        correction,
        next_cycle,
        speed_through_water_mps,
        from,
        start_position,
        start_segment,
        next_dive_s,
        steering_current,
        has_current,
        current_model,
        start_state,
        used_sigma_j,
    })
}
