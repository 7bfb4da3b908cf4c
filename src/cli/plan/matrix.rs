//! `plan matrix`: the graph's legs flown and printed (a summary, or `--json`), or written as
//! CSV matrices, JSON and GeoJSON.

use super::*;
use glidepath::planning::export::{matrix_csv_files, matrix_geojson, matrix_json};
use glidepath::planning::matrix::CostMatrix;

/// Flies the matrix of a set-up with a progress bar.
pub(super) fn fly(setup: &Setup, quiet: bool) -> (CostMatrix, f64) {
    let cost = setup.cost();
    let legs = (setup.graph.edges.len() * cost.profiles().len() * setup.departures_s.len()) as u64;
    let bar = progress_bar(legs, quiet);
    let started = Instant::now();
    let m = CostMatrix::fly(&setup.graph, &cost, &setup.departures_s, &|done| {
        bar.set_position(done)
    });
    bar.finish_and_clear();
    (m, started.elapsed().as_secs_f64())
}

use glidepath::planning::cost::TravelCost;

/// Says what the graph left out, on standard error.
pub(super) fn report_exclusions(graph: &Graph) {
    for x in &graph.excluded {
        eprintln!(
            "note: node {} ({}) left out: {}",
            x.node.id, x.node.name, x.why
        );
    }
    if !graph.excluded_legs.is_empty() {
        eprintln!(
            "note: {} legs left out (they cross land, shallows or a no-go zone)",
            graph.excluded_legs.len()
        );
    }
}

pub(super) fn matrix(
    graph: &GraphOptions,
    cost: &CostOptions,
    out_dir: Option<&Path>,
) -> Result<()> {
    let setup = setup(graph, cost, &[], None)?;
    if setup.graph.nodes.is_empty() {
        bail!("every node was left out (land, shallows or no-go zones): move the grid to sea");
    }
    report_exclusions(&setup.graph);
    let (m, seconds) = fly(&setup, cost.json);
    for f in m.failures.iter().take(5) {
        eprintln!(
            "note: leg {} → {} ({}) cannot be flown: {}",
            f.from, f.to, f.profile, f.reason
        );
    }
    if m.failures.len() > 5 {
        eprintln!("note: {} legs in all cannot be flown", m.failures.len());
    }
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let files = matrix_csv_files(&m);
        for (name, text) in &files {
            std::fs::write(dir.join(name), text)
                .with_context(|| format!("cannot write {}", dir.join(name).display()))?;
        }
        let json = serde_json::to_string_pretty(&matrix_json(&setup.graph, &m))?;
        std::fs::write(dir.join("matrix.json"), json)?;
        let geo = serde_json::to_string(&matrix_geojson(&setup.graph, &m))?;
        std::fs::write(dir.join("matrix.geojson"), geo)?;
        eprintln!(
            "wrote {} CSV matrices, matrix.json and matrix.geojson to {}",
            files.len(),
            dir.display()
        );
    }
    if cost.json {
        println!("{}", serde_json::to_string(&matrix_json(&setup.graph, &m))?);
        return Ok(());
    }
    println!(
        "  nodes        {} ({} left out)\n  legs         {} × {} profile(s) × {} departure(s) = {} flown in {:.2} s\n  failed       {}",
        m.nodes.len(),
        setup.graph.excluded.len(),
        m.edges.len(),
        m.profiles.len(),
        m.departures_s.len(),
        m.len(),
        seconds,
        m.failures.len()
    );
    let times: Vec<f64> = (0..m.edges.len())
        .filter_map(|e| m.get(e, 0, 0).map(|c| c.time_s / 3600.0))
        .collect();
    if !times.is_empty() {
        let mean = times.iter().sum::<f64>() / times.len() as f64;
        let max = times.iter().cloned().fold(0.0, f64::max);
        println!("  leg time     mean {mean:.2} h, longest {max:.2} h (first profile and slot)");
    }
    if out_dir.is_none() {
        println!("\n  (--out-dir DIR writes the matrices; --json prints them)");
    }
    Ok(())
}
