//! World-state accumulator: applies frames in order and keeps, for every actor alive, its
//! blueprint, attributes and latest pose, velocity, box and light states, so an importer can
//! take a snapshot after each frame.

use crate::frame::Frame;
use crate::types::*;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Actor ids are small integers: one multiply spreads them well enough, and is several times
/// cheaper than SipHash on the per-record lookups that dominate `apply`.
#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.0 = u64::from(v).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

type IdMap<V> = HashMap<u32, V, BuildHasherDefault<IdHasher>>;

/// One actor as known after the frames applied so far.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorState {
    pub id: u32,
    pub kind: ActorKind,
    pub blueprint: String,
    pub attributes: Vec<Attribute>,
    pub parent: Option<u32>,
    pub location_m: Vec3,
    pub rotation: Rotation,
    /// Frame id of the latest position packet for this actor (or of the spawn).
    pub pose_frame: u64,
    pub velocity_mps: Option<Vec3>,
    pub angular_velocity_dps: Option<Vec3>,
    pub bounding_box: Option<BoundingBox>,
    pub trigger_volume: Option<BoundingBox>,
    pub traffic_light: Option<TrafficLightState>,
    pub traffic_light_times: Option<TrafficLightTime>,
    pub lights: Option<VehicleLightFlags>,
    pub control: Option<VehicleControl>,
    pub walker_speed_mps: Option<f32>,
    /// CARLA frame id and seconds of the spawn (or of the first frame, for actors present
    /// when the recording started).
    pub spawn_frame: u64,
    pub spawn_elapsed_s: f64,
}

impl ActorState {
    pub fn attribute(&self, id: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|a| a.id == id)
            .map(|a| a.value.as_str())
    }
    pub fn role_name(&self) -> Option<&str> {
        self.attribute("role_name")
    }
    /// The ego vehicle carries `role_name = hero`.
    pub fn is_hero(&self) -> bool {
        self.role_name() == Some("hero")
    }
    /// Speed from the recorded velocity, when recorded.
    pub fn speed_mps(&self) -> Option<f32> {
        self.velocity_mps.map(|v| v.norm())
    }
}

/// The actors alive after the frames applied so far.
#[derive(Debug, Clone, Default)]
pub struct WorldState {
    actors: IdMap<ActorState>,
    /// CARLA frame id and seconds of the last frame applied.
    pub frame_id: u64,
    pub elapsed_s: f64,
    pub frames_applied: u64,
    /// Collisions of the last frame applied.
    pub collisions: Vec<Collision>,
}

impl WorldState {
    pub fn new() -> Self {
        Self::default()
    }

    /// Applies one frame, in CARLA's replay order: spawns, deletions, parenting, then states.
    /// Records for actors never spawned are ignored (CARLA's replayer does the same).
    pub fn apply(&mut self, frame: &Frame) {
        self.frame_id = frame.id;
        self.elapsed_s = frame.elapsed_s;
        self.frames_applied += 1;
        for add in &frame.actors_added {
            self.actors.insert(
                add.actor_id,
                ActorState {
                    id: add.actor_id,
                    kind: add.kind,
                    blueprint: add.blueprint.clone(),
                    attributes: add.attributes.clone(),
                    parent: None,
                    location_m: add.location_m,
                    rotation: add.rotation,
                    pose_frame: frame.id,
                    velocity_mps: None,
                    angular_velocity_dps: None,
                    bounding_box: None,
                    trigger_volume: None,
                    traffic_light: None,
                    traffic_light_times: None,
                    lights: None,
                    control: None,
                    walker_speed_mps: None,
                    spawn_frame: frame.id,
                    spawn_elapsed_s: frame.elapsed_s,
                },
            );
        }
        for id in &frame.actors_deleted {
            self.actors.remove(id);
        }
        for p in &frame.parenting {
            if let Some(a) = self.actors.get_mut(&p.actor_id) {
                a.parent = Some(p.parent_id);
            }
        }
        for p in &frame.positions {
            if let Some(a) = self.actors.get_mut(&p.actor_id) {
                a.location_m = p.location_m;
                a.rotation = p.rotation;
                a.pose_frame = frame.id;
            }
        }
        for s in &frame.traffic_lights {
            if let Some(a) = self.actors.get_mut(&s.actor_id) {
                a.traffic_light = Some(*s);
            }
        }
        for c in &frame.vehicle_controls {
            if let Some(a) = self.actors.get_mut(&c.actor_id) {
                a.control = Some(*c);
            }
        }
        for w in &frame.walker_animations {
            if let Some(a) = self.actors.get_mut(&w.actor_id) {
                a.walker_speed_mps = Some(w.speed_mps);
            }
        }
        for l in &frame.vehicle_lights {
            if let Some(a) = self.actors.get_mut(&l.actor_id) {
                a.lights = Some(l.lights);
            }
        }
        for k in &frame.kinematics {
            if let Some(a) = self.actors.get_mut(&k.actor_id) {
                a.velocity_mps = Some(k.velocity_mps);
                a.angular_velocity_dps = Some(k.angular_velocity_dps);
            }
        }
        for b in &frame.bounding_boxes {
            if let Some(a) = self.actors.get_mut(&b.actor_id) {
                a.bounding_box = Some(*b);
            }
        }
        for b in &frame.trigger_volumes {
            if let Some(a) = self.actors.get_mut(&b.actor_id) {
                a.trigger_volume = Some(*b);
            }
        }
        for t in &frame.traffic_light_times {
            if let Some(a) = self.actors.get_mut(&t.actor_id) {
                a.traffic_light_times = Some(*t);
            }
        }
        self.collisions.clear();
        self.collisions.extend_from_slice(&frame.collisions);
    }

    /// Actors alive, in ascending id order.
    pub fn actors(&self) -> impl Iterator<Item = &ActorState> {
        let mut v: Vec<&ActorState> = self.actors.values().collect();
        v.sort_unstable_by_key(|a| a.id);
        v.into_iter()
    }

    pub fn actor(&self, id: u32) -> Option<&ActorState> {
        self.actors.get(&id)
    }

    pub fn len(&self) -> usize {
        self.actors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actors.is_empty()
    }

    /// The ego vehicle (`role_name = hero`), if alive; the lowest id if several.
    pub fn hero(&self) -> Option<&ActorState> {
        self.actors
            .values()
            .filter(|a| a.is_hero())
            .min_by_key(|a| a.id)
    }

    /// A copy of the actors alive in ascending id order, for an importer that keeps
    /// per-frame snapshots.
    pub fn snapshot(&self) -> Vec<ActorState> {
        self.actors().cloned().collect()
    }
}
