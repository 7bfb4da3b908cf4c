//! `glidepath data fetch`: downloads a dataset into a cache keyed by URL, through the library's
//! downloader ([`glidepath::env::fetch`]: resume, checksum, stall timeout) with a progress bar.

use anyhow::Result;
use glidepath::env::fetch::{DownloadPolicy, download};
use sha2::{Digest, Sha256};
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

pub fn fetch(
    url: &str,
    out: Option<&Path>,
    cache: Option<&Path>,
    sha256: Option<&str>,
) -> Result<()> {
    let target = match out {
        Some(p) => p.to_path_buf(),
        None => cache_dir(cache).join(cache_name(url)),
    };
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {bytes}/{total_bytes} {bytes_per_sec} {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let result = download(
        url,
        &target,
        &DownloadPolicy::command_line(),
        sha256,
        &mut |received, total| {
            if let Some(n) = total {
                bar.set_length(n);
            }
            bar.set_position(received);
        },
    );
    bar.finish_and_clear();
    let d = result?;
    if d.already_there {
        eprintln!("already downloaded: {}", d.path.display());
    } else {
        eprintln!(
            "downloaded {} bytes{} to {} (sha256 {})",
            d.received_bytes,
            if d.resumed { " (resumed)" } else { "" },
            d.path.display(),
            d.sha256
        );
    }
    println!("{}", d.path.display());
    Ok(())
}
