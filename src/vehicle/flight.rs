//! Steady-state flight: from a target pitch and vertical speed (or ballast) to the angle of
//! attack, glide angle, speed through water and the ballast the glide needs.
//!
//! Two models implement [`FlightModel`]: [`SteadyGlideModel`], the lift/quadratic-drag balance
//! of the public Slocum flight model (Merckelbach et al. 2019) with coefficients calibrated per
//! vehicle, and [`TableFlightModel`], speeds and ballast tabulated against pitch and vertical
//! speed as a manufacturer's model is.

use serde::{Deserialize, Serialize};

pub const GRAVITY_MPS2: f64 = 9.81;

/// Density at which a vehicle's trim is stated, kg/m³.
pub const REFERENCE_DENSITY_KG_M3: f64 = 1025.0;

/// The glider's net buoyancy beyond its ballast command:
/// `offset = trim + K · (ρ − 1025) + c_z · depth`, cc. The trim is the net buoyancy at zero
/// ballast at the surface in water of 1025 kg/m³; `K` (the hull volume over ρ) is the buoyancy
/// gained per kg/m³ of denser water; `c_z` the change with depth from the hull's compression
/// (negative: the hull loses volume). `glidepath calibrate` fits all three to real dives. A
/// trim learned at sea may differ between ascents and descents (`ascent_trim_offset_cc`): it
/// then also carries the flight model's error in each direction and how far the ballast
/// regulation stops from its command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BuoyancyTerms {
    pub trim_cc: f64,
    #[serde(default)]
    pub density_cc_per_kg_m3: f64,
    #[serde(default)]
    pub depth_cc_per_m: f64,
    /// The ascents' trim less the descents' (`trim_cc`), cc.
    #[serde(default)]
    pub ascent_trim_offset_cc: f64,
}

impl BuoyancyTerms {
    /// The trim of glides in one direction, cc.
    pub fn trim_for(&self, direction: GlideDirection) -> f64 {
        match direction {
            GlideDirection::Descent => self.trim_cc,
            GlideDirection::Ascent => self.trim_cc + self.ascent_trim_offset_cc,
        }
    }

    /// What depth and density add to the trim, cc.
    pub fn depth_offset_cc(&self, depth_m: f64, density_kg_m3: f64) -> f64 {
        self.density_cc_per_kg_m3 * (density_kg_m3 - REFERENCE_DENSITY_KG_M3)
            + self.depth_cc_per_m * depth_m
    }

    /// Net buoyancy beyond the ballast of a glide in one direction at a depth and in-situ
    /// density, cc.
    pub fn offset_cc(&self, direction: GlideDirection, depth_m: f64, density_kg_m3: f64) -> f64 {
        self.trim_for(direction) + self.depth_offset_cc(depth_m, density_kg_m3)
    }

    pub fn is_finite(&self) -> bool {
        self.trim_cc.is_finite()
            && self.density_cc_per_kg_m3.is_finite()
            && self.depth_cc_per_m.is_finite()
            && self.ascent_trim_offset_cc.is_finite()
    }
}

/// How a glide's speeds follow its net buoyancy at a fixed pitch. With quadratic drag and an
/// angle of attack set by the pitch alone, the speed through water grows as the square root
/// of the net buoyancy (`½ ρ S U² C_D = g ρ V_net sin γ`), along a fixed glide angle. Built
/// from one solved glide, it gives the glide for any other net buoyancy at that pitch: the
/// deeper, denser water of a dive, or an inflection while the oil moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GlideLaw {
    /// U² per cc of net buoyancy, m²/s².
    pub speed2_per_cc: f64,
    pub sin_glide: f64,
    pub cos_glide: f64,
}

impl GlideLaw {
    /// The law through a solved glide that holds at `net_cc` of net buoyancy (its magnitude is
    /// used). A glide of no buoyancy gives a law of no speed.
    pub fn through(solution: &FlightSolution, net_cc: f64) -> Self {
        let gamma = solution.glide_angle_deg.to_radians();
        let net = net_cc.abs();
        Self {
            speed2_per_cc: if net > 0.0 {
                solution.speed_mps.powi(2) / net
            } else {
                0.0
            },
            sin_glide: gamma.sin(),
            cos_glide: gamma.cos(),
        }
    }

    /// Horizontal and vertical speed (magnitudes, m/s) at a net buoyancy magnitude (cc).
    pub fn speeds_mps(&self, net_cc: f64) -> (f64, f64) {
        let u = (self.speed2_per_cc * net_cc.max(0.0)).sqrt();
        (u * self.cos_glide, u * self.sin_glide)
    }
}

/// Whether the glider is going down or up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GlideDirection {
    Descent,
    Ascent,
}

impl GlideDirection {
    /// +1 going down, −1 going up (depth is positive down).
    pub fn depth_sign(self) -> f64 {
        match self {
            GlideDirection::Descent => 1.0,
            GlideDirection::Ascent => -1.0,
        }
    }
}

/// What fixes the vertical motion of a glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerticalTarget {
    /// Vertical speed magnitude, m/s.
    VerticalSpeed { mps: f64 },
    /// Ballast command, cc (ml), signed: negative to dive, positive to climb.
    Ballast { cc: f64 },
}

/// A steady glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlightSolution {
    pub direction: GlideDirection,
    /// Pitch magnitude, degrees from horizontal.
    pub pitch_deg: f64,
    /// Angle of attack, degrees (positive: the path is steeper than the pitch).
    pub angle_of_attack_deg: f64,
    /// Glide-path angle from horizontal, degrees.
    pub glide_angle_deg: f64,
    /// Speed through water along the path, m/s.
    pub speed_mps: f64,
    /// Horizontal speed through water, m/s.
    pub horizontal_speed_mps: f64,
    /// Vertical speed magnitude, m/s.
    pub vertical_speed_mps: f64,
    /// Ballast command that holds this glide, cc: negative diving, positive climbing.
    pub ballast_cc: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlightError {
    #[error("{what} must be a finite positive number, got {value}")]
    InvalidInput { what: &'static str, value: f64 },
    #[error("no steady glide at {pitch_deg:.1}° pitch: {reason}")]
    NoSteadyGlide { pitch_deg: f64, reason: String },
    #[error(
        "a {direction:?} at {pitch_deg:.1}° and {vertical_speed_mps:.3} m/s needs {needed_cc:.0} cc of ballast, beyond the ±{limit_cc:.0} cc the buoyancy engine can give"
    )]
    BallastLimit {
        direction: GlideDirection,
        pitch_deg: f64,
        vertical_speed_mps: f64,
        needed_cc: f64,
        limit_cc: f64,
    },
    #[error("{what} {value} is outside the flight table ({min}–{max})")]
    OutsideTable {
        what: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
}

/// A steady-state flight model.
pub trait FlightModel: Send + Sync {
    fn solve(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError>;
}

fn check_positive(what: &'static str, value: f64) -> Result<f64, FlightError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FlightError::InvalidInput { what, value })
    }
}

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
    /// the surface in water of [`REFERENCE_DENSITY_KG_M3`].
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

/// One direction's table: rows by pitch, columns by vertical speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightTable {
    pub horizontal_speed_mps: Vec<Vec<f64>>,
    /// Ballast command magnitude, cc.
    pub ballast_cc: Vec<Vec<f64>>,
}

/// Speeds and ballast tabulated against pitch and vertical speed, interpolated bilinearly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableFlightModel {
    pub pitch_deg: Vec<f64>,
    pub vertical_speed_mps: Vec<f64>,
    pub descent: FlightTable,
    pub ascent: FlightTable,
    /// Largest ballast command magnitude the engine gives, cc (no limit when absent).
    #[serde(default)]
    pub ballast_limit_cc: Option<f64>,
}

impl TableFlightModel {
    /// Checks the axes ascend and every table has one row per pitch and one column per speed.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(limit) = self.ballast_limit_cc {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(format!(
                    "flight table 'ballast_limit_cc' must be a positive number, got {limit}"
                ));
            }
        }
        for (name, axis) in [
            ("pitch_deg", &self.pitch_deg),
            ("vertical_speed_mps", &self.vertical_speed_mps),
        ] {
            if axis.len() < 2 {
                return Err(format!(
                    "flight table axis '{name}' needs at least two values"
                ));
            }
            if axis.iter().any(|v| !v.is_finite()) || axis.windows(2).any(|w| w[1] <= w[0]) {
                return Err(format!(
                    "flight table axis '{name}' must be finite and strictly ascending"
                ));
            }
        }
        for (dir, t) in [("descent", &self.descent), ("ascent", &self.ascent)] {
            for (name, rows) in [
                ("horizontal_speed_mps", &t.horizontal_speed_mps),
                ("ballast_cc", &t.ballast_cc),
            ] {
                if rows.len() != self.pitch_deg.len()
                    || rows
                        .iter()
                        .any(|r| r.len() != self.vertical_speed_mps.len())
                {
                    return Err(format!(
                        "flight table '{dir}.{name}' must have {} rows (pitches) of {} values (vertical speeds)",
                        self.pitch_deg.len(),
                        self.vertical_speed_mps.len()
                    ));
                }
                if rows.iter().flatten().any(|v| !v.is_finite() || *v <= 0.0) {
                    return Err(format!(
                        "flight table '{dir}.{name}' must hold finite positive values"
                    ));
                }
            }
            // Ballast must grow with vertical speed so a ballast target can be inverted.
            if t.ballast_cc
                .iter()
                .any(|r| r.windows(2).any(|w| w[1] <= w[0]))
            {
                return Err(format!(
                    "flight table '{dir}.ballast_cc' must increase with vertical speed"
                ));
            }
        }
        Ok(())
    }

    fn locate(axis: &[f64], x: f64, what: &'static str) -> Result<(usize, f64), FlightError> {
        let (min, max) = (axis[0], axis[axis.len() - 1]);
        if !(min..=max).contains(&x) {
            return Err(FlightError::OutsideTable {
                what,
                value: x,
                min,
                max,
            });
        }
        let i = axis.partition_point(|&v| v <= x).clamp(1, axis.len() - 1) - 1;
        Ok((i, (x - axis[i]) / (axis[i + 1] - axis[i])))
    }

    fn bilinear(rows: &[Vec<f64>], (i, wi): (usize, f64), (j, wj): (usize, f64)) -> f64 {
        let at = |a: usize, b: usize| rows[a][b];
        (1.0 - wi) * ((1.0 - wj) * at(i, j) + wj * at(i, j + 1))
            + wi * ((1.0 - wj) * at(i + 1, j) + wj * at(i + 1, j + 1))
    }
}

impl FlightModel for TableFlightModel {
    fn solve(
        &self,
        pitch_deg: f64,
        direction: GlideDirection,
        target: VerticalTarget,
    ) -> Result<FlightSolution, FlightError> {
        check_positive("pitch (degrees)", pitch_deg)?;
        let table = match direction {
            GlideDirection::Descent => &self.descent,
            GlideDirection::Ascent => &self.ascent,
        };
        let p = Self::locate(&self.pitch_deg, pitch_deg, "pitch (degrees)")?;
        let w = match target {
            VerticalTarget::VerticalSpeed { mps } => check_positive("vertical speed (m/s)", mps)?,
            VerticalTarget::Ballast { cc } => {
                if cc * direction.depth_sign() > 0.0 {
                    return Err(FlightError::NoSteadyGlide {
                        pitch_deg,
                        reason: format!(
                            "a ballast of {cc:+.0} cc cannot drive a {direction:?}: dive with negative ballast, climb with positive"
                        ),
                    });
                }
                let magnitude = check_positive("ballast magnitude (cc)", cc.abs())?;
                // Ballast rises monotonically with vertical speed: bisect along that axis.
                let axis = &self.vertical_speed_mps;
                let ballast_at = |w: f64| {
                    Self::locate(axis, w, "vertical speed (m/s)")
                        .map(|v| Self::bilinear(&table.ballast_cc, p, v))
                };
                let (lo_b, hi_b) = (ballast_at(axis[0])?, ballast_at(axis[axis.len() - 1])?);
                if !(lo_b..=hi_b).contains(&magnitude) {
                    return Err(FlightError::OutsideTable {
                        what: "ballast (cc)",
                        value: magnitude,
                        min: lo_b,
                        max: hi_b,
                    });
                }
                let (mut lo, mut hi) = (axis[0], axis[axis.len() - 1]);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if ballast_at(mid)? < magnitude {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                0.5 * (lo + hi)
            }
        };
        let v = Self::locate(&self.vertical_speed_mps, w, "vertical speed (m/s)")?;
        let u = Self::bilinear(&table.horizontal_speed_mps, p, v);
        let ballast = Self::bilinear(&table.ballast_cc, p, v);
        if let Some(limit_cc) = self.ballast_limit_cc {
            if ballast > limit_cc + 1e-9 {
                return Err(FlightError::BallastLimit {
                    direction,
                    pitch_deg,
                    vertical_speed_mps: w,
                    needed_cc: -direction.depth_sign() * ballast,
                    limit_cc,
                });
            }
        }
        let gamma = w.atan2(u);
        Ok(FlightSolution {
            direction,
            pitch_deg,
            angle_of_attack_deg: gamma.to_degrees() - pitch_deg,
            glide_angle_deg: gamma.to_degrees(),
            speed_mps: u.hypot(w),
            horizontal_speed_mps: u,
            vertical_speed_mps: w,
            ballast_cc: -direction.depth_sign() * ballast,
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

    #[test]
    fn table_model_interpolates_and_inverts() {
        let t = TableFlightModel {
            pitch_deg: vec![15.0, 25.0],
            vertical_speed_mps: vec![0.1, 0.3],
            descent: FlightTable {
                horizontal_speed_mps: vec![vec![0.3, 0.7], vec![0.2, 0.5]],
                ballast_cc: vec![vec![100.0, 500.0], vec![80.0, 400.0]],
            },
            ascent: FlightTable {
                horizontal_speed_mps: vec![vec![0.3, 0.7], vec![0.2, 0.5]],
                ballast_cc: vec![vec![100.0, 500.0], vec![80.0, 400.0]],
            },
            ballast_limit_cc: Some(450.0),
        };
        t.validate().unwrap();
        let s = t
            .solve(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.2 },
            )
            .unwrap();
        assert!((s.horizontal_speed_mps - 0.425).abs() < 1e-12, "{s:?}");
        assert!((s.ballast_cc + 270.0).abs() < 1e-9);
        let back = t
            .solve(
                20.0,
                GlideDirection::Descent,
                VerticalTarget::Ballast { cc: -270.0 },
            )
            .unwrap();
        assert!((back.vertical_speed_mps - 0.2).abs() < 1e-9);
        assert!(matches!(
            t.solve(
                30.0,
                GlideDirection::Ascent,
                VerticalTarget::VerticalSpeed { mps: 0.2 }
            ),
            Err(FlightError::OutsideTable { .. })
        ));
        // 0.29 m/s at 15° would need 480 cc: beyond this table's 450 cc engine.
        assert!(matches!(
            t.solve(
                15.0,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.29 }
            ),
            Err(FlightError::BallastLimit { .. })
        ));
    }
}
