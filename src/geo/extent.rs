//! What a dataset covers: its [`Extent`] as written (edges in the file's turn, stored and
//! reported as they are), and the [`LonLatBox`] that decides what is inside it, across the
//! antimeridian and in any turn.

use super::{GeoPoint, wrap_lon_deg};
use serde::{Deserialize, Serialize};

/// A dataset's edges as read, degrees: western and eastern longitudes (any turn; the eastern
/// edge west of the western one across the antimeridian) and southern and northern latitudes.
/// Serialised as `lon_min`, `lon_max`, `lat_min`, `lat_max`; [`Extent::lon_lat_box`] reads
/// them as a box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extent {
    #[serde(rename = "lon_min")]
    pub lon_west_deg: f64,
    #[serde(rename = "lon_max")]
    pub lon_east_deg: f64,
    #[serde(rename = "lat_min")]
    pub lat_south_deg: f64,
    #[serde(rename = "lat_max")]
    pub lat_north_deg: f64,
}

impl Extent {
    /// The box the edges make (`None` for non-finite edges or latitudes out of order or range).
    pub fn lon_lat_box(&self) -> Option<LonLatBox> {
        LonLatBox::new(
            self.lon_west_deg,
            self.lon_east_deg,
            self.lat_south_deg,
            self.lat_north_deg,
        )
    }
}

/// A longitude/latitude box: the one rule for what a dataset covers, used by the CLI, the
/// service's handlers and the store.
///
/// Longitudes are kept as a western edge in [-180, 180) and an eastward span in [0, 360], so a
/// box across the antimeridian (170 °E to 170 °W, or 170..190 in a 0..360 file) is one box, and
/// a point or box is inside whatever turn its longitudes are written in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonLatBox {
    west_deg: f64,
    span_deg: f64,
    south_deg: f64,
    north_deg: f64,
}

/// Slack on the edges, degrees (~1 mm): a grid's own nodes are inside its box after wrapping.
const BOX_EDGE_SLACK_DEG: f64 = 1e-9;

impl LonLatBox {
    /// Longitudes spanning this much or more are the whole circle: a global grid of step `s`
    /// spans 360 - s, and no regional product spans 359 °.
    pub const WHOLE_CIRCLE_DEG: f64 = 359.0;

    /// The box from `lon_west_deg` eastwards to `lon_east_deg` (either in any turn; an eastern
    /// edge west of the western one crosses the antimeridian) and between two latitudes.
    /// `None` for non-finite edges or latitudes out of order or range.
    pub fn new(
        lon_west_deg: f64,
        lon_east_deg: f64,
        lat_south_deg: f64,
        lat_north_deg: f64,
    ) -> Option<Self> {
        let finite = [lon_west_deg, lon_east_deg, lat_south_deg, lat_north_deg]
            .iter()
            .all(|v| v.is_finite());
        if !finite || lat_south_deg > lat_north_deg || lat_south_deg < -90.0 || lat_north_deg > 90.0
        {
            return None;
        }
        let span_deg = if lon_east_deg - lon_west_deg >= Self::WHOLE_CIRCLE_DEG {
            360.0
        } else {
            (lon_east_deg - lon_west_deg).rem_euclid(360.0)
        };
        Some(Self {
            west_deg: if span_deg >= 360.0 {
                -180.0
            } else {
                wrap_lon_deg(lon_west_deg)
            },
            span_deg,
            south_deg: lat_south_deg,
            north_deg: lat_north_deg,
        })
    }

    /// The smallest box holding the points, taking each longitude the short way round from the
    /// first (a set across the antimeridian stays compact).
    pub fn around(points: &[GeoPoint]) -> Option<Self> {
        let first = points.first()?;
        let (mut west, mut east) = (0.0f64, 0.0f64);
        let (mut south, mut north) = (first.lat_deg, first.lat_deg);
        for p in points {
            let d = wrap_lon_deg(p.lon_deg - first.lon_deg);
            west = west.min(d);
            east = east.max(d);
            south = south.min(p.lat_deg);
            north = north.max(p.lat_deg);
        }
        Self::new(first.lon_deg + west, first.lon_deg + east, south, north)
    }

    /// The western edge, in [-180, 180).
    pub fn lon_west_deg(&self) -> f64 {
        self.west_deg
    }

    /// The eastern edge, in [-180, 180]: west of the western edge when the box crosses the
    /// antimeridian; 180 for the whole circle.
    pub fn lon_east_deg(&self) -> f64 {
        let east = self.west_deg + self.span_deg;
        if east > 180.0 { east - 360.0 } else { east }
    }

    pub fn lat_south_deg(&self) -> f64 {
        self.south_deg
    }

    pub fn lat_north_deg(&self) -> f64 {
        self.north_deg
    }

    /// Eastward extent in longitude, degrees (360 for the whole circle).
    pub fn lon_span_deg(&self) -> f64 {
        self.span_deg
    }

    pub fn crosses_antimeridian(&self) -> bool {
        self.span_deg < 360.0 && self.west_deg + self.span_deg > 180.0
    }

    /// How far east of the western edge a longitude lies, in [0, 360).
    fn east_of_west_deg(&self, lon_deg: f64) -> f64 {
        let d = (lon_deg - self.west_deg).rem_euclid(360.0);
        // Just west of the edge by rounding counts as on it.
        if 360.0 - d <= BOX_EDGE_SLACK_DEG {
            0.0
        } else {
            d
        }
    }

    /// True when the point (longitude in any turn) is inside the box or on its edge.
    pub fn contains(&self, p: GeoPoint) -> bool {
        p.lat_deg.is_finite()
            && p.lon_deg.is_finite()
            && p.lat_deg >= self.south_deg - BOX_EDGE_SLACK_DEG
            && p.lat_deg <= self.north_deg + BOX_EDGE_SLACK_DEG
            && (self.span_deg >= 360.0
                || self.east_of_west_deg(p.lon_deg) <= self.span_deg + BOX_EDGE_SLACK_DEG)
    }

    /// True when the whole of `other` is inside this box.
    pub fn covers(&self, other: &LonLatBox) -> bool {
        other.south_deg >= self.south_deg - BOX_EDGE_SLACK_DEG
            && other.north_deg <= self.north_deg + BOX_EDGE_SLACK_DEG
            && (self.span_deg >= 360.0
                || self.east_of_west_deg(other.west_deg) + other.span_deg
                    <= self.span_deg + BOX_EDGE_SLACK_DEG)
    }
}

impl std::fmt::Display for LonLatBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3}..{:.3} °E{}, {:.3}..{:.3} °N",
            self.lon_west_deg(),
            self.lon_east_deg(),
            if self.crosses_antimeridian() {
                " (across the antimeridian)"
            } else {
                ""
            },
            self.south_deg,
            self.north_deg
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(lat: f64, lon: f64) -> GeoPoint {
        GeoPoint::new(lat, lon)
    }

    #[test]
    fn a_box_across_the_antimeridian_holds_both_sides_and_not_greenwich() {
        // 170 °E to 170 °W, written three ways.
        for (west, east) in [(170.0, -170.0), (170.0, 190.0), (-190.0, -170.0)] {
            let b = LonLatBox::new(west, east, -10.0, 10.0).unwrap();
            assert!(b.crosses_antimeridian(), "{west}..{east}");
            assert_eq!((b.lon_west_deg(), b.lon_east_deg()), (170.0, -170.0));
            for lon in [179.5, -179.5, 180.0, -180.0, 185.0, 170.0, -170.0] {
                assert!(b.contains(p(0.0, lon)), "{west}..{east} holds {lon}");
            }
            for lon in [0.0, 169.0, -169.0, 90.0] {
                assert!(
                    !b.contains(p(0.0, lon)),
                    "{west}..{east} does not hold {lon}"
                );
            }
            assert!(!b.contains(p(11.0, 179.5)), "latitude outside");
        }
    }

    #[test]
    fn a_plan_across_the_antimeridian_is_covered_by_a_box_across_it() {
        let data = LonLatBox::new(170.0, -170.0, -10.0, 10.0).unwrap();
        let plan = LonLatBox::around(&[p(1.0, 178.0), p(2.0, -178.0), p(1.5, 179.9)]).unwrap();
        assert!(plan.crosses_antimeridian());
        assert!((plan.lon_span_deg() - 4.0).abs() < 1e-9);
        assert!(data.covers(&plan));
        // A box on one side only does not.
        let west_side = LonLatBox::new(170.0, 180.0, -10.0, 10.0).unwrap();
        assert!(!west_side.covers(&plan));
        assert!(west_side.covers(&LonLatBox::around(&[p(0.0, 175.0)]).unwrap()));
        // Nor does one reaching it from the other side.
        assert!(
            !LonLatBox::new(-179.0, 10.0, -10.0, 10.0)
                .unwrap()
                .covers(&plan)
        );
    }

    #[test]
    fn grids_in_0_to_360_are_the_same_boxes() {
        // A western Mediterranean grid stored 0..360: 350..360 and 0..10 is -10..10.
        let stored = LonLatBox::new(350.0, 370.0, 35.0, 45.0).unwrap();
        assert_eq!(
            (stored.lon_west_deg(), stored.lon_east_deg()),
            (-10.0, 10.0)
        );
        assert!(!stored.crosses_antimeridian());
        assert!(stored.contains(p(40.0, -5.0)) && stored.contains(p(40.0, 355.0)));
        assert!(stored.contains(p(40.0, 5.0)) && !stored.contains(p(40.0, 180.0)));
        // A global 0..359.75 grid is the whole circle.
        let global = LonLatBox::new(0.0, 359.75, -80.0, 90.0).unwrap();
        assert_eq!(global.lon_span_deg(), 360.0);
        assert!(global.contains(p(0.0, 359.9)) && global.contains(p(0.0, -179.99)));
        assert!(global.covers(&LonLatBox::new(170.0, -170.0, 0.0, 1.0).unwrap()));
    }

    #[test]
    fn boxes_that_make_no_sense_are_none() {
        assert!(LonLatBox::new(f64::NAN, 1.0, 0.0, 1.0).is_none());
        assert!(LonLatBox::new(0.0, 1.0, 2.0, 1.0).is_none());
        assert!(LonLatBox::new(0.0, 1.0, -91.0, 1.0).is_none());
        assert!(LonLatBox::around(&[]).is_none());
    }
}
