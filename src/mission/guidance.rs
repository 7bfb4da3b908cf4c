//! Guidance: the heading a glider is sent at each surfacing. The mission loop asks a
//! [`Guidance`] and flies what it answers, so a router (a time-dependent route through a graph,
//! a heading scheduled per leg) plugs in without touching the loop.
//!
//! [`BearingWithCompensation`] is what a SeaExplorer's mission plan does: the bearing to the
//! target waypoint, corrected for the current felt over the last cycle
//! (`ΔH = asin(Vc sin β / Vx)`, docs/models.md §2) from the plan's `compensation.from_dive` on.

use super::{ResolvedPlan, compensated_heading_deg, compensation_speed_mps};
use crate::env::Current;
use crate::geo::{GeoPoint, heading_difference_deg, wrap_bearing_deg};

/// What guidance knows at a surfacing, before the next dive.
#[derive(Debug, Clone, Copy)]
pub struct Surfacing<'a> {
    pub plan: &'a ResolvedPlan,
    /// Index into `plan.segments` of the segment being flown.
    pub segment: usize,
    /// The dive about to start (1 for the first).
    pub dive: u32,
    pub time_s: f64,
    pub position: GeoPoint,
    /// The segment's target waypoint, and the bearing to it from `position`.
    pub target: GeoPoint,
    pub bearing_deg: f64,
    /// Mean current over the last cycle (dead reckoning against the fix), if there was one.
    pub current_estimate: Option<Current>,
    /// Mean speed through water over the last cycle, m/s.
    pub speed_through_water_estimate_mps: Option<f64>,
}

/// The heading to steer over the next cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct HeadingDecision {
    pub heading_deg: f64,
    /// `None` when the heading holds the track; otherwise why it cannot (a current stronger than
    /// the glider), and the heading is a best effort. The loop counts such cycles in a row and
    /// stops with the waypoint unreachable after the plan's `unreachable_after_cycles`.
    pub cannot_hold_track: Option<String>,
}

/// Chooses the heading at each surfacing. Implementations are pure: the same surfacing gives
/// the same heading (a mission resumed at any surfacing must fly as one run straight through).
pub trait Guidance: Sync {
    fn heading(&self, at: &Surfacing<'_>) -> HeadingDecision;
}

/// The bearing to the target, compensated for the last cycle's current when the plan says so.
#[derive(Debug, Clone, Copy, Default)]
pub struct BearingWithCompensation;

impl Guidance for BearingWithCompensation {
    fn heading(&self, at: &Surfacing<'_>) -> HeadingDecision {
        let plan = at.plan;
        let holds = |heading_deg| HeadingDecision {
            heading_deg,
            cannot_hold_track: None,
        };
        let compensate = plan.compensation.enabled && at.dive >= plan.compensation.from_dive;
        let Some(current) = at.current_estimate.filter(|_| compensate) else {
            return holds(at.bearing_deg);
        };
        let navigation = plan.segments[at.segment].navigation;
        let speed = compensation_speed_mps(
            plan.compensation.speed,
            &plan.cycle_plans[navigation],
            at.speed_through_water_estimate_mps,
        );
        if let Some(h) = compensated_heading_deg(at.bearing_deg, current, speed) {
            return holds(h);
        }
        let beta = heading_difference_deg(at.bearing_deg, current.direction_deg());
        // Mostly across the track, or mostly against it?
        let head_current = beta.abs() > 135.0;
        HeadingDecision {
            heading_deg: if head_current {
                // Best effort against a head current: straight at the waypoint.
                at.bearing_deg
            } else {
                // Best effort: straight into the cross-current's component.
                wrap_bearing_deg(at.bearing_deg - 90.0 * beta.signum())
            },
            cannot_hold_track: Some(format!(
                "the current ({:.2} m/s towards {:.0}°) is stronger than the glider's {:.2} m/s {}",
                current.speed_mps(),
                current.direction_deg(),
                speed,
                if head_current {
                    "against the track"
                } else {
                    "across the track"
                }
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dive::NoSteps;
    use crate::env::Environment;
    use crate::env::analytic::{DeepOcean, UniformCurrent};
    use crate::mission::{MissionState, run_mission, run_mission_guided};
    use crate::vehicle::seaexplorer::SeaExplorer;
    use std::sync::Mutex;

    /// The default guidance, recording what it was asked.
    struct Recording(Mutex<Vec<(u32, usize)>>);

    impl Guidance for Recording {
        fn heading(&self, at: &Surfacing<'_>) -> HeadingDecision {
            self.0.lock().unwrap().push((at.dive, at.segment));
            BearingWithCompensation.heading(at)
        }
    }

    /// Always the same heading, whatever the target.
    struct Fixed(f64);

    impl Guidance for Fixed {
        fn heading(&self, _: &Surfacing<'_>) -> HeadingDecision {
            HeadingDecision {
                heading_deg: self.0,
                cannot_hold_track: None,
            }
        }
    }

    #[test]
    fn the_loop_flies_what_guidance_answers_at_every_surfacing() {
        let vehicle = SeaExplorer::default_config();
        let mut plan = crate::mission::scenarios::nice_calvi();
        plan.limits.max_duration_days = 2.0;
        let plan = plan.validate(&vehicle, "nice-calvi").unwrap();
        let field = UniformCurrent(Current {
            east_mps: 0.05,
            north_mps: -0.03,
        });
        let env = Environment::new(&field, &DeepOcean);
        let default = run_mission(
            &plan,
            &vehicle,
            env,
            MissionState::at_launch(&plan),
            &mut NoSteps,
        );
        let recording = Recording(Mutex::new(Vec::new()));
        let asked = run_mission_guided(
            &plan,
            &vehicle,
            env,
            MissionState::at_launch(&plan),
            &mut NoSteps,
            None,
            &recording,
        );
        assert_eq!(asked, default);
        let calls = recording.0.into_inner().unwrap();
        assert_eq!(calls.len() as u32, default.metrics.dives);
        assert!(
            calls
                .iter()
                .enumerate()
                .all(|(k, &(dive, _))| dive == k as u32 + 1)
        );
        // Another guidance, another mission: due north instead of south-east to Calvi.
        let north = run_mission_guided(
            &plan,
            &vehicle,
            env,
            MissionState::at_launch(&plan),
            &mut NoSteps,
            None,
            &Fixed(0.0),
        );
        let start = plan.start;
        let end = north.final_state.glider.position;
        assert!(end.lat_deg > start.lat_deg + 0.1, "{end:?}");
        assert!(
            north
                .surfacings
                .iter()
                .all(|s| s.commanded_heading_deg == 0.0)
        );
    }

    #[test]
    fn a_current_stronger_than_the_glider_is_a_best_effort_with_its_reason() {
        let vehicle = SeaExplorer::default_config();
        let plan = crate::mission::scenarios::nice_calvi()
            .validate(&vehicle, "nice-calvi")
            .unwrap();
        let at = Surfacing {
            plan: &plan,
            segment: 0,
            dive: 5,
            time_s: plan.start_time_s,
            position: plan.start,
            target: plan.waypoints[plan.segments[0].to].0,
            bearing_deg: 90.0,
            current_estimate: Some(Current {
                east_mps: 0.0,
                north_mps: 2.0,
            }),
            speed_through_water_estimate_mps: None,
        };
        let d = BearingWithCompensation.heading(&at);
        // Straight into the cross-current's component: south.
        assert_eq!(d.heading_deg, 180.0);
        assert!(
            d.cannot_hold_track
                .as_deref()
                .is_some_and(|w| w.contains("across the track")),
            "{d:?}"
        );
    }
}
