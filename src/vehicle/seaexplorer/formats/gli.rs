//! SeaExplorer navigation files (`.gli.sub.N`, `.gli.raw.N`): one row every 10–20 s (`sub`) or
//! faster (`raw`) with the phase, attitude, depth, position and buoyancy engine of the glider.
//!
//! Columns are found by header name, so firmware versions that add, drop or reorder columns
//! parse. Only `Timestamp`, `NavState` and `Depth` are required; every other column is
//! optional, and an empty field is "no value". A row cut short (a file truncated mid-write)
//! is skipped; a value that is there but unreadable is an error naming the line and column.

use super::{LogError, Row, bad_value, optional_number, split_log, timestamp_s};

/// One row of a `.gli` navigation file. Fields other than time, phase and depth are `None`
/// when the file has no such column or the row leaves it empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavRecord {
    /// Seconds since the Unix epoch (the logs are in UTC).
    pub time_s: f64,
    /// The phase code (`NavState`: 100 descent, 117 ascent, 110/118 inflections, 115/116
    /// surfacing and surface, 105 set-up).
    pub nav_state: u16,
    /// Metres, positive down.
    pub depth_m: f64,
    /// Degrees; magnetic unless `declination_deg` is added.
    pub heading_deg: Option<f64>,
    pub declination_deg: Option<f64>,
    /// Degrees, negative nose down.
    pub pitch_deg: Option<f64>,
    pub roll_deg: Option<f64>,
    /// Degrees. The last GPS fix, held while underwater, unless `dead_reckoning` is `true`.
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    /// `DeadReckoning` (some firmware): `true` when this row's position is the glider's own
    /// dead-reckoned estimate rather than a GPS fix.
    pub dead_reckoning: Option<bool>,
    pub desired_heading_deg: Option<f64>,
    pub ballast_cmd_cc: Option<f64>,
    pub ballast_pos_cc: Option<f64>,
    /// Battery voltage, V.
    pub voltage_v: Option<f64>,
    /// Altimeter range to the seabed, m; `None` without a bottom lock (logged as −1).
    pub altitude_m: Option<f64>,
}

impl NavRecord {
    /// The row's phase, when its `NavState` is one the simulator models (105, set-up, is not).
    pub fn phase(&self) -> Option<crate::vehicle::Phase> {
        crate::vehicle::Phase::from_code(self.nav_state)
    }
}

/// Converts an NMEA `DDMM.mmm` coordinate (negative west/south) to degrees.
pub fn nmea_to_degrees(value: f64) -> f64 {
    let magnitude = value.abs();
    let degrees = (magnitude / 100.0).trunc();
    value.signum() * (degrees + (magnitude - degrees * 100.0) / 60.0)
}

/// The optional numeric columns, by header name.
#[derive(Clone, Copy)]
enum Field {
    Heading,
    Declination,
    Pitch,
    Roll,
    Lat,
    Lon,
    DeadReckoning,
    DesiredHeading,
    BallastCmd,
    BallastPos,
    Voltage,
    Altitude,
}

const OPTIONAL: [(&str, Field); 12] = [
    ("Heading", Field::Heading),
    ("Declination", Field::Declination),
    ("Pitch", Field::Pitch),
    ("Roll", Field::Roll),
    ("Lat", Field::Lat),
    ("Lon", Field::Lon),
    ("DeadReckoning", Field::DeadReckoning),
    ("DesiredH", Field::DesiredHeading),
    ("BallastCmd", Field::BallastCmd),
    ("BallastPos", Field::BallastPos),
    ("Voltage", Field::Voltage),
    ("Altitude", Field::Altitude),
];

/// Parses a `.gli` file's text; `origin` (the file's path) names it in errors.
pub fn parse_gli(text: &str, origin: &str) -> Result<Vec<NavRecord>, LogError> {
    let (header, rows) = split_log(text, origin)?;
    let required = |column: &'static str| {
        header
            .column(column)
            .ok_or_else(|| LogError::MissingColumn {
                origin: origin.into(),
                column,
            })
    };
    let c_time = required("Timestamp")?;
    let c_state = required("NavState")?;
    let c_depth = required("Depth")?;
    let optional: Vec<(usize, &str, Field)> = OPTIONAL
        .iter()
        .filter_map(|&(name, field)| header.column(name).map(|c| (c, name, field)))
        .collect();
    // A row must reach every column read from it; shorter rows are cut short.
    let last = optional
        .iter()
        .map(|(c, _, _)| *c)
        .chain([c_time, c_state, c_depth])
        .max()
        .unwrap_or(0);
    let mut records = Vec::new();
    for row in rows {
        if row.fields.len() <= last {
            continue;
        }
        records.push(parse_row(
            &row, c_time, c_state, c_depth, &optional, origin,
        )?);
    }
    Ok(records)
}

fn parse_row(
    row: &Row<'_>,
    c_time: usize,
    c_state: usize,
    c_depth: usize,
    optional: &[(usize, &str, Field)],
    origin: &str,
) -> Result<NavRecord, LogError> {
    let time_s = timestamp_s(row, c_time, "Timestamp", origin)?;
    let state = row.get(c_state).unwrap_or_default();
    let nav_state = state.parse::<u16>().map_err(|_| {
        bad_value(
            row,
            c_state,
            "NavState",
            origin,
            format!("'{state}' is not a phase code"),
        )
    })?;
    let depth_m = optional_number(row, c_depth, "Depth", origin)?.ok_or_else(|| {
        bad_value(
            row,
            c_depth,
            "Depth",
            origin,
            "no depth (the column is required)".into(),
        )
    })?;
    let mut r = NavRecord {
        time_s,
        nav_state,
        depth_m,
        heading_deg: None,
        declination_deg: None,
        pitch_deg: None,
        roll_deg: None,
        lat_deg: None,
        lon_deg: None,
        dead_reckoning: None,
        desired_heading_deg: None,
        ballast_cmd_cc: None,
        ballast_pos_cc: None,
        voltage_v: None,
        altitude_m: None,
    };
    for &(column, name, field) in optional {
        let Some(v) = optional_number(row, column, name, origin)? else {
            continue;
        };
        let out_of_range =
            |what: &str| bad_value(row, column, name, origin, format!("{v} is not {what}"));
        match field {
            Field::Heading => r.heading_deg = Some(v),
            Field::Declination => r.declination_deg = Some(v),
            Field::Pitch => r.pitch_deg = Some(v),
            Field::Roll => r.roll_deg = Some(v),
            Field::Lat => {
                let deg = nmea_to_degrees(v);
                if deg.abs() > 90.0 {
                    return Err(out_of_range("an NMEA DDMM.mmm latitude"));
                }
                r.lat_deg = Some(deg);
            }
            Field::Lon => {
                let deg = nmea_to_degrees(v);
                if deg.abs() > 180.0 {
                    return Err(out_of_range("an NMEA DDMM.mmm longitude"));
                }
                r.lon_deg = Some(deg);
            }
            Field::DeadReckoning => {
                r.dead_reckoning = if v == 0.0 {
                    Some(false)
                } else if v == 1.0 {
                    Some(true)
                } else {
                    return Err(out_of_range("a dead-reckoning flag (0 or 1)"));
                }
            }
            Field::DesiredHeading => r.desired_heading_deg = Some(v),
            Field::BallastCmd => r.ballast_cmd_cc = Some(v),
            Field::BallastPos => r.ballast_pos_cc = Some(v),
            Field::Voltage => r.voltage_v = Some(v),
            // −1 is "no bottom lock"; no altimeter measures a negative range.
            Field::Altitude => r.altitude_m = (v >= 0.0).then_some(v),
        }
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const SAMPLE: &str = "Timestamp;NavState;SecurityLevel;Heading;Declination;Pitch;Roll;Depth;Temperature;Pa;Lat;Lon;DesiredH;BallastCmd;BallastPos;LinCmd;LinPos;AngCmd;AngPos;Voltage;Altitude;\n\
22/07/2019 03:07:20;100;0;218.23;16;-19.21;-6.74;208.5;11.80;70223;4854.678;-13036.411;270;-500;-495.0;70;69.7;-21;-21.7;28.8;-1.0;\n\
22/07/2019 03:07:40;100;0;219.73;16;-19.36;-6.68;211.1;11.70;70228;4854.678;-13036.411;270;-500;-495.0;70;69.7;-21;-21.7;28.8;37.5;\n\
22/07/2019 03:08:00;100;0;220.5";

    #[test]
    fn parses_rows_and_skips_a_truncated_tail() {
        let r = parse_gli(SAMPLE, "sample").unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].nav_state, 100);
        assert_eq!(r[1].time_s - r[0].time_s, 20.0);
        assert_eq!(r[0].time_s, 1_563_764_840.0, "2019-07-22T03:07:20Z");
        assert!((r[0].lat_deg.unwrap() - (48.0 + 54.678 / 60.0)).abs() < 1e-12);
        assert!((r[0].lon_deg.unwrap() + (130.0 + 36.411 / 60.0)).abs() < 1e-12);
        assert_eq!(r[0].ballast_pos_cc, Some(-495.0));
        assert_eq!(r[0].ballast_cmd_cc, Some(-500.0));
        assert_eq!(r[0].roll_deg, Some(-6.74));
        assert_eq!(r[0].pitch_deg, Some(-19.21));
        assert_eq!(r[0].heading_deg, Some(218.23));
        assert_eq!(r[0].declination_deg, Some(16.0));
        assert_eq!(r[0].desired_heading_deg, Some(270.0));
        assert_eq!(r[0].voltage_v, Some(28.8));
        assert_eq!(r[0].depth_m, 208.5);
        assert_eq!(r[0].dead_reckoning, None, "no DeadReckoning column");
        assert_eq!(r[0].altitude_m, None, "-1: no bottom lock");
        assert_eq!(r[1].altitude_m, Some(37.5));
    }

    #[test]
    fn only_time_phase_and_depth_are_required() {
        let r = parse_gli(
            "Depth;NavState;Timestamp\n12.5;117;01/02/2020 00:00:10\n",
            "f",
        )
        .unwrap();
        assert_eq!(r.len(), 1);
        assert_eq!((r[0].nav_state, r[0].depth_m), (117, 12.5));
        assert_eq!(
            (
                r[0].pitch_deg,
                r[0].ballast_pos_cc,
                r[0].lat_deg,
                r[0].voltage_v
            ),
            (None, None, None, None)
        );
        for (header, missing) in [
            ("NavState;Depth", "Timestamp"),
            ("Timestamp;Depth;Pitch", "NavState"),
            ("Timestamp;NavState;Pitch", "Depth"),
        ] {
            let err = parse_gli(&format!("{header}\n"), "f.gli").unwrap_err();
            assert_eq!(
                err,
                LogError::MissingColumn {
                    origin: "f.gli".into(),
                    column: missing
                }
            );
        }
    }

    #[test]
    fn empty_optional_fields_are_none() {
        let text = "Timestamp;NavState;Pitch;Depth;Lat;Lon;BallastPos;Voltage;Altitude\n\
                    01/02/2020 00:00:10;100;;30.0;;;;NaN;\n";
        let r = parse_gli(text, "f").unwrap();
        assert_eq!(r.len(), 1);
        assert_eq!(
            (
                r[0].pitch_deg,
                r[0].lat_deg,
                r[0].lon_deg,
                r[0].ballast_pos_cc
            ),
            (None, None, None, None)
        );
        assert_eq!((r[0].voltage_v, r[0].altitude_m), (None, None));
    }

    #[test]
    fn the_dead_reckoning_flag_after_lon_is_read() {
        let text = "Timestamp;NavState;Depth;Lat;Lon;DeadReckoning;Voltage;\n\
                    01/02/2020 00:00:10;100;30.0;4330.000;730.000;0;28.1;\n\
                    01/02/2020 00:00:30;100;33.0;4330.120;730.050;1;28.1;\n\
                    01/02/2020 00:00:50;100;36.0;4330.120;730.050;;28.1;\n";
        let r = parse_gli(text, "f").unwrap();
        assert_eq!(
            r.iter().map(|r| r.dead_reckoning).collect::<Vec<_>>(),
            [Some(false), Some(true), None]
        );
        assert_eq!(r[0].lat_deg, Some(43.5));
        assert_eq!(r[0].lon_deg, Some(7.5));
        assert_eq!(
            r[2].voltage_v,
            Some(28.1),
            "the columns after it still line up"
        );
        let bad = text.replace(";1;28.1", ";2;28.1");
        let err = parse_gli(&bad, "f").unwrap_err().to_string();
        assert!(
            err.contains("line 3") && err.contains("column 6") && err.contains("DeadReckoning"),
            "{err}"
        );
    }

    #[test]
    fn crlf_bom_and_trailing_separators_are_tolerated() {
        let unix = parse_gli(SAMPLE, "f").unwrap();
        let windows = format!("\u{feff}{}", SAMPLE.replace('\n', "\r\n"));
        assert_eq!(parse_gli(&windows, "f").unwrap(), unix);
        // Rows without the trailing ';' the header has, and the other way round.
        let no_trailing = SAMPLE.replace(";\n", "\n");
        assert_eq!(parse_gli(&no_trailing, "f").unwrap(), unix);
        let header_without = SAMPLE.replacen("Altitude;\n", "Altitude\n", 1);
        assert_eq!(parse_gli(&header_without, "f").unwrap(), unix);
    }

    #[test]
    fn unreadable_values_name_the_file_line_and_column() {
        assert!(matches!(parse_gli("", "f"), Err(LogError::Empty { .. })));
        let cases = [
            ("208.5", "deep", "column 8 ('Depth')"),
            ("-19.21", "-19,21", "column 6 ('Pitch')"),
            ("28.8;-1.0", "28.8V;-1.0", "column 20 ('Voltage')"),
            (
                "22/07/2019 03:07:20",
                "2019-07-22 03:07:20",
                "column 1 ('Timestamp')",
            ),
            (
                ";100;0;218.23",
                ";descent;0;218.23",
                "column 2 ('NavState')",
            ),
            (
                "4854.678;-13036.411;270;-500;-495.0;70;69.7;-21;-21.7;28.8;-1.0",
                "9954.678;-13036.411;270;-500;-495.0;70;69.7;-21;-21.7;28.8;-1.0",
                "column 11 ('Lat')",
            ),
            ("-495.0", "inf", "column 15 ('BallastPos')"),
        ];
        for (from, to, expect) in cases {
            let bad = SAMPLE.replacen(from, to, 1);
            assert_ne!(bad, SAMPLE, "{from}");
            let err = parse_gli(&bad, "dir/sea.gli.sub.3")
                .unwrap_err()
                .to_string();
            assert!(
                err.starts_with("dir/sea.gli.sub.3, line 2, ") && err.contains(expect),
                "{from} -> {to}: {err}"
            );
        }
        let no_depth = SAMPLE.replacen(";208.5;", ";;", 1);
        let err = parse_gli(&no_depth, "f").unwrap_err().to_string();
        assert!(err.contains("Depth") && err.contains("required"), "{err}");
    }

    fn field() -> impl Strategy<Value = String> {
        prop_oneof![
            Just(String::new()),
            Just("-1".to_string()),
            Just("NaN".to_string()),
            Just("22/07/2019 03:07:20".to_string()),
            (0u16..200).prop_map(|v| v.to_string()),
            any::<f64>().prop_map(|v| v.to_string()),
            (-20000.0f64..20000.0).prop_map(|v| format!("{v:.3}")),
            "[0-9/:. ;\r\u{feff}a-z-]{0,12}",
            any::<String>(),
        ]
    }

    proptest! {
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
            let text = super::super::decode_log("random.gli.sub.1", &bytes);
            if let Ok(text) = text {
                let _ = parse_gli(&text, "random.gli.sub.1");
            }
            let _ = super::super::decode_log("random.gli.sub.1.gz", &bytes);
        }

        #[test]
        fn random_rows_under_a_real_header_never_panic(
            columns in proptest::sample::subsequence(
                vec!["Timestamp", "NavState", "Heading", "Declination", "Pitch", "Roll", "Depth",
                     "Lat", "Lon", "DeadReckoning", "DesiredH", "BallastCmd", "BallastPos",
                     "Voltage", "Altitude", "Temperature", ""],
                0..17,
            ).prop_shuffle(),
            rows in proptest::collection::vec(proptest::collection::vec(field(), 0..18), 0..12),
            crlf in any::<bool>(),
        ) {
            let end = if crlf { "\r\n" } else { "\n" };
            let mut text = columns.join(";");
            for row in &rows {
                text.push_str(end);
                text.push_str(&row.join(";"));
            }
            match parse_gli(&text, "p.gli") {
                Ok(records) => {
                    prop_assert!(records.len() <= rows.len());
                    for r in records {
                        prop_assert!(r.time_s.is_finite() && r.depth_m.is_finite());
                        prop_assert!(r.lat_deg.is_none_or(|v| v.abs() <= 90.0));
                        prop_assert!(r.altitude_m.is_none_or(|v| v >= 0.0));
                    }
                }
                Err(e) => prop_assert!(e.to_string().starts_with("p.gli")),
            }
        }
    }
}
