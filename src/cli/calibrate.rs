//! `calibrate`: the SeaExplorer flight model fitted to navigation and payload logs, printed.

use super::*;

pub(super) fn calibrate(
    dirs: &[PathBuf],
    edge_s: f64,
    json: bool,
    vehicle_path: Option<&Path>,
) -> Result<()> {
    use glidepath::vehicle::seaexplorer::Hydrodynamics;
    use glidepath::vehicle::seaexplorer::calibration::{
        CycleLog, Plausibility, WindowOptions, calibration_windows,
        dive_mean_modelled_horizontal_speed_mps, fit_with, fix_to_fix_speeds,
        means_by_mission_and_direction,
    };
    use glidepath::vehicle::seaexplorer::formats::{LogRate, NavRecord};
    let vehicle = load_vehicle(vehicle_path)?;
    let Hydrodynamics::SteadyGlide(configured) = vehicle.config().hydrodynamics.clone() else {
        bail!("calibration fits the steady-glide model; the vehicle configuration uses a table");
    };
    let hull = &vehicle.config().vehicle;
    let plausibility = Plausibility::for_hull(hull.hull_length_m, hull.hull_diameter_m);
    let opts = WindowOptions {
        edge_s,
        ..WindowOptions::default()
    };
    let set = glidepath::io::read_seaexplorer_logs_in(dirs)?;
    let logs = &set.logs;
    let cycle_logs: Vec<CycleLog> = logs
        .iter()
        .map(|l| CycleLog {
            mission: &l.mission,
            cycle: l.cycle,
            records: &l.records,
            ctd: &l.ctd,
        })
        .collect();
    let segments = calibration_windows(&cycle_logs, &opts);
    let cycles: Vec<(&str, u32, &[NavRecord])> = logs
        .iter()
        .map(|l| (l.mission.as_str(), l.cycle, l.records.as_slice()))
        .collect();
    let fixes = fix_to_fix_speeds(&cycles);
    let c = fit_with(&configured, &segments, &plausibility)?;
    // How well the configured coefficients match, with the fitted buoyancy terms.
    let configured_rms_percent = c.rms_error_percent_of(&configured);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "fit": c,
                "configured_rms_error_percent": configured_rms_percent,
                "fix_to_fix": fixes,
                "duplicates": set.duplicates,
                "unpaired_payloads": set.unpaired_payloads,
            }))?
        );
        return Ok(());
    }
    let raw = logs.iter().filter(|l| l.rate == LogRate::Raw).count();
    println!(
        "  {} navigation files ({} raw, {} sub; {} with CTD) from {} director{}",
        logs.len(),
        raw,
        logs.len() - raw,
        logs.iter().filter(|l| !l.ctd.is_empty()).count(),
        dirs.len(),
        if dirs.len() == 1 { "y" } else { "ies" }
    );
    for d in &set.duplicates {
        println!("  note: {d}");
    }
    for p in &set.unpaired_payloads {
        println!(
            "  note: {} has no navigation file of its cycle: not read",
            p.display()
        );
    }
    println!(
        "  {} steady-glide windows of up to {:.0} s\n",
        segments.len(),
        opts.window_s
    );
    if c.warnings.is_empty() {
        println!("  plausibility: no warnings\n");
    } else {
        for w in &c.warnings {
            println!("  WARNING: {w}");
        }
        println!();
    }
    println!(
        "  {:<10} {:<8} {:>4} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "mission", "phase", "n", "pitch", "ballast", "w log", "w model", "u model", "AoA"
    );
    println!(
        "  {:<10} {:<8} {:>4} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "", "", "", "deg", "cc", "m/s", "m/s", "m/s", "deg"
    );
    // A group the model gives no glide shows 0 for the modelled means.
    for g in means_by_mission_and_direction(&c.rows) {
        println!(
            "  {:<10} {:<8} {:>4} {:>6.1} {:>+8.0} {:>8.3} {:>8.3} {:>8.3} {:>8.2}",
            g.mission,
            g.direction.name(),
            g.windows,
            g.mean_pitch_deg,
            g.mean_ballast_cc,
            g.mean_logged_vertical_speed_mps,
            g.mean_modelled_vertical_speed_mps.unwrap_or(0.0),
            g.mean_modelled_horizontal_speed_mps.unwrap_or(0.0),
            g.mean_modelled_angle_of_attack_deg.unwrap_or(0.0)
        );
    }
    let m = &c.model;
    println!(
        "\n  fitted: C_D0 = {:.4}, lift slope = {:.3} /rad (C_D1 held at {:.3}, S = {} m², ρ = {} kg/m³)",
        m.drag_coefficient_0,
        m.lift_slope_per_rad,
        m.drag_coefficient_1_per_rad2,
        m.reference_area_m2,
        m.water_density_kg_m3
    );
    for (mission, trim) in &c.buoyancy.trims_cc {
        println!("  trim {mission}: {trim:+.1} cc");
    }
    if let Some(k) = c.buoyancy.density_cc_per_kg_m3 {
        println!("  density term: {k:.2} cc per kg/m³ of in-situ density above 1025 (CTD)");
    }
    let depth_term_name = |mission: &str| {
        if mission == "*" {
            "(missions with CTD)".to_string()
        } else {
            mission.to_string()
        }
    };
    for (mission, cz) in &c.buoyancy.depth_cc_per_m {
        println!("  depth term {}: {cz:+.3} cc/m", depth_term_name(mission));
    }
    println!(
        "  depth-rate error: rms {:.2} % ({:.4} m/s), max {:.1} % ({} iterations)",
        c.rms_error_percent, c.rms_error_mps, c.max_error_percent, c.iterations
    );
    let sup = &c.support;
    println!("\n  support (windows behind each fitted term):");
    println!("    C_D0 and lift slope: {}", sup.drag_and_lift_windows);
    for (mission, n) in &sup.trim_windows {
        println!("    trim {mission}: {n}");
    }
    if sup.density_term_fitted {
        println!(
            "    density term: {} ({} with a CTD sample of their own, {} from their mission's CTD profile)",
            sup.density_from_ctd_windows + sup.density_from_profile_windows,
            sup.density_from_ctd_windows,
            sup.density_from_profile_windows
        );
    } else {
        println!(
            "    density term: not fitted ({} of {} windows have a CTD sample)",
            sup.ctd_windows, sup.windows
        );
    }
    for (mission, n) in &sup.depth_term_windows {
        println!("    depth term {}: {n}", depth_term_name(mission));
    }
    if sup.excluded_windows > 0 {
        println!(
            "    left out: {} (no CTD sample, beyond their mission's profile)",
            sup.excluded_windows
        );
    }
    if let Ok(s) = c.untrimmed_descent(20.0, 0.2) {
        println!(
            "\n  at 20° and 0.20 m/s: AoA {:.2}°, glide {:.2}°, u {:.3} m/s, net buoyancy {:.0} cc",
            s.angle_of_attack_deg, s.glide_angle_deg, s.horizontal_speed_mps, -s.ballast_cc
        );
    }
    // Horizontal speed: the logs measure it only over ground, fix to fix (current included).
    println!("\n  speed over ground, GPS fix to fix (the through-water speed plus the current):");
    for f in &fixes {
        // A dive the model gives no glide shows 0.
        let mean_u =
            dive_mean_modelled_horizontal_speed_mps(&c.rows, &f.mission, f.cycle).unwrap_or(0.0);
        println!(
            "  {:<10} dive {:>3}: {:>6.2} km in {:>5.2} h towards {:>3.0}°: {:.3} m/s over ground; model {:.3} m/s through water in steady glide",
            f.mission,
            f.cycle,
            f.distance_m / 1e3,
            f.elapsed_s / 3600.0,
            f.bearing_deg,
            f.speed_over_ground_mps,
            mean_u
        );
    }
    println!(
        "  configured model (C_D0 = {:.4}, lift slope = {:.3}) with the fitted buoyancy terms: rms {:.2} %",
        configured.drag_coefficient_0, configured.lift_slope_per_rad, configured_rms_percent
    );
    Ok(())
}
