//! What one cycle of a flight profile is to fly, solved once per segment: the glides, their
//! targets and laws, the transitions and the turn-around depths, and how time is stepped.

use crate::vehicle::{
    BuoyancyTerms, FlightSolution, GlideLaw, TransitionDurations, Vehicle, VerticalTarget,
};
use serde::{Deserialize, Serialize};

/// How time is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TimeStep {
    /// A fixed step (the glider's own sampling is 20 s), shortened to land on phase boundaries
    /// and on the end of a turn.
    Fixed { step_s: f64 },
    /// Steps that land on the current field's depth levels, on phase boundaries and on the end
    /// of a turn, never longer than `max_step_s`.
    Adaptive { max_step_s: f64 },
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::Adaptive { max_step_s: 300.0 }
    }
}

impl TimeStep {
    pub fn validate(&self) -> Result<(), String> {
        let (name, v) = match *self {
            TimeStep::Fixed { step_s } => ("step_s", step_s),
            TimeStep::Adaptive { max_step_s } => ("max_step_s", max_step_s),
        };
        if v.is_finite() && (0.1..=3600.0).contains(&v) {
            Ok(())
        } else {
            Err(format!("'{name}' must be between 0.1 and 3600 s, got {v}"))
        }
    }
}

/// Everything one cycle of a flight profile needs, solved once per segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CyclePlan {
    /// The steady glides at the surface in water of the reference density.
    pub descent: FlightSolution,
    pub ascent: FlightSolution,
    /// What the profile holds: a vertical speed (the glides keep it at every depth) or a
    /// ballast (the glides follow the net buoyancy as the water grows denser).
    pub descent_target: VerticalTarget,
    pub ascent_target: VerticalTarget,
    /// The glider's buoyancy beyond its ballast, and how its glides follow net buoyancy.
    pub buoyancy: BuoyancyTerms,
    pub descent_law: GlideLaw,
    pub ascent_law: GlideLaw,
    /// How the glider sinks through its first inflection (steeper than its glide).
    pub first_inflection_law: GlideLaw,
    pub transitions: TransitionDurations,
    /// Top turn-around depth between yos of a multi-yo dive, m.
    pub z_top_m: f64,
    /// Bottom turn-around depth, m.
    pub z_bottom_m: f64,
    /// Depth at which the ascent hands over to surfacing (115), m.
    pub z_surface_m: f64,
    /// Yos per surfacing (sr).
    pub yos_per_surfacing: u32,
    pub surface_time_s: f64,
    /// Distance above the seabed at which the altimeter makes the glider turn, m.
    pub altimeter_safety_m: f64,
}

/// Net buoyancy never taken closer to neutral than this in a glide that must go on, cc: a
/// glider trimmed nearly neutral still creeps rather than stopping the simulation.
pub(super) const MIN_GLIDE_NET_CC: f64 = 5.0;

impl CyclePlan {
    /// This profile with another surface ballast: the first inflection and 115 move the oil
    /// from or to it, so their pumping lasts in proportion to the swing.
    pub fn with_surface_ballast(&self, surface_ballast_cc: f64) -> CyclePlan {
        let t = &self.transitions;
        let scale = |pump_s: f64, old_swing: f64, new_swing: f64| {
            if old_swing > 0.0 {
                pump_s * new_swing.max(0.0) / old_swing
            } else {
                pump_s
            }
        };
        let old = t.surface_ballast_cc;
        let down = scale(
            t.inflect_down_at_surface_pump_s,
            old - self.descent.ballast_cc,
            surface_ballast_cc - self.descent.ballast_cc,
        );
        let up = scale(
            t.surfacing_pump_s,
            old - self.ascent.ballast_cc,
            surface_ballast_cc - self.ascent.ballast_cc,
        );
        let transitions = TransitionDurations {
            inflect_down_at_surface_s: t.inflect_down_at_surface_s
                - t.inflect_down_at_surface_pump_s
                + down,
            inflect_down_at_surface_pump_s: down,
            surfacing_s: t.surfacing_s - t.surfacing_pump_s + up,
            surfacing_pump_s: up,
            surface_ballast_cc,
            ..*t
        };
        CyclePlan {
            transitions,
            ..*self
        }
    }

    /// This profile flown by a glider with other buoyancy terms (a trim learned at sea): the
    /// glides at a ballast change speed, the glides at a vertical speed need another ballast.
    pub fn with_buoyancy(&self, vehicle: &dyn Vehicle, terms: BuoyancyTerms) -> CyclePlan {
        let surface = |s: &FlightSolution, target: VerticalTarget, law: &GlideLaw| {
            let mut s = *s;
            match target {
                VerticalTarget::Ballast { cc } => {
                    let sign = -s.direction.depth_sign();
                    let net = ((cc + terms.trim_for(s.direction)) * sign).max(MIN_GLIDE_NET_CC);
                    let (u, w) = law.speeds_mps(net);
                    s.horizontal_speed_mps = u;
                    s.vertical_speed_mps = w;
                    s.speed_mps = u.hypot(w);
                }
                VerticalTarget::VerticalSpeed { .. } => {
                    s.ballast_cc +=
                        self.buoyancy.trim_for(s.direction) - terms.trim_for(s.direction);
                }
            }
            s
        };
        let descent = surface(&self.descent, self.descent_target, &self.descent_law);
        let ascent = surface(&self.ascent, self.ascent_target, &self.ascent_law);
        CyclePlan {
            descent,
            ascent,
            buoyancy: terms,
            transitions: vehicle.transitions(&descent, &ascent),
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::{plan, seaexplorer, vertical_speed_plan};
    use super::*;
    use crate::vehicle::GlideDirection;

    #[test]
    fn time_steps_are_a_tenth_of_a_second_to_an_hour() {
        for ok in [0.1, 20.0, 3600.0] {
            assert!(TimeStep::Fixed { step_s: ok }.validate().is_ok());
            assert!(TimeStep::Adaptive { max_step_s: ok }.validate().is_ok());
        }
        let e = TimeStep::Fixed { step_s: 0.05 }.validate().unwrap_err();
        assert!(e.contains("'step_s'") && e.contains("0.05"), "{e}");
        let e = TimeStep::Adaptive {
            max_step_s: f64::NAN,
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("'max_step_s'"), "{e}");
        assert!(TimeStep::Fixed { step_s: 3600.5 }.validate().is_err());
    }

    #[test]
    fn another_surface_ballast_pumps_in_proportion_to_the_swing() {
        let g = seaexplorer();
        let p = vertical_speed_plan(&g, 500.0, 1);
        let t = p.transitions;
        let swing_down = t.surface_ballast_cc - p.descent.ballast_cc;
        let swing_up = t.surface_ballast_cc - p.ascent.ballast_cc;
        assert!(swing_down > 0.0 && swing_up > 0.0, "{t:?}");
        // A surface ballast halfway from the climb setting to the old one: half the oil to
        // pump in 115, and the dive's swing shorter by as much.
        let surface_cc = p.ascent.ballast_cc + 0.5 * swing_up;
        let u = p.with_surface_ballast(surface_cc).transitions;
        let pump_up = 0.5 * t.surfacing_pump_s;
        assert!((u.surfacing_pump_s - pump_up).abs() < 1e-9, "{u:?}");
        assert!((u.surfacing_s - (t.surfacing_s - t.surfacing_pump_s + pump_up)).abs() < 1e-9);
        let pump_down =
            t.inflect_down_at_surface_pump_s * (swing_down - 0.5 * swing_up) / swing_down;
        assert!(
            (u.inflect_down_at_surface_pump_s - pump_down).abs() < 1e-9,
            "{u:?}"
        );
        let phase_down_s = t.inflect_down_at_surface_s - t.inflect_down_at_surface_pump_s;
        assert!((u.inflect_down_at_surface_s - (phase_down_s + pump_down)).abs() < 1e-9);
        assert_eq!(u.surface_ballast_cc, surface_cc);
        // The turn-arounds at depth do not move the surface's oil.
        assert_eq!(
            (u.inflect_up_s, u.inflect_down_at_top_s),
            (t.inflect_up_s, t.inflect_down_at_top_s)
        );
        // A surface ballast below the dive setting moves no oil down.
        let r = p.with_surface_ballast(p.descent.ballast_cc - 10.0);
        assert_eq!(r.transitions.inflect_down_at_surface_pump_s, 0.0);
    }

    #[test]
    fn another_trim_moves_the_ballast_of_a_speed_and_the_speed_of_a_ballast() {
        let g = seaexplorer();
        let p = vertical_speed_plan(&g, 500.0, 1);
        let terms = BuoyancyTerms {
            trim_cc: p.buoyancy.trim_cc + 40.0,
            ..p.buoyancy
        };
        // Holding a vertical speed, a glider 40 cc more buoyant needs 40 cc less ballast.
        let q = p.with_buoyancy(&g, terms);
        assert!((q.descent.ballast_cc - (p.descent.ballast_cc - 40.0)).abs() < 1e-9);
        assert!((q.ascent.ballast_cc - (p.ascent.ballast_cc - 40.0)).abs() < 1e-9);
        assert_eq!(q.descent.vertical_speed_mps, p.descent.vertical_speed_mps);
        assert_eq!(q.buoyancy, terms);
        // Holding a ballast, it sinks slower and climbs faster, along the same glide laws.
        let p = plan(
            &g,
            VerticalTarget::Ballast { cc: -200.0 },
            VerticalTarget::Ballast { cc: 200.0 },
            500.0,
            1,
        );
        let terms = BuoyancyTerms {
            trim_cc: p.buoyancy.trim_cc + 40.0,
            ..p.buoyancy
        };
        let q = p.with_buoyancy(&g, terms);
        let down = -(-200.0 + terms.trim_for(GlideDirection::Descent));
        let up = 200.0 + terms.trim_for(GlideDirection::Ascent);
        let (u, w) = p.descent_law.speeds_mps(down);
        assert!((q.descent.vertical_speed_mps - w).abs() < 1e-12);
        assert!((q.descent.horizontal_speed_mps - u).abs() < 1e-12);
        assert!((q.ascent.vertical_speed_mps - p.ascent_law.speeds_mps(up).1).abs() < 1e-12);
        assert!(q.descent.vertical_speed_mps < p.descent.vertical_speed_mps);
        assert!(q.ascent.vertical_speed_mps > p.ascent.vertical_speed_mps);
        assert!((q.descent.ballast_cc + 200.0).abs() < 1e-9);
    }
}
