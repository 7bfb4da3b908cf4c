//! The graph a planner searches: nodes (a grid over a box, or a list read from CSV), the
//! neighbourhood that joins them, and what was left out and why: nodes on land, in water too
//! shallow for the profile or inside a no-go zone, and legs that cross land or a no-go zone.
//!
//! Node ids are the caller's numbering and stay stable when nodes are left out: a grid numbers
//! its cells row by row from the north-west corner, a CSV its rows from 0, so `--start 29` is
//! the south-east corner of a 5 × 6 grid whatever the seabed does. Internally every node also
//! has a dense index (its place in [`Graph::nodes`]), which is what the algorithms use.

use super::nogo::NoGoZones;
use crate::env::Bathymetry;
use crate::geo::{GeoPoint, destination, distance_and_bearing, distance_m};
use serde::{Deserialize, Serialize};

/// A place a glider may be sent to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// The caller's id (grid cell number or CSV row), stable when other nodes are left out.
    pub id: usize,
    pub name: String,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// (row from the north, column from the west) for grid nodes.
    #[serde(skip)]
    pub cell: Option<(usize, usize)>,
}

impl Node {
    pub fn position(&self) -> GeoPoint {
        GeoPoint::new(self.lat_deg, self.lon_deg)
    }
}

/// Why a node or a leg is not in the graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum Exclusion {
    /// The seabed is at or above the sea surface.
    Land {
        seabed_depth_m: f64,
    },
    /// Water shallower than the profile needs to dive at all.
    TooShallow {
        seabed_depth_m: f64,
        needs_depth_m: f64,
    },
    NoGo {
        zone: String,
    },
}

impl std::fmt::Display for Exclusion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Exclusion::Land { seabed_depth_m } => {
                write!(f, "on land (seabed {seabed_depth_m:.0} m)")
            }
            Exclusion::TooShallow {
                seabed_depth_m,
                needs_depth_m,
            } => write!(
                f,
                "too shallow: {seabed_depth_m:.0} m of water, the profile needs {needs_depth_m:.0} m"
            ),
            Exclusion::NoGo { zone } => write!(f, "inside the no-go zone '{zone}'"),
        }
    }
}

/// A node left out of the graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExcludedNode {
    pub node: Node,
    #[serde(flatten)]
    pub why: Exclusion,
}

/// Which nodes a leg joins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Neighbourhood {
    /// Grid: north, south, east and west. CSV nodes: the 4 nearest (and whoever has them among
    /// their 4 nearest, so every leg can be flown both ways).
    Four,
    /// Grid: the 4 and the diagonals. CSV nodes: the 8 nearest (made mutual the same way).
    Eight,
    /// Every ordered pair.
    All,
}

impl std::str::FromStr for Neighbourhood {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "4" | "four" => Ok(Self::Four),
            "8" | "eight" => Ok(Self::Eight),
            "all" => Ok(Self::All),
            _ => Err(format!("neighbours '{s}': give 4, 8 or all")),
        }
    }
}

/// A rows × columns grid of nodes over a box, as `LAT_MIN,LON_MIN,LAT_MAX,LON_MAX,ROWS,COLS`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct GridSpec {
    pub lat_min_deg: f64,
    pub lon_min_deg: f64,
    pub lat_max_deg: f64,
    pub lon_max_deg: f64,
    pub rows: usize,
    pub cols: usize,
}

/// Nodes a grid may hold; more would make matrices nobody can fly or store.
pub const MAX_NODES: usize = 250_000;

impl std::str::FromStr for GridSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let usage = "give LAT_MIN,LON_MIN,LAT_MAX,LON_MAX,ROWS,COLS (degrees, then counts)";
        if parts.len() != 6 {
            return Err(format!("grid '{s}': {usage}"));
        }
        let mut v = [0.0; 4];
        for (k, p) in parts[..4].iter().enumerate() {
            v[k] = p
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("grid '{s}': '{p}' is not a number; {usage}"))?;
        }
        let count = |p: &str| {
            p.parse::<usize>()
                .map_err(|_| format!("grid '{s}': '{p}' is not a whole number; {usage}"))
        };
        let spec = GridSpec {
            lat_min_deg: v[0],
            lon_min_deg: v[1],
            lat_max_deg: v[2],
            lon_max_deg: v[3],
            rows: count(parts[4])?,
            cols: count(parts[5])?,
        };
        spec.check().map_err(|m| format!("grid '{s}': {m}"))?;
        Ok(spec)
    }
}

impl GridSpec {
    /// Refuses boxes and counts that make no grid.
    pub fn check(&self) -> Result<(), String> {
        if !(-90.0..=90.0).contains(&self.lat_min_deg)
            || !(-90.0..=90.0).contains(&self.lat_max_deg)
        {
            return Err("latitudes must be within ±90°".into());
        }
        if self.lat_min_deg.is_nan() || self.lat_max_deg <= self.lat_min_deg {
            return Err("LAT_MAX must be north of LAT_MIN".into());
        }
        if !self.lon_min_deg.is_finite() || self.lon_max_deg <= self.lon_min_deg {
            return Err("LON_MAX must be east of LON_MIN".into());
        }
        if self.lon_max_deg - self.lon_min_deg > 360.0 {
            return Err("the box is wider than the Earth".into());
        }
        if self.rows == 0 || self.cols == 0 {
            return Err("ROWS and COLS must be at least 1".into());
        }
        if self.rows.saturating_mul(self.cols) > MAX_NODES {
            return Err(format!(
                "{} × {} nodes is more than {MAX_NODES}",
                self.rows, self.cols
            ));
        }
        Ok(())
    }

    /// The nodes, row by row from the north-west corner (id = row · cols + col); a single row
    /// or column sits on the box's middle line.
    pub fn nodes(&self) -> Vec<Node> {
        let frac = |k: usize, n: usize| {
            if n == 1 {
                0.5
            } else {
                k as f64 / (n - 1) as f64
            }
        };
        let mut out = Vec::with_capacity(self.rows * self.cols);
        for r in 0..self.rows {
            let lat = self.lat_max_deg - frac(r, self.rows) * (self.lat_max_deg - self.lat_min_deg);
            for c in 0..self.cols {
                let lon =
                    self.lon_min_deg + frac(c, self.cols) * (self.lon_max_deg - self.lon_min_deg);
                let id = r * self.cols + c;
                out.push(Node {
                    id,
                    name: format!("n{id}"),
                    lat_deg: lat,
                    lon_deg: lon,
                    cell: Some((r, c)),
                });
            }
        }
        out
    }
}

/// Reads nodes from CSV `name,lat_deg,lon_deg` (a header row is recognised and skipped; ids
/// are the data rows' numbers from 0). Every error names the row and what is wrong.
pub fn nodes_from_csv(text: &str, origin: &str) -> Result<Vec<Node>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut nodes: Vec<Node> = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 1;
        let record = record.map_err(|e| format!("{origin}: row {line}: {e}"))?;
        if record.len() != 3 {
            return Err(format!(
                "{origin}: row {line}: {} fields; each row is name,lat_deg,lon_deg",
                record.len()
            ));
        }
        let (lat, lon) = (record[1].parse::<f64>(), record[2].parse::<f64>());
        if k == 0 && lat.is_err() && lon.is_err() {
            continue; // the header
        }
        let (Ok(lat), Ok(lon)) = (lat, lon) else {
            return Err(format!(
                "{origin}: row {line}: '{}','{}' is not a latitude, longitude pair in degrees",
                &record[1], &record[2]
            ));
        };
        let p = GeoPoint::new(lat, lon);
        if !p.is_valid() {
            return Err(format!(
                "{origin}: row {line}: ({lat}, {lon}) is not a position (latitude within ±90°, finite longitude)"
            ));
        }
        let name = crate::names::checked_name(&record[0], 100)
            .map_err(|e| format!("{origin}: row {line}: node name: {e}"))?;
        if nodes.iter().any(|n| n.name == name) {
            return Err(format!(
                "{origin}: row {line}: node '{name}' is given twice"
            ));
        }
        nodes.push(Node {
            id: nodes.len(),
            name,
            lat_deg: lat,
            lon_deg: p.lon_deg,
            cell: None,
        });
    }
    if nodes.is_empty() {
        return Err(format!(
            "{origin}: no nodes (each row is name,lat_deg,lon_deg)"
        ));
    }
    Ok(nodes)
}

/// What the glider needs of the water at a node and along a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthNeed {
    /// The shallowest seabed a node or leg may have, m (the profile's top turn-around plus its
    /// altimeter distance: less and it cannot even start a yo).
    pub min_depth_m: f64,
    /// Spacing of the seabed samples along a leg, m.
    pub leg_sample_m: f64,
}

impl DepthNeed {
    /// What the first navigation profile of a template plan needs, legs sampled every 500 m.
    pub fn of_template(template: &crate::mission::MissionPlan) -> DepthNeed {
        let p = &template.navigation_profiles[0];
        DepthNeed {
            min_depth_m: p.z_top_m.unwrap_or(10.0) + p.altimeter_safety_m,
            leg_sample_m: 500.0,
        }
    }
}

/// Nodes and the legs between them; legs are directed (`edges[e] = (from, to)`, dense indices).
/// Read back from JSON it has no legs (they are not written; a [`super::matrix::CostMatrix`]
/// keeps them) and its nodes no grid cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    pub nodes: Vec<Node>,
    pub excluded: Vec<ExcludedNode>,
    /// Directed legs, by dense node index.
    #[serde(skip)]
    pub edges: Vec<(usize, usize)>,
    /// Legs left out because their straight line crosses land, shallows or a no-go zone, as
    /// (from id, to id, why).
    pub excluded_legs: Vec<(usize, usize, Exclusion)>,
    pub neighbourhood: Neighbourhood,
}

impl Graph {
    /// Keeps the nodes the water allows, joins them by `neighbourhood` and drops legs that cross
    /// land, shallows or a no-go zone.
    pub fn build(
        candidates: Vec<Node>,
        neighbourhood: Neighbourhood,
        bathymetry: &dyn Bathymetry,
        need: DepthNeed,
        nogo: &NoGoZones,
    ) -> Graph {
        let mut nodes = Vec::with_capacity(candidates.len());
        let mut excluded = Vec::new();
        for node in candidates {
            match point_exclusion(node.position(), bathymetry, need.min_depth_m, nogo) {
                Some(why) => excluded.push(ExcludedNode { node, why }),
                None => nodes.push(node),
            }
        }
        let pairs = neighbour_pairs(&nodes, neighbourhood);
        let mut edges = Vec::with_capacity(pairs.len());
        let mut excluded_legs = Vec::new();
        for (a, b) in pairs {
            match leg_exclusion(&nodes[a], &nodes[b], bathymetry, need, nogo) {
                Some(why) => excluded_legs.push((nodes[a].id, nodes[b].id, why)),
                None => edges.push((a, b)),
            }
        }
        Graph {
            nodes,
            excluded,
            edges,
            excluded_legs,
            neighbourhood,
        }
    }

    /// Adds `node` joined both ways to its `k` nearest nodes (legs across land, shallows or a
    /// no-go zone left out, as in [`Graph::build`]) and returns its dense index; an error says
    /// why the place cannot be a node, or that no leg joins it.
    pub fn attach(
        &mut self,
        node: Node,
        k: usize,
        bathymetry: &dyn Bathymetry,
        need: DepthNeed,
        nogo: &NoGoZones,
    ) -> Result<usize, String> {
        let p = node.position();
        if !p.is_valid() {
            return Err(format!(
                "({}, {}) is not a position",
                node.lat_deg, node.lon_deg
            ));
        }
        if let Some(why) = point_exclusion(p, bathymetry, need.min_depth_m, nogo) {
            return Err(format!(
                "({:.5}, {:.5}) cannot be flown to: {why}",
                node.lat_deg, node.lon_deg
            ));
        }
        let mut by_distance: Vec<(f64, usize)> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (distance_m(p, n.position()), i))
            .collect();
        by_distance.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let index = self.nodes.len();
        self.nodes.push(node);
        let mut joined = 0;
        for &(_, b) in by_distance.iter().take(k) {
            match leg_exclusion(&self.nodes[index], &self.nodes[b], bathymetry, need, nogo) {
                Some(why) => {
                    let (ia, ib) = (self.nodes[index].id, self.nodes[b].id);
                    self.excluded_legs.push((ia, ib, why.clone()));
                    self.excluded_legs.push((ib, ia, why));
                }
                None => {
                    self.edges.push((index, b));
                    self.edges.push((b, index));
                    joined += 1;
                }
            }
        }
        self.edges.sort_unstable();
        if joined == 0 {
            let n = self.nodes.pop().expect("just pushed");
            return Err(format!(
                "no leg joins ({:.5}, {:.5}) to the graph: every leg to its {k} nearest nodes crosses land, shallows or a no-go zone",
                n.lat_deg, n.lon_deg
            ));
        }
        Ok(index)
    }

    /// Why the straight leg between two nodes (dense indices) may not be flown, if it may not:
    /// the same test legs of the graph pass.
    pub fn leg_blocked(
        &self,
        a: usize,
        b: usize,
        bathymetry: &dyn Bathymetry,
        need: DepthNeed,
        nogo: &NoGoZones,
    ) -> Option<Exclusion> {
        leg_exclusion(&self.nodes[a], &self.nodes[b], bathymetry, need, nogo)
    }

    /// The next free node id (after every node's, kept or left out).
    pub fn next_id(&self) -> usize {
        self.nodes
            .iter()
            .map(|n| n.id)
            .chain(self.excluded.iter().map(|x| x.node.id))
            .max()
            .map_or(0, |m| m + 1)
    }

    /// The dense index of the node with the caller's `id`.
    pub fn index_of(&self, id: usize) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }

    /// The index of the node an id names, or an error saying which ids there are and, for a
    /// left-out node, why it was left out.
    pub fn require(&self, id: usize) -> Result<usize, String> {
        if let Some(i) = self.index_of(id) {
            return Ok(i);
        }
        if let Some(x) = self.excluded.iter().find(|x| x.node.id == id) {
            return Err(format!("node {id} is not in the graph: {}", x.why));
        }
        let max = self.nodes.iter().map(|n| n.id).max().unwrap_or(0);
        Err(format!("there is no node {id} (ids run from 0 to {max})"))
    }
}

fn point_exclusion(
    p: GeoPoint,
    bathymetry: &dyn Bathymetry,
    min_depth_m: f64,
    nogo: &NoGoZones,
) -> Option<Exclusion> {
    if let Some(zone) = nogo.zone_containing((p.lat_deg, p.lon_deg)) {
        return Some(Exclusion::NoGo {
            zone: zone.to_string(),
        });
    }
    // No data is deep water, as the dive treats it.
    let depth = bathymetry.seabed_depth_m(p)?;
    if depth <= 0.0 {
        Some(Exclusion::Land {
            seabed_depth_m: depth,
        })
    } else if depth < min_depth_m {
        Some(Exclusion::TooShallow {
            seabed_depth_m: depth,
            needs_depth_m: min_depth_m,
        })
    } else {
        None
    }
}

fn leg_exclusion(
    a: &Node,
    b: &Node,
    bathymetry: &dyn Bathymetry,
    need: DepthNeed,
    nogo: &NoGoZones,
) -> Option<Exclusion> {
    let (pa, pb) = (a.position(), b.position());
    if let Some(zone) = nogo.zone_crossed((pa.lat_deg, pa.lon_deg), (pb.lat_deg, pb.lon_deg)) {
        return Some(Exclusion::NoGo {
            zone: zone.to_string(),
        });
    }
    let (d, bearing) = distance_and_bearing(pa, pb);
    let samples = (d / need.leg_sample_m.max(1.0)).ceil().min(10_000.0) as usize;
    (1..samples).find_map(|k| {
        let p = destination(pa, bearing, d * k as f64 / samples as f64);
        point_exclusion(p, bathymetry, need.min_depth_m, &NoGoZones::default())
    })
}

/// The neighbour pairs of the nodes, each given both ways, sorted by (from, to).
fn neighbour_pairs(nodes: &[Node], neighbourhood: Neighbourhood) -> Vec<(usize, usize)> {
    let n = nodes.len();
    let mut undirected: Vec<(usize, usize)> = Vec::new();
    match neighbourhood {
        Neighbourhood::All => {
            for a in 0..n {
                for b in a + 1..n {
                    undirected.push((a, b));
                }
            }
        }
        Neighbourhood::Four | Neighbourhood::Eight if nodes.iter().all(|x| x.cell.is_some()) => {
            let diagonal = neighbourhood == Neighbourhood::Eight;
            let by_cell: std::collections::HashMap<(usize, usize), usize> = nodes
                .iter()
                .enumerate()
                .map(|(i, x)| (x.cell.expect("checked"), i))
                .collect();
            for (a, node) in nodes.iter().enumerate() {
                let (r, c) = node.cell.expect("checked");
                let mut after = vec![(r, c + 1), (r + 1, c)];
                if diagonal {
                    after.push((r + 1, c + 1));
                    if c > 0 {
                        after.push((r + 1, c - 1));
                    }
                }
                for cell in after {
                    if let Some(&b) = by_cell.get(&cell) {
                        undirected.push((a.min(b), a.max(b)));
                    }
                }
            }
        }
        Neighbourhood::Four | Neighbourhood::Eight => {
            let k = if neighbourhood == Neighbourhood::Four {
                4
            } else {
                8
            };
            for a in 0..n {
                let mut by_distance: Vec<(f64, usize)> = (0..n)
                    .filter(|&b| b != a)
                    .map(|b| (distance_m(nodes[a].position(), nodes[b].position()), b))
                    .collect();
                by_distance.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                for &(_, b) in by_distance.iter().take(k) {
                    undirected.push((a.min(b), a.max(b)));
                }
            }
        }
    }
    undirected.sort_unstable();
    undirected.dedup();
    let mut directed: Vec<(usize, usize)> = undirected
        .into_iter()
        .flat_map(|(a, b)| [(a, b), (b, a)])
        .collect();
    // Sorted by (from, to): a block of rows is a contiguous run of legs.
    directed.sort_unstable();
    directed
}

#[cfg(test)]
#[path = "graph_tests.rs"]
mod tests;
