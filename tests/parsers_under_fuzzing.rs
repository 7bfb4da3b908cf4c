//! Everything glidepath reads from outside, fed mutated copies of valid input: plan files (TOML
//! and JSON), SeaExplorer mission files, navigation and payload logs (plain and gzipped), payload
//! configurations and NetCDF files. Each parser must give a valid result or an error that says
//! something, never panic, and 10⁴ cases each (`GLIDEPATH_FUZZ_CASES` to change) run in seconds.

use glidepath::geo::GeoPoint;
use glidepath::mission::seaexplorer::msn::{MsnOptions, read_msn};
use glidepath::mission::seaexplorer::seapayload;
use glidepath::mission::{MissionPlan, PlanFormat};
use glidepath::vehicle::seaexplorer::SeaExplorer;
use glidepath::vehicle::seaexplorer::formats::{decode_log, gli, pld};
use proptest::prelude::*;
use std::sync::OnceLock;

fn cases() -> u32 {
    std::env::var("GLIDEPATH_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: cases(),
        // A failure is reported with the input that caused it; shrinking it is not worth minutes.
        max_shrink_iters: 200,
        ..ProptestConfig::default()
    }
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    /// Overwrite the byte at a position.
    Set(usize, u8),
    /// Insert bytes at a position.
    Insert(usize, Vec<u8>),
    /// Remove up to `n` bytes from a position.
    Remove(usize, usize),
    /// Copy a chunk of the input to another position (repeated keys, sections, rows).
    Duplicate(usize, usize, usize),
    /// Cut the input at a position (a truncated transfer).
    Truncate(usize),
}

/// Bytes that matter to the formats read here: separators, signs, digits, quotes, brackets,
/// newlines, and a few that are not text at all.
fn interesting_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        prop::sample::select(b";,=.:+-eE0129\n\r\t \"'[]{}#\\%".to_vec()),
        any::<u8>(),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), interesting_byte()).prop_map(|(at, b)| Edit::Set(at, b)),
        (
            any::<usize>(),
            prop::collection::vec(interesting_byte(), 1..8)
        )
            .prop_map(|(at, b)| Edit::Insert(at, b)),
        (any::<usize>(), 1usize..40).prop_map(|(at, n)| Edit::Remove(at, n)),
        (any::<usize>(), 1usize..60, any::<usize>())
            .prop_map(|(from, n, to)| Edit::Duplicate(from, n, to)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec(edit(), 1..6)
}

/// `seed` with the edits applied (positions taken modulo the current length).
fn mutate(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for e in edits {
        let len = b.len().max(1);
        match e {
            Edit::Set(at, v) => {
                if !b.is_empty() {
                    let i = at % b.len();
                    b[i] = *v;
                }
            }
            Edit::Insert(at, v) => {
                let i = at % (b.len() + 1);
                b.splice(i..i, v.iter().copied());
            }
            Edit::Remove(at, n) => {
                let i = at % len;
                let end = (i + n).min(b.len());
                if i < end {
                    b.drain(i..end);
                }
            }
            Edit::Duplicate(from, n, to) => {
                let i = from % len;
                let end = (i + n).min(b.len());
                let chunk: Vec<u8> = b.get(i..end).map(<[u8]>::to_vec).unwrap_or_default();
                let j = to % (b.len() + 1);
                b.splice(j..j, chunk);
            }
            Edit::Truncate(at) => b.truncate(at % (b.len() + 1)),
        }
    }
    b
}

/// Text parsers take text: bytes that are not UTF-8 are read lossily, as a file would be by a
/// caller that has already decoded it.
fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn vehicle() -> &'static SeaExplorer {
    static V: OnceLock<SeaExplorer> = OnceLock::new();
    V.get_or_init(SeaExplorer::default_config)
}

const PLAN_TOML: &str = include_str!("../examples/nice-calvi.toml");
const PLAN_JSON: &str = include_str!("../examples/nice-calvi.json");
const PLAN_ZONES: &str = include_str!("../examples/payload-zones.toml");

const MSN: &str = "\
msn.id=7
msn.inflection.altitude=20
msn.inflection.surfaceDepth=5
msn.cycle.total=12
msn.cycle.surfacingRate=2
msn.srf.bal=+450

[profiles]
shallow=saw(PU-15; PD+15; ZT8; ZB150; BU+250; BD-250)
deep=saw(PU-20; PD+20; ZT10; ZB500; BU+300; BD-300)

[path]
a=wp(x600.000, y4300.000);shallow;
b=wp(x610.500, y4245.300);deep;
";

const GLI: &str = "Timestamp;NavState;Heading;Declination;Pitch;Roll;Depth;Lat;Lon;DesiredH;BallastCmd;BallastPos;Voltage;Altitude;\n\
22/07/2019 03:00:00;116;210.0;16;2.0;0.5;0.4;4854.670;-13036.400;270;500;498.0;29.1;-1.0;\n\
22/07/2019 03:05:00;110;215.0;16;-40.0;-3.0;6.5;4854.670;-13036.400;270;-500;100.0;28.9;-1.0;\n\
22/07/2019 03:07:20;100;218.2;16;-19.2;-6.7;208.5;4854.678;-13036.411;270;-500;-495.0;28.8;-1.0;\n\
22/07/2019 04:30:00;118;219.7;16;5.0;-6.7;700.1;4854.678;-13036.411;270;150;-200.0;28.4;37.5;\n\
22/07/2019 04:40:00;117;220.5;16;20.2;-2.0;650.0;4854.678;-13036.411;270;150;150.0;28.6;-1.0;\n\
22/07/2019 05:40:00;115;221.0;16;18.0;0.0;4.0;4854.678;-13036.411;270;500;300.0;28.7;-1.0;\n\
22/07/2019 05:45:00;116;222.0;16;1.0;0.0;0.3;4853.100;-13035.200;270;500;500.0;28.9;-1.0;\n";

const PLD: &str = "PLD_REALTIMECLOCK;NAV_RESOURCE;NAV_DEPTH;GPCTD_CONDUCTIVITY;GPCTD_TEMPERATURE;GPCTD_PRESSURE;GPCTD_DOF;\n\
08/09/2020 18:22:08.315;117;9.744;3.66980;14.1268;3.98;;\n\
08/09/2020 18:22:08.326;117;9.744;;;;;\n\
08/09/2020 18:22:10.500;117;9.1;3.67;14.12;3.5;;\n\
08/09/2020 18:25:10.500;100;120.0;4.10;13.02;121.0;;\n";

const SEAPAYLOAD: &str = "\
id=sea999
maindatalogger.period=0

[J2]
used=yes
device=GPCTD

[J3]
used=no
device=METS

[GPCTD]
cfg.WarmUpPeriod = 2
cfg.phaseswitch = 1
acq.1.depth = 200
acq.1.period = 0
acq.1.phase = 101
acq.1.yo = 1
acq.2.depth = 1000
acq.2.period = 10
acq.2.phase = 001
acq.2.yo = 2
";

fn msn_options() -> MsnOptions {
    MsnOptions::new(
        "2024-05-01T08:00:00Z".parse().unwrap(),
        GeoPoint::new(43.05, 5.95),
        "li-ion-standard",
    )
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

/// A small current file as glidepath writes it: the seed of the NetCDF cases.
fn netcdf_seed() -> &'static [u8] {
    static SEED: OnceLock<Vec<u8>> = OnceLock::new();
    SEED.get_or_init(|| {
        use glidepath::env::grid::Axis;
        use glidepath::env::grid::currents::GridCurrentField;
        let time = Axis::new("time", vec![1.7e9, 1.7e9 + 86_400.0]).unwrap();
        let depth = Axis::new("depth", vec![0.5, 100.0]).unwrap();
        let lat = Axis::new("latitude", vec![43.0, 43.5, 44.0]).unwrap();
        let lon = Axis::new("longitude", vec![7.0, 7.5, 8.0, 8.5]).unwrap();
        let n = 2 * 2 * 3 * 4;
        let east: Vec<f32> = (0..n).map(|i| 0.01 * i as f32).collect();
        let north: Vec<f32> = (0..n).map(|i| -0.005 * i as f32).collect();
        let field = GridCurrentField::new(time, depth, lat, lon, east, north).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("seed.nc");
        glidepath::env::netcdf::export::write_currents(&field, &path, "fuzz seed").unwrap();
        std::fs::read(&path).unwrap()
    })
}

/// An error must say something a person can act on.
fn says_something(e: impl std::fmt::Display) -> Result<(), TestCaseError> {
    let message = e.to_string();
    prop_assert!(message.trim().len() >= 8, "a mute error: {message:?}");
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_plan_files_give_a_plan_or_an_error(edits in edits(), which in 0usize..3) {
        let (seed, format) = [
            (PLAN_TOML, PlanFormat::Toml),
            (PLAN_JSON, PlanFormat::Json),
            (PLAN_ZONES, PlanFormat::Toml),
        ][which];
        let bytes = mutate(seed.as_bytes(), &edits);
        match MissionPlan::parse(&text(&bytes), format, "fuzzed plan") {
            Ok(plan) => match plan.validate(vehicle(), "fuzzed plan") {
                Ok(resolved) => prop_assert!(!resolved.segments.is_empty()),
                Err(e) => says_something(e)?,
            },
            Err(e) => says_something(e)?,
        }
    }

    #[test]
    fn mutated_mission_files_give_a_plan_or_an_error(edits in edits()) {
        let bytes = mutate(MSN.as_bytes(), &edits);
        match read_msn(&text(&bytes), "fuzzed.msn", &msn_options()) {
            Ok(r) => {
                prop_assert!(!r.plan.waypoints.is_empty());
                if let Err(e) = r.plan.validate(vehicle(), "fuzzed.msn") {
                    says_something(e)?;
                }
            }
            Err(e) => says_something(e)?,
        }
    }

    #[test]
    fn mutated_navigation_logs_give_records_or_an_error(edits in edits(), zipped in any::<bool>()) {
        let mut bytes = mutate(GLI.as_bytes(), &edits);
        if zipped {
            // Mutate the compressed stream too, as a broken transfer would.
            bytes = mutate(&gzip(GLI.as_bytes()), &edits);
        }
        match decode_log("fuzzed.gli.sub.3", &bytes) {
            Ok(text) => match gli::parse_gli(&text, "fuzzed.gli.sub.3") {
                Ok(records) => {
                    for r in &records {
                        prop_assert!(r.time_s.is_finite() && r.depth_m.is_finite());
                    }
                    // What the service does with a file: its cycle, judged by the vehicle.
                    let _ = glidepath::vehicle::seaexplorer::telemetry::navigation_cycle(
                        &records, 3, &[], vehicle(),
                    );
                }
                Err(e) => says_something(e)?,
            },
            Err(e) => says_something(e)?,
        }
    }

    #[test]
    fn mutated_payload_logs_give_samples_or_an_error(edits in edits()) {
        let bytes = mutate(PLD.as_bytes(), &edits);
        match pld::parse_pld1_ctd(&text(&bytes), "fuzzed.pld1.sub.3") {
            Ok(samples) => {
                let densities =
                    glidepath::vehicle::seaexplorer::telemetry::payload_densities(&samples);
                for d in densities {
                    prop_assert!(d.density_kg_m3.is_finite() && d.depth_m.is_finite());
                }
            }
            Err(e) => says_something(e)?,
        }
    }

    #[test]
    fn mutated_payload_configurations_give_a_profile_or_an_error(edits in edits()) {
        let bytes = mutate(SEAPAYLOAD.as_bytes(), &edits);
        match seapayload::read_seapayload(&text(&bytes), "fuzzed seapayload.cfg") {
            Ok((profile, _notes)) => prop_assert!(!profile.name.is_empty()),
            Err(e) => says_something(e)?,
        }
    }

    #[test]
    fn mutated_netcdf_files_give_a_field_or_an_error(edits in edits(), in_header in any::<bool>()) {
        let seed = netcdf_seed();
        // Most edits land in the header, where a reader decides what to trust.
        let bytes = if in_header {
            let header = 600.min(seed.len());
            let mut b = mutate(&seed[..header], &edits);
            b.extend_from_slice(&seed[header..]);
            b
        } else {
            mutate(seed, &edits)
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fuzzed.nc");
        std::fs::write(&path, &bytes).unwrap();
        match glidepath::env::netcdf::inspect(&path) {
            Ok(_) => {
                let window = glidepath::env::netcdf::currents::Window { region: None, time: None };
                if let Err(e) = glidepath::env::netcdf::currents::load_currents(
                    std::slice::from_ref(&path), None, None, window,
                ) {
                    says_something(e)?;
                }
            }
            Err(e) => says_something(e)?,
        }
    }
}

#[test]
fn the_seeds_themselves_are_valid() {
    for (seed, format) in [
        (PLAN_TOML, PlanFormat::Toml),
        (PLAN_JSON, PlanFormat::Json),
        (PLAN_ZONES, PlanFormat::Toml),
    ] {
        let plan = MissionPlan::parse(seed, format, "seed").unwrap();
        plan.validate(vehicle(), "seed").unwrap();
    }
    read_msn(MSN, "seed.msn", &msn_options()).unwrap();
    let records = gli::parse_gli(GLI, "seed.gli").unwrap();
    assert_eq!(records.len(), 7);
    assert_eq!(
        decode_log("seed.gli.sub.3", &gzip(GLI.as_bytes())).unwrap(),
        GLI
    );
    // The row without CTD values is not a sample.
    assert_eq!(pld::parse_pld1_ctd(PLD, "seed.pld1").unwrap().len(), 3);
    seapayload::read_seapayload(SEAPAYLOAD, "seed.cfg").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seed.nc");
    std::fs::write(&path, netcdf_seed()).unwrap();
    glidepath::env::netcdf::inspect(&path).unwrap();
}
