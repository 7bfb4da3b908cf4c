//! `flight`: the vehicle's steady glide for a pitch and a vertical speed or ballast.

use super::*;

pub(super) fn flight(
    pitch: f64,
    vz: Option<f64>,
    ballast: Option<f64>,
    json: bool,
    vehicle_path: Option<&Path>,
) -> Result<()> {
    let vehicle = load_vehicle(vehicle_path)?;
    let solutions = match (vz, ballast) {
        (Some(mps), None) => [GlideDirection::Descent, GlideDirection::Ascent]
            .into_iter()
            .map(|d| vehicle.steady_flight(pitch, d, VerticalTarget::VerticalSpeed { mps }))
            .collect::<Vec<_>>(),
        (None, Some(cc)) => {
            let d = if cc < 0.0 {
                GlideDirection::Descent
            } else {
                GlideDirection::Ascent
            };
            vec![vehicle.steady_flight(pitch, d, VerticalTarget::Ballast { cc })]
        }
        _ => bail!("give either --vz or --ballast"),
    };
    let solutions: Vec<_> = match solutions.into_iter().collect::<Result<_, _>>() {
        Ok(s) => s,
        Err(e) => return Err(with_reachable_speed(e, &vehicle, pitch)),
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&solutions)?);
        return Ok(());
    }
    println!(
        "  {:<8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "", "pitch", "AoA", "glide", "speed", "u", "w", "ballast"
    );
    println!(
        "  {:<8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "", "deg", "deg", "deg", "m/s", "m/s", "m/s", "cc"
    );
    for s in &solutions {
        println!(
            "  {:<8} {:>7.2} {:>7.2} {:>7.2} {:>8.3} {:>8.3} {:>8.3} {:>+8.0}",
            format!("{:?}", s.direction).to_lowercase(),
            s.pitch_deg,
            s.angle_of_attack_deg,
            s.glide_angle_deg,
            s.speed_mps,
            s.horizontal_speed_mps,
            s.vertical_speed_mps,
            s.ballast_cc
        );
    }
    Ok(())
}

/// A vertical speed beyond the buoyancy engine, with the speed the full engine gives at that
/// pitch: what the user can ask for instead.
pub(super) fn with_reachable_speed(
    e: glidepath::vehicle::FlightError,
    vehicle: &dyn Vehicle,
    pitch: f64,
) -> anyhow::Error {
    let glidepath::vehicle::FlightError::BallastLimit {
        direction,
        limit_cc,
        ..
    } = &e
    else {
        return e.into();
    };
    let full_cc = -direction.depth_sign() * limit_cc;
    match vehicle.steady_flight(pitch, *direction, VerticalTarget::Ballast { cc: full_cc }) {
        Ok(s) => anyhow!(
            "{e}; at {pitch}° the full {full_cc:+.0} cc gives {:.3} m/s: ask for at most that, or change the pitch",
            // Rounded down, so that the speed printed is one the engine reaches.
            (s.vertical_speed_mps * 1e3).floor() / 1e3
        ),
        Err(_) => e.into(),
    }
}
