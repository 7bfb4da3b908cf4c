//! Reading plan files: the plan schema (TOML, JSON) or a SeaExplorer mission file with the
//! options it does not hold.

use super::*;

pub(super) fn is_msn(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("msn"))
}

/// Reads a TOML or JSON plan file. A `.msn` needs a launch position, which only `simulate`
/// takes (`read_plan_with`).
pub(super) fn read_plan(path: &Path) -> Result<MissionPlan> {
    let origin = path.display().to_string();
    if is_msn(path) {
        bail!(
            "{origin}: a SeaExplorer .msn has no launch position: simulate it with \
             `glidepath simulate {origin} --start LAT,LON`, or write it as a .toml plan"
        );
    }
    let format = PlanFormat::from_path(&origin)
        .ok_or_else(|| anyhow!("{origin}: a plan file must end in .toml, .json or .msn"))?;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read plan {origin}"))?;
    Ok(MissionPlan::parse(&text, format, &origin)?)
}

/// Reads a plan file for `simulate`: TOML and JSON as they are, a SeaExplorer `.msn` converted
/// with the `.msn` options (`--start` is required). Returns the reader's notes (settings not
/// applied, values taken from the options) for the summary.
pub(super) fn read_plan_with(
    path: &Path,
    msn: &MsnArgs,
    vehicle: &SeaExplorer,
) -> Result<(MissionPlan, Vec<String>)> {
    use glidepath::mission::seaexplorer::msn::{MsnError, MsnOptions, read_msn};
    let origin = path.display().to_string();
    if !is_msn(path) {
        if let Some(flag) = msn.first_given() {
            bail!(
                "{flag} is only for SeaExplorer .msn plans: {origin} gives its start, time, pack, \
                 validation distances, surface times and payload profiles itself"
            );
        }
        return Ok((read_plan(path)?, Vec::new()));
    }
    let start = msn.start.as_deref().ok_or_else(|| {
        anyhow!(
            "{origin}: a .msn has no launch position: give --start LAT,LON (degrees, e.g. \
             --start 43.80,5.84)"
        )
    })?;
    let (lat_deg, lon_deg) = {
        let mut parts = start.split(',').map(|p| p.trim().parse::<f64>());
        match (parts.next(), parts.next(), parts.next()) {
            (Some(Ok(lat)), Some(Ok(lon)), None) => (lat, lon),
            _ => bail!("--start '{start}' must be LAT,LON in degrees, e.g. --start 43.80,5.84"),
        }
    };
    let start_time = match msn.start_time.as_deref() {
        Some(t) => chrono::DateTime::parse_from_rfc3339(t)
            .map_err(|e| {
                anyhow!("--start-time '{t}': {e}: use RFC 3339, e.g. 2024-03-01T06:00:00Z")
            })?
            .with_timezone(&chrono::Utc),
        None => chrono::Utc::now(),
    };
    let packs: Vec<&str> = vehicle
        .battery_packs()
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    let battery_pack = match msn.battery_pack.as_deref() {
        Some(p) if packs.contains(&p) => p.to_string(),
        Some(p) => bail!(
            "--battery-pack '{p}': the {} has {}",
            vehicle.model_name(),
            packs.join(", ")
        ),
        None => packs
            .first()
            .ok_or_else(|| {
                anyhow!("the vehicle configuration has no battery pack: give --battery-pack")
            })?
            .to_string(),
    };
    let mut options = MsnOptions::new(
        start_time,
        glidepath::geo::GeoPoint::new(lat_deg, lon_deg),
        battery_pack,
    );
    if let Some(d) = msn.validation_distance {
        options.validation_distance_m = d;
    }
    options.surface_time_s = msn.surface_time;
    let mut payload_notes = Vec::new();
    if let Some(cfg) = &msn.payload_cfg {
        use glidepath::mission::seaexplorer::seapayload::read_seapayload;
        let cfg_origin = cfg.display().to_string();
        let text = std::fs::read_to_string(cfg)
            .with_context(|| format!("--payload-cfg: cannot read {cfg_origin}"))?;
        let (profile, notes) = read_seapayload(&text, &cfg_origin)?;
        payload_notes.extend(notes.into_iter().map(|n| format!("{cfg_origin}: {n}")));
        options.payload = Some(profile);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read plan {origin}"))?;
    let read = read_msn(&text, &origin, &options).map_err(|e| match e {
        MsnError::Option {
            option, message, ..
        } => {
            let flag = match option {
                "start" => "--start",
                "validation_distance_m" => "--validation-distance",
                "surface_time_s" => "--surface-time",
                "battery_pack" => "--battery-pack",
                "payload" => "--payload-cfg",
                other => other,
            };
            anyhow!("{flag}: {message}")
        }
        other => anyhow!(other),
    })?;
    // Validation errors of the converted plan point back at the file's line.
    if let Err(e) = read.plan.validate(vehicle, &origin) {
        match (read.source_line(&e.field), &msn.payload_cfg) {
            (Some(line), _) => bail!("{origin}: line {line} ({}): {}", e.field, e.message),
            // The only payload profile is the one read from the payload file.
            (None, Some(cfg)) if e.field.starts_with("payload_profiles") => bail!(
                "{}: {} (in the plan: {})",
                cfg.display(),
                e.message,
                e.field
            ),
            (None, _) => bail!("{e}"),
        }
    }
    let mut notes = read.notes;
    notes.extend(payload_notes);
    Ok((read.plan, notes))
}
