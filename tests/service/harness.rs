//! Starting servers and databases for the tests, and a small HTTP client.

use glidepath::service::{self, Server, ServiceConfig};
use reqwest::StatusCode;
use serde_json::{Value, json};
use std::sync::OnceLock;

/// Which database a test runs against.
#[derive(Clone, Copy, Debug)]
pub enum Backend {
    Sqlite,
    Postgres,
}

/// A database for one test, removed at the end (SQLite) or left for inspection (PostgreSQL,
/// in the scratch cluster).
pub struct TestDb {
    pub url: String,
    _dir: Option<tempfile::TempDir>,
}

fn postgres_admin_url() -> Option<String> {
    static URL: OnceLock<Option<String>> = OnceLock::new();
    URL.get_or_init(|| {
        if let Ok(url) = std::env::var("GLIDEPATH_TEST_POSTGRES_URL") {
            return Some(url);
        }
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/.ci/start-postgres");
        if !std::path::Path::new("/usr/lib/postgresql/15/bin/initdb").exists() {
            return None;
        }
        let out = std::process::Command::new("sh")
            .args([script, "/var/tmp/glidepath-test-pg", "55433"])
            .output()
            .ok()?;
        if !out.status.success() {
            eprintln!(
                "could not start a scratch PostgreSQL: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            return None;
        }
        Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
    })
    .clone()
}

impl TestDb {
    /// A fresh database, or `None` (with the reason printed) when PostgreSQL is unavailable
    /// outside CI.
    pub async fn new(backend: Backend) -> Option<TestDb> {
        match backend {
            Backend::Sqlite => {
                let dir = tempfile::tempdir().unwrap();
                let url = format!("sqlite:{}", dir.path().join("glidepath.db").display());
                Some(TestDb {
                    url,
                    _dir: Some(dir),
                })
            }
            Backend::Postgres => {
                let Some(admin) = postgres_admin_url() else {
                    if std::env::var("CI").as_deref() == Ok("true") {
                        panic!(
                            "CI=true but no PostgreSQL: set GLIDEPATH_TEST_POSTGRES_URL or install postgresql-15"
                        );
                    }
                    eprintln!("SKIPPED: no PostgreSQL (set GLIDEPATH_TEST_POSTGRES_URL)");
                    return None;
                };
                let name = format!(
                    "glidepath_test_{}",
                    &glidepath::store::new_id().replace('-', "")[..16]
                );
                let pool = sqlx::PgPool::connect(&admin)
                    .await
                    .expect("connect to PostgreSQL");
                sqlx::query(&format!("CREATE DATABASE {name}"))
                    .execute(&pool)
                    .await
                    .expect("create a test database");
                pool.close().await;
                let base = admin.rsplit_once('/').map_or(admin.as_str(), |(b, _)| b);
                Some(TestDb {
                    url: format!("{base}/{name}"),
                    _dir: None,
                })
            }
        }
    }
}

/// Runs a test body on SQLite and on PostgreSQL.
#[macro_export]
macro_rules! on_both_databases {
    ($name:ident, $body:expr) => {
        mod $name {
            use super::*;
            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn sqlite() {
                if let Some(db) =
                    $crate::harness::TestDb::new($crate::harness::Backend::Sqlite).await
                {
                    ($body)(db).await;
                }
            }
            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn postgres() {
                if let Some(db) =
                    $crate::harness::TestDb::new($crate::harness::Backend::Postgres).await
                {
                    ($body)(db).await;
                }
            }
        }
    };
}

pub fn test_config(db: &TestDb) -> ServiceConfig {
    ServiceConfig {
        listen: "127.0.0.1:0".into(),
        database_url: db.url.clone(),
        job_poll_interval_s: 0.05,
        replan_interval_s: 0.0,
        // Small enough that an oversized test body fits in the socket buffers: the server
        // answers 413 before the client has to stop writing (no reset mid-send).
        max_body_bytes: 64 * 1024,
        // The tests write their datasets into temporary directories.
        dataset_dirs: vec![std::env::temp_dir()],
        // Ensembles only where a test asks for them (tests/service/ensembles.rs): elsewhere
        // they would only load the two cores behind the surfacings the tests time and count.
        ensemble_members: 0,
        ..ServiceConfig::default()
    }
}

pub const ADMIN: &str = "gp_test_admin_token_0123456789abcdef";

/// A running server and a client for it.
pub struct TestServer {
    pub server: Option<Server>,
    pub base: String,
    pub http: reqwest::Client,
}

impl TestServer {
    pub async fn start(db: &TestDb) -> TestServer {
        Self::start_with(test_config(db)).await
    }

    pub async fn start_with(config: ServiceConfig) -> TestServer {
        let server = service::start(config, Some(ADMIN.into()))
            .await
            .expect("server starts");
        let base = format!("http://{}", server.addr);
        TestServer {
            server: Some(server),
            base,
            http: reqwest::Client::new(),
        }
    }

    pub async fn stop(&mut self) {
        if let Some(s) = self.server.take() {
            s.shutdown().await;
        }
    }

    pub async fn send(
        &self,
        method: reqwest::Method,
        token: Option<&str>,
        path: &str,
        body: Option<&Value>,
    ) -> (StatusCode, Value) {
        let mut req = self.http.request(method, format!("{}{path}", self.base));
        if let Some(t) = token {
            req = req.bearer_auth(t);
        }
        if let Some(b) = body {
            req = req.json(b);
        }
        let resp = req.send().await.expect("request sent");
        let status = resp.status();
        let text = resp.text().await.unwrap();
        let value = serde_json::from_str(&text).unwrap_or(Value::String(text));
        (status, value)
    }

    pub async fn post(&self, token: &str, path: &str, body: &Value) -> (StatusCode, Value) {
        self.send(reqwest::Method::POST, Some(token), path, Some(body))
            .await
    }

    pub async fn get(&self, token: &str, path: &str) -> (StatusCode, Value) {
        self.send(reqwest::Method::GET, Some(token), path, None)
            .await
    }

    /// POST of raw bytes (a telemetry file), with the `Glidepath-Duplicate` header's value.
    pub async fn post_bytes(
        &self,
        token: &str,
        path: &str,
        bytes: Vec<u8>,
    ) -> (StatusCode, Value, bool) {
        let resp = self
            .http
            .post(format!("{}{path}", self.base))
            .bearer_auth(token)
            .header(reqwest::header::CONTENT_TYPE, "application/octet-stream")
            .body(bytes)
            .send()
            .await
            .expect("request sent");
        let status = resp.status();
        let duplicate = resp
            .headers()
            .get("glidepath-duplicate")
            .is_some_and(|v| v == "true");
        let text = resp.text().await.unwrap();
        let value = serde_json::from_str(&text).unwrap_or(Value::String(text));
        (status, value, duplicate)
    }

    /// POST that must succeed.
    pub async fn ok_post(&self, token: &str, path: &str, body: &Value) -> Value {
        let (s, v) = self.post(token, path, body).await;
        assert!(s.is_success(), "POST {path}: {s} {v}");
        v
    }

    pub async fn ok_get(&self, token: &str, path: &str) -> Value {
        let (s, v) = self.get(token, path).await;
        assert!(s.is_success(), "GET {path}: {s} {v}");
        v
    }

    /// Registers a glider and an ingest token for it.
    pub async fn glider(&self, name: &str) -> (String, String) {
        let g = self
            .ok_post(
                ADMIN,
                "/v1/gliders",
                &json!({"name": name, "battery_pack": "li-ion-standard"}),
            )
            .await;
        let t = self
            .ok_post(
                ADMIN,
                "/v1/tokens",
                &json!({"role": "ingest", "glider": name}),
            )
            .await;
        (
            g["id"].as_str().unwrap().to_string(),
            t["token"].as_str().unwrap().to_string(),
        )
    }

    /// Creates and starts a mission flying `plan` with the glider.
    pub async fn started_mission(
        &self,
        glider: &str,
        plan: &glidepath::mission::MissionPlan,
    ) -> String {
        let m = self
            .ok_post(
                ADMIN,
                "/v1/missions",
                &json!({"plan": plan, "glider": glider}),
            )
            .await;
        let id = m["id"].as_str().unwrap().to_string();
        self.ok_post(ADMIN, &format!("/v1/missions/{id}/start"), &json!({}))
            .await;
        id
    }
}

/// The "truth": a mission through a current and with a consumption the service does not know.
pub fn truth(
    plan: &glidepath::mission::MissionPlan,
    current: glidepath::env::Current,
    factor: f64,
) -> glidepath::mission::MissionResult {
    use glidepath::env::Environment;
    use glidepath::env::analytic::{DeepOcean, UniformCurrent};
    use glidepath::vehicle::calibrated::AsObserved;
    use glidepath::vehicle::seaexplorer::SeaExplorer;
    let vehicle = SeaExplorer::default_config();
    let resolved = plan.validate(&vehicle, "truth").unwrap();
    let scaled = AsObserved {
        inner: &vehicle,
        factor,
        glides: None,
    };
    let field = UniformCurrent(current);
    glidepath::mission::run_mission(
        &resolved.with_payload_power_scaled(factor),
        &scaled,
        Environment::new(&field, &DeepOcean),
        glidepath::mission::MissionState::at_launch(&resolved),
        &mut glidepath::dive::NoSteps,
    )
}

/// A surfacing body as the management system would post it.
pub fn report(s: &glidepath::mission::SurfacingRecord) -> Value {
    json!({
        "time": chrono::DateTime::from_timestamp_millis((s.time_s * 1000.0).round() as i64)
            .unwrap()
            .to_rfc3339_opts(chrono::SecondsFormat::Millis, true),
        "lat_deg": s.position.lat_deg,
        "lon_deg": s.position.lon_deg,
        "dive": s.dive,
        "battery_percent": s.energy_left_percent,
        "heading_deg": s.commanded_heading_deg,
    })
}

pub fn end_time_s(forecast: &Value) -> f64 {
    forecast["end"]["time_s"].as_f64().unwrap()
}

pub fn end_energy(forecast: &Value) -> f64 {
    forecast["end"]["energy_left_percent"].as_f64().unwrap()
}
