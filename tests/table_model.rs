//! The table flight model loads from configuration and flies like the model it was tabulated
//! from.

use glidepath::dive::NoSteps;
use glidepath::env::Environment;
use glidepath::mission::scenarios;
use glidepath::mission::{MissionState, run_mission};
use glidepath::vehicle::seaexplorer::{Hydrodynamics, SeaExplorer, SeaExplorerConfig};
use glidepath::vehicle::{GlideDirection, Vehicle, VerticalTarget};

fn table_glider() -> SeaExplorer {
    let text = include_str!("../examples/seaexplorer-table.toml");
    let config = SeaExplorerConfig::from_toml(text, "examples/seaexplorer-table.toml").unwrap();
    assert!(matches!(config.hydrodynamics, Hydrodynamics::Table(_)));
    SeaExplorer::new(config)
}

#[test]
fn the_table_model_flies_like_the_steady_glide_model() {
    // The steady-glide model the table was tabulated from, through the same transitions: the
    // table cannot give the steep first inflection (45°, beyond its pitches), so neither does
    // this one.
    let mut config = SeaExplorer::default_config().config().clone();
    config.buoyancy.first_inflection_pitch_deg = None;
    let physics = SeaExplorer::new(config);
    let table = table_glider();
    // On a table node the two agree exactly; between nodes bilinear interpolation is close.
    for (pitch, w) in [(20.0, 0.16), (22.0, 0.18), (27.5, 0.13)] {
        let a = physics
            .steady_flight(
                pitch,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: w },
            )
            .unwrap();
        let b = table
            .steady_flight(
                pitch,
                GlideDirection::Descent,
                VerticalTarget::VerticalSpeed { mps: w },
            )
            .unwrap();
        assert!(
            (a.horizontal_speed_mps - b.horizontal_speed_mps).abs() / a.horizontal_speed_mps < 0.02,
            "{pitch} {w}: {a:?} {b:?}"
        );
        assert!(
            (a.ballast_cc - b.ballast_cc).abs() / a.ballast_cc.abs() < 0.06,
            "{pitch} {w}: {a:?} {b:?}"
        );
    }
    let plan = scenarios::nice_calvi();
    let sea = scenarios::ligurian_sea_for(&plan);
    let run = |v: &SeaExplorer| {
        let r = plan.validate(v, "nice-calvi").unwrap();
        run_mission(
            &r,
            v,
            Environment::new(&sea, &sea),
            MissionState::at_launch(&r),
            &mut NoSteps,
        )
        .metrics
    };
    let (a, b) = (run(&physics), run(&table));
    assert_eq!(a.dives, b.dives);
    assert!(
        (a.energy_left_percent - b.energy_left_percent).abs() < 0.5,
        "{} vs {}",
        a.energy_left_percent,
        b.energy_left_percent
    );
    assert!((a.duration_days - b.duration_days).abs() / a.duration_days < 0.01);
}

#[test]
fn a_table_outside_its_range_or_malformed_is_an_error() {
    let table = table_glider();
    assert!(
        table
            .steady_flight(
                40.0,
                GlideDirection::Ascent,
                VerticalTarget::VerticalSpeed { mps: 0.1 }
            )
            .is_err()
    );
    let bad = include_str!("../examples/seaexplorer-table.toml").replacen(
        "pitch_deg = [15.0, 20.0, 25.0, 30.0, 35.0]",
        "pitch_deg = [15.0, 20.0, 25.0, 30.0]",
        1,
    );
    let err = SeaExplorerConfig::from_toml(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.toml") && err.contains("rows"), "{err}");
}
