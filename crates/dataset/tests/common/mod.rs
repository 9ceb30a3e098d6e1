//! Small synthetic driving logs for the tests: the ego drives a circle of radius 60 m at
//! 8 m/s (20 Hz) on Town01's ground, its route the same circle at 1 m spacing, with the
//! target point 30 route points ahead, as the simulator logs them.
#![allow(dead_code)]

use priboot_drivelog::{
    synth, Control, DriveFrame, DriveLogWriter, LogHeader, Measurements, RoadOption, RoutePoint,
};
use priboot_snapshot::{Pose, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub const TOWN01: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/maps/Town01.xodr"
);
pub const RADIUS_M: f64 = 60.0;
pub const SPEED_MPS: f64 = 8.0;
pub const CENTER: (f64, f64) = (200.0, 130.0);
const ROUTE_AHEAD: usize = 50;

pub fn map() -> Arc<priboot_map::Map> {
    static MAP: std::sync::OnceLock<Arc<priboot_map::Map>> = std::sync::OnceLock::new();
    Arc::clone(MAP.get_or_init(|| Arc::new(priboot_map::Map::from_file(TOWN01).expect("Town01"))))
}

pub fn maps() -> priboot_dataset::Maps {
    let mut m = priboot_dataset::Maps::new();
    m.insert("Town01", map());
    m
}

/// The point `s` metres along the circle from angle `phase` (radians), and its yaw.
pub fn on_circle(phase: f64, s: f64) -> (f64, f64, f64) {
    let phi = phase + s / RADIUS_M;
    (
        CENTER.0 + RADIUS_M * phi.cos(),
        CENTER.1 + RADIUS_M * phi.sin(),
        phi.to_degrees() + 90.0,
    )
}

pub fn header(route_id: &str, frames: usize, phase: f64) -> LogHeader {
    let mut h = LogHeader::new("Town01", "test");
    h.route_id = route_id.into();
    h.agent = "circle".into();
    let len = (frames as f64 * SPEED_MPS / 20.0) as usize + ROUTE_AHEAD + 40;
    h.route = (0..len)
        .map(|i| {
            let (x, y, _) = on_circle(phase, i as f64);
            RoutePoint {
                x,
                y,
                z: 0.0,
                option: if i % 40 < 20 {
                    RoadOption::LaneFollow.value()
                } else {
                    RoadOption::Right.value()
                },
            }
        })
        .collect();
    h.extra.insert(
        "scenarios".into(),
        serde_json::json!(["ConstructionObstacle"]),
    );
    h
}

pub fn frame(h: &LogHeader, k: usize, phase: f64) -> DriveFrame {
    let mut f = synth::frame(h, k as u64, 6);
    let s = k as f64 * SPEED_MPS / 20.0;
    let (x, y, yaw) = on_circle(phase, s);
    f.snapshot.ego.pose = Pose::flat(x, y, yaw);
    let (sn, cs) = yaw.to_radians().sin_cos();
    f.snapshot.ego.velocity = Vec3::new(SPEED_MPS * cs, SPEED_MPS * sn, 0.0);
    // Actors next to the ego so the BEV has something to draw.
    for (i, a) in f.snapshot.actors.iter_mut().enumerate() {
        let (ax, ay, ayaw) = on_circle(phase, s + 8.0 + 9.0 * i as f64);
        a.pose = Pose::flat(ax, ay, ayaw);
    }
    let head = s.floor() as usize + 1;
    let end = (head + ROUTE_AHEAD).min(h.route.len());
    f.snapshot.route = h.route[head..end].iter().map(|p| p.location()).collect();
    let tp = &h.route[(head + 30).min(h.route.len() - 1)];
    let (tx, ty) = f.snapshot.ego.pose.to_local_2d(tp.x, tp.y);
    f.measurements = Measurements {
        speed_mps: SPEED_MPS,
        speed_limit_kmh: Some(30.0),
        blocked_time_s: 0.0,
        target_point: Some([tx, ty]),
        command: h.route[head].option,
    };
    f.control = Control {
        steer: 0.1,
        throttle: 0.4,
        ..Control::default()
    };
    f
}

/// Writes a log of `frames` frames and returns its path.
pub fn write_log(dir: &Path, route_id: &str, frames: usize, phase: f64) -> PathBuf {
    let h = header(route_id, frames, phase);
    let path = dir.join(format!("route_{route_id}.pdl"));
    let mut w = DriveLogWriter::create(&path, &h).expect("create");
    for k in 0..frames {
        w.write(&frame(&h, k, phase)).expect("write");
    }
    w.finish().expect("finish");
    path
}

/// A fresh, empty folder under the target dir's temp space.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "priboot-dataset-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}
