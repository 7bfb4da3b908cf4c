//! Currents on curvilinear grids, as ocean models write them: nodes with 2-D latitude and
//! longitude ([`cells`]), each velocity component on its own points (an Arakawa C-grid puts u
//! and v half a cell apart), levels that differ from column to column ([`levels`]), and
//! components along the grid's lines turned to east/north with the grid's angle.
//!
//! A sample locates the position on each component's grid, interpolates each of the four
//! corner columns at the glider's depth on that column's own levels (held at its ends: the
//! top level above it, the deepest level above the seabed below it), blends the columns with
//! the cell's bilinear weights over the corners at sea, and does so at the two bracketing
//! times. Then, for grid-relative components, east = u·cos θ − v·sin θ and north =
//! u·sin θ + v·cos θ with θ, the angle of the grid's i axis from east, interpolated on u's
//! grid.

pub mod cells;
pub mod levels;

pub use cells::{CellWeights, CurvilinearError, CurvilinearGrid};
pub use levels::{LevelBracket, LevelDepths, RomsTransform};

use super::Axis;
use crate::env::{Current, CurrentField};
use crate::geo::GeoPoint;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// One velocity component on its own grid: values by column, NaN where masked.
#[derive(Debug, Clone)]
pub struct StaggeredComponent {
    grid: Arc<CurvilinearGrid>,
    levels: LevelDepths,
    values: Vec<f32>,
    /// Per node, how many levels from the top hold data (0 on land).
    valid_levels: Vec<u16>,
}

impl StaggeredComponent {
    /// `values` are `[time][level][node]` for `times` times; NaN marks land and the levels below
    /// the seabed (a level's value is read as missing when it is NaN at the first time).
    pub fn new(
        grid: Arc<CurvilinearGrid>,
        levels: LevelDepths,
        times: usize,
        values: Vec<f32>,
    ) -> Result<Self, CurvilinearError> {
        let nodes = grid.node_count();
        let nz = levels.levels();
        if values.len() != times * nz * nodes {
            return Err(CurvilinearError::WrongLength {
                name: "component values",
                expected: times * nz * nodes,
                got: values.len(),
            });
        }
        let valid_levels = (0..nodes)
            .map(|n| {
                (0..nz)
                    .take_while(|&k| !values[k * nodes + n].is_nan())
                    .count() as u16
            })
            .collect();
        // Stored column by column, `[time][node][level]`: a sample reads two neighbouring
        // levels of four columns, each pair then in one cache line.
        let mut by_column = vec![f32::NAN; values.len()];
        for t in 0..times {
            let at = t * nz * nodes;
            for k in 0..nz {
                for n in 0..nodes {
                    by_column[at + n * nz + k] = values[at + k * nodes + n];
                }
            }
        }
        Ok(Self {
            grid,
            levels,
            values: by_column,
            valid_levels,
        })
    }

    pub fn grid(&self) -> &Arc<CurvilinearGrid> {
        &self.grid
    }

    pub fn levels(&self) -> &LevelDepths {
        &self.levels
    }

    /// The node depths of a column at a time index down to its deepest level with data
    /// (none on land), shallowest first.
    pub fn column_depths_m(&self, node: usize, time: usize) -> Vec<f64> {
        let mut d = self.levels.column_m(node, time);
        d.truncate(self.valid_levels[node] as usize);
        d
    }

    /// Nodes with data at some level (at sea).
    pub fn wet_nodes(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.grid.node_count()).filter(|&n| self.valid_levels[n] > 0)
    }

    /// The value of one column at a depth and time index, or `None` on land.
    fn column_value(
        &self,
        node: usize,
        time: usize,
        depth_m: f64,
        hint: &mut usize,
    ) -> Option<f64> {
        let valid = self.valid_levels[node] as usize;
        if valid == 0 {
            return None;
        }
        let b = self.levels.bracket(node, time, valid, depth_m, *hint);
        *hint = b.lower;
        let base = (time * self.grid.node_count() + node) * self.levels.levels();
        self.pair_value(base, &b)
    }

    /// A level pair's value: linear between them, or the one with data.
    fn pair_value(&self, base: usize, b: &LevelBracket) -> Option<f64> {
        let (a, c) = (
            self.values[base + b.upper] as f64,
            self.values[base + b.lower] as f64,
        );
        match (a.is_nan(), c.is_nan()) {
            (false, false) => Some(a + b.lower_weight * (c - a)),
            (false, true) => Some(a),
            (true, false) => Some(c),
            (true, true) => None,
        }
    }

    /// Whether `other` has this component's points, levels and sea: then one bracket per
    /// column serves both.
    fn same_columns(&self, other: &StaggeredComponent) -> bool {
        Arc::ptr_eq(&self.grid, &other.grid)
            && self.valid_levels == other.valid_levels
            && self.levels.same_as(&other.levels)
    }

    /// The component at a place (its cell on this grid) and time: the corners at sea weighed,
    /// `None` when none is.
    fn sample(&self, cell: &CellWeights, time: (usize, usize, f64), depth_m: f64) -> Option<f64> {
        let (t0, t1, w1) = time;
        let (mut sum, mut weight) = (0.0, 0.0);
        let mut hint = 0;
        for (&node, &w) in cell.nodes.iter().zip(&cell.weights) {
            if w == 0.0 {
                continue;
            }
            let v0 = self.column_value(node, t0, depth_m, &mut hint);
            let v = if w1 == 0.0 {
                v0
            } else {
                match (v0, self.column_value(node, t1, depth_m, &mut hint)) {
                    (Some(a), Some(b)) => Some(a + w1 * (b - a)),
                    (a, b) => a.or(b),
                }
            };
            if let Some(v) = v {
                sum += w * v;
                weight += w;
            }
        }
        (weight > 1e-12).then(|| sum / weight)
    }
}

/// Two components on the same columns at a place and time: each column bracketed once.
fn sample_both(
    u: &StaggeredComponent,
    v: &StaggeredComponent,
    cell: &CellWeights,
    time: (usize, usize, f64),
    depth_m: f64,
) -> (Option<f64>, Option<f64>) {
    let (t0, t1, w1) = time;
    let (nodes, nz) = (u.grid.node_count(), u.levels.levels());
    let mut sums = [(0.0, 0.0); 2];
    let mut hint = 0;
    for (&node, &w) in cell.nodes.iter().zip(&cell.weights) {
        let valid = u.valid_levels[node] as usize;
        if w == 0.0 || valid == 0 {
            continue;
        }
        let at = |t: usize, hint: &mut usize| {
            let b = u.levels.bracket(node, t, valid, depth_m, *hint);
            *hint = b.lower;
            let base = (t * nodes + node) * nz;
            (u.pair_value(base, &b), v.pair_value(base, &b))
        };
        let (u0, v0) = at(t0, &mut hint);
        let (u1, v1) = if w1 == 0.0 {
            (u0, v0)
        } else {
            at(t1, &mut hint)
        };
        for (sum, pair) in sums.iter_mut().zip([(u0, u1), (v0, v1)]) {
            let value = match pair {
                (Some(a), Some(b)) => Some(a + w1 * (b - a)),
                (a, b) => a.or(b),
            };
            if let Some(x) = value {
                sum.0 += w * x;
                sum.1 += w;
            }
        }
    }
    let done = |(s, w): (f64, f64)| (w > 1e-12).then(|| s / w);
    (done(sums[0]), done(sums[1]))
}

/// How the components relate to east and north.
#[derive(Debug, Clone)]
pub enum ComponentAxes {
    /// Eastward and northward already.
    EastNorth,
    /// Along the grid's i and j lines: the angle of the i axis from east (radians,
    /// counter-clockwise) at each node of the first component's grid.
    GridRelative { angle_rad: Vec<f64> },
}

/// Currents on a curvilinear grid, each component on its own points.
#[derive(Debug)]
pub struct CurvilinearCurrentField {
    time_s: Axis,
    u: StaggeredComponent,
    v: StaggeredComponent,
    axes: ComponentAxes,
    /// cos θ and sin θ at the nodes of u's grid, for grid-relative components.
    turn: Vec<(f64, f64)>,
    label: String,
    fallback_samples: AtomicU64,
    uniform_levels: Vec<f64>,
    /// u and v on the same columns: sampled together.
    shared_columns: bool,
}

impl CurvilinearCurrentField {
    pub fn new(
        time_s: Axis,
        u: StaggeredComponent,
        v: StaggeredComponent,
        axes: ComponentAxes,
    ) -> Result<Self, CurvilinearError> {
        for (name, c) in [("u values", &u), ("v values", &v)] {
            let expected = time_s.len() * c.levels.levels() * c.grid.node_count();
            if c.values.len() != expected {
                return Err(CurvilinearError::WrongLength {
                    name,
                    expected,
                    got: c.values.len(),
                });
            }
        }
        if let ComponentAxes::GridRelative { angle_rad } = &axes {
            if angle_rad.len() != u.grid.node_count() {
                return Err(CurvilinearError::WrongLength {
                    name: "angle",
                    expected: u.grid.node_count(),
                    got: angle_rad.len(),
                });
            }
        }
        // The adaptive step may stop at levels only where they are the same everywhere.
        let uniform_levels = match (&u.levels, &v.levels) {
            (LevelDepths::Uniform(a), LevelDepths::Uniform(b)) if a == b => a.clone(),
            _ => Vec::new(),
        };
        let turn = match &axes {
            ComponentAxes::EastNorth => Vec::new(),
            ComponentAxes::GridRelative { angle_rad } => {
                angle_rad.iter().map(|a| (a.cos(), a.sin())).collect()
            }
        };
        let shared_columns = u.same_columns(&v);
        Ok(Self {
            shared_columns,
            time_s,
            u,
            v,
            axes,
            turn,
            label: "curvilinear currents".into(),
            fallback_samples: AtomicU64::new(0),
            uniform_levels,
        })
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    pub fn time_axis(&self) -> &Axis {
        &self.time_s
    }

    pub fn u(&self) -> &StaggeredComponent {
        &self.u
    }

    pub fn v(&self) -> &StaggeredComponent {
        &self.v
    }

    pub fn axes(&self) -> &ComponentAxes {
        &self.axes
    }

    /// Whether u and v share their points (no staggering).
    pub fn collocated(&self) -> bool {
        Arc::ptr_eq(&self.u.grid, &self.v.grid)
    }

    /// Whether u and v share points, levels and sea, so each column is bracketed once for both.
    pub fn shared_columns(&self) -> bool {
        self.shared_columns
    }

    /// How many samples found no data around them and fell back to zero current.
    pub fn fallback_samples(&self) -> u64 {
        self.fallback_samples.load(Ordering::Relaxed)
    }

    fn time_bracket(&self, time_s: f64) -> (usize, usize, f64) {
        let b = self.time_s.bracket(time_s);
        (b.lower, b.upper, b.upper_weight)
    }

    fn zero(&self) -> Current {
        self.fallback_samples.fetch_add(1, Ordering::Relaxed);
        Current::ZERO
    }
}

impl CurrentField for CurvilinearCurrentField {
    fn current_at(&self, time_s: f64, depth_m: f64, position: GeoPoint) -> Current {
        let Some(cell_u) = self.u.grid.locate(position) else {
            return self.zero();
        };
        let cell_v = if self.collocated() {
            cell_u
        } else {
            match self.v.grid.locate(position) {
                Some(c) => c,
                None => return self.zero(),
            }
        };
        let time = self.time_bracket(time_s);
        let (u, v) = if self.shared_columns {
            sample_both(&self.u, &self.v, &cell_u, time, depth_m)
        } else {
            (
                self.u.sample(&cell_u, time, depth_m),
                self.v.sample(&cell_v, time, depth_m),
            )
        };
        let (Some(u), Some(v)) = (u, v) else {
            return self.zero();
        };
        match &self.axes {
            ComponentAxes::EastNorth => Current {
                east_mps: u,
                north_mps: v,
            },
            ComponentAxes::GridRelative { .. } => {
                // cos and sin interpolated, not the angle: no trouble where it wraps.
                let (mut c, mut s) = (0.0, 0.0);
                for (&n, &w) in cell_u.nodes.iter().zip(&cell_u.weights) {
                    c += w * self.turn[n].0;
                    s += w * self.turn[n].1;
                }
                let norm = c.hypot(s);
                let (c, s) = if norm > 1e-12 {
                    (c / norm, s / norm)
                } else {
                    (1.0, 0.0)
                };
                Current {
                    east_mps: u * c - v * s,
                    north_mps: u * s + v * c,
                }
            }
        }
    }

    fn depth_levels_m(&self) -> &[f64] {
        &self.uniform_levels
    }

    fn describe(&self) -> String {
        format!(
            "{}: {} times, u on {} × {} and v on {} × {} nodes{}",
            self.label,
            self.time_s.len(),
            self.u.grid.ny(),
            self.u.grid.nx(),
            self.v.grid.ny(),
            self.v.grid.nx(),
            if self.collocated() {
                " (the same points)"
            } else {
                " (staggered)"
            }
        )
    }
}

#[cfg(test)]
mod tests;
