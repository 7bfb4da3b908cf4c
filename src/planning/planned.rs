//! Every planner's answer as a mission plan: the nodes in the order to visit, each leg with the
//! profile to fly it, written as a plan (waypoints, segments, a profile per segment) that the
//! simulator, the service and a SeaExplorer `.msn` all take; and the plan flown end to end to
//! confirm it, its real metrics beside the planner's estimate.

use super::graph::Node;
use crate::env::Environment;
use crate::mission::plan::{MissionPlan, Segment, Waypoint, WaypointRef};
use crate::mission::{MissionMetrics, MissionState, run_mission};
use crate::vehicle::Vehicle;
use chrono::{DateTime, Utc};
use serde::Serialize;

/// One leg of a planned path: the node to go to and the profile (by index in the template's
/// navigation profiles) to fly there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlannedLeg {
    /// Dense index of the target node.
    pub to: usize,
    pub profile: usize,
}

/// What the planner expected of a path, from its matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub duration_days: f64,
    pub energy_wh: f64,
    pub distance_km: f64,
}

/// A planned path's plan, its estimate, and what flying it showed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfirmedPlan {
    pub plan: MissionPlan,
    pub estimate: Estimate,
    pub flown: MissionMetrics,
    /// The mean current along the glider's way at its surfacings (the last cycle's estimate
    /// projected on the bearing to the target; positive: it helped), m/s.
    pub mean_along_track_current_mps: f64,
}

/// The mean, over a run's surfacings, of the current estimate along the bearing flown.
fn along_track_current_mps(surfacings: &[crate::mission::SurfacingRecord]) -> f64 {
    let along: f64 = surfacings
        .iter()
        .map(|s| {
            let c = s.current_estimate;
            let off = crate::geo::heading_difference_deg(s.bearing_deg, c.direction_deg());
            c.speed_mps() * off.to_radians().cos()
        })
        .sum();
    along / surfacings.len().max(1) as f64
}

/// The plan of a path from `start` (dense index) along `legs`: the template's pack, payload,
/// profiles, time step, compensation and limits; one waypoint per node visited (a node passed
/// twice is one waypoint, in two segments), with `validation_distance_m`.
pub fn path_plan(
    template: &MissionPlan,
    name: &str,
    start_time: DateTime<Utc>,
    nodes: &[Node],
    start: usize,
    legs: &[PlannedLeg],
    validation_distance_m: f64,
) -> MissionPlan {
    let mut order: Vec<usize> = vec![start];
    for leg in legs {
        if !order.contains(&leg.to) {
            order.push(leg.to);
        }
    }
    let waypoints = order
        .iter()
        .map(|&i| Waypoint {
            name: Some(nodes[i].name.clone()),
            lat_deg: nodes[i].lat_deg,
            lon_deg: nodes[i].lon_deg,
            validation_distance_m,
        })
        .collect();
    let payload = template
        .payload_profiles
        .first()
        .map(|p| p.name.clone())
        .unwrap_or_default();
    let mut at = start;
    let segments = legs
        .iter()
        .map(|leg| {
            let s = Segment {
                from: WaypointRef::Name(nodes[at].name.clone()),
                to: WaypointRef::Name(nodes[leg.to].name.clone()),
                navigation_profile: template.navigation_profiles[leg.profile].name.clone(),
                payload_profile: payload.clone(),
            };
            at = leg.to;
            s
        })
        .collect();
    let mut plan = template.clone();
    plan.name = name.to_string();
    plan.start_time = start_time;
    plan.start = Some(nodes[start].position());
    plan.waypoints = waypoints;
    plan.segments = segments;
    plan.payload_profiles.truncate(1);
    plan
}

/// The plan of a path from `start` along `legs`, leaving at the template's start time, flown
/// end to end ([`path_plan`] then [`confirm`]).
#[allow(clippy::too_many_arguments)]
pub fn fly_path(
    template: &MissionPlan,
    name: &str,
    nodes: &[Node],
    start: usize,
    legs: &[PlannedLeg],
    estimate: Estimate,
    validation_distance_m: f64,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Result<ConfirmedPlan, String> {
    let plan = path_plan(
        template,
        name,
        template.start_time,
        nodes,
        start,
        legs,
        validation_distance_m,
    );
    confirm(plan, estimate, vehicle, env)
}

/// Flies a planned path end to end and returns its metrics beside the estimate. The limits
/// are the template's, with room for the whole path: at least twice the estimate.
pub fn confirm(
    plan: MissionPlan,
    estimate: Estimate,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Result<ConfirmedPlan, String> {
    let mut plan = plan;
    // (`f64::max` ignores an unknown, NaN, estimate.)
    plan.limits.max_duration_days = plan
        .limits
        .max_duration_days
        .max(2.0 * estimate.duration_days + 1.0);
    let resolved = plan
        .validate(vehicle, "planned path")
        .map_err(|e| e.to_string())?;
    let result = run_mission(
        &resolved,
        vehicle,
        env,
        MissionState::at_launch(&resolved),
        &mut crate::dive::NoSteps,
    );
    Ok(ConfirmedPlan {
        plan,
        estimate,
        mean_along_track_current_mps: along_track_current_mps(&result.surfacings),
        flown: result.metrics,
    })
}

/// A route and the great-circle plan between the same two nodes, both flown, and which one is
/// the answer: the better as flown by the objective (time, or energy used), so a planned route
/// is never worse than flying straight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteChoice {
    pub route: ConfirmedPlan,
    pub great_circle: ConfirmedPlan,
    /// Why the great circle may not be flown (it crosses land, shallows or a no-go zone): then
    /// it is reported, never chosen.
    pub great_circle_blocked: Option<String>,
    pub route_wins: bool,
}

impl RouteChoice {
    pub fn chosen(&self) -> &ConfirmedPlan {
        if self.route_wins {
            &self.route
        } else {
            &self.great_circle
        }
    }
}

/// Flies a route's plan and the great circle (one segment, the template's first profile) and
/// keeps the better; a plan that does not complete loses to one that does, and a great circle
/// that is `blocked` (land, shallows, a no-go zone on the way) is never chosen.
#[allow(clippy::too_many_arguments)]
pub fn choose_route(
    template: &MissionPlan,
    nodes: &[Node],
    from: usize,
    to: usize,
    legs: &[PlannedLeg],
    estimate: Estimate,
    validation_distance_m: f64,
    by_energy: bool,
    blocked: Option<String>,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
) -> Result<RouteChoice, String> {
    let fly = |name: &str, legs: &[PlannedLeg], estimate: Estimate| {
        fly_path(
            template,
            name,
            nodes,
            from,
            legs,
            estimate,
            validation_distance_m,
            vehicle,
            env,
        )
    };
    let route = fly("planned route", legs, estimate)?;
    let straight = crate::geo::distance_m(nodes[from].position(), nodes[to].position());
    let great_circle = fly(
        "great circle",
        &[PlannedLeg { to, profile: 0 }],
        Estimate {
            // The matrix has no estimate of a leg it does not hold.
            duration_days: f64::NAN,
            energy_wh: f64::NAN,
            distance_km: straight / 1000.0,
        },
    )?;
    let score = |c: &ConfirmedPlan| {
        if c.flown.stop_reason != crate::mission::StopReason::PlanComplete {
            f64::INFINITY
        } else if by_energy {
            c.flown.battery_energy_wh - c.flown.energy_left_wh
        } else {
            c.flown.duration_days
        }
    };
    let route_wins = blocked.is_some() || score(&route) <= score(&great_circle);
    Ok(RouteChoice {
        route,
        great_circle,
        great_circle_blocked: blocked,
        route_wins,
    })
}
