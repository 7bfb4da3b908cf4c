//! `glidepath data fetch`: downloads a dataset over HTTP(S) into a cache keyed by URL, resuming
//! an interrupted download with a Range request, renaming into place only when complete, and
//! recording a SHA-256 checksum beside the file.

use anyhow::{Context, Result, bail};
use sha2::{Digest, Sha256};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The cache directory: `--cache`, `$GLIDEPATH_CACHE`, or `~/.cache/glidepath`.
fn cache_dir(explicit: Option<&Path>) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_path_buf();
    }
    if let Ok(p) = std::env::var("GLIDEPATH_CACHE") {
        return PathBuf::from(p);
    }
    let home = std::env::var("HOME").unwrap_or_else(|_| ".".into());
    Path::new(&home).join(".cache/glidepath")
}

/// A file name for a URL: its last path segment (safe characters only) after a short hash of
/// the whole URL, so two URLs never share a cache entry.
pub fn cache_name(url: &str) -> String {
    let hash = Sha256::digest(url.as_bytes());
    let short: String = hash.iter().take(6).map(|b| format!("{b:02x}")).collect();
    let last = url
        .split(['?', '#'])
        .next()
        .unwrap_or(url)
        .rsplit('/')
        .next()
        .unwrap_or("");
    let clean: String = last
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_'))
        .take(80)
        .collect();
    if clean.is_empty() {
        format!("{short}.nc")
    } else {
        format!("{short}-{clean}")
    }
}

pub fn fetch(url: &str, out: Option<&Path>, cache: Option<&Path>) -> Result<()> {
    if !(url.starts_with("http://") || url.starts_with("https://")) {
        bail!("'{url}' is not an http:// or https:// URL");
    }
    glidepath::service::install_crypto_provider();
    let target = match out {
        Some(p) => p.to_path_buf(),
        None => cache_dir(cache).join(cache_name(url)),
    };
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let checksum_path = PathBuf::from(format!("{}.sha256", target.display()));
    if target.exists() && checksum_path.exists() {
        eprintln!("already downloaded: {}", target.display());
        println!("{}", target.display());
        return Ok(());
    }
    let partial = PathBuf::from(format!("{}.part", target.display()));
    let have = std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0);
    let client = reqwest::blocking::Client::builder()
        .user_agent(concat!("glidepath/", env!("CARGO_PKG_VERSION")))
        .connect_timeout(std::time::Duration::from_secs(30))
        .build()?;
    let mut request = client.get(url);
    if have > 0 {
        request = request.header(reqwest::header::RANGE, format!("bytes={have}-"));
    }
    let mut response = request
        .send()
        .with_context(|| format!("cannot reach {url}"))?;
    let status = response.status();
    let resumed = status == reqwest::StatusCode::PARTIAL_CONTENT;
    if !(status.is_success()) {
        bail!("{url} answered {status}");
    }
    let mut file = if resumed {
        std::fs::OpenOptions::new().append(true).open(&partial)?
    } else {
        // The server ignored the range (or there was nothing to resume): start over.
        std::fs::File::create(&partial)
            .with_context(|| format!("cannot write {}", partial.display()))?
    };
    let already = if resumed { have } else { 0 };
    let total = response.content_length().map(|n| n + already);
    let bar = match total {
        Some(n) => indicatif::ProgressBar::new(n),
        None => indicatif::ProgressBar::new_spinner(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {bytes}/{total_bytes} {bytes_per_sec} {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_position(already);
    let mut buffer = vec![0u8; 1 << 16];
    let mut received = already;
    loop {
        let n = response.read(&mut buffer).with_context(|| {
            format!("download of {url} interrupted after {received} bytes; run again to resume")
        })?;
        if n == 0 {
            break;
        }
        file.write_all(&buffer[..n])?;
        received += n as u64;
        bar.set_position(received);
    }
    file.sync_all()?;
    drop(file);
    bar.finish_and_clear();
    if let Some(n) = total {
        if received != n {
            bail!("download of {url} stopped at {received} of {n} bytes; run again to resume");
        }
    }
    // Checksum the complete file, then move it into place in one step.
    let mut hasher = Sha256::new();
    let mut f = std::fs::File::open(&partial)?;
    std::io::copy(&mut f, &mut hasher)?;
    let digest: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    std::fs::rename(&partial, &target)
        .with_context(|| format!("cannot move the download to {}", target.display()))?;
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    std::fs::write(&checksum_path, format!("{digest}  {name}\n"))?;
    eprintln!(
        "downloaded {received} bytes{} to {} (sha256 {digest})",
        if resumed { " (resumed)" } else { "" },
        target.display()
    );
    println!("{}", target.display());
    Ok(())
}
