//! The plan as this glider flies it: the trim and depth-dependent buoyancy its logged dives
//! taught the model, the surface time and ballast its logs show, and the turn depth of dives
//! over a shelf the bathymetry does not show.

use super::ForecastInputs;
use crate::mission::ResolvedPlan;
use crate::supervision::ModelState;
use crate::supervision::trim::BuoyancyFit;

/// Dives this much shallower than planned are turning early (on the seabed, or a pilot's
/// change), m; shallower differences are the glider's overshoot and the depth sensor.
const SHALLOW_TURN_MARGIN_M: f64 = 15.0;

/// The plan the forecast flies, and the buoyancy fit it was trimmed with (when logged dives
/// taught one).
pub(super) fn plan_as_flown(
    inputs: &ForecastInputs<'_>,
    model: &ModelState,
) -> (ResolvedPlan, Option<BuoyancyFit>) {
    let buoyancy = model
        .buoyancy
        .as_ref()
        .filter(|b| !b.windows.is_empty())
        .map(|b| b.fit(inputs.vehicle.buoyancy_terms()));
    let mut plan = match &buoyancy {
        Some(f) => inputs.plan.with_buoyancy(inputs.vehicle, f.terms),
        None => inputs.plan.clone(),
    };
    if let Some(t) = model.buoyancy.as_ref().and_then(|b| b.surface_time_s()) {
        plan = plan.with_surface_time(t);
    }
    if let Some(b) = model.buoyancy.as_ref().and_then(|b| b.surface_ballast_cc()) {
        plan = plan.with_surface_ballast(b);
    }
    // Over a shelf the glider turns on its altimeter well above the planned depth; where the
    // bathymetry does not show that seabed, the forecast dives as deep as the recent dives did.
    if let Some(z) = model.buoyancy.as_ref().and_then(|b| b.turn_depth_m()) {
        let here = model.last_fix.map(|f| f.position);
        for c in &mut plan.cycle_plans {
            let explained = here
                .and_then(|p| inputs.bathymetry.seabed_depth_m(p))
                .is_some_and(|seabed| seabed - c.altimeter_safety_m < z + SHALLOW_TURN_MARGIN_M);
            if z + SHALLOW_TURN_MARGIN_M < c.z_bottom_m && z > c.z_top_m && !explained {
                c.z_bottom_m = z;
            }
        }
    }
    (plan, buoyancy)
}
