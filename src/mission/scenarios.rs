//! Built-in plans and the environment they fly in, so the demo, `compare` and the benchmarks
//! need no files.

use crate::env::scenario::LigurianSea;
use crate::mission::{MissionPlan, PlanFormat};

pub const NICE_CALVI_TOML: &str = include_str!("../../examples/nice-calvi.toml");
pub const SEA041_TOML: &str = include_str!("../../examples/sea041.toml");

/// The single Nice → Calvi transect of `glidepath demo`.
pub fn nice_calvi() -> MissionPlan {
    MissionPlan::parse(
        NICE_CALVI_TOML,
        PlanFormat::Toml,
        "examples/nice-calvi.toml",
    )
    .expect("the built-in plan parses (checked by tests)")
}

/// The SEA041-like round trips.
pub fn sea041() -> MissionPlan {
    MissionPlan::parse(SEA041_TOML, PlanFormat::Toml, "examples/sea041.toml")
        .expect("the built-in plan parses (checked by tests)")
}

/// The synthetic Ligurian Sea with its time origin at the start of a plan's day.
pub fn ligurian_sea_for(plan: &MissionPlan) -> LigurianSea {
    let start = plan.start_time.timestamp() as f64;
    LigurianSea::new(start - start.rem_euclid(86_400.0))
}

/// The variants of the reference's Table 2 on the SEA041-like plan: (label, plan).
pub fn sea041_variants() -> Vec<(String, MissionPlan)> {
    let base = sea041();
    let mut sr2 = base.clone();
    for p in &mut sr2.navigation_profiles {
        p.yos_per_surfacing = 2;
    }
    let mut payload = base.clone();
    for p in &mut payload.payload_profiles {
        for extra in ["AcousticRecorder", "Methane", "MicroRider", "SUNA"] {
            p.sensors
                .push(crate::mission::plan::SensorUse::Default(extra.into()));
        }
    }
    vec![
        ("sr = 1 (reference)".to_string(), base),
        ("sr = 2".to_string(), sr2),
        ("+4 sensors".to_string(), payload),
    ]
}

/// The SEA041-like Nice ↔ Calvi legs flown `times` over in a row (three legs, about 11.6 days,
/// each time) on a primary lithium pack: a long mission for the service's load benchmark and
/// the replay.
pub fn sea041_repeated(times: usize) -> MissionPlan {
    let mut plan = sea041();
    plan.battery_pack = "li-primary-standard".into();
    let first = plan.segments[0].clone();
    let legs = 3 * times.max(1);
    plan.segments = (0..legs)
        .map(|k| {
            let mut leg = first.clone();
            if k % 2 == 1 {
                std::mem::swap(&mut leg.from, &mut leg.to);
            }
            leg
        })
        .collect();
    plan.name = format!("{} x{}", plan.name, times.max(1));
    plan.limits.max_duration_days = plan.limits.max_duration_days.max(15.0 * times as f64);
    plan
}
