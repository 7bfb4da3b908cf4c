//! Tests for no-go zones: containment with holes and boundaries, leg crossings, MultiPolygon,
//! and the errors for malformed input.

use super::*;

/// A 10°×10° square (lon 0..10, lat 0..10) with a 4°×4° hole (lon/lat 3..7).
const SQUARE_WITH_HOLE: &str = r#"{"type": "FeatureCollection", "features": [
  {"type": "Feature", "properties": {"name": "Lane A"},
   "geometry": {"type": "Polygon", "coordinates": [
     [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]],
     [[3, 3], [3, 7], [7, 7], [7, 3], [3, 3]]]}}]}"#;

fn zones(text: &str) -> NoGoZones {
    NoGoZones::from_geojson(text).unwrap_or_else(|e| panic!("{e}"))
}

fn feature_collection(features: &[&str]) -> String {
    let features: Vec<String> = features
        .iter()
        .map(|g| format!(r#"{{"type": "Feature", "properties": {{}}, "geometry": {g}}}"#))
        .collect();
    format!(
        r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
        features.join(",")
    )
}

#[test]
fn square_with_a_hole() {
    let z = zones(SQUARE_WITH_HOLE);
    assert_eq!(
        (z.len(), z.is_empty(), z.names()),
        (1, false, vec!["Lane A"])
    );
    // (lat, lon)
    for (point, inside) in [
        ((1.0, 1.0), true),
        ((9.5, 2.0), true),
        ((5.0, 5.0), false), // in the hole
        ((3.5, 6.9), false), // in the hole, near its rim
        ((11.0, 5.0), false),
        ((5.0, -0.1), false),
        ((-5.0, -5.0), false),
        ((0.0, 5.0), true),   // on the outer edge
        ((10.0, 10.0), true), // on an outer corner
        ((5.0, 3.0), true),   // on the hole's rim
        ((7.0, 7.0), true),   // on a hole corner
        ((5.0, 1.0), true),   // level with hole vertices (the ray passes through them)
        ((3.0, 1.0), true),
        ((7.0, 12.0), false),
    ] {
        let got = z.zone_containing(point);
        assert_eq!(got.is_some(), inside, "{point:?}");
    }
    assert_eq!(z.zone_containing((1.0, 1.0)), Some("Lane A"));
}

#[test]
fn legs_entering_crossing_and_missing() {
    let z = zones(SQUARE_WITH_HOLE);
    // Both ends outside, passing through the square (lat 1, lon -5 → 15).
    assert_eq!(z.zone_crossed((1.0, -5.0), (1.0, 15.0)), Some("Lane A"));
    // Diagonal across a corner, both ends outside.
    assert_eq!(z.zone_crossed((-1.0, 9.0), (1.0, 11.0)), Some("Lane A"));
    // Wholly inside the hole.
    assert_eq!(z.zone_crossed((4.0, 4.0), (6.0, 6.5)), None);
    // From the hole out through the rim.
    assert_eq!(z.zone_crossed((5.0, 5.0), (5.0, 8.0)), Some("Lane A"));
    // One end inside the zone proper.
    assert_eq!(z.zone_crossed((1.0, 1.0), (1.0, -3.0)), Some("Lane A"));
    // Misses entirely; also misses while its bounding box overlaps the zone's.
    assert_eq!(z.zone_crossed((11.0, -1.0), (12.0, 20.0)), None);
    assert_eq!(z.zone_crossed((11.0, 9.0), (9.0, 12.0)), None);
    // Touching: ends on the boundary, grazing a corner, running along an edge.
    assert_eq!(z.zone_crossed((10.0, -3.0), (10.0, 0.0)), Some("Lane A"));
    assert_eq!(z.zone_crossed((11.0, 9.0), (9.0, 11.0)), Some("Lane A"));
    assert_eq!(z.zone_crossed((0.0, -2.0), (0.0, 12.0)), Some("Lane A"));
    assert_eq!(z.zone_crossed((0.0, 2.0), (0.0, 3.0)), Some("Lane A"));
    // Collinear with an edge but beyond it.
    assert_eq!(z.zone_crossed((0.0, 11.0), (0.0, 12.0)), None);
    // Inside the hole, touching its rim, counts.
    assert_eq!(z.zone_crossed((5.0, 5.0), (7.0, 5.0)), Some("Lane A"));
    // A zero-length leg is a point.
    assert_eq!(z.zone_crossed((1.0, 1.0), (1.0, 1.0)), Some("Lane A"));
    assert_eq!(z.zone_crossed((5.0, 5.0), (5.0, 5.0)), None);
}

#[test]
fn first_zone_along_the_leg_wins() {
    let text = feature_collection(&[
        r#"{"type": "Polygon", "coordinates": [[[20, 0], [21, 0], [21, 1], [20, 1]]]}"#,
        r#"{"type": "Polygon", "coordinates": [[[10, 0], [11, 0], [11, 1], [10, 1]]]}"#,
    ]);
    let z = zones(&text);
    assert_eq!(z.names(), ["zone 0", "zone 1"]);
    assert_eq!(z.zone_crossed((0.5, 0.0), (0.5, 30.0)), Some("zone 1"));
    assert_eq!(z.zone_crossed((0.5, 30.0), (0.5, 0.0)), Some("zone 0"));
}

#[test]
fn multipolygon_and_unclosed_rings() {
    let text = r#"{"type": "Feature", "properties": {"name": "Reserve"},
      "geometry": {"type": "MultiPolygon", "coordinates": [
        [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]],
        [[[5, 5], [6, 5], [5.5, 6]]]]}}"#;
    let z = zones(text);
    assert_eq!(z.names(), ["Reserve"]);
    assert_eq!(z.zone_containing((0.5, 0.5)), Some("Reserve"));
    assert_eq!(z.zone_containing((5.2, 5.5)), Some("Reserve")); // in the unclosed triangle
    assert_eq!(z.zone_containing((3.0, 3.0)), None); // between the two parts
    // Between the parts' bounding boxes but inside the zone's: must still miss.
    assert_eq!(z.zone_crossed((3.0, 2.0), (2.0, 3.0)), None);
    assert_eq!(z.zone_crossed((5.5, 4.0), (5.5, 7.0)), Some("Reserve"));
    // The triangle's closing edge (5.5,6)→(5,5) exists although the file omitted it: without
    // it the ray from this point would cross only one edge and call the point inside.
    assert_eq!(z.zone_containing((5.5, 5.1)), None);
    assert_eq!(z.zone_crossed((5.5, 4.0), (5.5, 5.1)), None);
    assert_eq!(z.zone_crossed((5.5, 4.0), (5.5, 5.3)), Some("Reserve"));

    let bare = zones(r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]}"#);
    assert_eq!(bare.names(), ["zone 0"]);
    assert!(NoGoZones::default().is_empty());
    assert_eq!(
        zones(r#"{"type": "FeatureCollection", "features": []}"#).len(),
        0
    );
}

fn error(text: &str) -> (NoGoError, String) {
    let e = NoGoZones::from_geojson(text).expect_err("should fail");
    let message = e.to_string();
    (e, message)
}

#[test]
fn malformed_inputs_name_the_problem() {
    let (e, m) = error("{ this is not json");
    assert!(
        matches!(e, NoGoError::Json(_)) && m.contains("not valid GeoJSON"),
        "{m}"
    );

    let square = r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}"#;
    let line = r#"{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}"#;
    let (e, m) = error(&feature_collection(&[square, line]));
    assert!(matches!(e, NoGoError::NotPolygons { .. }), "{e:?}");
    assert!(m.contains("feature 1") && m.contains("LineString"), "{m}");

    let three = r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0]]]}"#;
    let (e, m) = error(&feature_collection(&[square, square, three]));
    assert!(matches!(e, NoGoError::BadRing { feature: 2, .. }), "{e:?}");
    assert!(m.contains("feature 2") && m.contains("3 positions"), "{m}");

    let named = r#"{"type": "Feature", "properties": {"name": "Lane B"}, "geometry":
        {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]],
                                            [[0.5, 0.5], [0.6, 0.5], [0.7, 0.5], [0.5, 0.5]]]}}"#;
    let (e, m) = error(named);
    assert!(matches!(e, NoGoError::BadRing { feature: 0, .. }), "{e:?}");
    assert!(
        m.contains("\"Lane B\"") && m.contains("hole 1") && m.contains("no area"),
        "{m}"
    );

    let swapped = r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 95], [0, 0]]]}"#;
    let (e, m) = error(&feature_collection(&[square, swapped]));
    assert!(matches!(e, NoGoError::BadRing { feature: 1, .. }), "{e:?}");
    assert!(
        m.contains("latitude 95") && m.contains("[longitude, latitude]"),
        "{m}"
    );

    for bad_number in ["1e999", "-1e999", "null"] {
        let poly = format!(
            r#"{{"type": "Polygon", "coordinates": [[[0, 0], [{bad_number}, 0], [1, 1], [0, 0]]]}}"#
        );
        let (e, m) = error(&feature_collection(&[square, square, square, &poly]));
        assert_eq!(e, NoGoError::NonFinite { feature: 3 }, "{bad_number}");
        assert!(m.contains("feature 3") && m.contains("finite"), "{m}");
    }
    // A huge number in a bare geometry, and one inside a string that must be left alone.
    let (e, _) = error(r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 1e400], [1, 1]]]}"#);
    assert_eq!(e, NoGoError::NonFinite { feature: 0 });
    let z = zones(
        r#"{"type": "Feature", "properties": {"name": "1e999 \" 1e999"},
            "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1]]]}}"#,
    );
    assert_eq!(z.names(), ["1e999 \" 1e999"]);

    let (e, m) = error(r#"{"type": "Feature", "properties": {"name": "Empty"}, "geometry": null}"#);
    assert!(matches!(e, NoGoError::NotPolygons { .. }));
    assert!(m.contains("\"Empty\"") && m.contains("no geometry"), "{m}");

    let (e, m) = error(r#"{"type": "FeatureCollection"}"#);
    assert!(
        matches!(e, NoGoError::Json(_)) && m.contains("features"),
        "{m}"
    );

    let short = r#"{"type": "Polygon", "coordinates": [[[0], [1, 0], [1, 1], [0, 0]]]}"#;
    let (e, m) = error(&feature_collection(&[square, short]));
    assert!(
        matches!(e, NoGoError::Json(_)) && m.contains("feature 1"),
        "{m}"
    );
}

/// The host checks ~80,000 graph edges against the zones: a ring of many vertices must stay cheap.
#[test]
fn many_legs_against_detailed_zones() {
    let mut features = Vec::new();
    for k in 0..10 {
        let (cx, cy) = (k as f64 * 3.0, 0.0);
        let ring: Vec<String> = (0..=500)
            .map(|i| {
                let a = i as f64 / 500.0 * std::f64::consts::TAU;
                format!("[{}, {}]", cx + a.cos(), cy + a.sin())
            })
            .collect();
        features.push(format!(
            r#"{{"type": "Polygon", "coordinates": [[{}]]}}"#,
            ring.join(",")
        ));
    }
    let refs: Vec<&str> = features.iter().map(String::as_str).collect();
    let z = zones(&feature_collection(&refs));
    let start = std::time::Instant::now();
    let mut hits = 0;
    for i in 0..80_000 {
        let lon = (i % 400) as f64 * 0.08 - 2.0;
        let lat = (i / 400) as f64 * 0.02 - 2.0;
        hits += usize::from(
            z.zone_crossed((lat, lon), (lat + 0.02, lon + 0.08))
                .is_some(),
        );
    }
    let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
    eprintln!("80,000 zone_crossed calls: {elapsed_ms:.1} ms, {hits} hits");
    assert!(hits > 1000 && hits < 60_000, "{hits}");
    // Reference: the leg through a circle's centre crosses; one between circles does not.
    assert_eq!(z.zone_crossed((0.0, -2.0), (0.0, 0.0)), Some("zone 0"));
    assert_eq!(z.zone_crossed((-2.0, 1.5), (2.0, 1.5)), None);
}
