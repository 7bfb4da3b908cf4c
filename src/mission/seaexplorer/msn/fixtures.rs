//! The `.msn` the unit tests of the reader's parts start from, and the helpers they share.

use super::{MsnError, MsnOptions, MsnPlan, read_msn};
use crate::geo::GeoPoint;

/// A small mission written for these tests: two waypoints south of Toulon, two profiles.
pub(super) const EXAMPLE: &str = "\
# test mission for glidepath
msn.id=42
msn.inflection.altitude=20
msn.inflection.surfaceDepth=5   # start surfacing at 5 m
msn.cycle.total=12
msn.cycle.surfacingRate=2
msn.srf.bal=+450
msn.future.setting=7

[profiles]
shallow=saw(PU-15; PD+15; ZT8; ZB150; BU+250; BD-250)
deep=saw(PU-20; PD+20; ZT10; ZB500; BU+300; BD-300)

[path]
a=wp(x600.000, y4300.000);shallow;
b=wp(x610.500, y4245.300);deep;
";

pub(super) fn options() -> MsnOptions {
    MsnOptions::new(
        "2024-05-01T08:00:00Z".parse().unwrap(),
        GeoPoint::new(43.05, 5.95),
        "li-ion-standard",
    )
}

pub(super) fn read(text: &str) -> Result<MsnPlan, MsnError> {
    read_msn(text, "test.msn", &options())
}

pub(super) fn line_error(text: &str) -> (usize, String) {
    match read(text) {
        Err(MsnError::Line { line, message, .. }) => (line, message),
        other => panic!("expected a line error, got {other:?}"),
    }
}
