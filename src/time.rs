//! Times as the library keeps them (seconds since the Unix epoch, UTC) written as RFC 3339, in
//! one place for every output: reports, inspections, the service and the client.

use chrono::{DateTime, SecondsFormat, Utc};

fn format(time_s: f64, precision: SecondsFormat) -> String {
    // NaN would cast to 0 and read as 1970: no time at all must not look like one.
    time_s
        .is_finite()
        .then(|| DateTime::<Utc>::from_timestamp_millis((time_s * 1000.0).round() as i64))
        .flatten()
        .map(|t| t.to_rfc3339_opts(precision, true))
        // Beyond chrono's range (or NaN): still say what the number was.
        .unwrap_or_else(|| format!("{time_s:e} s"))
}

/// `2024-03-01T06:00:00Z`: whole seconds.
pub fn rfc3339(time_s: f64) -> String {
    format(time_s, SecondsFormat::Secs)
}

/// `2024-03-01T06:00:00.250Z`: milliseconds, for reports a receiver matches exactly.
pub fn rfc3339_millis(time_s: f64) -> String {
    format(time_s, SecondsFormat::Millis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_written_in_utc_to_the_second_or_millisecond() {
        assert_eq!(rfc3339(1_709_272_800.0), "2024-03-01T06:00:00Z");
        assert_eq!(rfc3339(1_709_272_800.4), "2024-03-01T06:00:00Z");
        assert_eq!(rfc3339_millis(1_709_272_800.25), "2024-03-01T06:00:00.250Z");
        assert_eq!(rfc3339(f64::NAN), "NaN s");
        assert_eq!(rfc3339(-1e20), "-1e20 s");
        assert_eq!(rfc3339(1e300), "1e300 s");
    }
}
