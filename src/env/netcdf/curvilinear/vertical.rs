//! A component's vertical coordinate, as the file gives it: ROMS s-levels (`s_rho`, `Cs_r`,
//! `hc`, `h`, `zeta`, `Vtransform`), each cell's own depth (NEMO `gdept`-like variables) or
//! thickness (`e3t`-like, partial bottom cells), 1-D z-levels, or none (a surface product).

use super::super::{NetcdfError, Source, attr_string, content};
use super::coords::{ComponentDims, IndexBox, half_cell, read_horizontal, read_slab, rho_dims};
use crate::env::grid::curvilinear::{LevelDepths, RomsTransform};

/// What kind of vertical coordinate a component has, for reports.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum VerticalKind {
    Surface,
    ZLevels,
    Roms(RomsTransform),
    /// Node depths per cell, from the variable named.
    CellDepths(String),
    /// Node depths from cell thicknesses, from the variable named.
    CellThicknesses(String),
}

impl VerticalKind {
    pub fn describe(&self) -> String {
        match self {
            VerticalKind::Surface => "none (surface only)".into(),
            VerticalKind::ZLevels => "z-levels".into(),
            VerticalKind::Roms(RomsTransform::Original) => {
                "ROMS s-levels, Vtransform 1 (levels move with zeta)".into()
            }
            VerticalKind::Roms(RomsTransform::Shchepetkin) => {
                "ROMS s-levels, Vtransform 2 (levels move with zeta)".into()
            }
            VerticalKind::CellDepths(v) => format!("z-levels with each cell's depth ('{v}')"),
            VerticalKind::CellThicknesses(v) => {
                format!("z-levels with partial cells, depths from the thicknesses '{v}'")
            }
        }
    }
}

/// A variable on (level, j, i) of the component, after any size-1 or time dimensions, whose
/// name or standard name says it is of `kind` (`depth` or `thickness`).
fn find_level_field(src: &Source, dims: &ComponentDims, thickness: bool) -> Option<String> {
    let level = dims.level_name()?;
    let (jd, id) = (&dims.names[dims.j], &dims.names[dims.i]);
    src.variables().ok()?.iter().find_map(|v| {
        let name = v.name();
        let d: Vec<&str> = v
            .dimensions()
            .iter()
            .filter(|d| d.size > 1)
            .map(|d| d.name.as_str())
            .collect();
        let tail = d.len() >= 3 && d[d.len() - 3..] == [level, jd.as_str(), id.as_str()];
        if !tail || d.len() > 4 {
            return None;
        }
        let standard = attr_string(v, "standard_name").unwrap_or_default();
        let matches = if thickness {
            standard == "cell_thickness" || name.starts_with("e3")
        } else {
            standard == "depth"
                || standard == "depth_below_geoid"
                || name.starts_with("gdep")
                || name.starts_with("depth")
        };
        matches.then(|| name.to_string())
    })
}

/// The kind of the component's vertical coordinate.
pub(crate) fn vertical_kind(
    src: &Source,
    dims: &ComponentDims,
) -> Result<VerticalKind, NetcdfError> {
    let Some(level) = dims.level_name() else {
        return Ok(VerticalKind::Surface);
    };
    if super::coords::is_s_level(src, level) {
        let transform = match src
            .file
            .variable("Vtransform")
            .ok()
            .map(|_| src.read_1d("Vtransform"))
        {
            Some(Ok(v)) if v.first() == Some(&2.0) => RomsTransform::Shchepetkin,
            Some(Ok(v)) if v.first() == Some(&1.0) || v.is_empty() => RomsTransform::Original,
            Some(Ok(v)) => {
                return Err(content(
                    &src.path,
                    format!(
                        "Vtransform = {:?}: glidepath knows ROMS transforms 1 and 2",
                        v.first()
                    ),
                ));
            }
            Some(Err(e)) => return Err(e),
            // Files from before Vtransform was written use the original transform.
            None => RomsTransform::Original,
        };
        return Ok(VerticalKind::Roms(transform));
    }
    if let Some(v) = find_level_field(src, dims, false) {
        return Ok(VerticalKind::CellDepths(v));
    }
    if let Some(v) = find_level_field(src, dims, true) {
        return Ok(VerticalKind::CellThicknesses(v));
    }
    Ok(VerticalKind::ZLevels)
}

/// Reads a (level, j, i) field over a box into `[node][level]`.
fn read_cells(
    src: &Source,
    var: &str,
    box_: IndexBox,
    levels: usize,
) -> Result<Vec<f32>, NetcdfError> {
    let v = src.variable(var)?;
    let ranges: Vec<(usize, usize)> = {
        let d: Vec<u64> = v.dimensions().iter().map(|d| d.size).collect();
        let n = d.len();
        (0..n)
            .map(|k| match n - k {
                1 => box_.i,
                2 => box_.j,
                3 => (0, levels - 1),
                _ => (0, 0),
            })
            .collect()
    };
    let flat = read_slab(src, var, &ranges)?;
    let nodes = box_.ny() * box_.nx();
    let mut out = vec![f32::NAN; nodes * levels];
    for k in 0..levels {
        for n in 0..nodes {
            out[n * levels + k] = flat[k * nodes + n] as f32;
        }
    }
    Ok(out)
}

/// The level depths of a component over a box and its times `t0..=t1`. Returns the depths
/// and whether the file's levels run bottom first (their values then need reversing).
pub(crate) fn read_levels(
    src: &Source,
    dims: &ComponentDims,
    kind: &VerticalKind,
    box_: IndexBox,
    times: (usize, usize),
) -> Result<(LevelDepths, bool), NetcdfError> {
    let levels = dims.levels();
    let nodes = box_.ny() * box_.nx();
    match kind {
        VerticalKind::Surface => Ok((LevelDepths::uniform(vec![0.0]), false)),
        VerticalKind::ZLevels => {
            let name = dims.level_name().unwrap_or_default();
            let (mut z, _) = super::super::read_axis(src, name, levels)?;
            let positive_up = src
                .file
                .variable(name)
                .ok()
                .and_then(|v| attr_string(v, "positive"))
                .is_some_and(|p| p.eq_ignore_ascii_case("up"));
            if positive_up || z.iter().all(|&d| d <= 0.0) && z.iter().any(|&d| d < 0.0) {
                z.iter_mut().for_each(|d| *d = -*d);
            }
            let reversed = z.len() > 1 && z[1] < z[0];
            if reversed {
                z.reverse();
            }
            Ok((LevelDepths::uniform(z), reversed))
        }
        VerticalKind::CellDepths(var) => {
            let mut d = read_cells(src, var, box_, levels)?;
            d.iter_mut().for_each(|v| *v = v.abs());
            Ok((LevelDepths::per_column(levels, d), false))
        }
        VerticalKind::CellThicknesses(var) => {
            let e3 = read_cells(src, var, box_, levels)?;
            let mut d = vec![f32::NAN; nodes * levels];
            for n in 0..nodes {
                let mut top = 0.0f64;
                for k in 0..levels {
                    let t = e3[n * levels + k] as f64;
                    if !(t.is_finite() && t > 0.0) {
                        break;
                    }
                    d[n * levels + k] = (top + 0.5 * t) as f32;
                    top += t;
                }
            }
            Ok((LevelDepths::per_column(levels, d), false))
        }
        VerticalKind::Roms(transform) => read_roms(src, dims, *transform, box_, times),
    }
}

/// A scalar or 1-D variable's values.
fn numbers(src: &Source, name: &str) -> Result<Vec<f64>, NetcdfError> {
    src.file.variable(name).map_err(|_| {
        content(
            &src.path,
            format!("ROMS s-levels need '{name}', which the file lacks"),
        )
    })?;
    src.read_1d(name)
}

/// ROMS resting depths from `s_rho`, `Cs_r`, `hc` and `h` (moved to the component's points),
/// and `zeta` over the times when the file has it.
fn read_roms(
    src: &Source,
    dims: &ComponentDims,
    transform: RomsTransform,
    box_: IndexBox,
    times: (usize, usize),
) -> Result<(LevelDepths, bool), NetcdfError> {
    let level = dims.level_name().unwrap_or_default();
    let (s_name, cs_name) = if level == "s_w" {
        ("s_w", "Cs_w")
    } else {
        ("s_rho", "Cs_r")
    };
    let s = numbers(src, s_name)?;
    let cs = numbers(src, cs_name)?;
    let hc = numbers(src, "hc")?.first().copied().unwrap_or(f64::NAN);
    if s.len() != dims.levels() || cs.len() != s.len() || !hc.is_finite() {
        return Err(content(
            &src.path,
            format!(
                "ROMS s-levels: '{s_name}' has {} values and '{cs_name}' {} for {} levels, hc = {hc}",
                s.len(),
                cs.len(),
                dims.levels()
            ),
        ));
    }
    // The component's points against the rho points: the same, or half a cell along i or j.
    let (ny, nx) = (dims.ny(), dims.nx());
    let shift = match rho_dims(src) {
        Some((rj, ri)) if ny == rj.1 && nx + 1 == ri.1 => Some(true),
        Some((rj, ri)) if ny + 1 == rj.1 && nx == ri.1 => Some(false),
        _ => None,
    };
    let on_points = |var: &str, t: usize| -> Result<Vec<f64>, NetcdfError> {
        match shift {
            Some(along_i) => half_cell(src, var, box_, along_i, t),
            None => read_horizontal(src, var, box_, t),
        }
    };
    src.file.variable("h").map_err(|_| {
        content(
            &src.path,
            "ROMS s-levels need the bathymetry 'h', which the file lacks",
        )
    })?;
    let h = on_points("h", 0)?;
    let levels = s.len();
    let nodes = box_.ny() * box_.nx();
    // Shallowest first: s = 0 is the surface.
    let reversed = levels > 1 && s[1] > s[0];
    let order: Vec<usize> = if reversed {
        (0..levels).rev().collect()
    } else {
        (0..levels).collect()
    };
    let mut resting = vec![f32::NAN; nodes * levels];
    for n in 0..nodes {
        for (k, &kk) in order.iter().enumerate() {
            resting[n * levels + k] = transform.resting_depth_m(s[kk], cs[kk], h[n], hc) as f32;
        }
    }
    let zeta = if src.file.variable("zeta").is_ok() {
        let mut z = Vec::with_capacity((times.1 - times.0 + 1) * nodes);
        for t in times.0..=times.1 {
            z.extend(
                on_points("zeta", t)?
                    .into_iter()
                    .map(|v| if v.is_finite() { v as f32 } else { 0.0 }),
            );
        }
        Some(z)
    } else {
        None
    };
    Ok((
        LevelDepths::terrain_following(
            levels,
            resting,
            h.iter().map(|&v| v as f32).collect(),
            zeta,
        ),
        reversed,
    ))
}
