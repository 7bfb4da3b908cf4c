//! The SeaExplorer's `saw(...)` flight profile syntax, as a `.msn` mission file and a plan's
//! navigation profile write it: `saw(PU-10; PD+10; ZT10; ZB30; BU+200; BD-200)`, the pitches
//! up and down, the top and bottom turn-around depths and the ballasts up and down.
//!
//! This reads the text into the values it gives, as written; what they mean for a mission (the
//! pitches taken as magnitudes, defaults for the keys left out) is the mission plan's business.

/// The values of a `saw(...)` profile, `None` for each key it leaves out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SawProfile {
    /// `PU`: the pitch going up, degrees, signed as the file gives it (the sign is the
    /// moving-mass direction, not the glide's).
    pub ascent_pitch_deg: Option<f64>,
    /// `PD`: the pitch going down, degrees, signed as the file gives it.
    pub descent_pitch_deg: Option<f64>,
    /// `ZT`: the top turn-around depth between yos, m.
    pub z_top_m: Option<f64>,
    /// `ZB`: the bottom turn-around depth, m.
    pub z_bottom_m: Option<f64>,
    /// `BU`: the ballast going up, cc.
    pub ascent_ballast_cc: Option<f64>,
    /// `BD`: the ballast going down, cc.
    pub descent_ballast_cc: Option<f64>,
}

/// Parses a `saw(PU..; PD..; ZT..; ZB..; BU..; BD..)` profile. Keys may come in any order and
/// any case, each at most once; a key that is not one of the six, a value that is not a finite
/// number, or text not of the `saw(...)` form is an error saying which.
pub fn parse_saw(text: &str) -> Result<SawProfile, String> {
    let t = text.trim();
    let inner = t
        .strip_prefix("saw(")
        .and_then(|r| r.strip_suffix(')'))
        .ok_or_else(|| {
            format!("'{t}' is not of the form saw(PU..; PD..; ZT..; ZB..; BU..; BD..)")
        })?;
    let mut profile = SawProfile::default();
    for part in inner.split(';').map(str::trim).filter(|p| !p.is_empty()) {
        // Keys are two ASCII letters; anything else (even a multi-byte letter) is refused.
        let split = part.char_indices().nth(2).map_or(part.len(), |(i, _)| i);
        let (key, value) = part.split_at(split);
        let slot = match key.to_ascii_uppercase().as_str() {
            "PU" => &mut profile.ascent_pitch_deg,
            "PD" => &mut profile.descent_pitch_deg,
            "ZT" => &mut profile.z_top_m,
            "ZB" => &mut profile.z_bottom_m,
            "BU" => &mut profile.ascent_ballast_cc,
            "BD" => &mut profile.descent_ballast_cc,
            _ => {
                return Err(format!(
                    "unknown saw key '{part}': expected PU, PD, ZT, ZB, BU or BD"
                ));
            }
        };
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("'{part}': '{value}' is not a number"))?;
        if !v.is_finite() {
            return Err(format!("'{part}' is not finite"));
        }
        if slot.replace(v).is_some() {
            return Err(format!("saw key '{key}' is given twice"));
        }
    }
    Ok(profile)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saw_profiles_parse() {
        let v = parse_saw("saw(PU-10; PD+10; ZT10; ZB30; BU+200; BD-200)").unwrap();
        assert_eq!(
            v,
            SawProfile {
                ascent_pitch_deg: Some(-10.0),
                descent_pitch_deg: Some(10.0),
                z_top_m: Some(10.0),
                z_bottom_m: Some(30.0),
                ascent_ballast_cc: Some(200.0),
                descent_ballast_cc: Some(-200.0),
            }
        );
        assert_eq!(
            parse_saw("saw(zb500; pd20)").unwrap(),
            SawProfile {
                descent_pitch_deg: Some(20.0),
                z_bottom_m: Some(500.0),
                ..SawProfile::default()
            }
        );
        assert!(parse_saw("saw(PU-10; XX3)").unwrap_err().contains("XX3"));
        assert!(parse_saw("wp(1,2)").is_err());
        assert!(
            parse_saw("saw(PU-10; PU-12)")
                .unwrap_err()
                .contains("twice")
        );
        assert!(
            parse_saw("saw(ZBdeep)")
                .unwrap_err()
                .contains("not a number")
        );
        assert!(parse_saw("saw(ZBinf)").unwrap_err().contains("not finite"));
    }
}
