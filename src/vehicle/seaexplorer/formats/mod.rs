//! The SeaExplorer's own file formats, as the glider writes and sends them: one navigation
//! file (`.gli`, see [`gli`]) and one payload file (`.pld1`, see [`pld`]) per surfacing cycle,
//! `;`-separated text with a header line, plain or gzipped.
//!
//! This module names the files ([`log_name`]: mission, cycle, navigation or payload, decimated
//! `sub` or full-rate `raw`) and turns their bytes into text ([`decode_log`]); the parsers are
//! pure functions of that text. Nothing here touches the file system: `crate::io` reads the
//! files. Every error names the file, and where it applies the line and the column.

pub mod gli;
pub mod pld;

pub use gli::{NavRecord, nmea_to_degrees, parse_gli};
pub use pld::{CtdSample, parse_pld1_ctd};

use std::io::Read;

/// The first two bytes of every gzip stream (RFC 1952).
pub const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Largest text a compressed log may expand to, bytes. A full-rate payload file of a long
/// cycle is tens of MB; anything beyond this is not a glider log (or is a decompression bomb).
pub const MAX_DECOMPRESSED_BYTES: u64 = 1 << 30;

/// Everything that can be wrong with a log's bytes or text.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LogError {
    #[error("{origin}: empty file, expected a header line")]
    Empty { origin: String },
    #[error("{origin}: the header has no '{column}' column")]
    MissingColumn {
        origin: String,
        column: &'static str,
    },
    /// `line` and `column` count from 1 (`column` is the field's position in the row).
    #[error("{origin}, line {line}, column {column} ('{name}'): {message}")]
    BadValue {
        origin: String,
        line: usize,
        column: usize,
        name: String,
        message: String,
    },
    #[error("{origin}: {message}")]
    Compressed { origin: String, message: String },
}

/// Whether a log holds the navigation (`.gli`) or the payload (`.pld1`) of a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LogKind {
    Navigation,
    Payload,
}

/// Which copy of a cycle's log: `sub`, the decimated subset sent over Iridium at each
/// surfacing, or `raw`, the full-rate file recovered from the glider afterwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LogRate {
    Sub,
    Raw,
}

/// What a SeaExplorer log's file name says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogName {
    /// Glider and mission, e.g. `sea035.12`.
    pub mission: String,
    /// Surfacing cycle (the numeric suffix).
    pub cycle: u32,
    pub kind: LogKind,
    pub rate: LogRate,
    /// The name ends in `.gz`.
    pub gzipped: bool,
}

/// Splits `sea035.12.gli.sub.38[.gz]` into mission `sea035.12`, cycle 38, navigation, `sub`.
/// `.pld1.` files are payload logs, `.raw.` the full-rate copies. `None` for any other name
/// (mission files, event logs, notes).
pub fn log_name(file_name: &str) -> Option<LogName> {
    let (stem, gzipped) = match file_name.strip_suffix(".gz") {
        Some(stem) => (stem, true),
        None => (file_name, false),
    };
    let (head, cycle) = stem.rsplit_once('.')?;
    if cycle.is_empty() || !cycle.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let cycle: u32 = cycle.parse().ok()?;
    for (suffix, kind, rate) in [
        (".gli.sub", LogKind::Navigation, LogRate::Sub),
        (".gli.raw", LogKind::Navigation, LogRate::Raw),
        (".pld1.sub", LogKind::Payload, LogRate::Sub),
        (".pld1.raw", LogKind::Payload, LogRate::Raw),
    ] {
        let Some(mission) = head.strip_suffix(suffix) else {
            continue;
        };
        if !mission.is_empty() {
            return Some(LogName {
                mission: mission.to_string(),
                cycle,
                kind,
                rate,
                gzipped,
            });
        }
    }
    None
}

/// Turns the bytes of a log as the glider sends it into text: gunzipped when `origin` (the
/// file's name or path) ends in `.gz` or the bytes start with the gzip magic, else taken as
/// text. Bytes that are not UTF-8 become U+FFFD (the logs are ASCII). A truncated or corrupt
/// gzip stream is an error naming `origin`.
pub fn decode_log(origin: &str, bytes: &[u8]) -> Result<String, LogError> {
    decode_log_within(origin, bytes, MAX_DECOMPRESSED_BYTES)
}

/// [`decode_log`] with a smaller bound on the decompressed text, bytes: a server takes files
/// from the network and must not be made to expand one into gigabytes.
pub fn decode_log_within(
    origin: &str,
    bytes: &[u8],
    max_text_bytes: u64,
) -> Result<String, LogError> {
    let max_text_bytes = max_text_bytes.min(MAX_DECOMPRESSED_BYTES);
    if !(origin.ends_with(".gz") || bytes.starts_with(&GZIP_MAGIC)) {
        return Ok(String::from_utf8_lossy(bytes).into_owned());
    }
    let fail = |message: String| LogError::Compressed {
        origin: origin.to_string(),
        message,
    };
    if !bytes.starts_with(&GZIP_MAGIC) {
        return Err(fail(
            "named .gz but is not gzip data (it does not start with the gzip magic bytes 1f 8b)"
                .into(),
        ));
    }
    let mut text = Vec::new();
    // Several members one after the other (a log appended to while compressed) are one text.
    flate2::read::MultiGzDecoder::new(bytes)
        .take(max_text_bytes + 1)
        .read_to_end(&mut text)
        .map_err(|e| {
            fail(format!(
                "truncated or corrupt gzip data after {} decompressed bytes ({e})",
                text.len()
            ))
        })?;
    if text.len() as u64 > max_text_bytes {
        return Err(fail(format!(
            "decompresses to more than {} MiB: not a glider log",
            max_text_bytes >> 20
        )));
    }
    Ok(String::from_utf8_lossy(&text).into_owned())
}

/// The header of a `;`-separated log: column names in order.
pub(crate) struct Header<'a> {
    names: Vec<&'a str>,
}

impl Header<'_> {
    /// Position of a column (the first of that name).
    pub(crate) fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| *n == name)
    }
}

/// One data row: its 1-based line number and its fields, trimmed.
pub(crate) struct Row<'a> {
    pub line: usize,
    pub fields: Vec<&'a str>,
}

impl Row<'_> {
    /// The field of a column, `None` when the row stops before it.
    pub(crate) fn get(&self, column: usize) -> Option<&str> {
        self.fields.get(column).copied()
    }
}

/// Splits a log's text into its header (the first non-empty line) and the non-empty rows after
/// it. Tolerates a UTF-8 byte-order mark, CRLF line ends, and a trailing `;` on any line.
pub(crate) fn split_log<'a>(
    text: &'a str,
    origin: &str,
) -> Result<(Header<'a>, impl Iterator<Item = Row<'a>>), LogError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate();
    let header = lines
        .by_ref()
        .find(|(_, l)| !l.trim().is_empty())
        .ok_or_else(|| LogError::Empty {
            origin: origin.into(),
        })?
        .1;
    let mut names: Vec<&str> = header.split(';').map(str::trim).collect();
    while names.last().is_some_and(|n| n.is_empty()) {
        names.pop();
    }
    let first = names.first().copied().unwrap_or_default();
    let rows = lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(index, line)| Row {
            line: index + 1,
            fields: line.split(';').map(str::trim).collect(),
        })
        // A header repeated inside the file (logs concatenated by hand) is not data.
        .filter(move |row| row.fields.first() != Some(&first) || first.is_empty());
    Ok((Header { names }, rows))
}

/// A field as a number: `None` when empty or `NaN` (no value), an error naming the line and
/// column when it is anything else but a finite number.
pub(crate) fn optional_number(
    row: &Row<'_>,
    column: usize,
    name: &str,
    origin: &str,
) -> Result<Option<f64>, LogError> {
    let Some(text) = row.get(column) else {
        return Ok(None);
    };
    if text.is_empty() || text.eq_ignore_ascii_case("nan") {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(bad_value(
            row,
            column,
            name,
            origin,
            format!("'{text}' is not a number"),
        )),
    }
}

pub(crate) fn bad_value(
    row: &Row<'_>,
    column: usize,
    name: &str,
    origin: &str,
    message: String,
) -> LogError {
    LogError::BadValue {
        origin: origin.to_string(),
        line: row.line,
        column: column + 1,
        name: name.to_string(),
        message,
    }
}

/// Timestamps of both formats: `dd/mm/yyyy HH:MM:SS` with optional fractional seconds, UTC,
/// as seconds since the Unix epoch.
pub(crate) fn timestamp_s(
    row: &Row<'_>,
    column: usize,
    name: &str,
    origin: &str,
) -> Result<f64, LogError> {
    let text = row.get(column).unwrap_or_default();
    chrono::NaiveDateTime::parse_from_str(text, "%d/%m/%Y %H:%M:%S%.f")
        .map(|t| t.and_utc().timestamp_millis() as f64 / 1000.0)
        .map_err(|_| {
            bad_value(
                row,
                column,
                name,
                origin,
                format!("'{text}' is not a dd/mm/yyyy HH:MM:SS[.fff] time"),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_that_expands_beyond_the_bound_is_refused() {
        let bytes = gzip(&[b'x'; 10_000]);
        assert!(bytes.len() < 200);
        assert_eq!(
            decode_log_within("a.gz", &bytes, 20_000).unwrap().len(),
            10_000
        );
        let err = decode_log_within("a.gz", &bytes, 1_000)
            .unwrap_err()
            .to_string();
        assert!(err.contains("a.gz") && err.contains("more than"), "{err}");
    }
    use std::io::Write;

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(bytes).unwrap();
        e.finish().unwrap()
    }

    #[test]
    fn log_names_split_into_mission_cycle_kind_and_rate() {
        let n = log_name("sea035.12.gli.sub.38").unwrap();
        assert_eq!(
            (n.mission.as_str(), n.cycle, n.kind, n.rate, n.gzipped),
            ("sea035.12", 38, LogKind::Navigation, LogRate::Sub, false)
        );
        let n = log_name("sea046.45.gli.raw.10.gz").unwrap();
        assert_eq!(
            (n.mission.as_str(), n.cycle, n.kind, n.rate, n.gzipped),
            ("sea046.45", 10, LogKind::Navigation, LogRate::Raw, true)
        );
        let n = log_name("sea046.45.pld1.raw.10.gz").unwrap();
        assert_eq!((n.kind, n.rate), (LogKind::Payload, LogRate::Raw));
        assert_eq!(
            log_name("sea046.45.pld1.sub.7").unwrap().kind,
            LogKind::Payload
        );
        for other in [
            "notes.txt",
            "sea.0.gli.evt.1",
            "sea.msn",
            ".gli.sub.3",
            "sea035.12.gli.sub.",
            "sea035.12.gli.sub.+3",
            "sea035.12.gli.sub.99999999999",
            "sea035.12.gli.sub.3.bz2",
        ] {
            assert_eq!(log_name(other), None, "{other}");
        }
    }

    #[test]
    fn plain_text_passes_through_and_gzip_is_detected_by_name_or_magic() {
        assert_eq!(decode_log("a.gli.sub.1", b"A;B\n").unwrap(), "A;B\n");
        let packed = gzip(b"Timestamp;NavState\n");
        assert_eq!(
            decode_log("a.gli.sub.1.gz", &packed).unwrap(),
            "Timestamp;NavState\n"
        );
        // Unpacked on the way but named as sent, or packed without the suffix: both read.
        assert_eq!(
            decode_log("a.gli.sub.1", &packed).unwrap(),
            "Timestamp;NavState\n"
        );
        let mut two = gzip(b"A;B\n1;");
        two.extend(gzip(b"2\n"));
        assert_eq!(decode_log("two.gz", &two).unwrap(), "A;B\n1;2\n");
        assert_eq!(decode_log("x", &[0x41, 0xff, 0x42]).unwrap(), "A\u{fffd}B");
    }

    #[test]
    fn truncated_or_corrupt_gzip_is_an_error_naming_the_file() {
        let packed = gzip("Timestamp;NavState;Depth\n".repeat(50).as_bytes());
        for cut in [0, 1, 2, 5, 10, packed.len() / 2, packed.len() - 1] {
            let err = decode_log("dir/sea.gli.sub.4.gz", &packed[..cut]).unwrap_err();
            let text = err.to_string();
            assert!(
                text.starts_with("dir/sea.gli.sub.4.gz: ") && text.contains("gzip"),
                "cut at {cut}: {text}"
            );
        }
        let mut corrupt = packed.clone();
        let middle = corrupt.len() / 2;
        corrupt[middle] ^= 0x55;
        let crc = corrupt.len() - 6;
        let mut bad_crc = packed.clone();
        bad_crc[crc] ^= 0x01;
        for bytes in [corrupt, bad_crc] {
            assert!(matches!(
                decode_log("c.gz", &bytes),
                Err(LogError::Compressed { .. })
            ));
        }
        let err = decode_log("plain.gli.sub.1.gz", b"Timestamp;NavState\n").unwrap_err();
        assert!(err.to_string().contains("not gzip data"), "{err}");
    }

    #[test]
    fn headers_tolerate_a_bom_crlf_and_trailing_separators() {
        let (header, rows) = split_log("\u{feff}A;B;\r\n\r\n1;2;\r\nA;B;\r\n3;4\r\n", "f").unwrap();
        assert_eq!(header.names, ["A", "B"]);
        let rows: Vec<_> = rows.collect();
        assert_eq!(rows.len(), 2, "the repeated header is skipped");
        assert_eq!((rows[0].line, rows[0].get(1)), (3, Some("2")));
        assert_eq!(
            (rows[1].line, rows[1].get(1), rows[1].get(2)),
            (5, Some("4"), None)
        );
        assert!(matches!(
            split_log(" \r\n\n", "f").err(),
            Some(LogError::Empty { .. })
        ));
    }
}
