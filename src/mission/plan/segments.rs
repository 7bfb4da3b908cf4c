//! The segments a plan flies, resolved to waypoint indices: the plan's own or those it implies
//! (from its `start` through every waypoint in order), each chained to the previous one, and
//! the launch position appended as one more waypoint, named `start`, when the first segment
//! flies from it.

use super::{MissionPlan, PlanError, ResolvedSegment, START_WAYPOINT, Segment, WaypointRef};
use crate::geo::GeoPoint;

/// A plan's route resolved: what [`super::ResolvedPlan`] flies between.
pub(super) struct Route {
    pub segments: Vec<ResolvedSegment>,
    /// Position and validation distance (m) of each waypoint, the launch position last when the
    /// first segment flies from it.
    pub waypoints: Vec<(GeoPoint, f64)>,
    pub waypoint_names: Vec<String>,
    /// The launch position: the plan's `start`, or the first segment's `from` waypoint.
    pub start: GeoPoint,
}

impl MissionPlan {
    /// The segments the plan flies: its own `segments`, or, when it gives none, the ones it
    /// implies: from `start` (when given, else from the first waypoint) through every waypoint
    /// in order, with its only navigation and payload profiles. Errors name `segments` (or
    /// `start`) and say what is missing.
    pub fn segments_to_fly(&self, origin: &str) -> Result<Vec<Segment>, PlanError> {
        if !self.segments.is_empty() {
            return Ok(self.segments.clone());
        }
        let err = |field: &str, message: String| PlanError {
            origin: origin.into(),
            field: field.into(),
            message,
        };
        if self.waypoints.is_empty() {
            return Err(err("waypoints", "the plan has no waypoints".into()));
        }
        if self.start.is_none() && self.waypoints.len() < 2 {
            return Err(err(
                "start",
                "the plan has one waypoint and no segments, so it flies there from its launch \
                 position: give start = { lat_deg, lon_deg } (or segments between waypoints)"
                    .into(),
            ));
        }
        let only = |kind: &str, names: Vec<&str>| -> Result<String, PlanError> {
            match names.as_slice() {
                [name] => Ok(name.to_string()),
                _ => Err(err(
                    "segments",
                    format!(
                        "the plan has no segments, so it flies through its waypoints in order with \
                         its only {kind} profile, but it has {}: give segments to say which \
                         profile flies where",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            format!("{} ({})", names.len(), names.join(", "))
                        }
                    ),
                )),
            }
        };
        let navigation = only(
            "navigation",
            self.navigation_profiles
                .iter()
                .map(|p| p.name.as_str())
                .collect(),
        )?;
        let payload = only(
            "payload",
            self.payload_profiles
                .iter()
                .map(|p| p.name.as_str())
                .collect(),
        )?;
        let mut stops = Vec::with_capacity(self.waypoints.len() + 1);
        if self.start.is_some() {
            stops.push(WaypointRef::Name(START_WAYPOINT.into()));
        }
        stops.extend((0..self.waypoints.len()).map(WaypointRef::Index));
        Ok(stops
            .windows(2)
            .map(|w| Segment {
                from: w[0].clone(),
                to: w[1].clone(),
                navigation_profile: navigation.clone(),
                payload_profile: payload.clone(),
            })
            .collect())
    }

    /// The waypoint a reference names, if any.
    pub fn waypoint_by_ref(&self, r: &WaypointRef) -> Option<&super::Waypoint> {
        self.waypoint_index(r).map(|i| &self.waypoints[i])
    }

    fn waypoint_index(&self, r: &WaypointRef) -> Option<usize> {
        match r {
            WaypointRef::Index(i) => (*i < self.waypoints.len()).then_some(*i),
            WaypointRef::Name(n) => self
                .waypoints
                .iter()
                .position(|w| w.name.as_deref() == Some(n.as_str())),
        }
    }

    /// Resolves the segments to fly against the plan's waypoints and profiles, checking that
    /// every reference resolves and that the segments chain.
    pub(super) fn resolve_route(&self, origin: &str) -> Result<Route, PlanError> {
        let err = |field: String, message: String| PlanError {
            origin: origin.into(),
            field,
            message,
        };
        let find_unique = |kind: &str,
                           names: Vec<&str>,
                           wanted: &str,
                           field: String|
         -> Result<usize, PlanError> {
            let hits: Vec<usize> = names
                .iter()
                .enumerate()
                .filter(|(_, n)| **n == wanted)
                .map(|(i, _)| i)
                .collect();
            match hits.as_slice() {
                [i] => Ok(*i),
                [] => Err(err(
                    field,
                    format!(
                        "no {kind} named '{wanted}' (the plan has {})",
                        names.join(", ")
                    ),
                )),
                _ => Err(err(
                    field,
                    format!("{kind} name '{wanted}' is used more than once"),
                )),
            }
        };
        let to_fly = self.segments_to_fly(origin)?;
        // The launch position, when a segment flies from it, is resolved as one more waypoint
        // after the plan's own.
        let start_index = self.waypoints.len();
        let is_start = |r: &WaypointRef| matches!(r, WaypointRef::Name(n) if n == START_WAYPOINT);
        let mut segments = Vec::with_capacity(to_fly.len());
        for (i, s) in to_fly.iter().enumerate() {
            let from = if is_start(&s.from) {
                if i > 0 {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "'{START_WAYPOINT}' is the launch position: only the first segment \
                             can fly from it"
                        ),
                    ));
                }
                if self.start.is_none() {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "'{START_WAYPOINT}' is the launch position, but the plan has no \
                             `start`: give start = {{ lat_deg, lon_deg }}"
                        ),
                    ));
                }
                start_index
            } else {
                self.waypoint_index(&s.from).ok_or_else(|| {
                    err(
                        format!("segments[{i}].from"),
                        format!("no waypoint {}", s.from),
                    )
                })?
            };
            if is_start(&s.to) {
                return Err(err(
                    format!("segments[{i}].to"),
                    format!(
                        "'{START_WAYPOINT}' is the launch position, which a segment cannot go \
                         to: add a waypoint there to come back"
                    ),
                ));
            }
            let to = self
                .waypoint_index(&s.to)
                .ok_or_else(|| err(format!("segments[{i}].to"), format!("no waypoint {}", s.to)))?;
            if from == to {
                return Err(err(
                    format!("segments[{i}]"),
                    "a segment must go to another waypoint".into(),
                ));
            }
            if let Some(prev) = segments.last().map(|p: &ResolvedSegment| p.to) {
                if prev != from {
                    return Err(err(
                        format!("segments[{i}].from"),
                        format!(
                            "segment {i} starts at waypoint {} but segment {} ended at waypoint #{prev}",
                            s.from,
                            i - 1
                        ),
                    ));
                }
            }
            let navigation = find_unique(
                "navigation profile",
                self.navigation_profiles
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect(),
                &s.navigation_profile,
                format!("segments[{i}].navigation_profile"),
            )?;
            let payload = find_unique(
                "payload profile",
                self.payload_profiles
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect(),
                &s.payload_profile,
                format!("segments[{i}].payload_profile"),
            )?;
            segments.push(ResolvedSegment {
                from,
                to,
                navigation,
                payload,
            });
        }
        let mut waypoints: Vec<(GeoPoint, f64)> = self
            .waypoints
            .iter()
            .map(|w| (w.position(), w.validation_distance_m))
            .collect();
        let mut waypoint_names: Vec<String> = self
            .waypoints
            .iter()
            .enumerate()
            .map(|(i, w)| w.name.clone().unwrap_or_else(|| format!("#{i}")))
            .collect();
        if let (Some(first), Some(start)) = (segments.first(), self.start) {
            if first.from == start_index {
                // Its position passed the `start` rule, the same as a waypoint's. It is never a
                // target: its validation distance is that of the waypoint it leads to (checked
                // by the rules too), so every entry has a valid one.
                waypoints.push((start, waypoints[first.to].1));
                waypoint_names.push(START_WAYPOINT.into());
            }
        }
        // `segments` is never empty here: `segments_to_fly` gives at least one or an error.
        let start = self.start.unwrap_or_else(|| waypoints[segments[0].from].0);
        Ok(Route {
            segments,
            waypoints,
            waypoint_names,
            start,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{name, refused, segment, to_calvi_from_launch};
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn a_single_waypoint_flies_from_the_launch_position() {
        let plan = to_calvi_from_launch();
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let launch = plan.start.unwrap();
        assert_eq!(r.start, launch);
        assert_eq!(r.waypoint_names, vec!["Calvi", START_WAYPOINT]);
        assert_eq!(
            r.waypoints[1],
            (launch, plan.waypoints[0].validation_distance_m)
        );
        assert_eq!(
            r.segments,
            vec![ResolvedSegment {
                from: 1,
                to: 0,
                navigation: 0,
                payload: 0
            }]
        );
    }

    #[test]
    fn without_segments_the_plan_flies_every_waypoint_in_order() {
        // With a start: start → Nice → Calvi.
        let mut plan = crate::mission::scenarios::nice_calvi();
        plan.segments.clear();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let pairs: Vec<(usize, usize)> = r.segments.iter().map(|s| (s.from, s.to)).collect();
        assert_eq!(pairs, vec![(2, 0), (0, 1)]);
        assert_eq!(r.waypoint_names[2], START_WAYPOINT);
        // Without: Nice → Calvi from Nice, as a plan with that one segment, and no start entry.
        plan.start = None;
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        let explicit = crate::mission::scenarios::nice_calvi()
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!(r, explicit);
        assert_eq!(r.waypoints.len(), 2);
    }

    #[test]
    fn implied_segments_need_a_start_or_two_waypoints_and_one_profile_of_each() {
        let mut plan = to_calvi_from_launch();
        plan.start = None;
        let e = refused(&plan);
        assert_eq!(e.field, "start");
        assert!(e.message.contains("give start"), "{e}");

        let mut plan = to_calvi_from_launch();
        let mut shallow = plan.navigation_profiles[0].clone();
        shallow.name = "shallow".into();
        plan.navigation_profiles.push(shallow);
        let e = refused(&plan);
        assert_eq!(e.field, "segments");
        assert!(
            e.message.contains("navigation") && e.message.contains("deep, shallow"),
            "{e}"
        );

        let mut plan = to_calvi_from_launch();
        plan.payload_profiles.clear();
        let e = refused(&plan);
        assert_eq!(e.field, "segments");
        assert!(
            e.message.contains("payload profile, but it has none"),
            "{e}"
        );
    }

    #[test]
    fn a_segment_may_fly_from_start_first_only() {
        let mut plan = crate::mission::scenarios::nice_calvi();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        plan.segments = vec![
            segment(name(START_WAYPOINT), name("Nice")),
            segment(name("Nice"), name("Calvi")),
        ];
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!((r.segments[0].from, r.segments[0].to), (2, 0));
        assert_eq!(r.waypoints[2].0, plan.start.unwrap());

        // Later than first: refused, naming the segment.
        let mut later = plan.clone();
        later.segments = vec![
            segment(name("Nice"), name("Calvi")),
            segment(name(START_WAYPOINT), name("Nice")),
        ];
        let e = refused(&later);
        assert_eq!(e.field, "segments[1].from");
        assert!(e.message.contains("first segment"), "{e}");

        // Without a start.
        let mut no_start = plan.clone();
        no_start.start = None;
        let e = refused(&no_start);
        assert_eq!(e.field, "segments[0].from");
        assert!(e.message.contains("give start"), "{e}");

        // As a destination.
        let mut back = plan.clone();
        back.segments
            .push(segment(name("Calvi"), name(START_WAYPOINT)));
        let e = refused(&back);
        assert_eq!(e.field, "segments[2].to");

        // A start that is not a position.
        let mut bad = plan.clone();
        bad.start = Some(GeoPoint::new(91.0, 7.3));
        assert_eq!(refused(&bad).field, "start");

        // The chaining check still holds after a start segment.
        let mut broken = plan.clone();
        broken.segments[1] = segment(name("Calvi"), name("Nice"));
        assert_eq!(refused(&broken).field, "segments[1].from");
    }

    #[test]
    fn a_start_that_no_segment_uses_adds_no_waypoint() {
        let mut plan = crate::mission::scenarios::nice_calvi();
        plan.start = Some(GeoPoint::new(43.65, 7.30));
        let r = plan
            .validate(&SeaExplorer::default_config(), "test")
            .unwrap();
        assert_eq!(r.waypoints.len(), 2);
        assert_eq!(r.start, plan.start.unwrap());
    }
}
