//! A `.msn`'s settings, profiles and path, with the caller's options, put together into a
//! [`MissionPlan`]: one navigation profile per `[profiles]` entry, one waypoint and one segment
//! per `[path]` entry, the options' payload for every segment, and notes on what came from
//! where.

use super::lines::{PathEntry, ProfileEntry, Settings};
use super::{MsnError, MsnOptions, MsnPlan};
use crate::mission::plan::{
    MissionPlan, NavigationProfile, START_WAYPOINT, Segment, Waypoint, WaypointRef,
};

/// A navigation profile with the plan schema's defaults (taken from the schema itself, so they
/// cannot drift apart).
fn default_profile(name: &str) -> Result<NavigationProfile, String> {
    serde_json::from_value(serde_json::json!({ "name": name }))
        .map_err(|e| format!("the plan schema's navigation profile defaults: {e}"))
}

/// The plan, with the notes gathered while reading and those on what the options supplied.
pub(super) fn build_plan(
    origin: &str,
    options: &MsnOptions,
    settings: Settings,
    profiles: Vec<ProfileEntry>,
    path: Vec<PathEntry>,
    mut notes: Vec<String>,
) -> Result<MsnPlan, MsnError> {
    let file_error = |message: String| MsnError::File {
        origin: origin.into(),
        message,
    };
    let mut navigation_profiles = Vec::with_capacity(profiles.len());
    for p in &profiles {
        let mut profile = default_profile(&p.name).map_err(file_error)?;
        profile.saw = Some(p.saw.clone());
        if let Some(z) = settings.surface_depth_m {
            profile.z_surface_m = z;
        }
        if let Some(a) = settings.altimeter_safety_m {
            profile.altimeter_safety_m = a;
        }
        if let Some(sr) = settings.yos_per_surfacing {
            profile.yos_per_surfacing = sr;
        }
        if let Some(t) = options.surface_time_s {
            profile.surface_time_s = t;
        }
        navigation_profiles.push(profile);
    }
    if !settings.unused.is_empty() {
        notes.push(format!(
            "not used by the simulator (default heading, zero setup and surfacing actuator \
             settings: the vehicle configuration models trim and surfacing): {}",
            settings.unused.join(", ")
        ));
    }
    let defaults = default_profile("defaults").map_err(file_error)?;
    for (missing, key, value) in [
        (
            settings.surface_depth_m.is_none(),
            "msn.inflection.surfaceDepth",
            format!("{} m", defaults.z_surface_m),
        ),
        (
            settings.altimeter_safety_m.is_none(),
            "msn.inflection.altitude",
            format!("{} m", defaults.altimeter_safety_m),
        ),
        (
            settings.yos_per_surfacing.is_none(),
            "msn.cycle.surfacingRate",
            format!("{}", defaults.yos_per_surfacing),
        ),
    ] {
        if missing {
            notes.push(format!(
                "{key} is not given: the plan's default {value} applies"
            ));
        }
    }
    let surface_time_s = options.surface_time_s.unwrap_or(defaults.surface_time_s);
    let payload = options.payload_profile();
    notes.push(format!(
        "not in a .msn, from the options: launch at ({:.5}, {:.5}) on {}, battery pack {}, \
         {} m validation distance at every waypoint, {} s at the surface, payload '{}'{}",
        options.start.lat_deg,
        options.start.lon_deg,
        options
            .start_time
            .to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
        options.battery_pack,
        options.validation_distance_m,
        surface_time_s,
        payload.name,
        if options.payload.is_none() {
            " (altimeter and radio, no sensors)"
        } else {
            ""
        }
    ));
    let waypoints: Vec<Waypoint> = path
        .iter()
        .map(|e| Waypoint {
            name: Some(e.name.clone()),
            lat_deg: e.lat_deg,
            lon_deg: e.lon_deg,
            validation_distance_m: options.validation_distance_m,
        })
        .collect();
    let segments: Vec<Segment> = path
        .iter()
        .enumerate()
        .map(|(i, e)| Segment {
            from: if i == 0 {
                WaypointRef::Name(START_WAYPOINT.into())
            } else {
                WaypointRef::Name(path[i - 1].name.clone())
            },
            to: WaypointRef::Name(e.name.clone()),
            navigation_profile: e.profile.clone(),
            payload_profile: payload.name.clone(),
        })
        .collect();
    let name = options.name.clone().unwrap_or_else(|| match &settings.id {
        Some(id) if !id.is_empty() => format!("msn {id}"),
        _ => "msn".to_string(),
    });
    // The remaining keys take the schema's defaults, as a plan file that omits them would.
    let plan = MissionPlan {
        name,
        start_time: options.start_time,
        start: Some(options.start),
        battery_pack: options.battery_pack.clone(),
        initial_charge_percent: 100.0,
        seed: 0,
        time_step: Default::default(),
        position_update: Default::default(),
        current_compensation: Default::default(),
        limits: Default::default(),
        waypoints,
        navigation_profiles,
        payload_profiles: vec![payload],
        segments,
    };
    Ok(MsnPlan {
        plan,
        notes,
        profile_lines: profiles.iter().map(|p| p.line).collect(),
        waypoint_lines: path.iter().map(|e| e.line).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{EXAMPLE, read};
    use crate::geo::GeoPoint;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn the_example_reads_into_a_plan() {
        let r = read(EXAMPLE).unwrap();
        let p = &r.plan;
        assert_eq!(p.name, "msn 42");
        assert_eq!(p.start, Some(GeoPoint::new(43.05, 5.95)));
        assert_eq!(p.battery_pack, "li-ion-standard");
        let names: Vec<_> = p
            .waypoints
            .iter()
            .map(|w| w.name.clone().unwrap())
            .collect();
        assert_eq!(names, ["a", "b"]);
        assert!((p.waypoints[0].lat_deg - 43.0).abs() < 1e-12);
        assert!((p.waypoints[0].lon_deg - 6.0).abs() < 1e-12);
        assert!((p.waypoints[1].lat_deg - (42.0 + 45.3 / 60.0)).abs() < 1e-12);
        assert!((p.waypoints[1].lon_deg - (6.0 + 10.5 / 60.0)).abs() < 1e-12);
        assert!(p.waypoints.iter().all(|w| w.validation_distance_m == 500.0));
        assert_eq!(p.navigation_profiles.len(), 2);
        let deep = &p.navigation_profiles[1];
        assert_eq!(deep.name, "deep");
        assert_eq!(
            deep.saw.as_deref(),
            Some("saw(PU-20; PD+20; ZT10; ZB500; BU+300; BD-300)")
        );
        assert_eq!(
            (
                deep.z_surface_m,
                deep.altimeter_safety_m,
                deep.yos_per_surfacing
            ),
            (5.0, 20.0, 2)
        );
        assert_eq!(deep.surface_time_s, 600.0);
        assert_eq!(deep.pitch_deg, None);
        assert_eq!(p.payload_profiles.len(), 1);
        let payload = &p.payload_profiles[0];
        assert!(payload.altimeter && payload.radio && payload.sensors.is_empty());
        let legs: Vec<_> = p
            .segments
            .iter()
            .map(|s| {
                (
                    s.from.to_string(),
                    s.to.to_string(),
                    s.navigation_profile.as_str(),
                )
            })
            .collect();
        assert_eq!(
            legs,
            [
                ("'start'".to_string(), "'a'".to_string(), "shallow"),
                ("'a'".to_string(), "'b'".to_string(), "deep")
            ]
        );
        assert_eq!(r.profile_lines, [11, 12]);
        assert_eq!(r.waypoint_lines, [15, 16]);
        // It validates, and the segments fly from the launch position.
        let resolved = p
            .validate(&SeaExplorer::default_config(), "test.msn")
            .unwrap();
        assert_eq!(resolved.waypoint_names, ["a", "b", "start"]);
        assert_eq!(resolved.cycle_plans[0].z_bottom_m, 150.0);
        assert_eq!(resolved.cycle_plans[1].descent.pitch_deg, 20.0);
    }

    #[test]
    fn notes_report_what_is_not_applied() {
        let notes = read(EXAMPLE).unwrap().notes;
        let has = |needle: &str| notes.iter().any(|n| n.contains(needle));
        assert!(has("line 5: msn.cycle.total=12"), "{notes:?}");
        assert!(has("no dive limit"), "{notes:?}");
        assert!(has("msn.srf.bal=+450 (line 7)"), "{notes:?}");
        assert!(has("line 8: unknown key msn.future.setting"), "{notes:?}");
        assert!(has("500 m validation distance"), "{notes:?}");
        // Every profile is flown: no note about an unused one.
        assert!(!has("no waypoint of the path flies it"), "{notes:?}");
        let unused = EXAMPLE.replace("b=wp(x610.500, y4245.300);deep;", "");
        let notes = read(&unused).unwrap().notes;
        assert!(
            notes.iter().any(|n| n.contains("line 12: profile 'deep'")),
            "{notes:?}"
        );
    }
}
