//! A curvilinear horizontal grid: nodes with their own latitude and longitude (2-D coordinate
//! arrays), and finding the cell a position falls in.
//!
//! A position is located with a bin index built once: the grid's bounding box cut into about
//! as many bins as there are cells, each bin listing the cells whose corners' box overlaps it.
//! The candidate cells of the position's bin are tried with the inverse of the cell's bilinear
//! map in (longitude, latitude) degrees, which gives the position's fractional place (s, t) in
//! the cell. A field linear in latitude and longitude is therefore reproduced exactly, however
//! curved the grid. Longitudes are unwrapped cell by cell, so a cell across ±180° is one cell.
//! Cells with a missing corner position (eliminated land processors write 0 or fill) and cells
//! more than 90° of longitude wide (round a pole) are never located.

use crate::geo::{GeoPoint, wrap_lon_deg};

/// Problems building a curvilinear grid.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CurvilinearError {
    #[error("a curvilinear grid needs at least 2 × 2 nodes; this one has {ny} × {nx}")]
    TooSmall { ny: usize, nx: usize },
    #[error("'{name}' holds {got} values where the grid needs {expected}")]
    WrongLength {
        name: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("no cell of the grid has four valid corner positions")]
    NoValidCell,
}

/// Where a position falls: four node indices (`j * nx + i`) and their bilinear weights, in the
/// order (j, i), (j, i + 1), (j + 1, i), (j + 1, i + 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellWeights {
    pub nodes: [usize; 4],
    pub weights: [f64; 4],
    /// Inside a cell (`false`: beyond the grid, held at the nearest node).
    pub inside: bool,
}

/// Bins over the grid's box, each with the cells overlapping it (compressed rows).
#[derive(Debug, Clone)]
struct CellBins {
    lon0_deg: f64,
    lat0_deg: f64,
    bins_per_lon_deg: f64,
    bins_per_lat_deg: f64,
    nbx: usize,
    nby: usize,
    /// Cells of bin `b` are `cells[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    cells: Vec<u32>,
}

/// Nodes on a 2-D lattice of positions, row `j` of `nx` nodes after row `j − 1`.
#[derive(Debug, Clone)]
pub struct CurvilinearGrid {
    ny: usize,
    nx: usize,
    lat_deg: Vec<f64>,
    lon_deg: Vec<f64>,
    /// Query longitudes are moved into the turn around this one before binning.
    lon_ref_deg: f64,
    /// The longitudes in that turn, so most cells need no unwrapping.
    lon_turned_deg: Vec<f64>,
    bins: CellBins,
    /// Tells this grid's entry in a thread's last-cell hints from other grids'.
    id: usize,
}

/// Grids get distinct ids for the hints.
static NEXT_GRID_ID: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(1);

/// Slots of the last cell each thread found, by grid: a glider's next sample is almost always
/// in the same cell, or the next, so it is tried before the bins.
const HINT_SLOTS: usize = 8;

thread_local! {
    static LAST_CELL: [std::cell::Cell<(usize, CellShape)>; HINT_SLOTS] =
        const { [const { std::cell::Cell::new((0, CellShape::NONE)) }; HINT_SLOTS] };
}

/// A cell's bilinear map `P(s, t) = p00 + a·s + b·t + d·s·t` in (lon, lat), with its box: what
/// the inverse needs, kept with a thread's last cell so the next sample solves at once.
#[derive(Debug, Clone, Copy)]
struct CellShape {
    /// Node index of corner (j, i).
    node: usize,
    p00: (f64, f64),
    a: (f64, f64),
    b: (f64, f64),
    d: (f64, f64),
    /// 1/(a × b): the parallelogram's solution, Newton's first guess; 0 when degenerate.
    inv_det0: f64,
    /// The corners' box, padded a little.
    lo: (f64, f64),
    hi: (f64, f64),
}

impl CellShape {
    const NONE: CellShape = CellShape {
        node: 0,
        p00: (0.0, 0.0),
        a: (0.0, 0.0),
        b: (0.0, 0.0),
        d: (0.0, 0.0),
        inv_det0: 0.0,
        lo: (f64::INFINITY, f64::INFINITY),
        hi: (f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    fn new(node: usize, c: &[(f64, f64); 4]) -> Self {
        let (p00, p01, p10, p11) = (c[0], c[1], c[2], c[3]);
        let a = (p01.0 - p00.0, p01.1 - p00.1);
        let b = (p10.0 - p00.0, p10.1 - p00.1);
        let d = (p00.0 - p01.0 - p10.0 + p11.0, p00.1 - p01.1 - p10.1 + p11.1);
        let det0 = a.0 * b.1 - a.1 * b.0;
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in c {
            lo = (lo.0.min(p.0), lo.1.min(p.1));
            hi = (hi.0.max(p.0), hi.1.max(p.1));
        }
        let pad = 1e-9 * (1.0 + hi.0.abs());
        CellShape {
            node,
            p00,
            a,
            b,
            d,
            inv_det0: if det0.abs() > 1e-300 { 1.0 / det0 } else { 0.0 },
            lo: (lo.0 - pad, lo.1 - pad),
            hi: (hi.0 + pad, hi.1 + pad),
        }
    }

    /// The weights of `q` (longitude in the grid's reference turn, latitude) if it lies in
    /// this cell, on a grid of `nx` nodes a row. A candidate from the bins first has its
    /// corners' box tested, which spares the solve for most of them. The thread's last cell
    /// (`hint`, which nearly always holds the point) skips the box but takes only points
    /// clearly inside: a point on an edge belongs to whichever cell the bins list first, so
    /// that the weights do not depend on what the thread located before.
    #[inline(always)]
    fn weights(&self, q: (f64, f64), nx: usize, hint: bool) -> Option<CellWeights> {
        let q = if (q.0 - self.p00.0).abs() > 180.0 {
            (self.p00.0 + wrap_lon_deg(q.0 - self.p00.0), q.1)
        } else {
            q
        };
        if !hint && (q.0 < self.lo.0 || q.0 > self.hi.0 || q.1 < self.lo.1 || q.1 > self.hi.1) {
            return None;
        }
        let (s, t) = self.inverse(q)?;
        // Within 1e-9 of a cell counts as on it; the last cell needs a millionth inside it,
        // beyond any other cell's claim.
        let inset = if hint { 1e-6 } else { -1e-9 };
        if !((inset..=1.0 - inset).contains(&s) && (inset..=1.0 - inset).contains(&t)) {
            return None;
        }
        let (s, t) = (s.clamp(0.0, 1.0), t.clamp(0.0, 1.0));
        let k = self.node;
        Some(CellWeights {
            nodes: [k, k + 1, k + nx, k + nx + 1],
            weights: [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t],
            inside: true,
        })
    }

    /// (s, t) with `P(s, t) = q`, by Newton's method from the parallelogram's solution; `None`
    /// when it does not converge (a degenerate cell, or a point far outside).
    #[inline]
    fn inverse(&self, q: (f64, f64)) -> Option<(f64, f64)> {
        let (p00, a, b, d) = (self.p00, self.a, self.b, self.d);
        let (rx, ry) = (q.0 - p00.0, q.1 - p00.1);
        let (mut s, mut t) = if self.inv_det0 != 0.0 {
            (
                (rx * b.1 - ry * b.0) * self.inv_det0,
                (a.0 * ry - a.1 * rx) * self.inv_det0,
            )
        } else {
            (0.5, 0.5)
        };
        for _ in 0..12 {
            let fx = a.0 * s + b.0 * t + d.0 * s * t - rx;
            let fy = a.1 * s + b.1 * t + d.1 * s * t - ry;
            let (j11, j12) = (a.0 + d.0 * t, b.0 + d.0 * s);
            let (j21, j22) = (a.1 + d.1 * t, b.1 + d.1 * s);
            let det = j11 * j22 - j12 * j21;
            if !(1e-300..f64::INFINITY).contains(&det.abs()) {
                return None;
            }
            let inv = 1.0 / det;
            let ds = (fx * j22 - fy * j12) * inv;
            let dt = (fy * j11 - fx * j21) * inv;
            s -= ds;
            t -= dt;
            // Newton converges quadratically, with a factor of the order of |d|/|a| (under 1
            // for any cell that is not folded): after a step under 1e-4 of a cell, what is left
            // is under 1e-8 of a cell, finer than the f32 values resolve (6e-8).
            if ds.abs() < 1e-4 && dt.abs() < 1e-4 {
                return Some((s, t));
            }
            if s.abs() > 10.0 || t.abs() > 10.0 {
                return None;
            }
        }
        (s.is_finite() && t.is_finite()).then_some((s, t))
    }
}

fn finite(p: (f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.0.abs() <= 90.0
}

impl CurvilinearGrid {
    /// From node positions in degrees, `[j][i]` flattened; NaN marks a node without a position.
    pub fn new(
        ny: usize,
        nx: usize,
        lat_deg: Vec<f64>,
        lon_deg: Vec<f64>,
    ) -> Result<Self, CurvilinearError> {
        if ny < 2 || nx < 2 {
            return Err(CurvilinearError::TooSmall { ny, nx });
        }
        for (name, got) in [("latitude", lat_deg.len()), ("longitude", lon_deg.len())] {
            if got != ny * nx {
                return Err(CurvilinearError::WrongLength {
                    name,
                    expected: ny * nx,
                    got,
                });
            }
        }
        let lon_ref_deg = (0..ny * nx)
            .find(|&k| finite((lat_deg[k], lon_deg[k])))
            .map(|k| lon_deg[k])
            .ok_or(CurvilinearError::NoValidCell)?;
        let lon_turned_deg = lon_deg
            .iter()
            .map(|&l| lon_ref_deg + wrap_lon_deg(l - lon_ref_deg))
            .collect();
        let mut grid = Self {
            ny,
            nx,
            lat_deg,
            lon_deg,
            lon_ref_deg,
            lon_turned_deg,
            id: NEXT_GRID_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            bins: CellBins {
                lon0_deg: 0.0,
                lat0_deg: 0.0,
                bins_per_lon_deg: 1.0,
                bins_per_lat_deg: 1.0,
                nbx: 1,
                nby: 1,
                start: vec![0, 0],
                cells: vec![],
            },
        };
        grid.bins = grid.build_bins()?;
        Ok(grid)
    }

    pub fn ny(&self) -> usize {
        self.ny
    }

    pub fn nx(&self) -> usize {
        self.nx
    }

    pub fn node_count(&self) -> usize {
        self.ny * self.nx
    }

    /// The position of node `k` (`j * nx + i`), `None` where the file gives none.
    pub fn node(&self, k: usize) -> Option<GeoPoint> {
        finite((self.lat_deg[k], self.lon_deg[k]))
            .then(|| GeoPoint::new(self.lat_deg[k], wrap_lon_deg(self.lon_deg[k])))
    }

    /// The grid's nodes, for extents and reports.
    pub fn nodes(&self) -> impl Iterator<Item = GeoPoint> + '_ {
        (0..self.node_count()).filter_map(|k| self.node(k))
    }

    /// The corners of cell (j, i) as (lon, lat) unwrapped around its first corner, or `None`
    /// when a corner has no position or the cell is too wide to be a cell.
    fn corners(&self, j: usize, i: usize) -> Option<[(f64, f64); 4]> {
        let k = j * self.nx + i;
        let ks = [k, k + 1, k + self.nx, k + self.nx + 1];
        let first = self.lon_turned_deg[k];
        let mut out = [(0.0, 0.0); 4];
        for (o, &n) in out.iter_mut().zip(&ks) {
            let (lat, mut lon) = (self.lat_deg[n], self.lon_turned_deg[n]);
            if !finite((lat, lon)) {
                return None;
            }
            // Only a cell across the turn's seam needs unwrapping.
            if (lon - first).abs() > 180.0 {
                lon = first + wrap_lon_deg(lon - first);
            }
            *o = (lon, lat);
        }
        let (lo, hi) = out
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                (a.min(c.0), b.max(c.0))
            });
        (hi - lo <= 90.0).then_some(out)
    }

    /// A cell's first corner's longitude moved into the turn around the reference.
    fn turn(&self, lon: f64) -> f64 {
        // Nearly always there already: no remainder to take.
        if (lon - self.lon_ref_deg).abs() < 180.0 {
            lon
        } else {
            self.lon_ref_deg + wrap_lon_deg(lon - self.lon_ref_deg)
        }
    }

    fn build_bins(&self) -> Result<CellBins, CurvilinearError> {
        let (ny, nx) = (self.ny, self.nx);
        // Every valid cell's box, with its longitudes in the reference turn.
        let mut boxes: Vec<(u32, [f64; 4])> = Vec::with_capacity((ny - 1) * (nx - 1));
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let Some(c) = self.corners(j, i) else {
                    continue;
                };
                let shift = self.turn(c[0].0) - c[0].0;
                let mut b = [
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ];
                for p in c {
                    b[0] = b[0].min(p.0 + shift);
                    b[1] = b[1].max(p.0 + shift);
                    b[2] = b[2].min(p.1);
                    b[3] = b[3].max(p.1);
                }
                boxes.push(((j * (nx - 1) + i) as u32, b));
            }
        }
        if boxes.is_empty() {
            return Err(CurvilinearError::NoValidCell);
        }
        let fold = |f: fn(&[f64; 4]) -> f64, min: bool| {
            boxes.iter().map(|(_, b)| f(b)).fold(
                if min {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                },
                if min { f64::min } else { f64::max },
            )
        };
        let (lon0, lon1) = (fold(|b| b[0], true), fold(|b| b[1], false));
        let (lat0, lat1) = (fold(|b| b[2], true), fold(|b| b[3], false));
        let (wlon, wlat) = ((lon1 - lon0).max(1e-9), (lat1 - lat0).max(1e-9));
        // About one bin per cell, shaped like the box.
        let n = boxes.len() as f64;
        let nbx = ((n * wlon / wlat).sqrt().ceil() as usize).clamp(1, 4096);
        let nby = ((n / nbx as f64).ceil() as usize).clamp(1, 4096);
        let (fx, fy) = (nbx as f64 / wlon, nby as f64 / wlat);
        let bin_of = |v: f64, v0: f64, f: f64, n: usize| {
            (((v - v0) * f).floor().max(0.0) as usize).min(n - 1)
        };
        let mut counts = vec![0u32; nbx * nby + 1];
        let each = |b: &[f64; 4], mut visit: Box<dyn FnMut(usize) + '_>| {
            for by in bin_of(b[2], lat0, fy, nby)..=bin_of(b[3], lat0, fy, nby) {
                for bx in bin_of(b[0], lon0, fx, nbx)..=bin_of(b[1], lon0, fx, nbx) {
                    visit(by * nbx + bx);
                }
            }
        };
        for (_, b) in &boxes {
            each(b, Box::new(|bin| counts[bin + 1] += 1));
        }
        for k in 1..counts.len() {
            counts[k] += counts[k - 1];
        }
        let start = counts.clone();
        let mut fill = counts;
        let mut cells = vec![0u32; *start.last().unwrap_or(&0) as usize];
        for (cell, b) in &boxes {
            each(
                b,
                Box::new(|bin| {
                    cells[fill[bin] as usize] = *cell;
                    fill[bin] += 1;
                }),
            );
        }
        Ok(CellBins {
            lon0_deg: lon0,
            lat0_deg: lat0,
            bins_per_lon_deg: fx,
            bins_per_lat_deg: fy,
            nbx,
            nby,
            start,
            cells,
        })
    }

    /// The bin of a position, clamped into the bins.
    fn bin(&self, lon: f64, lat: f64) -> (usize, usize) {
        let b = &self.bins;
        let f = |v: f64, v0: f64, per: f64, n: usize| {
            let x = ((v - v0) * per).floor();
            if x.is_nan() {
                0
            } else {
                (x.max(0.0) as usize).min(n - 1)
            }
        };
        (
            f(lon, b.lon0_deg, b.bins_per_lon_deg, b.nbx),
            f(lat, b.lat0_deg, b.bins_per_lat_deg, b.nby),
        )
    }

    fn bin_cells(&self, bx: usize, by: usize) -> &[u32] {
        let b = by * self.bins.nbx + bx;
        &self.bins.cells[self.bins.start[b] as usize..self.bins.start[b + 1] as usize]
    }

    /// The cell holding the position and its weights, or the nearest node's when no cell holds
    /// it (beyond the grid, or in a hole of missing positions); `None` for a non-finite position.
    #[inline(always)]
    pub fn locate(&self, p: GeoPoint) -> Option<CellWeights> {
        if !(p.lat_deg.is_finite() && p.lon_deg.is_finite()) {
            return None;
        }
        let lon = self.turn(p.lon_deg);
        let q = (lon, p.lat_deg);
        let slot = self.id % HINT_SLOTS;
        let nx = self.nx;
        let (id, shape) = LAST_CELL.with(|hints| hints[slot].get());
        if id == self.id {
            if let Some(w) = shape.weights(q, nx, true) {
                return Some(w);
            }
        }
        let (bx, by) = self.bin(lon, p.lat_deg);
        for &cell in self.bin_cells(bx, by) {
            let Some(shape) = self.shape(cell) else {
                continue;
            };
            if let Some(w) = shape.weights(q, nx, false) {
                LAST_CELL.with(|hints| hints[slot].set((self.id, shape)));
                return Some(w);
            }
        }
        self.nearest_node(bx, by, p)
    }

    /// Cell `cell`'s bilinear map, `None` when it is not a cell (see [`Self::corners`]).
    fn shape(&self, cell: u32) -> Option<CellShape> {
        let (j, i) = (cell as usize / (self.nx - 1), cell as usize % (self.nx - 1));
        let c = self.corners(j, i)?;
        Some(CellShape::new(j * self.nx + i, &c))
    }

    /// Beyond the cells: the nearest node among those of the nearest bins that hold any.
    fn nearest_node(&self, bx: usize, by: usize, p: GeoPoint) -> Option<CellWeights> {
        let b = &self.bins;
        let cos_lat = p.lat_deg.to_radians().cos().max(0.01);
        let mut best: Option<(f64, usize)> = None;
        let mut found_at = None;
        for ring in 0..b.nbx.max(b.nby) {
            let (x0, x1) = (bx.saturating_sub(ring), (bx + ring).min(b.nbx - 1));
            let (y0, y1) = (by.saturating_sub(ring), (by + ring).min(b.nby - 1));
            for yy in y0..=y1 {
                for xx in x0..=x1 {
                    if yy != y0 && yy != y1 && xx != x0 && xx != x1 {
                        continue;
                    }
                    for &cell in self.bin_cells(xx, yy) {
                        let (j, i) = (cell as usize / (self.nx - 1), cell as usize % (self.nx - 1));
                        let k = j * self.nx + i;
                        for n in [k, k + 1, k + self.nx, k + self.nx + 1] {
                            let dl = wrap_lon_deg(self.lon_deg[n] - p.lon_deg) * cos_lat;
                            let d = dl * dl + (self.lat_deg[n] - p.lat_deg).powi(2);
                            if best.is_none_or(|(bd, _)| d < bd) {
                                best = Some((d, n));
                            }
                        }
                    }
                }
            }
            // A ring further out can hold a nearer node only by less than a bin: one more ring.
            match (best, found_at) {
                (Some(_), None) => found_at = Some(ring),
                (Some(_), Some(r)) if ring > r => break,
                _ => {}
            }
        }
        best.map(|(_, n)| CellWeights {
            nodes: [n; 4],
            weights: [1.0, 0.0, 0.0, 0.0],
            inside: false,
        })
    }

    /// The direction of the grid's i axis at each node, radians counter-clockwise from east:
    /// the orientation of a grid whose components run along its lines, from its own geometry.
    pub fn i_axis_angle_rad(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.node_count()];
        for j in 0..self.ny {
            for i in 0..self.nx {
                let (a, b) = if i + 1 < self.nx {
                    (i, i + 1)
                } else {
                    (i - 1, i)
                };
                let (ka, kb) = (j * self.nx + a, j * self.nx + b);
                let lat_mid = 0.5 * (self.lat_deg[ka] + self.lat_deg[kb]);
                let de =
                    wrap_lon_deg(self.lon_deg[kb] - self.lon_deg[ka]) * lat_mid.to_radians().cos();
                let dn = self.lat_deg[kb] - self.lat_deg[ka];
                let angle = dn.atan2(de);
                out[j * self.nx + i] = if angle.is_finite() { angle } else { 0.0 };
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
