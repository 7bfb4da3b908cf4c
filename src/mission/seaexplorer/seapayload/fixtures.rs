//! The payload file the unit tests of the reader's parts start from, and the helpers they
//! share.

use super::{SeaPayloadError, read_seapayload};
use crate::mission::plan::{MissionPlan, PayloadProfile, SensorUse, SensorZone};

/// A small payload file written for these tests: a CTD in J2 sampling down to 200 m, an
/// optode in J3 sampling every 10 s in two zones, a spare device in no used slot.
pub(super) const EXAMPLE: &str = "\
# test payload for glidepath
id=sea999
maindatalogger.period=0

[J2]
used=yes
device=GPCTD

[J3]
used=yes
device=AROD_FT

[J4]
used=no
device=METS

[GPCTD]
cfg.WarmUpPeriod = 2
cfg.phaseswitch = 1
acq.1.depth = 200
acq.1.period = 0
acq.1.phase = 101
acq.1.yo = 1

[AROD_FT]
cfg.WarmUpPeriod = 4
cfg.phaseswitch = 1
cfg.intervalMeasurement = 4
acq.1.depth = 100
acq.1.period = 10
acq.1.phase = 111
acq.1.yo = 1
acq.2.depth = 500
acq.2.period = 0
acq.2.phase = 001
acq.2.yo = 2

[METS]
cfg.phaseswitch = 0
acq.1.depth = 50
acq.1.phase = 111
";

/// The example, or any text, read as `test.cfg`.
pub(super) fn read(text: &str) -> Result<(PayloadProfile, Vec<String>), SeaPayloadError> {
    read_seapayload(text, "test.cfg")
}

/// The line and message of the error reading `text` gives.
pub(super) fn line_error(text: &str) -> (usize, String) {
    match read(text) {
        Err(e) => (e.line, e.message),
        Ok(p) => panic!("expected a line error, got {p:?}"),
    }
}

/// The example with the first `from` replaced by `to`.
pub(super) fn swap(from: &str, to: &str) -> String {
    assert!(EXAMPLE.contains(from), "{from}");
    EXAMPLE.replacen(from, to, 1)
}

/// The name, zones and `always_on` of a sensor in the zones form.
pub(super) fn zones_of(s: &SensorUse) -> (&str, &[SensorZone], bool) {
    match s {
        SensorUse::Zones {
            name,
            zones,
            always_on,
        } => (name, zones, *always_on),
        other => panic!("expected zones, got {other:?}"),
    }
}

/// A Nice → Calvi plan flying `profile`.
pub(super) fn plan_with(profile: PayloadProfile) -> MissionPlan {
    let mut plan = crate::mission::scenarios::nice_calvi();
    for s in &mut plan.segments {
        s.payload_profile = profile.name.clone();
    }
    plan.payload_profiles = vec![profile];
    plan
}

/// Reads each text and checks that it is refused at the line given, with a message that says
/// the needle.
pub(super) fn assert_line_errors(cases: &[(String, usize, &str)]) {
    for (text, line, needle) in cases {
        let (l, m) = line_error(text);
        assert_eq!(l, *line, "{needle}: {m}");
        assert!(
            m.contains(needle),
            "line {l}: '{m}' does not say '{needle}'"
        );
    }
}
