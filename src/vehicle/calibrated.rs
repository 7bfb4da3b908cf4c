//! A vehicle as the real glider was seen to behave: its consumption scaled by what it was seen
//! to use, and (from its telemetry) its glides as it flew them.
//!
//! The supervision service compares the battery a glider reports with what the model predicted
//! over the same cycles; the ratio becomes the consumption factor, so the forecast of the rest
//! of the mission uses the glider's own appetite rather than the datasheet's. Its logged dives
//! give how fast it really glides at each depth, which the forecast flies.

use super::{
    Activity, FlightError, FlightSolution, GlideDirection, NavigationPower, TransitionDurations,
    Vehicle, VerticalTarget,
};
use crate::vehicle::energy::{BatteryPack, Sensor};
use crate::vehicle::telemetry::{LoggedGlide, LoggedGlides};

/// `inner`, with every navigation power multiplied by `factor` (the payload's sensor powers
/// are resolved into the mission's plan, which scales them itself: the vehicle level does not
/// see them), and the glides logged in its recent dives when there are any.
pub struct AsObserved<'a> {
    pub inner: &'a dyn Vehicle,
    pub factor: f64,
    pub glides: Option<&'a LoggedGlides>,
}

impl Vehicle for AsObserved<'_> {
    fn logged_glide(&self, direction: GlideDirection, depth_m: f64) -> Option<LoggedGlide> {
        self.glides
            .and_then(|g| g.at(direction, depth_m))
            .or_else(|| self.inner.logged_glide(direction, depth_m))
    }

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

    fn logged_glide_solution(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        vertical_speed_mps: f64,
    ) -> Option<FlightSolution> {
        self.inner
            .logged_glide_solution(pitch_deg, direction, vertical_speed_mps)
    }

    fn buoyancy_terms(&self) -> crate::vehicle::BuoyancyTerms {
        self.inner.buoyancy_terms()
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
