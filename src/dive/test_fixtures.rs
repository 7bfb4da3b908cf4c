//! Cycle plans of the shipped SeaExplorer, resolved as a mission plan resolves one, and a
//! cycle flown from them, shared by the dive's tests.

use super::{
    CycleCommand, CycleOutcome, CyclePlan, EnergyUsed, GliderState, PayloadPower, StepRecord,
    TimeStep, simulate_cycle,
};
use crate::env::{Bathymetry, CurrentField, Environment};
use crate::geo::{GeoPoint, PositionUpdate};
use crate::vehicle::seaexplorer::SeaExplorer;
use crate::vehicle::{GlideDirection, GlideLaw, Phase, Vehicle, VerticalTarget};

pub(super) fn seaexplorer() -> SeaExplorer {
    SeaExplorer::default_config()
}

/// A dive at 20° holding 0.15 m/s down and 0.12 m/s up (glides at a vertical speed), to
/// `z_bottom_m` with `yos` yos between 50 m and the bottom.
pub(super) fn vertical_speed_plan(vehicle: &dyn Vehicle, z_bottom_m: f64, yos: u32) -> CyclePlan {
    plan(
        vehicle,
        VerticalTarget::VerticalSpeed { mps: 0.15 },
        VerticalTarget::VerticalSpeed { mps: 0.12 },
        z_bottom_m,
        yos,
    )
}

/// A dive at 20° with these targets: surfacing from 5 m, 10 minutes at the surface, the
/// altimeter turning 20 m above the seabed.
pub(super) fn plan(
    vehicle: &dyn Vehicle,
    descent_target: VerticalTarget,
    ascent_target: VerticalTarget,
    z_bottom_m: f64,
    yos: u32,
) -> CyclePlan {
    let descent = vehicle
        .steady_flight(20.0, GlideDirection::Descent, descent_target)
        .unwrap();
    let ascent = vehicle
        .steady_flight(20.0, GlideDirection::Ascent, ascent_target)
        .unwrap();
    let buoyancy = vehicle.buoyancy_terms();
    let law = |s: &crate::vehicle::FlightSolution| {
        GlideLaw::through(s, s.ballast_cc + buoyancy.trim_for(s.direction))
    };
    CyclePlan {
        descent,
        ascent,
        descent_target,
        ascent_target,
        buoyancy,
        descent_law: law(&descent),
        ascent_law: law(&ascent),
        first_inflection_law: law(&descent),
        transitions: vehicle.transitions(&descent, &ascent),
        z_top_m: 50.0,
        z_bottom_m,
        z_surface_m: 5.0,
        yos_per_surfacing: yos,
        surface_time_s: 600.0,
        altimeter_safety_m: 20.0,
    }
}

/// When the test cycles start, Unix seconds.
pub(super) const START_S: f64 = 1.7e9;

/// Steer east, no waypoint, no energy levels, no deadline.
pub(super) fn command() -> CycleCommand {
    CycleCommand {
        dive: 1,
        desired_heading_deg: 90.0,
        target: None,
        energy_thresholds_j: [f64::INFINITY; 2],
        position_update: PositionUpdate::default(),
        deadline_s: f64::INFINITY,
    }
}

/// At the surface off Nice, heading east, nothing used yet.
pub(super) fn start() -> GliderState {
    GliderState {
        time_s: START_S,
        position: GeoPoint::new(43.0, 7.0),
        heading_deg: 90.0,
        energy: EnergyUsed::default(),
        distance_through_water_m: 0.0,
        distance_over_ground_m: 0.0,
    }
}

/// One cycle of `plan` through these currents over this seabed, its steps kept.
pub(super) fn fly(
    plan: &CyclePlan,
    currents: &dyn CurrentField,
    seabed: &dyn Bathymetry,
    altimeter_on: bool,
    command: &CycleCommand,
) -> (CycleOutcome, GliderState, Vec<StepRecord>) {
    let mut state = start();
    let mut steps = Vec::new();
    let payload = PayloadPower::uniform([0.5; 6], altimeter_on, false);
    let outcome = simulate_cycle(
        &seaexplorer(),
        Environment::new(currents, seabed),
        plan,
        &payload,
        TimeStep::Fixed { step_s: 20.0 },
        command,
        &mut state,
        &mut steps,
    );
    (outcome, state, steps)
}

/// The depth at the last step of the first run of a phase.
pub(super) fn depth_at_end_of(steps: &[StepRecord], phase: Phase) -> f64 {
    let first = steps.iter().position(|s| s.phase == phase).unwrap();
    let run = steps[first..].iter().take_while(|s| s.phase == phase);
    run.last().unwrap().depth_m
}
