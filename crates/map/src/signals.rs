//! Signals in CARLA's frame: traffic lights, stop signs, speed limits, and which lanes
//! they govern (from `<validity>` and orientation, `<signalReference>` included).

use crate::types::Transform;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    TrafficLight,
    Stop,
    Yield,
    SpeedLimit,
    Other,
}

impl SignalKind {
    /// From the OpenDRIVE `type` (the codes CARLA's towns use: 1000001 traffic light,
    /// 206 stop, 205 yield, 274 speed limit).
    pub fn from_type(t: &str) -> SignalKind {
        match t {
            "1000001" => SignalKind::TrafficLight,
            "206" => SignalKind::Stop,
            "205" => SignalKind::Yield,
            "274" => SignalKind::SpeedLimit,
            _ => SignalKind::Other,
        }
    }
}

/// One `<signal>` (or a `<signalReference>` to one) placed on a road, CARLA frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalInfo {
    pub id: String,
    pub kind: SignalKind,
    /// Road the record sits on (for references: the referencing road).
    pub road_id: u32,
    pub s: f64,
    pub t: f64,
    /// Pose of the sign itself: road point at (s, t), yaw = CARLA yaw of the road at s
    /// (+180 for orientation "-").
    pub transform: Transform,
    /// "+", "-" or "none" (applies to lanes driving with / against s / both).
    pub orientation: String,
    /// Speed limit in m/s for `SpeedLimit` signals (value in the file's unit).
    pub speed_limit_mps: Option<f64>,
    /// Lane ids of `road_id` it governs (from validity, else every lane in its direction).
    pub lanes: Vec<i32>,
    /// True for a `<signalReference>` entry.
    pub is_reference: bool,
}

/// Collects every signal and signal reference of the map. IN PROGRESS.
pub(crate) fn collect(_map: &crate::map::Map) -> Vec<SignalInfo> {
    Vec::new()
}
