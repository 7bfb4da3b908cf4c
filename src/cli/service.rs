//! `glidepath serve`, `glidepath token` and `glidepath openapi`: the service's own commands.

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use glidepath::service::{self, ServiceConfig};
use glidepath::store::Store;
use glidepath::store::tokens::{Role, generate_token};
use std::path::{Path, PathBuf};

#[derive(Subcommand)]
pub enum TokenCommand {
    /// Create a token (printed once; only its hash is stored).
    Create {
        /// `admin`, `pilot` or `ingest`.
        #[arg(long)]
        role: String,
        /// The glider (id or name) an ingest token is bound to.
        #[arg(long)]
        glider: Option<String>,
        /// Who holds it.
        #[arg(long)]
        label: Option<String>,
        #[command(flatten)]
        db: DbOptions,
    },
    /// List tokens (without secrets).
    List {
        #[command(flatten)]
        db: DbOptions,
    },
    /// Revoke a token by id.
    Revoke {
        /// The token's id (as `token list` prints it), not the secret.
        id: String,
        #[command(flatten)]
        db: DbOptions,
    },
}

#[derive(clap::Args, Clone)]
pub struct DbOptions {
    /// Service configuration file (default: built-in defaults and GLIDEPATH_… variables).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Database URL (overrides the configuration).
    #[arg(long)]
    database_url: Option<String>,
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

fn load_config(
    config: Option<&Path>,
    listen: Option<String>,
    database_url: Option<String>,
) -> Result<ServiceConfig> {
    let mut c = ServiceConfig::load(config)?;
    if let Some(l) = listen {
        c.listen = l;
    }
    if let Some(d) = database_url {
        c.database_url = d;
    }
    Ok(c)
}

fn init_logging(config: &ServiceConfig) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env()
        .or_else(|_| EnvFilter::try_new(&config.log_level))
        .unwrap_or_else(|_| EnvFilter::new("info"));
    use std::io::IsTerminal;
    // Colours only for a person at a terminal: escape codes in a log file or a journal are noise.
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr);
    if config.log_format == "json" {
        let _ = builder.json().try_init();
    } else {
        let _ = builder.try_init();
    }
}

pub fn serve(
    config: Option<&Path>,
    listen: Option<String>,
    database_url: Option<String>,
) -> Result<()> {
    let config = load_config(config, listen, database_url)?;
    init_logging(&config);
    let admin = std::env::var("GLIDEPATH_ADMIN_TOKEN").ok();
    runtime()?.block_on(async move {
        let server = service::start(config.clone(), admin)
            .await
            .with_context(|| {
                format!(
                    "cannot start the service on {}",
                    glidepath::store::redact_url(&config.database_url)
                )
            })?;
        // The line scripts (and the tests) read the address from.
        println!("listening on http://{}", server.addr);
        if let Some(token) = &server.new_admin_token {
            println!("first admin token (shown once, store it now): {token}");
        }
        let stop = server.shutdown_handle();
        tokio::spawn(async move {
            service::shutdown_signal().await;
            tracing::info!("shutting down: finishing the requests in flight");
            let _ = stop.send(true);
        });
        server.wait().await;
        Ok(())
    })
}

pub fn token(command: TokenCommand) -> Result<()> {
    let db = match &command {
        TokenCommand::Create { db, .. }
        | TokenCommand::List { db }
        | TokenCommand::Revoke { db, .. } => db,
    };
    let config = load_config(db.config.as_deref(), None, db.database_url.clone())?;
    runtime()?.block_on(async move {
        let store = Store::open(&config.database_url).await.with_context(|| {
            format!(
                "cannot open {}",
                glidepath::store::redact_url(&config.database_url)
            )
        })?;
        let now = service::now_rfc3339();
        match command {
            TokenCommand::Create {
                role,
                glider,
                label,
                ..
            } => {
                let Some(role) = Role::parse(&role) else {
                    bail!("unknown role `{role}`: give admin, pilot or ingest");
                };
                let glider_id = match (role, glider) {
                    (Role::Ingest, Some(g)) => Some(
                        store
                            .glider(&g)
                            .await?
                            .with_context(|| format!("no glider `{g}` (register it first)"))?
                            .id,
                    ),
                    (Role::Ingest, None) => bail!("an ingest token needs --glider"),
                    (_, Some(_)) => bail!("only ingest tokens are bound to a glider"),
                    (_, None) => None,
                };
                let token = generate_token();
                let label = label.unwrap_or_else(|| format!("{} token (CLI)", role.as_str()));
                let id = store
                    .insert_token(&token, role, glider_id.as_deref(), &label, &now)
                    .await?;
                eprintln!("token {id} ({}) created; it is shown once:", role.as_str());
                println!("{token}");
            }
            TokenCommand::List { .. } => {
                for t in store.list_tokens().await? {
                    println!(
                        "{}  {:<6}  {:<36}  {}  {}{}",
                        t.id,
                        t.role,
                        t.glider_id.unwrap_or_else(|| "-".into()),
                        t.created_at,
                        t.label,
                        if t.revoked_at.is_some() {
                            "  (revoked)"
                        } else {
                            ""
                        }
                    );
                }
            }
            TokenCommand::Revoke { id, .. } => {
                if !store.revoke_token(&id, &now).await? {
                    bail!("no live token {id}");
                }
                eprintln!("token {id} revoked");
            }
        }
        store.close().await;
        Ok(())
    })
}

pub fn openapi(out: Option<&Path>) -> Result<()> {
    let yaml = service::openapi::yaml();
    match out {
        Some(p) => std::fs::write(p, yaml).with_context(|| format!("cannot write {}", p.display())),
        None => {
            print!("{yaml}");
            Ok(())
        }
    }
}
