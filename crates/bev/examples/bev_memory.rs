//! Peak memory while rendering 10,000 frames along routes of the generated 10 km town:
//! `cargo run --release -p priboot-bev --example bev_memory [-- SIZE_M FRAMES]`
//!
//! Ten seeded lane-following drives (random successor at forks, 0.5 m per frame, i.e.
//! 10 m/s at 20 Hz), each frame rendered as the full RGB and the network input, with a
//! 150-point route ahead. Prints VmHWM (peak RSS) from /proc/self/status after each phase.

use priboot_bev::{
    BevConfig, BevRenderer, Preset, RgbImage, StaticLayers, FULL_COLS, FULL_ROWS, NET,
};
use priboot_map::{LaneType, Map, Waypoint};
use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3, WorldSnapshot};
use rand::{Rng, SeedableRng};
use std::sync::Arc;

fn vm_hwm_mb() -> f64 {
    status_mb("VmHWM:")
}

/// A memory line of /proc/self/status, in MB.
fn status_mb(key: &str) -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let size_m: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000.0);
    let frames: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let t = std::time::Instant::now();
    let map = {
        let text = priboot_towngen::generate_town(&priboot_towngen::TownSpec::new(size_m, 1))
            .expect("town");
        println!(
            "town {size_m} m: {:.1} MB of OpenDRIVE text",
            text.len() as f64 / 1e6
        );
        Map::from_xodr_str("town", &text).expect("map")
    };
    println!(
        "map: {} lanes, built in {:.1?}; VmRSS {:.0} MB, VmHWM {:.0} MB",
        map.lanes().len(),
        t.elapsed(),
        status_mb("VmRSS:"),
        vm_hwm_mb()
    );
    let t = std::time::Instant::now();
    let statics = Arc::new(StaticLayers::build(&map));
    let (road, marks, verts) = statics.counts();
    println!(
        "static layers: {road} road + {marks} marking polygons, {verts} vertices, ~{:.0} MB heap, built in {:.1?}; VmRSS {:.0} MB, VmHWM {:.0} MB",
        statics.heap_bytes() as f64 / 1e6,
        t.elapsed(),
        status_mb("VmRSS:"),
        vm_hwm_mb()
    );
    let mut bev = BevRenderer::with_static_layers(statics, BevConfig::new(Preset::Faithful));
    let starts: Vec<Waypoint> = map
        .generate_waypoints(50.0)
        .into_iter()
        .filter(|w| w.lane_type == LaneType::DRIVING && !w.is_junction)
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    // Reset the peak to the current RSS (Linux: "5" to clear_refs), so the peak below is
    // the rendering phase's: the map loader's transient parse buffers are not ours.
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    println!(
        "before rendering: VmRSS {:.0} MB; peak reset: {reset}, VmHWM now {:.0} MB",
        status_mb("VmRSS:"),
        vm_hwm_mb()
    );
    let mut img = RgbImage::new(FULL_COLS, FULL_ROWS);
    let mut x = vec![0f32; 3 * NET * NET];
    let drives = 10;
    let per_drive = frames / drives;
    let t = std::time::Instant::now();
    let mut rendered = 0;
    let mut checksum = 0f64;
    for _ in 0..drives {
        let mut w = starts[rng.gen_range(0..starts.len())];
        // The drive: points every 0.5 m, 150 m of route beyond the last frame.
        let mut path = vec![w];
        while path.len() < per_drive + 300 {
            let next = map.next(&w, 0.5);
            if next.is_empty() {
                break;
            }
            w = next[rng.gen_range(0..next.len())];
            path.push(w);
        }
        for k in 0..per_drive.min(path.len().saturating_sub(1)) {
            let p = path[k].transform;
            let route: Vec<Vec3> = path[k..]
                .iter()
                .step_by(2)
                .take(150)
                .map(|w| w.location().into())
                .collect();
            let snap = WorldSnapshot {
                frame: rendered as u64,
                time_s: rendered as f64 * 0.05,
                ego: ActorState {
                    id: 0,
                    class: ActorClass::Vehicle,
                    type_id: "vehicle.lincoln.mkz_2020".into(),
                    pose: Pose::from(p),
                    extent: Vec3::new(2.44, 1.06, 0.76),
                    velocity: Vec3::new(
                        10.0 * p.rotation.yaw.to_radians().cos(),
                        10.0 * p.rotation.yaw.to_radians().sin(),
                        0.0,
                    ),
                },
                actors: Vec::new(),
                traffic_lights: Vec::new(),
                stop_zone: None,
                route,
            };
            bev.render_rgb_into(&snap, &mut img);
            bev.render_network_input_into(&snap, &mut x);
            checksum += img.data[700 * FULL_COLS * 3] as f64 + x[0] as f64;
            rendered += 1;
        }
    }
    println!(
        "rendered {rendered} frames (full RGB + network input) in {:.1?} ({checksum:.0}); peak RSS while rendering (VmHWM) {:.0} MB, VmRSS {:.0} MB",
        t.elapsed(),
        vm_hwm_mb(),
        status_mb("VmRSS:")
    );
}
