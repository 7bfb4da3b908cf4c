//! What an ensemble's members say together: quantiles of every arrival and of the end, the
//! end battery's distribution and probabilities, fan charts, and the feasibility envelope.

use super::{EnsembleConfig, EnsembleSpreads, Member};
use crate::mission::StopReason;
use crate::stats::quantile_sorted;
use crate::time::rfc3339;
use serde::{Deserialize, Serialize};

/// P10, P50 and P90 of something.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Quantiles {
    pub p10: f64,
    pub p50: f64,
    pub p90: f64,
}

impl Quantiles {
    /// Of some values (sorted here); `None` when there are none.
    pub fn of(values: &mut [f64]) -> Option<Quantiles> {
        if values.is_empty() {
            return None;
        }
        values.sort_by(|a, b| a.total_cmp(b));
        Some(Quantiles {
            p10: quantile_sorted(values, 0.1),
            p50: quantile_sorted(values, 0.5),
            p90: quantile_sorted(values, 0.9),
        })
    }

    /// Whether `x` lies within P10–P90.
    pub fn covers(&self, x: f64) -> bool {
        self.p10 <= x && x <= self.p90
    }
}

/// The spread of the arrival at one waypoint of the rest of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WaypointSpread {
    /// The waypoint's index in the plan, and its name.
    pub index: usize,
    pub name: String,
    /// The fraction of members that arrive.
    pub probability: f64,
    /// Arrival, seconds since the Unix epoch, over the members that arrive.
    pub arrival_s: Option<Quantiles>,
    /// The same as RFC 3339 times: P10, P50, P90.
    pub arrival: Option<[String; 3]>,
}

/// The spread of the mission's end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EndSpread {
    /// When the mission ends, seconds since the Unix epoch, and as RFC 3339 (P10, P50, P90).
    pub time_s: Quantiles,
    pub time: [String; 3],
    pub energy_left_percent: Quantiles,
    /// The end battery's distribution: members ending in each 5 % band, `[from, to, members]`.
    pub energy_left_histogram: Vec<[f64; 3]>,
    /// The fraction of members ending below the low-battery level.
    pub probability_below_low_battery: f64,
    pub low_battery_percent: f64,
    /// The fraction of members that complete the plan.
    pub probability_complete: f64,
}

/// The members' spread at one time: what a fan chart draws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FanPoint {
    pub time_s: f64,
    /// Members still flying then (the quantiles are over them).
    pub members: usize,
    pub battery_percent: Quantiles,
    pub lat_deg: Quantiles,
    pub lon_deg: Quantiles,
}

/// How much more the plan could take and still end above the low-battery level at P90.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FeasibilityEnvelope {
    /// The most extra payload power, W, held for the whole mission. Exact for the members that
    /// complete: payload power does not change the flight.
    pub extra_payload_w: f64,
    /// The most extra distance, km, at the members' own energy per kilometre over ground.
    pub extra_distance_km: f64,
}

/// An ensemble forecast.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EnsembleForecast {
    pub members: usize,
    pub seed: u64,
    pub spreads: EnsembleSpreads,
    pub waypoints: Vec<WaypointSpread>,
    pub end: EndSpread,
    pub fan: Vec<FanPoint>,
    pub envelope: FeasibilityEnvelope,
    /// The point of no return at P90, when recovery points were given.
    pub point_of_no_return: Option<super::PointOfNoReturn>,
    /// How many members stopped for each reason (`plan_complete`, `battery_empty`,
    /// `max_duration`, `waypoint_unreachable`, `grounded`, ...).
    pub stop_reasons: std::collections::BTreeMap<String, usize>,
    /// Cycles the members flew from templates, and through the full loop.
    pub template_cycles: u64,
    pub full_cycles: u64,
}

/// The spreads of flown members.
pub fn summarise(
    members: &[Member],
    spreads: EnsembleSpreads,
    config: &EnsembleConfig,
    recovery: &[super::RecoveryPoint],
) -> EnsembleForecast {
    let first = &members[0];
    let plan = &first.plan;
    let start_segment = first.start.segment.min(plan.segments.len());
    let n = members.len() as f64;
    // Arrivals at the rest of the plan's waypoints, in the order they are flown.
    let arrivals: Vec<Vec<Option<f64>>> = members
        .iter()
        .map(|m| {
            let mut hits = m.result.final_state.waypoints_hit.iter();
            plan.segments[start_segment..]
                .iter()
                .map(|s| hits.next().filter(|h| h.waypoint == s.to).map(|h| h.time_s))
                .collect()
        })
        .collect();
    let times3 = |q: &Quantiles| [rfc3339(q.p10), rfc3339(q.p50), rfc3339(q.p90)];
    let waypoints = plan.segments[start_segment..]
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut t: Vec<f64> = arrivals.iter().filter_map(|a| a[i]).collect();
            let probability = t.len() as f64 / n;
            let q = Quantiles::of(&mut t);
            WaypointSpread {
                index: s.to,
                name: plan.waypoint_names[s.to].clone(),
                probability,
                arrival: q.as_ref().map(times3),
                arrival_s: q,
            }
        })
        .collect();
    let mut end_times: Vec<f64> = members
        .iter()
        .map(|m| m.result.metrics.end_time_s)
        .collect();
    let mut left: Vec<f64> = members
        .iter()
        .map(|m| m.result.metrics.energy_left_percent)
        .collect();
    let below = left
        .iter()
        .filter(|&&p| p < config.low_battery_percent)
        .count() as f64
        / n;
    let complete = members
        .iter()
        .filter(|m| matches!(m.result.metrics.stop_reason, StopReason::PlanComplete))
        .count() as f64
        / n;
    let mut histogram: Vec<[f64; 3]> = (0..20)
        .map(|b| [5.0 * b as f64, 5.0 * (b + 1) as f64, 0.0])
        .collect();
    for &p in &left {
        let b = ((p / 5.0).floor().max(0.0) as usize).min(19);
        histogram[b][2] += 1.0;
    }
    let time_s = Quantiles::of(&mut end_times).expect("an ensemble has members");
    let end = EndSpread {
        time: times3(&time_s),
        time_s,
        energy_left_percent: Quantiles::of(&mut left).expect("an ensemble has members"),
        energy_left_histogram: histogram,
        probability_below_low_battery: below,
        low_battery_percent: config.low_battery_percent,
        probability_complete: complete,
    };
    EnsembleForecast {
        members: members.len(),
        seed: config.seed,
        spreads,
        waypoints,
        end,
        fan: fan_chart(members, config.fan_interval_h * 3600.0),
        envelope: envelope(members, config.low_battery_percent),
        point_of_no_return: {
            let points: Vec<_> = members.iter().filter_map(|m| m.no_return).collect();
            (!points.is_empty()).then(|| {
                super::no_return::at_p90(&points, recovery, plan.limits.critical_battery_percent)
            })
        },
        stop_reasons: members.iter().fold(Default::default(), |mut counts, m| {
            let code = serde_json::to_value(&m.result.metrics.stop_reason)
                .ok()
                .and_then(|v| v["reason"].as_str().map(str::to_string))
                .unwrap_or_else(|| "unknown".into());
            *counts.entry(code).or_insert(0) += 1;
            counts
        }),
        template_cycles: members.iter().map(|m| m.template_cycles as u64).sum(),
        full_cycles: members.iter().map(|m| m.full_cycles as u64).sum(),
    }
}

/// A member's track: its start and every surfacing, `[time, lat, lon, battery %]`.
fn track(m: &Member) -> Vec<[f64; 4]> {
    let capacity_j = m.plan.battery_energy_j;
    let g = &m.start.glider;
    std::iter::once([
        g.time_s,
        g.position.lat_deg,
        g.position.lon_deg,
        100.0 * (capacity_j - g.energy.total_j()) / capacity_j,
    ])
    .chain(m.result.surfacings.iter().map(|s| {
        [
            s.time_s,
            s.position.lat_deg,
            s.position.lon_deg,
            s.energy_left_percent,
        ]
    }))
    .collect()
}

/// Battery and position quantiles every `interval_s` from the start to the last member's end,
/// over the members still flying at each time (interpolated between their surfacings).
fn fan_chart(members: &[Member], interval_s: f64) -> Vec<FanPoint> {
    let tracks: Vec<Vec<[f64; 4]>> = members.iter().map(track).collect();
    let start = tracks.iter().map(|t| t[0][0]).fold(f64::INFINITY, f64::min);
    let last = tracks
        .iter()
        .map(|t| t[t.len() - 1][0])
        .fold(f64::NEG_INFINITY, f64::max);
    let mut fan = Vec::new();
    let mut time_s = start;
    while time_s <= last && fan.len() < 10_000 {
        let at: Vec<[f64; 4]> = tracks
            .iter()
            .filter_map(|t| {
                let i = t.partition_point(|p| p[0] <= time_s);
                if i == 0 || i >= t.len() {
                    return (i > 0 && t[i - 1][0] == time_s).then(|| t[i - 1]);
                }
                let (a, b) = (t[i - 1], t[i]);
                let f = (time_s - a[0]) / (b[0] - a[0]);
                Some([
                    time_s,
                    a[1] + f * (b[1] - a[1]),
                    a[2] + f * (b[2] - a[2]),
                    a[3] + f * (b[3] - a[3]),
                ])
            })
            .collect();
        if !at.is_empty() {
            let column = |k: usize| -> Quantiles {
                let mut v: Vec<f64> = at.iter().map(|p| p[k]).collect();
                Quantiles::of(&mut v).expect("not empty")
            };
            fan.push(FanPoint {
                time_s,
                members: at.len(),
                battery_percent: column(3),
                lat_deg: column(1),
                lon_deg: column(2),
            });
        }
        time_s += interval_s;
    }
    fan
}

/// The extra payload power and distance with which nine members in ten still end above the
/// low-battery level.
fn envelope(members: &[Member], low_percent: f64) -> FeasibilityEnvelope {
    let mut power: Vec<f64> = Vec::with_capacity(members.len());
    let mut distance: Vec<f64> = Vec::with_capacity(members.len());
    for m in members {
        let metrics = &m.result.metrics;
        let capacity_j = m.plan.battery_energy_j;
        let spare_j = capacity_j * (metrics.energy_left_percent - low_percent) / 100.0;
        let duration_s = metrics.end_time_s - m.start.glider.time_s;
        power.push(if duration_s > 0.0 {
            spare_j / duration_s
        } else {
            0.0
        });
        let used_j = metrics.energy_used.total_j() - m.start.glider.energy.total_j();
        let km = metrics.distance_over_ground_km;
        distance.push(if used_j > 0.0 && km > 0.0 {
            spare_j / (used_j / km)
        } else {
            0.0
        });
    }
    let p10 = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        quantile_sorted(v, 0.1)
    };
    FeasibilityEnvelope {
        extra_payload_w: p10(&mut power),
        extra_distance_km: p10(&mut distance),
    }
}
