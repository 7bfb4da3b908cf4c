//! Reading files from disk: the edge between the pure simulation core and the file system.
//!
//! SeaExplorer logs: [`read_seaexplorer_logs`] walks a directory tree (a download as the
//! glider's management system lays it out: `sub/`, `raw/`, one folder per mission, ...), finds
//! every navigation and payload file by its name, keeps one copy of each cycle (the full-rate
//! `raw` over the decimated `sub`) and pairs each navigation file with the payload file of the
//! same mission and cycle wherever it lies.

use crate::vehicle::seaexplorer::formats::{
    CtdSample, LogError, LogKind, LogName, LogRate, NavRecord, decode_log, log_name, parse_gli,
    parse_pld1_ctd,
};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

/// One navigation log file of a SeaExplorer mission.
#[derive(Debug, Clone)]
pub struct NavLog {
    pub path: PathBuf,
    /// Glider and mission, e.g. `sea035.12`.
    pub mission: String,
    /// Cycle number (the file's numeric suffix).
    pub cycle: u32,
    /// Whether this is the decimated (`sub`) or the full-rate (`raw`) copy.
    pub rate: LogRate,
    pub records: Vec<NavRecord>,
    /// The payload file the CTD samples come from, when the cycle has one.
    pub payload_path: Option<PathBuf>,
    /// The cycle's pumped-CTD samples from the matching `.pld1` payload file, in time order
    /// (empty without one).
    pub ctd: Vec<CtdSample>,
}

/// A cycle whose log was found more than once: which copy was read.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DuplicateLog {
    pub mission: String,
    pub cycle: u32,
    pub kind: LogKind,
    /// The copy read: the `raw` one when there is one.
    pub used: PathBuf,
    pub ignored: Vec<PathBuf>,
}

impl std::fmt::Display for DuplicateLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ignored: Vec<String> = self
            .ignored
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        write!(
            f,
            "{} cycle {} {:?} log found {} times: read {}, ignored {}",
            self.mission,
            self.cycle,
            self.kind,
            1 + self.ignored.len(),
            self.used.display(),
            ignored.join(", ")
        )
    }
}

/// The SeaExplorer logs of one or more directory trees.
#[derive(Debug, Clone)]
pub struct SeaExplorerLogs {
    /// One per mission and cycle, in mission and cycle order.
    pub logs: Vec<NavLog>,
    /// Cycles found more than once, and which copy was read.
    pub duplicates: Vec<DuplicateLog>,
    /// Payload files without a navigation file of their cycle (not read).
    pub unpaired_payloads: Vec<PathBuf>,
}

#[derive(Debug, thiserror::Error)]
pub enum LogReadError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(transparent)]
    Parse(#[from] LogError),
    #[error(
        "{path}: no SeaExplorer navigation files (*.gli.sub.N, *.gli.raw.N, optionally .gz) in it or its sub-folders"
    )]
    NoLogs { path: String },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> LogReadError + '_ {
    move |source| LogReadError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Every SeaExplorer log file under `root`, with what its name says, sorted by path. Symbolic
/// links are followed; a directory reached twice (a link loop) is walked once.
fn find_log_files(root: &Path) -> Result<Vec<(PathBuf, LogName)>, LogReadError> {
    let mut found = Vec::new();
    let mut seen = HashSet::new();
    let mut pending = vec![root.to_path_buf()];
    while let Some(dir) = pending.pop() {
        let canonical = std::fs::canonicalize(&dir).map_err(io_error(&dir))?;
        if !seen.insert(canonical) {
            continue;
        }
        for entry in std::fs::read_dir(&dir).map_err(io_error(&dir))? {
            let path = entry.map_err(io_error(&dir))?.path();
            // Follows links; a dangling link is neither and is passed over.
            if path.is_dir() {
                pending.push(path);
            } else if path.is_file() {
                if let Some(name) = path.file_name().and_then(|n| n.to_str()).and_then(log_name) {
                    found.push((path, name));
                }
            }
        }
    }
    found.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(found)
}

fn read_log_text(path: &Path) -> Result<String, LogReadError> {
    let bytes = std::fs::read(path).map_err(io_error(path))?;
    Ok(decode_log(&path.display().to_string(), &bytes)?)
}

/// Reads every navigation file (plain or gzipped) under `dir` and its sub-folders, each with
/// the CTD samples of its cycle's payload file when there is one (see
/// [`read_seaexplorer_logs_in`]).
pub fn read_seaexplorer_logs(dir: &Path) -> Result<SeaExplorerLogs, LogReadError> {
    read_seaexplorer_logs_in(&[dir.to_path_buf()])
}

/// Reads the SeaExplorer logs under several directory trees as one set. A cycle's log found
/// more than once (a `.sub.` and a `.raw.` copy, or the same file in two folders) is read once:
/// the `raw` copy (full rate) if there is one, else the first by path; the others are listed in
/// `duplicates`. Only the copies kept are read.
pub fn read_seaexplorer_logs_in(dirs: &[PathBuf]) -> Result<SeaExplorerLogs, LogReadError> {
    let mut files = Vec::new();
    for dir in dirs {
        files.extend(find_log_files(dir)?);
    }
    // One copy per (mission, cycle, kind): raw first, then by path.
    let mut copies: BTreeMap<(String, u32, LogKind), Vec<(PathBuf, LogRate)>> = BTreeMap::new();
    for (path, name) in files {
        copies
            .entry((name.mission, name.cycle, name.kind))
            .or_default()
            .push((path, name.rate));
    }
    let mut duplicates = Vec::new();
    let mut chosen: BTreeMap<(String, u32, LogKind), (PathBuf, LogRate)> = BTreeMap::new();
    for (key, mut found) in copies {
        found.sort_by(|a, b| (a.1 != LogRate::Raw, &a.0).cmp(&(b.1 != LogRate::Raw, &b.0)));
        // The same file reached from two of the roots is one copy.
        found.dedup_by(|a, b| a.0 == b.0);
        let (used, rate) = found[0].clone();
        if found.len() > 1 {
            duplicates.push(DuplicateLog {
                mission: key.0.clone(),
                cycle: key.1,
                kind: key.2,
                used: used.clone(),
                ignored: found[1..].iter().map(|(p, _)| p.clone()).collect(),
            });
        }
        chosen.insert(key, (used, rate));
    }
    let mut logs = Vec::new();
    let mut unpaired_payloads = Vec::new();
    for ((mission, cycle, kind), (path, rate)) in &chosen {
        match kind {
            LogKind::Navigation => {
                let records = parse_gli(&read_log_text(path)?, &path.display().to_string())?;
                let payload = chosen.get(&(mission.clone(), *cycle, LogKind::Payload));
                let (payload_path, ctd) = match payload {
                    Some((p, _)) => {
                        let mut ctd = parse_pld1_ctd(&read_log_text(p)?, &p.display().to_string())?;
                        ctd.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
                        (Some(p.clone()), ctd)
                    }
                    None => (None, Vec::new()),
                };
                logs.push(NavLog {
                    path: path.clone(),
                    mission: mission.clone(),
                    cycle: *cycle,
                    rate: *rate,
                    records,
                    payload_path,
                    ctd,
                });
            }
            LogKind::Payload => {
                if !chosen.contains_key(&(mission.clone(), *cycle, LogKind::Navigation)) {
                    unpaired_payloads.push(path.clone());
                }
            }
        }
    }
    if logs.is_empty() {
        let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(LogReadError::NoLogs {
            path: names.join(", "),
        });
    }
    Ok(SeaExplorerLogs {
        logs,
        duplicates,
        unpaired_payloads,
    })
}

/// The shared real-data directory: `$GLIDEPATH_SHARED_DATA`, else `../shared/data` beside the
/// crate. `None` when neither exists.
pub fn shared_data_dir() -> Option<PathBuf> {
    if let Ok(dir) = std::env::var("GLIDEPATH_SHARED_DATA") {
        let p = PathBuf::from(dir);
        return p.is_dir().then_some(p);
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    p.is_dir().then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    const GLI: &str = "Timestamp;NavState;Pitch;Depth;BallastPos;\n\
        01/02/2020 00:00:00;100;-20;20.0;-300;\n\
        01/02/2020 00:00:20;100;-20;23.0;-300;\n";

    fn pld(temperature_c: f64) -> String {
        format!(
            "PLD_REALTIMECLOCK;GPCTD_CONDUCTIVITY;GPCTD_TEMPERATURE;GPCTD_PRESSURE;\n\
             01/02/2020 00:00:20.000;3.9;14.0;21.0;\n\
             01/02/2020 00:00:10.000;3.9;{temperature_c};20.0;\n"
        )
    }

    fn write(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        if path.extension().is_some_and(|e| e == "gz") {
            let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            e.write_all(text.as_bytes()).unwrap();
            std::fs::write(path, e.finish().unwrap()).unwrap();
        } else {
            std::fs::write(path, text).unwrap();
        }
    }

    #[test]
    fn a_directory_tree_is_searched_and_raw_copies_are_preferred() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        // Cycle 1: navigation in sub/ and raw/, payload only in raw/ (gzipped).
        write(&root.join("sub/sea1.7.gli.sub.1"), GLI);
        write(&root.join("raw/sea1.7.gli.raw.1.gz"), GLI);
        write(&root.join("raw/deeper/sea1.7.pld1.raw.1.gz"), &pld(13.0));
        // Cycle 2: navigation at the top, payload sub and raw copies in two folders.
        write(&root.join("sea1.7.gli.sub.2"), GLI);
        write(&root.join("sub/sea1.7.pld1.sub.2"), &pld(11.0));
        write(&root.join("raw/sea1.7.pld1.raw.2"), &pld(12.0));
        // A payload without its navigation file, another mission, and files that are not logs.
        write(&root.join("sub/sea1.7.pld1.sub.9"), &pld(10.0));
        write(&root.join("other/sea2.1.gli.sub.5"), GLI);
        write(&root.join("sub/sea.msn"), "not a log");
        write(&root.join("sub/notes.gli.sub.x"), "not a log");
        let set = read_seaexplorer_logs(root).unwrap();
        let keys: Vec<_> = set
            .logs
            .iter()
            .map(|l| (l.mission.as_str(), l.cycle, l.rate))
            .collect();
        assert_eq!(
            keys,
            [
                ("sea1.7", 1, LogRate::Raw),
                ("sea1.7", 2, LogRate::Sub),
                ("sea2.1", 5, LogRate::Sub)
            ]
        );
        let c1 = &set.logs[0];
        assert!(c1.path.ends_with("raw/sea1.7.gli.raw.1.gz"));
        assert!(
            c1.payload_path
                .as_ref()
                .unwrap()
                .ends_with("raw/deeper/sea1.7.pld1.raw.1.gz")
        );
        assert_eq!(c1.records.len(), 2);
        // CTD samples in time order, from the raw payload copy.
        assert_eq!(c1.ctd.len(), 2);
        assert!(c1.ctd[0].time_s < c1.ctd[1].time_s);
        assert_eq!(c1.ctd[0].temperature_c, 13.0);
        assert_eq!(
            set.logs[1].ctd[0].temperature_c, 12.0,
            "raw payload over sub"
        );
        assert!(set.logs[2].ctd.is_empty() && set.logs[2].payload_path.is_none());
        // Both duplicates are reported, naming what was read and what was not.
        assert_eq!(set.duplicates.len(), 2, "{:?}", set.duplicates);
        let nav = set
            .duplicates
            .iter()
            .find(|d| d.kind == LogKind::Navigation)
            .unwrap();
        assert_eq!(nav.cycle, 1);
        assert!(nav.used.ends_with("raw/sea1.7.gli.raw.1.gz"));
        assert!(nav.ignored.len() == 1 && nav.ignored[0].ends_with("sub/sea1.7.gli.sub.1"));
        let text = nav.to_string();
        assert!(
            text.contains("found 2 times") && text.contains("gli.raw.1.gz"),
            "{text}"
        );
        let payload = set
            .duplicates
            .iter()
            .find(|d| d.kind == LogKind::Payload)
            .unwrap();
        assert!(payload.used.ends_with("raw/sea1.7.pld1.raw.2"));
        assert_eq!(set.unpaired_payloads.len(), 1);
        assert!(set.unpaired_payloads[0].ends_with("sub/sea1.7.pld1.sub.9"));
    }

    #[test]
    fn two_roots_are_one_set_and_bad_files_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        write(&a.join("sea1.7.gli.sub.1"), GLI);
        write(&b.join("sea1.7.gli.sub.1.gz"), GLI);
        let set = read_seaexplorer_logs_in(&[a.clone(), b.clone()]).unwrap();
        assert_eq!(set.logs.len(), 1);
        assert_eq!(set.duplicates.len(), 1);
        // A truncated gzip is an error naming the file.
        let cut = b.join("sea1.7.gli.raw.2.gz");
        write(&cut, &GLI.repeat(20));
        let bytes = std::fs::read(&cut).unwrap();
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let err = read_seaexplorer_logs(&b).unwrap_err().to_string();
        assert!(
            err.contains("sea1.7.gli.raw.2.gz") && err.contains("gzip"),
            "{err}"
        );
        // A bad value names the file, the line and the column.
        std::fs::remove_file(&cut).unwrap();
        write(&b.join("sea1.7.gli.sub.3"), &GLI.replace("23.0", "x"));
        let err = read_seaexplorer_logs(&b).unwrap_err().to_string();
        assert!(
            err.contains("sea1.7.gli.sub.3, line 3, column 4 ('Depth')"),
            "{err}"
        );
        let empty = dir.path().join("empty/nested");
        std::fs::create_dir_all(&empty).unwrap();
        let err = read_seaexplorer_logs(&dir.path().join("empty")).unwrap_err();
        assert!(matches!(err, LogReadError::NoLogs { .. }), "{err}");
        let err = read_seaexplorer_logs(&dir.path().join("missing")).unwrap_err();
        assert!(err.to_string().contains("missing"), "{err}");
    }
}
