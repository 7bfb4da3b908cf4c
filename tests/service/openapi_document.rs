//! The OpenAPI document as other tools read it (issue 9, defect 6): valid OpenAPI 3.1 for a
//! standard validator, a client generated from it that builds, query parameters where the
//! server reads them, enum-like filters checked, and request examples the server accepts.
//!
//! The validator (`openapi-spec-validator`) and the generator (`openapi-python-client`) are
//! installed once into a virtual environment under `$GLIDEPATH_TOOLS_DIR` (default
//! `/var/tmp/glidepath-tools`). Without Python or PyPI the test says SKIPPED, except under
//! `CI=true`, where it fails.

use crate::harness::*;
use crate::on_both_databases;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

const VALIDATOR: &str = "openapi-spec-validator==0.7.1";
const GENERATOR: &str = "openapi-python-client==0.29.1";

fn document() -> Value {
    glidepath::service::openapi::json()
}

/// Every operation of the document: (method, path, operation).
fn operations(doc: &Value) -> Vec<(String, String, Value)> {
    let mut all = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            if ["get", "post", "put", "patch", "delete"].contains(&method.as_str()) {
                all.push((method.clone(), path.clone(), op.clone()));
            }
        }
    }
    all
}

#[test]
fn operation_ids_are_unique_and_path_parameters_are_in_the_path() {
    let doc = document();
    let mut seen = std::collections::BTreeMap::<String, Vec<String>>::new();
    let mut misplaced = Vec::new();
    for (method, path, op) in operations(&doc) {
        let id = op["operationId"].as_str().unwrap_or("").to_string();
        seen.entry(id).or_default().push(format!("{method} {path}"));
        for p in op["parameters"].as_array().into_iter().flatten() {
            let name = p["name"].as_str().unwrap();
            if p["in"] == "path" && !path.contains(&format!("{{{name}}}")) {
                misplaced.push(format!("{method} {path}: `{name}`"));
            }
        }
    }
    let repeated: Vec<String> = seen
        .iter()
        .filter(|(_, ops)| ops.len() > 1)
        .map(|(id, ops)| format!("`{id}` × {}", ops.len()))
        .collect();
    assert!(
        repeated.is_empty(),
        "operation ids used more than once: {repeated:?}"
    );
    assert!(
        misplaced.is_empty(),
        "declared `in: path` but not in the path: {misplaced:?}"
    );
}

/// The tools' virtual environment, installed on first use; `None` (outside CI) when it cannot
/// be installed here.
fn tools() -> Option<PathBuf> {
    let root = std::env::var_os("GLIDEPATH_TOOLS_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/var/tmp/glidepath-tools"));
    let venv = root.join("openapi-venv-0.7.1-0.29.1");
    let ready = venv.join("installed");
    if ready.is_file() {
        return Some(venv);
    }
    let install = || -> Result<(), String> {
        std::fs::create_dir_all(&root).map_err(|e| format!("{}: {e}", root.display()))?;
        run(Command::new("python3").args(["-m", "venv"]).arg(&venv))?;
        run(Command::new(venv.join("bin/pip")).args([
            "install",
            "--quiet",
            "--disable-pip-version-check",
            VALIDATOR,
            GENERATOR,
        ]))?;
        std::fs::write(&ready, format!("{VALIDATOR}\n{GENERATOR}\n")).map_err(|e| e.to_string())
    };
    match install() {
        Ok(()) => Some(venv),
        Err(e) if std::env::var("CI").as_deref() == Ok("true") => {
            panic!("cannot install the OpenAPI tools under CI: {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: cannot install the OpenAPI tools ({e})");
            None
        }
    }
}

/// Runs a command; its output when it fails.
fn run(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if out.status.success() {
        Ok(text)
    } else {
        Err(format!("{cmd:?} failed: {text}"))
    }
}

#[test]
fn a_standard_validator_accepts_the_document_and_a_generated_client_builds() {
    let Some(venv) = tools() else { return };
    let dir = tempfile::tempdir().unwrap();
    let doc = dir.path().join("openapi.yaml");
    std::fs::write(&doc, glidepath::service::openapi::yaml()).unwrap();
    let validated = run(Command::new(venv.join("bin/openapi-spec-validator"))
        .args(["--errors", "all"])
        .arg(&doc));
    assert!(validated.is_ok(), "{}", validated.unwrap_err());
    let client = dir.path().join("client");
    // No formatter hook: the client is built as generated.
    let settings = dir.path().join("generator.yaml");
    std::fs::write(&settings, "post_hooks: []\n").unwrap();
    let generated = run(Command::new(venv.join("bin/openapi-python-client"))
        .args(["generate", "--meta", "none", "--config"])
        .arg(&settings)
        .arg("--path")
        .arg(&doc)
        .arg("--output-path")
        .arg(&client));
    let text = generated.unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !text.contains("Warning"),
        "the generator skipped parts: {text}"
    );
    // Builds: every generated module compiles and imports.
    run(Command::new(venv.join("bin/python"))
        .args(["-m", "compileall", "-q"])
        .arg(&client))
    .unwrap_or_else(|e| panic!("{e}"));
    let import = "import importlib, pkgutil, sys\n\
        sys.path.insert(0, sys.argv[1])\n\
        import client\n\
        mods = [m.name for m in pkgutil.walk_packages(client.__path__, 'client.')]\n\
        [importlib.import_module(m) for m in mods]\n\
        from client.api.missions import list_missions\n\
        from client.api.datasets import list_jobs\n\
        print(len(mods))";
    let imported = run(Command::new(venv.join("bin/python"))
        .args(["-c", import])
        .arg(client.parent().unwrap_or(Path::new("."))));
    assert!(imported.is_ok(), "{}", imported.unwrap_err());
}

on_both_databases!(
    enum_like_query_parameters_refuse_unknown_values,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        for (path, allowed) in [
            ("/v1/missions?status=bogus", "planned"),
            ("/v1/jobs?kind=bogus", "replan"),
        ] {
            let (status, p) = s.get(ADMIN, path).await;
            assert_eq!(status.as_u16(), 400, "{path}: {p}");
            let detail = p["detail"].as_str().unwrap_or_default();
            assert!(
                detail.contains("bogus") && detail.contains(allowed),
                "{path}: {p}"
            );
        }
        assert_eq!(
            s.ok_get(ADMIN, "/v1/missions?status=active").await,
            json!([])
        );
        assert_eq!(s.ok_get(ADMIN, "/v1/jobs?kind=fetch").await, json!([]));
        s.stop().await;
    }
);

/// JSON objects written in backticks in a description (`{"a": 1}`).
fn described_examples(text: &str) -> Vec<Value> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|t| t.starts_with('{'))
        .filter_map(|t| serde_json::from_str(t).ok())
        .collect()
}

on_both_databases!(
    the_documents_glider_examples_are_accepted,
    |db: TestDb| async move {
        let mut s = TestServer::start(&db).await;
        let doc = glidepath::service::openapi::json();
        let glider = &doc["components"]["schemas"]["NewGlider"];
        let mut bodies: Vec<Value> = glider.get("example").into_iter().cloned().collect();
        let calibration = glider["properties"]["calibration"]["description"]
            .as_str()
            .unwrap();
        for (i, c) in described_examples(calibration).into_iter().enumerate() {
            bodies.push(json!({"name": format!("SEA-DOC{i}"), "calibration": c}));
        }
        for body in &bodies {
            let (status, p) = s.post(ADMIN, "/v1/gliders", body).await;
            assert_eq!(status.as_u16(), 201, "{body}: {p}");
        }
        assert!(
            bodies.len() >= 2,
            "a request example and the described one: {glider}"
        );
        // A calibration the schema refuses is named as JSON sent, not as a TOML file.
        let (status, p) = s
            .post(
                ADMIN,
                "/v1/gliders",
                &json!({"name": "SEA-BADCAL", "calibration": {"hydrodynamics": {"drag_coefficient_c_d0": 0.3}}}),
            )
            .await;
        assert_eq!(
            (status.as_u16(), p["field"].as_str()),
            (422, Some("calibration")),
            "{p}"
        );
        let detail = p["detail"].as_str().unwrap();
        assert!(
            !detail.contains("TOML")
                && detail.contains("hydrodynamics")
                && detail.contains("drag_coefficient_c_d0"),
            "{detail}"
        );
        s.stop().await;
    }
);
