//! The field on a small staggered C-grid with terrain-following levels and a rotated lattice:
//! a current linear in latitude, longitude, depth and time comes back exactly.

use super::*;

const THETA: f64 = 0.5;

/// The analytic current (east, north) at a place, depth and time.
fn truth(lat: f64, lon: f64, depth: f64, t: f64) -> (f64, f64) {
    (
        0.2 + 0.3 * (lon - 8.0) - 0.2 * (lat - 43.0) + 0.0004 * depth + 1e-6 * t,
        -0.1 + 0.1 * (lon - 8.0) + 0.4 * (lat - 43.0) - 0.0002 * depth - 2e-6 * t,
    )
}

/// Rho node (j, i) on a lattice rotated by θ, bent a little.
fn rho(j: f64, i: f64) -> (f64, f64) {
    let (x, y) = (0.06 * i, 0.05 * j);
    let (xr, yr) = (
        x * THETA.cos() - y * THETA.sin(),
        x * THETA.sin() + y * THETA.cos(),
    );
    (
        43.0 + yr + 0.002 * xr * xr,
        8.0 + xr / 43f64.to_radians().cos(),
    )
}

struct Built {
    field: CurvilinearCurrentField,
}

fn build(times: &[f64]) -> Built {
    build_masked(times, usize::MAX)
}

/// With every node west of column `west` (on each component's own grid) land.
fn build_masked(times: &[f64], west: usize) -> Built {
    let (ny, nx, nz) = (9, 11, 6);
    let h = |lat: f64, lon: f64| 60.0 + 400.0 * (lat - 42.8).abs() + 100.0 * (lon - 7.9).abs();
    let zeta = |lat: f64, t: f64| 0.3 * (lat - 43.0) + 1e-5 * t;
    let s: Vec<f64> = (0..nz)
        .map(|k| (k as f64 - nz as f64 + 0.5) / nz as f64)
        .collect();
    let cs: Vec<f64> = s.iter().map(|&s| -(s * s) * 0.9 + 0.1 * s).collect();
    let hc = 20.0;
    // A component on points offset (dj, di) from the rho points, of size (my, mx).
    let component = |dj: f64, di: f64, my: usize, mx: usize, along_i: bool| {
        let (mut lat, mut lon) = (Vec::new(), Vec::new());
        for j in 0..my {
            for i in 0..mx {
                let (a, o) = rho(j as f64 + dj, i as f64 + di);
                lat.push(a);
                lon.push(o);
            }
        }
        let nodes = my * mx;
        let mut rest = vec![0f32; nodes * nz];
        let mut hs = vec![0f32; nodes];
        let mut zetas = vec![0f32; times.len() * nodes];
        for n in 0..nodes {
            hs[n] = h(lat[n], lon[n]) as f32;
            // Shallowest first: s runs from the bottom up.
            for k in 0..nz {
                let kk = nz - 1 - k;
                rest[n * nz + k] =
                    RomsTransform::Shchepetkin.resting_depth_m(s[kk], cs[kk], hs[n] as f64, hc)
                        as f32;
            }
            for (it, &t) in times.iter().enumerate() {
                zetas[it * nodes + n] = zeta(lat[n], t) as f32;
            }
        }
        let levels = LevelDepths::terrain_following(nz, rest, hs, Some(zetas));
        let mut values = vec![0f32; times.len() * nz * nodes];
        for (it, &t) in times.iter().enumerate() {
            for n in 0..nodes {
                let column = levels.column_m(n, it);
                for k in 0..nz {
                    let (e, no) = truth(lat[n], lon[n], column[k], t);
                    let v = if along_i {
                        e * THETA.cos() + no * THETA.sin()
                    } else {
                        -e * THETA.sin() + no * THETA.cos()
                    };
                    values[(it * nz + k) * nodes + n] = if west != usize::MAX && n % mx < west {
                        f32::NAN
                    } else {
                        v as f32
                    };
                }
            }
        }
        let grid = Arc::new(CurvilinearGrid::new(my, mx, lat, lon).unwrap());
        StaggeredComponent::new(grid, levels, times.len(), values).unwrap()
    };
    let u = component(0.0, 0.5, ny, nx - 1, true);
    let v = component(0.5, 0.0, ny - 1, nx, false);
    let angle = vec![THETA; u.grid().node_count()];
    let field = CurvilinearCurrentField::new(
        Axis::new("time", times.to_vec()).unwrap(),
        u,
        v,
        ComponentAxes::GridRelative { angle_rad: angle },
    )
    .unwrap();
    Built { field }
}

#[test]
fn a_linear_current_comes_back_exactly_on_a_staggered_s_level_grid() {
    let b = build(&[0.0, 3600.0, 7200.0]);
    let f = &b.field;
    assert!(!f.collocated());
    let mut checked = 0;
    for (j, i) in [(2.3, 3.6), (4.5, 5.5), (6.1, 2.2), (3.0, 7.9)] {
        let (lat, lon) = rho(j, i);
        for t in [0.0, 1000.0, 5400.0] {
            // Depths inside every corner column: a tenth to half of the shallowest there.
            for depth in [8.0, 25.0] {
                let c = f.current_at(t, depth, GeoPoint::new(lat, lon));
                let (e, n) = truth(lat, lon, depth, t);
                assert!(
                    (c.east_mps - e).abs() < 2e-5 && (c.north_mps - n).abs() < 2e-5,
                    "({lat}, {lon}) {depth} m, {t} s: {c:?} vs ({e}, {n})"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 24);
    assert_eq!(f.fallback_samples(), 0);
}

#[test]
fn land_corners_are_left_out_and_land_gives_zero() {
    let b = build_masked(&[0.0], 3);
    let (lat, lon) = rho(4.0, 0.8);
    assert_eq!(
        b.field.current_at(0.0, 5.0, GeoPoint::new(lat, lon)),
        Current::ZERO
    );
    assert_eq!(b.field.fallback_samples(), 1);
    // Next to land the sea corners answer, not zero and not NaN.
    let (lat, lon) = rho(4.2, 3.2);
    let c = b.field.current_at(0.0, 5.0, GeoPoint::new(lat, lon));
    assert!(c.east_mps.is_finite() && c != Current::ZERO, "{c:?}");
}

#[test]
fn levels_that_do_not_fit_the_grid_are_refused_with_what_is_missing() {
    let grid = Arc::new(
        CurvilinearGrid::new(2, 2, vec![43.0, 43.0, 43.1, 43.1], vec![8.0, 8.1, 8.0, 8.1]).unwrap(),
    );
    let values = vec![0.1f32; 2 * 2 * 4];
    // Water depth for 3 nodes on a grid of 4.
    let levels = LevelDepths::terrain_following(2, [1.0, 5.0].repeat(4), vec![50.0; 3], None);
    let err = StaggeredComponent::new(grid.clone(), levels, 2, values.clone()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "'water depth h' holds 3 values where the grid needs 4"
    );
    // ζ for one time of two.
    let levels =
        LevelDepths::terrain_following(2, [1.0, 5.0].repeat(4), vec![50.0; 4], Some(vec![0.1; 4]));
    let err = StaggeredComponent::new(grid.clone(), levels, 2, values.clone()).unwrap_err();
    assert!(
        err.to_string()
            .contains("'free surface zeta' holds 4 values where the grid needs 8"),
        "{err}"
    );
    // Per-column depths for 3 columns.
    let levels = LevelDepths::per_column(2, [1.0, 5.0].repeat(3));
    let err = StaggeredComponent::new(grid.clone(), levels, 2, values.clone()).unwrap_err();
    assert!(
        err.to_string()
            .contains("'level depths' holds 6 values where the grid needs 8"),
        "{err}"
    );
    // What fits is taken, and samples.
    let levels =
        LevelDepths::terrain_following(2, [1.0, 5.0].repeat(4), vec![50.0; 4], Some(vec![0.1; 8]));
    assert!(StaggeredComponent::new(grid.clone(), levels, 2, values.clone()).is_ok());
    assert!(StaggeredComponent::new(grid, LevelDepths::uniform(vec![1.0, 5.0]), 2, values).is_ok());
}

#[test]
fn a_sample_does_not_depend_on_what_the_thread_sampled_before() {
    let times = [0.0, 3600.0, 7200.0];
    let field = build(&times).field;
    let other = build_masked(&times, 4).field;
    // A saw-tooth through every level across a few cells, at times between and on the
    // snapshots, and at the depths of the levels themselves.
    let mut samples = Vec::new();
    for k in 0..400 {
        let f = k as f64;
        let (lat, lon) = rho(2.0 + 0.011 * f, 2.5 + 0.013 * f);
        let depth = 140.0 * (1.0 - ((f / 37.0).fract() * 2.0 - 1.0).abs()) - 5.0;
        samples.push((f * 17.0, depth, GeoPoint::new(lat, lon)));
    }
    for (t, time_s) in times.iter().enumerate() {
        for node in [13, 14, 40] {
            let p = field.u().grid().node(node).unwrap();
            for d in field.u().column_depths_m(node, t) {
                samples.push((*time_s, d, p));
            }
        }
    }
    let bits = |c: Current| (c.east_mps.to_bits(), c.north_mps.to_bits());
    let in_order: Vec<_> = std::thread::scope(|s| {
        s.spawn(|| {
            samples
                .iter()
                .map(|&(t, d, p)| bits(field.current_at(t, d, p)))
                .collect()
        })
        .join()
        .unwrap()
    });
    // Backwards, with another field sampled in between on the same thread.
    let backwards: Vec<_> = std::thread::scope(|s| {
        s.spawn(|| {
            let mut out: Vec<_> = samples
                .iter()
                .rev()
                .map(|&(t, d, p)| {
                    other.current_at(t, d + 3.0, p);
                    bits(field.current_at(t, d, p))
                })
                .collect();
            out.reverse();
            out
        })
        .join()
        .unwrap()
    });
    // Each sample on a thread of its own, with nothing before it.
    let alone: Vec<_> = samples
        .chunks(1)
        .map(|one| {
            let (t, d, p) = one[0];
            std::thread::scope(|s| s.spawn(|| bits(field.current_at(t, d, p))).join().unwrap())
        })
        .collect();
    // 400 along the track, 6 levels of 3 columns at 3 times.
    assert_eq!((samples.len(), in_order.len()), (454, 454));
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(
            in_order[k], alone[k],
            "sample {k} {s:?}, in order and alone"
        );
        assert_eq!(
            backwards[k], alone[k],
            "sample {k} {s:?}, backwards and alone"
        );
    }
    assert!(in_order.iter().any(|&b| b != bits(Current::ZERO)));
    // No depth is sought as above the surface.
    let (t, _, p) = samples[3];
    let above = bits(field.current_at(t, -50.0, p));
    assert_eq!(bits(field.current_at(t, f64::NAN, p)), above);
    assert_ne!(bits(field.current_at(t, 60.0, p)), above);
}

#[test]
fn a_moving_surface_without_water_depth_is_refused() {
    let grid = Arc::new(
        CurvilinearGrid::new(2, 2, vec![43.0, 43.0, 43.1, 43.1], vec![8.0, 8.1, 8.0, 8.1]).unwrap(),
    );
    let levels =
        LevelDepths::terrain_following(2, [1.0, 5.0].repeat(4), Vec::new(), Some(vec![0.1; 8]));
    let err = StaggeredComponent::new(grid, levels, 2, vec![0.1f32; 16]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "'water depth h' holds 0 values where the grid needs 4"
    );
}
