//! The forecast of the rest of a mission from what the model believes: the heading to steer,
//! the arrival at every waypoint, the end of the mission and what could go wrong.
//!
//! It flies the plan from the glider's latest state with what the model learned: the field
//! corrected by the mean of what it missed, the consumption scaled by the factor, the glides
//! at the trim and the surface time the logs showed ([`flown`]), in the water density the CTD
//! measured, from where the glider is now ([`start`]). Every heading, the one to steer now
//! ([`steering`]) and those of the rest of the mission, comes from a [`Guidance`], as in the
//! mission loop. What the pilot is warned of is in [`warnings`]; the answer's types in
//! [`answer`].

mod answer;
mod flown;
mod prepare;
mod start;
mod steering;
mod warnings;

pub use answer::{
    CurrentModelView, Forecast, ForecastStart, MissionEnd, PredictedDive, Steering, Warning,
    WaypointForecast,
};

use super::ModelState;
use crate::dive::NoSteps;
use crate::env::analytic::UniformCurrent;
use crate::env::{Bathymetry, Current, CurrentField, CurrentWithOffset, Environment};
use crate::geo::distance_and_bearing;
use crate::mission::guidance::{BearingWithCompensation, Guidance, Surfacing};
use crate::mission::{ResolvedPlan, StopReason, run_mission_guided};
use crate::time::rfc3339;
use crate::vehicle::Vehicle;
use crate::vehicle::calibrated::AsObserved;
pub(crate) use prepare::{Prepared, prepare};

/// Inputs of a forecast other than the model state.
pub struct ForecastInputs<'a> {
    pub plan: &'a ResolvedPlan,
    pub vehicle: &'a dyn Vehicle,
    pub currents: &'a dyn CurrentField,
    pub bathymetry: &'a dyn Bathymetry,
}

/// A cycle of this length is assumed before the model has predicted one, s.
const DEFAULT_CYCLE_S: f64 = 3.0 * 3600.0;

/// The forecast of the rest of the mission from the model's last fix, steered as a mission
/// plan steers ([`BearingWithCompensation`]).
pub fn forecast(inputs: &ForecastInputs<'_>, model: &ModelState) -> Result<Forecast, String> {
    forecast_guided(inputs, model, &BearingWithCompensation)
}

/// [`forecast`] with the heading at every surfacing, the one to steer now included, chosen by
/// `guidance`: the seam a router plugs into, as it does into the mission loop.
pub fn forecast_guided(
    inputs: &ForecastInputs<'_>,
    model: &ModelState,
    guidance: &dyn Guidance,
) -> Result<Forecast, String> {
    let Prepared {
        fix,
        consumption,
        factor,
        plan,
        buoyancy,
        glides,
        density,
        fit: _,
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
        used_sigma_j: _,
    } = prepare(inputs, model, guidance)?;
    let observed = AsObserved {
        inner: inputs.vehicle,
        factor: 1.0,
        glides,
    };
    let corrected = CurrentWithOffset {
        field: inputs.currents,
        offset: correction,
    };
    let still = UniformCurrent(Current::ZERO);
    let surface_time_at = |segment: usize| {
        plan.segments
            .get(segment)
            .map_or(0.0, |s| plan.cycle_plans[s.navigation].surface_time_s)
    };
    // The next dive's shape, through still water (its timing does not depend on the current).
    let mut timer = crate::dive::DiveTimer::starting_at(start_state.glider.time_s);
    let next = run_mission_guided(
        &plan,
        &observed,
        Environment::new(&still, inputs.bathymetry).with_density(density),
        start_state.clone(),
        &mut timer,
        Some(1),
        guidance,
    );
    let next_dive = (next.final_state.dives > start_state.dives).then(|| PredictedDive {
        underwater_s: timer.underwater_s(),
        descent_s: timer.phase_s(crate::vehicle::Phase::Descent),
        ascent_s: timer.phase_s(crate::vehicle::Phase::Ascent),
        descent_mps: timer.descent_mps(),
        ascent_mps: timer.ascent_mps(),
        max_depth_m: timer.max_depth_m,
    });
    let scaled_plan = plan.with_payload_power_scaled(factor);
    let scaled_vehicle = AsObserved {
        inner: inputs.vehicle,
        factor,
        glides,
    };
    let result = run_mission_guided(
        &scaled_plan,
        &scaled_vehicle,
        Environment::new(&corrected, inputs.bathymetry).with_density(density),
        start_state,
        &mut NoSteps,
        None,
        guidance,
    );
    let mut next_model = model.clone();
    next_model.next_cycle = next_cycle;

    let steering = plan.segments.get(start_segment).map(|s| {
        let (target, _) = plan.waypoints[s.to];
        let (distance_m, bearing_deg) = distance_and_bearing(start_position, target);
        // What the mission loop asks its guidance at the forecast's first surfacing.
        let at = Surfacing {
            plan: &plan,
            segment: start_segment,
            dive: from.dive.saturating_add(1),
            time_s: next_dive_s,
            position: start_position,
            target,
            bearing_deg,
            current_estimate: has_current.then_some(steering_current),
            speed_through_water_estimate_mps: speed_through_water_mps,
        };
        steering::steering(guidance, &at, distance_m)
    });

    // The hits come in the order the remaining segments are flown (a waypoint may come back).
    let mut hits = result.final_state.waypoints_hit.iter();
    let waypoints = plan.segments[start_segment..]
        .iter()
        .map(|s| {
            let (p, _) = plan.waypoints[s.to];
            let hit = hits.next().filter(|h| h.waypoint == s.to);
            let battery = hit.and_then(|h| {
                result
                    .surfacings
                    .iter()
                    .find(|r| r.dive == h.dive)
                    .map(|r| r.energy_left_percent)
            });
            WaypointForecast {
                index: s.to,
                name: plan.waypoint_names[s.to].clone(),
                lat_deg: p.lat_deg,
                lon_deg: p.lon_deg,
                arrival_time_s: hit.map(|h| h.time_s),
                arrival_time: hit.map(|h| rfc3339(h.time_s)),
                arrival_dive: hit.map(|h| h.dive),
                battery_left_percent: battery,
            }
        })
        .collect();

    let warnings = warnings::warnings(
        &plan,
        inputs,
        &result,
        &from,
        steering.as_ref(),
        steering_current,
    );

    let track = std::iter::once([
        from.time_s,
        from.lat_deg,
        from.lon_deg,
        from.battery_percent,
    ])
    .chain(result.surfacings.iter().map(|r| {
        [
            r.time_s,
            r.position.lat_deg,
            r.position.lon_deg,
            r.energy_left_percent,
        ]
    }))
    .collect();

    let m = &result.metrics;
    Ok(Forecast {
        start: fix,
        from,
        steering,
        current_estimate: has_current.then_some(steering_current),
        current_source: model.current_source,
        current_model,
        field_correction: correction,
        energy_factor: factor,
        energy_factor_sigma: Some(consumption.factor_sigma()),
        energy_cycles: consumption.cycles,
        energy_readings: consumption.readings,
        buoyancy,
        surface_time_s: surface_time_at(start_segment),
        next_dive,
        waypoints,
        end: MissionEnd {
            time_s: m.end_time_s,
            stop_reason: m.stop_reason.to_string(),
            plan_complete: matches!(m.stop_reason, StopReason::PlanComplete),
            dives: m.dives,
            energy_left_percent: m.energy_left_percent,
            energy_left_wh: m.energy_left_wh,
            distance_over_ground_km: m.distance_over_ground_km,
        },
        step_budget_spent: match m.stop_reason {
            StopReason::StepBudgetSpent { steps } => Some(steps),
            _ => None,
        },
        warnings,
        track,
        model: next_model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::analytic::DeepOcean;
    use crate::geo::{heading_difference_deg, offset_ned};
    use crate::mission::guidance::HeadingDecision;
    use crate::mission::scenarios;
    use crate::supervision::{CycleCurrent, EnergyReading, Fix};
    use crate::vehicle::seaexplorer::SeaExplorer;

    /// Due north, whatever the target and the current.
    struct DueNorth;

    impl Guidance for DueNorth {
        fn heading(&self, _: &Surfacing<'_>) -> HeadingDecision {
            HeadingDecision {
                heading_deg: 0.0,
                cannot_hold_track: None,
            }
        }
    }

    #[test]
    fn the_guidance_plugged_in_steers_the_whole_forecast() {
        let vehicle = SeaExplorer::default_config();
        let mut plan = scenarios::nice_calvi();
        plan.limits.max_duration_days = 2.0;
        let plan = plan.validate(&vehicle, "nice-calvi").unwrap();
        let field = UniformCurrent(Current {
            east_mps: 0.05,
            north_mps: -0.03,
        });
        let inputs = ForecastInputs {
            plan: &plan,
            vehicle: &vehicle,
            currents: &field,
            bathymetry: &DeepOcean,
        };
        let mut model = ModelState::default();
        model.assimilate(&plan, &Fix::launch(&plan));
        let default = forecast(&inputs, &model).unwrap();
        assert_eq!(
            forecast_guided(&inputs, &model, &BearingWithCompensation).unwrap(),
            default
        );
        let north = forecast_guided(&inputs, &model, &DueNorth).unwrap();
        let (towards_calvi, steered) = (default.steering.unwrap(), north.steering.unwrap());
        assert!(towards_calvi.heading_deg > 90.0, "{towards_calvi:?}");
        assert_eq!(steered.heading_deg, 0.0);
        assert_eq!(steered.bearing_deg, towards_calvi.bearing_deg);
        assert_eq!(
            steered.compensation_deg,
            heading_difference_deg(steered.bearing_deg, 0.0)
        );
        assert!(steered.solvable);
        // Not only the heading it answers: the next cycle it predicts and the rest it flies.
        assert_eq!(north.model.next_cycle.unwrap().heading_deg, 0.0);
        let end = north.track.last().unwrap();
        assert!(end[1] > plan.start.lat_deg + 0.1, "{end:?}");
        assert!(!north.end.plan_complete);
    }

    #[test]
    fn over_a_shelf_the_forecast_dives_as_deep_as_the_logged_dives() {
        let vehicle = SeaExplorer::default_config();
        let plan = scenarios::nice_calvi()
            .validate(&vehicle, "nice-calvi")
            .unwrap();
        let still = UniformCurrent(Current::ZERO);
        let inputs = ForecastInputs {
            plan: &plan,
            vehicle: &vehicle,
            currents: &still,
            bathymetry: &DeepOcean,
        };
        let mut model = ModelState::default();
        model.assimilate(&plan, &Fix::launch(&plan));
        let planned = forecast(&inputs, &model).unwrap().next_dive.unwrap();
        assert!(planned.max_depth_m > 900.0, "{planned:?}");
        // Three logged dives turned at 60 m (the altimeter over a shelf the bathymetry lacks).
        let mut learned = crate::supervision::BuoyancyEstimate::new(Default::default());
        for n in 1..=3 {
            learned.add_dive(&crate::vehicle::telemetry::MeasuredDive {
                dive: n,
                start_s: 0.0,
                end_s: 1.0,
                max_depth_m: 60.0,
                phases: Vec::new(),
                glides: Vec::new(),
                through_water_m: None,
                dead_reckoning_coverage: 0.0,
                glide_bins: Vec::new(),
                glider_dead_reckoned_end: None,
                voltage_v: None,
            });
        }
        model.buoyancy = Some(learned);
        let shelf = forecast(&inputs, &model).unwrap().next_dive.unwrap();
        assert!((shelf.max_depth_m - 60.0).abs() < 5.0, "{shelf:?}");
        assert!(shelf.underwater_s < 0.2 * planned.underwater_s);
        // A bathymetry that shows the shelf leaves the turn to the altimeter model.
        let flat = crate::env::analytic::FlatSeabed { depth_m: 95.0 };
        let with_seabed = ForecastInputs {
            bathymetry: &flat,
            ..inputs
        };
        let seen = forecast(&with_seabed, &model).unwrap().next_dive.unwrap();
        assert!((seen.max_depth_m - 65.0).abs() < 5.0, "{seen:?}");
    }

    #[test]
    fn a_strong_tide_over_one_cycle_does_not_make_the_waypoint_unreachable() {
        let vehicle = SeaExplorer::default_config();
        let plan = scenarios::nice_calvi()
            .validate(&vehicle, "nice-calvi")
            .unwrap();
        let still = UniformCurrent(Current::ZERO);
        let inputs = ForecastInputs {
            plan: &plan,
            vehicle: &vehicle,
            currents: &still,
            bathymetry: &DeepOcean,
        };
        let mut model = ModelState::default();
        model.assimilate(&plan, &Fix::launch(&plan));
        let f = forecast(&inputs, &model).unwrap();
        let launch = f.model.clone();
        // One cycle through 0.5 m/s straight against the track: a tide at its peak.
        let (_, bearing) = distance_and_bearing(plan.start, plan.waypoints[plan.segments[0].to].0);
        let against = (bearing + 180.0).to_radians();
        let mut model = launch.clone();
        let fix = Fix {
            time_s: plan.start_time_s + 3.0 * 3600.0,
            position: offset_ned(plan.start, 1000.0, 0.0),
            battery: Some(EnergyReading::from_percent(
                99.7,
                None,
                plan.battery_energy_j,
            )),
            dive: 1,
            segment: None,
            dead_reckoned: None,
            glider_current: None,
            heading_deg: None,
        };
        model.assimilate(&plan, &fix);
        model.currents.cycles.clear();
        model.currents.add(CycleCurrent {
            start_s: plan.start_time_s,
            end_s: fix.time_s,
            start: plan.start,
            end: fix.position,
            depth_m: 1000.0,
            observed: Current {
                east_mps: 0.5 * against.sin(),
                north_mps: 0.5 * against.cos(),
            },
        });
        let f = forecast(&inputs, &model).unwrap();
        assert!(
            f.warnings.iter().all(|w| w.code != "waypoint_unreachable"),
            "{:?}",
            f.warnings
        );
        assert!(f.end.plan_complete, "{}", f.end.stop_reason);
        assert!(
            f.current_model.mean_correction.speed_mps() < 0.4,
            "{:?}",
            f.current_model
        );
        assert!(
            f.current_model.reason.contains("tidal period"),
            "{}",
            f.current_model.reason
        );
    }
}
