//! Typed records of the recorder's packets, in CARLA's world frame (left-handed, x forward,
//! y right, z up) and SI units: the file's centimetres are converted to metres once, here.

/// A point or vector in CARLA's world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec3 {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

impl Vec3 {
    /// Division (not multiplication by 0.01) so that round centimetres give the nearest metres.
    pub(crate) fn from_cm(v: [f32; 3]) -> Self {
        Vec3 {
            x: v[0] / 100.0,
            y: v[1] / 100.0,
            z: v[2] / 100.0,
        }
    }
    pub(crate) fn raw(v: [f32; 3]) -> Self {
        Vec3 {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }
    /// Euclidean length.
    pub fn norm(&self) -> f32 {
        (self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }
}

/// Orientation in degrees, as CARLA's `carla.Rotation` (the file stores UE's Euler vector
/// roll, pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rotation {
    pub roll_deg: f32,
    pub pitch_deg: f32,
    pub yaw_deg: f32,
}

impl Rotation {
    pub(crate) fn from_euler(v: [f32; 3]) -> Self {
        Rotation {
            roll_deg: v[0],
            pitch_deg: v[1],
            yaw_deg: v[2],
        }
    }
}

/// Actor category stored in the actor-add event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ActorKind {
    Other,
    Vehicle,
    Walker,
    TrafficLight,
    TrafficSign,
    Sensor,
    /// Any other value (CARLA's "invalid" is 6).
    Unknown(u8),
}

impl ActorKind {
    pub(crate) fn from_u8(v: u8) -> Self {
        match v {
            0 => ActorKind::Other,
            1 => ActorKind::Vehicle,
            2 => ActorKind::Walker,
            3 => ActorKind::TrafficLight,
            4 => ActorKind::TrafficSign,
            5 => ActorKind::Sensor,
            other => ActorKind::Unknown(other),
        }
    }
    /// Short lower-case name for printing.
    pub fn name(&self) -> &'static str {
        match self {
            ActorKind::Other => "other",
            ActorKind::Vehicle => "vehicle",
            ActorKind::Walker => "walker",
            ActorKind::TrafficLight => "traffic light",
            ActorKind::TrafficSign => "traffic sign",
            ActorKind::Sensor => "sensor",
            ActorKind::Unknown(_) => "unknown",
        }
    }
}

/// One blueprint attribute of a spawned actor (e.g. `role_name = hero`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Attribute {
    /// CARLA's `ActorAttributeType` (0 bool, 1 int, 2 float, 3 string, 4 RGB colour).
    pub kind: u8,
    pub id: String,
    pub value: String,
}

/// Actor spawned (or already present when recording started).
#[derive(Debug, Clone, PartialEq)]
pub struct ActorAdd {
    pub actor_id: u32,
    pub kind: ActorKind,
    pub location_m: Vec3,
    pub rotation: Rotation,
    /// Blueprint unique id (CARLA's `ActorDescription::UId`).
    pub blueprint_uid: u32,
    /// Blueprint id, e.g. `vehicle.lincoln.mkz2017`.
    pub blueprint: String,
    pub attributes: Vec<Attribute>,
}

impl ActorAdd {
    /// Value of one attribute, if present.
    pub fn attribute(&self, id: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|a| a.id == id)
            .map(|a| a.value.as_str())
    }
}

/// An actor attached to another (sensor on a vehicle).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parenting {
    pub actor_id: u32,
    pub parent_id: u32,
}

/// A collision reported by CARLA this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Collision {
    /// Running collision number of the recording.
    pub collision_id: u32,
    /// `u32::MAX` when the other thing is not a CARLA actor (static mesh, building).
    pub actor1: u32,
    pub actor2: u32,
    pub actor1_is_hero: bool,
    pub actor2_is_hero: bool,
}

/// Actor pose this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position {
    pub actor_id: u32,
    pub location_m: Vec3,
    pub rotation: Rotation,
}

/// Traffic light colour, CARLA's `carla.TrafficLightState`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightColor {
    Red,
    Yellow,
    Green,
    Off,
    Unknown(u8),
}

impl LightColor {
    pub(crate) fn from_u8(v: u8) -> Self {
        match v {
            0 => LightColor::Red,
            1 => LightColor::Yellow,
            2 => LightColor::Green,
            3 => LightColor::Off,
            other => LightColor::Unknown(other),
        }
    }
}

/// Traffic light state this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrafficLightState {
    pub actor_id: u32,
    pub frozen: bool,
    /// Seconds spent in the current colour.
    pub elapsed_s: f32,
    pub color: LightColor,
}

/// Vehicle control this frame (what CARLA applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleControl {
    pub actor_id: u32,
    /// −1 (left) … 1 (right).
    pub steer: f32,
    pub throttle: f32,
    pub brake: f32,
    pub hand_brake: bool,
    pub gear: i32,
}

/// Walker animation this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkerAnimation {
    pub actor_id: u32,
    /// The walker controller's speed (UE's `FWalkerControl` keeps cm/s; converted here).
    pub speed_mps: f32,
}

/// Vehicle light bit flags, CARLA's `carla.VehicleLightState`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VehicleLightFlags(pub u32);

impl VehicleLightFlags {
    pub const POSITION: u32 = 1;
    pub const LOW_BEAM: u32 = 2;
    pub const HIGH_BEAM: u32 = 4;
    pub const BRAKE: u32 = 8;
    pub const RIGHT_BLINKER: u32 = 16;
    pub const LEFT_BLINKER: u32 = 32;
    pub const REVERSE: u32 = 64;
    pub const FOG: u32 = 128;
    pub const INTERIOR: u32 = 256;
    pub const SPECIAL1: u32 = 512;
    pub const SPECIAL2: u32 = 1024;

    pub fn has(&self, flag: u32) -> bool {
        self.0 & flag != 0
    }
}

/// Vehicle lights this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VehicleLight {
    pub actor_id: u32,
    pub lights: VehicleLightFlags,
}

/// A street/building light changed (not an actor; `light_id` is CARLA's light id).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneLight {
    pub light_id: i32,
    pub intensity: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
    pub on: bool,
    pub light_group: u8,
}

/// Actor velocities this frame (recorded only with additional data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    pub actor_id: u32,
    /// Recorded in m/s already (CARLA converts before writing).
    pub velocity_mps: Vec3,
    /// Degrees per second.
    pub angular_velocity_dps: Vec3,
}

/// Actor bounding box or a traffic sign's trigger volume (recorded only with additional data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingBox {
    pub actor_id: u32,
    /// Box centre relative to the actor (bounding boxes) or in the world (trigger volumes).
    pub origin_m: Vec3,
    /// Half sizes.
    pub extent_m: Vec3,
}

/// Traffic light phase durations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrafficLightTime {
    pub actor_id: u32,
    pub green_s: f32,
    pub yellow_s: f32,
    pub red_s: f32,
}

/// Vehicle physics summary (recorded with additional data, when physics change).
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsControl {
    pub actor_id: u32,
    pub max_rpm: f32,
    pub mass_kg: f32,
    pub drag_coefficient: f32,
    pub center_of_mass_m: Vec3,
    pub forward_gears: u32,
    pub wheels: u32,
    /// Bytes per wheel record: 36 in the 0.9.10 layout, 48 once tyre stiffness was added.
    pub wheel_record_bytes: u32,
}

/// A vehicle door opened or closed (0.9.14+).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VehicleDoor {
    pub actor_id: u32,
    /// CARLA's `carla.VehicleDoor` value.
    pub door: u8,
    pub open: bool,
}

/// Two-wheeler animation (0.9.15+).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BikerAnimation {
    pub actor_id: u32,
    pub forward_speed: f32,
    pub engine_rotation: f32,
}

/// A packet the reader passed over by its size: an unknown id, or a packet whose contents
/// this reader does not decode (walker bones, wheel animation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SkippedPacket {
    pub id: u8,
    /// Byte offset of the packet header.
    pub offset: u64,
    pub size: u32,
}
