//! Renders a synthetic scene near a junction of a map, for looking at:
//! `cargo run --release -p priboot-bev --example bev_demo -- MAP.xodr OUT_DIR [faithful|priboot] [skip]`
//! writes full.png, net_direct.png, net_resize.png and prints the direct-vs-resize error.

use priboot_bev::{area_resize, BevConfig, BevRenderer, Preset, NET, RESIZED};
use priboot_map::{LaneType, Map};
use priboot_snapshot::{ActorClass, ActorState, Pose, TrafficLightSnapshot, TrafficLightState, Vec3, WorldSnapshot};

fn actor(id: u64, class: ActorClass, type_id: &str, pose: Pose, ext: (f64, f64), speed: f64) -> ActorState {
    let (s, c) = pose.yaw_deg.to_radians().sin_cos();
    ActorState {
        id,
        class,
        type_id: type_id.into(),
        pose,
        extent: Vec3::new(ext.0, ext.1, 0.8),
        velocity: Vec3::new(c * speed, s * speed, 0.0),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let map = Map::from_file(&args[1]).expect("map");
    let out = std::path::PathBuf::from(&args[2]);
    std::fs::create_dir_all(&out).unwrap();
    let preset = args.get(3).and_then(|p| Preset::parse(p)).unwrap_or(Preset::Faithful);
    let skip: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0);
    let wps = map.generate_waypoints(2.0);
    // Ego: a driving waypoint outside junctions with a junction 12 m ahead.
    let ego_wp = wps
        .iter()
        .filter(|w| !w.is_junction && w.lane_type == LaneType::DRIVING)
        .filter(|w| map.next(w, 12.0).iter().any(|n| n.is_junction))
        .nth(skip)
        .copied()
        .expect("a waypoint before a junction");
    let ego_pose: Pose = ego_wp.transform.into();
    let mut actors = Vec::new();
    let mut id = 1;
    for w in &wps {
        let d = w.location().distance_2d(&ego_wp.location());
        if d < 8.0 || d > 60.0 || (w.s as i64) % 9 != 0 {
            continue;
        }
        let (class, t, ext) = match id % 6 {
            0 => (ActorClass::EmergencyVehicle, "vehicle.ford.ambulance", (3.2, 1.2)),
            1 => (ActorClass::Bicycle, "vehicle.bh.crossbike", (0.8, 0.4)),
            2 => (ActorClass::Motorbike, "vehicle.kawasaki.ninja", (1.0, 0.4)),
            _ => (ActorClass::Vehicle, "vehicle.lincoln.mkz_2020", (2.4, 1.0)),
        };
        actors.push(actor(id, class, t, w.transform.into(), ext, 3.0 + (id % 5) as f64 * 2.0));
        id += 1;
        if id > 14 {
            break;
        }
    }
    // Pedestrians and cones beside the ego's lane.
    for k in 0..3 {
        let (x, y) = ego_pose.to_world_2d(15.0 + 6.0 * k as f64, 6.0);
        actors.push(actor(100 + k, ActorClass::Pedestrian, "walker.pedestrian.0001", Pose::flat(x, y, ego_pose.yaw_deg + 90.0), (0.19, 0.19), 1.4));
        let (x, y) = ego_pose.to_world_2d(-8.0 + 2.0 * k as f64, 2.4);
        actors.push(actor(200 + k, ActorClass::Construction, "static.prop.constructioncone", Pose::flat(x, y, 0.0), (0.2, 0.2), 0.0));
    }
    let route: Vec<Vec3> = {
        let mut pts = vec![Vec3::from(ego_wp.location())];
        let mut w = ego_wp;
        for _ in 0..149 {
            let n = map.next(&w, 1.0);
            let Some(nw) = n.last() else { break };
            w = *nw;
            pts.push(w.location().into());
        }
        pts
    };
    let (lx, ly) = ego_pose.to_world_2d(14.0, 4.0);
    let (sa, sb) = (ego_pose.to_world_2d(12.0, -1.7), ego_pose.to_world_2d(12.0, 1.7));
    let snap = WorldSnapshot {
        frame: 0,
        time_s: 0.0,
        ego: actor(0, ActorClass::Vehicle, "vehicle.lincoln.mkz_2020", ego_pose, (2.45, 1.05), 5.0),
        actors,
        traffic_lights: vec![TrafficLightSnapshot {
            id: 1,
            pole: Vec3::new(lx, ly, ego_pose.location.z),
            state: TrafficLightState::Red,
            stop_lines: vec![[Vec3::new(sa.0, sa.1, 0.0), Vec3::new(sb.0, sb.1, 0.0)]],
        }],
        stop_zone: None,
        route,
    };
    let t = std::time::Instant::now();
    let mut bev = BevRenderer::new(&map, BevConfig::new(preset));
    println!("static layers: {:?} in {:.2?}", bev.static_layers().counts(), t.elapsed());
    println!("ego at {:.1},{:.1},{:.1}", ego_pose.location.x, ego_pose.location.y, ego_pose.yaw_deg);
    let full = bev.render_rgb(&snap);
    full.save_png(&out.join("full.png")).unwrap();
    let direct = bev.render_network_rgb(&snap);
    direct.save_png(&out.join("net_direct.png")).unwrap();
    let small = area_resize(&full, RESIZED, RESIZED);
    let mut crop = priboot_bev::RgbImage::new(NET, NET);
    for y in 0..NET {
        for x in 0..NET {
            let p = small.pixel(y + 16, x + 16);
            crop.data[(y * NET + x) * 3..(y * NET + x) * 3 + 3].copy_from_slice(&p);
        }
    }
    crop.save_png(&out.join("net_resize.png")).unwrap();
    let mad: f64 = direct.data.iter().zip(&crop.data).map(|(a, b)| (*a as f64 - *b as f64).abs()).sum::<f64>() / direct.data.len() as f64;
    let a = bev.render_network_input(&snap);
    let b = bev.render_network_input_via_resize(&snap);
    let mad_n: f64 = a.iter().zip(&b).map(|(x, y)| (x - y).abs() as f64).sum::<f64>() / a.len() as f64;
    println!("direct vs resize: mean abs diff {mad:.3} (0-255 RGB), {mad_n:.4} (normalised)");
}
