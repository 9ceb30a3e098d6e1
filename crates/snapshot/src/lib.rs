//! The world snapshot: everything the bird's-eye view (and a privileged agent) sees at one
//! instant, as plain serialisable data. The simulator, the CARLA-log importer and the dataset
//! produce it; the BEV renderer draws it. No behaviour lives here.
//!
//! Frames: CARLA's world frame (x, y, z metres, left-handed, yaw in degrees) throughout.

mod class;

pub use class::ActorClass;
use serde::{Deserialize, Serialize};

/// A vector in CARLA's world frame (metres, or m/s for velocities).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const fn new(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3 { x, y, z }
    }
    /// Length in the ground plane (CARLA's "speed" is this of the velocity).
    pub fn norm_2d(&self) -> f64 {
        self.x.hypot(self.y)
    }
}

/// Position and orientation in CARLA's world frame; angles in degrees.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub location: Vec3,
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    pub roll_deg: f64,
}

impl Pose {
    pub fn flat(x: f64, y: f64, yaw_deg: f64) -> Pose {
        Pose {
            location: Vec3::new(x, y, 0.0),
            yaw_deg,
            pitch_deg: 0.0,
            roll_deg: 0.0,
        }
    }

    /// A world point in this pose's frame, flat-ground: x forward, y right (CARLA's ego frame).
    pub fn to_local_2d(&self, world_x: f64, world_y: f64) -> (f64, f64) {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        let (dx, dy) = (world_x - self.location.x, world_y - self.location.y);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// A point given in this pose's frame (x forward, y right) back in the world, flat-ground.
    pub fn to_world_2d(&self, local_x: f64, local_y: f64) -> (f64, f64) {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        (
            self.location.x + c * local_x - s * local_y,
            self.location.y + s * local_x + c * local_y,
        )
    }
}

impl From<priboot_map::Transform> for Pose {
    fn from(t: priboot_map::Transform) -> Pose {
        Pose {
            location: Vec3::new(t.location.x, t.location.y, t.location.z),
            yaw_deg: t.rotation.yaw,
            pitch_deg: t.rotation.pitch,
            roll_deg: t.rotation.roll,
        }
    }
}

impl From<priboot_map::Location> for Vec3 {
    fn from(l: priboot_map::Location) -> Vec3 {
        Vec3::new(l.x, l.y, l.z)
    }
}

/// One actor: a vehicle, bike, pedestrian or prop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActorState {
    /// Stable id within one run (CARLA's actor id when imported from CARLA).
    pub id: u64,
    pub class: ActorClass,
    /// CARLA blueprint id, e.g. `vehicle.lincoln.mkz_2020`, `walker.pedestrian.0001`.
    pub type_id: String,
    /// Pose of the actor (its bounding box is centred here; box offsets are ignored, as
    /// PRIBOOT's BEV ignores them).
    pub pose: Pose,
    /// Bounding-box half sizes, metres (CARLA's `bounding_box.extent`).
    pub extent: Vec3,
    /// World-frame velocity, m/s.
    pub velocity: Vec3,
}

/// A traffic light's state, as `carla.TrafficLightState`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TrafficLightState {
    Red,
    Yellow,
    Green,
    Off,
    Unknown,
}

/// One traffic light: where its pole stands, its state, and the stop lines it governs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrafficLightSnapshot {
    pub id: u64,
    /// The light actor's location (PRIBOOT draws its 1.2 m disc here).
    pub pole: Vec3,
    pub state: TrafficLightState,
    /// Stop-line segments (two endpoints each) on the lanes this light governs.
    pub stop_lines: Vec<[Vec3; 2]>,
}

/// The stop-sign area the ego is currently inside and has not yet stopped in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StopZone {
    pub stop_id: u64,
    /// Polygon corners in the world frame.
    pub polygon: Vec<Vec3>,
}

/// Everything at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldSnapshot {
    /// Simulation frame number (20 Hz).
    pub frame: u64,
    /// Simulated time, seconds.
    pub time_s: f64,
    /// The ego vehicle (`role_name = hero`).
    pub ego: ActorState,
    /// Every other actor.
    pub actors: Vec<ActorState>,
    pub traffic_lights: Vec<TrafficLightSnapshot>,
    pub stop_zone: Option<StopZone>,
    /// The dense route ahead of the ego (about 1 m spacing), world frame.
    pub route: Vec<Vec3>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ego_frame_is_x_forward_y_right() {
        // Facing +y in CARLA's left-handed frame (yaw 90°): +y is ahead, and the right side is
        // yaw + 90° = 180°, i.e. towards −x.
        let p = Pose::flat(10.0, 20.0, 90.0);
        let (x, y) = p.to_local_2d(10.0, 25.0);
        assert!((x - 5.0).abs() < 1e-12 && y.abs() < 1e-12);
        let (x, y) = p.to_local_2d(7.0, 20.0);
        assert!(x.abs() < 1e-12 && (y - 3.0).abs() < 1e-12, "({x}, {y})");
        let (wx, wy) = p.to_world_2d(x, y);
        assert!((wx - 7.0).abs() < 1e-12 && (wy - 20.0).abs() < 1e-12);
    }
}
