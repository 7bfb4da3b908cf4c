//! SeaExplorer payload files (`.pld1.sub.N`, `.pld1.raw.N`): `PLD_REALTIMECLOCK`, the
//! navigation state copied in (`NAV_RESOURCE`, `NAV_DEPTH`, ...), then one column per sensor
//! channel; an empty field means the sensor did not sample on that row. Only the pumped CTD
//! (`GPCTD_*`) is read: the calibration's in-situ density comes from it.

use super::{LogError, optional_number, split_log, timestamp_s};

/// One sample of the payload's pumped CTD (`GPCTD_*` columns of a `.pld1` file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtdSample {
    /// Seconds since the Unix epoch (UTC), to the millisecond.
    pub time_s: f64,
    pub conductivity_s_per_m: f64,
    pub temperature_c: f64,
    pub pressure_dbar: f64,
}

/// Parses the CTD samples of a `.pld1` payload file's text; `origin` names it in errors. Rows
/// where the CTD did not sample (any of its three fields empty) and rows cut short are
/// skipped; a file without GPCTD columns gives no samples; a value that is there but
/// unreadable is an error naming the line and column.
pub fn parse_pld1_ctd(text: &str, origin: &str) -> Result<Vec<CtdSample>, LogError> {
    let (header, rows) = split_log(text, origin)?;
    let Some(c_time) = header.column("PLD_REALTIMECLOCK") else {
        return Err(LogError::MissingColumn {
            origin: origin.into(),
            column: "PLD_REALTIMECLOCK",
        });
    };
    let ctd = ["GPCTD_CONDUCTIVITY", "GPCTD_TEMPERATURE", "GPCTD_PRESSURE"];
    let (Some(c_cond), Some(c_temp), Some(c_pres)) = (
        header.column(ctd[0]),
        header.column(ctd[1]),
        header.column(ctd[2]),
    ) else {
        return Ok(Vec::new());
    };
    let last = c_time.max(c_cond).max(c_temp).max(c_pres);
    let mut out = Vec::new();
    for row in rows {
        if row.fields.len() <= last {
            continue;
        }
        let mut values = [0.0; 3];
        let mut sampled = true;
        for (value, (&column, name)) in values
            .iter_mut()
            .zip([c_cond, c_temp, c_pres].iter().zip(ctd))
        {
            match optional_number(&row, column, name, origin)? {
                Some(v) => *value = v,
                None => sampled = false,
            }
        }
        if !sampled {
            continue;
        }
        let time_s = timestamp_s(&row, c_time, "PLD_REALTIMECLOCK", origin)?;
        out.push(CtdSample {
            time_s,
            conductivity_s_per_m: values[0],
            temperature_c: values[1],
            pressure_dbar: values[2],
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const SAMPLE: &str = "PLD_REALTIMECLOCK;NAV_RESOURCE;NAV_DEPTH;GPCTD_CONDUCTIVITY;GPCTD_TEMPERATURE;GPCTD_PRESSURE;GPCTD_DOF;\n\
08/09/2020 18:22:08.315;117;9.744;3.66980;14.1268;3.98;;\n\
08/09/2020 18:22:08.326;117;9.744;;;;;\n\
08/09/2020 18:22:10.500;117;9.1;3.67;14.12;3.5;;\n";

    #[test]
    fn ctd_samples_skip_rows_where_the_sensor_was_off() {
        let s = parse_pld1_ctd(SAMPLE, "p").unwrap();
        assert_eq!(s.len(), 2);
        assert!((s[1].time_s - s[0].time_s - 2.185).abs() < 1e-6);
        assert_eq!(
            (
                s[0].conductivity_s_per_m,
                s[0].temperature_c,
                s[0].pressure_dbar
            ),
            (3.6698, 14.1268, 3.98)
        );
    }

    #[test]
    fn a_payload_without_a_ctd_has_no_samples_and_crlf_reads() {
        let text =
            "PLD_REALTIMECLOCK;NAV_DEPTH;FLBBCD_CHL_COUNT\n08/09/2020 18:22:08.315;9.7;100\n";
        assert_eq!(parse_pld1_ctd(text, "p").unwrap(), []);
        let crlf = format!("\u{feff}{}", SAMPLE.replace('\n', "\r\n"));
        assert_eq!(
            parse_pld1_ctd(&crlf, "p").unwrap(),
            parse_pld1_ctd(SAMPLE, "p").unwrap()
        );
        let err = parse_pld1_ctd("NAV_DEPTH;GPCTD_PRESSURE\n", "p.pld1").unwrap_err();
        assert!(err.to_string().contains("PLD_REALTIMECLOCK"), "{err}");
    }

    #[test]
    fn unreadable_ctd_values_name_the_line_and_column() {
        let bad = SAMPLE.replacen("14.12;", "14,12;", 1);
        let err = parse_pld1_ctd(&bad, "p.pld1").unwrap_err().to_string();
        assert!(
            err.starts_with("p.pld1, line 4, column 5 ('GPCTD_TEMPERATURE')"),
            "{err}"
        );
        let bad = SAMPLE.replacen("08/09/2020 18:22:10.500", "yesterday", 1);
        let err = parse_pld1_ctd(&bad, "p.pld1").unwrap_err().to_string();
        assert!(err.contains("line 4, column 1"), "{err}");
        // A CTD in air reads about zero, a little either side: a reading, not an error (the
        // density calculation drops it).
        let in_air = SAMPLE.replacen("3.67;", "-0.00108;", 1);
        assert_eq!(
            parse_pld1_ctd(&in_air, "p").unwrap()[1].conductivity_s_per_m,
            -0.00108
        );
    }

    proptest! {
        #[test]
        fn random_text_never_panics(text in "(PLD_REALTIMECLOCK;GPCTD_CONDUCTIVITY;GPCTD_TEMPERATURE;GPCTD_PRESSURE\n)?[0-9/:. ;\n\r-]{0,300}") {
            let _ = parse_pld1_ctd(&text, "p");
        }
    }
}
