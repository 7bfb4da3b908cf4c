//! A flight model tabulated the way manufacturers give theirs: horizontal speed and ballast
//! against pitch and vertical speed, per direction, interpolated bilinearly.

use super::{
    FlightError, FlightModel, FlightSolution, GlideDirection, VerticalTarget, check_positive,
};
use serde::{Deserialize, Serialize};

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
