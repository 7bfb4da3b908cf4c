//! A plan written as a SeaExplorer `.msn`, so a planned path goes to the glider's management
//! system as a file it loads. It is the reader's inverse: [`read_msn`](super::read_msn) of the
//! written text, with the plan's launch, pack and validation distance as options, gives back the
//! plan's path and profiles.
//!
//! A `.msn` says less than a plan: one surfacing depth, altimeter distance and surfacing rate
//! for every profile (the first profile's are written, and a note says so when others differ),
//! no launch position, time, pack, validation distance or payload. Only SeaExplorer profiles
//! (`saw = "saw(...)"`) can be written: a profile given by vertical speed has no ballast to put
//! in a `saw(...)`.

use crate::mission::plan::{MissionPlan, START_WAYPOINT};

/// A `.msn` and what it could not say.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenMsn {
    pub text: String,
    pub notes: Vec<String>,
}

/// Degrees as NMEA `[D]DDMM.mmmm` (negative west and south), as a `.msn` path gives them.
fn nmea(degrees: f64) -> String {
    let magnitude = degrees.abs();
    let mut whole = magnitude.trunc();
    let mut minutes = (magnitude - whole) * 60.0;
    // 59.99999 rounds to 60.0000 at four decimals: carry it into the degrees instead.
    if (minutes * 1e4).round() >= 60.0 * 1e4 {
        whole += 1.0;
        minutes = 0.0;
    }
    let sign = if degrees < 0.0 { "-" } else { "" };
    format!("{sign}{:.4}", whole * 100.0 + minutes)
}

/// A key the reader takes as one word: the name itself when it is plain, else `fallback`.
fn key(name: &str, fallback: String, taken: &[String]) -> String {
    let plain = !name.is_empty()
        && name != START_WAYPOINT
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if plain && !taken.iter().any(|t| t == name) {
        name.to_string()
    } else {
        fallback
    }
}

/// Writes a plan's path (the segments in order: each segment's target with the profile flown
/// towards it) and the profiles it flies. `msn_id` is the `msn.id` setting.
pub fn write_msn(plan: &MissionPlan, msn_id: u32) -> Result<WrittenMsn, String> {
    let segments = plan
        .segments_to_fly("plan")
        .map_err(|e| format!("the plan's segments: {e}"))?;
    let mut notes = Vec::new();
    let profile_index = |name: &str| plan.navigation_profiles.iter().position(|p| p.name == name);
    let mut used: Vec<usize> = Vec::new();
    for s in &segments {
        let p = profile_index(&s.navigation_profile)
            .ok_or_else(|| format!("no navigation profile '{}'", s.navigation_profile))?;
        if !used.contains(&p) {
            used.push(p);
        }
    }
    let first = &plan.navigation_profiles[*used.first().ok_or("the plan has no segments")?];
    for &p in &used[1..] {
        let other = &plan.navigation_profiles[p];
        if (
            other.z_surface_m,
            other.altimeter_safety_m,
            other.yos_per_surfacing,
        ) != (
            first.z_surface_m,
            first.altimeter_safety_m,
            first.yos_per_surfacing,
        ) {
            notes.push(format!(
                "profile '{}' has its own surfacing depth, altimeter distance or surfacing rate; \
                 a .msn has one of each, so '{}''s are written",
                other.name, first.name
            ));
        }
    }
    let mut text = format!(
        "# written by glidepath from the plan '{}'\n# launch at ({:.5}, {:.5}) is not part of a .msn\n",
        plan.name.replace(['\n', '\r', '#'], " "),
        plan.start.map_or(plan.waypoints[0].lat_deg, |s| s.lat_deg),
        plan.start.map_or(plan.waypoints[0].lon_deg, |s| s.lon_deg),
    );
    text += &format!(
        "msn.id={msn_id}\nmsn.inflection.surfaceDepth={}\nmsn.inflection.altitude={}\nmsn.cycle.surfacingRate={}\n\n[profiles]\n",
        first.z_surface_m, first.altimeter_safety_m, first.yos_per_surfacing
    );
    let mut profile_keys: Vec<String> = Vec::new();
    for (k, &p) in used.iter().enumerate() {
        let profile = &plan.navigation_profiles[p];
        let saw = profile.saw.as_deref().ok_or_else(|| {
            format!(
                "navigation profile '{}' has no saw(...): only SeaExplorer profiles can go in a .msn",
                profile.name
            )
        })?;
        let name = key(&profile.name, format!("p{}", k + 1), &profile_keys);
        text += &format!("{name}={saw}\n");
        profile_keys.push(name);
    }
    text += "\n[path]\n";
    let mut path_keys: Vec<String> = Vec::new();
    for (k, s) in segments.iter().enumerate() {
        let target = plan
            .waypoint_by_ref(&s.to)
            .ok_or_else(|| format!("segment {k}: no waypoint {}", s.to))?;
        let name = key(
            target.name.as_deref().unwrap_or_default(),
            format!("g{}", k + 1),
            &path_keys,
        );
        let p = used
            .iter()
            .position(|&u| Some(u) == profile_index(&s.navigation_profile))
            .expect("every segment's profile is in `used`");
        text += &format!(
            "{name}=wp(x{}, y{});{};\n",
            nmea(target.lon_deg),
            nmea(target.lat_deg),
            profile_keys[p]
        );
        path_keys.push(name);
    }
    Ok(WrittenMsn { text, notes })
}

#[cfg(test)]
mod tests {
    use super::super::{MsnOptions, read_msn};
    use super::*;
    use crate::mission::scenarios;

    #[test]
    fn nmea_positions_carry_minutes_and_signs() {
        assert_eq!(nmea(43.5), "4330.0000");
        assert_eq!(nmea(-5.25), "-515.0000");
        assert_eq!(nmea(7.999_999_999), "800.0000");
    }

    #[test]
    fn a_written_plan_reads_back_with_the_same_path_and_profiles() {
        let plan = scenarios::sea041();
        let written = write_msn(&plan, 41).unwrap();
        let start = plan.waypoints[0].position();
        let mut options = MsnOptions::new(plan.start_time, start, plan.battery_pack.clone());
        options.validation_distance_m = 2500.0;
        let read = read_msn(&written.text, "written.msn", &options).unwrap();
        let back = read.plan;
        let segments = plan.segments_to_fly("t").unwrap();
        assert_eq!(back.segments.len(), segments.len());
        for (k, (a, b)) in segments.iter().zip(&back.segments).enumerate() {
            let want = plan.waypoint_by_ref(&a.to).unwrap();
            let got = back.waypoint_by_ref(&b.to).unwrap();
            // Four decimals of a minute: 0.2 m.
            assert!(
                (want.lat_deg - got.lat_deg).abs() < 2e-6
                    && (want.lon_deg - got.lon_deg).abs() < 2e-6,
                "segment {k}: {want:?} against {got:?}"
            );
            assert_eq!(b.navigation_profile, a.navigation_profile);
        }
        assert_eq!(
            back.navigation_profiles[0].saw,
            plan.navigation_profiles[0].saw
        );
        assert_eq!(back.navigation_profiles[0].z_surface_m, 10.0);
    }

    #[test]
    fn a_profile_without_a_saw_cannot_be_written() {
        let plan = scenarios::nice_calvi();
        if plan.navigation_profiles[0].saw.is_none() {
            let e = write_msn(&plan, 1).unwrap_err();
            assert!(e.contains("no saw"), "{e}");
        } else {
            let mut plan = plan;
            plan.navigation_profiles[0].saw = None;
            plan.navigation_profiles[0].vertical_speed_mps = Some(0.2);
            let e = write_msn(&plan, 1).unwrap_err();
            assert!(e.contains("no saw"), "{e}");
        }
    }
}
