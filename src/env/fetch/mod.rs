//! The one downloader of ocean data, used by `glidepath data fetch` and by the service's
//! download jobs: HTTP(S) through `reqwest`, an interrupted download resumed with a Range
//! request, the file renamed into place only when complete, its SHA-256 written beside it and
//! checked against the one expected, and a timeout on a download that stops sending.
//!
//! A [`DownloadPolicy`] says where a download may go. The service's refuses, by default, every
//! scheme but https and every address that is not public (loopback, private, link-local,
//! unique-local, shared, unspecified, multicast): a pilot registering a URL must not make the
//! server reach its own network. Every address a host resolves to is checked, at each
//! connection (redirects included: the check is in the client's resolver), and addresses
//! written in a URL are checked before connecting to them.
//!
//! A login ([`credentials::Credentials`]) goes on the first request as an `Authorization`
//! header; reqwest drops that header on a redirect to another host, port or scheme, so a server
//! cannot hand it on. The login written in a URL is taken out of it before the request and
//! wins over the one given; URLs in messages are written without it
//! ([`credentials::without_userinfo`]).

pub mod credentials;

use credentials::{Credentials, WHERE_CREDENTIALS_ARE_READ, without_userinfo};
use reqwest::Url;
use sha2::{Digest, Sha256};
use std::io::{Read, Write};
use std::net::{IpAddr, SocketAddr, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// Why a download was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum FetchError {
    /// The URL is not allowed by the policy (scheme or address).
    #[error("{0}")]
    Refused(String),
    /// The file arrived but is not the one expected.
    #[error(
        "checksum mismatch for {url}: expected sha256 {expected}, got {actual} (the file was discarded)"
    )]
    ChecksumMismatch {
        url: String,
        expected: String,
        actual: String,
    },
    /// The server wants a login (401) or refused the one sent (403).
    #[error("{0}")]
    Unauthorized(String),
    #[error("{0}")]
    Failed(String),
}

/// Where downloads may go and how long they may stall.
#[derive(Debug, Clone, PartialEq)]
pub struct DownloadPolicy {
    /// URL schemes allowed (`https`, `http`).
    pub schemes: Vec<String>,
    /// Loopback addresses (127.0.0.0/8, ::1) allowed.
    pub allow_loopback: bool,
    /// Private, link-local, unique-local, shared and unspecified addresses allowed.
    pub allow_private_networks: bool,
    /// A download that receives nothing for this long fails.
    pub stall_timeout: Duration,
    pub connect_timeout: Duration,
}

impl DownloadPolicy {
    /// The command line's: the user's own machine fetching for the user, so http and https to
    /// any address.
    pub fn command_line() -> Self {
        Self {
            schemes: vec!["https".into(), "http".into()],
            allow_loopback: true,
            allow_private_networks: true,
            stall_timeout: Duration::from_secs(120),
            connect_timeout: Duration::from_secs(30),
        }
    }

    fn restricts_addresses(&self) -> bool {
        !(self.allow_loopback && self.allow_private_networks)
    }

    /// Refuses an address the policy does not allow, naming its kind.
    pub fn check_address(&self, ip: IpAddr) -> Result<(), FetchError> {
        match address_class(ip) {
            None => Ok(()),
            Some("loopback") if self.allow_loopback => Ok(()),
            Some("loopback") => Err(FetchError::Refused(format!(
                "{ip} is a loopback address, which this server does not download from"
            ))),
            Some(_) if self.allow_private_networks => Ok(()),
            Some(class) => Err(FetchError::Refused(format!(
                "{ip} is a {class} address, which this server does not download from"
            ))),
        }
    }

    /// The URL parsed, its scheme allowed and, when it is written as an address, that address.
    pub fn check_url(&self, url: &str) -> Result<Url, FetchError> {
        let parsed = Url::parse(url)
            .map_err(|e| FetchError::Refused(format!("`{}`: {e}", without_userinfo(url))))?;
        if !self.schemes.iter().any(|s| s == parsed.scheme()) {
            return Err(FetchError::Refused(format!(
                "the scheme `{}` is not allowed (allowed: {})",
                parsed.scheme(),
                self.schemes.join(", ")
            )));
        }
        let Some(host) = parsed.host_str() else {
            return Err(FetchError::Refused(format!(
                "`{}` names no host",
                without_userinfo(url)
            )));
        };
        if let Ok(ip) = host.trim_matches(['[', ']']).parse::<IpAddr>() {
            self.check_address(ip)?;
        }
        Ok(parsed)
    }

    /// [`Self::check_url`], then every address the host resolves to now (blocking). A host
    /// that does not resolve passes: the download will say so.
    pub fn check_source(&self, url: &str) -> Result<Url, FetchError> {
        let parsed = self.check_url(url)?;
        let host = parsed.host_str().unwrap_or_default();
        let written_address = host.trim_matches(['[', ']']).parse::<IpAddr>().is_ok();
        if self.restricts_addresses() && !written_address {
            let port = parsed.port_or_known_default().unwrap_or(443);
            if let Ok(addrs) = (host, port).to_socket_addrs() {
                for a in addrs {
                    self.check_address(a.ip())
                        .map_err(|e| FetchError::Refused(format!("{host} resolves to {e}")))?;
                }
            }
        }
        Ok(parsed)
    }
}

/// The kind of a non-public address, or `None` for a public one.
fn address_class(ip: IpAddr) -> Option<&'static str> {
    let ip = match ip {
        IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(IpAddr::V6(v6), IpAddr::V4),
        v4 => v4,
    };
    match ip {
        IpAddr::V4(v4) => {
            let [a, b, ..] = v4.octets();
            if v4.is_loopback() {
                Some("loopback")
            } else if v4.is_unspecified() || a == 0 {
                Some("unspecified")
            } else if v4.is_private() {
                Some("private")
            } else if v4.is_link_local() {
                Some("link-local")
            } else if a == 100 && (64..128).contains(&b) {
                Some("shared (carrier-grade NAT)")
            } else if v4.is_multicast() || v4.is_broadcast() || a >= 240 {
                Some("multicast or reserved")
            } else {
                None
            }
        }
        IpAddr::V6(v6) => {
            let first = v6.segments()[0];
            if v6.is_loopback() {
                Some("loopback")
            } else if v6.is_unspecified() {
                Some("unspecified")
            } else if first & 0xfe00 == 0xfc00 {
                Some("unique-local (private)")
            } else if first & 0xffc0 == 0xfe80 {
                Some("link-local")
            } else if v6.is_multicast() {
                Some("multicast or reserved")
            } else {
                None
            }
        }
    }
}

/// Resolves host names and refuses the connection when any address is not allowed.
struct CheckedResolver(DownloadPolicy);

impl reqwest::dns::Resolve for CheckedResolver {
    fn resolve(&self, name: reqwest::dns::Name) -> reqwest::dns::Resolving {
        let policy = self.0.clone();
        let host = name.as_str().to_string();
        Box::pin(async move {
            let addrs: Vec<SocketAddr> =
                tokio::net::lookup_host((host.as_str(), 0)).await?.collect();
            for a in &addrs {
                policy
                    .check_address(a.ip())
                    .map_err(|e| FetchError::Refused(format!("{host} resolves to {e}")))?;
            }
            Ok(Box::new(addrs.into_iter()) as reqwest::dns::Addrs)
        })
    }
}

/// What a finished download left on disk.
#[derive(Debug, Clone, PartialEq)]
pub struct Download {
    pub path: PathBuf,
    /// Bytes received by this call (0 when the file was already there).
    pub received_bytes: u64,
    pub sha256: String,
    pub resumed: bool,
    /// The file and its checksum were already in place: nothing was downloaded.
    pub already_there: bool,
}

/// `{target}.sha256`, where the checksum of a complete download is written.
pub fn checksum_path(target: &Path) -> PathBuf {
    PathBuf::from(format!("{}.sha256", target.display()))
}

fn partial_path(target: &Path) -> PathBuf {
    PathBuf::from(format!("{}.part", target.display()))
}

/// An error with the errors that caused it, which carry what went wrong (a refused address
/// under "error sending request").
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        let line = cause.to_string();
        if !text.contains(&line) {
            text.push_str(": ");
            text.push_str(&line);
        }
        source = cause.source();
    }
    text
}

fn sha256_of(path: &Path) -> Result<String, FetchError> {
    let mut hasher = Sha256::new();
    let mut f = std::fs::File::open(path)
        .map_err(|e| FetchError::Failed(format!("cannot read {}: {e}", path.display())))?;
    std::io::copy(&mut f, &mut hasher)
        .map_err(|e| FetchError::Failed(format!("cannot read {}: {e}", path.display())))?;
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// The blocking client for `policy`: its timeouts, its redirect rule (at most 10, each checked
/// against the policy) and, when addresses are restricted, the checking resolver.
fn client(policy: &DownloadPolicy) -> Result<reqwest::blocking::Client, FetchError> {
    install_crypto_provider();
    let redirect_policy = {
        let policy = policy.clone();
        reqwest::redirect::Policy::custom(move |attempt| {
            if attempt.previous().len() >= 10 {
                return attempt.error("more than 10 redirects");
            }
            // Host names are checked by the resolver; schemes and written addresses here.
            match policy.check_url(attempt.url().as_str()) {
                Ok(_) => attempt.follow(),
                Err(e) => {
                    let to = without_userinfo(attempt.url().as_str());
                    attempt.error(FetchError::Refused(format!("redirect to {to}: {e}")))
                }
            }
        })
    };
    let mut builder = reqwest::blocking::Client::builder()
        .user_agent(concat!("glidepath/", env!("CARGO_PKG_VERSION")))
        .connect_timeout(policy.connect_timeout)
        .timeout(policy.stall_timeout)
        .redirect(redirect_policy);
    if policy.restricts_addresses() {
        // A proxy would connect for us, to addresses the resolver never sees.
        builder = builder
            .no_proxy()
            .dns_resolver(Arc::new(CheckedResolver(policy.clone())));
    }
    builder.build().map_err(|e| {
        FetchError::Failed(format!("cannot build an HTTP client: {}", with_causes(&e)))
    })
}

/// One GET of `url` (checked by the policy), with the login written in it, or else
/// `credentials`, and `range_from` as a Range request. Answers other than 2xx are errors; a
/// 401 or 403 says which login was sent and where logins are read from.
fn get(
    url: &str,
    policy: &DownloadPolicy,
    credentials: Option<&Credentials>,
    range_from: Option<u64>,
) -> Result<reqwest::blocking::Response, FetchError> {
    let mut parsed = policy.check_url(url)?;
    let in_url = credentials::from_url(url);
    let credentials = in_url.as_ref().or(credentials);
    // The login travels in the header only, never in the request line or a message.
    let _ = parsed.set_username("");
    let _ = parsed.set_password(None);
    let shown = parsed.to_string();
    let host = parsed.host_str().unwrap_or_default().to_string();
    let mut request = client(policy)?.get(parsed);
    if let Some(c) = credentials {
        request = c.authorize(request);
    }
    if let Some(from) = range_from {
        request = request.header(reqwest::header::RANGE, format!("bytes={from}-"));
    }
    let response = request.send().map_err(|e| {
        if e.is_timeout() {
            FetchError::Failed(format!(
                "no answer: nothing received from {shown} for {} s",
                policy.stall_timeout.as_secs_f64()
            ))
        } else {
            FetchError::Failed(format!("cannot download {shown}: {}", with_causes(&e)))
        }
    })?;
    let status = response.status();
    if matches!(status.as_u16(), 401 | 403) {
        let sent = match credentials {
            None => "no credentials were sent".to_string(),
            Some(c) => format!("{} was sent", c.describe()),
        };
        return Err(FetchError::Unauthorized(format!(
            "{host} answered {status} for {shown}: {sent}; {WHERE_CREDENTIALS_ARE_READ}"
        )));
    }
    if !status.is_success() {
        return Err(FetchError::Failed(format!("{shown} answered {status}")));
    }
    Ok(response)
}

/// A small text answer (a dataset's DDS, DAS or coordinates), at most `max_bytes` long.
pub fn fetch_text(
    url: &str,
    policy: &DownloadPolicy,
    credentials: Option<&Credentials>,
    max_bytes: u64,
) -> Result<String, FetchError> {
    let shown = without_userinfo(url);
    let response = get(url, policy, credentials, None)?;
    let mut body = Vec::new();
    response
        .take(max_bytes + 1)
        .read_to_end(&mut body)
        .map_err(|e| FetchError::Failed(format!("cannot read {shown}: {}", with_causes(&e))))?;
    if body.len() as u64 > max_bytes {
        return Err(FetchError::Failed(format!(
            "{shown} answered more than {max_bytes} bytes, more than a description holds"
        )));
    }
    String::from_utf8(body).or_else(|e| Ok(String::from_utf8_lossy(e.as_bytes()).into_owned()))
}

/// Downloads `url` to `target` (blocking), sending `credentials` (or the login written in the
/// URL, which wins). `expected_sha256`, when given, must match the complete file, or the file
/// is discarded. `progress` sees the bytes so far and the total when the server said it.
pub fn download(
    url: &str,
    target: &Path,
    policy: &DownloadPolicy,
    credentials: Option<&Credentials>,
    expected_sha256: Option<&str>,
    progress: &mut dyn FnMut(u64, Option<u64>),
) -> Result<Download, FetchError> {
    policy.check_url(url)?;
    let shown = without_userinfo(url);
    let expected = expected_sha256.map(|s| s.trim().to_ascii_lowercase());
    let failed = |what: String| FetchError::Failed(what);
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
    }
    let checksum_file = checksum_path(target);
    if target.is_file() {
        if let Ok(line) = std::fs::read_to_string(&checksum_file) {
            let digest = line.split_whitespace().next().unwrap_or("").to_string();
            if expected.as_ref().is_none_or(|e| *e == digest) {
                return Ok(Download {
                    path: target.to_path_buf(),
                    received_bytes: 0,
                    sha256: digest,
                    resumed: false,
                    already_there: true,
                });
            }
        }
    }
    let partial = partial_path(target);
    let have = std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0);
    let stalled = |what: &str| {
        format!(
            "{what}: nothing received from {shown} for {} s",
            policy.stall_timeout.as_secs_f64()
        )
    };
    let mut response = get(url, policy, credentials, (have > 0).then_some(have))?;
    let resumed = response.status() == reqwest::StatusCode::PARTIAL_CONTENT;
    let mut file = if resumed {
        std::fs::OpenOptions::new().append(true).open(&partial)
    } else {
        // The server ignored the range (or there was nothing to resume): start over.
        std::fs::File::create(&partial)
    }
    .map_err(|e| failed(format!("cannot write {}: {e}", partial.display())))?;
    let already = if resumed { have } else { 0 };
    let total = response.content_length().map(|n| n + already);
    progress(already, total);
    let mut buffer = vec![0u8; 1 << 16];
    let mut received = already;
    loop {
        let n = response.read(&mut buffer).map_err(|e| {
            if e.kind() == std::io::ErrorKind::TimedOut || with_causes(&e).contains("timed out") {
                failed(stalled(&format!(
                    "download interrupted after {received} bytes (run again to resume)"
                )))
            } else {
                failed(format!(
                    "download of {shown} interrupted after {received} bytes (run again to resume): {}",
                    with_causes(&e)
                ))
            }
        })?;
        if n == 0 {
            break;
        }
        file.write_all(&buffer[..n])
            .map_err(|e| failed(format!("cannot write {}: {e}", partial.display())))?;
        received += n as u64;
        progress(received, total);
    }
    file.sync_all()
        .map_err(|e| failed(format!("cannot write {}: {e}", partial.display())))?;
    drop(file);
    if let Some(n) = total {
        if received != n {
            return Err(failed(format!(
                "download of {shown} stopped at {received} of {n} bytes (run again to resume)"
            )));
        }
    }
    let digest = sha256_of(&partial)?;
    if let Some(expected) = expected {
        if expected != digest {
            let _ = std::fs::remove_file(&partial);
            return Err(FetchError::ChecksumMismatch {
                url: shown.clone(),
                expected,
                actual: digest,
            });
        }
    }
    // Only a complete, checked file is moved into place, in one step.
    std::fs::rename(&partial, target).map_err(|e| {
        failed(format!(
            "cannot move the download to {}: {e}",
            target.display()
        ))
    })?;
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    std::fs::write(&checksum_file, format!("{digest}  {name}\n"))
        .map_err(|e| failed(format!("cannot write {}: {e}", checksum_file.display())))?;
    Ok(Download {
        path: target.to_path_buf(),
        received_bytes: received - already,
        sha256: digest,
        resumed,
        already_there: false,
    })
}

/// One TLS provider for the whole program (ring, as the database driver uses) for the HTTP
/// clients (this downloader, the service client); installing it twice is harmless.
pub fn install_crypto_provider() {
    #[allow(deprecated)]
    // ring lacks post-quantum key exchange; it is what the database driver uses
    let _ = rustls::crypto::ring::default_provider().install_default();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn service_default() -> DownloadPolicy {
        DownloadPolicy {
            schemes: vec!["https".into()],
            allow_loopback: false,
            allow_private_networks: false,
            ..DownloadPolicy::command_line()
        }
    }

    #[test]
    fn non_public_addresses_are_named() {
        let p = service_default();
        for (url, kind) in [
            ("https://127.0.0.1/x", "loopback"),
            ("https://[::1]/x", "loopback"),
            ("https://[::ffff:10.0.0.1]/x", "private"),
            ("https://10.1.2.3/x", "private"),
            ("https://172.16.0.1/x", "private"),
            ("https://169.254.169.254/x", "link-local"),
            ("https://[fe80::1]/x", "link-local"),
            ("https://[fd00::1]/x", "unique-local"),
            ("https://0.0.0.0/x", "unspecified"),
            ("https://100.64.0.1/x", "shared"),
        ] {
            let e = p.check_url(url).unwrap_err().to_string();
            assert!(e.contains(kind), "{url}: {e}");
        }
        assert!(p.check_url("https://8.8.8.8/x").is_ok());
        assert!(p.check_url("https://[2001:4860::8888]/x").is_ok());
        let e = p.check_url("http://8.8.8.8/x").unwrap_err().to_string();
        assert!(e.contains("scheme `http`"), "{e}");
        let loopback = DownloadPolicy {
            allow_loopback: true,
            ..service_default()
        };
        assert!(loopback.check_url("https://127.0.0.1/x").is_ok());
        assert!(loopback.check_url("https://10.0.0.1/x").is_err());
    }
}
