//! A component's four corner columns sampled at the glider's depth, each column's value kept
//! per thread as a line in depth.
//!
//! Between the two levels that bracket a depth, a column's value is linear in the glider's
//! depth `d`, even where the levels move with the surface: the depth sought there is
//! `(d + ζ)·h/(h + ζ)`, itself linear in `d`. A glider's next sample is nearly always in the
//! same cell and between the same levels, so each thread keeps, for the corners of its last
//! cell on each component (or pair of components sharing columns), that line at each of the
//! two bracketing times and the depths over which it holds. Most samples then cost two
//! comparisons and two multiply-adds per corner and time, not a level search and four value
//! reads.
//!
//! A line depends on the column, the times and the bracketing levels alone, never on the depth
//! that found them, and is taken from the cache only for depths where a fresh search finds the
//! same levels (see [`WeightLine`]): a sample's value does not depend on what the thread
//! sampled before.

use super::StaggeredComponent;
use super::cells::CellWeights;
use super::levels::{LevelBracket, WeightLine};
use std::cell::RefCell;

/// Components sampled on one set of columns at most (u and v on the same points).
const MAX_SHARED: usize = 2;

/// Slots of the cache, by component: the components of a few fields sampled in turn on one
/// thread keep their lines.
const SLOTS: usize = 8;

/// One corner column's value at the two times as lines in the glider's depth.
#[derive(Debug, Clone, Copy)]
struct ColumnLine {
    node: usize,
    /// The glider depths (m) over which the lines hold, `[from_m, to_m)`.
    from_m: f64,
    to_m: f64,
    /// The deeper level found: where the next search of this corner starts.
    lower: usize,
    /// Value = `offset + slope·depth`, `[component][time]`.
    offset: [[f64; 2]; MAX_SHARED],
    slope: [[f64; 2]; MAX_SHARED],
    /// Whether the component has data in this column at either time.
    wet: [bool; MAX_SHARED],
}

impl ColumnLine {
    /// Holds for no depth and no node.
    const NONE: ColumnLine = ColumnLine {
        node: usize::MAX,
        from_m: f64::INFINITY,
        to_m: f64::NEG_INFINITY,
        lower: 0,
        offset: [[0.0; 2]; MAX_SHARED],
        slope: [[0.0; 2]; MAX_SHARED],
        wet: [false; MAX_SHARED],
    };

    #[inline(always)]
    fn holds(&self, node: usize, depth_m: f64) -> bool {
        self.node == node && self.from_m <= depth_m && depth_m < self.to_m
    }
}

/// What a slot's lines are for: the component whose columns they are, the last component
/// valued on them (the same, or the other sharing its columns), and the two times.
type SlotKey = [usize; 4];

#[derive(Debug, Clone, Copy)]
struct LineSlot {
    key: SlotKey,
    lines: [ColumnLine; 4],
}

thread_local! {
    static LINES: RefCell<[LineSlot; SLOTS]> = const {
        RefCell::new(
            [LineSlot {
                key: [usize::MAX; 4],
                lines: [ColumnLine::NONE; 4],
            }; SLOTS],
        )
    };
}

/// u and v at a place and time, each on its own cell (`cell_v` is not read when they share
/// columns): `None` for a component with data at no corner. One visit to the thread's lines
/// serves both.
#[inline(always)]
pub(super) fn sample_both(
    u: &StaggeredComponent,
    v: &StaggeredComponent,
    shared_columns: bool,
    (cell_u, cell_v): (&CellWeights, &CellWeights),
    time: (usize, usize, f64),
    depth_m: f64,
) -> (Option<f64>, Option<f64>) {
    let (t0, t1, w1) = time;
    let time = (t0, if w1 == 0.0 { t0 } else { t1 }, w1);
    // A NaN depth is held at the top level and ±∞ at the ends, as a search holds them; kept
    // finite, every held line's zero slope times the depth stays zero.
    let depth_m = if depth_m.is_nan() {
        -1e7
    } else {
        depth_m.clamp(-1e7, 1e7)
    };
    LINES.with_borrow_mut(|slots| {
        if shared_columns {
            let [a, b] = sample_columns(slots, u, [u, v], cell_u, time, depth_m);
            (a, b)
        } else {
            let [a] = sample_columns(slots, u, [u], cell_u, time, depth_m);
            let [b] = sample_columns(slots, v, [v], cell_v, time, depth_m);
            (a, b)
        }
    })
}

/// `N` components on the columns of `on` (its levels and sea), with the thread's lines: the
/// corners' values at the glider's depth, blended in time, weighed by the cell's weights
/// renormalised over the corners with data.
#[inline(always)]
fn sample_columns<const N: usize>(
    slots: &mut [LineSlot; SLOTS],
    on: &StaggeredComponent,
    components: [&StaggeredComponent; N],
    cell: &CellWeights,
    (t0, t1, w1): (usize, usize, f64),
    depth_m: f64,
) -> [Option<f64>; N] {
    const { assert!(N >= 1 && N <= MAX_SHARED) };
    let key = [on.id, components[N - 1].id, t0, t1];
    let slot = &mut slots[on.id % SLOTS];
    // Written out: an array comparison here is a call to memcmp.
    if slot.key[0] != key[0]
        || slot.key[1] != key[1]
        || slot.key[2] != key[2]
        || slot.key[3] != key[3]
    {
        slot.key = key;
        for line in &mut slot.lines {
            line.node = usize::MAX;
        }
    }
    let (mut sum, mut weight) = ([0.0; N], [0.0; N]);
    for corner in 0..4 {
        let (node, w) = (cell.nodes[corner], cell.weights[corner]);
        if w == 0.0 {
            continue;
        }
        let line = &mut slot.lines[corner];
        if !line.holds(node, depth_m) {
            *line = column_line(on, components, node, (t0, t1), depth_m, line.lower);
        }
        for c in 0..N {
            if line.wet[c] {
                let [o0, o1] = line.offset[c];
                let [s0, s1] = line.slope[c];
                let (x0, x1) = (o0 + s0 * depth_m, o1 + s1 * depth_m);
                sum[c] += w * (x0 + w1 * (x1 - x0));
                weight[c] += w;
            }
        }
    }
    let mut out = [None; N];
    for c in 0..N {
        out[c] = (weight[c] > 1e-12).then(|| sum[c] / weight[c]);
    }
    out
}

/// The lines of the column of `node` at the times `(t0, t1)` (the same index twice when the
/// sample falls on one time) between the levels that bracket `depth_m`, searched from `hint`.
#[cold]
fn column_line<const N: usize>(
    on: &StaggeredComponent,
    components: [&StaggeredComponent; N],
    node: usize,
    (t0, t1): (usize, usize),
    depth_m: f64,
    hint: usize,
) -> ColumnLine {
    let mut line = ColumnLine {
        node,
        from_m: f64::NEG_INFINITY,
        to_m: f64::INFINITY,
        lower: hint,
        ..ColumnLine::NONE
    };
    let valid = on.valid_levels[node] as usize;
    if valid == 0 {
        return line;
    }
    let column = on.levels.column_at(node, valid, (t0, t1));
    let b0 = column.bracket(0, depth_m, hint);
    let b1 = if t1 != t0 {
        column.bracket(1, depth_m, b0.lower)
    } else {
        b0
    };
    let brackets = [b0, b1];
    let weights = [column.weight_line(0, &b0), column.weight_line(1, &b1)];
    line.lower = b1.lower;
    line.from_m = weights[0].from_m.max(weights[1].from_m);
    line.to_m = weights[0].to_m.min(weights[1].to_m);
    let start = node * on.levels.levels();
    for (c, component) in components.iter().enumerate() {
        let mut at_time = [None; 2];
        for (k, t) in [t0, t1].into_iter().enumerate() {
            let values = component.at_time(t).get(start..).unwrap_or(&[]);
            at_time[k] = value_line(values, &brackets[k], &weights[k]);
        }
        // A time without data in the column gives way to the other, as one level without
        // data gives way to the other in a pair.
        let (first, second) = match at_time {
            [Some(a), Some(b)] => (a, b),
            [Some(a), None] | [None, Some(a)] => (a, a),
            [None, None] => continue,
        };
        line.offset[c] = [first.0, second.0];
        line.slope[c] = [first.1, second.1];
        line.wet[c] = true;
    }
    line
}

/// A column's value between the levels of `b` as `(offset, slope)` in the glider's depth: the
/// pair linear between its levels, or the one of them with data; `None` when neither has.
fn value_line(column: &[f32], b: &LevelBracket, w: &WeightLine) -> Option<(f64, f64)> {
    let value = |k: usize| column.get(k).map_or(f64::NAN, |&v| v as f64);
    let (upper, lower) = (value(b.upper), value(b.lower));
    match (upper.is_nan(), lower.is_nan()) {
        (false, false) => {
            let gap = lower - upper;
            Some((upper + gap * w.offset, gap * w.slope))
        }
        (false, true) => Some((upper, 0.0)),
        (true, false) => Some((lower, 0.0)),
        (true, true) => None,
    }
}
