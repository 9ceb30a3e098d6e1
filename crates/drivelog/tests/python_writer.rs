//! The documented Python example (scripts/drivelog_write_example.py, msgpack + zstandard)
//! writes a log this crate reads. The venv comes from scripts/setup_drivelog_venv.sh.

use priboot_drivelog::{DriveLogReader, RoadOption};
use priboot_snapshot::{ActorClass, TrafficLightState};
use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn python() -> String {
    let out = Command::new("bash")
        .arg(format!("{ROOT}/scripts/setup_drivelog_venv.sh"))
        .output()
        .expect("bash runs");
    assert!(
        out.status.success(),
        "setup_drivelog_venv.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap().trim().to_string()
}

#[test]
fn python_example_writes_a_log_rust_reads() {
    let py = python();
    let dir = std::env::temp_dir().join(format!("priboot-drivelog-py-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("example.pdl");
    let out = Command::new(&py)
        .arg(format!("{ROOT}/scripts/drivelog_write_example.py"))
        .arg(&path)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut r = DriveLogReader::open(&path).unwrap();
    let h = r.header().clone();
    assert_eq!(
        (h.town.as_str(), h.source.as_str(), h.fps),
        ("Town01", "carla-python", 20.0)
    );
    assert_eq!(h.route.len(), 200);
    let frames = r.read_all().unwrap();
    assert_eq!(frames.len(), 60);
    let f = &frames[40];
    assert_eq!(f.snapshot.frame, 40);
    assert!((f.snapshot.time_s - 2.0).abs() < 1e-12);
    assert!((f.snapshot.ego.pose.location.x - 110.0).abs() < 1e-9);
    assert_eq!(f.snapshot.actors.len(), 2);
    assert_eq!(f.snapshot.actors[1].class, ActorClass::Pedestrian);
    assert_eq!(f.snapshot.traffic_lights[0].state, TrafficLightState::Green);
    assert_eq!(
        frames[0].snapshot.traffic_lights[0].state,
        TrafficLightState::Red
    );
    // The route ahead is rebuilt from the header: 50 points from the ego's metre.
    assert_eq!(f.snapshot.route.len(), 50);
    assert_eq!(f.snapshot.route[0].x, 110.0);
    assert_eq!(f.measurements.command, RoadOption::LaneFollow.value());
    assert_eq!(f.control.throttle, 0.4);
    std::fs::remove_dir_all(Path::new(&dir)).ok();
}
