//! A plan resolved against a vehicle ([`MissionPlan::validate`]): the [`ResolvedPlan`] the
//! mission loop runs on, every name turned into an index and every profile into what the dive
//! level flies, and the variants of it a caller derives (a step budget, a trim learned at sea,
//! the surface settings and payload consumption a glider's logs show).

use super::payload::resolve_payload;
use super::profile::resolve_profile;
use super::{CurrentCompensation, Limits, MissionPlan, PlanError};
use crate::dive::{CyclePlan, PayloadPower, TimeStep};
use crate::geo::{GeoPoint, PositionUpdate};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};

impl MissionPlan {
    /// Checks the plan against a vehicle and returns what the simulation runs on.
    pub fn validate(&self, vehicle: &dyn Vehicle, origin: &str) -> Result<ResolvedPlan, PlanError> {
        let err = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        let pack = self.check_rules(vehicle, origin)?;

        let mut cycle_plans = Vec::with_capacity(self.navigation_profiles.len());
        for (i, p) in self.navigation_profiles.iter().enumerate() {
            let plan = resolve_profile(p, vehicle).map_err(|(field, message)| {
                err(
                    format!("navigation_profiles[{i}] ('{}').{field}", p.name),
                    message,
                )
            })?;
            cycle_plans.push(plan);
        }
        let mut payloads = Vec::with_capacity(self.payload_profiles.len());
        for (i, p) in self.payload_profiles.iter().enumerate() {
            let payload = resolve_payload(p, vehicle).map_err(|(field, message)| {
                err(
                    format!("payload_profiles[{i}] ('{}').{field}", p.name),
                    message,
                )
            })?;
            payloads.push(payload);
        }
        let route = self.resolve_route(origin)?;
        Ok(ResolvedPlan {
            name: self.name.clone(),
            start_time_s: self.start_time.timestamp_millis() as f64 / 1000.0,
            start: route.start,
            waypoints: route.waypoints,
            waypoint_names: route.waypoint_names,
            cycle_plans,
            profile_names: self
                .navigation_profiles
                .iter()
                .map(|p| p.name.clone())
                .collect(),
            payloads,
            segments: route.segments,
            battery_energy_j: pack.energy_j(),
            battery_pack: pack.name.clone(),
            initial_energy_used_j: pack.energy_j() * (1.0 - self.initial_charge_percent / 100.0),
            seed: self.seed,
            time_step: self.time_step,
            position_update: self.position_update,
            compensation: self.current_compensation,
            limits: self.limits,
            step_budget: None,
        })
    }
}

/// A segment with its references resolved to indices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResolvedSegment {
    pub from: usize,
    pub to: usize,
    pub navigation: usize,
    pub payload: usize,
}

/// A validated plan, in the form the mission loop runs on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedPlan {
    pub name: String,
    pub start_time_s: f64,
    pub start: GeoPoint,
    /// Position and validation distance (m), in the plan's order; when the first segment flies
    /// from the launch position, that position comes last, named `start` (it is never a target).
    pub waypoints: Vec<(GeoPoint, f64)>,
    pub waypoint_names: Vec<String>,
    pub cycle_plans: Vec<CyclePlan>,
    pub profile_names: Vec<String>,
    pub payloads: Vec<PayloadPower>,
    pub segments: Vec<ResolvedSegment>,
    pub battery_pack: String,
    pub battery_energy_j: f64,
    pub initial_energy_used_j: f64,
    pub seed: u64,
    pub time_step: TimeStep,
    pub position_update: PositionUpdate,
    pub compensation: CurrentCompensation,
    pub limits: Limits,
    /// Steps one run may take before it stops with [`crate::mission::StopReason::StepBudgetSpent`]
    /// (`None`: no bound). Not part of the plan: what a caller (the service) can afford.
    pub step_budget: Option<u64>,
}

impl ResolvedPlan {
    /// The same plan, its runs stopped after `steps` steps.
    pub fn with_step_budget(&self, steps: u64) -> ResolvedPlan {
        ResolvedPlan {
            step_budget: Some(steps),
            ..self.clone()
        }
    }

    /// The same plan flown by a glider with other buoyancy terms (a trim learned at sea).
    pub fn with_buoyancy(
        &self,
        vehicle: &dyn Vehicle,
        terms: crate::vehicle::BuoyancyTerms,
    ) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            *c = c.with_buoyancy(vehicle, terms);
        }
        plan
    }

    /// The same plan with the surface ballast the glider's logs show (a mission's own setting).
    pub fn with_surface_ballast(&self, surface_ballast_cc: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            *c = c.with_surface_ballast(surface_ballast_cc);
        }
        plan
    }

    /// The same plan with every profile's surface time set (as the glider's logs show it).
    pub fn with_surface_time(&self, surface_time_s: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for c in &mut plan.cycle_plans {
            c.surface_time_s = surface_time_s;
        }
        plan
    }

    /// The same plan with every payload power multiplied by `factor` (the observed
    /// consumption of a glider in operation against the model's).
    pub fn with_payload_power_scaled(&self, factor: f64) -> ResolvedPlan {
        let mut plan = self.clone();
        for payload in &mut plan.payloads {
            *payload = payload.scaled(factor);
        }
        plan
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{GPCTD_W, with_sensors};
    use crate::vehicle::Phase;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn scaling_a_plan_scales_every_band() {
        let plan = with_sensors(
            r#"[{ name = "GPCTD", zones = [{ until_depth_m = 100, phases = ["descent"] }] }]"#,
        )
        .unwrap();
        let r = plan.validate(&SeaExplorer::default_config(), "t").unwrap();
        let scaled = r.with_payload_power_scaled(1.5);
        assert!(
            (scaled.payloads[0].sensors_w_at(Phase::Descent, 50.0) - 1.5 * GPCTD_W).abs() < 1e-15
        );
        assert_eq!(scaled.payloads[0].sensors_w_at(Phase::Descent, 150.0), 0.0);
    }
}
