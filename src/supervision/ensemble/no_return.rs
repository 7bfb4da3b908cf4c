//! The point of no return: the latest surfacing from which the glider can still reach a
//! recovery point (a waypoint, the launch, a safe harbour) with at least the critical battery.
//!
//! Each member, along its own forecast track, is turned back at a surfacing and flown to the
//! nearest recovery point it reaches (the same glider, water and draws as the member, from the
//! position, time and energy it had there). Its point of no return is the last surfacing of
//! its track from which that return ends with at least the critical battery, found by
//! bisection over the surfacings (a later turn-back has less battery and, flying away, farther
//! to go). At P90 the point is the 10th percentile of the members' points: nine members in ten
//! can still turn back then.

use super::Member;
use crate::dive::NoSteps;
use crate::env::Environment;
use crate::geo::GeoPoint;
use crate::mission::guidance::Guidance;
use crate::mission::plan::ResolvedSegment;
use crate::mission::{
    MissionState, ResolvedPlan, StopReason, SurfacingReport, TemplateCycles, run_mission_with,
};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};

/// A place the glider can be recovered at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RecoveryPoint {
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Within this distance the glider counts as there, m.
    pub validation_distance_m: f64,
}

/// A recovery point as a pilot names it: the launch, a waypoint of the plan, or a harbour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum RecoverySpec {
    /// Where the plan starts (1 km validation distance).
    Launch,
    /// A waypoint of the plan, by name, with its own validation distance.
    Waypoint(String),
    /// A place of its own.
    Harbour(Harbour),
}

/// A safe harbour (or a ship's station) to recover the glider at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Harbour {
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Within this distance the glider counts as there, m (default 1000).
    #[serde(default = "Harbour::default_distance_m")]
    pub validation_distance_m: f64,
}

impl Harbour {
    fn default_distance_m() -> f64 {
        1000.0
    }
}

impl RecoverySpec {
    /// The point this names on `plan`, or what is wrong with it.
    pub fn resolve(&self, plan: &ResolvedPlan) -> Result<RecoveryPoint, String> {
        let point = |name: &str, p: GeoPoint, r: f64| RecoveryPoint {
            name: name.to_string(),
            lat_deg: p.lat_deg,
            lon_deg: p.lon_deg,
            validation_distance_m: r,
        };
        match self {
            RecoverySpec::Launch => Ok(point("launch", plan.start, 1000.0)),
            RecoverySpec::Waypoint(name) => {
                let i = plan
                    .waypoint_names
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| {
                        format!(
                            "recovery waypoint `{name}` is not in the plan (its waypoints: {})",
                            plan.waypoint_names.join(", ")
                        )
                    })?;
                let (p, r) = plan.waypoints[i];
                Ok(point(name, p, r))
            }
            RecoverySpec::Harbour(h) => {
                let p = GeoPoint::new(h.lat_deg, h.lon_deg);
                if !p.is_valid() {
                    return Err(format!(
                        "recovery harbour `{}`: ({}, {}) is not a latitude and longitude",
                        h.name, h.lat_deg, h.lon_deg
                    ));
                }
                if !(h.validation_distance_m.is_finite() && h.validation_distance_m > 0.0) {
                    return Err(format!(
                        "recovery harbour `{}`: the validation distance must be positive, got {} m",
                        h.name, h.validation_distance_m
                    ));
                }
                Ok(point(&h.name, p, h.validation_distance_m))
            }
        }
    }
}

/// Where one member stands: when it can last turn back, and to where.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MemberNoReturn {
    /// The last surfacing (time, s) from which a return ends above the critical battery;
    /// `None` when not even the start can.
    pub last_s: Option<f64>,
    pub dive: Option<u32>,
    /// Index of the recovery point reached from there.
    pub recovery: Option<usize>,
    /// Even the last surfacing of the forecast can turn back: the point lies beyond it.
    pub beyond_forecast: bool,
    /// This surfacing is the member's last chance (or it has none): one more cycle away and
    /// it no longer gets back.
    pub turn_back_now: bool,
}

/// The point of no return at P90.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PointOfNoReturn {
    pub recovery_points: Vec<RecoveryPoint>,
    pub critical_percent: f64,
    /// The latest surfacing from which nine members in ten can still reach a recovery point
    /// with the critical battery, s since the Unix epoch and RFC 3339; `None` when more than
    /// one member in ten cannot even from the start.
    pub time_s: Option<f64>,
    pub time: Option<String>,
    /// The fraction of members that can return from the start.
    pub can_return_now: f64,
    /// The fraction of members still able to return at the end of their forecast (the point
    /// is beyond the mission for them).
    pub never_past: f64,
    /// The fraction of members for which this surfacing is the last chance to turn back (or
    /// that cannot return at all).
    pub turn_back_now: f64,
    /// The next cycle would take the glider past the point at P90: more than one member in ten
    /// must turn back now.
    pub next_cycle_crosses: bool,
    /// What the pilot is told when the next cycle crosses the point.
    pub warning: Option<crate::supervision::Warning>,
}

/// One surfacing of a member's track: time, position, energy used, segment, dives.
type TurnBack = (f64, GeoPoint, f64, usize, u32);

fn turn_backs(m: &Member) -> Vec<TurnBack> {
    let g = &m.start.glider;
    let capacity_j = m.plan.battery_energy_j;
    std::iter::once((
        g.time_s,
        g.position,
        g.energy.total_j(),
        m.start.segment,
        m.start.dives,
    ))
    .chain(m.result.surfacings.iter().map(|s| {
        (
            s.time_s,
            s.position,
            capacity_j * (1.0 - s.energy_left_percent / 100.0),
            s.segment,
            s.dive,
        )
    }))
    .collect()
}

/// Whether the member turned back at `at` reaches a recovery point with the critical battery,
/// and which (the first that does, in the order given).
fn returns_from(
    plan: &ResolvedPlan,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    guidance: &dyn Guidance,
    recovery: &[RecoveryPoint],
    critical_percent: f64,
    at: TurnBack,
) -> Option<usize> {
    let (time_s, position, used_j, segment, dives) = at;
    let profile = plan
        .segments
        .get(segment.min(plan.segments.len().saturating_sub(1)))
        .copied()?;
    for (i, r) in recovery.iter().enumerate() {
        let mut back = plan.clone();
        let target = back.waypoints.len();
        back.waypoints
            .push((GeoPoint::new(r.lat_deg, r.lon_deg), r.validation_distance_m));
        back.waypoint_names.push(r.name.clone());
        back.segments = vec![ResolvedSegment {
            from: profile.from,
            to: target,
            ..profile
        }];
        back.limits.stop_at_critical_battery = false;
        let Ok(state) = MissionState::from_surfacing(
            &back,
            &SurfacingReport {
                time_s,
                position,
                energy_used_j: used_j,
                segment: 0,
                dives,
                current_estimate: None,
                yos: None,
                speed_through_water_mps: None,
            },
        ) else {
            continue;
        };
        let r = run_mission_with(
            &back,
            vehicle,
            env,
            state,
            &mut NoSteps,
            None,
            guidance,
            &mut TemplateCycles::new(),
        );
        if r.metrics.stop_reason == StopReason::PlanComplete
            && r.metrics.energy_left_percent >= critical_percent
        {
            return Some(i);
        }
    }
    None
}

/// A member's point of no return along its own track, flown in its own water.
pub(super) fn member_no_return(
    m: &Member,
    vehicle: &dyn Vehicle,
    env: Environment<'_>,
    guidance: &dyn Guidance,
    recovery: &[RecoveryPoint],
) -> MemberNoReturn {
    let critical = m.plan.limits.critical_battery_percent;
    let track = turn_backs(m);
    let check = |i: usize| {
        returns_from(
            &m.plan, vehicle, env, guidance, recovery, critical, track[i],
        )
    };
    let Some(first) = check(0) else {
        return MemberNoReturn {
            last_s: None,
            dive: None,
            recovery: None,
            beyond_forecast: false,
            turn_back_now: true,
        };
    };
    // The last index that returns: `lo` does, everything after `hi` does not (or is untried).
    let (mut lo, mut lo_to) = (0usize, first);
    let mut hi = track.len() - 1;
    if let Some(to) = check(hi) {
        (lo, lo_to) = (hi, to);
    } else {
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            match check(mid) {
                Some(to) => (lo, lo_to) = (mid, to),
                None => hi = mid,
            }
        }
    }
    MemberNoReturn {
        last_s: Some(track[lo].0),
        dive: Some(track[lo].4),
        recovery: Some(lo_to),
        beyond_forecast: lo == track.len() - 1,
        turn_back_now: lo == 0 && track.len() > 1,
    }
}

/// The point of no return at P90 from the members' own points.
pub fn at_p90(
    points: &[MemberNoReturn],
    recovery: &[RecoveryPoint],
    critical_percent: f64,
) -> PointOfNoReturn {
    let n = points.len().max(1) as f64;
    // A member that cannot return from the start counts as past it already.
    let mut times: Vec<f64> = points
        .iter()
        .map(|p| p.last_s.unwrap_or(f64::NEG_INFINITY))
        .collect();
    times.sort_by(|a, b| a.total_cmp(b));
    let p10 = crate::stats::quantile_sorted(&times, 0.1);
    let time_s = p10.is_finite().then_some(p10);
    let share = |f: fn(&MemberNoReturn) -> bool| points.iter().filter(|p| f(p)).count() as f64 / n;
    let can_return_now = share(|p| p.last_s.is_some());
    let turn_back_now = share(|p| p.turn_back_now);
    // At P90: more than one member in ten past its point after one more cycle.
    let next_cycle_crosses = turn_back_now > 0.1;
    let names: Vec<&str> = recovery.iter().map(|r| r.name.as_str()).collect();
    let warning = next_cycle_crosses.then(|| crate::supervision::Warning {
        code: "point_of_no_return".into(),
        message: if can_return_now < 0.9 {
            format!(
                "{:.0} % of the ensemble cannot reach {} with {critical_percent:.0} % battery even turning back now",
                100.0 * (1.0 - can_return_now),
                names.join(" or ")
            )
        } else {
            format!(
                "the next cycle crosses the point of no return: after it, {:.0} % of the ensemble no longer reaches {} with {critical_percent:.0} % battery; turn back at this surfacing to keep nine chances in ten",
                100.0 * turn_back_now,
                names.join(" or ")
            )
        },
    });
    PointOfNoReturn {
        recovery_points: recovery.to_vec(),
        critical_percent,
        time_s,
        time: time_s.map(crate::time::rfc3339),
        can_return_now,
        never_past: share(|p| p.beyond_forecast),
        turn_back_now,
        next_cycle_crosses,
        warning,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::guidance::BearingWithCompensation;
    use crate::mission::scenarios;
    use crate::supervision::ensemble::{EnsembleConfig, EnsembleInputs, fly_members};
    use crate::supervision::{Fix, ForecastInputs, ModelPriors, ModelState};
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn the_point_of_no_return_is_the_last_surfacing_that_still_gets_home() {
        let vehicle = SeaExplorer::default_config();
        let plan = scenarios::nice_calvi();
        let sea = scenarios::ligurian_sea_for(&plan);
        let mut resolved = plan.validate(&vehicle, "nice-calvi").unwrap();
        // A third of the pack left: Calvi is reached, home from Calvi is not.
        resolved.initial_energy_used_j = 0.67 * resolved.battery_energy_j;
        resolved.limits.stop_at_critical_battery = false;
        let mut priors = ModelPriors::default();
        priors.consumption.factor_sigma = 0.0;
        priors.consumption.initial_charge_sigma_percent = 0.0;
        priors.buoyancy.trim_sigma_cc = 0.0;
        // No bias of the field either: the members fly the field itself.
        priors.current.mean_sigma_mps = 1e-12;
        let mut model = ModelState::new(priors);
        model.assimilate(&resolved, &Fix::launch(&resolved));
        let home = [RecoveryPoint {
            name: "Nice".into(),
            lat_deg: resolved.start.lat_deg,
            lon_deg: resolved.start.lon_deg,
            validation_distance_m: 2000.0,
        }];
        let inputs = EnsembleInputs {
            forecast: ForecastInputs {
                plan: &resolved,
                vehicle: &vehicle,
                currents: &sea,
                bathymetry: &sea,
            },
            other_currents: &[],
            density: None,
            recovery: &home,
        };
        let config = EnsembleConfig {
            members: 3,
            current_sigma_mps: Some(0.0),
            surface_time_sigma_s: 0.0,
            gps_sigma_m: 0.0,
            ..EnsembleConfig::default()
        };
        let (members, _) = fly_members(&inputs, &model, &config, &BearingWithCompensation).unwrap();
        let m = &members[0];
        let found = m.no_return.unwrap();
        // Brute force: every surfacing of the track turned back, in the member's own water (no
        // error drawn: the field itself).
        let env = Environment::new(&sea, &sea);
        let track = turn_backs(m);
        let ok: Vec<bool> = track
            .iter()
            .map(|&at| {
                returns_from(
                    &m.plan,
                    &vehicle,
                    env,
                    &BearingWithCompensation,
                    &home,
                    15.0,
                    at,
                )
                .is_some()
            })
            .collect();
        let last = ok.iter().rposition(|&b| b).expect("home from the start");
        assert!(ok[..=last].iter().all(|&b| b), "{ok:?}");
        assert!(
            last > 0 && last + 1 < track.len(),
            "{last} of {}",
            track.len()
        );
        assert_eq!(found.last_s, Some(track[last].0));
        assert!(!found.beyond_forecast);
        // At P90 over identical members, the members' own point.
        let p = at_p90(
            &members
                .iter()
                .filter_map(|m| m.no_return)
                .collect::<Vec<_>>(),
            &home,
            15.0,
        );
        assert_eq!(p.time_s, found.last_s);
        assert_eq!((p.can_return_now, p.never_past), (1.0, 0.0));
        // From the start, home is several cycles off: no warning yet.
        assert!(!p.next_cycle_crosses && p.warning.is_none(), "{p:?}");
        // At the member's own last chance, every member must turn back.
        let last_chance = MemberNoReturn {
            turn_back_now: true,
            ..found
        };
        let p = at_p90(&[last_chance; 3], &home, 15.0);
        assert!(p.next_cycle_crosses);
        let w = p.warning.unwrap();
        assert_eq!(w.code, "point_of_no_return");
        assert!(w.message.contains("Nice"), "{}", w.message);
    }
}
