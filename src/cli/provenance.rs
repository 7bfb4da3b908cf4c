//! What a CLI run was made from, written into its `result.json` so that the run can be checked
//! and repeated as a service forecast can: the glidepath version, the command line, and every
//! file it read (the plan, the vehicle, the ocean data, the payload configuration) with its
//! SHA-256; and, for a resumed run, the `result.json` it resumed from.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};

/// One file a run read, and what for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputFile {
    /// `plan`, `vehicle`, `currents`, `bathymetry`, `density`, `payload_cfg` or `resumed_from`.
    pub role: String,
    pub path: String,
    pub size_bytes: u64,
    pub sha256: String,
}

/// A run's provenance, as `result.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub glidepath_version: String,
    /// The arguments after `glidepath`, as given.
    pub command: Vec<String>,
    /// `built-in` when the plan or vehicle came from the binary (no file to hash).
    pub plan: String,
    pub vehicle: String,
    pub inputs: Vec<InputFile>,
}

/// The SHA-256 of a file, read in blocks (ocean data files are large).
pub fn file_sha256(path: &Path) -> Result<(u64, String)> {
    let mut f = std::fs::File::open(path)
        .with_context(|| format!("cannot read {} to record it", path.display()))?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut size = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        size += n as u64;
        hasher.update(&buf[..n]);
    }
    let digest = hasher.finalize();
    Ok((size, digest.iter().map(|b| format!("{b:02x}")).collect()))
}

impl Provenance {
    /// Records the files by role; a file that cannot be read is an error, since the run read it.
    pub fn new(
        plan: Option<&Path>,
        vehicle: Option<&Path>,
        data: &[(&str, Vec<PathBuf>)],
    ) -> Result<Self> {
        let mut inputs = Vec::new();
        let mut add = |role: &str, path: &Path| -> Result<()> {
            let (size_bytes, sha256) = file_sha256(path)?;
            inputs.push(InputFile {
                role: role.to_string(),
                path: path.display().to_string(),
                size_bytes,
                sha256,
            });
            Ok(())
        };
        if let Some(p) = plan {
            add("plan", p)?;
        }
        if let Some(p) = vehicle {
            add("vehicle", p)?;
        }
        for (role, paths) in data {
            for p in paths {
                add(role, p)?;
            }
        }
        Ok(Self {
            glidepath_version: env!("CARGO_PKG_VERSION").to_string(),
            command: std::env::args().skip(1).collect(),
            plan: plan.map_or("built-in".into(), |p| p.display().to_string()),
            vehicle: vehicle.map_or("built-in config/seaexplorer.toml".into(), |p| {
                p.display().to_string()
            }),
            inputs,
        })
    }

    /// The recorded hash of the plan file, if the run read one.
    pub fn plan_sha256(&self) -> Option<&str> {
        self.inputs
            .iter()
            .find(|i| i.role == "plan")
            .map(|i| i.sha256.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_hash_is_the_sha256_of_its_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("abc");
        std::fs::write(&p, b"abc").unwrap();
        let (size, sha) = file_sha256(&p).unwrap();
        assert_eq!(size, 3);
        // FIPS 180-2, appendix B.1.
        assert_eq!(
            sha,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
