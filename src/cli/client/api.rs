//! The HTTP client of `glidepath client`: where the service is, the token it is called with,
//! and JSON requests and answers.

use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::Value;
use std::time::Duration;

#[derive(Args, Clone)]
pub struct Connection {
    /// Service URL.
    #[arg(
        long,
        env = "GLIDEPATH_SERVER",
        default_value = "http://127.0.0.1:8080"
    )]
    server: String,
    /// API token.
    #[arg(long, env = "GLIDEPATH_TOKEN", hide_env_values = true)]
    token: String,
}

pub(super) struct Api {
    pub(super) http: reqwest::Client,
    pub(super) base: String,
    pub(super) token: String,
}

impl Api {
    pub(super) fn new(conn: &Connection) -> Result<Self> {
        glidepath::service::install_crypto_provider();
        Ok(Self {
            http: reqwest::Client::builder()
                .timeout(Duration::from_secs(120))
                .build()?,
            base: conn.server.trim_end_matches('/').to_string(),
            token: conn.token.clone(),
        })
    }

    pub(super) async fn call(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<&Value>,
    ) -> Result<Value> {
        let (status, value) = self.request(method, path, body).await?;
        if !status.is_success() {
            bail!("{path}: {status}: {value}");
        }
        Ok(value)
    }

    /// The answer's status and body, whatever the status.
    pub(super) async fn request(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<&Value>,
    ) -> Result<(reqwest::StatusCode, Value)> {
        let mut req = self
            .http
            .request(method, format!("{}{path}", self.base))
            .bearer_auth(&self.token);
        if let Some(b) = body {
            req = req.json(b);
        }
        let resp = req
            .send()
            .await
            .with_context(|| format!("cannot reach {}", self.base))?;
        let status = resp.status();
        let text = resp.text().await?;
        Ok((
            status,
            serde_json::from_str(&text).unwrap_or(Value::String(text)),
        ))
    }
}
