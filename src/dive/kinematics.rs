//! The kinematics of the legs: the speeds of a glide at a ballast as the net buoyancy changes
//! with depth and density, of an inflection while the oil moves (exactly, over a step), and
//! of each leg where the glider is.

use super::CyclePlan;
use super::legs::{BallastRamp, Leg, LegKind, LegMotion, MIN_STEP_S};
use super::plan::MIN_GLIDE_NET_CC;
use crate::env::Environment;
use crate::geo::GeoPoint;
use crate::vehicle::{GlideDirection, GlideLaw, Phase, Vehicle};

impl CyclePlan {
    /// The steady speeds of a glide at a ballast, at a depth and density: (horizontal,
    /// vertical signed positive down), m/s.
    pub(super) fn glide_at_ballast(
        &self,
        descending: bool,
        ballast_cc: f64,
        law: &GlideLaw,
        depth_m: f64,
        density: f64,
    ) -> (f64, f64) {
        let direction = if descending {
            GlideDirection::Descent
        } else {
            GlideDirection::Ascent
        };
        let net = ballast_cc + self.buoyancy.offset_cc(direction, depth_m, density);
        let magnitude = if descending { -net } else { net }.max(MIN_GLIDE_NET_CC);
        let (u, w) = law.speeds_mps(magnitude);
        (u, if descending { w } else { -w })
    }

    /// The vertical speed (positive down) of an inflection at a net buoyancy at the surface
    /// (ballast plus trim): sinking while the net buoyancy is negative, rising while positive.
    pub(super) fn inflection_vertical_mps(
        &self,
        surface_net_cc: f64,
        depth_m: f64,
        density: f64,
        first: bool,
    ) -> f64 {
        let net = surface_net_cc + self.buoyancy.depth_offset_cc(depth_m, density);
        let sink = if first {
            &self.first_inflection_law
        } else {
            &self.descent_law
        };
        if net < 0.0 {
            sink.speeds_mps(-net).1
        } else {
            -self.ascent_law.speeds_mps(net).1
        }
    }

    /// The mean vertical speed (positive down) over `[t0, t1]` s into an inflection whose
    /// net buoyancy at the surface (ballast plus trim) moves linearly from `from_cc` to
    /// `to_cc` in `pump_s`, then holds: the integral
    /// of `w = k √|net|` along the ramp, exactly (the water's density and the depth offset are
    /// held over the step). At the surface a buoyant glider floats instead of rising.
    pub(super) fn inflection_mean_vertical_mps(
        &self,
        ramp: &BallastRamp,
        (t0, t1): (f64, f64),
        depth_m: f64,
        density: f64,
    ) -> f64 {
        let dt = t1 - t0;
        if dt <= 0.0 {
            return 0.0;
        }
        let offset = self.buoyancy.depth_offset_cc(depth_m, density);
        let floating = depth_m <= 0.0;
        let sink = if ramp.first {
            &self.first_inflection_law
        } else {
            &self.descent_law
        };
        let k_down = (sink.speed2_per_cc).sqrt() * sink.sin_glide;
        let k_up = (self.ascent_law.speed2_per_cc).sqrt() * self.ascent_law.sin_glide;
        // w(net) and its antiderivative in net.
        let w = |net: f64| {
            if net < 0.0 {
                k_down * (-net).sqrt()
            } else if floating {
                0.0
            } else {
                -k_up * net.sqrt()
            }
        };
        let g = |net: f64| {
            if net < 0.0 {
                -2.0 / 3.0 * k_down * (-net).powf(1.5)
            } else if floating {
                0.0
            } else {
                -2.0 / 3.0 * k_up * net.powf(1.5)
            }
        };
        let pump_s = ramp.pump_s.max(0.0);
        let rate = if pump_s > 0.0 {
            (ramp.to_cc - ramp.from_cc) / pump_s
        } else {
            0.0
        };
        // The pumping part of the step, then the part after it at the final ballast.
        let (p0, p1) = (t0.min(pump_s), t1.min(pump_s));
        let mut dz = 0.0;
        if p1 > p0 {
            let (n0, n1) = (ramp.net_at(p0) + offset, ramp.net_at(p1) + offset);
            dz += if rate.abs() > 1e-12 {
                (g(n1) - g(n0)) / rate
            } else {
                w(n0) * (p1 - p0)
            };
        }
        let held = t1 - t0.max(p1);
        if held > 0.0 {
            dz += w(ramp.to_cc + offset) * held;
        }
        dz / dt
    }
}

/// A leg being flown: what its speeds depend on besides where the glider is.
pub(super) struct LegFlight<'a> {
    pub leg: Leg,
    pub plan: &'a CyclePlan,
    pub vehicle: &'a dyn Vehicle,
    pub env: Environment<'a>,
    /// 115's rate of rise, m/s: from wherever the ascent handed over, to the surface over the
    /// phase.
    pub rise_mps: f64,
}

impl LegFlight<'_> {
    /// The leg's speeds (horizontal, vertical positive down), m/s, at a depth, `in_leg_s` s
    /// into the leg, at a time and a position.
    pub(super) fn speeds_mps(
        &self,
        depth: f64,
        in_leg_s: f64,
        time_s: f64,
        position: GeoPoint,
    ) -> (f64, f64) {
        let (leg, plan, env) = (&self.leg, self.plan, self.env);
        let descending = leg.phase == Phase::Descent;
        match leg.motion {
            LegMotion::Fixed => (leg.horizontal_mps, leg.vertical_mps),
            LegMotion::AtBallast { ballast_cc, law } => {
                let rho = env.density.density_kg_m3(time_s, depth, position);
                let model = plan.glide_at_ballast(descending, ballast_cc, &law, depth, rho);
                let direction = if descending {
                    GlideDirection::Descent
                } else {
                    GlideDirection::Ascent
                };
                match self.vehicle.logged_glide(direction, depth) {
                    // As the glider flew it here, scaled by the model from the ballast it
                    // flew at to this one.
                    Some(g) => {
                        let at_logged =
                            plan.glide_at_ballast(descending, g.ballast_cc, &law, depth, rho);
                        let ratio =
                            |a: f64, b: f64| if b.abs() > 0.0 { (a / b).abs() } else { 1.0 };
                        (
                            g.horizontal_mps * ratio(model.0, at_logged.0),
                            g.vertical_mps * ratio(model.1, at_logged.1) * model.1.signum(),
                        )
                    }
                    None => model,
                }
            }
            LegMotion::Ramp(ramp) => {
                let rho = env.density.density_kg_m3(time_s, depth, position);
                let w = plan.inflection_vertical_mps(ramp.net_at(in_leg_s), depth, rho, ramp.first);
                // Floating at the surface, it cannot rise further.
                (0.0, if depth <= 0.0 { w.max(0.0) } else { w })
            }
            LegMotion::Rise => {
                let pumping = match leg.kind {
                    LegKind::Timed { pump_s, .. } => in_leg_s < pump_s - MIN_STEP_S,
                    LegKind::ToDepth { .. } => false,
                };
                let u = if pumping { leg.horizontal_mps } else { 0.0 };
                (u, if depth > 0.0 { -self.rise_mps } else { 0.0 })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::legs::legs;
    use super::super::test_fixtures::{plan, seaexplorer, vertical_speed_plan};
    use super::*;
    use crate::vehicle::VerticalTarget;
    use crate::vehicle::flight::REFERENCE_DENSITY_KG_M3;

    #[test]
    fn glides_at_a_ballast_follow_the_square_root_of_the_net_buoyancy() {
        let g = seaexplorer();
        let down = VerticalTarget::Ballast { cc: -200.0 };
        let up = VerticalTarget::Ballast { cc: 200.0 };
        let p = plan(&g, down, up, 500.0, 1);
        let l = legs(&p);
        assert!(
            matches!(l[1].motion, LegMotion::AtBallast { ballast_cc, .. } if ballast_cc == -200.0)
        );
        let rho = REFERENCE_DENSITY_KG_M3;
        let trim = p.buoyancy.trim_for(GlideDirection::Descent);
        let law = p.descent_law;
        // At the surface in reference water the law gives back the glide it was made from.
        let (u, w) = p.glide_at_ballast(true, -200.0, &law, 0.0, rho);
        assert!((u - p.descent.horizontal_speed_mps).abs() < 1e-9, "{u}");
        assert!((w - p.descent.vertical_speed_mps).abs() < 1e-9, "{w}");
        // Four times as heavy: twice as fast.
        let heavier = 4.0 * (-200.0 + trim) - trim;
        let (u4, w4) = p.glide_at_ballast(true, heavier, &law, 0.0, rho);
        assert!((u4 - 2.0 * u).abs() < 1e-9 && (w4 - 2.0 * w).abs() < 1e-9);
        // Climbing, the vertical speed is negative (depth is positive down).
        let (_, w_up) = p.glide_at_ballast(false, 200.0, &p.ascent_law, 0.0, rho);
        assert!((w_up + p.ascent.vertical_speed_mps).abs() < 1e-9, "{w_up}");
        // Neutral, the glider still creeps down rather than stopping.
        let (_, creep) = p.glide_at_ballast(true, -trim, &law, 0.0, rho);
        assert!(creep > 0.0 && (creep - law.speeds_mps(MIN_GLIDE_NET_CC).1).abs() < 1e-15);
    }

    #[test]
    fn an_inflections_mean_vertical_speed_is_the_integral_along_its_ramp() {
        let g = seaexplorer();
        let p = vertical_speed_plan(&g, 500.0, 1);
        // Heavy to buoyant over 100 s: sinking, then rising.
        let r = BallastRamp {
            from_cc: -150.0,
            to_cc: 250.0,
            pump_s: 100.0,
            first: false,
        };
        let (depth_m, rho) = (300.0, 1027.0);
        for (t0, t1) in [(0.0, 100.0), (10.0, 40.0), (30.0, 160.0), (120.0, 150.0)] {
            let n = 20_000;
            let h = (t1 - t0) / n as f64;
            let numeric = (0..n)
                .map(|i| {
                    let net = r.net_at(t0 + (i as f64 + 0.5) * h);
                    p.inflection_vertical_mps(net, depth_m, rho, false)
                })
                .sum::<f64>()
                / n as f64;
            let exact = p.inflection_mean_vertical_mps(&r, (t0, t1), depth_m, rho);
            assert!(
                (exact - numeric).abs() < 1e-6,
                "{t0}–{t1}: {exact} vs {numeric}"
            );
        }
        // It sinks while heavy and rises once buoyant.
        assert!(p.inflection_mean_vertical_mps(&r, (0.0, 10.0), depth_m, rho) > 0.0);
        assert!(p.inflection_mean_vertical_mps(&r, (90.0, 100.0), depth_m, rho) < 0.0);
        // Buoyant at the surface, a glider floats; a step of no time moves nothing.
        let buoyant = BallastRamp {
            from_cc: 100.0,
            to_cc: 200.0,
            ..r
        };
        assert_eq!(
            p.inflection_mean_vertical_mps(&buoyant, (0.0, 60.0), 0.0, rho),
            0.0
        );
        assert_eq!(
            p.inflection_mean_vertical_mps(&r, (5.0, 5.0), depth_m, rho),
            0.0
        );
    }
}
