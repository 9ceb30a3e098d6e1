//! Synthetic driving frames for tests, examples and the size measurement: `n` actors, a
//! third parked, the rest driving straight at different speeds, the ego following a
//! straight route. Deterministic (no randomness), so sizes are reproducible.

use crate::schema::{Control, DriveFrame, Event, LogHeader, Measurements, RoadOption, RoutePoint};
use priboot_snapshot::{
    ActorClass, ActorState, Pose, StopZone, TrafficLightSnapshot, TrafficLightState, Vec3,
    WorldSnapshot,
};

/// Route points ahead kept in each snapshot (as the BEV draws them).
pub const ROUTE_AHEAD: usize = 50;

/// A header with a straight 1 m-spaced route of `len` points along +x.
pub fn header(len: usize) -> LogHeader {
    let mut h = LogHeader::new("Town01", "synthetic");
    h.route_id = "0".into();
    h.agent = "test".into();
    h.route = (0..len)
        .map(|i| RoutePoint {
            x: 100.0 + i as f64,
            y: 55.5,
            z: 0.0,
            option: RoadOption::LaneFollow.value(),
        })
        .collect();
    h
}

fn actor(
    id: u64,
    class: ActorClass,
    type_id: &str,
    x: f64,
    y: f64,
    yaw: f64,
    v: f64,
) -> ActorState {
    let (s, c) = yaw.to_radians().sin_cos();
    ActorState {
        id,
        class,
        type_id: type_id.to_string(),
        pose: Pose {
            location: Vec3::new(x, y, 0.03),
            yaw_deg: yaw,
            pitch_deg: 0.0,
            roll_deg: 0.0,
        },
        extent: match class {
            ActorClass::Pedestrian => Vec3::new(0.19, 0.19, 0.93),
            _ => Vec3::new(2.45, 1.07, 0.76),
        },
        velocity: Vec3::new(v * c, v * s, 0.0),
    }
}

/// Deterministic noise in [-0.5, 0.5) with full mantissa entropy, so that moving actors'
/// floats compress like simulator output (smooth values, noisy low bits), not like round
/// decimals.
fn noise(id: u64, k: u64, salt: u64) -> f64 {
    let mut z = id
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(k.wrapping_mul(0xBF58_476D_1CE4_E5B9))
        .wrapping_add(salt);
    z ^= z >> 31;
    z = z.wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 29;
    (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// Moves an actor's pose and velocity by small noise (centimetres, tenths of a degree).
fn jitter(mut a: ActorState, k: u64) -> ActorState {
    let id = a.id;
    a.pose.location.x += 0.01 * noise(id, k, 1);
    a.pose.location.y += 0.01 * noise(id, k, 2);
    a.pose.location.z += 0.001 * noise(id, k, 3);
    a.pose.yaw_deg += 0.1 * noise(id, k, 4);
    a.pose.pitch_deg = 0.05 * noise(id, k, 5);
    a.pose.roll_deg = 0.05 * noise(id, k, 6);
    a.velocity.x += 0.05 * noise(id, k, 7);
    a.velocity.y += 0.05 * noise(id, k, 8);
    a.velocity.z = 0.01 * noise(id, k, 9);
    a
}

/// Frame `k` (at 20 Hz) of a log with header `h` and `n` other actors.
pub fn frame(h: &LogHeader, k: u64, n: usize) -> DriveFrame {
    let t = k as f64 * 0.05;
    let ego_speed = 6.0 + (t * 0.3).sin();
    let ex = 100.0 + 6.0 * t;
    let ego = jitter(
        actor(
            1,
            ActorClass::Vehicle,
            "vehicle.lincoln.mkz_2020",
            ex,
            55.5,
            0.0,
            ego_speed,
        ),
        k,
    );
    let actors = (0..n)
        .map(|i| {
            let id = 100 + i as u64;
            let lane = (i % 4) as f64 * 3.5;
            let x0 = 50.0 + 7.3 * i as f64;
            if i % 3 == 0 {
                actor(
                    id,
                    ActorClass::Vehicle,
                    "vehicle.tesla.model3",
                    x0,
                    45.0 + lane,
                    90.0,
                    0.0,
                )
            } else if i % 7 == 1 {
                let v = 1.2;
                jitter(
                    actor(
                        id,
                        ActorClass::Pedestrian,
                        "walker.pedestrian.0001",
                        x0 + v * t,
                        40.0,
                        0.0,
                        v,
                    ),
                    k,
                )
            } else {
                let v = 4.0 + (i % 5) as f64;
                jitter(
                    actor(
                        id,
                        ActorClass::Vehicle,
                        "vehicle.audi.a2",
                        x0 + v * t,
                        52.0 - lane,
                        0.0,
                        v,
                    ),
                    k,
                )
            }
        })
        .collect();
    let start = ((ex - 100.0).max(0.0) as usize).min(h.route.len());
    let end = (start + ROUTE_AHEAD).min(h.route.len());
    let route = h.route[start..end].iter().map(|p| p.location()).collect();
    let light_state = if (k / 100) % 2 == 0 {
        TrafficLightState::Red
    } else {
        TrafficLightState::Green
    };
    DriveFrame {
        snapshot: WorldSnapshot {
            frame: k,
            time_s: t,
            ego,
            actors,
            traffic_lights: vec![TrafficLightSnapshot {
                id: 7,
                pole: Vec3::new(160.0, 60.0, 0.0),
                state: light_state,
                stop_lines: vec![[Vec3::new(158.0, 54.0, 0.0), Vec3::new(158.0, 57.0, 0.0)]],
            }],
            stop_zone: (k % 50 == 7).then(|| StopZone {
                stop_id: 9,
                polygon: vec![
                    Vec3::new(1.0, 2.0, 0.0),
                    Vec3::new(3.0, 2.0, 0.0),
                    Vec3::new(3.0, 4.0, 0.0),
                ],
            }),
            route,
        },
        control: Control {
            steer: 0.01 * (t * 2.0).sin(),
            throttle: 0.5,
            brake: 0.0,
            hand_brake: false,
            reverse: false,
        },
        measurements: Measurements {
            speed_mps: ego_speed,
            speed_limit_kmh: Some(30.0),
            blocked_time_s: 0.0,
            target_point: Some([4.2, 0.1]),
            command: RoadOption::LaneFollow.value(),
        },
        events: if k == 33 {
            vec![Event {
                kind: "collision".into(),
                other_actor_id: Some(101),
                detail: "test".into(),
            }]
        } else {
            Vec::new()
        },
    }
}
