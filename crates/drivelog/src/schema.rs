//! What a driving log holds: the header (metadata and the dense route, once) and, per frame,
//! the world snapshot, the ego's control, measurements and recorded events.
//!
//! These types are the on-disk schema (MessagePack maps with these field names, see
//! `docs/drivelog.md`): renaming a field is a format change.

use priboot_snapshot::{ActorState, StopZone, TrafficLightSnapshot, Vec3, WorldSnapshot};
use serde::{Deserialize, Serialize};

/// Format version written by this crate. Readers accept exactly the versions they know.
pub const FORMAT_VERSION: u16 = 1;

/// The Leaderboard's high-level command (`agents.navigation.local_planner.RoadOption`),
/// stored as its integer value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoadOption {
    Void,
    Left,
    Right,
    Straight,
    LaneFollow,
    ChangeLaneLeft,
    ChangeLaneRight,
}

impl RoadOption {
    pub fn value(self) -> i8 {
        match self {
            RoadOption::Void => -1,
            RoadOption::Left => 1,
            RoadOption::Right => 2,
            RoadOption::Straight => 3,
            RoadOption::LaneFollow => 4,
            RoadOption::ChangeLaneLeft => 5,
            RoadOption::ChangeLaneRight => 6,
        }
    }

    pub fn from_value(v: i8) -> Option<RoadOption> {
        Some(match v {
            -1 => RoadOption::Void,
            1 => RoadOption::Left,
            2 => RoadOption::Right,
            3 => RoadOption::Straight,
            4 => RoadOption::LaneFollow,
            5 => RoadOption::ChangeLaneLeft,
            6 => RoadOption::ChangeLaneRight,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            RoadOption::Void => "VOID",
            RoadOption::Left => "LEFT",
            RoadOption::Right => "RIGHT",
            RoadOption::Straight => "STRAIGHT",
            RoadOption::LaneFollow => "LANEFOLLOW",
            RoadOption::ChangeLaneLeft => "CHANGELANELEFT",
            RoadOption::ChangeLaneRight => "CHANGELANERIGHT",
        }
    }
}

/// One point of the dense route: CARLA world frame, metres, and the road option the
/// route planner gave it (a [`RoadOption`] value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoutePoint {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub option: i8,
}

impl RoutePoint {
    pub fn location(&self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }
}

/// The log's header: metadata as JSON, written once before the first frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogHeader {
    /// CARLA town / map name, e.g. `Town01`.
    pub town: String,
    /// Route id (the route file's `id`), empty when the log is not of a route.
    #[serde(default)]
    pub route_id: String,
    /// Where the frames come from: `priboot-sim`, `carla-recorder`, `carla-python`, ...
    pub source: String,
    /// Frames per second of the log (20 for every producer in priboot).
    pub fps: f64,
    /// Who drove: agent name, `human`, `autopilot`, ...
    #[serde(default)]
    pub agent: String,
    /// The dense route (about 1 m apart) with road options; frames refer into it.
    #[serde(default)]
    pub route: Vec<RoutePoint>,
    /// Free-form extra metadata (source file, import settings, ...).
    #[serde(default)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

impl LogHeader {
    pub fn new(town: impl Into<String>, source: impl Into<String>) -> LogHeader {
        LogHeader {
            town: town.into(),
            route_id: String::new(),
            source: source.into(),
            fps: 20.0,
            agent: String::new(),
            route: Vec::new(),
            extra: serde_json::Map::new(),
        }
    }
}

/// The ego's vehicle control this frame (`carla.VehicleControl`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Control {
    /// −1 (full left) … 1 (full right).
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    pub hand_brake: bool,
    pub reverse: bool,
}

/// What the ego measures or is told this frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Ground-plane speed, m/s.
    pub speed_mps: f64,
    /// Speed limit of the ego's lane, km/h (as CARLA's `get_speed_limit`); `None` if unknown.
    pub speed_limit_kmh: Option<f64>,
    /// Seconds the ego has been standing still (below 0.1 m/s) without interruption.
    pub blocked_time_s: f64,
    /// The next route target point in the ego frame (x forward, y right), metres.
    pub target_point: Option<[f64; 2]>,
    /// The command of that target point (a [`RoadOption`] value).
    pub command: i8,
}

/// Something that happened this frame (collision, red light, ...), as recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// `collision`, `red_light`, `stop_sign`, `off_road`, ... (LB2.0 infraction names where
    /// they apply).
    pub kind: String,
    /// The other actor, when there is one.
    pub other_actor_id: Option<u64>,
    /// Free text (e.g. the Leaderboard's message).
    #[serde(default)]
    pub detail: String,
}

/// One frame as a program sees it: the full snapshot (its `route` rebuilt on read) plus
/// control, measurements and events.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveFrame {
    pub snapshot: WorldSnapshot,
    pub control: Control,
    pub measurements: Measurements,
    pub events: Vec<Event>,
}

/// One frame as stored: the snapshot without its route, which is a slice of the header's
/// route (`route_start`, `route_len`) or, when it is not, stored inline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FrameRecord {
    pub frame: u64,
    pub time_s: f64,
    pub ego: ActorState,
    pub actors: Vec<ActorState>,
    #[serde(default)]
    pub traffic_lights: Vec<TrafficLightSnapshot>,
    #[serde(default)]
    pub stop_zone: Option<StopZone>,
    #[serde(default)]
    pub route_start: u32,
    #[serde(default)]
    pub route_len: u32,
    #[serde(default)]
    pub route_points: Option<Vec<Vec3>>,
    #[serde(default)]
    pub control: Control,
    #[serde(default)]
    pub measurements: Measurements,
    #[serde(default)]
    pub events: Vec<Event>,
}

/// [`FrameRecord`] borrowed from a [`DriveFrame`], for writing without copies. Same field
/// names and order, so it encodes to the same bytes.
#[derive(Serialize)]
pub(crate) struct FrameRecordRef<'a> {
    pub frame: u64,
    pub time_s: f64,
    pub ego: &'a ActorState,
    pub actors: &'a [ActorState],
    pub traffic_lights: &'a [TrafficLightSnapshot],
    pub stop_zone: &'a Option<StopZone>,
    pub route_start: u32,
    pub route_len: u32,
    pub route_points: Option<&'a [Vec3]>,
    pub control: &'a Control,
    pub measurements: &'a Measurements,
    pub events: &'a [Event],
}

/// Where `route` sits in the header route: `Some((start, len))` when it is exactly that
/// slice's points (an empty route is the empty slice at 0).
pub(crate) fn route_slice(header_route: &[RoutePoint], route: &[Vec3]) -> Option<(u32, u32)> {
    let Some(first) = route.first() else {
        return Some((0, 0));
    };
    let same = |p: &RoutePoint, v: &Vec3| p.x == v.x && p.y == v.y && p.z == v.z;
    // Frames move forward along the route, so start the scan where a match is likely is not
    // needed for correctness; a linear scan over the first point is cheap next to encoding.
    for (k, p) in header_route.iter().enumerate() {
        if same(p, first)
            && k + route.len() <= header_route.len()
            && header_route[k..k + route.len()]
                .iter()
                .zip(route)
                .all(|(p, v)| same(p, v))
        {
            return Some((k as u32, route.len() as u32));
        }
    }
    None
}
