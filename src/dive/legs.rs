//! The legs of a cycle: the SeaExplorer phases in order (110 → 100 → 118 → 117, `sr` times,
//! then 115 → 116), how each ends (after a time, or at a depth: the turn-arounds, the
//! surfacing depth, above or on the seabed) and how its speeds are found (`kinematics`).

use super::CyclePlan;
use crate::vehicle::{GlideDirection, GlideLaw, Phase, VerticalTarget};

/// How a leg ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LegKind {
    /// Lasts a time (110, 118, 115, 116), moving oil during the first `pump_s`.
    Timed { duration_s: f64, pump_s: f64 },
    /// Glides until a depth (100 to the bottom turn-around, 117 up to z_top or z_surface).
    ToDepth { depth_m: f64 },
}

/// How a leg's speeds are found at each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LegMotion {
    /// The leg's own speeds throughout (a vertical-speed profile, or the surface).
    Fixed,
    /// A steady glide at a ballast: the speeds follow the net buoyancy at each depth.
    AtBallast { ballast_cc: f64, law: GlideLaw },
    /// An inflection: the ballast moves from one setting to another while the oil is pumped
    /// (with the trim of the direction it leaves to that of the one it turns to); the glider
    /// sinks while it is heavy and rises while it is light, at the speed of the glide that net
    /// buoyancy gives, and makes no headway while its pitch changes. Net buoyancies at the
    /// surface (ballast plus trim), cc.
    Ramp(BallastRamp),
    /// 115: from the surfacing depth to the surface over the phase, gliding while it pumps.
    Rise,
}

/// One phase of a cycle: how it ends, its own speeds and whether the engine pumps in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Leg {
    pub phase: Phase,
    pub kind: LegKind,
    /// Horizontal speed through water, m/s.
    pub horizontal_mps: f64,
    /// Vertical speed, m/s, positive down.
    pub vertical_mps: f64,
    pub pumping: bool,
    pub motion: LegMotion,
}

impl Leg {
    /// Time left in the leg `in_leg_s` into it, s: a timed leg lands on the end of its pumping,
    /// then runs on to its end; a glide lasts until it reaches `end_depth_m` at `vertical_mps`
    /// (positive down), and is over if it moves away from it or not at all.
    pub(super) fn time_left_s(
        &self,
        in_leg_s: f64,
        depth_m: f64,
        end_depth_m: f64,
        vertical_mps: f64,
    ) -> f64 {
        match self.kind {
            LegKind::Timed { duration_s, pump_s } => {
                let left_s = duration_s - in_leg_s;
                let pump_left_s = pump_s - in_leg_s;
                if pump_left_s > MIN_STEP_S {
                    left_s.min(pump_left_s)
                } else {
                    left_s
                }
            }
            LegKind::ToDepth { .. } => {
                let dz = end_depth_m - depth_m;
                if dz * vertical_mps <= 0.0 || vertical_mps == 0.0 {
                    0.0
                } else {
                    dz / vertical_mps
                }
            }
        }
    }
}

/// Where a descent bound for `z_bottom_m` turns, over a seabed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BottomTurn {
    pub depth_m: f64,
    /// The altimeter turns it above the seabed, shallower than `z_bottom_m`.
    pub above_seabed: bool,
    /// That turn is shallower than the surfacing depth: too shallow to dive here.
    pub too_shallow: bool,
    /// Without an altimeter, it glides into a seabed shallower than `z_bottom_m`.
    pub seabed_ahead: bool,
}

impl BottomTurn {
    /// The shallower of `z_bottom_m` and the seabed less the altimeter's safety distance
    /// (`None` without an altimeter: the glider cannot see the seabed and meets it).
    pub(super) fn at(
        z_bottom_m: f64,
        seabed_m: Option<f64>,
        altimeter_safety_m: Option<f64>,
        z_surface_m: f64,
    ) -> Self {
        let mut turn = BottomTurn {
            depth_m: z_bottom_m,
            above_seabed: false,
            too_shallow: false,
            seabed_ahead: false,
        };
        match (seabed_m, altimeter_safety_m) {
            (Some(seabed), Some(safety_m)) => {
                let limit = seabed - safety_m;
                if limit < z_bottom_m {
                    turn.above_seabed = true;
                    turn.too_shallow = limit < z_surface_m;
                }
                turn.depth_m = z_bottom_m.min(limit);
            }
            (Some(seabed), None) if seabed < z_bottom_m => {
                turn.seabed_ahead = true;
                turn.depth_m = seabed.max(0.0);
            }
            _ => {}
        }
        turn
    }
}

/// An inflection's ballast ramp: net buoyancies at the surface (ballast plus trim) from and
/// to, cc, over the pumping time, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BallastRamp {
    pub from_cc: f64,
    pub to_cc: f64,
    pub pump_s: f64,
    /// The first inflection at the surface (sinks along `first_inflection_law`).
    pub first: bool,
}

impl BallastRamp {
    /// The net buoyancy at the surface `t` s into the inflection, cc.
    pub(super) fn net_at(&self, t: f64) -> f64 {
        if self.pump_s > 0.0 {
            self.from_cc + (self.to_cc - self.from_cc) * (t / self.pump_s).clamp(0.0, 1.0)
        } else {
            self.to_cc
        }
    }
}

/// The legs of one cycle under a plan, in the order they are flown.
pub(super) fn legs(plan: &CyclePlan) -> Vec<Leg> {
    let t = &plan.transitions;
    let (down, up) = (&plan.descent, &plan.ascent);
    let sr = plan.yos_per_surfacing.max(1);
    let mut legs = Vec::with_capacity(4 * sr as usize + 2);
    // Net buoyancies at the surface: the ballast with the trim of the glide it belongs to (the
    // surface setting belongs to the ascent it ends).
    let trim_down = plan.buoyancy.trim_for(GlideDirection::Descent);
    let trim_up = plan.buoyancy.trim_for(GlideDirection::Ascent);
    let glide = |target: VerticalTarget, law: GlideLaw| match target {
        VerticalTarget::Ballast { cc } => LegMotion::AtBallast {
            ballast_cc: cc,
            law,
        },
        VerticalTarget::VerticalSpeed { .. } => LegMotion::Fixed,
    };
    for yo in 0..sr {
        let (duration_s, pump_s, from_cc) = if yo == 0 {
            (
                t.inflect_down_at_surface_s,
                t.inflect_down_at_surface_pump_s,
                t.surface_ballast_cc,
            )
        } else {
            (
                t.inflect_down_at_top_s,
                t.inflect_down_at_top_pump_s,
                up.ballast_cc,
            )
        };
        legs.push(Leg {
            phase: Phase::InflectDown,
            kind: LegKind::Timed { duration_s, pump_s },
            horizontal_mps: 0.0,
            vertical_mps: 0.0,
            pumping: true,
            motion: LegMotion::Ramp(BallastRamp {
                from_cc: from_cc + trim_up,
                to_cc: down.ballast_cc + trim_down,
                pump_s,
                first: yo == 0,
            }),
        });
        legs.push(Leg {
            phase: Phase::Descent,
            kind: LegKind::ToDepth {
                depth_m: plan.z_bottom_m,
            },
            horizontal_mps: down.horizontal_speed_mps,
            vertical_mps: down.vertical_speed_mps,
            pumping: false,
            motion: glide(plan.descent_target, plan.descent_law),
        });
        legs.push(Leg {
            phase: Phase::InflectUp,
            kind: LegKind::Timed {
                duration_s: t.inflect_up_s,
                pump_s: t.inflect_up_pump_s,
            },
            horizontal_mps: 0.0,
            vertical_mps: 0.0,
            pumping: true,
            motion: LegMotion::Ramp(BallastRamp {
                from_cc: down.ballast_cc + trim_down,
                to_cc: up.ballast_cc + trim_up,
                pump_s: t.inflect_up_pump_s,
                first: false,
            }),
        });
        let top = if yo + 1 == sr {
            plan.z_surface_m
        } else {
            plan.z_top_m
        };
        legs.push(Leg {
            phase: Phase::Ascent,
            kind: LegKind::ToDepth { depth_m: top },
            horizontal_mps: up.horizontal_speed_mps,
            vertical_mps: -up.vertical_speed_mps,
            pumping: false,
            motion: glide(plan.ascent_target, plan.ascent_law),
        });
    }
    legs.push(Leg {
        phase: Phase::Surfacing,
        kind: LegKind::Timed {
            duration_s: t.surfacing_s.max(t.surfacing_pump_s),
            pump_s: t.surfacing_pump_s,
        },
        horizontal_mps: up.horizontal_speed_mps,
        vertical_mps: -up.vertical_speed_mps,
        pumping: true,
        motion: LegMotion::Rise,
    });
    legs.push(Leg {
        phase: Phase::Surface,
        kind: LegKind::Timed {
            duration_s: plan.surface_time_s,
            pump_s: 0.0,
        },
        horizontal_mps: 0.0,
        vertical_mps: 0.0,
        pumping: false,
        motion: LegMotion::Fixed,
    });
    legs
}

/// Steps shorter than this end the leg: guards against endless loops on rounding.
pub(super) const MIN_STEP_S: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::super::test_fixtures::{seaexplorer, vertical_speed_plan};
    use super::*;

    fn ramp(leg: &Leg) -> BallastRamp {
        match leg.motion {
            LegMotion::Ramp(r) => r,
            m => panic!("not an inflection: {m:?}"),
        }
    }

    #[test]
    fn a_cycle_strings_its_yos_between_the_first_inflection_and_surfacing() {
        let g = seaexplorer();
        let p = vertical_speed_plan(&g, 500.0, 3);
        let l = legs(&p);
        let codes: Vec<u16> = l.iter().map(|l| l.phase.code()).collect();
        let yo = [110, 100, 118, 117];
        assert_eq!(codes, [&yo[..], &yo, &yo, &[115, 116]].concat());
        let t = &p.transitions;
        // The first 110 moves the oil from the surface setting, the later ones from the climb's.
        let timed = |duration_s, pump_s| LegKind::Timed { duration_s, pump_s };
        let surface_110 = timed(
            t.inflect_down_at_surface_s,
            t.inflect_down_at_surface_pump_s,
        );
        assert_eq!(l[0].kind, surface_110);
        let top_110 = timed(t.inflect_down_at_top_s, t.inflect_down_at_top_pump_s);
        assert_eq!(l[4].kind, top_110);
        assert_eq!(l[2].kind, timed(t.inflect_up_s, t.inflect_up_pump_s));
        assert_eq!(l[13].kind, timed(600.0, 0.0));
        // Descents to the bottom; ascents to the top turn-around, the last to 115's depth.
        assert_eq!(l[1].kind, LegKind::ToDepth { depth_m: 500.0 });
        assert_eq!(l[3].kind, LegKind::ToDepth { depth_m: 50.0 });
        assert_eq!(l[11].kind, LegKind::ToDepth { depth_m: 5.0 });
        // Glides at a vertical speed keep the profile's speeds, positive down.
        assert_eq!(l[1].motion, LegMotion::Fixed);
        assert_eq!(l[1].vertical_mps, p.descent.vertical_speed_mps);
        assert_eq!(l[3].vertical_mps, -p.ascent.vertical_speed_mps);
        assert!((l[1].vertical_mps - 0.15).abs() < 1e-12);
        // The inflections ramp between net buoyancies: ballast plus the trim of its glide.
        let trim_down = p.buoyancy.trim_for(GlideDirection::Descent);
        let trim_up = p.buoyancy.trim_for(GlideDirection::Ascent);
        let (first, turn) = (ramp(&l[0]), ramp(&l[2]));
        assert!(first.first && !turn.first && !ramp(&l[4]).first);
        assert_eq!(first.from_cc, t.surface_ballast_cc + trim_up);
        assert_eq!(ramp(&l[4]).from_cc, p.ascent.ballast_cc + trim_up);
        assert_eq!(turn.from_cc, p.descent.ballast_cc + trim_down);
        assert_eq!(turn.to_cc, p.ascent.ballast_cc + trim_up);
        // The engine pumps in the inflections and in 115, never in a glide or at the surface.
        let pumps =
            |p: Phase| matches!(p, Phase::InflectDown | Phase::InflectUp | Phase::Surfacing);
        assert!(l.iter().all(|l| l.pumping == pumps(l.phase)));
        // No yos asked for is one yo.
        assert_eq!(legs(&vertical_speed_plan(&g, 500.0, 0)).len(), 6);
    }

    #[test]
    fn a_ramp_moves_the_oil_linearly_then_holds() {
        let r = BallastRamp {
            from_cc: -100.0,
            to_cc: 300.0,
            pump_s: 200.0,
            first: false,
        };
        assert_eq!(r.net_at(0.0), -100.0);
        assert_eq!(r.net_at(50.0), 0.0);
        assert_eq!(r.net_at(200.0), 300.0);
        assert_eq!(r.net_at(500.0), 300.0);
        assert_eq!(BallastRamp { pump_s: 0.0, ..r }.net_at(0.0), 300.0);
    }

    #[test]
    fn a_leg_lasts_its_time_or_its_depth_over_its_speed() {
        let g = seaexplorer();
        let p = vertical_speed_plan(&g, 500.0, 1);
        let l = legs(&p);
        // 100 at 0.15 m/s from 20 m to 500 m: 3200 s; from 380 m, 800 s.
        let descent = &l[1];
        let w = descent.vertical_mps;
        assert!((descent.time_left_s(0.0, 20.0, 500.0, w) - 480.0 / w).abs() < 1e-9);
        assert!((descent.time_left_s(999.0, 380.0, 500.0, 0.15) - 800.0).abs() < 1e-9);
        // Beyond its end, moving away from it or not moving: over.
        assert_eq!(descent.time_left_s(0.0, 501.0, 500.0, 0.15), 0.0);
        assert_eq!(descent.time_left_s(0.0, 20.0, 500.0, -0.1), 0.0);
        assert_eq!(descent.time_left_s(0.0, 20.0, 500.0, 0.0), 0.0);
        // 117 climbs: 450 m at −0.12 m/s.
        assert!((l[3].time_left_s(0.0, 500.0, 50.0, -0.12) - 3750.0).abs() < 1e-9);
        // A timed leg: to the end of its pumping, then to its end.
        let timed = Leg {
            kind: LegKind::Timed {
                duration_s: 300.0,
                pump_s: 120.0,
            },
            ..l[2]
        };
        assert_eq!(timed.time_left_s(20.0, 0.0, 0.0, 0.0), 100.0);
        assert_eq!(timed.time_left_s(120.0, 0.0, 0.0, 0.0), 180.0);
        assert_eq!(timed.time_left_s(300.0, 0.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn the_descent_turns_above_the_seabed_it_sees_and_meets_the_one_it_does_not() {
        let deep = BottomTurn::at(500.0, None, Some(20.0), 5.0);
        assert_eq!(deep.depth_m, 500.0);
        assert!(!deep.above_seabed && !deep.too_shallow && !deep.seabed_ahead);
        // A seabed at 300 m: the altimeter turns it at 280 m.
        let seen = BottomTurn::at(500.0, Some(300.0), Some(20.0), 5.0);
        assert_eq!(
            (seen.depth_m, seen.above_seabed, seen.too_shallow),
            (280.0, true, false)
        );
        // Below z_bottom less the safety distance, the seabed changes nothing.
        assert_eq!(BottomTurn::at(500.0, Some(600.0), Some(20.0), 5.0), deep);
        // 22 m of water: a turn at 2 m, above the surfacing depth.
        let shallow = BottomTurn::at(500.0, Some(22.0), Some(20.0), 5.0);
        assert!(shallow.above_seabed && shallow.too_shallow);
        // Without an altimeter the glider glides into it.
        let blind = BottomTurn::at(500.0, Some(300.0), None, 5.0);
        assert_eq!(
            (blind.depth_m, blind.seabed_ahead, blind.above_seabed),
            (300.0, true, false)
        );
        assert!(!BottomTurn::at(500.0, Some(700.0), None, 5.0).seabed_ahead);
    }
}
