//! The heading correction for the current: the heading that holds a bearing against a current
//! at a speed through water, and which speed the correction divides by.

use super::plan::CompensationSpeed;
use crate::dive::CyclePlan;
use crate::env::Current;
use crate::geo::{heading_difference_deg, wrap_bearing_deg};

/// Heading that holds `bearing_deg` against `current` at `speed_mps` through water:
/// `H = B − asin(Vc sin β / Vx)`, β the angle from the bearing to the current's direction.
/// `None` when the cross-current exceeds the glider's speed or it would make no headway.
pub fn compensated_heading_deg(bearing_deg: f64, current: Current, speed_mps: f64) -> Option<f64> {
    let vc = current.speed_mps();
    if vc == 0.0 {
        return Some(bearing_deg);
    }
    if speed_mps <= 0.0 {
        return None;
    }
    let beta = heading_difference_deg(bearing_deg, current.direction_deg()).to_radians();
    let cross = vc * beta.sin() / speed_mps;
    if cross.abs() > 1.0 {
        return None;
    }
    let correction = cross.asin();
    // Along-track ground speed must stay positive, or the glider drifts backwards.
    if speed_mps * correction.cos() + vc * beta.cos() <= 0.0 {
        return None;
    }
    Some(wrap_bearing_deg(bearing_deg - correction.to_degrees()))
}

/// The speed through water the heading correction divides by: the glide's horizontal speed,
/// or the last cycle's mean speed through water (the glide's before there is one).
pub fn compensation_speed_mps(
    kind: CompensationSpeed,
    cycle: &CyclePlan,
    cycle_mean_mps: Option<f64>,
) -> f64 {
    let glide = 0.5 * (cycle.descent.horizontal_speed_mps + cycle.ascent.horizontal_speed_mps);
    match kind {
        CompensationSpeed::Glide => glide,
        CompensationSpeed::CycleMean => cycle_mean_mps.unwrap_or(glide),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensation_crabs_into_the_cross_current() {
        // Heading east across a northward current of a third of the speed: steer asin(1/3)
        // south of east (docs/models.md §4: −19.4712° counter-clockwise), i.e. 109.47° true.
        let c = Current {
            east_mps: 0.0,
            north_mps: 0.1,
        };
        let h = compensated_heading_deg(90.0, c, 0.3).unwrap();
        assert!((h - 109.4712).abs() < 1e-3, "{h}");
        assert!(
            compensated_heading_deg(
                90.0,
                Current {
                    east_mps: 0.0,
                    north_mps: 0.4
                },
                0.3
            )
            .is_none()
        );
        // A head current stronger than the glider: no headway.
        assert!(
            compensated_heading_deg(
                90.0,
                Current {
                    east_mps: -0.5,
                    north_mps: 0.0
                },
                0.3
            )
            .is_none()
        );
    }
}
