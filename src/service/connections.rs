//! Accepting HTTP connections so that clients which never finish a request cannot use up the
//! server: a header-read timeout (slow-loris), an idle timeout (a silent new connection, or a
//! kept-alive one between requests), a bound on open connections, a listen backlog that follows
//! the system's, and the open-file limit raised at start.
//!
//! At the bound the connection idle the longest (no request in flight) is closed to make room
//! for the new one: half-open connections are the cheapest to give up, and closing them instead
//! of refusing newcomers keeps `/healthz` and real clients answerable while they pile up. A
//! connection with a request in flight is never closed for room; when every one is busy the
//! newcomer is closed instead.

use super::ServiceConfig;
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::net::{TcpListener, TcpSocket};
use tokio::sync::{Notify, watch};
use tokio::time::Instant;

/// Open files kept for the database, datasets and logs when the connection bound is derived from
/// the open-file limit.
const RESERVED_FILES: u64 = 256;

/// The system's listen backlog (`/proc/sys/net/core/somaxconn`, which also caps what a program
/// asks for), or 128 where it cannot be read.
pub fn system_backlog() -> u32 {
    std::fs::read_to_string("/proc/sys/net/core/somaxconn")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .filter(|&n: &u32| n > 0)
        .unwrap_or(128)
}

/// Raises the soft open-file limit to the hard one (each connection holds a descriptor) and
/// returns the limit now in force.
pub fn raise_open_file_limit() -> u64 {
    // SAFETY: getrlimit/setrlimit only read and write the struct passed to them.
    unsafe {
        let mut limit = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) != 0 {
            return 1024;
        }
        if limit.rlim_cur < limit.rlim_max {
            let raised = libc::rlimit {
                rlim_cur: limit.rlim_max,
                rlim_max: limit.rlim_max,
            };
            if libc::setrlimit(libc::RLIMIT_NOFILE, &raised) == 0 {
                limit = raised;
            }
        }
        limit.rlim_cur
    }
}

/// The connection bound: as configured, or (0) what the open-file limit leaves after the reserve
/// (at most half of it on small limits).
pub fn connection_bound(configured: usize, open_file_limit: u64) -> usize {
    let derived = open_file_limit
        .saturating_sub(RESERVED_FILES)
        .max(open_file_limit / 2)
        .max(16) as usize;
    if configured == 0 {
        return derived;
    }
    if configured > derived {
        tracing::warn!(
            max_connections = configured,
            open_file_limit,
            "max_connections is above what the open-file limit leaves: accepts may fail before the bound"
        );
    }
    configured
}

/// Binds the listening socket with the configured backlog (0: the system's).
pub async fn bind(listen: &str, backlog: u32) -> std::io::Result<TcpListener> {
    let backlog = if backlog == 0 {
        system_backlog()
    } else {
        backlog
    };
    let mut last_error = None;
    for addr in tokio::net::lookup_host(listen).await? {
        match bind_one(addr, backlog) {
            Ok(listener) => return Ok(listener),
            Err(e) => last_error = Some(e),
        }
    }
    Err(last_error.unwrap_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "no address to listen on")
    }))
}

fn bind_one(addr: SocketAddr, backlog: u32) -> std::io::Result<TcpListener> {
    let socket = if addr.is_ipv4() {
        TcpSocket::new_v4()?
    } else {
        TcpSocket::new_v6()?
    };
    socket.set_reuseaddr(true)?;
    socket.bind(addr)?;
    socket.listen(backlog)
}

/// One open connection, as the bound sees it.
struct Connection {
    /// Requests being answered on it.
    in_flight: AtomicUsize,
    /// When it last became idle (accepted, or its last answer given), in ms since `epoch`.
    idle_since_ms: AtomicU64,
    /// Told to close (to make room for a newer connection).
    close: Notify,
}

/// The open connections.
struct Open {
    epoch: Instant,
    next_id: AtomicU64,
    connections: Mutex<HashMap<u64, Arc<Connection>>>,
}

impl Open {
    fn now_ms(&self) -> u64 {
        self.epoch.elapsed().as_millis() as u64
    }

    /// Makes room for one more connection under `bound`; `None` when every connection is busy.
    fn admit(&self, bound: usize) -> Option<(u64, Arc<Connection>)> {
        let mut connections = self.connections.lock().unwrap_or_else(|e| e.into_inner());
        if connections.len() >= bound {
            let longest_idle = connections
                .iter()
                .filter(|(_, c)| c.in_flight.load(Ordering::Acquire) == 0)
                .min_by_key(|(_, c)| c.idle_since_ms.load(Ordering::Acquire))
                .map(|(id, _)| *id)?;
            if let Some(evicted) = connections.remove(&longest_idle) {
                // notify_one keeps the wake-up if the task is not waiting yet.
                evicted.close.notify_one();
            }
        }
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let connection = Arc::new(Connection {
            in_flight: AtomicUsize::new(0),
            idle_since_ms: AtomicU64::new(self.now_ms()),
            close: Notify::new(),
        });
        connections.insert(id, connection.clone());
        Some((id, connection))
    }

    fn remove(&self, id: u64) {
        self.connections
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&id);
    }
}

/// Counts a request in flight on its connection for as long as it lives (also when the request
/// is dropped half-way).
struct InFlight {
    open: Arc<Open>,
    connection: Arc<Connection>,
}

impl InFlight {
    fn new(open: Arc<Open>, connection: Arc<Connection>) -> Self {
        connection.in_flight.fetch_add(1, Ordering::AcqRel);
        Self { open, connection }
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.connection
            .idle_since_ms
            .store(self.open.now_ms(), Ordering::Release);
        self.connection.in_flight.fetch_sub(1, Ordering::AcqRel);
    }
}

/// How connections are treated.
#[derive(Debug, Clone, Copy)]
pub struct ConnectionLimits {
    pub header_read_timeout: Duration,
    pub idle_timeout: Duration,
    pub max_connections: usize,
}

impl ConnectionLimits {
    pub fn from_config(config: &ServiceConfig, open_file_limit: u64) -> Self {
        Self {
            header_read_timeout: Duration::from_secs_f64(config.header_read_timeout_s),
            idle_timeout: Duration::from_secs_f64(config.idle_timeout_s),
            max_connections: connection_bound(config.max_connections, open_file_limit),
        }
    }
}

/// Serves `app` on `listener` until `stop` turns true, then lets the requests in flight finish.
pub async fn serve(
    listener: TcpListener,
    app: Router,
    limits: ConnectionLimits,
    mut stop: watch::Receiver<bool>,
) -> std::io::Result<()> {
    let open = Arc::new(Open {
        epoch: Instant::now(),
        next_id: AtomicU64::new(0),
        connections: Mutex::new(HashMap::new()),
    });
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.header_read_timeout);
    let mut tasks = tokio::task::JoinSet::new();
    loop {
        let stream = tokio::select! {
            () = stopped(&mut stop) => break,
            Some(_) = tasks.join_next(), if !tasks.is_empty() => continue,
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) => {
                    // Out of descriptors, most likely: wait for some to be freed rather than
                    // spin.
                    tracing::error!(error = %e, "cannot accept a connection");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
        };
        let Some((id, connection)) = open.admit(limits.max_connections) else {
            tracing::warn!(
                max_connections = limits.max_connections,
                "every connection is busy: a new one is closed"
            );
            drop(stream);
            continue;
        };
        let _ = stream.set_nodelay(true);
        let (open, app, http, stop) = (open.clone(), app.clone(), http.clone(), stop.clone());
        tasks.spawn(async move {
            serve_connection(stream, app, &http, &open, &connection, limits, stop).await;
            open.remove(id);
        });
    }
    drop(listener);
    while tasks.join_next().await.is_some() {}
    Ok(())
}

/// Resolves once the server is told to stop (also if the sender is gone).
async fn stopped(stop: &mut watch::Receiver<bool>) {
    let _ = stop.wait_for(|s| *s).await;
}

async fn serve_connection(
    stream: tokio::net::TcpStream,
    app: Router,
    http: &hyper::server::conn::http1::Builder,
    open: &Arc<Open>,
    connection: &Arc<Connection>,
    limits: ConnectionLimits,
    mut stop: watch::Receiver<bool>,
) {
    let service = {
        let (open, connection) = (open.clone(), connection.clone());
        hyper::service::service_fn(move |request: hyper::Request<hyper::body::Incoming>| {
            let in_flight = InFlight::new(open.clone(), connection.clone());
            let app = app.clone();
            async move {
                let response =
                    tower::ServiceExt::oneshot(app, request.map(axum::body::Body::new)).await;
                drop(in_flight);
                response
            }
        })
    };
    let served = http.serve_connection(TokioIo::new(stream), service);
    tokio::pin!(served);
    let mut stopping = false;
    loop {
        let idle_deadline = if connection.in_flight.load(Ordering::Acquire) > 0 {
            Instant::now() + limits.idle_timeout
        } else {
            open.epoch
                + Duration::from_millis(connection.idle_since_ms.load(Ordering::Acquire))
                + limits.idle_timeout
        };
        tokio::select! {
            result = served.as_mut() => {
                if let Err(e) = result {
                    tracing::debug!(error = %e, "connection ended");
                }
                return;
            }
            _ = connection.close.notified() => {
                tracing::debug!("connection closed to make room for a newer one");
                return;
            }
            () = stopped(&mut stop), if !stopping => {
                served.as_mut().graceful_shutdown();
                stopping = true;
            }
            _ = tokio::time::sleep_until(idle_deadline), if !stopping => {
                let idle = connection.in_flight.load(Ordering::Acquire) == 0
                    && open.now_ms()
                        >= connection.idle_since_ms.load(Ordering::Acquire)
                            + limits.idle_timeout.as_millis() as u64;
                if idle {
                    tracing::debug!("idle connection closed");
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_follows_the_open_file_limit_unless_configured() {
        assert_eq!(connection_bound(0, 20_000), 20_000 - 256);
        assert_eq!(connection_bound(0, 300), 150);
        assert_eq!(connection_bound(0, 10), 16);
        assert_eq!(connection_bound(8, 20_000), 8);
    }

    #[test]
    fn the_longest_idle_connection_makes_room_and_busy_ones_never_do() {
        let open = Open {
            epoch: Instant::now(),
            next_id: AtomicU64::new(0),
            connections: Mutex::new(HashMap::new()),
        };
        let (first, a) = open.admit(2).unwrap();
        let (_, b) = open.admit(2).unwrap();
        a.idle_since_ms.store(0, Ordering::Release);
        b.idle_since_ms.store(5, Ordering::Release);
        let (_, c) = open.admit(2).unwrap();
        assert!(!open.connections.lock().unwrap().contains_key(&first));
        b.in_flight.store(1, Ordering::Release);
        c.in_flight.store(1, Ordering::Release);
        assert!(open.admit(2).is_none(), "every connection is busy");
    }
}
