//! Per-route and global scores: DS, RC, IP exactly as Leaderboard 2.0 computes them, plus IRS.

use crate::infraction::{InfractionKind, PerKind};
use crate::messages::{self, round_to};
use crate::penalties::{Event, PenaltyPreset};
use crate::results::{GlobalMeta, GlobalRecord, GlobalScores, InfractionRates, RouteRecord};

/// How far a recorded IP may sit from the one recomputed from messages whose percentages are
/// printed with 2 decimals (measured on 296 real routes: at most 5e-5).
pub const PENALTY_MESSAGE_TOLERANCE: f64 = 5e-5;

/// The IRS weight λ the paper uses.
pub const DEFAULT_LAMBDA: f64 = 4.0;

/// Settings that decide how events turn into scores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoringRules {
    pub preset: PenaltyPreset,
    /// IRS weight λ.
    pub lambda: f64,
}

impl Default for ScoringRules {
    fn default() -> Self {
        ScoringRules {
            preset: PenaltyPreset::Lb20,
            lambda: DEFAULT_LAMBDA,
        }
    }
}

/// One route's scores, recomputed from its record.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteScore {
    pub route_id: String,
    pub index: Option<i64>,
    pub status: String,
    /// Route completion, percent (as measured; never recomputed).
    pub route_completion: f64,
    /// Infraction penalty in [0, 1], rounded to 6 decimals like the Leaderboard: the recorded
    /// one when it agrees with [`Self::recomputed_penalty`] within message precision.
    pub infraction_penalty: f64,
    /// IP recomputed from the infraction messages under the chosen rules.
    pub recomputed_penalty: f64,
    /// Driving score = RC × IP, percent, rounded to 6 decimals.
    pub driving_score: f64,
    /// Infraction Rate Score, percent, rounded to 6 decimals.
    pub infraction_rate_score: f64,
    pub route_length_m: f64,
    pub duration_game_s: f64,
    pub duration_system_s: f64,
    /// Events per kind (route-ending ones included).
    pub counts: PerKind<u64>,
    /// Metres driven outside the route lanes (from the outside-route-lanes message).
    pub outside_lanes_m: f64,
    /// The IP the file itself recorded, for consistency checks.
    pub recorded_penalty: f64,
}

impl RouteScore {
    pub fn failed(&self) -> bool {
        self.status.starts_with("Failed")
    }
}

/// The record's events in Leaderboard key order, percentages parsed from the messages.
pub fn route_events(record: &RouteRecord) -> Vec<Event> {
    let mut events = Vec::with_capacity(record.infractions.total() as usize);
    for kind in InfractionKind::ALL {
        for message in record.infractions.get(kind) {
            let percentage = match kind {
                InfractionKind::MinSpeed => messages::parse_min_speed(message),
                InfractionKind::OutsideRouteLanes => {
                    messages::parse_outside_route_lanes(message).map(|(_, p)| p)
                }
                _ => None,
            };
            events.push(Event { kind, percentage });
        }
    }
    events
}

/// IRS of one route: RC · Π_events exp(−λ · (1/L) · severity), with L the route length in km.
///
/// Grouping the events per kind gives the paper's RC · Π_i exp(−λ · (n_i/L) · (1 − p_i)).
/// L is floored at 1 m so that a zero-length route cannot divide by zero.
pub fn infraction_rate_score(
    route_completion: f64,
    route_length_m: f64,
    events: &[Event],
    rules: &ScoringRules,
) -> f64 {
    let length_km = (route_length_m / 1000.0).max(0.001);
    let weighted = sum(events.iter().map(|e| rules.preset.severity(e)));
    route_completion * (-rules.lambda * weighted / length_km).exp()
}

pub fn score_route(record: &RouteRecord, rules: &ScoringRules) -> RouteScore {
    let events = route_events(record);
    let rc = record.scores.score_route;
    let ip = rules.preset.infraction_penalty(&events);
    let irs = infraction_rate_score(rc, record.meta.route_length, &events, rules);
    let mut counts = PerKind::<u64>::default();
    for kind in InfractionKind::ALL {
        *counts.get_mut(kind) = record.infractions.get(kind).len() as u64;
    }
    let outside_lanes_m = sum(record
        .infractions
        .outside_route_lanes
        .iter()
        .filter_map(|m| messages::parse_outside_route_lanes(m))
        .map(|(meters, _)| meters));
    // The recorded IP came from unrounded percentages; the messages print them to 2 decimals.
    // When the two agree to that precision, the record is the better number (and is what the
    // Leaderboard aggregated); otherwise the rules differ from the file's and ours stand.
    let recomputed_penalty = round_to(ip, 6);
    let recorded = record.scores;
    let (infraction_penalty, driving_score) =
        if (recomputed_penalty - recorded.score_penalty).abs() <= PENALTY_MESSAGE_TOLERANCE {
            (recorded.score_penalty, recorded.score_composed)
        } else {
            (recomputed_penalty, round_to((rc * ip).max(0.0), 6))
        };
    RouteScore {
        route_id: record.route_id.clone(),
        index: record.index,
        status: record.status.clone(),
        route_completion: rc,
        infraction_penalty,
        driving_score,
        recomputed_penalty,
        infraction_rate_score: round_to(irs.max(0.0), 6),
        route_length_m: record.meta.route_length,
        duration_game_s: record.meta.duration_game,
        duration_system_s: record.meta.duration_system,
        counts,
        outside_lanes_m,
        recorded_penalty: record.scores.score_penalty,
    }
}

/// Left-to-right sum starting at +0.0, like Python's `sum` (Rust's float `Sum` starts at −0.0,
/// which would print an empty sum as "-0.0").
fn sum(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |acc, v| acc + v)
}

/// Mean and sample standard deviation of one score over the planned routes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanStd {
    /// Σ values / planned routes, rounded to 6 decimals.
    pub mean: f64,
    /// Sample std dev around the rounded mean (÷ (N − 1)), rounded to 3; 0 when N = 1.
    pub std_dev: f64,
}

fn mean_std(values: impl Iterator<Item = f64> + Clone, planned: u64) -> MeanStd {
    let n = planned.max(1) as f64;
    let mean = round_to(sum(values.clone()) / n, 6);
    let std_dev = if planned > 1 {
        let ss = sum(values.map(|v| (v - mean).powi(2)));
        round_to((ss / (n - 1.0)).sqrt(), 3)
    } else {
        0.0
    };
    MeanStd { mean, std_dev }
}

/// The whole evaluation's scores, as the Leaderboard's global record plus IRS.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalScore {
    pub rules: ScoringRules,
    pub planned_routes: u64,
    pub driving_score: MeanStd,
    pub route_completion: MeanStd,
    pub infraction_penalty: MeanStd,
    pub infraction_rate_score: MeanStd,
    /// Σ length × RC / 100, km, floored at 0.001 like the Leaderboard.
    pub km_driven: f64,
    /// Per km driven for every kind but `outside_route_lanes`, which is in km (as LB writes it).
    pub infractions: InfractionRates,
    pub total_length_m: f64,
    pub duration_game_s: f64,
    pub duration_system_s: f64,
    pub status: String,
    pub exceptions: Vec<(String, i64, String)>,
    /// Routes whose recorded IP differs from the recomputed one by more than 5e-5.
    pub penalty_mismatches: usize,
}

/// Aggregates routes like `compute_global_statistics`: plain means over the *planned* routes,
/// so routes that never ran count as zero.
pub fn score_global(
    routes: &[RouteScore],
    planned_routes: u64,
    rules: ScoringRules,
) -> GlobalScore {
    let planned = planned_routes.max(routes.len() as u64);
    let km_driven = sum(routes
        .iter()
        .map(|r| r.route_length_m / 1000.0 * r.route_completion / 100.0))
    .max(0.001);
    let infractions = InfractionRates::from_fn(|kind| {
        if kind == InfractionKind::OutsideRouteLanes {
            round_to(sum(routes.iter().map(|r| r.outside_lanes_m)) / 1000.0, 3)
        } else {
            let n: u64 = routes.iter().map(|r| *r.counts.get(kind)).sum();
            round_to(n as f64 / km_driven, 3)
        }
    });
    let status = if routes.iter().all(|r| r.status == "Perfect") {
        "Perfect"
    } else if routes.iter().any(RouteScore::failed) {
        "Failed"
    } else {
        "Completed"
    };
    GlobalScore {
        rules,
        planned_routes: planned,
        driving_score: mean_std(routes.iter().map(|r| r.driving_score), planned),
        route_completion: mean_std(routes.iter().map(|r| r.route_completion), planned),
        infraction_penalty: mean_std(routes.iter().map(|r| r.infraction_penalty), planned),
        infraction_rate_score: mean_std(routes.iter().map(|r| r.infraction_rate_score), planned),
        km_driven,
        infractions,
        total_length_m: sum(routes.iter().map(|r| r.route_length_m)),
        duration_game_s: sum(routes.iter().map(|r| r.duration_game_s)),
        duration_system_s: sum(routes.iter().map(|r| r.duration_system_s)),
        status: status.to_string(),
        exceptions: routes
            .iter()
            .filter(|r| r.failed())
            .map(|r| (r.route_id.clone(), r.index.unwrap_or(-1), r.status.clone()))
            .collect(),
        penalty_mismatches: routes
            .iter()
            .filter(|r| {
                (r.recomputed_penalty - r.recorded_penalty).abs() > PENALTY_MESSAGE_TOLERANCE
            })
            .count(),
    }
}

impl GlobalScore {
    /// The Leaderboard's `global_record` for these scores.
    pub fn global_record(&self) -> GlobalRecord {
        let scores = |f: fn(&MeanStd) -> f64| GlobalScores {
            score_composed: f(&self.driving_score),
            score_route: f(&self.route_completion),
            score_penalty: f(&self.infraction_penalty),
        };
        GlobalRecord {
            index: -1,
            route_id: -1,
            status: self.status.clone(),
            infractions: self.infractions,
            scores_mean: scores(|m| m.mean),
            scores_std_dev: scores(|m| m.std_dev),
            meta: GlobalMeta {
                total_length: self.total_length_m,
                duration_game: self.duration_game_s,
                duration_system: self.duration_system_s,
                exceptions: self.exceptions.clone(),
            },
        }
    }

    /// The Leaderboard's `values` strings, in its `labels` order.
    pub fn values(&self) -> Vec<String> {
        use InfractionKind::*;
        let r = &self.infractions;
        let mut v = vec![
            self.driving_score.mean,
            self.route_completion.mean,
            self.infraction_penalty.mean,
        ];
        for kind in [
            CollisionPedestrian,
            CollisionVehicle,
            CollisionLayout,
            RedLight,
            StopSign,
            OutsideRouteLanes,
            RouteDeviation,
            RouteTimeout,
            AgentBlocked,
            YieldToEmergencyVehicle,
            ScenarioTimeout,
            MinSpeed,
        ] {
            v.push(r.get(kind));
        }
        v.into_iter().map(messages::python_float_repr).collect()
    }
}

/// The Leaderboard's `labels`.
pub const LABELS: [&str; 15] = [
    "Avg. driving score",
    "Avg. route completion",
    "Avg. infraction penalty",
    "Collisions with pedestrians",
    "Collisions with vehicles",
    "Collisions with layout",
    "Red lights infractions",
    "Stop sign infractions",
    "Off-road infractions",
    "Route deviations",
    "Route timeouts",
    "Agent blocked",
    "Yield emergency vehicles infractions",
    "Scenario timeouts",
    "Min speed infractions",
];

/// The Leaderboard's `entry_status` for these records.
pub fn entry_status(routes: &[RouteScore]) -> &'static str {
    if routes
        .iter()
        .any(|r| r.status.contains("Simulation crashed"))
    {
        "Crashed"
    } else if routes
        .iter()
        .any(|r| r.status.contains("Agent's sensors were invalid"))
    {
        "Rejected"
    } else {
        "Finished"
    }
}
