//! What a leg costs: the [`TravelCost`] trait a planner asks, answered by flying the leg with the
//! full simulator ([`SimulatedCost`]: glider, profile, payload, currents, seabed, heading
//! compensation) or by the closed-form crossing of a uniform current ([`ClosedFormCost`], for
//! quick estimates and as the oracle of the simulated one).

use crate::env::{Current, CurrentField, Environment};
use crate::geo::{GeoPoint, distance_and_bearing};
use crate::mission::plan::ResolvedSegment;
use crate::mission::{MissionState, ResolvedPlan, StopReason, run_mission};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};

/// What one leg took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeCost {
    /// From the departure to the end of the cycle in which the target was reached (when the
    /// glider is ready to leave for the next one), s.
    pub time_s: f64,
    pub energy_wh: f64,
    pub distance_water_m: f64,
    pub distance_ground_m: f64,
}

/// What a planner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    Time,
    Energy,
    DistanceWater,
    DistanceGround,
}

impl Criterion {
    pub const ALL: [Criterion; 4] = [
        Criterion::Time,
        Criterion::Energy,
        Criterion::DistanceWater,
        Criterion::DistanceGround,
    ];

    /// The value of this criterion in a leg's cost.
    pub fn of(self, c: &EdgeCost) -> f64 {
        match self {
            Criterion::Time => c.time_s,
            Criterion::Energy => c.energy_wh,
            Criterion::DistanceWater => c.distance_water_m,
            Criterion::DistanceGround => c.distance_ground_m,
        }
    }

    /// The column name, with its unit.
    pub fn column(self) -> &'static str {
        match self {
            Criterion::Time => "time_s",
            Criterion::Energy => "energy_wh",
            Criterion::DistanceWater => "distance_water_m",
            Criterion::DistanceGround => "distance_ground_m",
        }
    }
}

impl std::str::FromStr for Criterion {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "time" => Ok(Self::Time),
            "energy" => Ok(Self::Energy),
            "distance-water" => Ok(Self::DistanceWater),
            "distance-ground" | "distance" => Ok(Self::DistanceGround),
            _ => Err(format!(
                "objective '{s}': give time, energy, distance-water or distance-ground"
            )),
        }
    }
}

/// Why a leg could not be flown.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeFailure {
    pub reason: String,
}

/// The cost of flying from one point to another with a profile, leaving at a time.
pub trait TravelCost: Sync {
    /// The navigation profiles this cost knows, by name; `profile` indexes them.
    fn profiles(&self) -> &[String];

    fn travel(
        &self,
        from: GeoPoint,
        to: GeoPoint,
        profile: usize,
        depart_s: f64,
    ) -> Result<EdgeCost, EdgeFailure>;
}

/// The slowest progress over ground a leg may make before it counts as not flyable, m/s: a
/// glider making less is being held by the current, and flying on would only spend the pack.
pub const MIN_GROUND_SPEED_MPS: f64 = 0.05;

/// Legs flown with the mission simulator.
///
/// Each leg is a one-segment mission from the departure node to the target node with the
/// template plan's profile, payload, time step, compensation and limits, its own validation
/// distance for the target. The glider starts with the depth-mean current at the departure node
/// as its current estimate, and the speed through water its profile makes as its speed estimate
/// (both as a glider that has just flown there knows them), so the first dive is compensated
/// like the others.
pub struct SimulatedCost<'a> {
    vehicle: &'a dyn Vehicle,
    env: Environment<'a>,
    template: ResolvedPlan,
    /// The target's validation distance, m.
    validation_distance_m: f64,
    /// The template's payload profile flown on every leg.
    payload: usize,
    profiles: Vec<String>,
    /// The mean speed through water of one cycle of each profile (in still, deep water).
    speed_through_water_mps: Vec<Option<f64>>,
}

impl<'a> SimulatedCost<'a> {
    /// Legs flown with every navigation profile of `template`, its first payload profile.
    pub fn new(
        vehicle: &'a dyn Vehicle,
        env: Environment<'a>,
        template: &ResolvedPlan,
        validation_distance_m: f64,
    ) -> Self {
        let mut plan = template.clone();
        plan.limits.stop_at_critical_battery = false;
        plan.initial_energy_used_j = 0.0;
        let mut cost = Self {
            vehicle,
            env,
            profiles: plan.profile_names.clone(),
            template: plan,
            validation_distance_m,
            payload: 0,
            speed_through_water_mps: Vec::new(),
        };
        cost.speed_through_water_mps = (0..cost.profiles.len())
            .map(|p| cost.cycle_speed_mps(p))
            .collect();
        cost
    }

    /// One cycle of a profile towards a far target in still, deep water: its mean speed
    /// through water.
    fn cycle_speed_mps(&self, profile: usize) -> Option<f64> {
        let from = GeoPoint::new(0.0, 0.0);
        let to = crate::geo::destination(from, 90.0, 200_000.0);
        let plan = self.leg_plan(from, to, profile, self.template.start_time_s);
        let water = crate::env::analytic::still_water();
        let calm = Environment::new(&water, &crate::env::analytic::DeepOcean)
            .with_density(self.env.density);
        let r = crate::mission::run_mission_cycles(
            &plan,
            self.vehicle,
            calm,
            MissionState::at_launch(&plan),
            &mut crate::dive::NoSteps,
            Some(1),
        );
        r.final_state.speed_through_water_estimate_mps
    }

    /// The one-segment plan of a leg.
    fn leg_plan(
        &self,
        from: GeoPoint,
        to: GeoPoint,
        profile: usize,
        depart_s: f64,
    ) -> ResolvedPlan {
        let (d, _) = distance_and_bearing(from, to);
        let mut plan = self.template.clone();
        plan.name = "leg".into();
        plan.start = from;
        plan.start_time_s = depart_s;
        plan.waypoints = vec![(to, self.validation_distance_m), (from, 0.0)];
        plan.waypoint_names = vec!["target".into(), "start".into()];
        plan.segments = vec![ResolvedSegment {
            from: 1,
            to: 0,
            navigation: profile,
            payload: self.payload,
        }];
        plan.limits.max_duration_days = (d / MIN_GROUND_SPEED_MPS).max(86_400.0) / 86_400.0;
        plan
    }
}

/// The mean current over a profile's depth range at a place and time (8 levels).
fn depth_mean_current(
    field: &dyn CurrentField,
    time_s: f64,
    position: GeoPoint,
    top_m: f64,
    bottom_m: f64,
) -> Current {
    const LEVELS: usize = 8;
    let (mut e, mut n) = (0.0, 0.0);
    for k in 0..LEVELS {
        let z = top_m + (bottom_m - top_m) * (k as f64 + 0.5) / LEVELS as f64;
        let c = field.current_at(time_s, z, position);
        e += c.east_mps;
        n += c.north_mps;
    }
    Current {
        east_mps: e / LEVELS as f64,
        north_mps: n / LEVELS as f64,
    }
}

impl TravelCost for SimulatedCost<'_> {
    fn profiles(&self) -> &[String] {
        &self.profiles
    }

    fn travel(
        &self,
        from: GeoPoint,
        to: GeoPoint,
        profile: usize,
        depart_s: f64,
    ) -> Result<EdgeCost, EdgeFailure> {
        if profile >= self.profiles.len() {
            return Err(EdgeFailure {
                reason: format!("no navigation profile #{profile}"),
            });
        }
        let plan = self.leg_plan(from, to, profile, depart_s);
        let cycle = &plan.cycle_plans[profile];
        let mut state = MissionState::at_launch(&plan);
        state.current_estimate = Some(depth_mean_current(
            self.env.currents,
            depart_s,
            from,
            cycle.z_top_m.min(cycle.z_bottom_m),
            cycle.z_bottom_m,
        ));
        state.speed_through_water_estimate_mps = self.speed_through_water_mps[profile];
        let result = run_mission(
            &plan,
            self.vehicle,
            self.env,
            state,
            &mut crate::dive::NoSteps,
        );
        if result.metrics.stop_reason != StopReason::PlanComplete {
            return Err(EdgeFailure {
                reason: result.metrics.stop_reason.to_string(),
            });
        }
        let g = &result.final_state.glider;
        Ok(EdgeCost {
            time_s: g.time_s - depart_s,
            energy_wh: g.energy.total_j() / 3600.0,
            distance_water_m: g.distance_through_water_m,
            distance_ground_m: g.distance_over_ground_m,
        })
    }
}

/// The time-optimal constant-heading crossing of a uniform current (docs/models.md §4):
/// `1/T = [d·w + sqrt((d·w)² + |d|² (V² − |w|²))] / |d|²`, at a mean speed through water `V`,
/// spending a mean power. Legs end `validation_distance_m` short of the target, as flown legs do.
#[derive(Debug, Clone)]
pub struct ClosedFormCost {
    pub speed_through_water_mps: f64,
    pub current: Current,
    pub mean_power_w: f64,
    pub validation_distance_m: f64,
    pub profiles: Vec<String>,
}

impl ClosedFormCost {
    /// The crossing time of a displacement (north, east, m), or `None` when the current is too
    /// strong to make it.
    pub fn crossing_time_s(&self, north_m: f64, east_m: f64) -> Option<f64> {
        let v = self.speed_through_water_mps;
        let (wn, we) = (self.current.north_mps, self.current.east_mps);
        let d2 = north_m * north_m + east_m * east_m;
        if d2 == 0.0 {
            return Some(0.0);
        }
        let dw = north_m * wn + east_m * we;
        let disc = dw * dw + d2 * (v * v - (wn * wn + we * we));
        if disc < 0.0 {
            return None;
        }
        let inverse = (dw + disc.sqrt()) / d2;
        (inverse > 0.0).then(|| 1.0 / inverse)
    }
}

impl TravelCost for ClosedFormCost {
    fn profiles(&self) -> &[String] {
        &self.profiles
    }

    fn travel(
        &self,
        from: GeoPoint,
        to: GeoPoint,
        _profile: usize,
        _depart_s: f64,
    ) -> Result<EdgeCost, EdgeFailure> {
        let (d, bearing) = distance_and_bearing(from, to);
        let d = (d - self.validation_distance_m).max(0.0);
        let (north_m, east_m) = (
            d * bearing.to_radians().cos(),
            d * bearing.to_radians().sin(),
        );
        let t = self
            .crossing_time_s(north_m, east_m)
            .ok_or_else(|| EdgeFailure {
                reason: "the current is stronger than the glider across this leg".into(),
            })?;
        Ok(EdgeCost {
            time_s: t,
            energy_wh: self.mean_power_w * t / 3600.0,
            distance_water_m: self.speed_through_water_mps * t,
            distance_ground_m: d,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_form_matches_the_check_value() {
        // docs/models.md §4: 10 km east, 0.1 m/s north, V = 0.3 m/s → T = 35 355.34 s.
        let c = ClosedFormCost {
            speed_through_water_mps: 0.3,
            current: Current {
                east_mps: 0.0,
                north_mps: 0.1,
            },
            mean_power_w: 1.0,
            validation_distance_m: 0.0,
            profiles: vec!["p".into()],
        };
        let t = c.crossing_time_s(0.0, 10_000.0).unwrap();
        assert!((t - 35_355.34).abs() < 0.01, "{t}");
        // Against a current stronger than the glider there is no crossing.
        let strong = ClosedFormCost {
            current: Current {
                east_mps: -0.4,
                north_mps: 0.0,
            },
            ..c
        };
        assert!(strong.crossing_time_s(0.0, 10_000.0).is_none());
        assert!(strong.crossing_time_s(0.0, -10_000.0).unwrap() > 0.0);
    }
}
