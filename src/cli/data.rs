//! `data inspect`, `data export-scenario` and `data fetch`: ocean data files.

use super::*;

pub(super) fn data(command: DataCommand) -> Result<()> {
    match command {
        DataCommand::Inspect { files, json } => {
            use glidepath::env::netcdf::{Inspection, inspect, product};
            let inspection = if files.len() == 1 {
                inspect(&files[0])?
            } else {
                Inspection::Currents(Box::new(product::inspect_current_files(
                    &files, None, None,
                )?))
            };
            if json {
                println!("{}", serde_json::to_string_pretty(&inspection)?);
            } else {
                print!("{}", inspection_text(&inspection));
            }
            Ok(())
        }
        DataCommand::ExportScenario { out, days } => {
            if days == 0 || days > 400 {
                bail!("--days must be 1 to 400");
            }
            let plan = scenarios::sea041();
            let scenario = scenarios::ligurian_sea_for(&plan);
            // Daily means stamped at noon, from the noon before the first day: a plan starting at
            // any hour of 2024-03-01 is covered from its first step, and `--days N` covers N days.
            let noon_before_s = scenario.epoch_s - 43_200.0;
            let field = scenario.gridded_currents_from(noon_before_s, days + 1)?;
            glidepath::env::netcdf::export::write_currents(
                &field,
                &out,
                "SYNTHETIC Ligurian Sea scenario of glidepath (not a forecast)",
            )?;
            println!("{}", out.display());
            Ok(())
        }
        DataCommand::Fetch {
            url,
            plan,
            dataset,
            protocol,
            vars,
            margin_deg,
            days,
            out,
            cache,
            sha256,
        } => {
            let save = fetch::Save { out, cache, sha256 };
            match (url, plan, dataset) {
                (Some(url), None, None) => fetch::fetch(&url, &save),
                (None, Some(plan), Some(dataset)) => subset::fetch_subset(
                    &subset::SubsetArgs {
                        plan,
                        dataset,
                        protocol,
                        vars,
                        margin_deg,
                        days,
                    },
                    &save,
                ),
                _ => bail!("give a URL, or --plan PLAN with --dataset URL"),
            }
        }
    }
}

/// The file's fill markers as a reader of the file would write them (`9.97e36`, not Rust's debug
/// form of an option).
pub(super) fn fill_text(fill_value: Option<f64>, missing_value: Option<f64>) -> String {
    let number = |v: f64| {
        if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
            format!("{v:.3e}")
        } else {
            format!("{v}")
        }
    };
    let marks: Vec<String> = [("_FillValue", fill_value), ("missing_value", missing_value)]
        .into_iter()
        .filter_map(|(name, v)| v.map(|v| format!("{name} {}", number(v))))
        .collect();
    if marks.is_empty() {
        "no _FillValue or missing_value; NaN is masked, never reaches the glider".into()
    } else {
        format!("{}: masked, never reaches the glider", marks.join(", "))
    }
}

pub(super) fn inspection_text(i: &glidepath::env::netcdf::Inspection) -> String {
    use glidepath::env::netcdf::Inspection;
    let mut rows: Vec<(String, String)> = Vec::new();
    let step = |s: Option<f64>| s.map_or("irregular".to_string(), |s| format!("{s:.5}°"));
    match i {
        Inspection::Currents(r) => {
            rows.push(("kind".into(), "currents".into()));
            rows.push(("files".into(), r.files.join(", ")));
            rows.push((
                "eastward".into(),
                format!("{} ({})", r.east.name, r.east.found_by),
            ));
            rows.push((
                "northward".into(),
                format!("{} ({})", r.north.name, r.north.found_by),
            ));
            rows.push(("dimensions".into(), r.dimensions.join(", ")));
            rows.push(("grid".into(), r.grid_type.clone()));
            rows.push(("staggering".into(), r.staggering.clone()));
            if let Some(c) = &r.coordinates {
                rows.push(("positions".into(), c.clone()));
            }
            if let Some(c) = &r.coordinate_check {
                rows.push(("positions check".into(), c.clone()));
            }
            rows.push((
                "longitude".into(),
                format!(
                    "{:.4}..{:.4} °E, {} {}, step {}{}",
                    r.extent.lon_west_deg,
                    r.extent.lon_east_deg,
                    r.lon_count,
                    if r.grid_type.starts_with("curvilinear") {
                        "columns (i)"
                    } else {
                        "values"
                    },
                    step(r.lon_step_deg),
                    if r.lon_0_360 { " (stored 0..360)" } else { "" }
                ),
            ));
            rows.push((
                "latitude".into(),
                format!(
                    "{:.4}..{:.4} °N, {} {}, step {}{}",
                    r.extent.lat_south_deg,
                    r.extent.lat_north_deg,
                    r.lat_count,
                    if r.grid_type.starts_with("curvilinear") {
                        "rows (j)"
                    } else {
                        "values"
                    },
                    step(r.lat_step_deg),
                    if r.lat_descending {
                        " (stored north to south)"
                    } else {
                        ""
                    }
                ),
            ));
            rows.push(("vertical coordinate".into(), r.vertical_coordinate.clone()));
            rows.push((
                "depth levels".into(),
                match (r.surface_only, r.level_depth_min_m, r.level_depth_max_m) {
                    (true, _, _) => "none: surface-only, applied at every depth".into(),
                    (false, Some(a), Some(b)) if !r.depth_levels_m.is_empty() => {
                        format!("{} from {a:.3} to {b:.3} m", r.depth_levels_m.len())
                    }
                    (false, Some(a), Some(b)) => format!(
                        "vary from column to column: nodes from {a:.3} to {b:.3} m over the area"
                    ),
                    _ => "none at sea".into(),
                },
            ));
            rows.push((
                "time".into(),
                format!(
                    "{} to {}, {} times, step {}",
                    r.time_start,
                    r.time_end,
                    r.time_count,
                    r.time_step_s
                        .map_or("irregular".into(), |s| format!("{s} s"))
                ),
            ));
            rows.push((
                "time units".into(),
                format!("{} ({})", r.time_units, r.calendar),
            ));
            rows.push((
                "packing".into(),
                r.packing.clone().unwrap_or_else(|| "none".into()),
            ));
            rows.push(("fill".into(), fill_text(r.fill_value, r.missing_value)));
            for n in &r.notes {
                rows.push(("note".into(), n.clone()));
            }
            rows.push((
                "simulation".into(),
                "usable: --currents with these files".into(),
            ));
        }
        Inspection::Bathymetry(r) => {
            rows.push(("kind".into(), "bathymetry".into()));
            rows.push(("file".into(), r.file.clone()));
            rows.push((
                "variable".into(),
                format!(
                    "{} ({}, {}, × {} to metres)",
                    r.variable.name,
                    r.variable.found_by,
                    match r.variable.sign {
                        glidepath::env::netcdf::bathymetry::Sign::PositiveUp =>
                            "elevation, negative below sea level",
                        glidepath::env::netcdf::bathymetry::Sign::PositiveDown =>
                            "depth, positive below sea level",
                    },
                    r.variable.to_metres
                ),
            ));
            rows.push((
                "longitude".into(),
                format!(
                    "{:.4}..{:.4} °E, {} values, step {}",
                    r.extent.lon_west_deg,
                    r.extent.lon_east_deg,
                    r.lon_count,
                    step(r.lon_step_deg)
                ),
            ));
            rows.push((
                "latitude".into(),
                format!(
                    "{:.4}..{:.4} °N, {} values, step {}",
                    r.extent.lat_south_deg,
                    r.extent.lat_north_deg,
                    r.lat_count,
                    step(r.lat_step_deg)
                ),
            ));
            rows.push(("registration".into(), r.registration.clone()));
            rows.push((
                "sea floor".into(),
                format!(
                    "{:.0} to {:.0} m deep ({} land cells, {} missing)",
                    r.depth_min_m, r.depth_max_m, r.land_cells, r.missing_cells
                ),
            ));
            rows.push((
                "packing".into(),
                r.packing.clone().unwrap_or_else(|| "none".into()),
            ));
            rows.push((
                "simulation".into(),
                "usable: --bathymetry with this file".into(),
            ));
        }
    }
    report::two_columns(&rows)
}
