//! The four real CARLA recordings (scenario_runner's metric examples, Town01) read fully, with
//! the frame counts, durations, hero and actors they hold. Files are read in place from the
//! shared data folder, never copied.

use priboot_carla_log::*;
use std::io::BufReader;
use std::path::PathBuf;

fn log_path(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/carla_logs"
    ))
    .join(name)
}

struct Expect {
    file: &'static str,
    frames: u64,
    duration_s: f64,
    hero_id: u32,
    hero_blueprint: &'static str,
    version: &'static str,
}

const EXPECTED: [Expect; 4] = [
    Expect {
        file: "DistanceBetweenVehicles_0.9.10.log",
        frames: 1232,
        duration_s: 41.737,
        hero_id: 269,
        hero_blueprint: "vehicle.lincoln.mkz2017",
        version: "0.9.10",
    },
    Expect {
        file: "DistanceBetweenVehicles_0.9.13.log",
        frames: 847,
        duration_s: 24.724,
        hero_id: 174,
        hero_blueprint: "vehicle.lincoln.mkz_2017",
        version: "0.9.11–0.9.14",
    },
    Expect {
        file: "DistanceToLaneCenter_0.9.10.log",
        frames: 461,
        duration_s: 15.881,
        hero_id: 259,
        hero_blueprint: "vehicle.lincoln.mkz2017",
        version: "0.9.10",
    },
    Expect {
        file: "DistanceToLaneCenter_0.9.13.log",
        frames: 432,
        duration_s: 12.528,
        hero_id: 234,
        hero_blueprint: "vehicle.lincoln.mkz_2017",
        version: "0.9.11–0.9.14",
    },
];

#[test]
fn every_real_log_reads_fully() {
    for e in &EXPECTED {
        let path = log_path(e.file);
        let len = std::fs::metadata(&path).unwrap().len();
        let (s, damage) = LogSummary::read_file(&path, false, |_| {}).unwrap();
        assert!(damage.is_none());
        assert_eq!(s.bytes, len, "{}: every byte belongs to a frame", e.file);
        assert_eq!(s.header.format_version, 1);
        assert_eq!(s.header.map, "Town01");
        assert_eq!(s.frames, e.frames, "{}", e.file);
        assert_eq!(s.first_frame_id, Some(1));
        assert_eq!(s.last_frame_id, Some(e.frames));
        assert!(
            (s.duration_s - e.duration_s).abs() < 1e-3,
            "{}: {}",
            e.file,
            s.duration_s
        );
        assert!(s.additional_data);
        assert_eq!(s.skipped_packets, 0, "{}: all packets decoded", e.file);
        assert_eq!(s.version().range(), e.version, "{}", e.file);
        let hero = s.hero().expect("hero");
        assert_eq!(
            (hero.id, hero.blueprint.as_str()),
            (e.hero_id, e.hero_blueprint)
        );
        assert_eq!(hero.kind, ActorKind::Vehicle);
        assert!(s.collisions.is_empty());
        // The recording date is the recording's (September 2020 / November 2021).
        let date = format_utc(s.header.date_unix_s);
        let year = if e.file.contains("0.9.10") {
            "2020-09"
        } else {
            "2021-11"
        };
        assert!(date.starts_with(year), "{}: {date}", e.file);
    }
}

#[test]
fn streaming_from_unknown_length_matches_file_reader() {
    let path = log_path(EXPECTED[2].file);
    let bytes = std::fs::read(&path).unwrap();
    let from_file: Vec<Frame> = LogReader::open(&path)
        .unwrap()
        .frames()
        .map(Result::unwrap)
        .collect();
    // A tiny buffer exercises reads that straddle buffer refills.
    let stream = BufReader::with_capacity(7, bytes.as_slice());
    let from_stream: Vec<Frame> = LogReader::new(stream)
        .unwrap()
        .frames()
        .map(Result::unwrap)
        .collect();
    assert_eq!(from_file.len(), 461);
    assert_eq!(from_file, from_stream);
}

#[test]
fn both_vehicles_present_through_the_0913_distance_between_vehicles_log() {
    let mut reader = LogReader::open(log_path(EXPECTED[1].file)).unwrap();
    let mut world = WorldState::new();
    let mut frame = Frame::default();
    let mut frames = Vec::new();
    while reader.read_frame(&mut frame).unwrap() {
        world.apply(&frame);
        let vehicles: Vec<&ActorState> = world
            .actors()
            .filter(|a| a.kind == ActorKind::Vehicle)
            .collect();
        frames.push((
            frame.id,
            frame.elapsed_s,
            vehicles
                .iter()
                .map(|v| (v.id, v.pose_frame))
                .collect::<Vec<_>>(),
        ));
    }
    assert_eq!(frames.len(), 847);
    let last_s = frames.last().unwrap().1;
    for (id, t, vehicles) in &frames {
        // Scenario cleanup deletes the actors in the last 0.2 s (nissan at frame 842, hero at
        // the final frame 847); until then both are alive with a pose from this very frame.
        if last_s - t > 0.2 {
            assert_eq!(vehicles.len(), 2, "frame {id}");
            assert!(
                vehicles.iter().all(|(_, pose_frame)| pose_frame == id),
                "frame {id}"
            );
        }
    }
    let vehicle_ids: Vec<u32> = frames[0].2.iter().map(|v| v.0).collect();
    assert_eq!(vehicle_ids, vec![174, 175]);
    let first_gone = frames.iter().position(|f| f.2.len() < 2).unwrap();
    assert_eq!(frames[first_gone].0, 842);
}

#[test]
fn poses_are_metres_and_velocities_plausible() {
    let mut reader = LogReader::open(log_path(EXPECTED[1].file)).unwrap();
    let mut world = WorldState::new();
    let mut frame = Frame::default();
    let mut max_speed = 0f32;
    let mut hero_bbox = None;
    while reader.read_frame(&mut frame).unwrap() {
        world.apply(&frame);
        if let Some(h) = world.hero() {
            // Town01 spans roughly 0..400 m in x and y.
            assert!(
                (-10.0..420.0).contains(&h.location_m.x),
                "{:?}",
                h.location_m
            );
            assert!(
                (-10.0..350.0).contains(&h.location_m.y),
                "{:?}",
                h.location_m
            );
            assert!(h.location_m.z.abs() < 5.0);
            max_speed = max_speed.max(h.speed_mps().unwrap_or(0.0));
            hero_bbox = h.bounding_box.or(hero_bbox);
        }
    }
    assert!(max_speed > 5.0 && max_speed < 30.0, "{max_speed}");
    // A Lincoln MKZ is about 4.9 m x 2.1 m: half extents ~2.4 x 1.0 m.
    let b = hero_bbox.expect("hero bounding box");
    assert!((2.2..2.7).contains(&b.extent_m.x), "{:?}", b.extent_m);
    assert!((0.8..1.2).contains(&b.extent_m.y), "{:?}", b.extent_m);
}

#[test]
fn hero_attributes_and_traffic_lights() {
    let mut reader = LogReader::open(log_path(EXPECTED[0].file)).unwrap();
    let mut frame = Frame::default();
    assert!(reader.read_frame(&mut frame).unwrap());
    let hero = frame
        .actors_added
        .iter()
        .find(|a| a.attribute("role_name") == Some("hero"))
        .unwrap();
    assert_eq!(hero.actor_id, 269);
    assert!(!frame.traffic_lights.is_empty());
    assert!(frame
        .traffic_lights
        .iter()
        .all(|t| !matches!(t.color, LightColor::Unknown(_))));
    assert_eq!(frame.physics_controls.len(), 2);
    assert!(frame
        .physics_controls
        .iter()
        .all(|p| p.wheels == 4 && p.wheel_record_bytes == 36));
    assert!(frame.positions.iter().any(|p| p.actor_id == 269));
    let kinds: std::collections::BTreeSet<ActorKind> =
        frame.actors_added.iter().map(|a| a.kind).collect();
    assert!(kinds.contains(&ActorKind::TrafficLight) && kinds.contains(&ActorKind::Other));
}
