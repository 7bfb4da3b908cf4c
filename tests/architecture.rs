//! The shape of the library: modules import only downward (no cycles), and no source file grows
//! past what one reader holds in mind.
//!
//! The layers, lowest first, are the folder layout's: plain helpers (`time`, `names`, `stats`,
//! `geo`), the environment (`env`), the vehicle models (`vehicle`), reading files (`io`), one
//! dive (`dive`), a whole mission (`mission`), the internal model of a mission being flown
//! (`supervision`), path planning (`planning`), reports (`report`), storage (`store`) and the service (`service`). Code in a
//! layer may name its own layer and those below it, never one above (its tests included): a
//! planner, an ensemble or a picture plugs in on top without the core knowing of it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The layers, lowest first; modules on one line are one layer (they may not name each other).
const LAYERS: &[&[&str]] = &[
    &["time", "names", "stats", "geo"],
    &["env"],
    &["vehicle"],
    &["io"],
    &["dive"],
    &["mission"],
    &["supervision"],
    &["planning"],
    &["report"],
    &["store"],
    &["service"],
];

/// Lines a source file may have.
const MAX_LINES: usize = 600;

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level library module a file under `src/` belongs to (`src/env/grid.rs` → `env`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    Some(first.trim_end_matches(".rs").to_string())
}

/// Every `crate::name` a file's code names (comments left out), with the line.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let code = match line.find("//") {
            Some(k) => &line[..k],
            None => line,
        };
        let mut rest = code;
        while let Some(k) = rest.find("crate::") {
            let after = &rest[k + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            // `$crate::` in macros is the crate too; `super::` paths stay within a module.
            found.push((i + 1, name));
            rest = after;
        }
    }
    found
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn modules_import_only_downward() {
    let src = src_dir();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut unknown = Vec::new();
    let mut upward = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else {
            continue;
        };
        // The binary's own modules and the crate root sit above every layer.
        if matches!(module.as_str(), "cli" | "main" | "lib") {
            continue;
        }
        let Some(own) = layer_of(&module) else {
            unknown.push(module);
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        for (line, name) in crate_paths(&text) {
            match layer_of(&name) {
                Some(l) if l > own || (l == own && name != module) => upward.push(format!(
                    "{}:{line}: `{module}` names `crate::{name}`",
                    file.strip_prefix(&src).unwrap().display()
                )),
                Some(_) => {}
                None if name == "scenarios" => upward.push(format!(
                    "{}:{line}: `{module}` names `crate::mission::scenarios` (the built-in plans, above every layer)",
                    file.strip_prefix(&src).unwrap().display()
                )),
                None => {}
            }
        }
    }
    assert!(
        unknown.is_empty(),
        "modules in no layer (add them to LAYERS): {unknown:?}"
    );
    assert!(
        upward.is_empty(),
        "imports that point up a layer (or across one):\n{}",
        upward.join("\n")
    );
}

#[test]
fn every_library_module_is_in_a_layer() {
    let lib = std::fs::read_to_string(src_dir().join("lib.rs")).unwrap();
    let declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';'))
        .collect();
    assert!(declared.len() >= 10, "lib.rs declares {declared:?}");
    let missing: Vec<&&str> = declared.iter().filter(|m| layer_of(m).is_none()).collect();
    assert!(missing.is_empty(), "not in any layer: {missing:?}");
}

#[test]
fn no_source_file_is_longer_than_a_reader_holds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    let mut long: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for file in &files {
        let lines = std::fs::read_to_string(file).unwrap().lines().count();
        if lines > MAX_LINES {
            long.entry(lines)
                .or_default()
                .push(file.strip_prefix(root).unwrap().display().to_string());
        }
    }
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines (split them along their seams): {long:?}"
    );
}

#[test]
fn the_import_reader_sees_paths_and_skips_comments() {
    let text = "use crate::env::Current; // crate::service is only a comment\n\
                let x = crate::geo::GeoPoint::new(1.0, 2.0); crate::time::rfc3339(0.0);\n\
                /// [`crate::store`] in a doc comment\n";
    let found: Vec<String> = crate_paths(text).into_iter().map(|(_, n)| n).collect();
    assert_eq!(found, ["env", "geo", "time"]);
}
