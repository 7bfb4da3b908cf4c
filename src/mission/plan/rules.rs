//! The rules a plan's own fields must follow, checked before anything is resolved: names,
//! waypoints, the launch time and position, the battery pack and charge, the time step, and
//! the limits, including the bounds that keep a run's cost (its duration over its step) within
//! what any mission needs.

use super::{MissionPlan, PlanError, START_WAYPOINT};
use crate::dive::TimeStep;
use crate::vehicle::{BatteryPack, Vehicle};

/// Launch years a plan may give: gliders have flown since the 1990s, and a plan for after 2100
/// (or the year 1) is a typo or an attack, not a mission; the bound keeps every time the
/// mission computes far inside what the date types hold.
pub const START_YEARS: std::ops::RangeInclusive<i32> = 1990..=2100;

/// The largest validation distance, m: a waypoint "hit" from 100 km away is no waypoint (the
/// usual radius is 0.5 to 5 km), and distances beyond it overflow nothing but mean nothing.
pub const MAX_VALIDATION_DISTANCE_M: f64 = 100_000.0;

/// Longest name of a plan, characters (waypoint and profile names too).
pub const MAX_PLAN_NAME_CHARS: usize = 200;

/// The smallest fixed step, s. The glider itself samples every 20 s; the finest step any test
/// or example flies is 1 s (turns at speed over the turning radius). A 0.1 s step over a long
/// plan cost 13.7 s of CPU per forecast for no better track.
pub const MIN_FIXED_STEP_S: f64 = 1.0;
/// The longest plan with a fixed step, days: a year, three times the longest example (120-day
/// default limit), and at a 1 s step still a bounded run.
pub const MAX_FIXED_STEP_DURATION_DAYS: f64 = 365.0;
/// The longest plan with adaptive steps, days (steps grow to the plan's `max_step_s` where the
/// water does not change, so a long plan stays cheap).
pub const MAX_ADAPTIVE_DURATION_DAYS: f64 = 3650.0;

impl MissionPlan {
    /// Checks the plan's own fields, in the order they are reported, and returns the battery
    /// pack it names. The profiles and the segments are checked as they are resolved.
    pub(super) fn check_rules<'v>(
        &self,
        vehicle: &'v dyn Vehicle,
        origin: &str,
    ) -> Result<&'v BatteryPack, PlanError> {
        let err = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        if self.waypoints.is_empty() {
            return Err(err("waypoints".into(), "the plan has no waypoints".into()));
        }
        // Names follow the library's one rule (no control characters: they reach tables and logs).
        let named = [("name".to_string(), Some(self.name.as_str()))]
            .into_iter()
            .chain(
                self.waypoints
                    .iter()
                    .enumerate()
                    .map(|(i, w)| (format!("waypoints[{i}].name"), w.name.as_deref())),
            )
            .chain(self.navigation_profiles.iter().enumerate().map(|(i, p)| {
                (
                    format!("navigation_profiles[{i}].name"),
                    Some(p.name.as_str()),
                )
            }))
            .chain(
                self.payload_profiles
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (format!("payload_profiles[{i}].name"), Some(p.name.as_str()))),
            );
        for (field, name) in named {
            if let Some(name) = name {
                crate::names::checked_name(name, MAX_PLAN_NAME_CHARS)
                    .map_err(|e| err(field, e.message))?;
            }
        }
        let mut names: Vec<&str> = self
            .waypoints
            .iter()
            .filter_map(|w| w.name.as_deref())
            .collect();
        names.sort_unstable();
        if let Some(d) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(err(
                "waypoints".into(),
                format!("the name '{}' is given to more than one waypoint", d[0]),
            ));
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            if w.name.as_deref() == Some(START_WAYPOINT) {
                return Err(err(
                    format!("waypoints[{i}].name"),
                    format!(
                        "'{START_WAYPOINT}' is reserved for the launch position (a segment may \
                         fly from = \"{START_WAYPOINT}\"): give this waypoint another name"
                    ),
                ));
            }
            if !w.position().is_valid() || w.lon_deg.abs() > 180.0 {
                return Err(err(
                    format!("waypoints[{i}]"),
                    format!(
                        "position ({}, {}) is not a valid latitude/longitude",
                        w.lat_deg, w.lon_deg
                    ),
                ));
            }
            if !(w.validation_distance_m.is_finite()
                && w.validation_distance_m > 0.0
                && w.validation_distance_m <= MAX_VALIDATION_DISTANCE_M)
            {
                return Err(err(
                    format!("waypoints[{i}].validation_distance_m"),
                    format!(
                        "must be a distance in metres in (0, {MAX_VALIDATION_DISTANCE_M}], got {}",
                        w.validation_distance_m
                    ),
                ));
            }
        }
        {
            use chrono::Datelike;
            let year = self.start_time.year();
            if !START_YEARS.contains(&year) {
                return Err(err(
                    "start_time".into(),
                    format!(
                        "{} is in the year {year}: a launch must be in {} to {}",
                        self.start_time.to_rfc3339(),
                        START_YEARS.start(),
                        START_YEARS.end()
                    ),
                ));
            }
        }
        if let Some(start) = self.start {
            if !start.is_valid() || start.lon_deg.abs() > 180.0 {
                return Err(err(
                    "start".into(),
                    format!(
                        "({}, {}) is not a valid position",
                        start.lat_deg, start.lon_deg
                    ),
                ));
            }
        }
        let pack = vehicle.battery_pack(&self.battery_pack).ok_or_else(|| {
            let known: Vec<&str> = vehicle
                .battery_packs()
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            err(
                "battery_pack".into(),
                format!(
                    "unknown pack '{}'; the {} has {}",
                    self.battery_pack,
                    vehicle.model_name(),
                    known.join(", ")
                ),
            )
        })?;
        if !(self.initial_charge_percent.is_finite()
            && self.initial_charge_percent > 0.0
            && self.initial_charge_percent <= 100.0)
        {
            return Err(err(
                "initial_charge_percent".into(),
                format!("must be in (0, 100], got {}", self.initial_charge_percent),
            ));
        }
        self.time_step
            .validate()
            .map_err(|m| err("time_step".into(), m))?;
        let l = &self.limits;
        if !(l.max_duration_days.is_finite()
            && l.max_duration_days > 0.0
            && l.max_duration_days <= 3650.0)
        {
            return Err(err(
                "limits.max_duration_days".into(),
                format!("must be in (0, 3650], got {}", l.max_duration_days),
            ));
        }
        self.check_cost_limits()
            .map_err(|(field, message)| err(field, message))?;
        if !(l.critical_battery_percent.is_finite()
            && (0.0..100.0).contains(&l.critical_battery_percent))
        {
            return Err(err(
                "limits.critical_battery_percent".into(),
                format!("must be in [0, 100), got {}", l.critical_battery_percent),
            ));
        }
        if l.unreachable_after_cycles == 0 {
            return Err(err(
                "limits.unreachable_after_cycles".into(),
                "must be at least 1".into(),
            ));
        }
        Ok(pack)
    }

    /// Refuses plans that would cost far more to simulate than any mission needs (the cost of a
    /// run grows as its duration over its step): a fixed step no smaller than
    /// [`MIN_FIXED_STEP_S`], and no longer than [`MAX_FIXED_STEP_DURATION_DAYS`] with one
    /// ([`MAX_ADAPTIVE_DURATION_DAYS`] with adaptive steps, which grow where nothing changes).
    /// Returns the field at fault and why.
    fn check_cost_limits(&self) -> Result<(), (String, String)> {
        let days = self.limits.max_duration_days;
        match self.time_step {
            TimeStep::Fixed { step_s } => {
                if step_s < MIN_FIXED_STEP_S {
                    return Err((
                        "time_step.step_s".into(),
                        format!(
                            "a fixed step must be at least {MIN_FIXED_STEP_S} s (finer steps cost \
                             CPU without changing the track: use mode = \"adaptive\"), got {step_s}"
                        ),
                    ));
                }
                if days > MAX_FIXED_STEP_DURATION_DAYS {
                    return Err((
                        "limits.max_duration_days".into(),
                        format!(
                            "with a fixed step a plan lasts at most \
                             {MAX_FIXED_STEP_DURATION_DAYS} days ({MAX_ADAPTIVE_DURATION_DAYS} \
                             with mode = \"adaptive\"), got {days}"
                        ),
                    ));
                }
            }
            TimeStep::Adaptive { .. } => {
                if days > MAX_ADAPTIVE_DURATION_DAYS {
                    return Err((
                        "limits.max_duration_days".into(),
                        format!(
                            "a plan lasts at most {MAX_ADAPTIVE_DURATION_DAYS} days, got {days}"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{name, refused, to_calvi_from_launch};
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn launch_years_and_validation_distances_out_of_range_are_refused() {
        for year in [1, 1989, 2101, 3000, 9999] {
            let mut plan = to_calvi_from_launch();
            plan.start_time = format!("{year:04}-03-01T06:00:00Z").parse().unwrap();
            let e = refused(&plan);
            assert_eq!(e.field, "start_time", "{year}: {e}");
            assert!(e.message.contains(&format!("year {year}")), "{e}");
        }
        for year in [1990, 2100] {
            let mut plan = to_calvi_from_launch();
            plan.start_time = format!("{year}-03-01T06:00:00Z").parse().unwrap();
            plan.validate(&SeaExplorer::default_config(), "test")
                .unwrap();
        }
        for d in [1.8e19, 100_001.0, 0.0, -1.0, f64::NAN] {
            let mut plan = to_calvi_from_launch();
            plan.waypoints[0].validation_distance_m = d;
            assert_eq!(
                refused(&plan).field,
                "waypoints[0].validation_distance_m",
                "{d}"
            );
        }
    }

    #[test]
    fn start_is_a_reserved_waypoint_name() {
        let mut plan = crate::mission::scenarios::nice_calvi();
        plan.waypoints[1].name = Some(START_WAYPOINT.into());
        plan.segments[0].to = name(START_WAYPOINT);
        let e = refused(&plan);
        assert_eq!(e.field, "waypoints[1].name");
        assert!(e.message.contains("reserved"), "{e}");
    }
}
