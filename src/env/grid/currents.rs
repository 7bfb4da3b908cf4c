//! Currents on a regular 4-D grid (time, depth, lat, lon), interpolated linearly or to the
//! nearest node, over missing values, across a global grid's seam and on rotated or projected
//! grids.

use super::{Axis, Bracket, GridError, Interpolation, LonWrap};
use crate::env::{Current, CurrentField, DepthWeights, depth_mean_by_samples};
use crate::geo::GeoPoint;
use std::sync::atomic::{AtomicU64, Ordering};

/// Currents on a regular 4-D grid, stored as `f32` in (time, depth, lat, lon) order.
#[derive(Debug)]
pub struct GridCurrentField {
    time_s: Axis,
    depth_m: Axis,
    lat_deg: Axis,
    lon_deg: Axis,
    east_mps: Vec<f32>,
    north_mps: Vec<f32>,
    interpolation: Interpolation,
    label: String,
    fallback_samples: AtomicU64,
    lon_wrap: Option<LonWrap>,
    /// A rotated-pole grid, and whether its components are grid-relative (to be turned to
    /// east/north) rather than already east/north.
    mapping: Option<(crate::env::projection::GridMapping, bool)>,
}

impl GridCurrentField {
    /// Builds a field; `east_mps` and `north_mps` are indexed `[time][depth][lat][lon]`.
    pub fn new(
        time_s: Axis,
        depth_m: Axis,
        lat_deg: Axis,
        lon_deg: Axis,
        east_mps: Vec<f32>,
        north_mps: Vec<f32>,
    ) -> Result<Self, GridError> {
        let expected = time_s.len() * depth_m.len() * lat_deg.len() * lon_deg.len();
        for (name, got) in [("east_mps", east_mps.len()), ("north_mps", north_mps.len())] {
            if got != expected {
                return Err(GridError::WrongLength {
                    name,
                    expected,
                    got,
                });
            }
        }
        Ok(Self {
            time_s,
            depth_m,
            lat_deg,
            lon_deg,
            east_mps,
            north_mps,
            interpolation: Interpolation::Linear,
            label: "gridded currents".into(),
            fallback_samples: AtomicU64::new(0),
            lon_wrap: None,
            mapping: None,
        })
    }

    pub fn with_interpolation(mut self, interpolation: Interpolation) -> Self {
        self.interpolation = interpolation;
        self
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    /// Axes in rotated-pole coordinates: positions are rotated before sampling, and
    /// grid-relative components are turned to east/north after.
    pub fn with_grid_mapping(
        mut self,
        mapping: crate::env::projection::GridMapping,
        grid_relative: bool,
    ) -> Self {
        self.mapping = Some((mapping, grid_relative));
        self
    }

    pub fn grid_mapping(&self) -> Option<&crate::env::projection::GridMapping> {
        self.mapping.as_ref().map(|m| &m.0)
    }

    /// Treats longitudes as a circle (files in 0..360, plans across the antimeridian).
    pub fn with_longitude_wrap(mut self) -> Self {
        self.lon_wrap = Some(LonWrap::for_axis(&self.lon_deg));
        self
    }

    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    pub fn time_axis(&self) -> &Axis {
        &self.time_s
    }

    pub fn lat_axis(&self) -> &Axis {
        &self.lat_deg
    }

    pub fn lon_axis(&self) -> &Axis {
        &self.lon_deg
    }

    pub fn depth_axis(&self) -> &Axis {
        &self.depth_m
    }

    /// The stored (east, north) values at a node, NaN where the data are missing.
    pub fn node(&self, it: usize, iz: usize, iy: usize, ix: usize) -> (f32, f32) {
        let i = self.index(it, iz, iy, ix);
        (self.east_mps[i], self.north_mps[i])
    }

    /// How many samples found no valid data around them and fell back to zero current.
    pub fn fallback_samples(&self) -> u64 {
        self.fallback_samples.load(Ordering::Relaxed)
    }

    fn index(&self, it: usize, iz: usize, iy: usize, ix: usize) -> usize {
        ((it * self.depth_m.len() + iz) * self.lat_deg.len() + iy) * self.lon_deg.len() + ix
    }

    /// Samples at a position in the grid's own coordinates.
    fn sample(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        let b = [
            self.time_s.bracket(time_s),
            self.depth_m.bracket(depth_m),
            self.lat_deg.bracket(position.lat_deg),
            match &self.lon_wrap {
                Some(w) => w.bracket(&self.lon_deg, position.lon_deg),
                None => self.lon_deg.bracket(position.lon_deg),
            },
        ];
        match self.interpolation {
            Interpolation::Linear => self.linear(b),
            Interpolation::Nearest => {
                let i = self.index(
                    b[0].nearest(),
                    b[1].nearest(),
                    b[2].nearest(),
                    b[3].nearest(),
                );
                let (u, v) = (self.east_mps[i], self.north_mps[i]);
                if u.is_nan() || v.is_nan() {
                    // The nearest node is land or below the seabed: use its valid neighbours.
                    self.linear(b)
                } else {
                    Current {
                        east_mps: u as f64,
                        north_mps: v as f64,
                    }
                }
            }
        }
    }

    /// Multilinear interpolation without checks: `None` when a corner is missing (NaN), and
    /// the careful path must weigh the valid corners only. Most samples are at sea, away from
    /// masks, and take this branch-free path.
    fn linear_all_valid(&self, b: [Bracket; 4]) -> Option<Current> {
        let w = |k: usize| [1.0 - b[k].upper_weight, b[k].upper_weight];
        let (wt, wz, wy, wx) = (w(0), w(1), w(2), w(3));
        let (ts, zs, ys, xs) = (
            [b[0].lower, b[0].upper],
            [b[1].lower, b[1].upper],
            [b[2].lower, b[2].upper],
            [b[3].lower, b[3].upper],
        );
        let (mut east, mut north) = (0.0f64, 0.0f64);
        for a in 0..2 {
            for c in 0..2 {
                for d in 0..2 {
                    let row = self.index(ts[a], zs[c], ys[d], 0);
                    let w_row = wt[a] * wz[c] * wy[d];
                    for e in 0..2 {
                        let i = row + xs[e];
                        let w = w_row * wx[e];
                        east += w * self.east_mps[i] as f64;
                        north += w * self.north_mps[i] as f64;
                    }
                }
            }
        }
        (east.is_finite() && north.is_finite()).then_some(Current {
            east_mps: east,
            north_mps: north,
        })
    }

    fn linear(&self, b: [Bracket; 4]) -> Current {
        if let Some(c) = self.linear_all_valid(b) {
            return c;
        }
        let mut east = 0.0f64;
        let mut north = 0.0f64;
        let mut weight = 0.0f64;
        for (it, wt) in [
            (b[0].lower, 1.0 - b[0].upper_weight),
            (b[0].upper, b[0].upper_weight),
        ] {
            if wt == 0.0 {
                continue;
            }
            for (iz, wz) in [
                (b[1].lower, 1.0 - b[1].upper_weight),
                (b[1].upper, b[1].upper_weight),
            ] {
                if wz == 0.0 {
                    continue;
                }
                for (iy, wy) in [
                    (b[2].lower, 1.0 - b[2].upper_weight),
                    (b[2].upper, b[2].upper_weight),
                ] {
                    if wy == 0.0 {
                        continue;
                    }
                    let row = self.index(it, iz, iy, 0);
                    let w_row = wt * wz * wy;
                    for (ix, wx) in [
                        (b[3].lower, 1.0 - b[3].upper_weight),
                        (b[3].upper, b[3].upper_weight),
                    ] {
                        let (u, v) = (self.east_mps[row + ix], self.north_mps[row + ix]);
                        if wx == 0.0 || u.is_nan() || v.is_nan() {
                            continue;
                        }
                        let w = w_row * wx;
                        east += w * u as f64;
                        north += w * v as f64;
                        weight += w;
                    }
                }
            }
        }
        if weight <= 1e-12 {
            self.fallback_samples.fetch_add(1, Ordering::Relaxed);
            return Current::ZERO;
        }
        Current {
            east_mps: east / weight,
            north_mps: north / weight,
        }
    }
}

impl CurrentField for GridCurrentField {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        match &self.mapping {
            None => self.sample(time_s, depth_m, position),
            Some((mapping, grid_relative)) => {
                // The grid's (y, x) play the part of (lat, lon) in the sampler.
                let Some((y, x)) = mapping.to_grid(position) else {
                    self.fallback_samples.fetch_add(1, Ordering::Relaxed);
                    return Current::ZERO;
                };
                let c = self.sample(time_s, depth_m, GeoPoint::new(y, x));
                if !*grid_relative {
                    return c;
                }
                match mapping.to_east_north(position, c.east_mps, c.north_mps) {
                    Some((east_mps, north_mps)) => Current {
                        east_mps,
                        north_mps,
                    },
                    None => Current::ZERO,
                }
            }
        }
    }

    fn depth_levels_m(&self) -> &[f64] {
        self.depth_m.values()
    }

    /// On the grid's own levels, with every corner at sea, one bracket in time and place serves
    /// all the levels; anything else (other nodes, a masked corner, nearest-node sampling) is
    /// sampled node by node, as a dive step would be.
    fn depth_mean_current(
        &self,
        time_s: f64,
        position: GeoPoint,
        weights: &DepthWeights<'_>,
    ) -> Current {
        let by_samples = || depth_mean_by_samples(self, time_s, position, weights);
        if self.interpolation != Interpolation::Linear || weights.nodes_m != self.depth_m.values() {
            return by_samples();
        }
        // Where the grid's (y, x) are, and the mapping that turns grid-relative components.
        let (at, turn) = match &self.mapping {
            None => (position, None),
            Some((mapping, grid_relative)) => match mapping.to_grid(position) {
                Some((y, x)) => (GeoPoint::new(y, x), grid_relative.then_some(mapping)),
                None => return by_samples(),
            },
        };
        let (bt, by, bx) = (
            self.time_s.bracket(time_s),
            self.lat_deg.bracket(at.lat_deg),
            match &self.lon_wrap {
                Some(w) => w.bracket(&self.lon_deg, at.lon_deg),
                None => self.lon_deg.bracket(at.lon_deg),
            },
        );
        let pair = |b: Bracket| ([b.lower, b.upper], [1.0 - b.upper_weight, b.upper_weight]);
        let ((ts, wt), (ys, wy), (xs, wx)) = (pair(bt), pair(by), pair(bx));
        // The eight corners' offsets at the first level and their weights; a level further
        // down is one level's stride on.
        let mut corner = [(0usize, 0.0f64); 8];
        for (j, c) in corner.iter_mut().enumerate() {
            let (a, d, e) = (j >> 2, (j >> 1) & 1, j & 1);
            *c = (
                self.index(ts[a], weights.first, ys[d], xs[e]),
                wt[a] * wy[d] * wx[e],
            );
        }
        let stride = self.lat_deg.len() * self.lon_deg.len();
        let (mut east, mut north) = (0.0f64, 0.0f64);
        for (i, &w) in weights.weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            let level = i * stride;
            let (mut e_level, mut n_level) = (0.0f64, 0.0f64);
            for &(k, cw) in &corner {
                e_level += cw * self.east_mps[k + level] as f64;
                n_level += cw * self.north_mps[k + level] as f64;
            }
            east += w * e_level;
            north += w * n_level;
        }
        if !(east.is_finite() && north.is_finite()) {
            return by_samples();
        }
        if let Some(mapping) = turn {
            return match mapping.to_east_north(position, east, north) {
                Some((east_mps, north_mps)) => Current {
                    east_mps,
                    north_mps,
                },
                None => by_samples(),
            };
        }
        Current {
            east_mps: east,
            north_mps: north,
        }
    }

    fn describe(&self) -> String {
        format!(
            "{}: {} × {} × {} × {}, {:?} interpolation",
            self.label,
            time_summary(&self.time_s),
            self.depth_m.summary("depths", " m", 1),
            self.lat_deg.summary("lat", "°", 3),
            self.lon_deg.summary("lon", "°", 3),
            self.interpolation
        )
    }
}

fn time_summary(axis: &Axis) -> String {
    let at = |t: f64| {
        chrono::DateTime::from_timestamp(t.floor() as i64, 0).map_or_else(
            || format!("{t} s"),
            |d| d.format("%Y-%m-%dT%H:%MZ").to_string(),
        )
    };
    format!(
        "{} times ({} to {})",
        axis.len(),
        at(axis.first()),
        at(axis.last())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(values: impl Fn(f64, f64, f64, f64) -> (f64, f64)) -> GridCurrentField {
        let t = Axis::new("time", vec![0.0, 100.0, 300.0]).unwrap();
        let z = Axis::new("depth", vec![1.0, 3.0, 7.0, 20.0]).unwrap();
        let y = Axis::regular("lat", 43.0, 0.5, 3).unwrap();
        let x = Axis::regular("lon", 7.0, 0.25, 5).unwrap();
        let (mut east, mut north) = (Vec::new(), Vec::new());
        for &tt in t.values() {
            for &zz in z.values() {
                for &yy in y.values() {
                    for &xx in x.values() {
                        let (u, v) = values(tt, zz, yy, xx);
                        east.push(u as f32);
                        north.push(v as f32);
                    }
                }
            }
        }
        GridCurrentField::new(t, z, y, x, east, north).unwrap()
    }

    #[test]
    fn linear_interpolation_is_exact_on_a_multilinear_field() {
        // A field linear in each coordinate separately is reproduced exactly between nodes.
        let f = field(|t, z, y, x| (0.001 * t + 0.01 * z, (y - 43.0) * (x - 7.0)));
        let c = f.current_at(150.0, 5.0, GeoPoint::new(43.3, 7.6));
        assert!((c.east_mps - (0.15 + 0.05)).abs() < 1e-6, "{c:?}");
        assert!((c.north_mps - 0.3 * 0.6).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn a_depth_mean_from_the_levels_is_the_mean_of_samples_at_them() {
        let f = field(|t, z, y, x| {
            (
                0.001 * t + 0.01 * z * (y - 42.0),
                (y - 43.0) * (x - 7.0) - 0.002 * z,
            )
        });
        let levels = f.depth_levels_m().to_vec();
        let weights = [0.1, 0.0, 0.6, 0.3];
        for (first, w) in [(0, &weights[..]), (1, &weights[1..]), (2, &weights[2..3])] {
            let dw = DepthWeights {
                nodes_m: &levels,
                first,
                weights: w,
            };
            for (t, p) in [
                (150.0, GeoPoint::new(43.3, 7.6)),
                (20.0, GeoPoint::new(43.9, 7.1)),
                (-50.0, GeoPoint::new(45.0, 9.0)),
            ] {
                let fast = f.depth_mean_current(t, p, &dw);
                let slow = depth_mean_by_samples(&f, t, p, &dw);
                assert!(
                    (fast.east_mps - slow.east_mps).abs() < 1e-12,
                    "{fast:?} {slow:?}"
                );
                assert!(
                    (fast.north_mps - slow.north_mps).abs() < 1e-12,
                    "{fast:?} {slow:?}"
                );
                assert_ne!(fast, Current::ZERO);
            }
        }
        // A masked corner: the levels' sum is NaN, so the samples (which weigh the valid
        // corners) answer, never NaN.
        let mut masked = field(|_, z, _, _| (z, 1.0));
        let k = masked.index(1, 2, 1, 3);
        masked.east_mps[k] = f32::NAN;
        masked.north_mps[k] = f32::NAN;
        let dw = DepthWeights {
            nodes_m: &levels,
            first: 0,
            weights: &weights,
        };
        let p = GeoPoint::new(43.7, 7.6);
        let got = masked.depth_mean_current(150.0, p, &dw);
        assert!(got.east_mps.is_finite(), "{got:?}");
        assert_eq!(got, depth_mean_by_samples(&masked, 150.0, p, &dw));
        // Other nodes than the levels are sampled at those nodes.
        let own = [2.0, 5.0];
        let other = DepthWeights {
            nodes_m: &own,
            first: 0,
            weights: &[0.5, 0.5],
        };
        let c = f.depth_mean_current(150.0, p, &other);
        let expect =
            0.5 * (f.current_at(150.0, 2.0, p).east_mps + f.current_at(150.0, 5.0, p).east_mps);
        assert!((c.east_mps - expect).abs() < 1e-12);
    }

    #[test]
    fn nearest_picks_the_closest_node() {
        let f = field(|_, z, _, x| (z, x)).with_interpolation(Interpolation::Nearest);
        let c = f.current_at(10.0, 4.9, GeoPoint::new(43.1, 7.13));
        assert_eq!((c.east_mps, c.north_mps), (3.0, 7.25));
    }

    #[test]
    fn outside_the_grid_holds_the_edge_value() {
        let f = field(|_, z, _, _| (z, 0.0));
        assert_eq!(
            f.current_at(-5e3, 900.0, GeoPoint::new(0.0, 0.0)).east_mps,
            20.0
        );
    }

    #[test]
    fn missing_values_use_valid_neighbours_then_zero() {
        let f = field(|_, _, _, x| {
            if x > 7.3 {
                (f64::NAN, f64::NAN)
            } else {
                (0.4, -0.1)
            }
        });
        // Between a valid node (7.25) and a land node (7.5): only the valid one counts.
        let c = f.current_at(0.0, 1.0, GeoPoint::new(43.0, 7.4));
        assert!((c.east_mps - 0.4).abs() < 1e-6 && (c.north_mps + 0.1).abs() < 1e-6);
        assert_eq!(f.fallback_samples(), 0);
        // Deep inside land: no valid neighbour, zero current, counted.
        let c = f.current_at(0.0, 1.0, GeoPoint::new(43.0, 7.9));
        assert_eq!(c, Current::ZERO);
        assert_eq!(f.fallback_samples(), 1);
        assert!(
            f.current_at(0.0, 1.0, GeoPoint::new(43.0, 7.6))
                .east_mps
                .is_finite()
        );
    }

    #[test]
    fn longitudes_wrap_into_the_axis_turn_and_across_a_global_seam() {
        // A 0..360 axis answers −10° as 350°.
        let t = Axis::new("time", vec![0.0]).unwrap();
        let z = Axis::new("depth", vec![0.0]).unwrap();
        let y = Axis::new("lat", vec![0.0, 1.0]).unwrap();
        let x = Axis::regular("lon", 0.0, 90.0, 4).unwrap(); // 0, 90, 180, 270: global
        let east: Vec<f32> = (0..8).map(|i| (i % 4) as f32).collect();
        let f = GridCurrentField::new(t, z, y, x, east.clone(), east)
            .unwrap()
            .with_longitude_wrap();
        let at = |lon| f.current_at(0.0, 0.0, GeoPoint::new(0.0, lon)).east_mps;
        assert!((at(-90.0) - 3.0).abs() < 1e-9);
        // Between 270° (value 3) and 360° = 0° (value 0): across the seam.
        assert!((at(-45.0) - 1.5).abs() < 1e-9, "{}", at(-45.0));
        assert!((at(315.0) - 1.5).abs() < 1e-9);
        // A regional axis holds the nearer edge.
        let x = Axis::regular("lon", -10.0, 5.0, 5).unwrap(); // −10..10
        let t = Axis::new("time", vec![0.0]).unwrap();
        let z = Axis::new("depth", vec![0.0]).unwrap();
        let y = Axis::new("lat", vec![0.0, 1.0]).unwrap();
        let east: Vec<f32> = (0..10).map(|i| (i % 5) as f32).collect();
        let f = GridCurrentField::new(t, z, y, x, east.clone(), east)
            .unwrap()
            .with_longitude_wrap();
        assert_eq!(
            f.current_at(0.0, 0.0, GeoPoint::new(0.0, -11.0)).east_mps,
            0.0
        );
        assert_eq!(
            f.current_at(0.0, 0.0, GeoPoint::new(0.0, 12.0)).east_mps,
            4.0
        );
        assert_eq!(
            f.current_at(0.0, 0.0, GeoPoint::new(0.0, 350.0)).east_mps,
            0.0
        );
    }

    #[test]
    fn a_field_needs_one_value_per_node() {
        let a = || Axis::regular("x", 0.0, 1.0, 2).unwrap();
        let err = GridCurrentField::new(a(), a(), a(), a(), vec![0.0; 15], vec![0.0; 16]);
        assert!(matches!(
            err,
            Err(GridError::WrongLength {
                name: "east_mps",
                ..
            })
        ));
    }
}
