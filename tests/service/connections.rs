//! Connections that never finish a request are closed, and a pile of them neither exhausts the
//! server nor keeps `/healthz` and real clients out (header-read and idle timeouts, a bound on
//! open connections that closes the longest-idle one).

use crate::harness::*;
use glidepath::service::ServiceConfig;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// A request header without its final blank line: the server waits for the rest.
const HALF_HEADER: &[u8] = b"GET /healthz HTTP/1.1\r\nHost: x\r\n";

/// Far longer than any configured timeout here, so that a loaded machine cannot fail a test
/// that should pass.
const PATIENCE: Duration = Duration::from_secs(20);

/// Reads until the server closes the connection (EOF or reset); `None` if it is still open
/// after `wait`.
async fn closed_within(stream: &mut TcpStream, wait: Duration) -> Option<Vec<u8>> {
    let mut seen = Vec::new();
    let mut buf = [0u8; 4096];
    let read_all = async {
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => return,
                Ok(n) => seen.extend_from_slice(&buf[..n]),
            }
        }
    };
    tokio::time::timeout(wait, read_all).await.ok()?;
    Some(seen)
}

async fn server_with(db: &TestDb, change: impl FnOnce(&mut ServiceConfig)) -> TestServer {
    let mut config = test_config(db);
    change(&mut config);
    TestServer::start_with(config).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_slow_loris_is_closed_after_the_header_timeout() {
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = server_with(&db, |c| {
        c.header_read_timeout_s = 1.0;
        // Only the header timeout may close it.
        c.idle_timeout_s = 600.0;
    })
    .await;
    let mut loris = TcpStream::connect(s.server.as_ref().unwrap().addr)
        .await
        .unwrap();
    loris.write_all(HALF_HEADER).await.unwrap();
    let answer = closed_within(&mut loris, PATIENCE).await;
    assert!(
        answer.is_some(),
        "a connection that never finished its header is still open after {PATIENCE:?} (header timeout 1 s)"
    );
    // The server itself is unharmed.
    let (st, _) = s.get(ADMIN, "/healthz").await;
    assert_eq!(st, 200);
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_idle_keep_alive_connection_is_closed_after_the_idle_timeout() {
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = server_with(&db, |c| {
        c.idle_timeout_s = 1.0;
        c.header_read_timeout_s = 600.0;
    })
    .await;
    let addr = s.server.as_ref().unwrap().addr;
    // One request answered, then nothing: the connection is kept alive, then closed.
    let mut kept = TcpStream::connect(addr).await.unwrap();
    kept.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .unwrap();
    let answer = closed_within(&mut kept, PATIENCE).await;
    let answer = answer.unwrap_or_else(|| {
        panic!(
            "a kept-alive connection is still open {PATIENCE:?} after its answer (idle timeout 1 s)"
        )
    });
    let text = String::from_utf8_lossy(&answer);
    assert!(
        text.starts_with("HTTP/1.1 200") && text.ends_with("ok\n"),
        "{text}"
    );
    // A connection that never sends anything is idle too.
    let mut silent = TcpStream::connect(addr).await.unwrap();
    assert!(
        closed_within(&mut silent, PATIENCE).await.is_some(),
        "a silent connection is still open after {PATIENCE:?} (idle timeout 1 s)"
    );
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_and_clients_get_in_past_more_half_open_connections_than_the_bound() {
    const BOUND: usize = 8;
    const ATTACKERS: usize = 40;
    let db = TestDb::new(Backend::Sqlite).await.unwrap();
    let mut s = server_with(&db, |c| {
        c.max_connections = BOUND;
        // The timeouts cannot help within this test: only the bound can.
        c.header_read_timeout_s = 600.0;
        c.idle_timeout_s = 600.0;
    })
    .await;
    let addr = s.server.as_ref().unwrap().addr;
    let mut attackers = Vec::new();
    for _ in 0..ATTACKERS {
        let mut c = TcpStream::connect(addr).await.unwrap();
        c.write_all(HALF_HEADER).await.unwrap();
        attackers.push(c);
    }
    let prompt = reqwest::Client::builder()
        .timeout(Duration::from_secs(10))
        .build()
        .unwrap();
    let health = prompt
        .get(format!("{}/healthz", s.base))
        .send()
        .await
        .expect("/healthz answers past the half-open connections");
    assert_eq!(health.status(), 200);
    let gliders = prompt
        .get(format!("{}/v1/gliders", s.base))
        .bearer_auth(ADMIN)
        .send()
        .await
        .expect("an authenticated request answers past the half-open connections");
    assert_eq!(gliders.status(), 200);
    // The server closed the excess ones (the longest idle first) instead of keeping them all.
    let mut waits = tokio::task::JoinSet::new();
    for mut c in attackers {
        waits.spawn(async move {
            closed_within(&mut c, Duration::from_secs(5))
                .await
                .is_some()
        });
    }
    let closed = waits.join_all().await.into_iter().filter(|c| *c).count();
    assert!(
        closed >= ATTACKERS - BOUND,
        "only {closed} of {ATTACKERS} half-open connections were closed with max_connections = {BOUND}"
    );
    s.stop().await;
}
