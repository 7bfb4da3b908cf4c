//! Interpolation on an ocean model's own grid: a ROMS-like staggered C-grid (u and v on their
//! own points, 2-D latitude/longitude, a rotated and bent lattice), 30 terrain-following
//! levels that move with the free surface (Vtransform 2), and the grid's angle, sampled along a
//! glider's saw-tooth track; beside it the fixture file written by the Python oracle.

use criterion::{Criterion, Throughput, black_box, criterion_group, criterion_main};
use glidepath::env::CurrentField;
use glidepath::env::grid::Axis;
use glidepath::env::grid::curvilinear::{
    ComponentAxes, CurvilinearCurrentField, CurvilinearGrid, LevelDepths, RomsTransform,
    StaggeredComponent,
};
use glidepath::geo::GeoPoint;
use std::sync::Arc;

const THETA_RAD: f64 = 0.35;

/// Rho point (j, i) of a 1.5 km lattice over the Ligurian Sea, rotated and bent.
fn rho(j: f64, i: f64) -> (f64, f64) {
    let (x, y) = (0.0135 * i, 0.0135 * j);
    let (xr, yr) = (
        x * THETA_RAD.cos() - y * THETA_RAD.sin(),
        x * THETA_RAD.sin() + y * THETA_RAD.cos(),
    );
    (
        42.6 + yr + 0.01 * xr * xr,
        7.2 + xr / 43f64.to_radians().cos(),
    )
}

/// A ROMS-like field of `ny × nx` rho points, `nz` levels and `nt` times a day apart.
fn roms_like(
    ny: usize,
    nx: usize,
    nz: usize,
    nt: usize,
    t0_s: f64,
    staggered: bool,
) -> CurvilinearCurrentField {
    let s: Vec<f64> = (0..nz)
        .map(|k| (k as f64 - nz as f64 + 0.5) / nz as f64)
        .collect();
    let cs: Vec<f64> = s.iter().map(|&s| -(s * s) * 0.95 + 0.05 * s).collect();
    let component = |dj: f64, di: f64, my: usize, mx: usize, seed: f64| {
        let (mut lat, mut lon) = (Vec::new(), Vec::new());
        for j in 0..my {
            for i in 0..mx {
                let (a, o) = rho(j as f64 + dj, i as f64 + di);
                lat.push(a);
                lon.push(o);
            }
        }
        let nodes = my * mx;
        let h: Vec<f32> = (0..nodes)
            .map(|n| (80.0 + 2400.0 * ((lat[n] - 42.6) * (lon[n] - 7.2)).abs().min(1.0)) as f32)
            .collect();
        let mut rest = vec![0f32; nodes * nz];
        for n in 0..nodes {
            for k in 0..nz {
                let kk = nz - 1 - k;
                rest[n * nz + k] =
                    RomsTransform::Shchepetkin.resting_depth_m(s[kk], cs[kk], h[n] as f64, 50.0)
                        as f32;
            }
        }
        let zeta: Vec<f32> = (0..nt * nodes)
            .map(|k| (0.3 * ((k % nodes) as f64 * 0.001 + (k / nodes) as f64).sin()) as f32)
            .collect();
        let values: Vec<f32> = (0..nt * nz * nodes)
            .map(|k| (0.3 * ((k as f64) * 1e-4 + seed).sin()) as f32)
            .collect();
        let grid = Arc::new(CurvilinearGrid::new(my, mx, lat, lon).unwrap());
        let levels = LevelDepths::terrain_following(nz, rest, h, Some(zeta));
        StaggeredComponent::new(grid, levels, nt, values).unwrap()
    };
    let (u, v) = if staggered {
        (
            component(0.0, 0.5, ny, nx - 1, 0.0),
            component(0.5, 0.0, ny - 1, nx, 1.0),
        )
    } else {
        // On the rho points both: one grid, one set of levels.
        let u = component(0.0, 0.0, ny, nx, 0.0);
        let v = StaggeredComponent::new(u.grid().clone(), u.levels().clone(), nt, {
            let mut values = vec![0f32; nt * nz * ny * nx];
            for (k, x) in values.iter_mut().enumerate() {
                *x = (0.3 * ((k as f64) * 1e-4 + 1.0).sin()) as f32;
            }
            values
        })
        .unwrap();
        (u, v)
    };
    let angle = vec![THETA_RAD; u.grid().node_count()];
    CurvilinearCurrentField::new(
        Axis::regular("time", t0_s, 86_400.0, nt).unwrap(),
        u,
        v,
        ComponentAxes::GridRelative { angle_rad: angle },
    )
    .unwrap()
}

/// A glider's own access: samples 20 s apart along a 0.25 m/s saw-tooth to 700 m.
fn track(t0_s: f64, start: (f64, f64), n: usize) -> Vec<(f64, f64, GeoPoint)> {
    (0..n)
        .map(|k| {
            let f = k as f64;
            let depth = 700.0 * (1.0 - ((f / 280.0).fract() * 2.0 - 1.0).abs());
            (
                t0_s + 20.0 * f,
                depth,
                GeoPoint::new(start.0 + 0.00003 * f, start.1 + 0.00004 * f),
            )
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let t0_s = 1_709_251_200.0; // 2024-03-01
    let field = roms_like(160, 200, 30, 4, t0_s, true);
    let collocated = roms_like(160, 200, 30, 4, t0_s, false);
    assert!(collocated.shared_columns() && !field.shared_columns());
    let along = track(t0_s, rho(40.0, 60.0), 4096);
    let mut group = c.benchmark_group("curvilinear");
    group.throughput(Throughput::Elements(along.len() as u64));
    group.bench_function(
        "roms-like-160x200x30-rho-points-s-levels/along-a-glider-track",
        |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for &(t, z, p) in &along {
                    acc += collocated.current_at(t, z, p).east_mps;
                }
                black_box(acc)
            })
        },
    );
    group.bench_function(
        "roms-like-160x200x30-staggered-s-levels/along-a-glider-track",
        |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for &(t, z, p) in &along {
                    acc += field.current_at(t, z, p).east_mps;
                }
                black_box(acc)
            })
        },
    );
    // The oracle's ROMS file, read as a pilot would read it.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/ocean_models/roms_vtransform2.nc");
    let window = glidepath::env::netcdf::currents::Window {
        region: None,
        time: None,
    };
    let (file, _) =
        glidepath::env::netcdf::product::load_current_field(&[path], None, None, window).unwrap();
    let on_file = track(1_709_251_200.0, (43.0, 7.9), 4096);
    group.bench_function("roms-fixture-file/along-a-glider-track", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(t, z, p) in &on_file {
                acc += file.current_at(t, z.min(40.0), p).east_mps;
            }
            black_box(acc)
        })
    });
    group.finish();
}

criterion_group!(curvilinear, benches);
criterion_main!(curvilinear);
