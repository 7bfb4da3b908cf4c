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

/// The depths of a grid's levels, column by column.
#[derive(Debug, Clone)]
pub enum LevelDepths {
    /// The same depths (m, ascending) in every column.
    Uniform(Vec<f64>),
    /// Each column its own node depths, `[node][level]`, NaN below the seabed.
    PerColumn { levels: usize, depth_m: Vec<f32> },
    /// Terrain-following levels: resting depths `[node][level]` (ascending), water depth at
    /// rest `h` per node, and the free surface ζ `[time][node]` (m, up) when the file has it.
    TerrainFollowing {
        levels: usize,
        resting_depth_m: Vec<f32>,
        h_m: Vec<f32>,
        zeta_m: Option<Vec<f32>>,
        /// `h/(h + ζ)` `[time][node]`, which takes a depth to its resting depth without a
        /// division per sample; made by [`LevelDepths::terrain_following`].
        rest_scale: Option<Vec<f32>>,
    },
}

/// Where a depth falls in one column: the two levels and the weight of the deeper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelBracket {
    pub upper: usize,
    pub lower: usize,
    pub lower_weight: f64,
}

/// `depth` among ascending `levels`, held at the ends. `hint` is where the last search
/// found a neighbouring column's bracket: tried first, as the four corners of a cell and the
/// two times nearly always share one.
fn bracket_in(levels: &[f32], depth: f64, hint: usize) -> LevelBracket {
    let n = levels.len();
    if hint >= 1 && hint < n && levels[hint - 1] as f64 <= depth && depth < levels[hint] as f64 {
        let (a, b) = (levels[hint - 1] as f64, levels[hint] as f64);
        return LevelBracket {
            upper: hint - 1,
            lower: hint,
            lower_weight: (depth - a) / (b - a),
        };
    }
    bracket_search(levels, depth)
}

fn bracket_search(levels: &[f32], depth: f64) -> LevelBracket {
    let n = levels.len();
    if n <= 1 || depth <= levels[0] as f64 {
        return LevelBracket {
            upper: 0,
            lower: 0,
            lower_weight: 0.0,
        };
    }
    if depth >= levels[n - 1] as f64 || depth.is_nan() {
        let last = if depth.is_nan() { 0 } else { n - 1 };
        return LevelBracket {
            upper: last,
            lower: last,
            lower_weight: 0.0,
        };
    }
    // The first level deeper than `depth` is the lower one.
    let lower = levels
        .partition_point(|&l| l as f64 <= depth)
        .clamp(1, n - 1);
    let (a, b) = (levels[lower - 1] as f64, levels[lower] as f64);
    LevelBracket {
        upper: lower - 1,
        lower,
        lower_weight: if b > a { (depth - a) / (b - a) } else { 0.0 },
    }
}

impl LevelDepths {
    /// Terrain-following levels: resting depths `[node][level]` (ascending), the water depth
    /// at rest per node, and the free surface `[time][node]` when the file has it.
    pub fn terrain_following(
        levels: usize,
        resting_depth_m: Vec<f32>,
        h_m: Vec<f32>,
        zeta_m: Option<Vec<f32>>,
    ) -> Self {
        let rest_scale = zeta_m.as_ref().map(|z| {
            let nodes = h_m.len().max(1);
            z.iter()
                .enumerate()
                .map(|(k, &zeta)| {
                    let h = h_m[k % nodes];
                    let s = h / (h + zeta);
                    if s.is_finite() && s > 0.0 { s } else { 1.0 }
                })
                .collect()
        });
        LevelDepths::TerrainFollowing {
            levels,
            resting_depth_m,
            h_m,
            zeta_m,
            rest_scale,
        }
    }

    /// The same depths everywhere as `other` (NaN equal to NaN).
    pub fn same_as(&self, other: &LevelDepths) -> bool {
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        match (self, other) {
            (LevelDepths::Uniform(a), LevelDepths::Uniform(b)) => a == b,
            (
                LevelDepths::PerColumn {
                    levels: a,
                    depth_m: da,
                },
                LevelDepths::PerColumn {
                    levels: b,
                    depth_m: db,
                },
            ) => a == b && bits(da) == bits(db),
            (
                LevelDepths::TerrainFollowing {
                    levels: a,
                    resting_depth_m: ra,
                    h_m: ha,
                    zeta_m: za,
                    ..
                },
                LevelDepths::TerrainFollowing {
                    levels: b,
                    resting_depth_m: rb,
                    h_m: hb,
                    zeta_m: zb,
                    ..
                },
            ) => {
                a == b
                    && bits(ra) == bits(rb)
                    && bits(ha) == bits(hb)
                    && za.as_deref().map(bits) == zb.as_deref().map(bits)
            }
            _ => false,
        }
    }

    pub fn levels(&self) -> usize {
        match self {
            LevelDepths::Uniform(d) => d.len(),
            LevelDepths::PerColumn { levels, .. }
            | LevelDepths::TerrainFollowing { levels, .. } => *levels,
        }
    }

    /// Where `depth_m` falls in the column of `node` at time index `time`, among its first
    /// `valid` levels (those above the seabed).
    pub fn bracket(
        &self,
        node: usize,
        time: usize,
        valid: usize,
        depth_m: f64,
        hint: usize,
    ) -> LevelBracket {
        match self {
            LevelDepths::Uniform(d) => {
                let n = valid.min(d.len());
                // f64 levels: a short linear scan beats converting.
                if n <= 1 || depth_m <= d[0] {
                    return LevelBracket {
                        upper: 0,
                        lower: 0,
                        lower_weight: 0.0,
                    };
                }
                if depth_m >= d[n - 1] || depth_m.is_nan() {
                    let last = if depth_m.is_nan() { 0 } else { n - 1 };
                    return LevelBracket {
                        upper: last,
                        lower: last,
                        lower_weight: 0.0,
                    };
                }
                let lower = d[..n].partition_point(|&l| l <= depth_m).clamp(1, n - 1);
                LevelBracket {
                    upper: lower - 1,
                    lower,
                    lower_weight: (depth_m - d[lower - 1]) / (d[lower] - d[lower - 1]),
                }
            }
            LevelDepths::PerColumn { levels, depth_m: d } => {
                let column = &d[node * levels..node * levels + valid.min(*levels)];
                bracket_in(column, depth_m, hint)
            }
            LevelDepths::TerrainFollowing {
                levels,
                resting_depth_m,
                h_m,
                zeta_m,
                rest_scale,
            } => {
                let column = &resting_depth_m[node * levels..node * levels + valid.min(*levels)];
                let at_rest = match (zeta_m, rest_scale) {
                    (Some(z), Some(scale)) => {
                        let k = time * h_m.len() + node;
                        (depth_m + z[k] as f64) * scale[k] as f64
                    }
                    (Some(z), None) => {
                        let k = time * h_m.len() + node;
                        let h = h_m[node] as f64;
                        (depth_m + z[k] as f64) * h / (h + z[k] as f64)
                    }
                    _ => depth_m,
                };
                bracket_in(column, at_rest, hint)
            }
        }
    }

    /// The node depths of a column at a time index, shallowest first (for reports and tests).
    pub fn column_m(&self, node: usize, time: usize) -> Vec<f64> {
        match self {
            LevelDepths::Uniform(d) => d.clone(),
            LevelDepths::PerColumn { levels, depth_m } => depth_m
                [node * levels..(node + 1) * levels]
                .iter()
                .map(|&v| v as f64)
                .collect(),
            LevelDepths::TerrainFollowing {
                levels,
                resting_depth_m,
                h_m,
                zeta_m,
                ..
            } => {
                let zeta = zeta_m
                    .as_ref()
                    .map_or(0.0, |z| z[time * h_m.len() + node] as f64);
                let stretch = 1.0 + zeta / h_m[node] as f64;
                resting_depth_m[node * levels..(node + 1) * levels]
                    .iter()
                    .map(|&d0| d0 as f64 * stretch - zeta)
                    .collect()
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
        let time_indices: Vec<usize> = match self {
            LevelDepths::TerrainFollowing {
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
    fn columns_hold_their_end_levels_and_stop_at_the_seabed() {
        let levels = LevelDepths::PerColumn {
            levels: 4,
            depth_m: vec![1.0, 5.0, 12.0, f32::NAN, 1.0, 5.0, 12.0, 30.0],
        };
        let b = levels.bracket(0, 0, 3, 20.0, 0);
        assert_eq!((b.upper, b.lower, b.lower_weight), (2, 2, 0.0));
        let b = levels.bracket(1, 0, 4, 21.0, 1);
        assert_eq!((b.upper, b.lower), (2, 3));
        assert!((b.lower_weight - 0.5).abs() < 1e-12);
        let b = levels.bracket(1, 0, 4, 0.2, 3);
        assert_eq!((b.upper, b.lower, b.lower_weight), (0, 0, 0.0));
        let u = LevelDepths::Uniform(vec![0.5, 10.0, 20.0]);
        let b = u.bracket(7, 3, 3, 15.0, 0);
        assert_eq!((b.upper, b.lower), (1, 2));
        assert!((b.lower_weight - 0.5).abs() < 1e-12);
        assert_eq!(u.depth_range_m(0..2, 1), Some((0.5, 20.0)));
    }
}
