//! The 11-value measurement vector in PRIBOOT's order (facts §3), torch-free.
//!
//! Same constants and layout as `priboot-model`'s `measurements.rs` (which links libtorch,
//! so the dataset cannot depend on it): `[speed, speed_limit, block_time, tp_x, tp_y,
//! one-hot(6)]`.

/// 120 km/h in m/s: the speed normaliser (`MAXIMUM_VELOCITY`).
pub const MAXIMUM_VELOCITY_MPS: f64 = 120.0 / 3.6;
/// Block-time normaliser, seconds (`MAXIMUM_BLOCK_TIME`).
pub const MAXIMUM_BLOCK_TIME_S: f64 = 20.0;
/// Length of the vector.
pub const MEASUREMENTS: usize = 11;

/// Route command in the one-hot order [LEFT, RIGHT, STRAIGHT, LANEFOLLOW, CHANGELANELEFT,
/// CHANGELANERIGHT].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoadCommand {
    Left,
    Right,
    Straight,
    LaneFollow,
    ChangeLaneLeft,
    ChangeLaneRight,
}

impl RoadCommand {
    pub const ALL: [RoadCommand; 6] = [
        RoadCommand::Left,
        RoadCommand::Right,
        RoadCommand::Straight,
        RoadCommand::LaneFollow,
        RoadCommand::ChangeLaneLeft,
        RoadCommand::ChangeLaneRight,
    ];

    /// Position in the one-hot.
    pub fn index(self) -> usize {
        self as usize
    }

    /// From a RoadOption value as logged (VOID −1 reads as LANEFOLLOW, as the agent does);
    /// `None` for values that are no RoadOption.
    pub fn from_road_option(value: i8) -> Option<RoadCommand> {
        Some(match value {
            1 => RoadCommand::Left,
            2 => RoadCommand::Right,
            3 => RoadCommand::Straight,
            -1 | 4 => RoadCommand::LaneFollow,
            5 => RoadCommand::ChangeLaneLeft,
            6 => RoadCommand::ChangeLaneRight,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            RoadCommand::Left => "LEFT",
            RoadCommand::Right => "RIGHT",
            RoadCommand::Straight => "STRAIGHT",
            RoadCommand::LaneFollow => "LANEFOLLOW",
            RoadCommand::ChangeLaneLeft => "CHANGELANELEFT",
            RoadCommand::ChangeLaneRight => "CHANGELANERIGHT",
        }
    }
}

/// The raw quantities behind the vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    pub speed_mps: f64,
    pub speed_limit_kmh: f64,
    pub block_time_s: f64,
    /// Target point in the ego frame (x forward, y right), metres, not normalised.
    pub target_point_m: [f64; 2],
    pub command: RoadCommand,
}

impl Measurements {
    /// `[speed, speed_limit, block_time, tp_x, tp_y, one-hot(6)]`, normalised as the agent
    /// does: speed / 33.3 m/s, speed limit (km/h) / 120, block time / 20 s (not clipped),
    /// target point in metres.
    pub fn to_vector(&self) -> [f32; MEASUREMENTS] {
        let mut v = [0f32; MEASUREMENTS];
        v[0] = normalize_speed(self.speed_mps);
        v[1] = (self.speed_limit_kmh / 3.6 / MAXIMUM_VELOCITY_MPS) as f32;
        v[2] = (self.block_time_s / MAXIMUM_BLOCK_TIME_S) as f32;
        v[3] = self.target_point_m[0] as f32;
        v[4] = self.target_point_m[1] as f32;
        v[5 + self.command.index()] = 1.0;
        v
    }
}

/// A speed in m/s as `measurements[0]` holds it.
pub fn normalize_speed(speed_mps: f64) -> f32 {
    (speed_mps / MAXIMUM_VELOCITY_MPS) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_layout_and_normalisation() {
        let m = Measurements {
            speed_mps: 120.0 / 3.6 / 2.0,
            speed_limit_kmh: 60.0,
            block_time_s: 30.0,
            target_point_m: [29.5, -1.25],
            command: RoadCommand::Right,
        };
        let v = m.to_vector();
        assert!((v[0] - 0.5).abs() < 1e-6);
        assert!((v[1] - 0.5).abs() < 1e-6);
        assert!((v[2] - 1.5).abs() < 1e-6, "block time is not clipped");
        assert_eq!(&v[3..5], &[29.5, -1.25]);
        assert_eq!(&v[5..], &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn road_options_map_like_the_agent() {
        assert_eq!(
            RoadCommand::from_road_option(-1),
            Some(RoadCommand::LaneFollow)
        );
        for (v, c) in (1..=6).zip(RoadCommand::ALL) {
            assert_eq!(RoadCommand::from_road_option(v), Some(c));
        }
        assert_eq!(RoadCommand::from_road_option(0), None);
        assert_eq!(RoadCommand::from_road_option(7), None);
    }
}
