//! One recorded frame: the typed contents of the packets between frame start and frame end.

use crate::types::*;

/// One simulation tick of the recording. Reuse one value with
/// [`LogReader::read_frame`](crate::LogReader::read_frame) to keep memory flat.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Position of this frame in the file, from 0.
    pub index: u64,
    /// CARLA's frame id (counts from 1 in a recording).
    pub id: u64,
    /// Simulation seconds since the recording started.
    pub elapsed_s: f64,
    /// Simulation seconds since the previous frame.
    pub delta_s: f64,
    /// Byte offset of the frame-start packet.
    pub offset: u64,
    /// Bytes from frame start through frame end.
    pub byte_len: u64,

    pub actors_added: Vec<ActorAdd>,
    pub actors_deleted: Vec<u32>,
    pub parenting: Vec<Parenting>,
    pub collisions: Vec<Collision>,
    pub positions: Vec<Position>,
    pub traffic_lights: Vec<TrafficLightState>,
    pub vehicle_controls: Vec<VehicleControl>,
    pub walker_animations: Vec<WalkerAnimation>,
    pub vehicle_lights: Vec<VehicleLight>,
    pub scene_lights: Vec<SceneLight>,
    pub kinematics: Vec<Kinematics>,
    pub bounding_boxes: Vec<BoundingBox>,
    pub trigger_volumes: Vec<BoundingBox>,
    pub traffic_light_times: Vec<TrafficLightTime>,
    pub physics_controls: Vec<PhysicsControl>,
    pub vehicle_doors: Vec<VehicleDoor>,
    pub biker_animations: Vec<BikerAnimation>,
    /// Wall-clock seconds since recording started (additional data).
    pub platform_time_s: Option<f64>,
    /// UE visual game time (0.9.14+).
    pub visual_time_s: Option<f64>,
    /// Simulator frame counter (0.9.14+).
    pub frame_counter: Option<u64>,
    /// Packets passed over by size (unknown ids, or contents not decoded).
    pub skipped: Vec<SkippedPacket>,
    /// Number of packets of each id byte in this frame (frame start/end included).
    pub packet_counts: PacketCounts,
}

/// Packet counts by id byte.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PacketCounts(pub [u32; 256]);

impl Default for PacketCounts {
    fn default() -> Self {
        PacketCounts([0; 256])
    }
}

impl PacketCounts {
    pub fn get(&self, id: u8) -> u32 {
        self.0[id as usize]
    }
    pub(crate) fn bump(&mut self, id: u8) {
        let c = &mut self.0[id as usize];
        *c = c.saturating_add(1);
    }
    pub(crate) fn add(&mut self, other: &PacketCounts) {
        for (a, b) in self.0.iter_mut().zip(other.0.iter()) {
            *a = a.saturating_add(*b);
        }
    }
    /// Ids with a non-zero count, ascending.
    pub fn ids(&self) -> impl Iterator<Item = (u8, u32)> + '_ {
        self.0
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(i, c)| (i as u8, *c))
    }
}

impl Frame {
    /// Empties every list but keeps the allocations.
    pub fn clear(&mut self) {
        self.index = 0;
        self.id = 0;
        self.elapsed_s = 0.0;
        self.delta_s = 0.0;
        self.offset = 0;
        self.byte_len = 0;
        self.actors_added.clear();
        self.actors_deleted.clear();
        self.parenting.clear();
        self.collisions.clear();
        self.positions.clear();
        self.traffic_lights.clear();
        self.vehicle_controls.clear();
        self.walker_animations.clear();
        self.vehicle_lights.clear();
        self.scene_lights.clear();
        self.kinematics.clear();
        self.bounding_boxes.clear();
        self.trigger_volumes.clear();
        self.traffic_light_times.clear();
        self.physics_controls.clear();
        self.vehicle_doors.clear();
        self.biker_animations.clear();
        self.platform_time_s = None;
        self.visual_time_s = None;
        self.frame_counter = None;
        self.skipped.clear();
        self.packet_counts = PacketCounts::default();
    }
}
