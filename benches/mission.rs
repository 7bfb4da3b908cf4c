//! Kernel benchmarks: interpolation, flight solution, one dive cycle, a whole mission.

use criterion::{BenchmarkId, Criterion, Throughput, black_box, criterion_group, criterion_main};
use glidepath::dive::{CycleCommand, NoSteps, simulate_cycle};
use glidepath::env::analytic::DeepOcean;
use glidepath::env::grid::Interpolation;
use glidepath::env::{CurrentField, Environment};
use glidepath::geo::GeoPoint;
use glidepath::mission::scenarios;
use glidepath::mission::{MissionState, run_mission};
use glidepath::supervision::{EnergyReading, Fix, ForecastInputs, ModelState, forecast};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::{GlideDirection, Vehicle, VerticalTarget};

fn benches(c: &mut Criterion) {
    let vehicle = SeaExplorer::default_config();
    let plan = scenarios::sea041();
    let sea = scenarios::ligurian_sea_for(&plan);
    let grid = sea.gridded_currents(20).unwrap();
    let nearest = sea
        .gridded_currents(20)
        .unwrap()
        .with_interpolation(Interpolation::Nearest);

    // Sample points spread over the basin, times and depths, visited in a fixed order.
    let t0 = plan.start_time.timestamp() as f64;
    let points: Vec<(f64, f64, GeoPoint)> = (0..4096)
        .map(|i| {
            let f = i as f64;
            (
                t0 + (f * 977.0) % (15.0 * 86_400.0),
                (f * 7.3) % 1000.0,
                GeoPoint::new(42.6 + (f * 0.0137) % 1.0, 7.4 + (f * 0.0171) % 1.2),
            )
        })
        .collect();
    // A glider's own access: successive samples a few metres and tens of seconds apart, as
    // along a 0.2 m/s saw-tooth (the cells it needs stay in cache).
    let track: Vec<(f64, f64, GeoPoint)> = (0..4096)
        .map(|i| {
            let f = i as f64;
            let depth = 1000.0 * (1.0 - ((f / 512.0).fract() * 2.0 - 1.0).abs());
            (
                t0 + 20.0 * f,
                depth,
                GeoPoint::new(43.2 - 0.00005 * f, 7.6 + 0.00006 * f),
            )
        })
        .collect();
    let mut group = c.benchmark_group("interpolation");
    group.throughput(Throughput::Elements(points.len() as u64));
    for (name, field) in [("linear", &grid), ("nearest", &nearest)] {
        group.bench_with_input(
            BenchmarkId::new("along-a-glider-track", name),
            field,
            |b, f| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for &(t, z, p) in &track {
                        acc += f.current_at(t, z, p).east_mps;
                    }
                    black_box(acc)
                })
            },
        );
    }
    // An ensemble member's field: the grid plus its correlated error (value noise, 16 hashes).
    let perturbed = glidepath::env::perturbation::PerturbedCurrents::new(
        &grid,
        glidepath::env::perturbation::CurrentError {
            sigma_mps: 0.1,
            length_m: 20_000.0,
            time_s: 86_400.0,
        },
        1,
        GeoPoint::new(43.2, 7.6),
    );
    group.bench_function("along-a-glider-track/linear-plus-member-error", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(t, z, p) in &track {
                acc += perturbed.current_at(t, z, p).east_mps;
            }
            black_box(acc)
        })
    });
    for (name, field) in [("linear", &grid), ("nearest", &nearest)] {
        group.bench_with_input(
            BenchmarkId::new("random-points-medsea-like-grid", name),
            field,
            |b, f| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for &(t, z, p) in &points {
                        acc += f.current_at(t, z, p).east_mps;
                    }
                    black_box(acc)
                })
            },
        );
    }
    group.finish();

    let p0 = GeoPoint::new(43.2, 7.9);
    c.bench_function("geo/step-local-radii", |b| {
        b.iter(|| glidepath::geo::step_ned(black_box(p0), black_box(12.3), black_box(-4.5)))
    });
    c.bench_function("geo/step-geodesic-direct", |b| {
        b.iter(|| glidepath::geo::offset_ned(black_box(p0), black_box(12.3), black_box(-4.5)))
    });

    c.bench_function("flight/steady-glide-solve", |b| {
        b.iter(|| {
            vehicle.steady_flight(
                black_box(20.0),
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: 0.2 },
            )
        })
    });

    let resolved = plan.validate(&vehicle, "sea041").unwrap();
    let env = Environment::new(&grid, &sea);
    c.bench_function("dive/one-1000m-cycle-adaptive", |b| {
        let state = MissionState::at_launch(&resolved);
        let command = CycleCommand {
            dive: 1,
            desired_heading_deg: 135.0,
            target: Some(resolved.waypoints[1]),
            energy_thresholds_j: [f64::INFINITY; 2],
            position_update: resolved.position_update,
            deadline_s: f64::INFINITY,
        };
        b.iter(|| {
            let mut g = state.glider;
            simulate_cycle(
                &vehicle,
                env,
                &resolved.cycle_plans[0],
                &resolved.payloads[0],
                resolved.time_step,
                &command,
                &mut g,
                &mut NoSteps,
            )
        })
    });

    let mut group = c.benchmark_group("mission");
    group.sample_size(30);
    group.bench_function("sea041-adaptive-linear", |b| {
        b.iter(|| {
            run_mission(
                &resolved,
                &vehicle,
                env,
                MissionState::at_launch(&resolved),
                &mut NoSteps,
            )
        })
    });
    group.finish();

    // The service's hot path: one surfacing's forecast of the rest of a 37-day mission on the
    // gridded field, with the internal model's corrections (after one cycle seen).
    let long = scenarios::sea041_repeated(3);
    let long_plan = long.validate(&vehicle, "sea041 x3").unwrap();
    let long_grid = scenarios::ligurian_sea_for(&long)
        .gridded_currents(40)
        .unwrap();
    let inputs = ForecastInputs {
        plan: &long_plan,
        vehicle: &vehicle,
        currents: &long_grid,
        bathymetry: &DeepOcean,
    };
    let mut model = ModelState::default();
    model.assimilate(&long_plan, &Fix::launch(&long_plan));
    let first = forecast(&inputs, &model).unwrap();
    let mut model = first.model.clone();
    let p = first.track[1];
    model.assimilate(
        &long_plan,
        &Fix {
            time_s: p[0],
            position: GeoPoint::new(p[1] + 0.002, p[2] + 0.003),
            battery: Some(EnergyReading::from_percent(
                p[3] - 1.0,
                None,
                long_plan.battery_energy_j,
            )),
            dive: 1,
            ..Fix::launch(&long_plan)
        },
    );
    let mut group = c.benchmark_group("service");
    group.sample_size(20);
    group.bench_function("forecast-37-days-gridded", |b| {
        b.iter(|| forecast(black_box(&inputs), black_box(&model)).unwrap())
    });
    group.finish();
}

criterion_group!(mission, benches);
criterion_main!(mission);
