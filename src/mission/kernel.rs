//! How the mission loop flies each cycle: every step through the full dive loop
//! ([`FullCycles`], what a single mission and its logs use), or from a cycle flown once and
//! reused wherever it holds ([`TemplateCycles`], for ensembles and large fleets, within 1 % of
//! the full loop over a mission: `tests/fast_cycles.rs`). The loop itself (guidance, waypoints,
//! limits) is the same for both.

use super::ResolvedPlan;
use super::plan::ResolvedSegment;
use crate::dive::{
    CycleCommand, CycleOutcome, CycleTemplate, GliderState, StepSink, fly_from_template,
    simulate_cycle,
};
use crate::env::Environment;
use crate::vehicle::Vehicle;

/// Flies one cycle of a segment from a state, which it advances.
pub trait CycleKernel {
    #[allow(clippy::too_many_arguments)] // each is a distinct input of the dive level
    fn fly_cycle(
        &mut self,
        plan: &ResolvedPlan,
        segment: ResolvedSegment,
        vehicle: &dyn Vehicle,
        env: Environment<'_>,
        command: &CycleCommand,
        state: &mut GliderState,
        sink: &mut dyn StepSink,
    ) -> CycleOutcome;
}

/// Every cycle through the full step loop, every step sent to the sink.
pub struct FullCycles;

impl CycleKernel for FullCycles {
    fn fly_cycle(
        &mut self,
        plan: &ResolvedPlan,
        segment: ResolvedSegment,
        vehicle: &dyn Vehicle,
        env: Environment<'_>,
        command: &CycleCommand,
        state: &mut GliderState,
        sink: &mut dyn StepSink,
    ) -> CycleOutcome {
        simulate_cycle(
            vehicle,
            env,
            &plan.cycle_plans[segment.navigation],
            &plan.payloads[segment.payload],
            plan.time_step,
            command,
            state,
            sink,
        )
    }
}

/// Cycles from a template of each navigation and payload profile pair, flown the first time
/// the pair is needed; a cycle the template does not hold (over a seabed the dive could meet,
/// cut by the deadline or the empty battery) flies through the full loop. Template cycles send
/// no steps to the sink.
#[derive(Debug, Clone, Default)]
pub struct TemplateCycles {
    templates: Vec<Option<CycleTemplate>>,
    /// Cycles flown from a template, and through the full loop.
    pub from_template: u32,
    pub full: u32,
}

impl TemplateCycles {
    pub fn new() -> Self {
        Self::default()
    }
}

impl CycleKernel for TemplateCycles {
    fn fly_cycle(
        &mut self,
        plan: &ResolvedPlan,
        segment: ResolvedSegment,
        vehicle: &dyn Vehicle,
        env: Environment<'_>,
        command: &CycleCommand,
        state: &mut GliderState,
        sink: &mut dyn StepSink,
    ) -> CycleOutcome {
        let key = segment.navigation * plan.payloads.len() + segment.payload;
        if self.templates.len() <= key {
            self.templates
                .resize(plan.cycle_plans.len() * plan.payloads.len(), None);
        }
        let template = self.templates[key].get_or_insert_with(|| {
            CycleTemplate::fly(
                vehicle,
                env.density,
                env.currents.depth_levels_m(),
                &plan.cycle_plans[segment.navigation],
                &plan.payloads[segment.payload],
                plan.time_step,
                command.position_update,
                state,
            )
        });
        if let Some(outcome) = fly_from_template(template, env, command, state) {
            self.from_template += 1;
            return outcome;
        }
        self.full += 1;
        FullCycles.fly_cycle(plan, segment, vehicle, env, command, state, sink)
    }
}
