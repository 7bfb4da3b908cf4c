//! Plan files: the examples parse in both formats, and malformed plans give errors that name
//! the file and the field, never a panic.

use glidepath::mission::scenarios;
use glidepath::mission::{MissionPlan, PlanFormat};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use proptest::prelude::*;

const JSON_EXAMPLE: &str = include_str!("../examples/nice-calvi.json");

fn validate_toml(text: &str) -> Result<(), String> {
    let plan =
        MissionPlan::parse(text, PlanFormat::Toml, "plan.toml").map_err(|e| e.to_string())?;
    plan.validate(&SeaExplorer::default_config(), "plan.toml")
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn the_toml_and_json_examples_are_the_same_plan() {
    let toml = scenarios::nice_calvi();
    let json =
        MissionPlan::parse(JSON_EXAMPLE, PlanFormat::Json, "examples/nice-calvi.json").unwrap();
    assert_eq!(toml, json);
    toml.validate(&SeaExplorer::default_config(), "examples/nice-calvi.toml")
        .unwrap();
    scenarios::sea041()
        .validate(&SeaExplorer::default_config(), "examples/sea041.toml")
        .unwrap();
}

#[test]
fn a_saw_profile_sets_pitch_depths_and_ballasts() {
    let text = scenarios::NICE_CALVI_TOML.replace(
        "vertical_speed_mps = 0.19    # 0.20 m/s at 20° needs ~512 cc, beyond the ±500 cc engine\npitch_deg = 20.0\nz_top_m = 10.0\nz_bottom_m = 1000.0",
        "saw = \"saw(PU-22; PD+20; ZT10; ZB500; BU+250; BD-300)\"",
    );
    let plan = MissionPlan::parse(&text, PlanFormat::Toml, "saw.toml").unwrap();
    let r = plan
        .validate(&SeaExplorer::default_config(), "saw.toml")
        .unwrap();
    let c = &r.cycle_plans[0];
    assert_eq!(
        (c.z_bottom_m, c.descent.pitch_deg, c.ascent.pitch_deg),
        (500.0, 20.0, 22.0)
    );
    assert!(
        (c.descent.ballast_cc + 300.0).abs() < 1e-9 && (c.ascent.ballast_cc - 250.0).abs() < 1e-9
    );
    assert!(c.descent.vertical_speed_mps > 0.05 && c.descent.vertical_speed_mps < 0.5);
}

fn expect_error(text: &str, needles: &[&str]) {
    let err = validate_toml(text).expect_err("the plan should be refused");
    assert!(
        err.starts_with("plan.toml"),
        "error does not name the file: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "error '{err}' does not mention '{n}'");
    }
}

#[test]
fn semantic_errors_name_the_field() {
    let base = scenarios::NICE_CALVI_TOML;
    expect_error(
        &base.replace(
            "battery_pack = \"li-ion-standard\"",
            "battery_pack = \"nuclear\"",
        ),
        &["battery_pack", "nuclear", "li-ion-standard"],
    );
    expect_error(
        &base.replace("lat_deg = 43.60", "lat_deg = 143.60"),
        &["waypoints[0]"],
    );
    expect_error(
        &base.replace(
            "validation_distance_m = 2500.0",
            "validation_distance_m = -1.0",
        ),
        &["waypoints[0].validation_distance_m"],
    );
    expect_error(
        &base.replace("pitch_deg = 20.0", "pitch_deg = 3.0"),
        &["navigation_profiles[0]", "descent"],
    );
    expect_error(
        &base.replace("vertical_speed_mps = 0.19", "vertical_speed_mps = 0.9"),
        &["navigation_profiles[0]", "ballast"],
    );
    expect_error(
        &base.replace("z_bottom_m = 1000.0", "z_bottom_m = 5.0"),
        &["z_bottom_m"],
    );
    expect_error(
        &base.replace("yos_per_surfacing = 1", "yos_per_surfacing = 0"),
        &["yos_per_surfacing"],
    );
    expect_error(
        &base.replace("\"Rinko\"]", "\"Rinko\", \"Tricorder\"]"),
        &["sensors[4]", "Tricorder"],
    );
    expect_error(
        &base.replace("to = \"Calvi\"", "to = \"Atlantis\""),
        &["segments[0].to", "Atlantis"],
    );
    expect_error(
        &base.replace(
            "navigation_profile = \"deep\"",
            "navigation_profile = \"shallow\"",
        ),
        &["segments[0].navigation_profile", "shallow"],
    );
    expect_error(
        &base.replace("max_step_s = 300.0", "max_step_s = 0.0"),
        &["time_step"],
    );
    expect_error(
        &base.replace(
            "critical_battery_percent = 15.0",
            "critical_battery_percent = 150.0",
        ),
        &["critical_battery_percent"],
    );
}

#[test]
fn syntax_and_type_errors_name_the_line_or_path() {
    expect_error(
        &scenarios::NICE_CALVI_TOML.replace("lat_deg = 43.60", "lat_deg = \"north\""),
        &["line", "lat_deg"],
    );
    expect_error(
        &scenarios::NICE_CALVI_TOML.replace("seed = 41", "seed = 41\nsped = 3"),
        &["sped"],
    );
    let json = JSON_EXAMPLE.replacen("\"lat_deg\": 43.6", "\"lat_deg\": \"north\"", 1);
    let err = MissionPlan::parse(&json, PlanFormat::Json, "plan.json")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("plan.json") && err.contains("waypoints[0].lat_deg"),
        "{err}"
    );
    let err = MissionPlan::parse("{\"name\": 3", PlanFormat::Json, "cut.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("cut.json"), "{err}");
}

/// A single waypoint, "go there" from a launch point ~20 km north-west of it: no segments.
const GO_TO_TOML: &str = r#"
name = "go to one point"
start_time = "2024-03-01T06:00:00Z"
battery_pack = "li-ion-standard"
start = { lat_deg = 43.55, lon_deg = 7.30 }

[[waypoints]]
name = "target"
lat_deg = 43.42
lon_deg = 7.46
validation_distance_m = 1000.0

[[navigation_profiles]]
name = "mid"
saw = "saw(PU-20; PD+20; ZT10; ZB300; BU+250; BD-300)"

[[payload_profiles]]
name = "minimal"
"#;

#[test]
fn a_single_waypoint_plan_flies_from_its_start_and_completes() {
    use glidepath::dive::NoSteps;
    use glidepath::env::Environment;
    use glidepath::env::analytic::{DeepOcean, still_water};
    use glidepath::geo::distance_and_bearing;
    use glidepath::mission::{MissionState, StopReason, run_mission};
    let plan = MissionPlan::parse(GO_TO_TOML, PlanFormat::Toml, "go.toml").unwrap();
    assert!(plan.segments.is_empty());
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "go.toml").unwrap();
    assert_eq!(resolved.segments.len(), 1);
    let water = still_water();
    let r = run_mission(
        &resolved,
        &vehicle,
        Environment::new(&water, &DeepOcean),
        MissionState::at_launch(&resolved),
        &mut NoSteps,
    );
    assert_eq!(
        r.metrics.stop_reason,
        StopReason::PlanComplete,
        "{:?}",
        r.metrics
    );
    assert_eq!(r.metrics.waypoints_hit, 1);
    assert_eq!(r.final_state.waypoints_hit[0].name, "target");
    // It flew there: the first surfacing is on the way from the launch point, the last one
    // close to the target (within a dive's run of it).
    let target = plan.waypoints[0].position();
    let (from_launch_m, _) = distance_and_bearing(plan.start.unwrap(), target);
    let first = r.surfacings.first().unwrap().position;
    let last = r.surfacings.last().unwrap().position;
    assert!(distance_and_bearing(first, target).0 < from_launch_m);
    assert!(distance_and_bearing(last, target).0 < 3000.0, "{last:?}");
    assert!(r.metrics.distance_over_ground_km * 1e3 > from_launch_m - 1000.0);
    // The same flight as the explicit segment from "start".
    let explicit = GO_TO_TOML.to_string()
        + "\n[[segments]]\nfrom = \"start\"\nto = \"target\"\nnavigation_profile = \"mid\"\npayload_profile = \"minimal\"\n";
    let explicit = MissionPlan::parse(&explicit, PlanFormat::Toml, "explicit.toml")
        .unwrap()
        .validate(&vehicle, "explicit.toml")
        .unwrap();
    assert_eq!(explicit, resolved);
}

#[test]
fn single_waypoint_and_start_errors_name_the_field() {
    // No start: nowhere to fly from.
    expect_error(
        &GO_TO_TOML.replace("start = { lat_deg = 43.55, lon_deg = 7.30 }", ""),
        &["plan.toml: start:", "give start"],
    );
    // Two navigation profiles and no segments: which one?
    expect_error(
        &(GO_TO_TOML.to_string()
            + "\n[[navigation_profiles]]\nname = \"deep\"\nsaw = \"saw(PU-20; PD+20; ZT10; ZB900; BU+250; BD-300)\"\n"),
        &["plan.toml: segments:", "mid, deep"],
    );
    // A waypoint may not take the launch position's name.
    expect_error(
        &GO_TO_TOML.replace("name = \"target\"", "name = \"start\""),
        &["waypoints[0].name", "reserved"],
    );
    // `from = "start"` only first, and only with a start.
    let two = GO_TO_TOML.replace(
        "[[navigation_profiles]]",
        "[[waypoints]]\nname = \"next\"\nlat_deg = 43.40\nlon_deg = 7.60\nvalidation_distance_m = 1000.0\n\n[[navigation_profiles]]",
    );
    let seg = |from: &str, to: &str| {
        format!(
            "\n[[segments]]\nfrom = \"{from}\"\nto = \"{to}\"\nnavigation_profile = \"mid\"\npayload_profile = \"minimal\"\n"
        )
    };
    validate_toml(&(two.clone() + &seg("start", "target") + &seg("target", "next"))).unwrap();
    expect_error(
        &(two.clone() + &seg("target", "next") + &seg("start", "target")),
        &["segments[1].from", "first segment"],
    );
    expect_error(
        &(two.replace("start = { lat_deg = 43.55, lon_deg = 7.30 }", "") + &seg("start", "target")),
        &["segments[0].from", "give start"],
    );
    expect_error(
        &(two.clone() + &seg("start", "target") + &seg("target", "start")),
        &["segments[1].to", "launch position"],
    );
    // The start's position is checked as a waypoint's is.
    expect_error(
        &GO_TO_TOML.replace(
            "lat_deg = 43.55, lon_deg = 7.30",
            "lat_deg = 43.55, lon_deg = 207.30",
        ),
        &["plan.toml: start:", "not a valid position"],
    );
}

const ZONES_EXAMPLE: &str = include_str!("../examples/payload-zones.toml");

#[test]
fn the_payload_zones_example_costs_its_schedule() {
    use glidepath::vehicle::Phase;
    let plan = MissionPlan::parse(
        ZONES_EXAMPLE,
        PlanFormat::Toml,
        "examples/payload-zones.toml",
    )
    .unwrap();
    let r = plan
        .validate(
            &SeaExplorer::default_config(),
            "examples/payload-zones.toml",
        )
        .unwrap();
    let p = &r.payloads[0];
    let limits: Vec<f64> = p.bands().iter().map(|b| b.until_depth_m).collect();
    assert_eq!(limits, [200.0, 500.0, 1000.0, f64::INFINITY]);
    // GPCTD 0.24 W, FLBBCD 0.6 W, Rinko 0.1 W, Legato 0.02 W (config/seaexplorer.toml).
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    let up = |z: f64| p.sensors_w_at(Phase::Ascent, z);
    assert!(close(up(100.0), 0.24 + 0.6 / 2.0 + 0.1 * 8.0 / 20.0 + 0.02));
    assert!(close(up(300.0), 0.24 + 0.1 * 8.0 / 20.0 + 0.02));
    assert!(close(up(800.0), 0.24 + 0.1 * 8.0 / 60.0 + 0.02));
    assert!(close(p.sensors_w_at(Phase::Descent, 800.0), 0.24 + 0.02));
    assert!(close(p.sensors_w_at(Phase::Surface, 0.0), 0.02));
}

#[test]
fn zone_errors_name_the_file_and_the_field() {
    let base = scenarios::NICE_CALVI_TOML;
    let sensors = "sensors = [\"FLBBCD\", \"GPCTD\", \"Legato\", \"Rinko\"]";
    let with = |s: &str| base.replace(sensors, &format!("sensors = {s}"));
    expect_error(
        &with(
            r#"["GPCTD", { name = "Rinko", zones = [{ until_depth_m = 300, phases = [] }, { until_depth_m = 200, phases = [] }] }]"#,
        ),
        &[
            "payload_profiles[0] ('science').sensors[1].zones[1].until_depth_m",
            "300 m",
        ],
    );
    expect_error(
        &with(r#"[{ name = "GPCTD", zones = [{ until_depth_m = 300, phases = ["down"] }] }]"#),
        &["sensors[0].zones[0].phases[0]", "'down'", "descent"],
    );
    expect_error(
        &with(
            r#"[{ name = "GPCTD", zones = [{ until_depth_m = 300, phases = [], every_yos = 0 }] }]"#,
        ),
        &["sensors[0].zones[0].every_yos"],
    );
    expect_error(
        &with(r#"[{ name = "GPCTD", zones = [{ until_depth_m = 300 }] }]"#),
        &["sensors[0].zones[0]", "phases", "line 61"],
    );
    expect_error(
        &with(
            r#"[{ name = "GPCTD", zones = [{ until_depth_m = 300, phases = [] }], always_on = "yes" }]"#,
        ),
        &["sensors[0].always_on"],
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn any_numbers_in_a_zone_give_a_plan_or_an_error(
        depths in prop::collection::vec(prop::num::f64::ANY, 0..4),
        period in prop::num::f64::ANY, warm_up in prop::num::f64::ANY, yos in any::<u32>(),
        always_on in any::<bool>(),
    ) {
        use glidepath::mission::plan::{SensorUse, SensorZone};
        use glidepath::vehicle::Phase;
        let mut plan = scenarios::nice_calvi();
        plan.payload_profiles[0].sensors.push(SensorUse::Zones {
            name: "GPCTD".into(),
            zones: depths
                .iter()
                .map(|&d| SensorZone {
                    until_depth_m: d,
                    phases: vec!["descent".into(), "other".into()],
                    period_s: period,
                    every_yos: yos,
                    warm_up_s: warm_up,
                })
                .collect(),
            always_on,
        });
        if let Ok(r) = plan.validate(&SeaExplorer::default_config(), "random") {
            let p = &r.payloads[0];
            prop_assert_eq!(p.bands().last().map(|b| b.until_depth_m), Some(f64::INFINITY));
            for phase in Phase::ALL {
                for z in [0.0, 1.0, 1e3, 1e9] {
                    let w = p.sensors_w_at(phase, z);
                    prop_assert!(w.is_finite() && w >= 0.0);
                }
            }
        }
    }

    #[test]
    fn random_bytes_never_panic(text in "\\PC{0,400}") {
        let _ = validate_toml(&text);
        let _ = MissionPlan::parse(&text, PlanFormat::Json, "random.json");
    }

    #[test]
    fn cut_plans_never_panic(cut in 0usize..2000) {
        let text = scenarios::NICE_CALVI_TOML;
        let end = text.char_indices().map(|(i, _)| i).nth(cut).unwrap_or(text.len());
        let _ = validate_toml(&text[..end]);
        let json = JSON_EXAMPLE;
        let end = json.char_indices().map(|(i, _)| i).nth(cut).unwrap_or(json.len());
        let _ = MissionPlan::parse(&json[..end], PlanFormat::Json, "cut.json");
    }

    #[test]
    fn any_numbers_in_a_profile_give_a_plan_or_an_error(
        vz in prop::num::f64::ANY, pitch in prop::num::f64::ANY, z in prop::num::f64::ANY,
        lat in prop::num::f64::ANY, radius in prop::num::f64::ANY,
    ) {
        let mut plan = scenarios::nice_calvi();
        let p = &mut plan.navigation_profiles[0];
        p.vertical_speed_mps = Some(vz);
        p.pitch_deg = Some(pitch);
        p.z_bottom_m = Some(z);
        plan.waypoints[1].lat_deg = lat;
        plan.waypoints[1].validation_distance_m = radius;
        let _ = plan.validate(&SeaExplorer::default_config(), "random");
    }
}
