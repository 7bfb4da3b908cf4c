//! Is this report usable? The checks every surfacing goes through before it may move the
//! internal model, whoever posts it (a JSON surfacing, a telemetry file, a replay).
//!
//! A report is judged against the reports already *used*, never against ones set aside, so a
//! single wrong report cannot make the correct ones after it look wrong:
//! - a fix far outside the mission's time window, or dated much later than its dive number
//!   allows (a glider clock a day off), is a time outlier;
//! - a fix implying a speed no glider and no current reach from its neighbours in time is
//!   implausible;
//! - a fix older than the newest used one is late (stored in time order, not used);
//! - a fix whose dive number is not beyond the newest used one is a repeat.
//!
//! A dead-reckoned position given with a fix is judged on its own: it must lie within the
//! glider's reach from the previous fix and imply a current an ocean can have. A bad one is
//! ignored (the model dead-reckons itself instead); the fix is still used.

use crate::geo::{GeoPoint, distance_m};
use crate::time::rfc3339;
use serde::{Deserialize, Serialize};

/// A fix the model has used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UsedFix {
    pub time_s: f64,
    pub position: GeoPoint,
    pub dive: u32,
    /// A report's fix (`false`: the plan's launch, which a first fix before any dive updates).
    pub reported: bool,
}

/// Bounds of what is physically possible.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JudgeLimits {
    /// Fastest plausible speed over ground between fixes (the glider plus the strongest
    /// current), m/s.
    pub max_ground_speed_mps: f64,
    /// Fastest a glider moves through water, m/s.
    pub max_through_water_mps: f64,
    /// Fixes closer than this to a neighbour are never judged implausible (GPS scatter), m.
    pub position_tolerance_m: f64,
}

impl Default for JudgeLimits {
    fn default() -> Self {
        Self {
            // The Gulf Stream's core reaches about 2.5 m/s; gliders make 0.5 m/s.
            max_ground_speed_mps: 3.0,
            // About twice the fastest buoyancy glider (1 kt): generous for a dead reckoning.
            max_through_water_mps: 1.0,
            position_tolerance_m: 500.0,
        }
    }
}

/// How far a first fix may be from the plan's launch position without being judged against
/// it, m: deployments start a few kilometres from where the plan says.
const LAUNCH_TOLERANCE_M: f64 = 20_000.0;

/// The time a mission can plausibly report in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionWindow {
    pub start_s: f64,
    /// The plan's start plus its maximum duration.
    pub end_s: f64,
    /// The cycle length the model expects (surfacing to surfacing), s, if it has one.
    pub expected_cycle_s: Option<f64>,
}

/// What to do with a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Use,
    /// Older than the newest used report.
    Late {
        newest_s: f64,
    },
    /// Not a new dive.
    Repeat {
        dive: u32,
        newest_dive: u32,
        newest_s: f64,
    },
    /// An impossible position.
    Implausible(String),
    /// An impossible time.
    TimeOutlier(String),
}

impl Verdict {
    /// `used`, `late`, `repeat` or `rejected`.
    pub fn status(&self) -> &'static str {
        match self {
            Verdict::Use => "used",
            Verdict::Late { .. } => "late",
            Verdict::Repeat { .. } => "repeat",
            Verdict::Implausible(_) | Verdict::TimeOutlier(_) => "rejected",
        }
    }

    /// Why the report is not used, starting with its status word (`late`, `repeat`,
    /// `implausible`, `time outlier`), or `None` for a report that is used.
    pub fn flag(&self) -> Option<String> {
        match self {
            Verdict::Use => None,
            Verdict::Late { newest_s } => Some(format!(
                "late: older than the newest surfacing ({}); stored in time order, not used for the forecast",
                rfc3339(*newest_s)
            )),
            Verdict::Repeat {
                dive,
                newest_dive,
                newest_s,
            } => Some(format!(
                "repeat: dive {dive} after dive {newest_dive} at {}: a repeated fix of the same surfacing, or a dive counter gone backwards; stored, not used",
                rfc3339(*newest_s)
            )),
            Verdict::Implausible(why) => Some(format!("implausible fix: {why}")),
            Verdict::TimeOutlier(why) => Some(format!("time outlier: {why}")),
        }
    }

    /// The status a stored flag stands for (the inverse of [`Verdict::flag`], and of the older
    /// flags that began `dive N after …` for repeats).
    pub fn status_of_flag(flag: Option<&str>) -> &'static str {
        match flag {
            None => "used",
            Some(f) if f.starts_with("late") => "late",
            Some(f) if f.starts_with("repeat") || f.starts_with("dive ") => "repeat",
            Some(_) => "rejected",
        }
    }
}

/// Judges a fix at `time_s`/`position` of dive `dive` against the used fixes (any order).
pub fn judge_fix(
    time_s: f64,
    position: GeoPoint,
    dive: u32,
    used: &[UsedFix],
    window: &MissionWindow,
    limits: &JudgeLimits,
) -> Verdict {
    let cycle_s = window.expected_cycle_s.filter(|c| *c > 0.0);
    // A cycle's worth of slack past the plan's end: the last surfacing may come after it.
    let slack_s = cycle_s.unwrap_or(6.0 * 3600.0).max(3600.0);
    if time_s > window.end_s + slack_s {
        return Verdict::TimeOutlier(format!(
            "{} is after the end of the mission's longest duration ({}): check the glider's clock",
            rfc3339(time_s),
            rfc3339(window.end_s)
        ));
    }
    let before = used
        .iter()
        .filter(|u| u.time_s < time_s)
        .max_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let after = used
        .iter()
        .filter(|u| u.time_s > time_s)
        .min_by(|a, b| a.time_s.total_cmp(&b.time_s));
    for u in [before, after].into_iter().flatten() {
        let d = distance_m(u.position, position);
        let dt = (time_s - u.time_s).abs();
        let speed = d / dt.max(1.0);
        // The plan's launch is where the pilot meant to start, not a fix: only a report far
        // beyond it (a latitude and longitude swapped) is judged against it.
        let tolerance_m = if u.reported {
            limits.position_tolerance_m
        } else {
            LAUNCH_TOLERANCE_M.max(limits.position_tolerance_m)
        };
        if speed > limits.max_ground_speed_mps && d > tolerance_m {
            return Verdict::Implausible(format!(
                "{d:.0} m in {dt:.0} s from the fix at {} is {speed:.1} m/s, more than {} m/s",
                rfc3339(u.time_s),
                limits.max_ground_speed_mps
            ));
        }
    }
    let newest = used.iter().max_by(|a, b| a.time_s.total_cmp(&b.time_s));
    if let Some(n) = newest {
        if time_s <= n.time_s {
            return Verdict::Late { newest_s: n.time_s };
        }
        if dive <= n.dive && (n.reported || dive < n.dive) {
            return Verdict::Repeat {
                dive,
                newest_dive: n.dive,
                newest_s: n.time_s,
            };
        }
        // Each dive takes about a cycle: a fix dated far beyond what its dive count allows
        // has a wrong clock (a dive count jump of many is a gap in the reports, and allowed).
        // The plan's launch is no report: a glider may start hours or days after its plan.
        if !n.reported {
            return Verdict::Use;
        }
        let cycles = (dive - n.dive) as f64;
        let cycle = cycle_s.unwrap_or(12.0 * 3600.0);
        let allowed_s = 3.0 * cycles * cycle + 12.0 * 3600.0;
        let elapsed_s = time_s - n.time_s;
        if elapsed_s > allowed_s {
            return Verdict::TimeOutlier(format!(
                "dive {dive} is {} dive(s) after dive {} at {}, yet {:.1} h later, where about {:.1} h were expected (at most {:.1} h are accepted): check the glider's clock",
                dive - n.dive,
                n.dive,
                rfc3339(n.time_s),
                elapsed_s / 3600.0,
                cycles * cycle / 3600.0,
                allowed_s / 3600.0
            ));
        }
    }
    Verdict::Use
}

/// Judges a dead-reckoned position reported with a fix, against the fix before it.
pub fn judge_dead_reckoned(
    previous: &UsedFix,
    fix_time_s: f64,
    fix_position: GeoPoint,
    dead_reckoned: GeoPoint,
    limits: &JudgeLimits,
) -> Result<(), String> {
    let dt = fix_time_s - previous.time_s;
    if dt <= 0.0 {
        return Err("the fix is not after the previous one".into());
    }
    let through_water_m = distance_m(previous.position, dead_reckoned);
    let reach_m = limits.max_through_water_mps * dt + limits.position_tolerance_m;
    if through_water_m > reach_m {
        return Err(format!(
            "the dead-reckoned position is {:.1} km from the previous fix, beyond the {:.1} km a glider covers through water in {:.1} h",
            through_water_m / 1000.0,
            reach_m / 1000.0,
            dt / 3600.0
        ));
    }
    let drift_m = distance_m(dead_reckoned, fix_position);
    let current = drift_m / dt;
    if current > limits.max_ground_speed_mps && drift_m > limits.position_tolerance_m {
        return Err(format!(
            "the dead-reckoned position is {:.1} km from the fix: a current of {current:.1} m/s, more than {} m/s",
            drift_m / 1000.0,
            limits.max_ground_speed_mps
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::offset_ned;

    const T: f64 = 1_750_000_000.0;
    const H: f64 = 3600.0;

    fn window() -> MissionWindow {
        MissionWindow {
            start_s: T - 86_400.0,
            end_s: T + 30.0 * 86_400.0,
            expected_cycle_s: Some(3.0 * H),
        }
    }

    fn p0() -> GeoPoint {
        GeoPoint::new(43.5, 7.5)
    }

    fn used() -> Vec<UsedFix> {
        (0..4)
            .map(|i| UsedFix {
                time_s: T + i as f64 * 3.0 * H,
                position: offset_ned(p0(), i as f64 * 3000.0, 0.0),
                dive: i,
                reported: true,
            })
            .collect()
    }

    #[test]
    fn a_fix_a_day_ahead_is_an_outlier_and_the_next_good_fix_is_used() {
        let limits = JudgeLimits::default();
        let mut history = used();
        let last = *history.last().unwrap();
        let near = offset_ned(last.position, 3000.0, 0.0);
        // Dive 4 with a clock 23 h ahead.
        let v = judge_fix(
            last.time_s + 3.0 * H + 23.0 * H,
            near,
            4,
            &history,
            &window(),
            &limits,
        );
        assert_eq!(v.status(), "rejected", "{v:?}");
        assert!(v.flag().unwrap().starts_with("time outlier"), "{v:?}");
        // The outlier is not used, so the correct dive 4 three hours later is not "late".
        let v = judge_fix(last.time_s + 3.0 * H, near, 4, &history, &window(), &limits);
        assert_eq!(v, Verdict::Use);
        history.push(UsedFix {
            time_s: last.time_s + 3.0 * H,
            position: near,
            dive: 4,
            reported: true,
        });
        // Reports gone missing: dive 9 fifteen hours later is fine.
        let v = judge_fix(
            last.time_s + 18.0 * H,
            offset_ned(near, 15_000.0, 0.0),
            9,
            &history,
            &window(),
            &limits,
        );
        assert_eq!(v, Verdict::Use);
    }

    #[test]
    fn late_repeat_implausible_and_beyond_the_mission() {
        let limits = JudgeLimits::default();
        let history = used();
        let last = *history.last().unwrap();
        let v = judge_fix(
            last.time_s - 60.0,
            last.position,
            3,
            &history,
            &window(),
            &limits,
        );
        assert_eq!(v.status(), "late");
        let v = judge_fix(
            last.time_s + 600.0,
            last.position,
            3,
            &history,
            &window(),
            &limits,
        );
        assert_eq!(v.status(), "repeat");
        assert_eq!(Verdict::status_of_flag(v.flag().as_deref()), "repeat");
        assert_eq!(
            Verdict::status_of_flag(Some("dive 3 after dive 3 at ...")),
            "repeat"
        );
        // 100 km in 3 h is 9 m/s.
        let v = judge_fix(
            last.time_s + 3.0 * H,
            offset_ned(last.position, 100_000.0, 0.0),
            4,
            &history,
            &window(),
            &limits,
        );
        assert_eq!(v.status(), "rejected");
        assert!(v.flag().unwrap().starts_with("implausible"));
        let w = window();
        let v = judge_fix(w.end_s + 5.0 * H, last.position, 500, &history, &w, &limits);
        assert!(matches!(v, Verdict::TimeOutlier(_)), "{v:?}");
        // With no fix used yet, a first fix is used.
        assert_eq!(judge_fix(T, p0(), 1, &[], &w, &limits), Verdict::Use);
    }

    #[test]
    fn dead_reckoned_positions_are_judged_against_the_glider_and_the_ocean() {
        let limits = JudgeLimits::default();
        let prev = UsedFix {
            time_s: T,
            position: p0(),
            dive: 1,
            reported: true,
        };
        let fix = offset_ned(p0(), 3000.0, 500.0);
        let dr = offset_ned(p0(), 3000.0, 0.0);
        assert!(judge_dead_reckoned(&prev, T + 3.0 * H, fix, dr, &limits).is_ok());
        // 7000 km away: beyond any glider's reach in 3 h.
        let far = GeoPoint::new(-10.0, 60.0);
        let err = judge_dead_reckoned(&prev, T + 3.0 * H, fix, far, &limits).unwrap_err();
        assert!(err.contains("beyond"), "{err}");
        // Within reach of the previous fix but 10 km from the new one in 1 h: 2.8 m/s is an
        // ocean current; 20 km is not.
        let dr = offset_ned(p0(), 0.0, 0.0);
        let fix_far = offset_ned(p0(), 0.0, 20_000.0);
        let err = judge_dead_reckoned(&prev, T + H, fix_far, dr, &limits).unwrap_err();
        assert!(err.contains("current"), "{err}");
        assert!(judge_dead_reckoned(&prev, T - 1.0, fix, dr, &limits).is_err());
    }
}
