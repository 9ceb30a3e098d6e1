//! Packet ids of the recorder format and the CARLA release that introduced each.

/// Packet ids, as CARLA numbers them. Ids 0–17 are all present by 0.9.10; later releases
/// appended ids, so a reader meets unknown ids from newer files and must skip them by size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PacketId {
    FrameStart = 0,
    FrameEnd = 1,
    EventAdd = 2,
    EventDel = 3,
    EventParent = 4,
    Collision = 5,
    Position = 6,
    State = 7,
    AnimVehicle = 8,
    AnimWalker = 9,
    VehicleLight = 10,
    SceneLight = 11,
    Kinematics = 12,
    BoundingBox = 13,
    PlatformTime = 14,
    PhysicsControl = 15,
    TrafficLightTime = 16,
    TriggerVolume = 17,
    FrameCounter = 18,
    WalkerBones = 19,
    VisualTime = 20,
    VehicleDoor = 21,
    AnimVehicleWheels = 22,
    AnimBiker = 23,
}

/// All known ids in order.
pub const ALL_PACKET_IDS: [PacketId; 24] = [
    PacketId::FrameStart,
    PacketId::FrameEnd,
    PacketId::EventAdd,
    PacketId::EventDel,
    PacketId::EventParent,
    PacketId::Collision,
    PacketId::Position,
    PacketId::State,
    PacketId::AnimVehicle,
    PacketId::AnimWalker,
    PacketId::VehicleLight,
    PacketId::SceneLight,
    PacketId::Kinematics,
    PacketId::BoundingBox,
    PacketId::PlatformTime,
    PacketId::PhysicsControl,
    PacketId::TrafficLightTime,
    PacketId::TriggerVolume,
    PacketId::FrameCounter,
    PacketId::WalkerBones,
    PacketId::VisualTime,
    PacketId::VehicleDoor,
    PacketId::AnimVehicleWheels,
    PacketId::AnimBiker,
];

impl PacketId {
    pub fn from_u8(v: u8) -> Option<Self> {
        ALL_PACKET_IDS.get(v as usize).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            PacketId::FrameStart => "frame start",
            PacketId::FrameEnd => "frame end",
            PacketId::EventAdd => "actor add",
            PacketId::EventDel => "actor delete",
            PacketId::EventParent => "parenting",
            PacketId::Collision => "collision",
            PacketId::Position => "position",
            PacketId::State => "traffic light state",
            PacketId::AnimVehicle => "vehicle control",
            PacketId::AnimWalker => "walker animation",
            PacketId::VehicleLight => "vehicle lights",
            PacketId::SceneLight => "scene light",
            PacketId::Kinematics => "kinematics",
            PacketId::BoundingBox => "bounding box",
            PacketId::PlatformTime => "platform time",
            PacketId::PhysicsControl => "physics control",
            PacketId::TrafficLightTime => "traffic light times",
            PacketId::TriggerVolume => "trigger volume",
            PacketId::FrameCounter => "frame counter",
            PacketId::WalkerBones => "walker bones",
            PacketId::VisualTime => "visual time",
            PacketId::VehicleDoor => "vehicle door",
            PacketId::AnimVehicleWheels => "wheel animation",
            PacketId::AnimBiker => "biker animation",
        }
    }

    /// First CARLA release (of those this reader supports, 0.9.10+) that writes this id.
    pub fn since(self) -> &'static str {
        match self as u8 {
            0..=17 => "0.9.10",
            18..=21 => "0.9.14",
            _ => "0.9.15",
        }
    }
}

/// Printable name of any id byte, e.g. `position (6)` or `unknown (42)`.
pub fn packet_label(id: u8) -> String {
    match PacketId::from_u8(id) {
        Some(p) => format!("{} ({id})", p.name()),
        None => format!("unknown ({id})"),
    }
}
