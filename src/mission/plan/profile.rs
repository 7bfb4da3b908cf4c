//! A navigation profile resolved against a vehicle into the cycle the dive level flies
//! ([`CyclePlan`]): its pitches, depths and vertical targets, given directly or through a
//! SeaExplorer `saw(...)`, checked, and solved into steady glides that still sink and climb at
//! the bottom of the dive.

use super::NavigationProfile;
use crate::dive::CyclePlan;
use crate::env::density::WaterDensity;
use crate::geo::GeoPoint;
use crate::vehicle::seaexplorer::saw::{SawProfile, parse_saw};
use crate::vehicle::{GlideDirection, GlideLaw, Vehicle, VerticalTarget};

/// Resolves one navigation profile. Errors are `(field under the profile, message)`.
pub(super) fn resolve_profile(
    p: &NavigationProfile,
    vehicle: &dyn Vehicle,
) -> Result<CyclePlan, (String, String)> {
    let f = |field: &str, message: String| (field.to_string(), message);
    let saw = match &p.saw {
        Some(s) => parse_saw(s).map_err(|m| f("saw", m))?,
        None => SawProfile::default(),
    };
    let pick = |field: &str,
                explicit: Option<f64>,
                from_saw: Option<f64>|
     -> Result<Option<f64>, (String, String)> {
        match (explicit, from_saw) {
            (Some(_), Some(_)) => Err(f(
                field,
                "is given both directly and in saw(...): keep one".to_string(),
            )),
            (a, b) => Ok(a.or(b)),
        }
    };
    let descent_pitch = pick(
        "pitch_deg",
        p.pitch_deg,
        saw.descent_pitch_deg.map(f64::abs),
    )?
    .ok_or_else(|| {
        f(
            "pitch_deg",
            "a target pitch is needed (pitch_deg or saw PD)".into(),
        )
    })?;
    // The saw's pitch signs are the moving-mass direction: the glide's pitch is the magnitude.
    let ascent_pitch = match (p.ascent_pitch_deg, saw.ascent_pitch_deg.map(f64::abs)) {
        (Some(_), Some(_)) => {
            return Err(f(
                "ascent_pitch_deg",
                "is given both directly and in saw(...)".into(),
            ));
        }
        (a, b) => a.or(b).unwrap_or(descent_pitch),
    };
    let z_top = pick("z_top_m", p.z_top_m, saw.z_top_m)?.unwrap_or(p.z_surface_m);
    let z_bottom = pick("z_bottom_m", p.z_bottom_m, saw.z_bottom_m)?.ok_or_else(|| {
        f(
            "z_bottom_m",
            "the maximum immersion is needed (z_bottom_m or saw ZB)".into(),
        )
    })?;
    let ballast_up = pick(
        "ascent_ballast_cc",
        p.ascent_ballast_cc,
        saw.ascent_ballast_cc,
    )?;
    let ballast_down = pick(
        "descent_ballast_cc",
        p.descent_ballast_cc,
        saw.descent_ballast_cc,
    )?;
    for (field, v) in [
        ("pitch_deg", descent_pitch),
        ("ascent_pitch_deg", ascent_pitch),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 60.0) {
            return Err(f(
                field,
                format!("pitch must be in (0, 60] degrees, got {v}"),
            ));
        }
    }
    if !(p.z_surface_m.is_finite() && p.z_surface_m >= 0.0) {
        return Err(f(
            "z_surface_m",
            format!("must be zero or positive, got {}", p.z_surface_m),
        ));
    }
    if z_bottom > vehicle.depth_rating_m() {
        return Err(f(
            "z_bottom_m",
            format!(
                "{z_bottom} m is deeper than the {}'s {} m depth rating",
                vehicle.model_name(),
                vehicle.depth_rating_m()
            ),
        ));
    }
    if !(z_bottom.is_finite() && z_bottom > p.z_surface_m) {
        return Err(f(
            "z_bottom_m",
            format!(
                "must be deeper than z_surface_m ({} m), got {z_bottom}",
                p.z_surface_m
            ),
        ));
    }
    if !(z_top.is_finite() && z_top >= p.z_surface_m && z_top < z_bottom) {
        return Err(f(
            "z_top_m",
            format!(
                "must be between z_surface_m ({} m) and z_bottom_m ({z_bottom} m), got {z_top}",
                p.z_surface_m
            ),
        ));
    }
    if p.yos_per_surfacing == 0 || p.yos_per_surfacing > 1000 {
        return Err(f(
            "yos_per_surfacing",
            format!("must be 1 to 1000, got {}", p.yos_per_surfacing),
        ));
    }
    if !(p.surface_time_s.is_finite() && p.surface_time_s >= 0.0 && p.surface_time_s <= 86_400.0) {
        return Err(f(
            "surface_time_s",
            format!("must be 0 to 86400 s, got {}", p.surface_time_s),
        ));
    }
    if !(p.altimeter_safety_m.is_finite() && p.altimeter_safety_m >= 0.0) {
        return Err(f(
            "altimeter_safety_m",
            format!("must be zero or positive, got {}", p.altimeter_safety_m),
        ));
    }
    let targets = match (p.vertical_speed_mps, ballast_down, ballast_up) {
        (Some(w), None, None) => {
            if !(w.is_finite() && (0.01..2.0).contains(&w)) {
                return Err(f(
                    "vertical_speed_mps",
                    format!("must be in [0.01, 2) m/s, got {w}"),
                ));
            }
            (
                VerticalTarget::VerticalSpeed { mps: w },
                VerticalTarget::VerticalSpeed { mps: w },
            )
        }
        (None, Some(d), Some(u)) => (
            VerticalTarget::Ballast { cc: d },
            VerticalTarget::Ballast { cc: u },
        ),
        (None, None, None) => {
            return Err(f(
                "vertical_speed_mps",
                "give a vertical speed or both descent and ascent ballasts".into(),
            ));
        }
        (Some(_), _, _) => {
            return Err(f(
                "vertical_speed_mps",
                "give either a vertical speed or ballast volumes, not both".into(),
            ));
        }
        (None, _, _) => {
            return Err(f(
                "descent_ballast_cc",
                "both descent and ascent ballasts are needed".into(),
            ));
        }
    };
    let descent = vehicle
        .steady_flight(descent_pitch, GlideDirection::Descent, targets.0)
        .map_err(|e| f("descent", e.to_string()))?;
    let ascent = vehicle
        .steady_flight(ascent_pitch, GlideDirection::Ascent, targets.1)
        .map_err(|e| f("ascent", e.to_string()))?;
    // The glides follow their net buoyancy down the dive: a profile set by ballast must still
    // sink (and climb) at its deepest in the standard ocean.
    let buoyancy = vehicle.buoyancy_terms();
    let rho_bottom =
        crate::env::density::StandardOcean.density_kg_m3(0.0, z_bottom, GeoPoint::new(0.0, 0.0));
    let depth_offset = buoyancy.depth_offset_cc(z_bottom, rho_bottom);
    for (field, target, direction) in [
        ("descent_ballast_cc", targets.0, GlideDirection::Descent),
        ("ascent_ballast_cc", targets.1, GlideDirection::Ascent),
    ] {
        if let VerticalTarget::Ballast { cc } = target {
            let trim = buoyancy.trim_for(direction);
            let net = cc + trim + depth_offset;
            if net * -direction.depth_sign() <= 0.0 {
                return Err(f(
                    field,
                    format!(
                        "at {z_bottom} m this ballast leaves the glider {net:+.0} cc buoyant (trim {trim:+.0} cc, {depth_offset:+.0} cc from depth and density): it would no longer {}",
                        if direction == GlideDirection::Descent {
                            "sink"
                        } else {
                            "climb"
                        }
                    ),
                ));
            }
        }
    }
    let transitions = vehicle.transitions(&descent, &ascent);
    let descent_law = GlideLaw::through(
        &descent,
        descent.ballast_cc + buoyancy.trim_for(GlideDirection::Descent),
    );
    // Through the first inflection the glider sinks at its inflection pitch, at the descent's
    // ballast, when the vehicle says how steep that is.
    let first_inflection_law = transitions
        .first_inflection_pitch_deg
        .and_then(|pitch| {
            vehicle
                .steady_flight(
                    pitch,
                    GlideDirection::Descent,
                    VerticalTarget::Ballast {
                        cc: descent.ballast_cc,
                    },
                )
                .ok()
        })
        .map_or(descent_law, |s| {
            GlideLaw::through(
                &s,
                descent.ballast_cc + buoyancy.trim_for(GlideDirection::Descent),
            )
        });
    Ok(CyclePlan {
        transitions,
        first_inflection_law,
        descent_law,
        ascent_law: GlideLaw::through(
            &ascent,
            ascent.ballast_cc + buoyancy.trim_for(GlideDirection::Ascent),
        ),
        descent,
        ascent,
        descent_target: targets.0,
        ascent_target: targets.1,
        buoyancy,
        z_top_m: z_top,
        z_bottom_m: z_bottom,
        z_surface_m: p.z_surface_m,
        yos_per_surfacing: p.yos_per_surfacing,
        surface_time_s: p.surface_time_s,
        altimeter_safety_m: p.altimeter_safety_m,
    })
}

impl NavigationProfile {
    /// The bottom turn-around as written (`z_bottom_m`, or the saw's `ZB`), m; unchecked.
    pub fn z_bottom_written_m(&self) -> Option<f64> {
        self.z_bottom_m.or_else(|| {
            let saw = parse_saw(self.saw.as_deref()?).ok()?;
            saw.z_bottom_m
        })
    }
}

impl super::MissionPlan {
    /// The deepest bottom turn-around of its navigation profiles, m: how deep its data must
    /// reach. `None` when no profile gives one.
    pub fn deepest_dive_m(&self) -> Option<f64> {
        self.navigation_profiles
            .iter()
            .filter_map(NavigationProfile::z_bottom_written_m)
            .filter(|z| z.is_finite())
            .reduce(f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn the_deepest_dive_is_read_from_depths_and_saws() {
        let mut plan = crate::mission::scenarios::nice_calvi();
        assert_eq!(plan.deepest_dive_m(), Some(1000.0));
        let mut shallow = deep();
        shallow.z_bottom_m = None;
        shallow.saw = Some("saw(PU-20; PD+20; ZT10; ZB1200; BU+200; BD-250)".into());
        plan.navigation_profiles.push(shallow);
        assert_eq!(plan.deepest_dive_m(), Some(1200.0));
        plan.navigation_profiles.clear();
        assert_eq!(plan.deepest_dive_m(), None);
    }

    /// Nice → Calvi's first navigation profile.
    fn deep() -> NavigationProfile {
        crate::mission::scenarios::nice_calvi().navigation_profiles[0].clone()
    }

    fn field_of_error(p: &NavigationProfile) -> String {
        resolve_profile(p, &SeaExplorer::default_config())
            .expect_err("the profile should be refused")
            .0
    }

    #[test]
    fn a_saw_gives_pitch_magnitudes_depths_and_ballasts() {
        let vehicle = SeaExplorer::default_config();
        let mut p = deep();
        p.pitch_deg = None;
        p.ascent_pitch_deg = None;
        p.z_top_m = None;
        p.z_bottom_m = None;
        p.vertical_speed_mps = None;
        p.descent_ballast_cc = None;
        p.ascent_ballast_cc = None;
        p.saw = Some("saw(PU-20; PD+18; ZT15; ZB400; BU+250; BD-250)".into());
        let c = resolve_profile(&p, &vehicle).unwrap();
        assert_eq!((c.descent.pitch_deg, c.ascent.pitch_deg), (18.0, 20.0));
        assert_eq!((c.z_top_m, c.z_bottom_m), (15.0, 400.0));
        assert_eq!(c.descent_target, VerticalTarget::Ballast { cc: -250.0 });
        assert_eq!(c.ascent_target, VerticalTarget::Ballast { cc: 250.0 });
        // A value given both ways is refused at its field.
        let mut both = p.clone();
        both.z_bottom_m = Some(300.0);
        assert_eq!(field_of_error(&both), "z_bottom_m");
        let mut bad = p;
        bad.saw = Some("saw(ZB400; QQ1)".into());
        assert_eq!(field_of_error(&bad), "saw");
    }

    #[test]
    fn a_bottom_beyond_the_depth_rating_is_refused() {
        let mut p = deep();
        p.z_bottom_m = Some(SeaExplorer::default_config().depth_rating_m() + 1.0);
        p.saw = None;
        assert_eq!(field_of_error(&p), "z_bottom_m");
    }
}
