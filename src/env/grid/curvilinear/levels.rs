//! Where a column's levels are: the same z-levels everywhere, each column's own node depths
//! (NEMO `gdept`, or depths from cell thicknesses `e3t` with partial bottom cells), or
//! terrain-following levels that move with the free surface (ROMS s-coordinates).
//!
//! Both ROMS transforms put a level at `z = ζ + (1 + ζ/h)·z₀`, where `z₀` is the level's
//! height when the sea is at rest (ζ = 0): Vtransform 1 has `z₀ = S = hc·s + (h − hc)·C`,
//! Vtransform 2 has `z₀ = h·S = h·(hc·s + h·C)/(hc + h)`. So a column keeps its resting depths
//! and, at a time, the glider's depth `d` is sought among them as `(d + ζ)/(1 + ζ/h)`: the
//! fraction between two levels is the same in both. Depths are metres, positive down, and a
//! column's levels are stored shallowest first.
//!
//! All three kinds are searched the same way, which keeps the per-sample path free of
//! divisions and of a match per column: each column's searched depths are stored with the
//! inverse of the gap to the next level, and a moving surface is a per-time, per-node
//! `(ζ, h/(h + ζ))` pair that takes the glider's depth to the resting column.

/// How a ROMS file stretches its s-levels (`Vtransform`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum RomsTransform {
    /// `Vtransform = 1`: the original (Song and Haidvogel 1994) transform.
    Original,
    /// `Vtransform = 2`: the transform of Shchepetkin (2005).
    Shchepetkin,
}

impl RomsTransform {
    /// The resting depth (positive down) of a level at `s` (−1 bottom, 0 surface) with
    /// stretching `cs`, in water `h_m` deep, with the critical depth `hc_m`.
    pub fn resting_depth_m(self, s: f64, cs: f64, h_m: f64, hc_m: f64) -> f64 {
        let z0 = match self {
            RomsTransform::Original => hc_m * s + (h_m - hc_m) * cs,
            RomsTransform::Shchepetkin => h_m * (hc_m * s + h_m * cs) / (hc_m + h_m),
        };
        -z0
    }
}

/// What the levels are, beyond the searched depths.
#[derive(Debug, Clone)]
enum Kind {
    /// The same depths (m, ascending) in every column, kept in f64 for the adaptive step.
    Uniform(Vec<f64>),
    /// Each column its own node depths, NaN below the seabed.
    PerColumn,
    /// Terrain-following: the searched depths are the resting ones.
    TerrainFollowing {
        h_m: Vec<f32>,
        zeta_m: Option<Vec<f32>>,
    },
}

/// The depths of a grid's levels, column by column.
#[derive(Debug, Clone)]
pub struct LevelDepths {
    levels: usize,
    /// Between one column's levels and the next column's in `columns`: 0 when all share one.
    stride: usize,
    /// `(depth, 1/(next depth − depth))` `[node][level]`, the depths searched (resting depths
    /// for terrain-following levels); the inverse is 0 at the last level and across a gap that
    /// is not positive.
    columns: Vec<[f32; 2]>,
    /// `(ζ, h/(h + ζ))` `[time][node]` for levels that move with the surface, else empty.
    surface: Vec<[f32; 2]>,
    /// Nodes per time in `surface`.
    surface_nodes: usize,
    kind: Kind,
}

/// Where a depth falls in one column: the two levels and the weight of the deeper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelBracket {
    pub upper: usize,
    pub lower: usize,
    pub lower_weight: f64,
}

/// The levels at one time index: what a sample searches, with the time resolved once.
#[derive(Debug, Clone, Copy)]
pub struct LevelsAt<'a> {
    columns: &'a [[f32; 2]],
    stride: usize,
    /// `(ζ, h/(h + ζ))` per node at this time; empty when the levels do not move.
    surface: &'a [[f32; 2]],
}

/// Depths paired with the inverse gap to the next, per column of `levels`.
fn with_inverse_gaps(depth_m: &[f32], levels: usize) -> Vec<[f32; 2]> {
    let mut out = Vec::with_capacity(depth_m.len());
    for column in depth_m.chunks(levels.max(1)) {
        for (k, &d) in column.iter().enumerate() {
            let gap = column.get(k + 1).map_or(f64::NAN, |&n| n as f64 - d as f64);
            let inv = if gap.is_finite() && gap > 0.0 {
                (1.0 / gap) as f32
            } else {
                0.0
            };
            out.push([d, inv]);
        }
    }
    out
}

/// Where a depth falls in one column at the two bracketing times, with the ends of one
/// [`LevelsAt`] each; see [`bracket_at_both`].
pub type TwoTimes<'a> = (LevelsAt<'a>, LevelsAt<'a>);

/// The brackets of `depth_m` in the column of `node` at both times of `at` (the second only
/// when `both`; otherwise it repeats the first). The pair of levels is nearly always the same
/// at both times (the surface moves centimetres, the levels are metres apart): then it is
/// checked once.
#[inline(always)]
pub fn bracket_at_both(
    at: &TwoTimes<'_>,
    node: usize,
    valid: usize,
    depth_m: f64,
    hint: usize,
    both: bool,
) -> (LevelBracket, LevelBracket) {
    let d0 = at.0.resting_depth(node, depth_m);
    let d1 = if both {
        at.1.resting_depth(node, depth_m)
    } else {
        d0
    };
    let start = node * at.0.stride;
    let column = &at.0.columns[start..start + valid];
    if let (Some(&[a, inv]), Some(&[b, _])) = (column.get(hint.wrapping_sub(1)), column.get(hint)) {
        let (a, b) = (a as f64, b as f64);
        if a <= d0 && d0 < b && a <= d1 && d1 < b {
            let at = |d: f64| LevelBracket {
                upper: hint - 1,
                lower: hint,
                lower_weight: (d - a) * inv as f64,
            };
            return (at(d0), at(d1));
        }
    }
    let b0 = bracket_from(column, d0, hint);
    let b1 = if both {
        bracket_from(column, d1, b0.lower)
    } else {
        b0
    };
    (b0, b1)
}

impl<'a> LevelsAt<'a> {
    /// The depth sought in the column of `node`: the glider's, taken to the resting column
    /// where the levels move with the surface.
    #[inline(always)]
    fn resting_depth(&self, node: usize, depth_m: f64) -> f64 {
        match self.surface.get(node) {
            Some(&[zeta, scale]) => (depth_m + zeta as f64) * scale as f64,
            None => depth_m,
        }
    }

    /// Where `depth_m` falls in the column of `node`, among its first `valid` levels (those
    /// above the seabed), held at the ends. `hint` is where the last search found a
    /// neighbouring column's bracket: tried first, as the four corners of a cell and the two
    /// times nearly always share one.
    #[inline(always)]
    pub fn bracket(&self, node: usize, valid: usize, depth_m: f64, hint: usize) -> LevelBracket {
        let depth = self.resting_depth(node, depth_m);
        let start = node * self.stride;
        bracket_from(&self.columns[start..start + valid], depth, hint)
    }
}

/// `depth` in one column, from the hint's pair (hint 0 has none: `wrapping_sub` makes it out of
/// range).
#[inline(always)]
fn bracket_from(column: &[[f32; 2]], depth: f64, hint: usize) -> LevelBracket {
    if let (Some(&[a, inv]), Some(&[b, _])) = (column.get(hint.wrapping_sub(1)), column.get(hint)) {
        if a as f64 <= depth && depth < b as f64 {
            return LevelBracket {
                upper: hint - 1,
                lower: hint,
                lower_weight: (depth - a as f64) * inv as f64,
            };
        }
    }
    bracket_near(column, depth, hint)
}

/// The pair above or below the hint's (a neighbouring column's levels are rarely more than one
/// level off), else a search. Every test fails on NaN, which is searched.
fn bracket_near(column: &[[f32; 2]], depth: f64, hint: usize) -> LevelBracket {
    let level = |k: usize| column.get(k).map_or(f64::NAN, |l| l[0] as f64);
    let lower = if hint >= 2 && level(hint - 2) <= depth && depth < level(hint - 1) {
        hint - 1
    } else if level(hint) <= depth && depth < level(hint + 1) {
        hint + 1
    } else {
        return bracket_search(column, depth);
    };
    let [a, inv] = column[lower - 1];
    LevelBracket {
        upper: lower - 1,
        lower,
        lower_weight: (depth - a as f64) * inv as f64,
    }
}

fn bracket_search(column: &[[f32; 2]], depth: f64) -> LevelBracket {
    let n = column.len();
    if n <= 1 || depth <= column[0][0] as f64 {
        return LevelBracket {
            upper: 0,
            lower: 0,
            lower_weight: 0.0,
        };
    }
    if depth >= column[n - 1][0] as f64 || depth.is_nan() {
        let last = if depth.is_nan() { 0 } else { n - 1 };
        return LevelBracket {
            upper: last,
            lower: last,
            lower_weight: 0.0,
        };
    }
    // The first level deeper than `depth` is the lower one.
    let lower = column
        .partition_point(|l| l[0] as f64 <= depth)
        .clamp(1, n - 1);
    let [a, inv] = column[lower - 1];
    LevelBracket {
        upper: lower - 1,
        lower,
        lower_weight: (depth - a as f64) * inv as f64,
    }
}

impl LevelDepths {
    /// The same depths (m, ascending) in every column.
    pub fn uniform(depth_m: Vec<f64>) -> Self {
        let as_f32: Vec<f32> = depth_m.iter().map(|&d| d as f32).collect();
        Self {
            levels: depth_m.len(),
            stride: 0,
            columns: with_inverse_gaps(&as_f32, depth_m.len()),
            surface: Vec::new(),
            surface_nodes: 0,
            kind: Kind::Uniform(depth_m),
        }
    }

    /// Each column its own node depths, `[node][level]` (ascending), NaN below the seabed.
    pub fn per_column(levels: usize, depth_m: Vec<f32>) -> Self {
        Self {
            levels,
            stride: levels,
            columns: with_inverse_gaps(&depth_m, levels),
            surface: Vec::new(),
            surface_nodes: 0,
            kind: Kind::PerColumn,
        }
    }

    /// Terrain-following levels: resting depths `[node][level]` (ascending), the water depth
    /// at rest per node, and the free surface `[time][node]` (m, up) when the file has it.
    pub fn terrain_following(
        levels: usize,
        resting_depth_m: Vec<f32>,
        h_m: Vec<f32>,
        zeta_m: Option<Vec<f32>>,
    ) -> Self {
        let surface = zeta_m.as_ref().map_or_else(Vec::new, |z| {
            let nodes = h_m.len().max(1);
            z.iter()
                .enumerate()
                .map(|(k, &zeta)| {
                    let h = h_m[k % nodes];
                    let s = h / (h + zeta);
                    if s.is_finite() && s > 0.0 {
                        [zeta, s]
                    } else {
                        [zeta, 1.0]
                    }
                })
                .collect()
        });
        Self {
            levels,
            stride: levels,
            columns: with_inverse_gaps(&resting_depth_m, levels),
            surface,
            surface_nodes: h_m.len(),
            kind: Kind::TerrainFollowing { h_m, zeta_m },
        }
    }

    /// Whether these levels fit a grid of `nodes` nodes with `times` times: every column, and
    /// the water depth and surface of every node at every time, present.
    pub fn check_fits(&self, nodes: usize, times: usize) -> Result<(), super::CurvilinearError> {
        let wrong = |name, expected, got| {
            Err(super::CurvilinearError::WrongLength {
                name,
                expected,
                got,
            })
        };
        let columns = if self.stride == 0 { 1 } else { nodes };
        if self.columns.len() != columns * self.levels {
            return wrong("level depths", columns * self.levels, self.columns.len());
        }
        if let Kind::TerrainFollowing { h_m, zeta_m } = &self.kind {
            if h_m.len() != nodes {
                return wrong("water depth h", nodes, h_m.len());
            }
            if let Some(z) = zeta_m {
                if z.len() != times * nodes {
                    return wrong("free surface zeta", times * nodes, z.len());
                }
            }
        }
        Ok(())
    }

    /// The depths, when they are the same in every column.
    pub fn uniform_m(&self) -> Option<&[f64]> {
        match &self.kind {
            Kind::Uniform(d) => Some(d),
            _ => None,
        }
    }

    /// The same depths everywhere as `other` (NaN equal to NaN).
    pub fn same_as(&self, other: &LevelDepths) -> bool {
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let pairs = |v: &[[f32; 2]]| v.iter().map(|x| x[0].to_bits()).collect::<Vec<_>>();
        let same_kind = match (&self.kind, &other.kind) {
            (Kind::Uniform(a), Kind::Uniform(b)) => a == b,
            (Kind::PerColumn, Kind::PerColumn) => true,
            (
                Kind::TerrainFollowing {
                    h_m: ha,
                    zeta_m: za,
                    ..
                },
                Kind::TerrainFollowing {
                    h_m: hb,
                    zeta_m: zb,
                    ..
                },
            ) => bits(ha) == bits(hb) && za.as_deref().map(bits) == zb.as_deref().map(bits),
            _ => false,
        };
        same_kind
            && self.levels == other.levels
            && self.stride == other.stride
            && pairs(&self.columns) == pairs(&other.columns)
    }

    pub fn levels(&self) -> usize {
        self.levels
    }

    /// The levels at time index `time`, for searching many columns at that time.
    #[inline]
    pub fn at_time(&self, time: usize) -> LevelsAt<'_> {
        let n = self.surface_nodes;
        LevelsAt {
            columns: &self.columns,
            stride: self.stride,
            surface: self.surface.get(time * n..(time + 1) * n).unwrap_or(&[]),
        }
    }

    /// Where `depth_m` falls in the column of `node` at time index `time`, among its first
    /// `valid` levels (those above the seabed); see [`LevelsAt::bracket`].
    pub fn bracket(
        &self,
        node: usize,
        time: usize,
        valid: usize,
        depth_m: f64,
        hint: usize,
    ) -> LevelBracket {
        self.at_time(time)
            .bracket(node, valid.min(self.levels), depth_m, hint)
    }

    /// The node depths of a column at a time index, shallowest first (for reports and tests).
    pub fn column_m(&self, node: usize, time: usize) -> Vec<f64> {
        let start = node * self.stride;
        let searched = self.columns[start..start + self.levels].iter();
        match &self.kind {
            Kind::Uniform(d) => d.clone(),
            Kind::PerColumn => searched.map(|p| p[0] as f64).collect(),
            Kind::TerrainFollowing { h_m, zeta_m, .. } => {
                let zeta = zeta_m
                    .as_ref()
                    .map_or(0.0, |z| z[time * h_m.len() + node] as f64);
                let stretch = 1.0 + zeta / h_m[node] as f64;
                searched.map(|p| p[0] as f64 * stretch - zeta).collect()
            }
        }
    }

    /// The shallowest and deepest finite node depth over the given nodes and times.
    pub fn depth_range_m(
        &self,
        nodes: impl Iterator<Item = usize>,
        times: usize,
    ) -> Option<(f64, f64)> {
        let mut range: Option<(f64, f64)> = None;
        let mut take = |d: f64| {
            if d.is_finite() {
                range = Some(range.map_or((d, d), |(a, b)| (a.min(d), b.max(d))));
            }
        };
        let time_indices: Vec<usize> = match &self.kind {
            Kind::TerrainFollowing {
                zeta_m: Some(_), ..
            } => (0..times.max(1)).collect(),
            _ => vec![0],
        };
        for node in nodes {
            for &t in &time_indices {
                for d in self.column_m(node, t) {
                    take(d);
                }
            }
        }
        range
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roms_levels_follow_the_transforms_written_out() {
        // Vtransform 2 at h = 100 m, hc = 20 m, s = −0.5, C = −0.3:
        // S = (20·(−0.5) + 100·(−0.3))/(120) = −1/3; z₀ = 100·S = −33.33 m.
        let d = RomsTransform::Shchepetkin.resting_depth_m(-0.5, -0.3, 100.0, 20.0);
        assert!((d - 100.0 / 3.0).abs() < 1e-12, "{d}");
        // Vtransform 1: S = 20·(−0.5) + 80·(−0.3) = −34 m.
        let d = RomsTransform::Original.resting_depth_m(-0.5, -0.3, 100.0, 20.0);
        assert!((d - 34.0).abs() < 1e-12, "{d}");
        // With the sea 0.8 m up, a level at rest 34 m deep in 100 m of water is at
        // z = ζ + (1 + ζ/h)·z₀ = 0.8 − 1.008·34 = −33.472 m.
        let levels = LevelDepths::terrain_following(
            3,
            vec![5.0, 34.0, 90.0],
            vec![100.0],
            Some(vec![0.0, 0.8]),
        );
        let col = levels.column_m(0, 1);
        assert!((col[1] - 33.472).abs() < 1e-5, "{col:?}");
        // The glider at that depth is on that level exactly.
        let b = levels.bracket(0, 1, 3, 33.472, 0);
        assert!(
            (b.upper == 1 && b.lower_weight.abs() < 1e-5)
                || (b.lower == 1 && (b.lower_weight - 1.0).abs() < 1e-5),
            "{b:?}"
        );
        // Half way between the moved levels 1 and 2 at time 1.
        let mid = 0.5 * (col[1] + col[2]);
        let b = levels.bracket(0, 1, 3, mid, 2);
        assert_eq!((b.upper, b.lower), (1, 2));
        assert!((b.lower_weight - 0.5).abs() < 1e-6, "{b:?}");
    }

    #[test]
    fn any_hint_gives_the_bracket_a_fresh_search_gives() {
        // Two columns of moving s-levels, the second shallower, with ζ at two times.
        let levels = LevelDepths::terrain_following(
            5,
            vec![1.0, 4.0, 10.0, 25.0, 60.0, 0.5, 2.0, 5.0, 12.0, 30.0],
            vec![70.0, 35.0],
            Some(vec![0.0, -0.2, 0.6, 0.4]),
        );
        let times = (levels.at_time(0), levels.at_time(1));
        let fresh = |at: &LevelsAt, node: usize, valid: usize, d: f64| {
            let depth = at.resting_depth(node, d);
            bracket_search(&at.columns[node * 5..node * 5 + valid], depth)
        };
        let mut checked = 0;
        for node in 0..2 {
            for valid in [1, 3, 5] {
                let column = levels.column_m(node, 1);
                let mut depths = vec![-1.0, 0.0, 0.7, 3.9, 11.0, 26.0, 59.0, 80.0, f64::NAN];
                depths.extend(&column);
                for &d in &depths {
                    let want = (
                        fresh(&times.0, node, valid, d),
                        fresh(&times.1, node, valid, d),
                    );
                    for hint in 0..9 {
                        for both in [true, false] {
                            let got = bracket_at_both(&times, node, valid, d, hint, both);
                            let want = if both { want } else { (want.0, want.0) };
                            let same = |a: LevelBracket, b: LevelBracket| {
                                (a.upper, a.lower) == (b.upper, b.lower)
                                    && (a.lower_weight - b.lower_weight).abs() < 1e-12
                            };
                            assert!(
                                same(got.0, want.0) && same(got.1, want.1),
                                "node {node}, {valid} levels, {d} m, hint {hint}: {got:?} vs {want:?}"
                            );
                            assert_eq!(got.0, times.0.bracket(node, valid, d, hint));
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 3 * 14 * 9 * 2);
        // Inside, the weights are those of the moved levels: half way between levels 2 and 3
        // at time 1 in the first column.
        let column = levels.column_m(0, 1);
        let b = times.1.bracket(0, 5, 0.5 * (column[2] + column[3]), 3);
        assert_eq!((b.upper, b.lower), (2, 3));
        assert!((b.lower_weight - 0.5).abs() < 1e-6, "{b:?}");
    }

    #[test]
    fn columns_hold_their_end_levels_and_stop_at_the_seabed() {
        let levels =
            LevelDepths::per_column(4, vec![1.0, 5.0, 12.0, f32::NAN, 1.0, 5.0, 12.0, 30.0]);
        let b = levels.bracket(0, 0, 3, 20.0, 0);
        assert_eq!((b.upper, b.lower, b.lower_weight), (2, 2, 0.0));
        let b = levels.bracket(1, 0, 4, 21.0, 1);
        assert_eq!((b.upper, b.lower), (2, 3));
        // The inverse gap is kept in f32: the weight to a few parts in 10⁸.
        assert!((b.lower_weight - 0.5).abs() < 1e-7, "{b:?}");
        let b = levels.bracket(1, 0, 4, 0.2, 3);
        assert_eq!((b.upper, b.lower, b.lower_weight), (0, 0, 0.0));
        let u = LevelDepths::uniform(vec![0.5, 10.0, 20.0]);
        let b = u.bracket(7, 3, 3, 15.0, 0);
        assert_eq!((b.upper, b.lower), (1, 2));
        assert!((b.lower_weight - 0.5).abs() < 1e-7, "{b:?}");
        assert_eq!(u.depth_range_m(0..2, 1), Some((0.5, 20.0)));
    }
}
