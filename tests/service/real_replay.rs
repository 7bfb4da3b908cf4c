//! Real SeaExplorer missions through the running service, from their raw files only: every
//! navigation and payload file posted to `POST /v1/gliders/{id}/telemetry` as the management
//! system would, in dive order, and every answer checked against what the glider really did.
//! The same missions and plans as `tests/real_missions.rs` (`common::real`).

use crate::common::real::{RealMission, sea035, sea046};
use crate::harness::*;
use crate::on_both_databases;
use glidepath::vehicle::seaexplorer::SeaExplorer;
use serde_json::Value;

/// Posts every file of a mission; returns the answers to the navigation files that carried a
/// fix, with their file's cycle.
async fn replay(s: &TestServer, glider: &str, ingest: &str, m: &RealMission) -> Vec<(u32, Value)> {
    let mut answers = Vec::new();
    for f in &m.files {
        for (name, bytes) in &f.raw {
            let (status, answer, duplicate) = s
                .post_bytes(
                    ingest,
                    &format!("/v1/gliders/{glider}/telemetry?file={name}"),
                    bytes.clone(),
                )
                .await;
            assert_eq!(status, 201, "{name}: {answer}");
            assert!(!duplicate);
            assert_eq!(answer["file"]["name"], name.as_str());
            if name.contains(".gli.") && answer["surfacing"].is_object() {
                answers.push((f.cycle, answer));
            }
        }
    }
    answers
}

fn f64_of(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// What every real replay through the service must show.
fn check_answers(m: &RealMission, answers: &[(u32, Value)]) {
    let mut sigma = f64::INFINITY;
    for (cycle, a) in answers {
        let status = a["surfacing"]["status"].as_str().unwrap();
        let f = &a["forecast"];
        if status != "used" {
            // Only the drift while the glider waited to be recovered after its mission.
            assert!(
                a["surfacing"]["time"].as_str().unwrap()
                    > glidepath::report::rfc3339(m.real_end_s).as_str(),
                "{} file {cycle}: {status}: {}",
                m.name,
                a["surfacing"]["flag"]
            );
            continue;
        }
        let factor = f64_of(&f["energy_calibration"]["factor"]);
        assert!(
            (0.5..=2.0).contains(&factor),
            "file {cycle}: factor {factor}"
        );
        let sg = f64_of(&f["energy_calibration"]["sigma"]);
        assert!(sg <= sigma + 1e-12, "file {cycle}: sigma grew to {sg}");
        sigma = sg;
        assert_eq!(
            f["end"]["stop_reason"], "plan complete",
            "{} file {cycle}: {}",
            m.name, f["warnings"]
        );
        // The surfacing came from the file's own fix, and the glider's voltage became a battery
        // reading.
        assert_eq!(
            a["surfacing"]["dive"].as_u64().unwrap(),
            (*cycle - 1) as u64
        );
        // A file that logs a dive after its fix is forecast from where that dive ended, later
        // than the fix.
        let fix_s = chrono::DateTime::parse_from_rfc3339(a["surfacing"]["time"].as_str().unwrap())
            .unwrap()
            .timestamp() as f64;
        if f["start"]["estimated"] == true {
            assert!(f64_of(&f["start"]["time_s"]) > fix_s + 60.0, "file {cycle}");
        } else {
            assert!(
                (f64_of(&f["start"]["time_s"]) - fix_s).abs() < 1.0,
                "file {cycle}"
            );
        }
    }
}

on_both_databases!(sea035_replayed_from_its_files, |db: TestDb| async move {
    let vehicle = SeaExplorer::default_config();
    let Some(m) = sea035(&vehicle) else { return };
    let mut s = TestServer::start(&db).await;
    let (_, ingest) = s.glider("SEA035").await;
    s.started_mission("SEA035", &m.plan).await;
    let answers = replay(&s, "SEA035", &ingest, &m).await;
    assert_eq!(answers.len(), 14, "every navigation file carries a fix");
    check_answers(&m, &answers);
    // From the 10th surfacing on, the end within 3 % of the time remaining (median), never
    // worse than 15 % or an hour.
    let mut rel = Vec::new();
    for (k, (cycle, a)) in answers.iter().enumerate() {
        let f = &a["forecast"];
        let start = f64_of(&f["start"]["time_s"]);
        let remaining = m.real_end_s - start;
        let end = f64_of(&f["end"]["time_s"]) - f64_of(&f["surface_time_s"]);
        if k + 1 >= 10 && remaining > 600.0 {
            let err = end - m.real_end_s;
            eprintln!("file {cycle}: end {err:+.0} s of {remaining:.0} s");
            assert!(
                err.abs() <= (0.15 * remaining).max(3600.0),
                "file {cycle}: {err:+.0} s"
            );
            rel.push((err / remaining).abs());
        }
    }
    rel.sort_by(|a, b| a.total_cmp(b));
    assert!(rel.len() >= 2 && rel[rel.len() / 2] <= 0.03, "{rel:?}");
    // The trim the service learned is this glider's (its logs' calibration: +144 cc).
    let last = &answers[answers.len() - 2].1["forecast"];
    let trim = f64_of(&last["buoyancy"]["terms"]["trim_cc"]);
    assert!((110.0..180.0).contains(&trim), "{trim}");
    assert!(
        last["current_model"]["reason"]
            .as_str()
            .unwrap()
            .contains("cycles")
    );
    // The same file again is the same answer.
    let (name, bytes) = &m.files[5].raw[0];
    let (status, again, duplicate) = s
        .post_bytes(
            &ingest,
            &format!("/v1/gliders/SEA035/telemetry?file={name}"),
            bytes.clone(),
        )
        .await;
    assert_eq!(status, 200);
    assert!(duplicate);
    assert_eq!(again["forecast"]["id"], answers[5].1["forecast"]["id"]);
    s.stop().await;
});

on_both_databases!(sea046_replayed_from_its_files, |db: TestDb| async move {
    let vehicle = SeaExplorer::default_config();
    let Some(m) = sea046(&vehicle) else { return };
    let mut s = TestServer::start(&db).await;
    let (_, ingest) = s.glider("SEA046").await;
    s.started_mission("SEA046", &m.plan).await;
    let answers = replay(&s, "SEA046", &ingest, &m).await;
    // The first file holds no fix (its dive still teaches the model).
    assert_eq!(answers.len(), 4);
    check_answers(&m, &answers);
    // The full-rate payload files gave the density profile the forecast flies in.
    let f = &answers.last().unwrap().1["forecast"];
    assert!(
        f["buoyancy"]["windows_with_ctd"].as_u64().unwrap() > 10,
        "{}",
        f["buoyancy"]
    );
    s.stop().await;
});

on_both_databases!(
    client_ingest_posts_a_folder_of_files_in_dive_order,
    |db: TestDb| async move {
        let vehicle = SeaExplorer::default_config();
        let Some(m) = sea046(&vehicle) else { return };
        let mut s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA046").await;
        s.started_mission("SEA046", &m.plan).await;
        // The files as a pilot has them on disk, given to the command in reverse order: the
        // command sorts them by cycle, navigation before payload.
        let dir = tempfile::tempdir().unwrap();
        let mut paths = Vec::new();
        for f in &m.files {
            for (name, bytes) in &f.raw {
                let p = dir.path().join(name);
                std::fs::write(&p, bytes).unwrap();
                paths.push(p);
            }
        }
        paths.reverse();
        let base = s.base.clone();
        let run = move |paths: Vec<std::path::PathBuf>| {
            std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
                .args(["client", "ingest", "--server", &base, "--glider", "SEA046"])
                .args(&paths)
                .env("GLIDEPATH_TOKEN", &ingest)
                .output()
                .unwrap()
        };
        let first = {
            let (run, paths) = (run.clone(), paths.clone());
            tokio::task::spawn_blocking(move || run(paths))
                .await
                .unwrap()
        };
        let out = String::from_utf8_lossy(&first.stdout).to_string();
        assert!(
            first.status.success(),
            "{out}{}",
            String::from_utf8_lossy(&first.stderr)
        );
        let lines: Vec<&str> = out.lines().collect();
        let files: usize = m.files.iter().map(|f| f.raw.len()).sum();
        assert_eq!(lines.len(), files + 1, "{out}");
        // Dive order: the first line is the lowest cycle's navigation file.
        let lowest = m.files.iter().map(|f| f.cycle).min().unwrap();
        assert!(
            lines[0].contains(&format!(".gli.sub.{lowest}")),
            "{}",
            lines[0]
        );
        assert!(lines[..files].iter().all(|l| l.contains("stored")), "{out}");
        assert!(
            lines[files].starts_with(&format!("{files} files, answer time p50")),
            "{out}"
        );
        // The model learned what the direct replay learns: four fixes used.
        let used = lines
            .iter()
            .filter(|l| l.contains("surfacing used"))
            .count();
        // Headings while there is one to steer, a dash once the plan is complete, never NaN.
        assert!(!out.contains("NaN"), "{out}");
        assert!(lines.iter().any(|l| l.contains('°')), "{out}");
        assert_eq!(used, 4, "{out}");
        // Again: every file is a duplicate, and nothing new is learned.
        let again = tokio::task::spawn_blocking(move || run(paths))
            .await
            .unwrap();
        let out = String::from_utf8_lossy(&again.stdout);
        assert!(again.status.success());
        assert_eq!(out.matches("duplicate").count(), files, "{out}");
        // A file that is no SeaExplorer log is refused before anything is posted.
        let stray = dir.path().join("notes.txt");
        std::fs::write(&stray, "pilot notes").unwrap();
        let base = s.base.clone();
        let bad = tokio::task::spawn_blocking(move || {
            std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
                .args(["client", "ingest", "--server", &base, "--glider", "SEA046"])
                .arg(&stray)
                .env("GLIDEPATH_TOKEN", "gp_unused")
                .output()
                .unwrap()
        })
        .await
        .unwrap();
        assert!(!bad.status.success());
        assert!(
            String::from_utf8_lossy(&bad.stderr).contains("notes.txt"),
            "{}",
            String::from_utf8_lossy(&bad.stderr)
        );
        s.stop().await;
    }
);
