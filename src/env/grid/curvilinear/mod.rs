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
mod columns;
pub mod levels;

pub use cells::{CellWeights, CurvilinearError, CurvilinearGrid};
pub use levels::{LevelBracket, LevelDepths, RomsTransform};

use super::Axis;
use crate::env::{Current, CurrentField};
use crate::geo::GeoPoint;
use columns::sample_both;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

/// Components get distinct ids for the per-thread column lines ([`columns`]).
static NEXT_COMPONENT_ID: AtomicUsize = AtomicUsize::new(1);

/// One velocity component on its own grid: values by column, NaN where masked.
#[derive(Debug, Clone)]
pub struct StaggeredComponent {
    grid: Arc<CurvilinearGrid>,
    levels: LevelDepths,
    values: Vec<f32>,
    /// Per node, how many levels from the top hold data (0 on land).
    valid_levels: Vec<u16>,
    /// Tells this component's column lines in a thread's cache from others'.
    id: usize,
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
        levels.check_fits(nodes, times)?;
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
            id: NEXT_COMPONENT_ID.fetch_add(1, Ordering::Relaxed),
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

    /// Whether `other` has this component's points, levels and sea: then one bracket per
    /// column serves both.
    fn same_columns(&self, other: &StaggeredComponent) -> bool {
        Arc::ptr_eq(&self.grid, &other.grid)
            && self.valid_levels == other.valid_levels
            && self.levels.same_as(&other.levels)
    }

    /// The values at time index `time`, `[node][level]`.
    #[inline(always)]
    fn at_time(&self, time: usize) -> &[f32] {
        let n = self.grid.node_count() * self.levels.levels();
        &self.values[time * n..(time + 1) * n]
    }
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
        let uniform_levels = match (u.levels.uniform_m(), v.levels.uniform_m()) {
            (Some(a), Some(b)) if a == b => a.to_vec(),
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
        let cells = (&cell_u, &cell_v);
        let (u, v) = sample_both(&self.u, &self.v, self.shared_columns, cells, time, depth_m);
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
                let norm2 = c * c + s * s;
                let (c, s) = if norm2 > 1e-24 {
                    let inv = 1.0 / norm2.sqrt();
                    (c * inv, s * inv)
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
