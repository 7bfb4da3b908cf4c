//! The container files: the image listens on every interface from its own configuration, the
//! compose file takes its secrets from the environment, and the health check it runs answers
//! for a real server (and fails for a missing one).

use crate::harness::*;
use crate::on_both_databases;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/{path}")).unwrap()
}

/// The `test: [...]` command of the health check in the `glidepath` service of the compose file.
fn compose_health_command() -> Vec<String> {
    let compose = read("docker/compose.yaml");
    let service = compose
        .split("\n  glidepath:\n")
        .nth(1)
        .expect("a glidepath service in docker/compose.yaml");
    let service = service.split("\nvolumes:").next().unwrap();
    let test = service
        .lines()
        .skip_while(|l| l.trim() != "healthcheck:")
        .find_map(|l| l.trim().strip_prefix("test:"))
        .expect("the glidepath service has a healthcheck with a test");
    let words: Vec<String> = serde_json::from_str(test.trim()).unwrap();
    assert_eq!(words[0], "CMD", "{words:?}");
    words[1..].to_vec()
}

#[test]
fn the_image_listens_on_every_interface_from_its_own_configuration() {
    let dockerfile = read("docker/Dockerfile");
    assert!(
        dockerfile.contains("COPY docker/glidepath.toml /etc/glidepath/glidepath.toml"),
        "{dockerfile}"
    );
    assert!(!dockerfile.contains("GLIDEPATH_LISTEN"), "{dockerfile}");
    let text = read("docker/glidepath.toml");
    let config: toml::Value = toml::from_str(&text).unwrap();
    assert_eq!(config["listen"].as_str(), Some("0.0.0.0:8080"));
    // A configuration the server accepts as it is.
    let path = format!("{ROOT}/docker/glidepath.toml");
    let loaded =
        glidepath::service::config::ServiceConfig::load(Some(std::path::Path::new(&path))).unwrap();
    if std::env::var_os("GLIDEPATH_LISTEN").is_none() {
        assert_eq!(loaded.listen, "0.0.0.0:8080");
    }
}

#[test]
fn the_compose_file_takes_its_secrets_from_the_environment() {
    let compose = read("docker/compose.yaml");
    for line in compose.lines().map(str::trim) {
        if line.starts_with('#') {
            continue;
        }
        if let Some(value) = line.strip_prefix("POSTGRES_PASSWORD:") {
            assert!(value.trim().starts_with("${"), "a literal password: {line}");
        }
        if let Some(url) = line.strip_prefix("GLIDEPATH_DATABASE_URL:") {
            let credentials = url.trim().trim_start_matches("postgres://");
            let (_, password) = credentials.split_once(':').unwrap();
            assert!(password.starts_with("${"), "a literal password: {line}");
        }
    }
}

on_both_databases!(
    the_compose_health_check_answers_for_a_running_server,
    |db: TestDb| async move {
        let s = TestServer::start(&db).await;
        let command = compose_health_command();
        assert_eq!(command[0], "glidepath", "{command:?}");
        let run = |server: String| {
            let mut args: Vec<String> = command[1..].to_vec();
            let at = args.iter().position(|a| a == "--server").unwrap();
            args[at + 1] = server;
            tokio::task::spawn_blocking(move || {
                std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
                    .args(&args)
                    .output()
                    .unwrap()
            })
        };
        let up = run(s.base.clone()).await.unwrap();
        assert!(
            up.status.success(),
            "{}",
            String::from_utf8_lossy(&up.stderr)
        );
        // Nobody listens on port 9 of the loopback.
        let down = run("http://127.0.0.1:9".into()).await.unwrap();
        assert!(!down.status.success());
        assert!(
            String::from_utf8_lossy(&down.stderr).contains("cannot reach"),
            "{}",
            String::from_utf8_lossy(&down.stderr)
        );
    }
);
