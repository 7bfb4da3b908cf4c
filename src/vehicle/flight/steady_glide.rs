//! The lift/quadratic-drag balance of a steady glide (Merckelbach et al. 2019): the angle of
//! attack from the pitch alone, then the speed from the net buoyancy or the buoyancy from the
//! vertical speed.

use super::{
    BuoyancyTerms, FlightError, FlightModel, FlightSolution, GRAVITY_MPS2, GlideDirection,
    VerticalTarget, check_positive,
};
use serde::{Deserialize, Serialize};

/// Lift and quadratic drag against net buoyancy (Merckelbach et al. 2019).
///
/// Lift `L = q S a α`, drag `D = q S (C_D0 + C_D1 α²)` with `q = ½ ρ U²`. The angle of attack
/// depends on pitch only: `α = (C_D0 + C_D1 α²) / (a tan(α + θ))`. The ballast command is the
/// net volume the glide needs minus the vehicle's buoyancy at zero ballast (`trim_cc`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteadyGlideModel {
    pub water_density_kg_m3: f64,
    /// Reference area for lift and drag, m².
    pub reference_area_m2: f64,
    /// Parasitic drag coefficient.
    pub drag_coefficient_0: f64,
    /// Induced drag coefficient, per rad².
    pub drag_coefficient_1_per_rad2: f64,
    /// Total lift slope (hull plus wings), per rad.
    pub lift_slope_per_rad: f64,
    /// Net buoyancy at a zero ballast command, cc (positive: the glider floats at zero), at
    /// the surface in water of [`REFERENCE_DENSITY_KG_M3`](super::REFERENCE_DENSITY_KG_M3).
    #[serde(default)]
    pub trim_cc: f64,
    /// Buoyancy gained per kg/m³ of denser water, cc (the hull volume over ρ).
    #[serde(default)]
    pub density_cc_per_kg_m3: f64,
    /// Buoyancy change with depth from the hull's compression, cc/m.
    #[serde(default)]
    pub depth_cc_per_m: f64,
    /// Largest ballast command magnitude, cc.
    pub ballast_limit_cc: f64,
}

impl SteadyGlideModel {
    /// The public Slocum coefficients of Merckelbach et al. (2019) behind the check values of
    /// docs/models.md §1 (winged: hull 3.8 plus wings 3.734 per rad; S = 0.1 m²).
    pub fn slocum_merckelbach_2019() -> Self {
        Self {
            water_density_kg_m3: 1025.0,
            reference_area_m2: 0.1,
            drag_coefficient_0: 0.15,
            drag_coefficient_1_per_rad2: 10.49,
            lift_slope_per_rad: 3.8 + 3.734,
            trim_cc: 0.0,
            density_cc_per_kg_m3: 0.0,
            depth_cc_per_m: 0.0,
            ballast_limit_cc: 1000.0,
        }
    }

    /// The smallest positive root of the angle-of-attack equation, radians.
    pub fn angle_of_attack_rad(&self, pitch_rad: f64) -> Option<f64> {
        let a = self.lift_slope_per_rad;
        let (c0, c1) = (self.drag_coefficient_0, self.drag_coefficient_1_per_rad2);
        let f = |alpha: f64| alpha * a * (alpha + pitch_rad).tan() - (c0 + c1 * alpha * alpha);
        let upper = (std::f64::consts::FRAC_PI_2 - pitch_rad).min(0.6) - 1e-9;
        // f(0) = −C_D0 < 0: scan for the first sign change, then bisect.
        let n = 600;
        let mut lo = 0.0;
        for i in 1..=n {
            let hi = upper * i as f64 / n as f64;
            if f(hi) >= 0.0 {
                let (mut lo, mut hi) = (lo, hi);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid) >= 0.0 { hi = mid } else { lo = mid }
                }
                return Some(0.5 * (lo + hi));
            }
            lo = hi;
        }
        None
    }

    fn no_glide(&self, pitch_deg: f64) -> FlightError {
        let min_tan = 2.0 * (self.drag_coefficient_0 * self.drag_coefficient_1_per_rad2).sqrt()
            / self.lift_slope_per_rad;
        FlightError::NoSteadyGlide {
            pitch_deg,
            reason: format!(
                "lift cannot balance drag (a steady glide needs tan γ ≥ 2√(C_D0·C_D1)/a = {min_tan:.3}, a glide angle of at least {:.1}°)",
                min_tan.atan().to_degrees()
            ),
        }
    }

    fn drag_factor(&self, alpha: f64) -> f64 {
        self.drag_coefficient_0 + self.drag_coefficient_1_per_rad2 * alpha * alpha
    }

    /// The buoyancy terms of this model.
    pub fn buoyancy_terms(&self) -> BuoyancyTerms {
        BuoyancyTerms {
            trim_cc: self.trim_cc,
            density_cc_per_kg_m3: self.density_cc_per_kg_m3,
            depth_cc_per_m: self.depth_cc_per_m,
            ascent_trim_offset_cc: 0.0,
        }
    }
}

impl FlightModel for SteadyGlideModel {
    fn solve(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError> {
        check_positive("pitch (degrees)", pitch_deg)?;
        if pitch_deg >= 89.0 {
            return Err(FlightError::NoSteadyGlide {
                pitch_deg,
                reason: "pitch must be below 89°".into(),
            });
        }
        let pitch = pitch_deg.to_radians();
        let alpha = self
            .angle_of_attack_rad(pitch)
            .ok_or_else(|| self.no_glide(pitch_deg))?;
        let gamma = pitch + alpha;
        let rho = self.water_density_kg_m3;
        let area = self.reference_area_m2;
        let sign = -direction.depth_sign(); // ballast sign: negative to dive
        let (speed, net_volume_m3) = match target {
            VerticalTarget::VerticalSpeed { mps } => {
                let w = check_positive("vertical speed (m/s)", mps)?;
                let speed = w / gamma.sin();
                let net_force_n =
                    0.5 * rho * speed * speed * area * self.drag_factor(alpha) / gamma.sin();
                (speed, net_force_n / (rho * GRAVITY_MPS2))
            }
            VerticalTarget::Ballast { cc } => {
                if !cc.is_finite() {
                    return Err(FlightError::InvalidInput {
                        what: "ballast (cc)",
                        value: cc,
                    });
                }
                let net_cc = (cc + self.trim_cc) * sign;
                if net_cc <= 0.0 {
                    return Err(FlightError::NoSteadyGlide {
                        pitch_deg,
                        reason: format!(
                            "a ballast of {cc:+.0} cc with the vehicle's trim of {:+.0} cc leaves the glider {} for a {:?}",
                            self.trim_cc,
                            if sign > 0.0 { "heavy" } else { "buoyant" },
                            direction
                        ),
                    });
                }
                let net_volume_m3 = net_cc * 1e-6;
                let q = rho * GRAVITY_MPS2 * net_volume_m3 * gamma.sin()
                    / (area * self.drag_factor(alpha));
                ((2.0 * q / rho).sqrt(), net_volume_m3)
            }
        };
        let ballast_cc = sign * net_volume_m3 * 1e6 - self.trim_cc;
        if ballast_cc.abs() > self.ballast_limit_cc + 1e-9 {
            return Err(FlightError::BallastLimit {
                direction,
                pitch_deg,
                vertical_speed_mps: speed * gamma.sin(),
                needed_cc: ballast_cc,
                limit_cc: self.ballast_limit_cc,
            });
        }
        Ok(FlightSolution {
            direction,
            pitch_deg,
            angle_of_attack_deg: alpha.to_degrees(),
            glide_angle_deg: gamma.to_degrees(),
            speed_mps: speed,
            horizontal_speed_mps: speed * gamma.cos(),
            vertical_speed_mps: speed * gamma.sin(),
            ballast_cc,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Slocum check values of docs/models.md §1.
    fn slocum() -> SteadyGlideModel {
        SteadyGlideModel::slocum_merckelbach_2019()
    }

    #[test]
    fn slocum_check_values_at_20_degrees() {
        let s = slocum()
            .solve(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.2 },
            )
            .unwrap();
        assert!((s.angle_of_attack_deg - 3.25).abs() < 0.01, "{s:?}");
        assert!((s.glide_angle_deg - 23.25).abs() < 0.01);
        assert!((s.speed_mps - 0.507).abs() < 0.001);
        assert!((s.horizontal_speed_mps - 0.465).abs() < 0.001);
        let net_force_n = -s.ballast_cc * 1e-6 * 1025.0 * GRAVITY_MPS2;
        assert!((net_force_n - 6.12).abs() < 0.01, "{net_force_n}");
        assert!((s.ballast_cc + 609.0).abs() < 1.5, "{}", s.ballast_cc);
    }

    #[test]
    fn slocum_check_values_at_25_degrees() {
        let s = slocum()
            .solve(
                25.0,
                GlideDirection::Ascent,
                VerticalTarget::VerticalSpeed { mps: 0.2 },
            )
            .unwrap();
        assert!((s.angle_of_attack_deg - 2.48).abs() < 0.01, "{s:?}");
        assert!((s.horizontal_speed_mps - 0.385).abs() < 0.001);
        assert!((s.ballast_cc - 352.0).abs() < 1.5, "{}", s.ballast_cc);
    }

    #[test]
    fn ballast_and_vertical_speed_are_inverses() {
        let mut m = slocum();
        m.trim_cc = 40.0;
        for dir in [GlideDirection::Descent, GlideDirection::Ascent] {
            let a = m
                .solve(22.0, dir, VerticalTarget::VerticalSpeed { mps: 0.15 })
                .unwrap();
            let b = m
                .solve(22.0, dir, VerticalTarget::Ballast { cc: a.ballast_cc })
                .unwrap();
            assert!((b.vertical_speed_mps - 0.15).abs() < 1e-9, "{dir:?} {b:?}");
        }
    }

    #[test]
    fn no_steady_glide_at_a_shallow_pitch() {
        // tan γ must reach 2√(C_D0 C_D1)/a = 0.33 (18.3°): at 5° pitch α would have to be huge.
        let err = slocum()
            .solve(
                5.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.2 },
            )
            .unwrap_err();
        assert!(matches!(err, FlightError::NoSteadyGlide { .. }), "{err}");
    }

    #[test]
    fn wrong_sign_ballast_and_limits_are_refused() {
        let m = slocum();
        let err = m.solve(
            20.0,
            GlideDirection::Descent,
            VerticalTarget::Ballast { cc: 200.0 },
        );
        assert!(matches!(err, Err(FlightError::NoSteadyGlide { .. })));
        let err = m.solve(
            20.0,
            GlideDirection::Descent,
            VerticalTarget::VerticalSpeed { mps: 0.5 },
        );
        assert!(
            matches!(err, Err(FlightError::BallastLimit { .. })),
            "{err:?}"
        );
        let err = m.solve(
            f64::NAN,
            GlideDirection::Descent,
            VerticalTarget::VerticalSpeed { mps: 0.2 },
        );
        assert!(matches!(err, Err(FlightError::InvalidInput { .. })));
    }
}
