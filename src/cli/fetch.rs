//! `glidepath data fetch URL`: downloads a dataset into a cache keyed by URL, through the
//! library's downloader ([`glidepath::env::fetch`]: resume, checksum, stall timeout) with a
//! progress bar, sending the login found for its host (URL, environment, then ~/.netrc).

use anyhow::Result;
use glidepath::env::fetch::credentials::{Credentials, find_credentials, without_userinfo};
use glidepath::env::fetch::{DownloadPolicy, download};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Where a download goes and what it must be.
pub(super) struct Save {
    pub(super) out: Option<PathBuf>,
    pub(super) cache: Option<PathBuf>,
    pub(super) sha256: Option<String>,
}

impl Save {
    /// `--out`, or the cache entry of `url`.
    pub(super) fn target(&self, url: &str) -> PathBuf {
        match &self.out {
            Some(p) => p.clone(),
            None => cache_dir(self.cache.as_deref()).join(cache_name(url)),
        }
    }
}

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
/// the whole URL, so two URLs never share a cache entry. A login in the URL is left out of
/// both: a file name is no place for a password, and the same data under another login is the
/// same entry.
pub fn cache_name(url: &str) -> String {
    let url = without_userinfo(url);
    let hash = Sha256::digest(url.as_bytes());
    let short: String = hash.iter().take(6).map(|b| format!("{b:02x}")).collect();
    let last = url
        .split(['?', '#'])
        .next()
        .unwrap_or(&url)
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

/// The credentials for `url`, its warnings printed, and which login is used (never the secret).
pub(super) fn credentials_for(url: &str) -> Result<Option<Credentials>> {
    let found = find_credentials(url)?;
    for w in &found.warnings {
        eprintln!("{w}");
    }
    if let Some(c) = &found.credentials {
        eprintln!("sending {}", c.describe());
    }
    Ok(found.credentials)
}

pub(super) fn fetch(url: &str, save: &Save) -> Result<()> {
    let credentials = credentials_for(url)?;
    download_to(
        url,
        &save.target(url),
        credentials.as_ref(),
        save.sha256.as_deref(),
    )
}

/// Downloads `url` to `target` with a progress bar; says what arrived on stderr and prints the
/// file's path on stdout.
pub(super) fn download_to(
    url: &str,
    target: &Path,
    credentials: Option<&Credentials>,
    sha256: Option<&str>,
) -> Result<()> {
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {bytes}/{total_bytes} {bytes_per_sec} {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let result = download(
        url,
        target,
        &DownloadPolicy::command_line(),
        credentials,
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
