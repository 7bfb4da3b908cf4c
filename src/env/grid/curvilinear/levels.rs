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
    kind: Kind,
}

/// Where a depth falls in one column: the two levels and the weight of the deeper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelBracket {
    pub upper: usize,
    pub lower: usize,
    pub lower_weight: f64,
}

/// One column's levels at the two bracketing times of a sample: its searched depths down to
/// the seabed and, per time, the `(ζ, h/(h + ζ))` pair that takes the glider's depth to them
/// (`(0, 1)` where the levels do not move).
#[derive(Debug, Clone, Copy)]
pub struct ColumnLevels<'a> {
    levels: &'a [[f32; 2]],
    surface: [[f32; 2]; 2],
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

/// A bracket's lower-level weight as a line in the glider's depth, `offset + slope·depth`, and
/// the depths over which a fresh search finds that bracket, `[from_m, to_m)`, drawn in a
/// little from its ends so that rounding cannot put a depth outside it on the wrong side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightLine {
    pub offset: f64,
    pub slope: f64,
    pub from_m: f64,
    pub to_m: f64,
}

impl ColumnLevels<'_> {
    /// The depth sought at time `k` (0 or 1): the glider's, taken to the resting column where
    /// the levels move with the surface.
    #[inline(always)]
    fn resting_depth(&self, k: usize, depth_m: f64) -> f64 {
        let [zeta, scale] = self.surface[k];
        (depth_m + zeta as f64) * scale as f64
    }

    /// The glider's depth at which, at time `k`, the column has its searched depth `level_m`.
    fn glider_depth(&self, k: usize, level_m: f32) -> f64 {
        let [zeta, scale] = self.surface[k];
        level_m as f64 / scale as f64 - zeta as f64
    }

    /// Where `depth_m` falls at time `k`, held at the ends. `hint` is where a search last found
    /// a bracket, in this column or a neighbouring one: tried first, as the next sample and
    /// the other time nearly always share it. Any hint gives a fresh search's bracket.
    #[inline]
    pub fn bracket(&self, k: usize, depth_m: f64, hint: usize) -> LevelBracket {
        bracket_from(self.levels, self.resting_depth(k, depth_m), hint)
    }

    /// The bracket `b` at time `k` as a line in the glider's depth, with the depths it holds
    /// for (see [`WeightLine`]). It depends on the column and the bracket's levels alone, not
    /// on the depth that found them.
    pub fn weight_line(&self, k: usize, b: &LevelBracket) -> WeightLine {
        // Far inside f32 levels' resolution, far beyond f64 rounding of a depth in the ocean
        // (and nothing off an open end).
        let inward = |x: f64| {
            if x.is_finite() {
                1e-9 * (1.0 + x.abs())
            } else {
                0.0
            }
        };
        let column = self.levels;
        let at = |k: usize| column.get(k).map_or(f32::NAN, |l| l[0]);
        let (from_m, to_m, offset, slope) = if b.upper == b.lower {
            // Held: above the top level (or a column of one), or below the deepest.
            match (b.upper, column.len()) {
                (_, 0 | 1) => (f64::NEG_INFINITY, f64::INFINITY, 0.0, 0.0),
                (0, _) => (f64::NEG_INFINITY, self.glider_depth(k, at(0)), 0.0, 0.0),
                _ => (self.glider_depth(k, at(b.upper)), f64::INFINITY, 0.0, 0.0),
            }
        } else {
            // λ = ((d + ζ)·s − a)·inv.
            let [a, inv] = column.get(b.upper).copied().unwrap_or([f32::NAN, 0.0]);
            let [zeta, scale] = self.surface[k];
            let (zeta, scale, inv) = (zeta as f64, scale as f64, inv as f64);
            (
                self.glider_depth(k, a),
                self.glider_depth(k, at(b.lower)),
                (zeta * scale - a as f64) * inv,
                scale * inv,
            )
        };
        WeightLine {
            offset,
            slope,
            from_m: from_m + inward(from_m),
            to_m: to_m - inward(to_m),
        }
    }
}

/// `depth` in one column, from the hint's pair (hint 0 has none: `wrapping_sub` makes it out of
/// range).
#[inline(always)]
fn bracket_from(column: &[[f32; 2]], depth: f64, hint: usize) -> LevelBracket {
    if let (Some(&[a, _]), Some(&[b, _])) = (column.get(hint.wrapping_sub(1)), column.get(hint)) {
        if a as f64 <= depth && depth < b as f64 {
            return pair_above(column, hint, depth);
        }
    }
    bracket_near(column, depth, hint)
}

/// The bracket of `depth` between level `lower` and the one above it.
#[inline(always)]
fn pair_above(column: &[[f32; 2]], lower: usize, depth: f64) -> LevelBracket {
    let [a, inv] = column[lower - 1];
    LevelBracket {
        upper: lower - 1,
        lower,
        lower_weight: (depth - a as f64) * inv as f64,
    }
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
    pair_above(column, lower, depth)
}

fn bracket_search(column: &[[f32; 2]], depth: f64) -> LevelBracket {
    let n = column.len();
    // Held above the top level only strictly above it, as the pair tests decide.
    if n <= 1 || depth < column[0][0] as f64 {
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
    pair_above(column, lower, depth)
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
                    // A missing water depth is refused by `check_fits`, not here.
                    let h = h_m.get(k % nodes).copied().unwrap_or(f32::NAN);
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

    /// The column of `node` down to its `valid` levels above the seabed, at the time indices
    /// `times`.
    #[inline]
    pub fn column_at(&self, node: usize, valid: usize, times: (usize, usize)) -> ColumnLevels<'_> {
        let start = node * self.stride;
        let levels = self
            .columns
            .get(start..start + valid.min(self.levels))
            .unwrap_or(&[]);
        let surface = match &self.kind {
            Kind::TerrainFollowing { h_m, .. } if !self.surface.is_empty() => {
                let at = |t: usize| {
                    let k = t * h_m.len() + node;
                    self.surface.get(k).copied().unwrap_or([0.0, 1.0])
                };
                [at(times.0), at(times.1)]
            }
            _ => [[0.0, 1.0]; 2],
        };
        ColumnLevels { levels, surface }
    }

    /// Where `depth_m` falls in the column of `node` at time index `time`, among its first
    /// `valid` levels (those above the seabed); see [`ColumnLevels::bracket`].
    pub fn bracket(
        &self,
        node: usize,
        time: usize,
        valid: usize,
        depth_m: f64,
        hint: usize,
    ) -> LevelBracket {
        self.column_at(node, valid, (time, time))
            .bracket(0, depth_m, hint)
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

    /// Two columns of moving s-levels, the second shallower, with ζ at two times.
    fn moving_columns() -> LevelDepths {
        LevelDepths::terrain_following(
            5,
            vec![1.0, 4.0, 10.0, 25.0, 60.0, 0.5, 2.0, 5.0, 12.0, 30.0],
            vec![70.0, 35.0],
            Some(vec![0.0, -0.2, 0.6, 0.4]),
        )
    }

    fn same(a: &LevelBracket, b: &LevelBracket) -> bool {
        (a.upper, a.lower) == (b.upper, b.lower) && (a.lower_weight - b.lower_weight).abs() < 1e-12
    }

    #[test]
    fn any_hint_gives_the_bracket_a_fresh_search_gives() {
        let levels = moving_columns();
        let mut checked = 0;
        for node in 0..2 {
            for valid in [1, 3, 5] {
                let column = levels.column_at(node, valid, (0, 1));
                let mut depths = vec![-1.0, 0.0, 0.7, 3.9, 11.0, 26.0, 59.0, 80.0, f64::NAN];
                depths.extend(levels.column_m(node, 1));
                for &d in &depths {
                    for k in 0..2 {
                        let want = bracket_search(column.levels, column.resting_depth(k, d));
                        for hint in 0..9 {
                            let got = column.bracket(k, d, hint);
                            assert!(
                                same(&got, &want),
                                "node {node}, {valid} levels, {d} m, time {k}, hint {hint}: \
                                 {got:?} vs {want:?}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 3 * 14 * 2 * 9);
        // Exactly on a level, the hint's pair and a search agree: the top level is held only
        // above it.
        let still = LevelDepths::per_column(3, vec![2.0, 10.0, 30.0]);
        let column = still.column_at(0, 3, (0, 0));
        for d in [2.0, 10.0, 30.0] {
            for hint in 0..4 {
                let (got, want) = (column.bracket(0, d, hint), bracket_search(column.levels, d));
                assert_eq!(got, want, "{d} m, hint {hint}");
            }
        }
        // Inside, the weights are those of the moved levels: half way between levels 2 and 3
        // at time 1 in the first column.
        let column = levels.column_m(0, 1);
        let b = levels.bracket(0, 1, 5, 0.5 * (column[2] + column[3]), 3);
        assert_eq!((b.upper, b.lower), (2, 3));
        assert!((b.lower_weight - 0.5).abs() < 1e-6, "{b:?}");
    }

    #[test]
    fn a_brackets_weight_line_is_its_weight_over_exactly_the_depths_it_holds_for() {
        let levels = moving_columns();
        let mut edges = 0;
        for node in 0..2 {
            for valid in [1, 3, 5] {
                let column = levels.column_at(node, valid, (0, 1));
                for k in 0..2 {
                    // Every 5 cm from above the surface to below the deepest level.
                    for step in -40..1400 {
                        let d = step as f64 * 0.05;
                        let b = column.bracket(k, d, 0);
                        let line = column.weight_line(k, &b);
                        let weight = line.offset + line.slope * d;
                        assert!(
                            (weight - b.lower_weight).abs() < 1e-9,
                            "node {node}, {valid} levels, time {k}, {d} m: {line:?} vs {b:?}"
                        );
                        let inside = line.from_m <= d && d < line.to_m;
                        let margin = (d - line.from_m).abs().min((d - line.to_m).abs());
                        assert!(inside || margin < 1e-6, "{d} m outside {line:?}");
                        // At its ends the same bracket; a micrometre beyond them another.
                        for (edge, beyond) in [(line.from_m, -1e-6), (line.to_m, 1e-6)] {
                            if edge.is_finite() {
                                let at_edge = if beyond < 0.0 { edge } else { edge - 1e-12 };
                                let there = column.bracket(k, at_edge, 0);
                                assert_eq!((there.upper, there.lower), (b.upper, b.lower));
                                let other = column.bracket(k, edge + beyond, 0);
                                assert_ne!((other.upper, other.lower), (b.upper, b.lower));
                                edges += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(edges > 4000, "{edges}");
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
