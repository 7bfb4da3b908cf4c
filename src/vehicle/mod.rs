//! The glider level: what is specific to one kind of vehicle.
//!
//! The dive and mission levels talk to a vehicle only through the [`Vehicle`] trait: its steady
//! flight for a pitch and a vertical target, the durations of its buoyancy transitions, its
//! turning radius and what each phase costs in power. Supporting another glider (Slocum,
//! Seaglider) means another implementation of this trait and nothing else.

pub mod calibrated;
pub mod energy;
pub mod flight;
pub mod registry;
pub mod seaexplorer;
pub mod soc;
pub mod telemetry;

pub use energy::{ActivePhases, BatteryPack, Sensor};
pub use flight::{
    BuoyancyTerms, FlightError, FlightModel, FlightSolution, GlideDirection, GlideLaw,
    VerticalTarget,
};

use serde::{Deserialize, Serialize};

/// Navigation phases, numbered as the SeaExplorer numbers its `NavState`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Phase {
    /// 110: ballast to the dive setting, pitch down (at the surface or at the top turn-around).
    InflectDown,
    /// 100: steady descent.
    Descent,
    /// 118: ballast to the climb setting at the bottom turn-around, pitch up.
    InflectUp,
    /// 117: steady ascent.
    Ascent,
    /// 115: bladder inflated to the surface setting near the surface, mast out.
    Surfacing,
    /// 116: at the surface: GPS fix, Iridium, new orders.
    Surface,
}

impl Phase {
    pub const ALL: [Phase; 6] = [
        Phase::InflectDown,
        Phase::Descent,
        Phase::InflectUp,
        Phase::Ascent,
        Phase::Surfacing,
        Phase::Surface,
    ];

    /// The SeaExplorer `NavState` code.
    pub fn code(self) -> u16 {
        match self {
            Phase::InflectDown => 110,
            Phase::Descent => 100,
            Phase::InflectUp => 118,
            Phase::Ascent => 117,
            Phase::Surfacing => 115,
            Phase::Surface => 116,
        }
    }

    /// Where this phase stands in [`Phase::ALL`]: the index of per-phase arrays.
    pub fn index(self) -> usize {
        match self {
            Phase::InflectDown => 0,
            Phase::Descent => 1,
            Phase::InflectUp => 2,
            Phase::Ascent => 3,
            Phase::Surfacing => 4,
            Phase::Surface => 5,
        }
    }

    pub fn from_code(code: u16) -> Option<Phase> {
        Phase::ALL.into_iter().find(|p| p.code() == code)
    }

    pub fn name(self) -> &'static str {
        match self {
            Phase::InflectDown => "inflecting down",
            Phase::Descent => "going down",
            Phase::InflectUp => "inflecting up",
            Phase::Ascent => "going up",
            Phase::Surfacing => "surfacing",
            Phase::Surface => "transmitting",
        }
    }

    /// Underwater and heading for (or at) the bottom: where the altimeter is useful.
    pub fn is_diving(self) -> bool {
        matches!(self, Phase::InflectDown | Phase::Descent | Phase::InflectUp)
    }
}

/// Durations of the buoyancy transitions for one flight profile. Oil moves for the times of
/// the ballast formula, `T110 = (B_s − B_d)/I_d`, `T118 = (B_u − B_d)/I_u`,
/// `T115 = (B_s − B_u)/I_s`; a phase lasts that plus the vehicle's fixed settling time
/// (moving mass, checks), which the logs show.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TransitionDurations {
    /// 110 at the surface: surface ballast to the dive setting (phase length).
    pub inflect_down_at_surface_s: f64,
    /// Of which oil moves (the ballast formula).
    pub inflect_down_at_surface_pump_s: f64,
    /// 110 at the top turn-around of a multi-yo dive: climb setting to the dive setting.
    pub inflect_down_at_top_s: f64,
    pub inflect_down_at_top_pump_s: f64,
    /// 118: dive setting to the climb setting, pumping at depth.
    pub inflect_up_s: f64,
    pub inflect_up_pump_s: f64,
    /// 115: climb setting to the surface setting, pumping.
    pub surfacing_pump_s: f64,
    /// 115: the whole phase (pumping, then pitching nose down to raise the mast), during
    /// which the glider rises from the surfacing depth to the surface.
    pub surfacing_s: f64,
    /// Ballast at the surface, cc: where the first inflection starts and 115 ends.
    pub surface_ballast_cc: f64,
    /// Pitch of the sinking glider through the first inflection, degrees, when it is not the
    /// descent's.
    #[serde(default)]
    pub first_inflection_pitch_deg: Option<f64>,
}

/// Instantaneous power drawn by the vehicle's own systems (not the science payload), W.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct NavigationPower {
    /// Always-on electronics: controller, attitude sensors, compass.
    pub hotel_w: f64,
    /// Buoyancy engine: pump (growing with depth) or valve.
    pub buoyancy_w: f64,
    /// Moving mass shifting the pitch during transitions.
    pub moving_mass_w: f64,
    /// Roll actuator while turning.
    pub roll_w: f64,
    /// Altimeter, when the payload profile has it on and the glider is diving.
    pub altimeter_w: f64,
    /// GPS and Iridium/radio at the surface.
    pub communication_w: f64,
}

/// What the vehicle is doing during a step, for its power model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activity {
    pub phase: Phase,
    pub depth_m: f64,
    /// The buoyancy engine is moving oil during this step.
    pub pumping: bool,
    /// The heading is still turning toward the desired one.
    pub turning: bool,
    pub altimeter_on: bool,
    pub radio_on: bool,
}

/// The glider level of the simulator.
pub trait Vehicle: Send + Sync {
    /// Model name for summaries ("SeaExplorer").
    fn model_name(&self) -> &str;

    /// Steady-state flight for a pitch magnitude (degrees), a direction and a vertical target.
    fn steady_flight(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError>;

    /// The steady glide at a pitch and vertical speed as logged by a real dive, with no
    /// ballast limit (the glider flew it) and no trim: its `ballast_cc` is the net buoyancy the
    /// glide needed (what the trim is learned from), its horizontal speed what dead reckoning
    /// from the log uses. `None` where the model has no steady glide.
    fn logged_glide_solution(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        vertical_speed_mps: f64,
    ) -> Option<FlightSolution> {
        let target = VerticalTarget::VerticalSpeed {
            mps: vertical_speed_mps,
        };
        self.steady_flight(pitch_deg, direction, target)
            .ok()
            .map(|s| FlightSolution {
                ballast_cc: s.ballast_cc + self.buoyancy_terms().trim_for(direction),
                ..s
            })
    }

    /// How this glider was seen to glide at a depth in its recent dives, if a forecast was told
    /// (see [`calibrated::AsObserved`]); `None` for a vehicle flown from its model alone.
    fn logged_glide(
        &self,
        _direction: GlideDirection,
        _depth_m: f64,
    ) -> Option<telemetry::LoggedGlide> {
        None
    }

    /// The vehicle's buoyancy beyond its ballast command (trim, density and depth terms); a
    /// vehicle whose ballast commands are net buoyancy (a flight table) has none.
    fn buoyancy_terms(&self) -> BuoyancyTerms {
        BuoyancyTerms::default()
    }

    /// Transition durations for a descent and ascent solution.
    fn transitions(&self, descent: &FlightSolution, ascent: &FlightSolution)
    -> TransitionDurations;

    /// Turning radius used by the heading dynamics, m.
    fn turning_radius_m(&self) -> f64;

    /// Heading error (degrees) below which the glider counts as on course (no roll power).
    fn heading_deadband_deg(&self) -> f64;

    /// Deepest the vehicle may dive, m.
    fn depth_rating_m(&self) -> f64 {
        f64::INFINITY
    }

    /// Power drawn by the vehicle's own systems for an activity.
    fn navigation_power(&self, activity: &Activity) -> NavigationPower;

    /// The science sensors this vehicle can carry.
    fn sensors(&self) -> &[Sensor];

    /// The battery packs this vehicle can carry.
    fn battery_packs(&self) -> &[BatteryPack];

    /// The sensor of this name or, failing that, of this alias (a device name such as a
    /// SeaExplorer payload file's `AROD_FT`), ignoring ASCII case: a name wins over another
    /// sensor's alias.
    fn sensor(&self, name: &str) -> Option<&Sensor> {
        let sensors = self.sensors();
        sensors
            .iter()
            .find(|s| s.is_named(name))
            .or_else(|| sensors.iter().find(|s| s.has_alias(name)))
    }

    fn battery_pack(&self, name: &str) -> Option<&BatteryPack> {
        self.battery_packs()
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_phase_index_is_its_place_in_all_and_codes_round_trip() {
        for (i, p) in Phase::ALL.into_iter().enumerate() {
            assert_eq!(p.index(), i);
            assert_eq!(Phase::from_code(p.code()), Some(p));
        }
        assert_eq!(Phase::from_code(999), None);
    }
}
