//! One recorder frame reduced to what the import needs: the hero, the other drawable actors,
//! the traffic lights, the hero's control and collisions, in f64 and snapshot types.

use priboot_carla_log::{ActorKind, LightColor, WorldState};
use priboot_snapshot::{ActorClass, TrafficLightState, Vec3};

/// Below this height an actor is parked out of the way (scenario_runner spawns actors at
/// z ≈ −500 m until their scenario starts): not traffic, so not imported.
pub const UNDERGROUND_Z_M: f64 = -100.0;

#[derive(Debug, Clone, PartialEq)]
pub struct KeyActor {
    pub id: u64,
    pub class: ActorClass,
    pub type_id: String,
    pub location: Vec3,
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    pub roll_deg: f64,
    pub extent: Vec3,
    /// Recorded velocity (additional data), m/s.
    pub velocity: Option<Vec3>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct KeyLight {
    pub id: u64,
    pub location: Vec3,
    pub state: TrafficLightState,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeyControl {
    pub steer: f64,
    pub throttle: f64,
    pub brake: f64,
    pub hand_brake: bool,
    pub reverse: bool,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct KeyFrame {
    pub time_s: f64,
    pub carla_frame: u64,
    pub hero: Option<KeyActor>,
    /// Sorted by id.
    pub actors: Vec<KeyActor>,
    pub lights: Vec<KeyLight>,
    pub control: Option<KeyControl>,
    /// Ids of what the hero hit this frame (`None`: a static mesh).
    pub hero_collisions: Vec<Option<u64>>,
    /// Actors skipped for lying underground.
    pub underground: usize,
}

fn v3(v: priboot_carla_log::Vec3) -> Vec3 {
    Vec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// Half sizes when the recording has no (or an empty) bounding box.
pub fn default_extent(class: ActorClass) -> Vec3 {
    match class {
        ActorClass::Pedestrian => Vec3::new(0.25, 0.25, 0.9),
        ActorClass::Bicycle | ActorClass::Motorbike => Vec3::new(0.9, 0.4, 0.8),
        ActorClass::Construction | ActorClass::StaticProp => Vec3::new(0.4, 0.4, 0.5),
        _ => Vec3::new(2.4, 1.0, 0.8),
    }
}

fn light_state(c: LightColor) -> TrafficLightState {
    match c {
        LightColor::Red => TrafficLightState::Red,
        LightColor::Yellow => TrafficLightState::Yellow,
        LightColor::Green => TrafficLightState::Green,
        LightColor::Off => TrafficLightState::Off,
        LightColor::Unknown(_) => TrafficLightState::Unknown,
    }
}

/// What to keep of the world after one recorder frame. `use_recorded_velocities = false`
/// drops the file's velocities so they are derived from poses (as for files without them).
pub fn key_frame(
    world: &WorldState,
    keep_static_props: bool,
    use_recorded_velocities: bool,
) -> KeyFrame {
    let mut kf = KeyFrame {
        time_s: world.elapsed_s,
        carla_frame: world.frame_id,
        ..KeyFrame::default()
    };
    let hero_id = world.hero().map(|h| h.id);
    for a in world.actors() {
        if a.kind == ActorKind::TrafficLight {
            if let Some(s) = a.traffic_light {
                kf.lights.push(KeyLight {
                    id: a.id as u64,
                    location: v3(a.location_m),
                    state: light_state(s.color),
                });
            }
            continue;
        }
        if a.parent.is_some() || matches!(a.kind, ActorKind::Sensor | ActorKind::TrafficSign) {
            continue;
        }
        let Some(class) = ActorClass::from_type_id(&a.blueprint) else {
            continue;
        };
        if class == ActorClass::StaticProp && !keep_static_props {
            continue;
        }
        let location = v3(a.location_m);
        let is_hero = Some(a.id) == hero_id;
        if !is_hero && location.z < UNDERGROUND_Z_M {
            kf.underground += 1;
            continue;
        }
        let extent = a
            .bounding_box
            .map(|b| v3(b.extent_m))
            .filter(|e| e.x.is_finite() && e.y.is_finite() && e.x > 0.01 && e.y > 0.01)
            .unwrap_or_else(|| default_extent(class));
        let ka = KeyActor {
            id: a.id as u64,
            class,
            type_id: a.blueprint.clone(),
            location,
            yaw_deg: a.rotation.yaw_deg as f64,
            pitch_deg: a.rotation.pitch_deg as f64,
            roll_deg: a.rotation.roll_deg as f64,
            extent,
            velocity: a.velocity_mps.map(v3).filter(|_| use_recorded_velocities),
        };
        if is_hero {
            kf.control = a.control.map(|c| KeyControl {
                steer: c.steer as f64,
                throttle: c.throttle as f64,
                brake: c.brake as f64,
                hand_brake: c.hand_brake,
                reverse: c.gear < 0,
            });
            kf.hero = Some(ka);
        } else {
            kf.actors.push(ka);
        }
    }
    if let Some(h) = hero_id {
        for c in &world.collisions {
            let other = if c.actor1 == h {
                c.actor2
            } else if c.actor2 == h {
                c.actor1
            } else {
                continue;
            };
            kf.hero_collisions
                .push((other != u32::MAX).then_some(other as u64));
        }
    }
    kf
}
