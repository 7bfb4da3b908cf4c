//! Cell location on a bent grid, across the antimeridian, beyond the grid and with holes.

use super::*;

/// A sheared, bent grid round 43 °N, 8 °E: node (j, i).
fn position(j: usize, i: usize) -> (f64, f64) {
    let (x, y) = (i as f64, j as f64);
    (
        43.0 + 0.05 * y + 0.02 * x + 0.0004 * x * x,
        8.0 + 0.07 * x - 0.03 * y + 0.0003 * y * y,
    )
}

fn grid(ny: usize, nx: usize) -> CurvilinearGrid {
    let (mut lat, mut lon) = (Vec::new(), Vec::new());
    for j in 0..ny {
        for i in 0..nx {
            let (a, o) = position(j, i);
            lat.push(a);
            lon.push(o);
        }
    }
    CurvilinearGrid::new(ny, nx, lat, lon).unwrap()
}

#[test]
fn a_field_linear_in_latitude_and_longitude_is_reproduced_in_every_cell() {
    let g = grid(15, 20);
    let f = |p: GeoPoint| 0.3 * p.lat_deg - 0.7 * p.lon_deg;
    let mut located = 0;
    for j in 0..14 {
        for i in 0..19 {
            for (s, t) in [(0.3, 0.6), (0.9, 0.05), (0.5, 0.5)] {
                // A point inside cell (j, i) by the cell's own bilinear map.
                let c = |jj, ii| position(jj, ii);
                let (a, b, cc, d) = (c(j, i), c(j, i + 1), c(j + 1, i), c(j + 1, i + 1));
                let w = [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t];
                let lat = w[0] * a.0 + w[1] * b.0 + w[2] * cc.0 + w[3] * d.0;
                let lon = w[0] * a.1 + w[1] * b.1 + w[2] * cc.1 + w[3] * d.1;
                let p = GeoPoint::new(lat, lon);
                let cw = g.locate(p).unwrap();
                assert!(cw.inside);
                let got: f64 = cw
                    .nodes
                    .iter()
                    .zip(cw.weights)
                    .map(|(&n, w)| w * f(g.node(n).unwrap()))
                    .sum();
                assert!(
                    (got - f(p)).abs() < 1e-10,
                    "cell ({j}, {i}): {got} vs {}",
                    f(p)
                );
                located += 1;
            }
        }
    }
    assert_eq!(located, 14 * 19 * 3);
}

#[test]
fn beyond_the_grid_the_nearest_node_holds() {
    let g = grid(10, 10);
    let corner = position(0, 0);
    let w = g
        .locate(GeoPoint::new(corner.0 - 0.5, corner.1 - 0.5))
        .unwrap();
    assert!(!w.inside);
    assert_eq!(w.nodes[0], 0);
    let far = position(9, 9);
    let w = g.locate(GeoPoint::new(far.0 + 0.3, far.1 + 0.4)).unwrap();
    assert_eq!(w.nodes[0], 99);
    assert!(g.locate(GeoPoint::new(f64::NAN, 8.0)).is_none());
}

#[test]
fn a_grid_across_the_antimeridian_is_one_grid() {
    let (mut lat, mut lon) = (Vec::new(), Vec::new());
    for j in 0..6 {
        for i in 0..8 {
            lat.push(-20.0 + j as f64 * 0.5 + 0.1 * i as f64);
            // 178, 178.5, ... written as −180..180 after the seam.
            lon.push(wrap_lon_deg(178.0 + i as f64 * 0.5));
        }
    }
    let g = CurvilinearGrid::new(6, 8, lat, lon).unwrap();
    let p = GeoPoint::new(-19.0 + 0.1 * 4.5, -179.75);
    let w = g.locate(p).unwrap();
    assert!(w.inside, "{w:?}");
    let got: f64 = w
        .nodes
        .iter()
        .zip(w.weights)
        .map(|(&n, w)| w * (178.0 + wrap_lon_deg(g.node(n).unwrap().lon_deg - 178.0)))
        .sum();
    assert!((got - 180.25).abs() < 1e-9, "{got}");
}

#[test]
fn nodes_without_positions_leave_their_cells_out() {
    let mut g = grid(6, 6);
    g.lat_deg[2 * 6 + 2] = f64::NAN;
    let g = CurvilinearGrid::new(6, 6, g.lat_deg, g.lon_deg).unwrap();
    // The four cells round node (2, 2) are gone; a point in one is held at a node.
    let (a, b) = (position(2, 2), position(3, 3));
    let w = g
        .locate(GeoPoint::new(0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1)))
        .unwrap();
    assert!(!w.inside);
    assert_ne!(w.nodes[0], 2 * 6 + 2);
    assert!(matches!(
        CurvilinearGrid::new(1, 5, vec![0.0; 5], vec![0.0; 5]),
        Err(CurvilinearError::TooSmall { .. })
    ));
}

#[test]
fn the_i_axis_angle_follows_the_grid() {
    // A grid whose i axis runs north-east at 45° on the local plane.
    let (mut lat, mut lon) = (Vec::new(), Vec::new());
    let c = 43f64.to_radians().cos();
    for j in 0..3 {
        for i in 0..3 {
            let (x, y) = (i as f64 - j as f64, i as f64 + j as f64);
            lat.push(43.0 + 0.01 * y);
            lon.push(8.0 + 0.01 * x / c);
        }
    }
    let g = CurvilinearGrid::new(3, 3, lat, lon).unwrap();
    for a in g.i_axis_angle_rad() {
        assert!((a - std::f64::consts::FRAC_PI_4).abs() < 2e-3, "{a}");
    }
}
