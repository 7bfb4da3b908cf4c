//! `glidepath data fetch` against an HTTP server on loopback started by the test: a fresh
//! download, an interrupted one resumed with a Range request, the cache keyed by URL, errors,
//! and logins: from the environment, a netrc file or the URL, refused without them, kept off
//! another host after a redirect, and never shown or stored.

mod common;

use common::http::{Reply, basic, fetch_in, files_holding};
use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The Range header (start byte) of each request the server saw.
type SeenRanges = Arc<Mutex<Vec<Option<String>>>>;

/// Serves `body` at /data.nc. The first `cut_first` responses stop halfway through the body.
/// Records the Range header of every request. Serves at most `max_requests`, then stops.
fn serve(
    body: Vec<u8>,
    cut_first: usize,
    max_requests: usize,
) -> (String, SeenRanges, Arc<AtomicUsize>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let ranges = Arc::new(Mutex::new(Vec::new()));
    let count = Arc::new(AtomicUsize::new(0));
    let (r, c) = (ranges.clone(), count.clone());
    std::thread::spawn(move || {
        for stream in listener.incoming().take(max_requests) {
            let Ok(mut stream) = stream else { continue };
            let n = c.fetch_add(1, Ordering::SeqCst);
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut request_line = String::new();
            reader.read_line(&mut request_line).unwrap();
            let mut range = None;
            loop {
                let mut line = String::new();
                if reader.read_line(&mut line).unwrap() == 0 || line == "\r\n" {
                    break;
                }
                if let Some(v) = line.to_ascii_lowercase().strip_prefix("range: bytes=") {
                    range = Some(v.trim().trim_end_matches('-').to_string());
                }
            }
            r.lock().unwrap().push(range.clone());
            if !(request_line.starts_with("GET /data.nc ")
                || request_line.starts_with("GET /data.nc?"))
            {
                let _ = stream.write_all(
                    b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
                );
                continue;
            }
            let start: usize = range.as_deref().and_then(|s| s.parse().ok()).unwrap_or(0);
            let part = &body[start.min(body.len())..];
            let head = if start > 0 {
                format!(
                    "HTTP/1.1 206 Partial Content\r\nContent-Length: {}\r\nContent-Range: bytes {start}-{}/{}\r\nConnection: close\r\n\r\n",
                    part.len(),
                    body.len() - 1,
                    body.len()
                )
            } else {
                format!(
                    "HTTP/1.1 200 OK\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    part.len()
                )
            };
            let _ = stream.write_all(head.as_bytes());
            let send = if n < cut_first {
                &part[..part.len() / 2]
            } else {
                part
            };
            let _ = stream.write_all(send);
            let _ = stream.flush();
            // Dropping the stream closes it, cutting a short response.
        }
    });
    (format!("http://{addr}/data.nc"), ranges, count)
}

/// `glidepath data fetch ARGS` with no credentials anywhere (an empty home, none in the
/// environment).
fn fetch(args: &[&str]) -> (bool, String, String) {
    let home = tempfile::tempdir().unwrap();
    fetch_in(home.path(), &[], args)
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn body() -> Vec<u8> {
    (0..300_000u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8)
        .collect()
}

#[test]
fn a_download_lands_whole_with_its_checksum() {
    let dir = tempfile::tempdir().unwrap();
    let (url, _, _) = serve(body(), 0, 4);
    let out = dir.path().join("sub/data.nc");
    let (ok, stdout, err) = fetch(&[&url, "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), body());
    let sum = std::fs::read_to_string(format!("{}.sha256", out.display())).unwrap();
    assert!(sum.starts_with(&sha256_hex(&body())), "{sum}");
    assert!(stdout.trim().ends_with("data.nc"));
    assert!(!dir.path().join("sub/data.nc.part").exists());
}

#[test]
fn an_interrupted_download_resumes_with_a_range_request() {
    let dir = tempfile::tempdir().unwrap();
    let (url, ranges, _) = serve(body(), 1, 4);
    let out = dir.path().join("data.nc");
    let (ok, _, err) = fetch(&[&url, "--out", out.to_str().unwrap()]);
    assert!(!ok, "the first attempt is cut short");
    assert!(err.contains("resume"), "{err}");
    assert!(
        !out.exists(),
        "an incomplete download never takes the final name"
    );
    let part = std::fs::metadata(format!("{}.part", out.display()))
        .unwrap()
        .len();
    assert_eq!(part, body().len() as u64 / 2);
    let (ok, _, err) = fetch(&[&url, "--out", out.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(err.contains("resumed"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), body());
    let ranges = ranges.lock().unwrap().clone();
    assert_eq!(ranges, vec![None, Some(part.to_string())]);
}

#[test]
fn the_cache_is_keyed_by_url_and_reused() {
    let dir = tempfile::tempdir().unwrap();
    let (url, _, count) = serve(body(), 0, 4);
    let cache = dir.path().join("cache");
    let (ok, stdout, err) = fetch(&[&url, "--cache", cache.to_str().unwrap()]);
    assert!(ok, "{err}");
    let path = std::path::PathBuf::from(stdout.trim());
    assert!(
        path.starts_with(&cache) && path.to_string_lossy().ends_with("-data.nc"),
        "{}",
        path.display()
    );
    let (ok, stdout2, err) = fetch(&[&url, "--cache", cache.to_str().unwrap()]);
    assert!(
        ok && err.contains("already downloaded") && stdout2 == stdout,
        "{err}"
    );
    assert_eq!(
        count.load(Ordering::SeqCst),
        1,
        "the second call did not download again"
    );
    // Another URL is another entry.
    let (ok, stdout3, _) = fetch(&[&format!("{url}?v=2"), "--cache", cache.to_str().unwrap()]);
    assert!(ok && stdout3 != stdout);
}

#[test]
fn bad_urls_and_missing_files_are_errors() {
    let (url, _, _) = serve(body(), 0, 2);
    let dir = tempfile::tempdir().unwrap();
    let (ok, _, err) = fetch(&[
        &url.replace("data.nc", "nothing.nc"),
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("404"), "{err}");
    let (ok, _, err) = fetch(&["ftp://example.invalid/x.nc"]);
    assert!(!ok && err.contains("http"), "{err}");
}

const USER: &str = "alice";
/// A password unlikely to appear by chance in any output.
const PASSWORD: &str = "pw-Qz81-w4lrus";
const TOKEN: &str = "tok-Vv93-narwhal";

/// Serves `body()` at /data.nc to requests with alice's login (Basic) or the token (Bearer),
/// 401 to others.
fn serve_with_login() -> common::http::Server {
    common::http::serve("127.0.0.1", |r| {
        let auth = r.header("authorization").unwrap_or("");
        if auth != basic(USER, PASSWORD) && auth != format!("Bearer {TOKEN}") {
            return Reply::unauthorized();
        }
        match r.path() {
            "/data.nc" => Reply::ok(body()),
            _ => Reply::status(404),
        }
    })
}

/// Asserts that no secret is in the outputs or under `dir` (names and contents).
fn assert_secret_kept(outputs: &[&str], dir: &std::path::Path) {
    for o in outputs {
        assert!(!o.contains(PASSWORD) && !o.contains(TOKEN), "{o}");
    }
    for secret in [PASSWORD, TOKEN] {
        assert_eq!(files_holding(dir, secret), Vec::<String>::new());
    }
}

#[test]
fn a_server_wanting_a_login_gets_it_from_the_environment_netrc_or_url() {
    assert!(
        !body()
            .windows(PASSWORD.len())
            .any(|w| w == PASSWORD.as_bytes())
    );
    let server = serve_with_login();
    let url = format!("{}/data.nc", server.base);
    let home = tempfile::tempdir().unwrap();
    let cache = home.path().join("cache");
    let cache_s = cache.to_str().unwrap();

    // Without credentials: refused, naming the host and where logins are read from.
    let (ok, out, err) = fetch_in(home.path(), &[], &[&url, "--cache", cache_s]);
    assert!(!ok, "{err}");
    for needle in [
        "127.0.0.1",
        "401",
        "no credentials were sent",
        "GLIDEPATH_FETCH_USER",
        "GLIDEPATH_FETCH_PASSWORD",
        "GLIDEPATH_FETCH_TOKEN",
        "COPERNICUSMARINE_SERVICE_USERNAME",
        "~/.netrc",
        "NETRC",
    ] {
        assert!(err.contains(needle), "no `{needle}` in: {err}");
    }
    assert!(out.is_empty());

    // A wrong password is refused too, naming the login and its source but not the password.
    let wrong = [
        ("GLIDEPATH_FETCH_USER", USER),
        ("GLIDEPATH_FETCH_PASSWORD", "not-it"),
    ];
    let (ok, _, err) = fetch_in(home.path(), &wrong, &[&url, "--cache", cache_s]);
    assert!(
        !ok && err.contains("\"alice\"") && err.contains("GLIDEPATH_FETCH_USER"),
        "{err}"
    );
    assert!(!err.contains("not-it"), "{err}");

    let env = [
        ("GLIDEPATH_FETCH_USER", USER),
        ("GLIDEPATH_FETCH_PASSWORD", PASSWORD),
    ];
    let (ok, out_env, err_env) = fetch_in(home.path(), &env, &[&url, "--cache", cache_s]);
    assert!(ok, "{err_env}");
    assert_eq!(std::fs::read(out_env.trim()).unwrap(), body());
    assert!(err_env.contains("sending the login \"alice\""), "{err_env}");

    let cmems = [
        ("COPERNICUSMARINE_SERVICE_USERNAME", USER),
        ("COPERNICUSMARINE_SERVICE_PASSWORD", PASSWORD),
    ];
    let (ok, _, err_cmems) = fetch_in(
        home.path(),
        &cmems,
        &[&url, "--out", &format!("{cache_s}/cmems.nc")],
    );
    assert!(ok, "{err_cmems}");
    let token = [("GLIDEPATH_FETCH_TOKEN", TOKEN)];
    let (ok, _, err_token) = fetch_in(
        home.path(),
        &token,
        &[&url, "--out", &format!("{cache_s}/token.nc")],
    );
    assert!(ok, "{err_token}");

    // A netrc named by NETRC, with a default entry for other hosts and a macro in between.
    let netrc = home.path().join("my-netrc");
    std::fs::write(
        &netrc,
        format!(
            "macdef init\n  machine 127.0.0.1 login mallory password nope\n\n\
             machine 127.0.0.1\n  login {USER}\n  password {PASSWORD}\ndefault login x password y\n"
        ),
    )
    .unwrap();
    set_mode(&netrc, 0o600);
    let netrc_s = netrc.to_str().unwrap();
    let (ok, _, err_netrc) = fetch_in(
        home.path(),
        &[("NETRC", netrc_s)],
        &[&url, "--out", &format!("{cache_s}/netrc.nc")],
    );
    assert!(ok, "{err_netrc}");
    assert!(
        err_netrc.contains("my-netrc") && !err_netrc.contains("warning"),
        "{err_netrc}"
    );

    // ~/.netrc in HOME, readable by others: used, with a warning.
    let dot = home.path().join(".netrc");
    std::fs::write(
        &dot,
        format!("machine 127.0.0.1 login {USER} password {PASSWORD}\n"),
    )
    .unwrap();
    set_mode(&dot, 0o644);
    let (ok, _, err_home) = fetch_in(
        home.path(),
        &[],
        &[&url, "--out", &format!("{cache_s}/home.nc")],
    );
    assert!(ok, "{err_home}");
    assert!(
        err_home.contains("warning") && err_home.contains("chmod 600"),
        "{err_home}"
    );
    std::fs::remove_file(&dot).unwrap();

    // In the URL: it wins over a wrong login in the environment, and stays out of the cache.
    let in_url = url.replace("http://", &format!("http://{USER}:{PASSWORD}@"));
    let (ok, out_url, err_url) = fetch_in(home.path(), &wrong, &[&in_url, "--cache", cache_s]);
    assert!(ok, "{err_url}");
    assert!(err_url.contains("from the URL"), "{err_url}");
    assert_eq!(
        out_url, out_env,
        "the same data under a login is the same cache entry"
    );

    let logins = server
        .requests()
        .iter()
        .filter(|r| r.header("authorization") == Some(&basic(USER, PASSWORD)))
        .count();
    assert_eq!(
        logins, 4,
        "environment, Copernicus names, NETRC, ~/.netrc; the URL's was cached"
    );
    assert_secret_kept(
        &[
            &out, &out_env, &err_env, &err_cmems, &err_token, &err_netrc, &err_home, &out_url,
            &err_url,
        ],
        &cache,
    );
}

#[test]
fn a_refused_login_in_the_url_is_not_printed() {
    let server = serve_with_login();
    let home = tempfile::tempdir().unwrap();
    let url = format!(
        "http://{USER}:{PASSWORD}x@{}/data.nc",
        server.base.trim_start_matches("http://")
    );
    let cache = home.path().join("cache");
    let (ok, out, err) = fetch_in(
        home.path(),
        &[],
        &[&url, "--cache", cache.to_str().unwrap()],
    );
    assert!(
        !ok && err.contains("401") && err.contains("from the URL"),
        "{err}"
    );
    assert_secret_kept(&[&out, &err], home.path());
    // A URL that does not parse is not printed with its password either.
    let (ok, _, err) = fetch_in(
        home.path(),
        &[],
        &[&format!("http://{USER}:{PASSWORD}@[bad/x.nc")],
    );
    assert!(!ok, "{err}");
    assert_secret_kept(&[&err], home.path());
}

#[test]
fn a_redirect_to_another_host_does_not_carry_the_login() {
    // `localhost` and `127.0.0.1` are other origins to the client, though the same machine.
    let elsewhere = common::http::serve("localhost", |r| match r.path() {
        "/data.nc" => Reply::ok(body()),
        _ => Reply::status(404),
    });
    let target = format!("{}/data.nc", elsewhere.base);
    let origin = common::http::serve("127.0.0.1", move |r| {
        if r.header("authorization") != Some(&basic(USER, PASSWORD)) {
            return Reply::unauthorized();
        }
        match r.path() {
            "/away.nc" => Reply::redirect(&target),
            "/here.nc" => Reply::redirect("/data.nc"),
            "/data.nc" => Reply::ok(body()),
            _ => Reply::status(404),
        }
    });
    let home = tempfile::tempdir().unwrap();
    let env = [
        ("GLIDEPATH_FETCH_USER", USER),
        ("GLIDEPATH_FETCH_PASSWORD", PASSWORD),
    ];
    let out = home.path().join("away.nc");
    let (ok, _, err) = fetch_in(
        home.path(),
        &env,
        &[
            &format!("{}/away.nc", origin.base),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(ok, "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), body());
    let there = elsewhere.requests();
    assert_eq!(there.len(), 1, "{there:?}");
    assert_eq!(there[0].header("authorization"), None, "{there:?}");
    // On the same host the login follows the redirect: the server above refuses without it.
    let out = home.path().join("here.nc");
    let (ok, _, err) = fetch_in(
        home.path(),
        &env,
        &[
            &format!("{}/here.nc", origin.base),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(ok, "{err}");
    let paths: Vec<String> = origin
        .requests()
        .iter()
        .map(|r| r.path().to_string())
        .collect();
    assert_eq!(paths, ["/away.nc", "/here.nc", "/data.nc"]);
}

fn set_mode(path: &std::path::Path, mode: u32) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
    }
    #[cfg(not(unix))]
    let _ = (path, mode);
}
