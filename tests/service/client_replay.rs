//! `glidepath client replay` against the running service: it compares every forecast with the
//! true mission's end, prints no NaN, and refuses to mix its true mission with reports a
//! mission already holds.

use crate::harness::*;
use crate::on_both_databases;
use glidepath::env::Current;

/// Runs the replay command of a true mission through still water with the model's consumption.
async fn replay(base: &str, token: &str, glider: &str) -> (bool, String, String) {
    let (base, token, glider) = (base.to_string(), token.to_string(), glider.to_string());
    let out = tokio::task::spawn_blocking(move || {
        std::process::Command::new(env!("CARGO_BIN_EXE_glidepath"))
            .args(["client", "replay", "--server", &base, "--glider", &glider])
            .args(["--plan", "examples/nice-calvi.toml", "--current", "0,0"])
            .args(["--energy-factor", "1"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("GLIDEPATH_TOKEN", &token)
            .output()
            .unwrap()
    })
    .await
    .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

on_both_databases!(
    a_replay_compares_with_the_truth_and_never_mixes_missions,
    |db: TestDb| async move {
        let s = TestServer::start(&db).await;
        let (_, ingest) = s.glider("SEA-REPLAY").await;
        let plan = glidepath::mission::scenarios::nice_calvi();
        s.started_mission("SEA-REPLAY", &plan).await;
        let (ok, out, err) = replay(&s.base, ADMIN, "SEA-REPLAY").await;
        assert!(ok, "{out}{err}");
        assert!(!out.contains("NaN"), "{out}");
        let lines: Vec<&str> = out.lines().collect();
        let rec = truth(&plan, Current::ZERO, 1.0).surfacings;
        assert_eq!(lines.len(), rec.len(), "{out}");
        // The last report completes the plan: no heading, and its forecast is within the final
        // surface period of the truth's end (the true mission ends after it).
        let last = lines.last().unwrap();
        assert!(last.contains("heading     —"), "{last}");
        let hours: f64 = last
            .split(" h against the truth")
            .next()
            .and_then(|s| s.rsplit('(').next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no comparison with the truth in {last}"));
        assert!(hours.abs() <= 0.25, "{last}");
        assert!(
            last.contains("(+0.00)") || last.contains("(-0.00)"),
            "{last}"
        );

        // Again, on the glider whose mission holds those reports: refused before posting.
        let (ok, out, err) = replay(&s.base, ADMIN, "SEA-REPLAY").await;
        assert!(!ok, "{out}");
        assert!(err.contains("already holds"), "{err}");
        assert!(out.is_empty(), "{out}");

        // An ingest token cannot read the mission's reports: the first answer tells.
        let second = s.started_mission("SEA-REPLAY", &plan).await;
        s.ok_post(
            &ingest,
            "/v1/gliders/SEA-REPLAY/surfacings",
            &report(&rec[0]),
        )
        .await;
        let (ok, out, err) = replay(&s.base, &ingest, "SEA-REPLAY").await;
        assert!(!ok, "{out}");
        assert!(
            err.contains("already had") && err.contains(&second),
            "{err}"
        );
    }
);
