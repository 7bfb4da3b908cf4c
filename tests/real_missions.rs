//! The internal model on real SeaExplorer missions (`../shared/data/seaexplorer`, or
//! `$GLIDEPATH_SHARED_DATA/seaexplorer`): every navigation and payload file read as the glider
//! sent it, fed to the model file by file, and every forecast checked against what the glider
//! really did next. Without the data the tests say so and pass (and fail under `CI=true`).
//!
//! The plans are what the pilot would have had (`common::real`): the glider's logged profile
//! towards waypoints where its logs show it turned and where its mission ended.
//! `tests/service/real_replay.rs` replays the same files through the running service.

mod common;

use common::real::{CycleFiles, RealMission, Truth, sea035, sea046};
use glidepath::env::Current;
use glidepath::env::analytic::{DeepOcean, UniformCurrent};
use glidepath::geo::{GeoPoint, distance_m};
use glidepath::mission::ResolvedPlan;
use glidepath::supervision::{EnergyReading, Fix, Forecast, ForecastInputs, ModelState, forecast};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::seaexplorer::telemetry::navigation_cycle;
use glidepath::vehicle::{Phase, Vehicle};

/// One forecast and how it fared.
struct Scored {
    file: u32,
    surfacings: usize,
    forecast: Forecast,
    /// The model the forecast was made from.
    model: ModelState,
    /// End error, s, and the real time remaining from the forecast's start.
    end_error_s: f64,
    remaining_s: f64,
    /// Next arrival at the surface, s late (+) or early (−).
    next_arrival_error_s: Option<f64>,
    /// Next surfacing against the next real fix, m.
    next_position_error_m: Option<f64>,
    /// The next dive's underwater time and vertical speeds, relative errors.
    yo_error: Option<f64>,
    descent_speed_error: Option<f64>,
    ascent_speed_error: Option<f64>,
}

/// Feeds the files to the model as the service does (fix, surfacing, dive, CTD) and scores
/// every forecast. `real_end` is the real arrival at the surface of the dive that ended the
/// plan.
fn replay(
    plan: &ResolvedPlan,
    vehicle: &SeaExplorer,
    files: &[CycleFiles],
    truth: &Truth,
    real_end: f64,
) -> Vec<Scored> {
    let still = UniformCurrent(Current::ZERO);
    let inputs = ForecastInputs {
        plan,
        vehicle,
        currents: &still,
        bathymetry: &DeepOcean,
    };
    let mut model = ModelState::default();
    model.assimilate(plan, &Fix::launch(plan));
    model = forecast(&inputs, &model).unwrap().model;
    let pack = vehicle.battery_pack(&plan.battery_pack).unwrap().clone();
    let mut out = Vec::new();
    for f in files {
        let densities: Vec<(f64, f64)> = f
            .densities
            .iter()
            .map(|d| (d.time_s, d.density_kg_m3))
            .collect();
        let c = navigation_cycle(&f.nav, f.cycle, &densities, vehicle);
        let Some(fix) = c.fix else { continue };
        let battery = c
            .voltage_v
            .and_then(|v| pack.charge_from_voltage(v))
            .map(|r| EnergyReading::from_charge(r.percent, r.sigma_percent, plan.battery_energy_j));
        model.assimilate(
            plan,
            &Fix {
                time_s: fix.time_s,
                position: fix.position,
                battery,
                dive: f.cycle.saturating_sub(1),
                segment: None,
                dead_reckoned: c.dead_reckoned_before_fix,
                glider_current: None,
                heading_deg: None,
            },
        );
        let learned = model.learned();
        learned.add_surfacing(c.surface_time_s, c.surface_ballast_cc);
        learned.add_densities(&f.densities);
        if let Some(d) = c.dive.clone() {
            model.record_dive(d);
        }
        let fc = forecast(&inputs, &model).unwrap();
        let model_before = std::mem::replace(&mut model, fc.model.clone());
        let start = fc.from.time_s;
        let next_dive = fc.from.dive + 1;
        let next = fc.track.get(1);
        let real_next = truth.file(next_dive).and_then(|(_, c, _)| c.dive.as_ref());
        let relative = |model: Option<f64>, real: Option<f64>| match (model, real) {
            (Some(m), Some(r)) if r > 0.0 => Some((m - r) / r),
            _ => None,
        };
        let real_underwater = real_next
            .zip(truth.arrival_after(next_dive))
            .map(|(d, a)| a - d.start_s);
        let logged_speed = |phase: Phase| {
            real_next.and_then(|d| {
                let p: Vec<_> = d.phases.iter().filter(|p| p.phase == phase).collect();
                let (dz, dt) = p.iter().fold((0.0, 0.0), |(z, t), p| {
                    (z + p.depth_change_m.abs(), t + p.duration_s)
                });
                (dt > 0.0).then(|| dz / dt)
            })
        };
        out.push(Scored {
            file: f.cycle,
            surfacings: out.len() + 1,
            end_error_s: fc.track.last().unwrap()[0] - real_end,
            remaining_s: real_end - start,
            next_arrival_error_s: next
                .zip(truth.arrival_after(next_dive))
                .map(|(n, r)| n[0] - r),
            next_position_error_m: next
                .zip(truth.fix_after(next_dive))
                .map(|(n, p)| distance_m(GeoPoint::new(n[1], n[2]), p)),
            yo_error: relative(fc.next_dive.map(|d| d.underwater_s), real_underwater),
            descent_speed_error: relative(
                fc.next_dive.and_then(|d| d.descent_mps),
                logged_speed(Phase::Descent),
            ),
            ascent_speed_error: relative(
                fc.next_dive.and_then(|d| d.ascent_mps),
                logged_speed(Phase::Ascent),
            ),
            forecast: fc,
            model: model_before,
        });
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    glidepath::stats::median(&mut v)
}

/// The table the README shows: the forecast's errors against the surfacings received.
fn print_table(mission: &str, scored: &[Scored]) {
    eprintln!("\n{mission}");
    eprintln!(
        "| surfacings | file | end error | of remaining | next arrival | next position | next yo | factor |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for s in scored {
        let f = &s.forecast;
        // A fix long after the real end is the glider drifting for recovery: the plan was
        // already complete, so there is no end to forecast.
        let after_end = s.remaining_s < -600.0;
        eprintln!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} ± {:.2} |",
            s.surfacings,
            s.file,
            if after_end {
                "–".to_string()
            } else {
                format!("{:+.0} min", s.end_error_s / 60.0)
            },
            if s.remaining_s > 600.0 {
                format!("{:+.1} %", 100.0 * s.end_error_s / s.remaining_s)
            } else if after_end {
                "(after the end)".into()
            } else {
                "(at the end)".into()
            },
            s.next_arrival_error_s
                .map_or("–".into(), |e| format!("{:+.0} s", e)),
            s.next_position_error_m
                .map_or("–".into(), |e| format!("{:.2} km", e / 1000.0)),
            s.yo_error
                .map_or("–".into(), |e| format!("{:+.1} %", 100.0 * e)),
            f.energy_factor,
            f.energy_factor_sigma.unwrap_or(0.0),
        );
    }
}

/// The targets every real replay is held to.
fn check_common(mission: &str, scored: &[Scored]) {
    let mut sigma = f64::INFINITY;
    for s in scored {
        let f = &s.forecast;
        assert!(
            (0.5..=2.0).contains(&f.energy_factor),
            "{mission} file {}: consumption factor {}",
            s.file,
            f.energy_factor
        );
        let sg = f.energy_factor_sigma.unwrap();
        assert!(sg <= sigma + 1e-12, "{mission} file {}: sigma grew", s.file);
        sigma = sg;
        assert!(
            f.end.plan_complete,
            "{mission} file {}: the forecast stops with `{}`, which the real glider did not meet",
            s.file, f.end.stop_reason
        );
        assert!(
            f.warnings
                .iter()
                .all(|w| !matches!(w.code.as_str(), "waypoint_unreachable" | "battery_empty")),
            "{mission} file {}: {:?}",
            s.file,
            f.warnings
        );
    }
}

/// A mission replayed, and its forecasts scored.
fn replayed(m: &RealMission, vehicle: &SeaExplorer) -> Vec<Scored> {
    let resolved = m.plan.validate(vehicle, "replay").unwrap();
    let scored = replay(&resolved, vehicle, &m.files, &m.truth, m.real_end_s);
    print_table(m.name, &scored);
    scored
}

#[test]
fn sea035_mission_12_forecasts_hold() {
    let vehicle = SeaExplorer::default_config();
    let Some(m) = sea035(&vehicle) else { return };
    let scored = replayed(&m, &vehicle);
    check_common("SEA035", &scored);
    // From the 10th surfacing on: the end within 3 % of the remaining time (median), never
    // worse than 15 % or an hour.
    let late: Vec<&Scored> = scored
        .iter()
        .filter(|s| s.surfacings >= 10 && s.remaining_s > 600.0)
        .collect();
    assert!(late.len() >= 2, "{} late forecasts", late.len());
    let rel: Vec<f64> = late
        .iter()
        .map(|s| (s.end_error_s / s.remaining_s).abs())
        .collect();
    assert!(median(rel.clone()) <= 0.03, "median end error {rel:?}");
    for s in &late {
        assert!(
            s.end_error_s.abs() <= (0.15 * s.remaining_s).max(3600.0),
            "file {}: end {:+.0} s of {:.0} s",
            s.file,
            s.end_error_s,
            s.remaining_s
        );
    }
    // With the trim and glides learned from five dives on: the yo within 2 %, the vertical
    // speeds within 5 % (medians over the dives that followed).
    let learned: Vec<&Scored> = scored.iter().filter(|s| s.surfacings >= 5).collect();
    let yo: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.yo_error)
        .map(f64::abs)
        .collect();
    let down: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.descent_speed_error)
        .map(f64::abs)
        .collect();
    let up: Vec<f64> = learned
        .iter()
        .filter_map(|s| s.ascent_speed_error)
        .map(f64::abs)
        .collect();
    eprintln!("yo errors {yo:?}\ndescent {down:?}\nascent {up:?}");
    assert!(yo.len() >= 5 && median(yo.clone()) <= 0.02, "{yo:?}");
    assert!(median(down.clone()) <= 0.05 && median(up.clone()) <= 0.05);
    // The trim it learned is the one the calibration of this glider's logs found (+144 cc).
    let fit = scored.last().unwrap().forecast.buoyancy.unwrap();
    assert!(
        (110.0..180.0).contains(&fit.terms.trim_cc),
        "{:?}",
        fit.terms
    );
}

#[test]
fn sea046_mission_45_forecasts_hold() {
    let vehicle = SeaExplorer::default_config();
    let Some(m) = sea046(&vehicle) else { return };
    let scored = replayed(&m, &vehicle);
    assert_eq!(scored.len(), 4, "four files carry a fix");
    check_common("SEA046", &scored);
    // Shallow yos: the next arrival within 5 % of the 45-minute cycle once a dive is logged.
    for s in scored.iter().skip(1) {
        if let Some(e) = s.next_arrival_error_s {
            assert!(
                e.abs() < 0.05 * 2700.0,
                "file {}: next arrival {e:+.0} s",
                s.file
            );
        }
    }
}

/// The ensemble at every surfacing of a real mission against what really happened: how often
/// the real end of the plan (and the battery the glider reported there) fell inside P10–P90.
fn ensemble_coverage(m: &RealMission, vehicle: &SeaExplorer) -> (usize, usize, usize, usize) {
    use glidepath::supervision::ensemble::{EnsembleConfig, EnsembleInputs, ensemble_forecast};
    let resolved = m.plan.validate(vehicle, "replay").unwrap();
    let scored = replay(&resolved, vehicle, &m.files, &m.truth, m.real_end_s);
    let pack = vehicle
        .battery_pack(&resolved.battery_pack)
        .unwrap()
        .clone();
    // The battery at the end: the charge the glider's voltage gave in the file after the plan
    // ended.
    let end_dive = m
        .truth
        .cycles
        .iter()
        .find(|(c, _, a)| *a == Some(m.real_end_s) && *c > 0)
        .map(|(c, _, _)| *c)
        .unwrap();
    let real_battery = m
        .truth
        .file(end_dive)
        .and_then(|(_, c, _)| c.voltage_v)
        .and_then(|v| pack.charge_from_voltage(v))
        .map(|r| r.percent);
    let still = UniformCurrent(Current::ZERO);
    let (mut ends, mut ends_in, mut batteries, mut batteries_in) = (0, 0, 0, 0);
    for s in scored.iter().filter(|s| s.remaining_s > 600.0) {
        let inputs = EnsembleInputs {
            forecast: ForecastInputs {
                plan: &resolved,
                vehicle,
                currents: &still,
                bathymetry: &DeepOcean,
            },
            other_currents: &[],
            density: None,
            recovery: &[],
        };
        let config = EnsembleConfig {
            members: 200,
            ..EnsembleConfig::default()
        };
        let e = ensemble_forecast(
            &inputs,
            &s.model,
            &config,
            &glidepath::mission::guidance::BearingWithCompensation,
        )
        .unwrap();
        // The plan's end as the real one is timed: the arrival at the surface inside the last
        // waypoint's circle (the mission's end time also holds the surface time after it).
        let t = e.waypoints.last().unwrap().arrival_s.unwrap();
        let b = e.end.energy_left_percent;
        assert!(t.p10 <= t.p50 && t.p50 <= t.p90 && b.p10 <= b.p50 && b.p50 <= b.p90);
        ends += 1;
        let end_in = t.covers(m.real_end_s);
        ends_in += end_in as usize;
        let battery_in = real_battery.map(|r| b.covers(r));
        if let Some(inside) = battery_in {
            batteries += 1;
            batteries_in += inside as usize;
        }
        eprintln!(
            "{} file {:>3}: end P10 {:+6.0} P50 {:+6.0} P90 {:+6.0} s from the real one ({}), battery P10–P90 {:.1}–{:.1} % against {:?} %, current σ {:.3} m/s ({}), {} measurements",
            m.name,
            s.file,
            t.p10 - m.real_end_s,
            t.p50 - m.real_end_s,
            t.p90 - m.real_end_s,
            if end_in { "inside" } else { "outside" },
            b.p10,
            b.p90,
            real_battery.map(|r| (r * 10.0).round() / 10.0),
            e.spreads.current_sigma_mps,
            e.spreads.current_sigma_source,
            e.spreads.current_measurements,
        );
    }
    eprintln!(
        "{}: the real end inside P10–P90 at {ends_in} of {ends} surfacings, the real end battery at {batteries_in} of {batteries}",
        m.name
    );
    (ends, ends_in, batteries, batteries_in)
}

#[test]
fn the_ensembles_at_every_real_surfacing_against_the_real_ends() {
    let vehicle = SeaExplorer::default_config();
    let Some(a) = sea035(&vehicle) else { return };
    let Some(b) = sea046(&vehicle) else { return };
    let (ends, ends_in, batteries, batteries_in) = {
        let x = ensemble_coverage(&a, &vehicle);
        let y = ensemble_coverage(&b, &vehicle);
        (x.0 + y.0, x.1 + y.1, x.2 + y.2, x.3 + y.3)
    };
    eprintln!(
        "real missions: end inside P10–P90 at {ends_in} of {ends} surfacings, end battery at {batteries_in} of {batteries}"
    );
    assert!(ends >= 10, "{ends} surfacings scored");
}
