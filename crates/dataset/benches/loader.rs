//! `cargo bench -p priboot-dataset`: loader throughput, augmented 224×224 samples per
//! second, on 1 and 2 worker threads (bar: ≥ 2,000 samples/s per core).
//!
//! Data: four 60 s logs (1,200 frames each, 20 Hz) written to a temporary folder: the ego
//! drives along a Town10HD lane at 8 m/s with `priboot_bev::demo`'s actors (vehicles,
//! emergency vehicles, bikes, motorbikes, pedestrians, cones) kept around it, a red light,
//! the dense route in the header; once with 30 actors (about what the simulator keeps in
//! BEV range) and once with 100 (the BEV bench's scene). Reports wall time and the
//! process's CPU time (user + system, `/proc/self/stat`), since the 2-core VM is shared.
//!
//! Arguments select parts: actor counts (`-- 100`), `rgb` or `masks` (`-- 100 rgb`: the
//! 100-actor RGB rows only); none runs everything.

use priboot_bev::demo;
use priboot_dataset::{BevInput, Dataset, Loader, LoaderConfig, Maps};
use priboot_drivelog::{
    Control, DriveFrame, DriveLogReader, DriveLogWriter, LogHeader, Measurements, RoadOption,
    RoutePoint,
};
use priboot_map::Map;
use priboot_snapshot::{Pose, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

const MAP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/maps/Town10HD.xodr"
);
const FRAMES: usize = 1200;
const LOGS: usize = 4;
const SPEED_MPS: f64 = 8.0;

/// Process CPU seconds (user + system) from /proc/self/stat (fields 14 and 15, in ticks).
fn cpu_s() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // After the ")" the state is field 3, so utime (14) and stime (15) are at 11 and 12.
    (tick(11) + tick(12)) / 100.0
}

/// This thread's CPU seconds (`/proc/thread-self/schedstat`, nanoseconds on a CPU).
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|v| v.parse::<f64>().ok())
        })
        .unwrap_or(0.0)
        / 1e9
}

fn write_logs(map: &Map, dir: &Path, actors: usize) -> Vec<PathBuf> {
    let starts = demo::junction_approaches(map);
    (0..LOGS)
        .map(|i| {
            let start = starts[(3 + 17 * i) % starts.len()];
            let route_pts = demo::follow_lane(
                map,
                &start,
                (FRAMES as f64 * SPEED_MPS / 20.0) as usize + 250,
            );
            let base = demo::scene(map, &start, actors);
            let mut h = LogHeader::new("Town10HD", "bench");
            h.route_id = i.to_string();
            h.route = route_pts
                .iter()
                .map(|p| RoutePoint {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                    option: RoadOption::LaneFollow.value(),
                })
                .collect();
            let path = dir.join(format!("bench_{i}.pdl"));
            let mut w = DriveLogWriter::create(&path, &h).expect("create log");
            let origin = base.ego.pose.location;
            for k in 0..FRAMES {
                // Along the 1 m route points at 0.4 m a frame, interpolated.
                let s = k as f64 * SPEED_MPS / 20.0;
                let (j, t) = (s.floor() as usize, s.fract());
                let (a, b) = (route_pts[j], route_pts[j + 1]);
                let yaw = (b.y - a.y).atan2(b.x - a.x).to_degrees();
                let ego = Pose {
                    location: Vec3::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z),
                    yaw_deg: yaw,
                    pitch_deg: 0.0,
                    roll_deg: 0.0,
                };
                let mut snap = base.clone();
                snap.frame = k as u64;
                snap.time_s = k as f64 / 20.0;
                // The traffic travels with the ego (so the BEV keeps as many actors in view),
                // each actor also moving along its own heading.
                let (dx, dy) = (ego.location.x - origin.x, ego.location.y - origin.y);
                for a in &mut snap.actors {
                    a.pose.location.x += dx + a.velocity.x * snap.time_s * 0.1;
                    a.pose.location.y += dy + a.velocity.y * snap.time_s * 0.1;
                }
                for l in &mut snap.traffic_lights {
                    l.pole.x += dx;
                    l.pole.y += dy;
                    for sl in &mut l.stop_lines {
                        for p in sl.iter_mut() {
                            p.x += dx;
                            p.y += dy;
                        }
                    }
                }
                snap.ego.pose = ego;
                let (sn, cs) = yaw.to_radians().sin_cos();
                snap.ego.velocity = Vec3::new(SPEED_MPS * cs, SPEED_MPS * sn, 0.0);
                let head = j + 1;
                snap.route = route_pts[head..(head + 150).min(route_pts.len())].to_vec();
                let tp = route_pts[(head + 30).min(route_pts.len() - 1)];
                let (tx, ty) = ego.to_local_2d(tp.x, tp.y);
                let frame = DriveFrame {
                    snapshot: snap,
                    control: Control {
                        throttle: 0.5,
                        ..Control::default()
                    },
                    measurements: Measurements {
                        speed_mps: SPEED_MPS,
                        speed_limit_kmh: Some(30.0),
                        blocked_time_s: 0.0,
                        target_point: Some([tx, ty]),
                        command: RoadOption::LaneFollow.value(),
                    },
                    events: Vec::new(),
                };
                w.write(&frame).expect("write frame");
            }
            w.finish().expect("finish log");
            path
        })
        .collect()
}

fn epoch_rate(loader: &Loader, epoch: u64) -> (usize, f64, f64) {
    let (t0, c0) = (Instant::now(), cpu_s());
    let mut n = 0;
    for b in loader.epoch(epoch) {
        let b = b.expect("batch");
        n += b.len;
        // As a training loop would after copying the batch into tensors.
        loader.recycle(b);
    }
    (n, t0.elapsed().as_secs_f64(), cpu_s() - c0)
}

fn main() {
    let map = Arc::new(Map::from_file(MAP).expect("Town10HD"));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("dataset loader bench: {LOGS} logs x {FRAMES} frames (Town10HD), {cores} cores");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let counts: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let counts = if counts.is_empty() {
        vec![30, 100]
    } else {
        counts
    };
    let only_rgb = args.iter().any(|a| a == "rgb");
    let only_masks = args.iter().any(|a| a == "masks");
    for actors in counts {
        let dir = std::env::temp_dir().join(format!(
            "priboot-dataset-bench-{}-{actors}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let files = write_logs(&map, &dir, actors);
        let bytes: u64 = files
            .iter()
            .map(|f| std::fs::metadata(f).map_or(0, |m| m.len()))
            .sum();

        // Reading alone, for the share decoding takes.
        let c0 = thread_cpu_s();
        let mut frames = 0usize;
        for f in DriveLogReader::open(&files[0]).expect("open") {
            std::hint::black_box(f.expect("frame"));
            frames += 1;
        }
        let decode_fps = frames as f64 / (thread_cpu_s() - c0);

        let (t0, c0) = (Instant::now(), cpu_s());
        let ds = Dataset::open(&dir).expect("open dataset");
        let (open_s, open_cpu) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
        let mut maps = Maps::new();
        maps.insert("Town10HD", Arc::clone(&map));
        println!(
            "\n{actors} actors: {} samples, {:.0} B/frame; index at open {:.2} s wall ({:.2} s CPU, {:.0} frames/s of CPU); decode alone {:.0} frames per CPU-second (one thread)",
            ds.len(),
            bytes as f64 / (LOGS * FRAMES) as f64,
            open_s,
            open_cpu,
            (LOGS * FRAMES) as f64 / open_cpu.max(1e-9),
            decode_fps
        );
        // Drawing alone (decoded snapshots, no shift), for the share the BEV takes.
        {
            let loader = Loader::new(&ds, &mut maps, LoaderConfig::validation(64)).expect("loader");
            let snaps: Vec<_> = DriveLogReader::open(&files[0])
                .expect("open")
                .read_all()
                .expect("read");
            let mut rs = loader.renderer();
            let r = rs.renderer("Town10HD").expect("Town10HD's layers");
            let mut buf = vec![0f32; 3 * 224 * 224];
            // One reused (cached) buffer, so in place: the drawing without the batch's
            // cache misses, which the loader's rows include.
            for f in snaps.iter().take(20) {
                r.render_network_input_into(&f.snapshot, &mut buf);
            }
            let c0 = thread_cpu_s();
            for f in &snaps {
                r.render_network_input_into(&f.snapshot, &mut buf);
            }
            println!(
                "  BEV drawing alone (RGB 224, one thread): {:.3} ms CPU/frame; decoding alone: {:.3} ms CPU/frame",
                (thread_cpu_s() - c0) / snaps.len() as f64 * 1e3,
                1e3 / decode_fps
            );
        }
        for (label, input) in [
            ("RGB 3x224x224", BevInput::Rgb),
            ("masks 14x224x224", BevInput::Masks),
        ] {
            for threads in [1usize, 2] {
                if (input == BevInput::Masks && (threads == 2 || only_rgb))
                    || (input == BevInput::Rgb && only_masks)
                {
                    continue;
                }
                let mut cfg = LoaderConfig::new(64);
                cfg.threads = threads;
                cfg.input = input;
                if input == BevInput::Rgb && threads == 1 {
                    // The same without pose shifts: what augmentation costs.
                    let plain = Loader::new(
                        &ds,
                        &mut maps,
                        LoaderConfig {
                            augment: false,
                            ..cfg
                        },
                    )
                    .expect("loader");
                    let _ = epoch_rate(&plain, 0);
                    let (n, _, cpu) = epoch_rate(&plain, 1);
                    println!(
                        "  {label}, not augmented, 1 thread: {:.3} ms CPU/sample ({:.0} per CPU-second)",
                        cpu / n as f64 * 1e3,
                        n as f64 / cpu.max(1e-9)
                    );
                }
                let loader = Loader::new(&ds, &mut maps, cfg).expect("loader");
                let _ = epoch_rate(&loader, 0); // warm-up: page cache, allocator
                let (n, wall, cpu) = epoch_rate(&loader, 1);
                println!(
                    "  {label}, augmented, {threads} thread(s): {:>6.0} samples/s wall, {:>6.0} samples/s per core ({:.0} per CPU-second), {:.3} ms CPU/sample   [bar >= 2,000 samples/s per core]",
                    n as f64 / wall,
                    n as f64 / wall / threads as f64,
                    n as f64 / cpu.max(1e-9),
                    cpu / n as f64 * 1e3,
                );
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
