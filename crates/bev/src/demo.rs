//! Synthetic scenes for looking at the BEV and for benchmarks: actors of every class placed
//! on the lanes around an ego waypoint, a route along the ego's lane, a red light ahead.
//! Deterministic: the same map and arguments give the same snapshot.

use priboot_map::{LaneType, Map, Waypoint};
use priboot_snapshot::{
    ActorClass, ActorState, Pose, TrafficLightSnapshot, TrafficLightState, Vec3, WorldSnapshot,
};

fn actor(
    id: u64,
    class: ActorClass,
    type_id: &str,
    pose: Pose,
    half: (f64, f64),
    speed_mps: f64,
) -> ActorState {
    let (s, c) = pose.yaw_deg.to_radians().sin_cos();
    ActorState {
        id,
        class,
        type_id: type_id.into(),
        pose,
        extent: Vec3::new(half.0, half.1, 0.8),
        velocity: Vec3::new(c * speed_mps, s * speed_mps, 0.0),
    }
}

/// The dense route from `start` along its lane (first successor at forks), every 1 m.
pub fn follow_lane(map: &Map, start: &Waypoint, points: usize) -> Vec<Vec3> {
    let mut out = vec![Vec3::from(start.location())];
    let mut w = *start;
    while out.len() < points {
        let Some(n) = map.next(&w, 1.0).first().copied() else {
            break;
        };
        w = n;
        out.push(w.location().into());
    }
    out
}

/// Driving waypoints (every 2 m) before a junction: good ego poses for a demo.
pub fn junction_approaches(map: &Map) -> Vec<Waypoint> {
    map.generate_waypoints(2.0)
        .into_iter()
        .filter(|w| !w.is_junction && w.lane_type == LaneType::DRIVING)
        .filter(|w| map.next(w, 12.0).iter().any(|n| n.is_junction))
        .collect()
}

/// A snapshot around `ego` with up to `n_actors` actors within 60 m (vehicles, emergency
/// vehicles, bikes, motorbikes on lanes; pedestrians and cones beside the ego's lane).
pub fn scene(map: &Map, ego: &Waypoint, n_actors: usize) -> WorldSnapshot {
    let ego_pose: Pose = ego.transform.into();
    let mut actors = Vec::new();
    let mut id = 1u64;
    let peds = n_actors / 10;
    let cones = n_actors / 10;
    let lane_actors = n_actors - peds - cones;
    let mut candidates: Vec<Waypoint> = map
        .generate_waypoints(7.0)
        .into_iter()
        .filter(|w| {
            let d = w.location().distance_2d(&ego.location());
            d > 7.0 && d < 60.0
        })
        .collect();
    candidates.sort_by(|a, b| {
        let da = a.location().distance_2d(&ego.location());
        let db = b.location().distance_2d(&ego.location());
        da.total_cmp(&db)
    });
    for w in candidates.iter().take(lane_actors) {
        let (class, t, half) = match id % 8 {
            0 => (
                ActorClass::EmergencyVehicle,
                "vehicle.ford.ambulance",
                (3.2, 1.2),
            ),
            1 => (ActorClass::Bicycle, "vehicle.bh.crossbike", (0.8, 0.4)),
            2 => (ActorClass::Motorbike, "vehicle.kawasaki.ninja", (1.0, 0.4)),
            _ => (ActorClass::Vehicle, "vehicle.lincoln.mkz_2020", (2.4, 1.0)),
        };
        actors.push(actor(
            id,
            class,
            t,
            w.transform.into(),
            half,
            2.0 + (id % 7) as f64 * 2.0,
        ));
        id += 1;
    }
    for k in 0..peds {
        let (x, y) =
            ego_pose.to_world_2d(-20.0 + 5.0 * k as f64, if k % 2 == 0 { 6.0 } else { -9.0 });
        actors.push(actor(
            id,
            ActorClass::Pedestrian,
            "walker.pedestrian.0001",
            Pose::flat(x, y, ego_pose.yaw_deg + 90.0),
            (0.19, 0.19),
            1.4,
        ));
        id += 1;
    }
    for k in 0..cones {
        let (x, y) = ego_pose.to_world_2d(-10.0 + 2.0 * k as f64, 2.6);
        actors.push(actor(
            id,
            ActorClass::Construction,
            "static.prop.constructioncone",
            Pose::flat(x, y, 0.0),
            (0.2, 0.2),
            0.0,
        ));
        id += 1;
    }
    let (lx, ly) = ego_pose.to_world_2d(14.0, 4.0);
    let (sa, sb) = (
        ego_pose.to_world_2d(12.0, -1.7),
        ego_pose.to_world_2d(12.0, 1.7),
    );
    let z = ego_pose.location.z;
    WorldSnapshot {
        frame: 0,
        time_s: 0.0,
        ego: actor(
            0,
            ActorClass::Vehicle,
            "vehicle.lincoln.mkz_2020",
            ego_pose,
            (2.45, 1.05),
            5.0,
        ),
        actors,
        traffic_lights: vec![TrafficLightSnapshot {
            id: 1,
            pole: Vec3::new(lx, ly, z),
            state: TrafficLightState::Red,
            stop_lines: vec![[Vec3::new(sa.0, sa.1, z), Vec3::new(sb.0, sb.1, z)]],
        }],
        stop_zone: None,
        route: follow_lane(map, ego, 150),
    }
}
