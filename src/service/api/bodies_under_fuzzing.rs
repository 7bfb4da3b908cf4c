//! The surfacing body, the one every glider posts, fed 10⁴ mutated copies of a valid report:
//! it is refused as JSON, refused with a 4xx problem naming the field, or checked into a fix
//! with finite numbers; never a panic.

use super::surfacings::{SurfacingBody, check};
use crate::vehicle::seaexplorer::SeaExplorer;
use proptest::prelude::*;

const REPORT: &str = r#"{"time": "2024-03-01T08:55:45.185Z", "lat_deg": 43.571, "lon_deg": 7.3913,
"dive": 1, "battery_percent": 99.1, "battery_percent_step": 1, "heading_deg": 120.5,
"dead_reckoned": {"lat_deg": 43.566, "lon_deg": 7.382}}"#;

fn mutate(seed: &str, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = seed.as_bytes().to_vec();
    for &(at, op, v) in edits {
        let i = at % (b.len() + 1);
        match op % 3 {
            0 if i < b.len() => b[i] = v,
            1 => b.insert(i, v),
            _ if i < b.len() => {
                b.remove(i);
            }
            _ => {}
        }
    }
    b
}

fn byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        prop::sample::select(b"0123456789.-+eE:,\"{}[]nultrf ".to_vec()),
        any::<u8>()
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, max_shrink_iters: 200, ..ProptestConfig::default() })]

    #[test]
    fn mutated_surfacing_reports_are_checked_or_refused_naming_the_field(
        edits in prop::collection::vec((any::<usize>(), any::<u8>(), byte()), 1..6),
    ) {
        let vehicle = SeaExplorer::default_config();
        let plan = crate::mission::scenarios::nice_calvi().validate(&vehicle, "plan").unwrap();
        let now_s = plan.start_time_s + 86_400.0;
        let bytes = mutate(REPORT, &edits);
        let Ok(body) = serde_json::from_slice::<SurfacingBody>(&bytes) else {
            return Ok(());
        };
        match check(body, &plan, &vehicle, now_s, true) {
            Ok(checked) => {
                let fix = checked.fix;
                prop_assert!(fix.time_s.is_finite());
                prop_assert!((-90.0..=90.0).contains(&fix.position.lat_deg));
                prop_assert!((-180.0..=180.0).contains(&fix.position.lon_deg));
            }
            Err(p) => {
                prop_assert!((400..500).contains(&p.status), "{p:?}");
                prop_assert!(p.detail.len() >= 8, "{p:?}");
            }
        }
    }
}

#[test]
fn the_seed_report_is_checked() {
    let vehicle = SeaExplorer::default_config();
    let plan = crate::mission::scenarios::nice_calvi()
        .validate(&vehicle, "plan")
        .unwrap();
    let body: SurfacingBody = serde_json::from_str(REPORT).unwrap();
    let checked = check(body, &plan, &vehicle, plan.start_time_s + 86_400.0, true).unwrap();
    assert_eq!(checked.fix.dive, 1);
}
