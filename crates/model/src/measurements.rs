//! The 11-value measurement vector in PRIBOOT's order (facts §3).
use crate::error::{ModelError, Result};

/// 120 km/h in m/s: the speed normaliser.
pub const MAXIMUM_VELOCITY_MPS: f64 = 120.0 / 3.6;
/// Block-time normaliser, seconds.
pub const MAXIMUM_BLOCK_TIME_S: f64 = 20.0;

/// Route command, in the one-hot order [LEFT, RIGHT, STRAIGHT, LANEFOLLOW, CHANGELANELEFT,
/// CHANGELANERIGHT]. CARLA's VOID maps to `LaneFollow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadCommand {
    Left,
    Right,
    Straight,
    LaneFollow,
    ChangeLaneLeft,
    ChangeLaneRight,
}

impl RoadCommand {
    pub fn index(self) -> usize {
        self as usize
    }
}

impl std::str::FromStr for RoadCommand {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s.to_ascii_lowercase().replace(['_', '-'], "").as_str() {
            "left" => RoadCommand::Left,
            "right" => RoadCommand::Right,
            "straight" => RoadCommand::Straight,
            "lanefollow" | "follow" | "void" => RoadCommand::LaneFollow,
            "changelaneleft" => RoadCommand::ChangeLaneLeft,
            "changelaneright" => RoadCommand::ChangeLaneRight,
            _ => {
                return Err(ModelError::Input(format!(
                    "unknown command {s:?} (left, right, straight, lanefollow, changelaneleft, changelaneright)"
                )))
            }
        })
    }
}

/// The raw quantities behind the vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    pub speed_mps: f64,
    pub speed_limit_kmh: f64,
    pub block_time_s: f64,
    /// Target point in the ego frame (x forward, y right), metres, not normalised.
    pub target_point_m: (f64, f64),
    pub command: RoadCommand,
}

impl Measurements {
    /// [speed, speed_limit, block_time, tp_x, tp_y, one-hot(6)], normalised as the agent does.
    pub fn to_vector(&self) -> [f32; 11] {
        let mut v = [0f32; 11];
        v[0] = (self.speed_mps / MAXIMUM_VELOCITY_MPS) as f32;
        v[1] = (self.speed_limit_kmh / 3.6 / MAXIMUM_VELOCITY_MPS) as f32;
        v[2] = (self.block_time_s / MAXIMUM_BLOCK_TIME_S) as f32;
        v[3] = self.target_point_m.0 as f32;
        v[4] = self.target_point_m.1 as f32;
        v[5 + self.command.index()] = 1.0;
        v
    }
}
