//! The Leaderboard results JSON layout (also Bench2Drive's variant and its merged layout), typed.
//!
//! Field order matches what the Leaderboard writes, so a file we write reads like theirs.

use crate::infraction::InfractionKind;
use serde::{Deserialize, Deserializer, Serialize};

/// A whole results file: `{"_checkpoint": {...}, "entry_status", "eligible", ...}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultsFile {
    #[serde(rename = "_checkpoint")]
    pub checkpoint: Checkpoint,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entry_status: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eligible: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<Vec<String>>,
    /// Bench2Drive merge tool: mean driving score over its records.
    #[serde(
        default,
        rename = "driving score",
        skip_serializing_if = "Option::is_none"
    )]
    pub b2d_driving_score: Option<f64>,
    /// Bench2Drive merge tool: share of records with status Perfect/Completed.
    #[serde(
        default,
        rename = "success rate",
        skip_serializing_if = "Option::is_none"
    )]
    pub b2d_success_rate: Option<f64>,
    /// Bench2Drive merge tool: number of routes it was asked to merge.
    #[serde(default, rename = "eval num", skip_serializing_if = "Option::is_none")]
    pub b2d_eval_num: Option<i64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// `{}` until an evaluation finishes (and absent in Bench2Drive's merged files).
    #[serde(
        default,
        deserialize_with = "empty_object_as_none",
        serialize_with = "none_as_empty_object"
    )]
    pub global_record: Option<GlobalRecord>,
    /// `[routes done, routes planned]`; absent in Bench2Drive's merged files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub progress: Option<[u64; 2]>,
    pub records: Vec<RouteRecord>,
}

/// One route (one repetition) as the Leaderboard records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RouteRecord {
    /// Position in the evaluation; Bench2Drive's merged files drop it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub index: Option<i64>,
    /// `RouteScenario_<id>_rep<k>`.
    pub route_id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weather_id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub save_name: Option<String>,
    pub status: String,
    pub num_infractions: u64,
    pub infractions: InfractionLists,
    pub scores: RouteScores,
    pub meta: RouteMeta,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub town_name: Option<String>,
}

/// The infraction messages of one route, one list per kind. Unknown keys are an error:
/// an infraction we do not know cannot be scored correctly.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfractionLists {
    pub collisions_layout: Vec<String>,
    pub collisions_pedestrian: Vec<String>,
    pub collisions_vehicle: Vec<String>,
    pub red_light: Vec<String>,
    pub stop_infraction: Vec<String>,
    pub outside_route_lanes: Vec<String>,
    pub min_speed_infractions: Vec<String>,
    pub yield_emergency_vehicle_infractions: Vec<String>,
    pub scenario_timeouts: Vec<String>,
    pub route_dev: Vec<String>,
    pub vehicle_blocked: Vec<String>,
    pub route_timeout: Vec<String>,
}

impl InfractionLists {
    pub fn get(&self, kind: InfractionKind) -> &Vec<String> {
        match kind {
            InfractionKind::CollisionLayout => &self.collisions_layout,
            InfractionKind::CollisionPedestrian => &self.collisions_pedestrian,
            InfractionKind::CollisionVehicle => &self.collisions_vehicle,
            InfractionKind::RedLight => &self.red_light,
            InfractionKind::StopSign => &self.stop_infraction,
            InfractionKind::OutsideRouteLanes => &self.outside_route_lanes,
            InfractionKind::MinSpeed => &self.min_speed_infractions,
            InfractionKind::YieldToEmergencyVehicle => &self.yield_emergency_vehicle_infractions,
            InfractionKind::ScenarioTimeout => &self.scenario_timeouts,
            InfractionKind::RouteDeviation => &self.route_dev,
            InfractionKind::AgentBlocked => &self.vehicle_blocked,
            InfractionKind::RouteTimeout => &self.route_timeout,
        }
    }

    pub fn get_mut(&mut self, kind: InfractionKind) -> &mut Vec<String> {
        match kind {
            InfractionKind::CollisionLayout => &mut self.collisions_layout,
            InfractionKind::CollisionPedestrian => &mut self.collisions_pedestrian,
            InfractionKind::CollisionVehicle => &mut self.collisions_vehicle,
            InfractionKind::RedLight => &mut self.red_light,
            InfractionKind::StopSign => &mut self.stop_infraction,
            InfractionKind::OutsideRouteLanes => &mut self.outside_route_lanes,
            InfractionKind::MinSpeed => &mut self.min_speed_infractions,
            InfractionKind::YieldToEmergencyVehicle => {
                &mut self.yield_emergency_vehicle_infractions
            }
            InfractionKind::ScenarioTimeout => &mut self.scenario_timeouts,
            InfractionKind::RouteDeviation => &mut self.route_dev,
            InfractionKind::AgentBlocked => &mut self.vehicle_blocked,
            InfractionKind::RouteTimeout => &mut self.route_timeout,
        }
    }

    /// Total entries over all twelve lists (the Leaderboard's `num_infractions`).
    pub fn total(&self) -> u64 {
        InfractionKind::ALL
            .iter()
            .map(|&k| self.get(k).len() as u64)
            .sum()
    }
}

/// Per-route scores: RC in percent, IP in [0, 1], DS in percent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RouteScores {
    /// Written as the integer `100` for a completed route, as the Leaderboard (Python) does.
    #[serde(serialize_with = "route_completion_as_python")]
    pub score_route: f64,
    pub score_penalty: f64,
    pub score_composed: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RouteMeta {
    /// Dense route length, metres.
    pub route_length: f64,
    /// Simulated seconds.
    pub duration_game: f64,
    /// Wall-clock seconds.
    pub duration_system: f64,
}

/// The aggregate the Leaderboard writes at the end of an evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalRecord {
    pub index: i64,
    pub route_id: i64,
    pub status: String,
    pub infractions: InfractionRates,
    pub scores_mean: GlobalScores,
    pub scores_std_dev: GlobalScores,
    pub meta: GlobalMeta,
}

/// Per-km rates (and, for `outside_route_lanes`, km) over the whole evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfractionRates {
    pub collisions_layout: f64,
    pub collisions_pedestrian: f64,
    pub collisions_vehicle: f64,
    pub red_light: f64,
    pub stop_infraction: f64,
    pub outside_route_lanes: f64,
    pub min_speed_infractions: f64,
    pub yield_emergency_vehicle_infractions: f64,
    pub scenario_timeouts: f64,
    pub route_dev: f64,
    pub vehicle_blocked: f64,
    pub route_timeout: f64,
}

impl InfractionRates {
    pub fn from_fn(mut f: impl FnMut(InfractionKind) -> f64) -> InfractionRates {
        use InfractionKind::*;
        InfractionRates {
            collisions_layout: f(CollisionLayout),
            collisions_pedestrian: f(CollisionPedestrian),
            collisions_vehicle: f(CollisionVehicle),
            red_light: f(RedLight),
            stop_infraction: f(StopSign),
            outside_route_lanes: f(OutsideRouteLanes),
            min_speed_infractions: f(MinSpeed),
            yield_emergency_vehicle_infractions: f(YieldToEmergencyVehicle),
            scenario_timeouts: f(ScenarioTimeout),
            route_dev: f(RouteDeviation),
            vehicle_blocked: f(AgentBlocked),
            route_timeout: f(RouteTimeout),
        }
    }

    pub fn get(&self, kind: InfractionKind) -> f64 {
        use InfractionKind::*;
        match kind {
            CollisionLayout => self.collisions_layout,
            CollisionPedestrian => self.collisions_pedestrian,
            CollisionVehicle => self.collisions_vehicle,
            RedLight => self.red_light,
            StopSign => self.stop_infraction,
            OutsideRouteLanes => self.outside_route_lanes,
            MinSpeed => self.min_speed_infractions,
            YieldToEmergencyVehicle => self.yield_emergency_vehicle_infractions,
            ScenarioTimeout => self.scenario_timeouts,
            RouteDeviation => self.route_dev,
            AgentBlocked => self.vehicle_blocked,
            RouteTimeout => self.route_timeout,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GlobalScores {
    pub score_composed: f64,
    pub score_route: f64,
    pub score_penalty: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalMeta {
    pub total_length: f64,
    pub duration_game: f64,
    pub duration_system: f64,
    /// `[route_id, index, status]` of every failed record.
    pub exceptions: Vec<(String, i64, String)>,
}

fn route_completion_as_python<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if *v == 100.0 {
        s.serialize_u64(100)
    } else {
        s.serialize_f64(*v)
    }
}

fn empty_object_as_none<'de, D: Deserializer<'de>>(d: D) -> Result<Option<GlobalRecord>, D::Error> {
    use serde::de::Error;
    let value = serde_json::Value::deserialize(d)?;
    match &value {
        serde_json::Value::Object(map) if map.is_empty() => Ok(None),
        serde_json::Value::Null => Ok(None),
        _ => serde_path_to_error::deserialize(value)
            .map(Some)
            .map_err(|e| D::Error::custom(format!("in field `{}`: {}", e.path(), e.inner()))),
    }
}

fn none_as_empty_object<S: serde::Serializer>(
    v: &Option<GlobalRecord>,
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    match v {
        Some(g) => g.serialize(s),
        None => s.serialize_map(Some(0))?.end(),
    }
}
