//! What a `.msn` does not say and the caller fills in ([`MsnOptions`]: the launch time and
//! position, the battery pack, the validation distance, the surface time, the payload), and
//! the check that those make sense before the file is read.

use super::MsnError;
use crate::geo::GeoPoint;
use crate::mission::plan::PayloadProfile;
use chrono::{DateTime, Utc};

/// Validation distance given to every waypoint of a `.msn` unless the options say otherwise, m.
/// A `.msn` has none (the glider's own validation radius is a configuration setting).
pub const DEFAULT_VALIDATION_DISTANCE_M: f64 = 500.0;

/// Name of the payload profile of a plan read from a `.msn`, unless the options name another.
pub const DEFAULT_PAYLOAD_PROFILE: &str = "msn-payload";

/// What a `.msn` does not say, filled in by the caller.
#[derive(Debug, Clone, PartialEq)]
pub struct MsnOptions {
    /// Plan name; `None` for `msn <msn.id>`.
    pub name: Option<String>,
    /// Launch time.
    pub start_time: DateTime<Utc>,
    /// Launch position: required, a `.msn` has none.
    pub start: GeoPoint,
    /// A battery pack of the vehicle configuration.
    pub battery_pack: String,
    /// Validation distance of every waypoint, m ([`DEFAULT_VALIDATION_DISTANCE_M`], 500 m, by
    /// default).
    pub validation_distance_m: f64,
    /// Time at the surface, s; `None` for the plan schema's default (600 s).
    pub surface_time_s: Option<f64>,
    /// The payload profile every segment flies instead of the default
    /// ([`MsnOptions::default_payload`]: altimeter and radio on, no sensors); `None` (as
    /// `MsnOptions::new` sets it) for the default.
    pub payload: Option<PayloadProfile>,
}

impl MsnOptions {
    /// Options with the defaults: name from `msn.id`, 500 m validation distance, the schema's
    /// surface time, and the default payload (altimeter and radio only).
    pub fn new(
        start_time: DateTime<Utc>,
        start: GeoPoint,
        battery_pack: impl Into<String>,
    ) -> Self {
        Self {
            name: None,
            start_time,
            start,
            battery_pack: battery_pack.into(),
            validation_distance_m: DEFAULT_VALIDATION_DISTANCE_M,
            surface_time_s: None,
            payload: None,
        }
    }

    /// The payload flown without one in the options: [`DEFAULT_PAYLOAD_PROFILE`], altimeter
    /// and radio on, no sensors.
    pub fn default_payload() -> PayloadProfile {
        PayloadProfile {
            name: DEFAULT_PAYLOAD_PROFILE.into(),
            altimeter: true,
            radio: true,
            sensors: Vec::new(),
        }
    }

    /// The payload profile every segment flies: the options' own, or the default.
    pub fn payload_profile(&self) -> PayloadProfile {
        self.payload.clone().unwrap_or_else(Self::default_payload)
    }
}

/// Refuses options that make no sense, naming the option.
pub(super) fn check_options(options: &MsnOptions, origin: &str) -> Result<(), MsnError> {
    let err = |option: &'static str, message: String| MsnError::Option {
        origin: origin.into(),
        option,
        message,
    };
    let s = options.start;
    if !s.is_valid() || s.lon_deg.abs() > 180.0 {
        return Err(err(
            "start",
            format!(
                "({}, {}) is not a valid latitude/longitude",
                s.lat_deg, s.lon_deg
            ),
        ));
    }
    let d = options.validation_distance_m;
    if !(d.is_finite() && d > 0.0) {
        return Err(err(
            "validation_distance_m",
            format!("must be a positive distance in metres, got {d}"),
        ));
    }
    if let Some(t) = options.surface_time_s {
        if !(t.is_finite() && (0.0..=86_400.0).contains(&t)) {
            return Err(err(
                "surface_time_s",
                format!("must be 0 to 86400 s, got {t}"),
            ));
        }
    }
    if options.battery_pack.trim().is_empty() {
        return Err(err("battery_pack", "is empty: name a battery pack".into()));
    }
    if options.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        return Err(err("name", "is empty".into()));
    }
    if let Some(p) = &options.payload {
        if p.name.trim().is_empty() {
            return Err(err("payload", "the payload profile has no name".into()));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{EXAMPLE, options, read};
    use super::super::read_msn;
    use super::*;
    use crate::vehicle::seaexplorer::SeaExplorer;

    #[test]
    fn options_fill_in_what_the_file_lacks() {
        let mut o = options();
        o.name = Some("trial".into());
        o.validation_distance_m = 1200.0;
        o.surface_time_s = Some(300.0);
        o.payload = Some(PayloadProfile {
            name: "ctd".into(),
            sensors: vec![crate::mission::plan::SensorUse::Default("GPCTD".into())],
            ..MsnOptions::default_payload()
        });
        let p = read_msn(EXAMPLE, "test.msn", &o).unwrap().plan;
        assert_eq!(p.name, "trial");
        assert!(
            p.waypoints
                .iter()
                .all(|w| w.validation_distance_m == 1200.0)
        );
        assert!(
            p.navigation_profiles
                .iter()
                .all(|n| n.surface_time_s == 300.0)
        );
        assert_eq!(p.payload_profiles.len(), 1);
        assert_eq!(p.payload_profiles[0].name, "ctd");
        assert_eq!(p.payload_profiles[0].sensors.len(), 1);
        assert!(p.segments.iter().all(|s| s.payload_profile == "ctd"));
        p.validate(&SeaExplorer::default_config(), "test.msn")
            .unwrap();
        // Without msn.id the name is plain.
        let p = read(&EXAMPLE.replace("msn.id=42", "")).unwrap().plan;
        assert_eq!(p.name, "msn");
    }

    #[test]
    fn bad_options_name_the_option() {
        let opt = |f: &dyn Fn(&mut MsnOptions)| {
            let mut o = options();
            f(&mut o);
            match read_msn(EXAMPLE, "test.msn", &o) {
                Err(MsnError::Option { option, .. }) => option,
                other => panic!("expected an option error, got {other:?}"),
            }
        };
        assert_eq!(opt(&|o| o.start = GeoPoint::new(95.0, 5.0)), "start");
        assert_eq!(opt(&|o| o.start = GeoPoint::new(43.0, 200.0)), "start");
        assert_eq!(
            opt(&|o| o.validation_distance_m = 0.0),
            "validation_distance_m"
        );
        assert_eq!(
            opt(&|o| o.validation_distance_m = f64::NAN),
            "validation_distance_m"
        );
        assert_eq!(opt(&|o| o.surface_time_s = Some(-1.0)), "surface_time_s");
        assert_eq!(opt(&|o| o.battery_pack = " ".into()), "battery_pack");
        assert_eq!(
            opt(&|o| {
                o.payload = Some(PayloadProfile {
                    name: "".into(),
                    ..MsnOptions::default_payload()
                })
            }),
            "payload"
        );
    }
}
