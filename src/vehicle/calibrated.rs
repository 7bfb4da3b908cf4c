//! A vehicle whose consumption is scaled by what the real glider was seen to use.
//!
//! The supervision service compares the battery a glider reports with what the model predicted
//! over the same cycles; the ratio becomes this factor, so the forecast of the rest of the
//! mission uses the glider's own appetite rather than the datasheet's.

use super::{
    Activity, FlightError, FlightSolution, GlideDirection, NavigationPower, TransitionDurations,
    Vehicle, VerticalTarget,
};
use crate::vehicle::energy::{BatteryPack, Sensor};

/// `inner`, with every navigation power multiplied by `factor` (the payload's sensor powers
/// are resolved into the plan, so [`crate::mission::ResolvedPlan::with_payload_power_scaled`]
/// scales those).
pub struct ConsumptionScaled<'a> {
    pub inner: &'a dyn Vehicle,
    pub factor: f64,
}

impl Vehicle for ConsumptionScaled<'_> {
    fn model_name(&self) -> &str {
        self.inner.model_name()
    }

    fn steady_flight(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError> {
        self.inner.steady_flight(pitch_deg, direction, target)
    }

    fn transitions(
        &self,
        descent: &FlightSolution,
        ascent: &FlightSolution,
    ) -> TransitionDurations {
        self.inner.transitions(descent, ascent)
    }

    fn turning_radius_m(&self) -> f64 {
        self.inner.turning_radius_m()
    }

    fn heading_deadband_deg(&self) -> f64 {
        self.inner.heading_deadband_deg()
    }

    fn depth_rating_m(&self) -> f64 {
        self.inner.depth_rating_m()
    }

    fn navigation_power(&self, activity: &Activity) -> NavigationPower {
        let p = self.inner.navigation_power(activity);
        let k = self.factor;
        NavigationPower {
            hotel_w: p.hotel_w * k,
            buoyancy_w: p.buoyancy_w * k,
            moving_mass_w: p.moving_mass_w * k,
            roll_w: p.roll_w * k,
            altimeter_w: p.altimeter_w * k,
            communication_w: p.communication_w * k,
        }
    }

    fn sensors(&self) -> &[Sensor] {
        self.inner.sensors()
    }

    fn battery_packs(&self) -> &[BatteryPack] {
        self.inner.battery_packs()
    }
}
