//! Every real file in `../shared/data/currents` and `../shared/data/bathymetry` read through
//! glidepath's loaders, checked against values computed independently with Python netCDF4
//! 1.7.5 (libnetcdf 4.10.1) and cross-checked with h5py / scipy. Each expected value carries the
//! exact call that produced it (`path` is the file). Without the shared data the tests say so
//! and pass, except under `CI=true`, where a skip fails.

mod common;

use glidepath::env::netcdf::{bathymetry, currents};
use std::path::PathBuf;

fn data(rel: &str) -> Option<PathBuf> {
    common::shared_data_or_skip("the checks of real NetCDF files").map(|d| d.join(rel))
}

/// Expected value at a node: Some(f32 bits) or None for a masked cell.
fn check_current(rel: &str, var: &str, samples: &[([usize; 4], Option<u32>, &str)]) {
    let Some(path) = data(rel) else { return };
    let window = currents::Window {
        region: None,
        time: None,
    };
    let (field, _) = currents::load_currents(&[path], None, None, window).unwrap();
    for (idx, expected, call) in samples {
        let (u, v) = field.node(idx[0], idx[1], idx[2], idx[3]);
        let got = if var.starts_with('u') || var == "water_u" {
            u
        } else {
            v
        };
        match expected {
            Some(bits) => assert_eq!(
                got.to_bits(),
                *bits,
                "{rel} {var}{idx:?}: got {got}, expected {} from {call}",
                f32::from_bits(*bits)
            ),
            None => assert!(
                got.is_nan(),
                "{rel} {var}{idx:?}: got {got}, expected masked from {call}"
            ),
        }
    }
}

fn check_depth(rel: &str, samples: &[([usize; 2], f64, &str)]) {
    let Some(path) = data(rel) else { return };
    let (grid, _) = bathymetry::load_bathymetry(&path, None, None).unwrap();
    for (idx, elevation, call) in samples {
        let got = grid.node(idx[0], idx[1]) as f64;
        assert_eq!(
            got, -elevation,
            "{rel} {idx:?}: depth {got}, expected −({elevation}) from {call}"
        );
    }
}

#[test]
fn argo_float_uv_uo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/argo_float_uv.nc",
        "uo",
        &[
            (
                [0, 0, 0, 0],
                Some(0xbe325ccc),
                "netCDF4.Dataset(path).variables['uo'][0, 0, 0, 0]",
            ),
            (
                [2, 25, 0, 0],
                Some(0x3da30262),
                "netCDF4.Dataset(path).variables['uo'][2, 25, 0, 0]",
            ),
            (
                [4, 47, 0, 0],
                Some(0xbb8ad744),
                "netCDF4.Dataset(path).variables['uo'][4, 47, 0, 0]",
            ),
            (
                [0, 48, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 48, 0, 0]",
            ),
            (
                [4, 49, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][4, 49, 0, 0]",
            ),
        ],
    );
}

#[test]
fn argo_float_uv_vo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/argo_float_uv.nc",
        "vo",
        &[
            (
                [0, 0, 0, 0],
                Some(0x3e0fda22),
                "netCDF4.Dataset(path).variables['vo'][0, 0, 0, 0]",
            ),
            (
                [2, 25, 0, 0],
                Some(0x3d6327a0),
                "netCDF4.Dataset(path).variables['vo'][2, 25, 0, 0]",
            ),
            (
                [4, 47, 0, 0],
                Some(0x3d81be21),
                "netCDF4.Dataset(path).variables['vo'][4, 47, 0, 0]",
            ),
            (
                [0, 48, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 48, 0, 0]",
            ),
            (
                [4, 49, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][4, 49, 0, 0]",
            ),
        ],
    );
}

#[test]
fn drifter_uv_uo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/drifter_uv.nc",
        "uo",
        &[
            (
                [0, 0, 0, 0],
                Some(0xbe325ccc),
                "netCDF4.Dataset(path).variables['uo'][0, 0, 0, 0]",
            ),
            (
                [2, 0, 0, 0],
                Some(0xbe348f5a),
                "netCDF4.Dataset(path).variables['uo'][2, 0, 0, 0]",
            ),
            (
                [4, 0, 0, 0],
                Some(0xbe1fcbbf),
                "netCDF4.Dataset(path).variables['uo'][4, 0, 0, 0]",
            ),
            (
                [1, 0, 0, 0],
                Some(0xbe3ac5b5),
                "netCDF4.Dataset(path).variables['uo'][1, 0, 0, 0]",
            ),
            (
                [3, 0, 0, 0],
                Some(0xbe048061),
                "netCDF4.Dataset(path).variables['uo'][3, 0, 0, 0]",
            ),
        ],
    );
}

#[test]
fn drifter_uv_vo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/drifter_uv.nc",
        "vo",
        &[
            (
                [0, 0, 0, 0],
                Some(0x3e0fda22),
                "netCDF4.Dataset(path).variables['vo'][0, 0, 0, 0]",
            ),
            (
                [2, 0, 0, 0],
                Some(0x3e2b63f3),
                "netCDF4.Dataset(path).variables['vo'][2, 0, 0, 0]",
            ),
            (
                [4, 0, 0, 0],
                Some(0x3d87e138),
                "netCDF4.Dataset(path).variables['vo'][4, 0, 0, 0]",
            ),
            (
                [1, 0, 0, 0],
                Some(0x3e04ef09),
                "netCDF4.Dataset(path).variables['vo'][1, 0, 0, 0]",
            ),
            (
                [3, 0, 0, 0],
                Some(0x3e196f99),
                "netCDF4.Dataset(path).variables['vo'][3, 0, 0, 0]",
            ),
        ],
    );
}

#[test]
fn ship_uv_uo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/ship_uv.nc",
        "uo",
        &[
            (
                [0, 0, 0, 0],
                Some(0xbe325ccc),
                "netCDF4.Dataset(path).variables['uo'][0, 0, 0, 0]",
            ),
            (
                [2, 25, 0, 0],
                Some(0x3da30262),
                "netCDF4.Dataset(path).variables['uo'][2, 25, 0, 0]",
            ),
            (
                [4, 47, 0, 0],
                Some(0xbb8ad744),
                "netCDF4.Dataset(path).variables['uo'][4, 47, 0, 0]",
            ),
            (
                [0, 48, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 48, 0, 0]",
            ),
            (
                [4, 49, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][4, 49, 0, 0]",
            ),
        ],
    );
}

#[test]
fn ship_uv_vo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-point-4d/ship_uv.nc",
        "vo",
        &[
            (
                [0, 0, 0, 0],
                Some(0x3e0fda22),
                "netCDF4.Dataset(path).variables['vo'][0, 0, 0, 0]",
            ),
            (
                [2, 25, 0, 0],
                Some(0x3d6327a0),
                "netCDF4.Dataset(path).variables['vo'][2, 25, 0, 0]",
            ),
            (
                [4, 47, 0, 0],
                Some(0x3d81be21),
                "netCDF4.Dataset(path).variables['vo'][4, 47, 0, 0]",
            ),
            (
                [0, 48, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 48, 0, 0]",
            ),
            (
                [4, 49, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][4, 49, 0, 0]",
            ),
        ],
    );
}

#[test]
fn point_bathymetry_deptho_matches_netcdf4() {
    // Elevation (positive up) as stored (deptho is positive down: its negation is listed); glidepath holds depth, positive down.
    check_depth(
        "currents/cmems-glo-point-4d/bathymetry.nc",
        &[(
            [0, 0],
            -4933.0,
            "netCDF4.Dataset(path).variables['deptho'][0, 0]",
        )],
    );
}

#[test]
fn cmems_0083deg_p1d_uo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-surface/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_2024-01_100W-020E_10N-65N.nc",
        "uo",
        &[
            (
                [0, 0, 330, 720],
                Some(0xbe4a4f8e),
                "netCDF4.Dataset(path).variables['uo'][0, 330, 720]",
            ),
            (
                [0, 0, 0, 0],
                Some(0xbe93a3df),
                "netCDF4.Dataset(path).variables['uo'][0, 0, 0]",
            ),
            (
                [0, 0, 660, 1440],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 660, 1440]",
            ),
            (
                [0, 0, 0, 1440],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 0, 1440]",
            ),
            (
                [0, 0, 660, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 660, 0]",
            ),
            (
                [0, 0, 643, 1440],
                Some(0x3af395a4),
                "netCDF4.Dataset(path).variables['uo'][0, 643, 1440]",
            ),
            (
                [0, 0, 660, 1340],
                Some(0x3cb07fdf),
                "netCDF4.Dataset(path).variables['uo'][0, 660, 1340]",
            ),
            (
                [0, 0, 0, 172],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 0, 172]",
            ),
        ],
    );
}

#[test]
fn cmems_0083deg_p1d_vo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-surface/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_2024-01_100W-020E_10N-65N.nc",
        "vo",
        &[
            (
                [0, 0, 330, 720],
                Some(0xbecdedc1),
                "netCDF4.Dataset(path).variables['vo'][0, 330, 720]",
            ),
            (
                [0, 0, 0, 0],
                Some(0xbe461046),
                "netCDF4.Dataset(path).variables['vo'][0, 0, 0]",
            ),
            (
                [0, 0, 660, 1440],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 660, 1440]",
            ),
            (
                [0, 0, 0, 1440],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 0, 1440]",
            ),
            (
                [0, 0, 660, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 660, 0]",
            ),
            (
                [0, 0, 643, 1440],
                Some(0x3c52adb1),
                "netCDF4.Dataset(path).variables['vo'][0, 643, 1440]",
            ),
            (
                [0, 0, 660, 1340],
                Some(0x3df80c94),
                "netCDF4.Dataset(path).variables['vo'][0, 660, 1340]",
            ),
            (
                [0, 0, 0, 172],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 0, 172]",
            ),
        ],
    );
}

#[test]
fn cmems_1deg_5day_uo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-surface/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_2024-01_1deg_5day.nc",
        "uo",
        &[
            (
                [3, 0, 85, 180],
                Some(0x3e8ba1e9),
                "netCDF4.Dataset(path).variables['uo'][3, 85, 180]",
            ),
            (
                [0, 0, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 0, 0]",
            ),
            (
                [5, 0, 170, 359],
                None,
                "netCDF4.Dataset(path).variables['uo'][5, 170, 359]",
            ),
            (
                [0, 0, 0, 359],
                None,
                "netCDF4.Dataset(path).variables['uo'][0, 0, 359]",
            ),
            (
                [5, 0, 170, 0],
                None,
                "netCDF4.Dataset(path).variables['uo'][5, 170, 0]",
            ),
            (
                [5, 0, 169, 359],
                Some(0x3c587f62),
                "netCDF4.Dataset(path).variables['uo'][5, 169, 359]",
            ),
            (
                [0, 0, 3, 0],
                Some(0xbd3abf9e),
                "netCDF4.Dataset(path).variables['uo'][0, 3, 0]",
            ),
        ],
    );
}

#[test]
fn cmems_1deg_5day_vo_matches_netcdf4() {
    check_current(
        "currents/cmems-glo-surface/cmems_mod_glo_phy-cur_anfc_0.083deg_P1D-m_2024-01_1deg_5day.nc",
        "vo",
        &[
            (
                [3, 0, 85, 180],
                Some(0xb9db8bb5),
                "netCDF4.Dataset(path).variables['vo'][3, 85, 180]",
            ),
            (
                [0, 0, 0, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 0, 0]",
            ),
            (
                [5, 0, 170, 359],
                None,
                "netCDF4.Dataset(path).variables['vo'][5, 170, 359]",
            ),
            (
                [0, 0, 0, 359],
                None,
                "netCDF4.Dataset(path).variables['vo'][0, 0, 359]",
            ),
            (
                [5, 0, 170, 0],
                None,
                "netCDF4.Dataset(path).variables['vo'][5, 170, 0]",
            ),
            (
                [5, 0, 169, 359],
                Some(0xbb75d85b),
                "netCDF4.Dataset(path).variables['vo'][5, 169, 359]",
            ),
            (
                [0, 0, 3, 0],
                Some(0x3bb35952),
                "netCDF4.Dataset(path).variables['vo'][0, 3, 0]",
            ),
        ],
    );
}

#[test]
fn rtofs_gridded_current_water_u_matches_netcdf4() {
    check_current(
        "currents/rtofs-washington/gridded_current.nc",
        "water_u",
        &[
            (
                [8, 0, 26, 13],
                Some(0x3df9db24),
                "netCDF4.Dataset(path).variables['water_u'][8, 26, 13]",
            ),
            (
                [0, 0, 0, 0],
                Some(0x3e8fdf3c),
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 0]",
            ),
            (
                [16, 0, 51, 25],
                None,
                "netCDF4.Dataset(path).variables['water_u'][16, 51, 25]",
            ),
            (
                [0, 0, 0, 25],
                None,
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 25]",
            ),
            (
                [16, 0, 51, 0],
                Some(0xbea4dd30),
                "netCDF4.Dataset(path).variables['water_u'][16, 51, 0]",
            ),
            (
                [16, 0, 34, 25],
                Some(0xbd9fbe77),
                "netCDF4.Dataset(path).variables['water_u'][16, 34, 25]",
            ),
            (
                [0, 0, 0, 22],
                None,
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 22]",
            ),
        ],
    );
}

#[test]
fn rtofs_gridded_current_water_v_matches_netcdf4() {
    check_current(
        "currents/rtofs-washington/gridded_current.nc",
        "water_v",
        &[
            (
                [8, 0, 26, 13],
                Some(0x3cfdf3b7),
                "netCDF4.Dataset(path).variables['water_v'][8, 26, 13]",
            ),
            (
                [0, 0, 0, 0],
                Some(0xbe9db22e),
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 0]",
            ),
            (
                [16, 0, 51, 25],
                None,
                "netCDF4.Dataset(path).variables['water_v'][16, 51, 25]",
            ),
            (
                [0, 0, 0, 25],
                None,
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 25]",
            ),
            (
                [16, 0, 51, 0],
                Some(0x3e828f5d),
                "netCDF4.Dataset(path).variables['water_v'][16, 51, 0]",
            ),
            (
                [16, 0, 34, 25],
                Some(0x3d3c6a80),
                "netCDF4.Dataset(path).variables['water_v'][16, 34, 25]",
            ),
            (
                [0, 0, 0, 22],
                None,
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 22]",
            ),
        ],
    );
}

#[test]
fn rtofs_wa_global_water_u_matches_netcdf4() {
    check_current(
        "currents/rtofs-washington/wa_RTOFS_global.nc",
        "water_u",
        &[
            (
                [32, 0, 19, 17],
                Some(0xbe617128),
                "netCDF4.Dataset(path).variables['water_u'][32, 19, 17]",
            ),
            (
                [0, 0, 0, 0],
                Some(0xbe256aa0),
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 0]",
            ),
            (
                [63, 0, 37, 33],
                None,
                "netCDF4.Dataset(path).variables['water_u'][63, 37, 33]",
            ),
            (
                [0, 0, 0, 33],
                None,
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 33]",
            ),
            (
                [63, 0, 37, 0],
                None,
                "netCDF4.Dataset(path).variables['water_u'][63, 37, 0]",
            ),
            (
                [63, 0, 21, 33],
                Some(0xbd944faf),
                "netCDF4.Dataset(path).variables['water_u'][63, 21, 33]",
            ),
            (
                [0, 0, 0, 32],
                None,
                "netCDF4.Dataset(path).variables['water_u'][0, 0, 32]",
            ),
        ],
    );
}

#[test]
fn rtofs_wa_global_water_v_matches_netcdf4() {
    check_current(
        "currents/rtofs-washington/wa_RTOFS_global.nc",
        "water_v",
        &[
            (
                [32, 0, 19, 17],
                Some(0xbe8645c6),
                "netCDF4.Dataset(path).variables['water_v'][32, 19, 17]",
            ),
            (
                [0, 0, 0, 0],
                Some(0x3e32291c),
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 0]",
            ),
            (
                [63, 0, 37, 33],
                None,
                "netCDF4.Dataset(path).variables['water_v'][63, 37, 33]",
            ),
            (
                [0, 0, 0, 33],
                None,
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 33]",
            ),
            (
                [63, 0, 37, 0],
                None,
                "netCDF4.Dataset(path).variables['water_v'][63, 37, 0]",
            ),
            (
                [63, 0, 21, 33],
                Some(0x3df0db1c),
                "netCDF4.Dataset(path).variables['water_v'][63, 21, 33]",
            ),
            (
                [0, 0, 0, 32],
                None,
                "netCDF4.Dataset(path).variables['water_v'][0, 0, 32]",
            ),
        ],
    );
}

#[test]
fn etopo2_western_med_z_matches_netcdf4() {
    // Elevation (positive up) as stored; glidepath holds depth, positive down.
    check_depth(
        "bathymetry/etopo2-western-mediterranean.nc",
        &[
            (
                [255, 390],
                -171.0,
                "netCDF4.Dataset(path).variables['z'][255, 390]",
            ),
            ([0, 0], 16.0, "netCDF4.Dataset(path).variables['z'][0, 0]"),
            (
                [509, 779],
                104.0,
                "netCDF4.Dataset(path).variables['z'][509, 779]",
            ),
            (
                [0, 779],
                -2997.0,
                "netCDF4.Dataset(path).variables['z'][0, 779]",
            ),
            (
                [509, 0],
                -95.0,
                "netCDF4.Dataset(path).variables['z'][509, 0]",
            ),
            (
                [327, 415],
                4086.0,
                "netCDF4.Dataset(path).variables['z'][327, 415]",
            ),
            (
                [277, 8],
                -5035.0,
                "netCDF4.Dataset(path).variables['z'][277, 8]",
            ),
        ],
    );
}

#[test]
fn depth_pixel_z_matches_netcdf4() {
    // Elevation (positive up) as stored; glidepath holds depth, positive down.
    check_depth(
        "bathymetry/depth_pixel.nc",
        &[
            (
                [375, 525],
                -3127.0,
                "netCDF4.Dataset(path).variables['z'][375, 525]",
            ),
            (
                [0, 0],
                -3081.0,
                "netCDF4.Dataset(path).variables['z'][0, 0]",
            ),
            (
                [749, 1049],
                -4953.0,
                "netCDF4.Dataset(path).variables['z'][749, 1049]",
            ),
            (
                [0, 1049],
                -5173.0,
                "netCDF4.Dataset(path).variables['z'][0, 1049]",
            ),
            (
                [749, 0],
                -5077.0,
                "netCDF4.Dataset(path).variables['z'][749, 0]",
            ),
            (
                [661, 469],
                716.0,
                "netCDF4.Dataset(path).variables['z'][661, 469]",
            ),
            (
                [494, 36],
                -6585.0,
                "netCDF4.Dataset(path).variables['z'][494, 36]",
            ),
        ],
    );
}

#[test]
fn tut_bathy_z_matches_netcdf4() {
    // Elevation (positive up) as stored; glidepath holds depth, positive down.
    check_depth(
        "bathymetry/tut_bathy.nc",
        &[
            (
                [30, 36],
                -4588.0,
                "netCDF4.Dataset(path).variables['z'][30, 36]",
            ),
            (
                [0, 0],
                -4815.0,
                "netCDF4.Dataset(path).variables['z'][0, 0]",
            ),
            (
                [60, 72],
                -4547.0,
                "netCDF4.Dataset(path).variables['z'][60, 72]",
            ),
            (
                [0, 72],
                -5402.0,
                "netCDF4.Dataset(path).variables['z'][0, 72]",
            ),
            (
                [60, 0],
                -4984.0,
                "netCDF4.Dataset(path).variables['z'][60, 0]",
            ),
            (
                [0, 71],
                -5475.0,
                "netCDF4.Dataset(path).variables['z'][0, 71]",
            ),
        ],
    );
}

#[test]
fn guinea_bay_z_matches_netcdf4() {
    // Elevation (positive up) as stored; glidepath holds depth, positive down.
    check_depth(
        "bathymetry/guinea_bay.nc",
        &[
            (
                [30, 30],
                -4341.0,
                "netCDF4.Dataset(path).variables['z'][30, 30]",
            ),
            (
                [0, 0],
                -4876.0,
                "netCDF4.Dataset(path).variables['z'][0, 0]",
            ),
            (
                [60, 60],
                -100.0,
                "netCDF4.Dataset(path).variables['z'][60, 60]",
            ),
            (
                [0, 60],
                -4001.0,
                "netCDF4.Dataset(path).variables['z'][0, 60]",
            ),
            (
                [60, 0],
                -2823.0,
                "netCDF4.Dataset(path).variables['z'][60, 0]",
            ),
            (
                [11, 0],
                -4994.0,
                "netCDF4.Dataset(path).variables['z'][11, 0]",
            ),
        ],
    );
}
