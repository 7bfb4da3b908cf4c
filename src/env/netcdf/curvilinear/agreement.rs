//! Whether a grid's axes and mapping put its nodes where the file's own 2-D latitude and
//! longitude say they are: the distance, in cells, between the two, over the nodes.

use super::super::{Source, grid_mapping};
use super::coords::{self, ComponentDims, Coordinates, IndexBox};
use crate::geo::GeoPoint;

/// How far the mapped positions are from the file's, in cells of the grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Agreement {
    pub max_cells: f64,
    pub mean_cells: f64,
    pub nodes_checked: usize,
    /// What mapped the axes: "latitude/longitude axes" or the mapping's description.
    pub mapping: String,
}

/// Positions may differ by this much (cells) and still be one grid.
pub(crate) const TOLERANCE_CELLS: f64 = 0.1;

impl Agreement {
    pub fn agrees(&self) -> bool {
        self.max_cells <= TOLERANCE_CELLS
    }

    pub fn describe(&self) -> String {
        format!(
            "{} against the file's own latitude/longitude at {} nodes: {:.3} cells apart at most, {:.3} on average ({})",
            self.mapping,
            self.nodes_checked,
            self.max_cells,
            self.mean_cells,
            if self.agrees() {
                format!("agree within {TOLERANCE_CELLS} cell: the axes are used")
            } else {
                format!(
                    "more than {TOLERANCE_CELLS} cell: the file's own latitude/longitude are used as a curvilinear grid"
                )
            }
        )
    }
}

/// The check for a component with 1-D axes and 2-D positions; `None` when the axes cannot be
/// read or mapped.
pub(crate) fn check(
    src: &Source,
    var: &str,
    dims: &ComponentDims,
    coordinates: &Coordinates,
) -> Option<Agreement> {
    let x = src.read_1d(&dims.names[dims.i]).ok()?;
    let y = src.read_1d(&dims.names[dims.j]).ok()?;
    let (ny, nx) = (y.len(), x.len());
    if ny < 2 || nx < 2 {
        return None;
    }
    let whole = IndexBox {
        j: (0, ny - 1),
        i: (0, nx - 1),
    };
    let (lat, lon) = coords::read_positions(src, coordinates, whole).ok()?;
    let mapping = grid_mapping::grid_mapping(src, src.variable(var).ok()?).ok()?;
    let to_grid = |p: GeoPoint| match &mapping {
        Some(m) => m.to_grid(p),
        None => Some((p.lat_deg, p.lon_deg)),
    };
    // About 4000 nodes, spread over the grid.
    let stride = ((ny * nx) as f64 / 4000.0).sqrt().ceil().max(1.0) as usize;
    let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0usize);
    let spacing = |v: &[f64], k: usize| {
        let (a, b) = if k + 1 < v.len() {
            (k, k + 1)
        } else {
            (k - 1, k)
        };
        (v[b] - v[a]).abs()
    };
    for j in (0..ny).step_by(stride) {
        for i in (0..nx).step_by(stride) {
            let (a, o) = (lat[j * nx + i], lon[j * nx + i]);
            if !(a.is_finite() && o.is_finite()) {
                continue;
            }
            let Some((gy, gx)) = to_grid(GeoPoint::new(a, o)) else {
                continue;
            };
            let dx = if mapping.is_none() {
                crate::geo::wrap_lon_deg(gx - x[i]).abs()
            } else {
                (gx - x[i]).abs()
            };
            let cells = (dx / spacing(&x, i)).max((gy - y[j]).abs() / spacing(&y, j));
            if cells.is_finite() {
                max = max.max(cells);
                sum += cells;
                n += 1;
            }
        }
    }
    (n > 0).then(|| Agreement {
        max_cells: max,
        mean_cells: sum / n as f64,
        nodes_checked: n,
        mapping: mapping
            .as_ref()
            .map_or("latitude/longitude axes".into(), |m| m.describe()),
    })
}

/// [`check`] for a variable by name, finding its dimensions and 2-D positions.
pub(crate) fn check_variable(src: &Source, var: &str) -> Option<Agreement> {
    let dims = coords::component_dims(src, var).ok()?;
    let coordinates = coords::find_coordinates(src, var, &dims).ok()??;
    check(src, var, &dims, &coordinates)
}
