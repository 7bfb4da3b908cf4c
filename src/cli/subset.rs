//! `glidepath data fetch --plan PLAN --dataset URL`: the part of a remote ERDDAP or OPeNDAP
//! dataset a mission needs. The dataset's DDS, DAS and coordinates are read from the server,
//! the library plans the request ([`glidepath::env::subset`]), and the subset goes through the
//! same downloader as any fetch (resume, checksum, cache), with the same login.

use super::fetch::{Save, credentials_for, download_to};
use super::*;
use glidepath::env::fetch::credentials::without_userinfo;
use glidepath::env::fetch::{DownloadPolicy, fetch_text};
use glidepath::env::subset::{
    Grid, Protocol, SubsetRequest, coordinates_url, dataset_base, parse_ascii, subset_url,
};

/// A description or a coordinate list larger than this is not one.
const MAX_DESCRIPTION_BYTES: u64 = 64 << 20;

pub(super) struct SubsetArgs {
    pub(super) plan: PathBuf,
    pub(super) dataset: String,
    pub(super) protocol: Option<String>,
    pub(super) vars: Vec<String>,
    pub(super) margin_deg: f64,
    pub(super) days: Option<f64>,
}

pub(super) fn fetch_subset(args: &SubsetArgs, save: &Save) -> Result<()> {
    let origin = args.plan.display().to_string();
    let plan = read_plan(&args.plan)?;
    if plan.waypoints.is_empty() {
        bail!("{origin}: the plan has no waypoints: there is no region to fetch data around");
    }
    let deepest_m = plan.deepest_dive_m().ok_or_else(|| {
        anyhow!("{origin}: no navigation profile gives its deepest dive (z_bottom_m or saw ZB)")
    })?;
    let max_duration_days = match args.days {
        Some(d) if !(d.is_finite() && d > 0.0) => bail!("--days must be more than 0, got {d}"),
        Some(d) => d,
        None => plan.limits.max_duration_days,
    };
    let mut points: Vec<_> = plan.waypoints.iter().map(|w| w.position()).collect();
    points.extend(plan.start);
    let window = MissionWindow {
        points,
        start_s: plan.start_time.timestamp() as f64,
        max_duration_days,
    };
    let request = SubsetRequest::around(&window, args.margin_deg, deepest_m, args.vars.clone())
        .with_context(|| origin.clone())?;
    let protocol = match &args.protocol {
        Some(p) => p.parse::<Protocol>()?,
        None => Protocol::guess(&args.dataset),
    };
    let base = dataset_base(&args.dataset, protocol);
    let shown = without_userinfo(&base);
    let credentials = credentials_for(&base)?;
    let policy = DownloadPolicy::command_line();
    let text = |url: String| -> Result<String> {
        eprintln!("reading {}", without_userinfo(&url));
        Ok(fetch_text(
            &url,
            &policy,
            credentials.as_ref(),
            MAX_DESCRIPTION_BYTES,
        )?)
    };
    let dds = text(format!("{base}.dds"))?;
    let das = text(format!("{base}.das"))?;
    let grid = Grid::describe(&dds, &das, &request.variables).with_context(|| shown.clone())?;
    let coordinates = parse_ascii(&text(coordinates_url(&base, protocol, &grid))?)
        .with_context(|| shown.clone())?;
    let subset = subset_url(&base, protocol, &grid, &coordinates, &request)
        .with_context(|| format!("{shown} for {origin}"))?;
    for note in &subset.notes {
        eprintln!("note: {note}");
    }
    eprintln!("requesting {}", without_userinfo(&subset.url));
    download_to(
        &subset.url,
        &save.target(&subset.url),
        credentials.as_ref(),
        save.sha256.as_deref(),
    )
}
