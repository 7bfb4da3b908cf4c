//! Whether, and when, the real track comes within a waypoint's validation distance, and how
//! close it comes: checked along each step's straight track, not just at its end, since a
//! small validation distance can be crossed within one step.

use crate::geo::{GeoPoint, LocalFrame};

/// The approach to one waypoint over a cycle.
#[derive(Debug, Clone, Copy)]
pub(super) struct WaypointWatch {
    frame: LocalFrame,
    radius_m: f64,
    /// Where the glider is in the waypoint's frame, carried from step to step, m.
    at_ned_m: (f64, f64),
    /// The closest the track has come, m.
    pub closest_m: f64,
    /// When the track first came within the validation distance.
    pub reached_s: Option<f64>,
}

impl WaypointWatch {
    /// Watching `(waypoint, validation distance in m)` from a position.
    pub(super) fn new((waypoint, radius_m): (GeoPoint, f64), position: GeoPoint) -> Self {
        let frame = LocalFrame::new(waypoint);
        Self {
            frame,
            radius_m,
            at_ned_m: frame.to_ned(position),
            closest_m: frame.distance_m(position),
            reached_s: None,
        }
    }

    /// Takes in a step of `dt_s` that ended at `position` at `end_s`.
    pub(super) fn step(&mut self, position: GeoPoint, end_s: f64, dt_s: f64) {
        let (an, ae) = self.at_ned_m;
        let (bn, be) = self.frame.to_ned(position);
        self.at_ned_m = (bn, be);
        // The point of the step's track closest to the waypoint, as a fraction of the step.
        let (sn, se) = (bn - an, be - ae);
        let len2 = sn * sn + se * se;
        let f = if len2 > 0.0 {
            (-(an * sn + ae * se) / len2).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let d = (an + f * sn).hypot(ae + f * se);
        self.closest_m = self.closest_m.min(d);
        if self.reached_s.is_none() && d <= self.radius_m {
            self.reached_s = Some(end_s - (1.0 - f) * dt_s);
        }
    }
}

impl WaypointWatch {
    /// Takes in a long stretch of track, straight to `position`, as a cycle template flies it:
    /// reached where the track first enters the validation distance (not at its closest
    /// point, which may be far on), at the time `time_at` gives for that fraction of the stretch.
    pub(super) fn stretch(&mut self, position: GeoPoint, time_at: impl Fn(f64) -> f64) {
        let (an, ae) = self.at_ned_m;
        let (bn, be) = self.frame.to_ned(position);
        self.at_ned_m = (bn, be);
        let (sn, se) = (bn - an, be - ae);
        let len2 = sn * sn + se * se;
        let along = an * sn + ae * se;
        let f = if len2 > 0.0 {
            (-along / len2).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let d = (an + f * sn).hypot(ae + f * se);
        self.closest_m = self.closest_m.min(d);
        if self.reached_s.is_some() || d > self.radius_m {
            return;
        }
        // |a + f·s| = r at the first root of len2·f² + 2(a·s)·f + |a|² − r² = 0.
        let outside = an * an + ae * ae - self.radius_m * self.radius_m;
        let entry = if outside <= 0.0 || len2 == 0.0 {
            0.0
        } else {
            let disc = (along * along - len2 * outside).max(0.0);
            ((-along - disc.sqrt()) / len2).clamp(0.0, f)
        };
        self.reached_s = Some(time_at(entry));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point `north_m` and `east_m` from the waypoint.
    fn at(waypoint: GeoPoint, north_m: f64, east_m: f64) -> GeoPoint {
        crate::geo::step_ned(waypoint, north_m, east_m)
    }

    #[test]
    fn a_step_passing_the_waypoint_reaches_it_midway() {
        let wp = GeoPoint::new(43.0, 7.0);
        // From 100 m south to 100 m north, 5 m east of the waypoint, in 200 s.
        let mut w = WaypointWatch::new((wp, 10.0), at(wp, -100.0, 5.0));
        assert!((w.closest_m - 100.125).abs() < 0.05, "{}", w.closest_m);
        w.step(at(wp, 100.0, 5.0), 1200.0, 200.0);
        assert!((w.closest_m - 5.0).abs() < 0.01, "{}", w.closest_m);
        // The track comes within 10 m at its middle (the closest point), 100 s into the step.
        let reached = w.reached_s.unwrap();
        assert!((reached - 1100.0).abs() < 0.5, "{reached}");
        // Reached once: a later pass does not move the time.
        w.step(at(wp, -100.0, 5.0), 1400.0, 200.0);
        assert_eq!(w.reached_s, Some(reached));
    }

    #[test]
    fn a_long_stretch_reaches_where_it_enters_the_distance() {
        let wp = GeoPoint::new(43.0, 7.0);
        // From 3000 m south to 1000 m north along the meridian, 0 s to 4000 s: in at 2000 m.
        let mut w = WaypointWatch::new((wp, 1000.0), at(wp, -3000.0, 0.0));
        w.stretch(at(wp, 1000.0, 0.0), |f| 4000.0 * f);
        let reached = w.reached_s.unwrap();
        assert!((reached - 2000.0).abs() < 1.0, "{reached}");
        assert!(w.closest_m < 1.0, "{}", w.closest_m);
        // Starting inside, it is reached at once; a stretch that stays out never is.
        let mut inside = WaypointWatch::new((wp, 1000.0), at(wp, -500.0, 0.0));
        inside.stretch(at(wp, 1000.0, 0.0), |f| 10.0 + f);
        assert_eq!(inside.reached_s, Some(10.0));
        let mut out = WaypointWatch::new((wp, 1000.0), at(wp, -3000.0, 1500.0));
        out.stretch(at(wp, 3000.0, 1500.0), |f| f);
        assert_eq!(out.reached_s, None);
        assert!((out.closest_m - 1500.0).abs() < 1.0, "{}", out.closest_m);
    }

    #[test]
    fn a_step_that_stays_outside_the_distance_does_not_reach() {
        let wp = GeoPoint::new(43.0, 7.0);
        let mut w = WaypointWatch::new((wp, 10.0), at(wp, -100.0, 50.0));
        w.step(at(wp, 100.0, 50.0), 200.0, 200.0);
        assert_eq!(w.reached_s, None);
        assert!((w.closest_m - 50.0).abs() < 0.05, "{}", w.closest_m);
        // Standing still: the distance where it stands.
        w.step(at(wp, 100.0, 50.0), 300.0, 100.0);
        assert!((w.closest_m - 50.0).abs() < 0.05);
    }
}
