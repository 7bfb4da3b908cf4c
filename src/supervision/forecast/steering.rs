//! The heading to steer for the next cycle, as the forecast's [`Guidance`] answers it at the
//! surfacing the forecast starts from.

use super::Steering;
use crate::geo::heading_difference_deg;
use crate::mission::guidance::{Guidance, Surfacing};

/// What `guidance` answers at `at`, `distance_to_target_m` from its target.
pub(super) fn steering(
    guidance: &dyn Guidance,
    at: &Surfacing<'_>,
    distance_to_target_m: f64,
) -> Steering {
    let decision = guidance.heading(at);
    // When no heading holds the track the pilot is told to steer straight at the target (the
    // `strong_current` warning says so), not the guidance's best effort.
    let solvable = decision.cannot_hold_track.is_none();
    let heading_deg = if solvable {
        decision.heading_deg
    } else {
        at.bearing_deg
    };
    Steering {
        target_index: at.plan.segments[at.segment].to,
        distance_to_target_m,
        bearing_deg: at.bearing_deg,
        heading_deg,
        compensation_deg: if solvable {
            heading_difference_deg(at.bearing_deg, heading_deg)
        } else {
            0.0
        },
        solvable,
    }
}
