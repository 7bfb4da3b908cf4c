//! The directories a server reads datasets from. A path someone asks the server to read is
//! resolved (symlinks and `..` included) and accepted only when the real file lies inside one
//! of them; everything else, existing or not, readable or not, gets the same refusal, so the
//! answer never tells what else is on the server's disk.

use std::path::{Path, PathBuf};

/// The one answer for a path that is not a file inside the data directories.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "not a file inside the server's data directories ({dirs}); give a path inside one of them, or relative to one"
)]
pub struct OutsideDataDirs {
    dirs: String,
}

/// Data directories as configured (they may not exist yet: a download creates its own).
#[derive(Debug, Clone, PartialEq)]
pub struct DataDirs {
    dirs: Vec<PathBuf>,
}

impl DataDirs {
    pub fn new(dirs: impl IntoIterator<Item = PathBuf>) -> Self {
        let mut unique: Vec<PathBuf> = Vec::new();
        for d in dirs {
            if !unique.contains(&d) {
                unique.push(d);
            }
        }
        Self { dirs: unique }
    }

    /// The real path of the file `requested` names (absolute, or relative to a data directory,
    /// tried in order), when it is a file inside a data directory (blocking: file system).
    pub fn resolve(&self, requested: &str) -> Result<PathBuf, OutsideDataDirs> {
        let requested = Path::new(requested);
        let roots: Vec<PathBuf> = self
            .dirs
            .iter()
            .filter_map(|d| d.canonicalize().ok())
            .collect();
        let inside = |candidate: &Path| {
            let real = candidate.canonicalize().ok()?;
            (real.is_file() && roots.iter().any(|r| real.starts_with(r))).then_some(real)
        };
        let found = if requested.is_absolute() {
            inside(requested)
        } else {
            roots.iter().find_map(|r| inside(&r.join(requested)))
        };
        found.ok_or_else(|| OutsideDataDirs {
            dirs: self
                .dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_real_files_inside_are_resolved() {
        let data = tempfile::tempdir().unwrap();
        let other = tempfile::tempdir().unwrap();
        std::fs::write(data.path().join("a.nc"), b"x").unwrap();
        std::fs::write(other.path().join("b.nc"), b"x").unwrap();
        std::fs::create_dir(data.path().join("sub")).unwrap();
        let dirs = DataDirs::new([data.path().to_path_buf()]);
        let real = data.path().canonicalize().unwrap().join("a.nc");
        assert_eq!(dirs.resolve("a.nc").unwrap(), real);
        assert_eq!(dirs.resolve("sub/../a.nc").unwrap(), real);
        assert_eq!(dirs.resolve(&real.display().to_string()).unwrap(), real);
        let outside = other.path().join("b.nc").display().to_string();
        let escape = format!(
            "../{}/b.nc",
            other.path().file_name().unwrap().to_string_lossy()
        );
        let refusal = dirs.resolve("missing.nc").unwrap_err();
        for p in [outside.as_str(), escape.as_str(), "/etc/passwd", "sub", "/"] {
            assert_eq!(dirs.resolve(p).unwrap_err(), refusal, "{p}");
        }
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(other.path().join("b.nc"), data.path().join("l.nc"))
                .unwrap();
            assert_eq!(dirs.resolve("l.nc").unwrap_err(), refusal);
        }
        assert_eq!(DataDirs::new([]).resolve("a.nc").unwrap_err().dirs, "");
    }
}
