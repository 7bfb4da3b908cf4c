//! How long the next step is: as long as the time-step mode allows, cut to land on the end of
//! the leg, on the current field's depth levels (adaptive mode), within a glide's depth step
//! where its speed follows the water's density, and on the end of a turn.

use super::TimeStep;
use super::legs::MIN_STEP_S;

/// Steps in depth of a glide at a ballast, m: its speed changes with the water's density (by
/// half over the first 200 m of a stratified ocean), so the step starts at 20 m and grows or
/// shrinks within these bounds as the speed changes more or less than it should over a step.
const BUOYANT_STEP_DEPTH_M: (f64, f64, f64) = (5.0, 20.0, 400.0);
/// The change of a glide's speed from a step's start to its middle that the midpoint rule
/// follows well: below the first the step doubles, above the second it halves.
const BUOYANT_STEP_CHANGE: (f64, f64) = (0.0025, 0.01);

/// The depth step a glide at a ballast starts with, m.
pub(super) const FIRST_GLIDE_STEP_M: f64 = BUOYANT_STEP_DEPTH_M.1;

/// The depth step of a glide at a ballast after a step over which its speed changed by
/// `change` (relative, start to middle), m: doubled when the speed hardly changed, halved
/// when it changed too much for the midpoint rule, within [`BUOYANT_STEP_DEPTH_M`].
pub(super) fn adapted_glide_step_m(glide_step_m: f64, change: f64) -> f64 {
    if change < BUOYANT_STEP_CHANGE.0 {
        (2.0 * glide_step_m).min(BUOYANT_STEP_DEPTH_M.2)
    } else if change > BUOYANT_STEP_CHANGE.1 {
        (0.5 * glide_step_m).max(BUOYANT_STEP_DEPTH_M.0)
    } else {
        glide_step_m
    }
}

/// What bounds the next step besides the time-step mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StepBounds {
    /// Time left in the leg, s.
    pub remaining_s: f64,
    /// The depth a glide's leg ends at (`None` for a timed leg), m.
    pub end_depth_m: Option<f64>,
    pub depth_m: f64,
    /// The vertical speed now, m/s, positive down.
    pub vertical_mps: f64,
    /// The depth step of a glide at a ballast, whose speed follows the water's density, m.
    pub glide_step_m: Option<f64>,
    /// Time until the turn under way ends, s.
    pub turn_s: Option<f64>,
}

/// The next step, s, and the depth it was cut to land on (a level, or the glide's end).
pub(super) fn step_length(step: TimeStep, levels_m: &[f64], b: &StepBounds) -> (f64, Option<f64>) {
    let w = b.vertical_mps;
    let cap_s = match step {
        TimeStep::Fixed { step_s } => step_s,
        TimeStep::Adaptive { max_step_s } => max_step_s,
    };
    let (mut dt, mut bound) = if b.remaining_s <= cap_s {
        (b.remaining_s, b.end_depth_m)
    } else {
        (cap_s, None)
    };
    if let (TimeStep::Adaptive { .. }, true) = (step, b.end_depth_m.is_some() && w != 0.0) {
        if let Some(level) = next_level_m(levels_m, b.depth_m, w > 0.0) {
            let to_level = (level - b.depth_m) / w;
            if to_level > MIN_STEP_S && to_level < dt {
                dt = to_level;
                bound = Some(level);
            }
        }
    }
    // A glide whose speed follows the water's density takes steps short enough in depth for
    // the midpoint rule to follow it (the density changes fastest near the surface).
    if let (Some(glide_step_m), true) = (b.glide_step_m, w != 0.0) {
        let dz_s = glide_step_m / w.abs();
        if dz_s < dt {
            dt = dz_s;
            bound = None;
        }
    }
    if let Some(turn_s) = b.turn_s {
        if turn_s < dt {
            dt = turn_s;
            bound = None;
        }
    }
    (dt.max(MIN_STEP_S), bound)
}

/// The next depth level strictly beyond `depth_m` in the direction of motion.
fn next_level_m(levels: &[f64], depth_m: f64, descending: bool) -> Option<f64> {
    const EPS: f64 = 1e-6;
    if descending {
        let i = levels.partition_point(|&z| z <= depth_m + EPS);
        levels.get(i).copied()
    } else {
        let i = levels.partition_point(|&z| z < depth_m - EPS);
        i.checked_sub(1).map(|i| levels[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEVELS_M: [f64; 4] = [0.0, 10.0, 50.0, 200.0];

    /// A descent at 0.2 m/s at 12 m, 1000 s from its end at 212 m.
    fn descent() -> StepBounds {
        StepBounds {
            remaining_s: 1000.0,
            end_depth_m: Some(212.0),
            depth_m: 12.0,
            vertical_mps: 0.2,
            glide_step_m: None,
            turn_s: None,
        }
    }

    #[test]
    fn levels_beyond_the_depth_in_the_direction_of_motion() {
        assert_eq!(next_level_m(&LEVELS_M, 12.0, true), Some(50.0));
        assert_eq!(next_level_m(&LEVELS_M, 12.0, false), Some(10.0));
        // On a level: the next one, not the same.
        assert_eq!(next_level_m(&LEVELS_M, 50.0, true), Some(200.0));
        assert_eq!(next_level_m(&LEVELS_M, 50.0, false), Some(10.0));
        assert_eq!(next_level_m(&LEVELS_M, 250.0, true), None);
        assert_eq!(next_level_m(&LEVELS_M, 0.0, false), None);
        assert_eq!(next_level_m(&[], 5.0, true), None);
    }

    #[test]
    fn a_step_is_capped_and_lands_on_a_level_or_the_end_of_its_leg() {
        let fixed = TimeStep::Fixed { step_s: 300.0 };
        let adaptive = TimeStep::Adaptive { max_step_s: 300.0 };
        // Fixed: the cap, and no depth to land on.
        assert_eq!(step_length(fixed, &LEVELS_M, &descent()), (300.0, None));
        // Adaptive: 50 m is 190 s away at 0.2 m/s.
        let (dt, bound) = step_length(adaptive, &LEVELS_M, &descent());
        assert!(
            (dt - 190.0).abs() < 1e-9 && bound == Some(50.0),
            "{dt} {bound:?}"
        );
        // Near its end, a step lands on the leg's end.
        let last = StepBounds {
            remaining_s: 40.0,
            ..descent()
        };
        assert_eq!(step_length(fixed, &LEVELS_M, &last), (40.0, Some(212.0)));
        // A timed leg lands on no depth, and ignores the levels.
        let timed = StepBounds {
            end_depth_m: None,
            remaining_s: 40.0,
            ..descent()
        };
        assert_eq!(step_length(adaptive, &LEVELS_M, &timed), (40.0, None));
    }

    #[test]
    fn a_glide_at_a_ballast_and_a_turn_shorten_the_step() {
        let fixed = TimeStep::Fixed { step_s: 300.0 };
        // A 20 m depth step at 0.2 m/s: 100 s, landing on no depth.
        let buoyant = StepBounds {
            glide_step_m: Some(20.0),
            ..descent()
        };
        assert_eq!(step_length(fixed, &LEVELS_M, &buoyant), (100.0, None));
        let turning = StepBounds {
            turn_s: Some(7.5),
            ..buoyant
        };
        assert_eq!(step_length(fixed, &LEVELS_M, &turning), (7.5, None));
        let tiny = StepBounds {
            remaining_s: 0.0,
            ..descent()
        };
        assert_eq!(step_length(fixed, &LEVELS_M, &tiny).0, MIN_STEP_S);
    }

    #[test]
    fn a_glides_depth_step_follows_how_fast_its_speed_changes() {
        assert_eq!(adapted_glide_step_m(20.0, 0.001), 40.0);
        assert_eq!(adapted_glide_step_m(20.0, 0.005), 20.0);
        assert_eq!(adapted_glide_step_m(20.0, 0.05), 10.0);
        assert_eq!(adapted_glide_step_m(300.0, 0.0), 400.0);
        assert_eq!(adapted_glide_step_m(6.0, 1.0), 5.0);
    }
}
