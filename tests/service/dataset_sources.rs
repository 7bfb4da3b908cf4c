//! Where datasets may come from (issue 9, defect 5): registered paths only inside the server's
//! data directories, with one answer for everything outside them, and downloads only over
//! allowed schemes to public addresses, through the library's downloader.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::mission::scenarios;
use serde_json::{Value, json};
use std::path::Path;

pub fn write_currents(path: &Path) {
    let plan = scenarios::nice_calvi();
    let field = scenarios::ligurian_sea_for(&plan)
        .gridded_currents(2)
        .unwrap();
    glidepath::env::netcdf::export::write_currents(&field, path, "SYNTHETIC test currents")
        .unwrap();
}

fn register_path(path: &str) -> Value {
    json!({"kind": "currents", "name": "p", "path": path, "valid_from": "2024-03-01T00:00:00Z"})
}

on_both_databases!(
    paths_outside_the_data_directories_get_one_answer,
    |db: TestDb| async move {
        let data = tempfile::tempdir().unwrap();
        let elsewhere = tempfile::tempdir().unwrap();
        write_currents(&data.path().join("inside.nc"));
        // A readable NetCDF file outside the data directory: the server must not use it.
        let outside = elsewhere.path().join("outside.nc");
        write_currents(&outside);
        #[cfg(unix)]
        std::os::unix::fs::symlink(&outside, data.path().join("link.nc")).unwrap();
        let config = glidepath::service::ServiceConfig {
            data_dir: data.path().to_path_buf(),
            // Only the data directory (the harness also allows the temporary directory).
            dataset_dirs: Vec::new(),
            ..test_config(&db)
        };
        let mut s = TestServer::start_with(config).await;
        let escape = format!(
            "{}/../{}/outside.nc",
            data.path().display(),
            elsewhere.path().file_name().unwrap().to_string_lossy()
        );
        let mut refused = vec![
            "/etc/shadow".to_string(),
            "/etc/hostname".to_string(),
            "/root/.ssh/id_ed25519".to_string(),
            "/no/such/private.key".to_string(),
            outside.display().to_string(),
            escape,
            "../outside.nc".to_string(),
        ];
        if cfg!(unix) {
            refused.push(data.path().join("link.nc").display().to_string());
        }
        let mut answers = Vec::new();
        for path in &refused {
            let (status, body) = s.post(ADMIN, "/v1/datasets", &register_path(path)).await;
            answers.push((path.clone(), status.as_u16(), body));
        }
        let (_, first_status, first_body) = &answers[0];
        for (path, status, body) in &answers {
            assert_eq!(
                (status, body),
                (first_status, first_body),
                "{path} is answered differently from {}",
                refused[0]
            );
        }
        assert_eq!(*first_status, 422, "{first_body}");
        assert_eq!(first_body["field"], "path", "{first_body}");
        // Inside, by absolute or relative path, the file is registered.
        let inside = data.path().join("inside.nc").display().to_string();
        for path in [inside.as_str(), "inside.nc"] {
            let d = s.ok_post(ADMIN, "/v1/datasets", &register_path(path)).await;
            assert_eq!(d["status"], "ready", "{path}: {d}");
        }
        s.stop().await;
    }
);

on_both_databases!(
    urls_to_private_addresses_and_other_schemes_are_refused,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let addresses = [
            "https://127.0.0.1/currents.nc",
            "https://127.1.2.3:8443/currents.nc",
            "https://10.1.2.3/currents.nc",
            "https://192.168.1.10/currents.nc",
            "https://169.254.169.254/latest/meta-data/",
            "https://[::1]/currents.nc",
            "https://[fe80::1]/currents.nc",
            "https://0.0.0.0/currents.nc",
            "https://localhost/currents.nc",
        ];
        let schemes = [
            "file:///etc/passwd",
            "ftp://ftp.example.org/currents.nc",
            "http://data.example.org/currents.nc",
        ];
        let cases =
            (addresses.iter().map(|u| (u, "address"))).chain(schemes.iter().map(|u| (u, "scheme")));
        for (url, reason) in cases {
            let (status, p) = s
                .post(
                    ADMIN,
                    "/v1/datasets",
                    &json!({"kind": "currents", "name": "u", "url": url}),
                )
                .await;
            assert_eq!(
                (status.as_u16(), p["field"].as_str()),
                (422, Some("url")),
                "{url}: {p}"
            );
            assert!(p["detail"].as_str().unwrap().contains(reason), "{url}: {p}");
        }
        // Nothing was queued.
        let jobs = s.ok_get(ADMIN, "/v1/jobs?kind=fetch").await;
        assert_eq!(jobs, json!([]));
        s.stop().await;
    }
);

/// A loopback data provider: `/currents.nc` (the file), `/stall.nc` (headers, then nothing),
/// `/redirect` (to the cloud metadata address).
fn provider(bytes: Vec<u8>) -> std::net::SocketAddr {
    use std::io::{Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let bytes = bytes.clone();
            std::thread::spawn(move || {
                let mut request = vec![0u8; 4096];
                let n = stream.read(&mut request).unwrap_or(0);
                let line = String::from_utf8_lossy(&request[..n]).to_string();
                if line.starts_with("GET /currents.nc ") {
                    let head = format!(
                        "HTTP/1.1 200 OK\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                        bytes.len()
                    );
                    let _ = stream.write_all(head.as_bytes());
                    let _ = stream.write_all(&bytes);
                } else if line.starts_with("GET /stall.nc ") {
                    let _ =
                        stream.write_all(b"HTTP/1.1 200 OK\r\nContent-Length: 100000\r\n\r\nCDF");
                    let _ = stream.flush();
                    std::thread::sleep(std::time::Duration::from_secs(30));
                } else if line.starts_with("GET /redirect ") {
                    let _ = stream.write_all(b"HTTP/1.1 302 Found\r\nLocation: http://169.254.169.254/latest/meta-data/\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
                } else {
                    let _ = stream.write_all(
                        b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
                    );
                }
                let _ = stream.flush();
            });
        }
    });
    addr
}

/// Registers a URL and waits for its download job to end; the dataset as it ends.
async fn fetched(s: &TestServer, url: String, sha256: Option<&str>) -> Value {
    let d = s
        .ok_post(
            ADMIN,
            "/v1/datasets",
            &json!({"kind": "currents", "name": "remote", "url": url, "sha256": sha256,
                    "valid_from": "2024-03-01T00:00:00Z"}),
        )
        .await;
    let id = d["id"].as_str().unwrap().to_string();
    for _ in 0..300 {
        let now = s.ok_get(ADMIN, &format!("/v1/datasets/{id}")).await;
        if now["status"] != "fetching" {
            return now;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    panic!("{url} still fetching after 15 s");
}

on_both_databases!(
    the_worker_downloads_through_the_shared_downloader,
    |db: TestDb| async move {
        let files = tempfile::tempdir().unwrap();
        let source = files.path().join("currents.nc");
        write_currents(&source);
        let bytes = std::fs::read(&source).unwrap();
        let digest: String = <sha2::Sha256 as sha2::Digest>::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let addr = provider(bytes);
        let data = tempfile::tempdir().unwrap();
        let config = glidepath::service::ServiceConfig {
            data_dir: data.path().to_path_buf(),
            download_schemes: vec!["http".into()],
            download_allow_loopback: true,
            download_timeout_s: 1.0,
            ..test_config(&db)
        };
        let mut s = TestServer::start_with(config).await;
        // Loopback allowed does not open the private networks.
        let (status, p) = s
            .post(
                ADMIN,
                "/v1/datasets",
                &json!({"kind": "currents", "name": "u", "url": "http://10.0.0.1/x.nc"}),
            )
            .await;
        assert_eq!(
            (status.as_u16(), p["field"].as_str()),
            (422, Some("url")),
            "{p}"
        );

        let ok = fetched(&s, format!("http://{addr}/currents.nc"), Some(&digest)).await;
        assert_eq!(ok["status"], "ready", "{ok}");
        let id = ok["id"].as_str().unwrap();
        let sum = std::fs::read_to_string(data.path().join(format!("{id}.nc.sha256"))).unwrap();
        assert!(sum.starts_with(&digest), "{sum}");

        let wrong = "0".repeat(64);
        let bad = fetched(&s, format!("http://{addr}/currents.nc"), Some(&wrong)).await;
        assert_eq!(bad["status"], "failed", "{bad}");
        let error = bad["error"].as_str().unwrap();
        assert!(
            error.contains("checksum mismatch") && error.contains(&digest),
            "{error}"
        );
        let id = bad["id"].as_str().unwrap();
        assert!(!data.path().join(format!("{id}.nc")).exists());

        let started = std::time::Instant::now();
        let stalled = fetched(&s, format!("http://{addr}/stall.nc"), None).await;
        assert_eq!(stalled["status"], "failed", "{stalled}");
        let error = stalled["error"].as_str().unwrap();
        assert!(error.contains("nothing received"), "{error}");
        assert!(
            started.elapsed().as_secs_f64() < 10.0,
            "{:?}",
            started.elapsed()
        );

        let redirected = fetched(&s, format!("http://{addr}/redirect"), None).await;
        assert_eq!(redirected["status"], "failed", "{redirected}");
        let error = redirected["error"].as_str().unwrap();
        assert!(
            error.contains("169.254.169.254") && error.contains("link-local"),
            "{error}"
        );

        // Each failure is the job's error too (the worker marks the dataset, then its job).
        let waited = std::time::Instant::now();
        let jobs = loop {
            let jobs = s.ok_get(ADMIN, "/v1/jobs?kind=fetch").await;
            let failed = jobs
                .as_array()
                .unwrap()
                .iter()
                .filter(|j| j["state"] == "failed")
                .count();
            if failed >= 3 || waited.elapsed().as_secs() > 30 {
                break jobs;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        };
        let failed: Vec<&Value> = jobs
            .as_array()
            .unwrap()
            .iter()
            .filter(|j| j["state"] == "failed")
            .collect();
        assert_eq!(failed.len(), 3, "{jobs}");
        assert!(
            failed
                .iter()
                .any(|j| j["error"].as_str().unwrap().contains("checksum mismatch"))
        );
        s.stop().await;
    }
);
