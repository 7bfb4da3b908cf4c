//! No-go zones from GeoJSON: which zone contains a point, and which zone a straight leg enters.
//!
//! Zones are polygons (with holes) a route must not enter: shipping lanes, protected areas.
//! Geometry is planar in (longitude, latitude) degrees: a leg is the straight segment between
//! its ends in lon/lat, which for legs of tens of kilometres is indistinguishable from the great
//! circle away from the poles. The antimeridian is not handled: longitudes are used as given,
//! so a zone or leg spanning ±180° must be split there by the caller.
//!
//! Points on a zone's boundary (its outer ring or the rim of a hole) count as inside: touching
//! the boundary counts as entering. Boundary tests are done in floating point, so a point that
//! should lie exactly on an edge but is off by rounding may land on either side.

use geojson::{Feature, Geometry, JsonValue, Position, Value};
use std::fmt;

/// (longitude, latitude) in degrees, GeoJSON order.
type Xy = (f64, f64);

/// Polygons (with holes) a route must not enter: shipping lanes, protected areas. Coordinates
/// lon/lat degrees as in GeoJSON.
#[derive(Debug, Clone, Default)]
pub struct NoGoZones {
    zones: Vec<Zone>,
}

/// One feature: a Polygon, or every polygon of a MultiPolygon, under one name.
#[derive(Debug, Clone)]
struct Zone {
    name: String,
    polygons: Vec<Polygon>,
    bbox: BBox,
}

#[derive(Debug, Clone)]
struct Polygon {
    /// `rings[0]` is the outer ring, the rest are holes; each is closed (last == first).
    rings: Vec<Vec<Xy>>,
    bbox: BBox,
}

#[derive(Debug, Clone, Copy)]
struct BBox {
    min: Xy,
    max: Xy,
}

impl BBox {
    fn of(points: impl IntoIterator<Item = Xy>) -> Self {
        let mut b = BBox {
            min: (f64::INFINITY, f64::INFINITY),
            max: (f64::NEG_INFINITY, f64::NEG_INFINITY),
        };
        for (x, y) in points {
            b.min = (b.min.0.min(x), b.min.1.min(y));
            b.max = (b.max.0.max(x), b.max.1.max(y));
        }
        b
    }

    fn union(self, other: BBox) -> BBox {
        BBox::of([self.min, self.max, other.min, other.max])
    }

    fn overlaps(&self, other: &BBox) -> bool {
        self.min.0 <= other.max.0
            && other.min.0 <= self.max.0
            && self.min.1 <= other.max.1
            && other.min.1 <= self.max.1
    }
}

/// Why a GeoJSON text could not be read as no-go zones. `feature` is the index in the
/// FeatureCollection's `features` array (0 for a lone Feature or bare geometry); messages name
/// the feature, and its `properties.name` when it has one.
#[derive(Debug, Clone, PartialEq)]
pub enum NoGoError {
    /// Not JSON, or JSON that is not GeoJSON.
    Json(String),
    /// A geometry other than Polygon or MultiPolygon, or a feature without geometry.
    NotPolygons { what: String },
    /// A ring that is not a usable polygon boundary.
    BadRing { feature: usize, message: String },
    /// A coordinate that is null or does not fit a 64-bit float (such as `1e999`).
    NonFinite { feature: usize },
}

impl fmt::Display for NoGoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NoGoError::Json(message) => write!(f, "no-go zones are not valid GeoJSON: {message}"),
            NoGoError::NotPolygons { what } => write!(
                f,
                "no-go zones: {what}; only Polygon and MultiPolygon geometries can be no-go zones"
            ),
            NoGoError::BadRing { message, .. } => write!(f, "no-go zones: {message}"),
            NoGoError::NonFinite { feature } => write!(
                f,
                "no-go zones: feature {feature} has a coordinate that is not a finite number \
                 (null, or too large for a 64-bit float); write every position as two finite \
                 numbers [longitude, latitude]"
            ),
        }
    }
}

impl std::error::Error for NoGoError {}

impl NoGoZones {
    /// Reads a FeatureCollection, Feature or bare geometry; accepts Polygon and MultiPolygon
    /// (any other geometry type is an error naming the feature and the type). Each feature is
    /// one zone, named from `properties.name` if it is a string, else `"zone N"` with N its index
    /// in `features`.
    ///
    /// Rings must have at least 3 distinct corners and a non-zero area, finite coordinates and
    /// latitudes within ±90°. An unclosed ring is accepted and closed (GeoJSON requires the
    /// first position repeated at the end, but many tools forget it and the intent is clear).
    /// Winding order is not checked (containment does not depend on it), nor whether holes lie
    /// inside their outer ring.
    pub fn from_geojson(text: &str) -> Result<Self, NoGoError> {
        let mut json = parse_json(text)?;
        let kind = json
            .get("type")
            .and_then(JsonValue::as_str)
            .map(str::to_owned);
        let zones = match kind.as_deref() {
            Some("FeatureCollection") => {
                let features = json.get_mut("features").map(JsonValue::take);
                let Some(JsonValue::Array(features)) = features else {
                    return Err(NoGoError::Json(
                        "the FeatureCollection has no \"features\" array".into(),
                    ));
                };
                features
                    .into_iter()
                    .enumerate()
                    .map(|(i, f)| zone_from_feature(i, f))
                    .collect::<Result<_, _>>()?
            }
            Some("Feature") => vec![zone_from_feature(0, json)?],
            Some(_) => {
                let non_finite = has_null_coordinate(&json);
                let geometry = Geometry::from_json_value(json)
                    .map_err(|e| feature_parse_error(0, "", non_finite, e))?;
                vec![zone_from_geometry(0, None, Some(geometry))?]
            }
            None => {
                return Err(NoGoError::Json(
                    "the top level has no \"type\"; expected a FeatureCollection, a Feature or \
                     a Polygon/MultiPolygon geometry"
                        .into(),
                ));
            }
        };
        Ok(Self { zones })
    }

    pub fn len(&self) -> usize {
        self.zones.len()
    }

    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// Zone names, in file order.
    pub fn names(&self) -> Vec<&str> {
        self.zones.iter().map(|z| z.name.as_str()).collect()
    }

    /// The zone containing the point `(lat_deg, lon_deg)`, if any: the first in file order when
    /// zones overlap. A point in a hole is outside; on a boundary (a hole's rim included) it is
    /// inside.
    pub fn zone_containing(&self, point: (f64, f64)) -> Option<&str> {
        let p = (point.1, point.0);
        let at = BBox::of([p]);
        self.zones
            .iter()
            .filter(|z| z.bbox.overlaps(&at))
            .find(|z| z.polygons.iter().any(|poly| poly.contains(p)))
            .map(|z| z.name.as_str())
    }

    /// The zone the straight leg `a → b` (each `(lat_deg, lon_deg)`, a planar segment in
    /// lon/lat: fine for legs of tens of km) enters first along the leg: either end inside, or
    /// the leg crossing or touching a ring. Ties (two zones entered at the same point) go to the
    /// first in file order. A leg lying wholly inside a hole enters nothing.
    pub fn zone_crossed(&self, a: (f64, f64), b: (f64, f64)) -> Option<&str> {
        let (p, q) = ((a.1, a.0), (b.1, b.0));
        let leg = BBox::of([p, q]);
        let mut first: Option<(f64, &Zone)> = None;
        for zone in self.zones.iter().filter(|z| z.bbox.overlaps(&leg)) {
            for poly in zone.polygons.iter().filter(|poly| poly.bbox.overlaps(&leg)) {
                let Some(s) = poly.entry(p, q, &leg) else {
                    continue;
                };
                if first.is_none_or(|(best, _)| s < best) {
                    first = Some((s, zone));
                }
            }
        }
        first.map(|(_, z)| z.name.as_str())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    Inside,
    Boundary,
    Outside,
}

impl Polygon {
    fn contains(&self, p: Xy) -> bool {
        if !self.bbox.overlaps(&BBox::of([p])) {
            return false;
        }
        match ring_side(&self.rings[0], p) {
            Side::Outside => false,
            Side::Boundary => true,
            Side::Inside => self.rings[1..]
                .iter()
                .all(|hole| ring_side(hole, p) != Side::Inside),
        }
    }

    /// Where along `p → q` (0 at p, 1 at q) the segment first meets this polygon, if it does.
    fn entry(&self, p: Xy, q: Xy, leg: &BBox) -> Option<f64> {
        if self.contains(p) {
            return Some(0.0);
        }
        if p == q {
            return None;
        }
        let mut first: Option<f64> = None;
        for ring in &self.rings {
            for w in ring.windows(2) {
                if let Some(s) = first_touch(p, q, w[0], w[1], leg) {
                    first = Some(first.map_or(s, |f| f.min(s)));
                }
            }
        }
        // An end inside implies a crossing; this only catches rounding disagreeing with it.
        first.or_else(|| self.contains(q).then_some(1.0))
    }
}

fn sub(a: Xy, b: Xy) -> Xy {
    (a.0 - b.0, a.1 - b.1)
}

fn cross(a: Xy, b: Xy) -> f64 {
    a.0 * b.1 - a.1 * b.0
}

fn dot(a: Xy, b: Xy) -> f64 {
    a.0 * b.0 + a.1 * b.1
}

/// Sign of the turn a → b → c: positive left, negative right, zero collinear.
fn orient(a: Xy, b: Xy, c: Xy) -> f64 {
    cross(sub(b, a), sub(c, a))
}

fn on_segment(a: Xy, b: Xy, p: Xy) -> bool {
    orient(a, b, p) == 0.0
        && p.0 >= a.0.min(b.0)
        && p.0 <= a.0.max(b.0)
        && p.1 >= a.1.min(b.1)
        && p.1 <= a.1.max(b.1)
}

/// Ray casting towards +x; the explicit boundary test comes first because the crossing count
/// is arbitrary for points on an edge.
fn ring_side(ring: &[Xy], p: Xy) -> Side {
    let mut inside = false;
    for w in ring.windows(2) {
        let (a, b) = (w[0], w[1]);
        if on_segment(a, b, p) {
            return Side::Boundary;
        }
        // The half-open test (> on one end only) counts a vertex on the ray once.
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1);
            if p.0 < x {
                inside = !inside;
            }
        }
    }
    if inside { Side::Inside } else { Side::Outside }
}

/// The parameter along `p → q` (p != q) of the first point it shares with segment `c d`, touching
/// and collinear overlap included.
fn first_touch(p: Xy, q: Xy, c: Xy, d: Xy, leg: &BBox) -> Option<f64> {
    if !leg.overlaps(&BBox::of([c, d])) {
        return None;
    }
    let (o1, o2) = (orient(p, q, c), orient(p, q, d));
    let r = sub(q, p);
    if o1 == 0.0 && o2 == 0.0 {
        let rr = dot(r, r);
        let (tc, td) = (dot(sub(c, p), r) / rr, dot(sub(d, p), r) / rr);
        let (lo, hi) = (tc.min(td), tc.max(td));
        return (hi >= 0.0 && lo <= 1.0).then(|| lo.max(0.0));
    }
    let (o3, o4) = (orient(c, d, p), orient(c, d, q));
    let straddles = |u: f64, v: f64| (u >= 0.0 && v <= 0.0) || (u <= 0.0 && v >= 0.0);
    if !(straddles(o1, o2) && straddles(o3, o4)) {
        return None;
    }
    let s = sub(d, c);
    Some((cross(sub(c, p), s) / cross(r, s)).clamp(0.0, 1.0))
}

fn parse_json(text: &str) -> Result<JsonValue, NoGoError> {
    match serde_json::from_str(text) {
        Ok(json) => Ok(json),
        Err(original) => {
            // serde_json refuses numbers beyond f64 (such as 1e999) for the whole document; as
            // nulls they instead reach the feature that holds them, which can then be named.
            null_out_overflowing_numbers(text)
                .and_then(|fixed| serde_json::from_str(&fixed).ok())
                .ok_or_else(|| NoGoError::Json(original.to_string()))
        }
    }
}

/// `text` with every number literal outside strings that overflows f64 replaced by `null`, or
/// None if there is none.
fn null_out_overflowing_numbers(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let (mut i, mut in_string) = (0, false);
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            match b {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
            i += 1;
        } else if b == b'"' {
            in_string = true;
            i += 1;
        } else if b == b'-' || b.is_ascii_digit() {
            let start = i;
            while i < bytes.len()
                && matches!(bytes[i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
            {
                i += 1;
            }
            // Token bounds sit on ASCII bytes, so slicing at them is valid UTF-8.
            if text[start..i].parse::<f64>().is_ok_and(f64::is_infinite) {
                spans.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    if spans.is_empty() {
        return None;
    }
    let mut fixed = String::with_capacity(text.len());
    let mut copied = 0;
    for (start, end) in spans {
        fixed.push_str(&text[copied..start]);
        fixed.push_str("null");
        copied = end;
    }
    fixed.push_str(&text[copied..]);
    Some(fixed)
}

fn has_null_coordinate(geometry: &JsonValue) -> bool {
    fn any_null(v: &JsonValue) -> bool {
        match v {
            JsonValue::Null => true,
            JsonValue::Array(items) => items.iter().any(any_null),
            _ => false,
        }
    }
    geometry.get("coordinates").is_some_and(any_null)
}

fn feature_parse_error(i: usize, label: &str, non_finite: bool, e: geojson::Error) -> NoGoError {
    if non_finite {
        NoGoError::NonFinite { feature: i }
    } else {
        NoGoError::Json(format!("feature {i}{label}: {e}"))
    }
}

/// ` ("name")` for messages, or nothing for an unnamed feature.
fn label_of(name: Option<&str>) -> String {
    name.map(|n| format!(" ({n:?})")).unwrap_or_default()
}

fn zone_from_feature(i: usize, json: JsonValue) -> Result<Zone, NoGoError> {
    // Read the name from the raw JSON so that even a feature geojson rejects can be named.
    let name = json
        .get("properties")
        .and_then(|p| p.get("name"))
        .and_then(JsonValue::as_str)
        .map(str::to_owned);
    let non_finite = json.get("geometry").is_some_and(has_null_coordinate);
    let feature = Feature::from_json_value(json)
        .map_err(|e| feature_parse_error(i, &label_of(name.as_deref()), non_finite, e))?;
    zone_from_geometry(i, name, feature.geometry)
}

fn zone_from_geometry(
    i: usize,
    name: Option<String>,
    geometry: Option<Geometry>,
) -> Result<Zone, NoGoError> {
    let label = label_of(name.as_deref());
    let what = |s: &str| NoGoError::NotPolygons {
        what: format!("feature {i}{label} {s}"),
    };
    let polygons = match geometry.map(|g| g.value) {
        None => return Err(what("has no geometry")),
        Some(Value::Polygon(rings)) => vec![polygon(i, &label, "", rings)?],
        Some(Value::MultiPolygon(polys)) if polys.is_empty() => {
            return Err(what("is a MultiPolygon with no polygons"));
        }
        Some(Value::MultiPolygon(polys)) => polys
            .into_iter()
            .enumerate()
            .map(|(k, rings)| polygon(i, &label, &format!(" polygon {k}"), rings))
            .collect::<Result<_, _>>()?,
        Some(other) => return Err(what(&format!("is a {}", other.type_name()))),
    };
    let bbox = polygons
        .iter()
        .map(|p: &Polygon| p.bbox)
        .reduce(BBox::union)
        .expect("a zone has a polygon");
    Ok(Zone {
        name: name.unwrap_or_else(|| format!("zone {i}")),
        polygons,
        bbox,
    })
}

fn polygon(
    i: usize,
    label: &str,
    which: &str,
    rings: Vec<Vec<Position>>,
) -> Result<Polygon, NoGoError> {
    let bad = |message: String| NoGoError::BadRing {
        feature: i,
        message: format!("feature {i}{label}{which}: {message}"),
    };
    if rings.is_empty() {
        return Err(bad(
            "the polygon has no rings; give at least an outer ring".into()
        ));
    }
    let mut out = Vec::with_capacity(rings.len());
    for (k, ring) in rings.into_iter().enumerate() {
        let ring_name = if k == 0 {
            "the outer ring".to_owned()
        } else {
            format!("hole {k}")
        };
        let mut xy = Vec::with_capacity(ring.len() + 1);
        for (j, pos) in ring.iter().enumerate() {
            let (lon, lat) = (pos[0], pos[1]);
            if !lon.is_finite() || !lat.is_finite() {
                return Err(NoGoError::NonFinite { feature: i });
            }
            if !(-90.0..=90.0).contains(&lat) {
                return Err(bad(format!(
                    "{ring_name}, position {j}, has latitude {lat} outside ±90°; GeoJSON \
                     positions are [longitude, latitude]: check the order"
                )));
            }
            xy.push((lon, lat));
        }
        if let (Some(&first), Some(&last)) = (xy.first(), xy.last())
            && first != last
        {
            xy.push(first);
        }
        if xy.len() < 4 {
            return Err(bad(format!(
                "{ring_name} has {} positions; a ring needs at least 3 corners plus the first \
                 repeated at the end (4 positions)",
                ring.len()
            )));
        }
        let twice_area: f64 = xy.windows(2).map(|w| cross(w[0], w[1])).sum();
        if twice_area == 0.0 {
            return Err(bad(format!(
                "{ring_name} encloses no area (its corners are repeated or on one line)"
            )));
        }
        out.push(xy);
    }
    let bbox = BBox::of(out[0].iter().copied());
    Ok(Polygon { rings: out, bbox })
}

#[cfg(test)]
#[path = "nogo_tests.rs"]
mod tests;
