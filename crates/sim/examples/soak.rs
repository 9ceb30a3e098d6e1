//! Memory soak: 1,000,000 world steps on Town04 (ego + 60 vehicles + 40 pedestrians, traffic
//! kept around the ego, snapshots taken every step), RSS printed at start and end.
//! `cargo run --release -p priboot-sim --example soak [-- STEPS]`
use priboot_sim::follow::lane_follow;
use priboot_sim::{MapContext, World, WorldConfig};
use std::sync::Arc;

fn rss_kib() -> u64 {
    // Linux: resident pages in /proc/self/statm (second field), 4 KiB pages.
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .nth(1)
                .and_then(|v| v.parse::<u64>().ok())
        })
        .map(|pages| pages * 4)
        .unwrap_or(0)
}

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town04.xodr"
    );
    let map = priboot_map::Map::from_file(path).expect("Town04");
    let ctx = Arc::new(MapContext::new(Arc::new(map)));
    let walk = ctx.sidewalk_slots.slots[ctx.sidewalk_slots.slots.len() / 2];
    let &(p, d, _, _) = ctx
        .vehicle_slots
        .iter()
        .min_by(|a, b| {
            (a.2 - walk.2)
                .hypot(a.3 - walk.3)
                .total_cmp(&(b.2 - walk.2).hypot(b.3 - walk.3))
        })
        .expect("slots");
    let (pt, yaw, _) = ctx.graph.path(p).pose_at(d, 0);
    let spawn = priboot_map::Transform {
        location: priboot_map::Location::new(pt[0], pt[1], pt[2]),
        rotation: priboot_map::Rotation {
            pitch: 0.0,
            yaw,
            roll: 0.0,
        },
    };
    let cfg = WorldConfig {
        seed: 3,
        vehicles: 60,
        walkers: 40,
        ..WorldConfig::default()
    };
    let mut w = World::new(ctx, cfg, spawn);
    let mut snap = w.snapshot();
    // Warm-up: let caches (junction conflicts, snapshot buffers) fill before the baseline.
    for _ in 0..20_000 {
        let c = lane_follow(&w, 8.0);
        w.step(c);
        w.snapshot_into(&mut snap);
    }
    let start = rss_kib();
    println!("start: RSS {start} KiB after 20000 warm-up steps");
    let t0 = std::time::Instant::now();
    let mut collisions = 0usize;
    let slots = w.context().vehicle_slots.clone();
    let mut stuck = 0u32;
    let mut teleports = 0usize;
    for i in 1..=steps {
        let c = lane_follow(&w, 8.0);
        let hit = !w.step(c).collisions.is_empty();
        collisions += hit as usize;
        // The simple follower cuts corners and can pin itself against a pole: after 5 s
        // stuck, put the ego on another lane slot (the soak is about memory, not driving).
        stuck = if w.ego().speed_mps.abs() < 0.1 {
            stuck + 1
        } else {
            0
        };
        if stuck > 100 || w.ego_lane().is_none() {
            let (p, d, _, _) = slots[(i as usize * 7919) % slots.len()];
            let (pt, yaw, _) = w.graph().path(p).pose_at(d, 0);
            w.set_ego_pose(pt[0], pt[1], pt[2], yaw);
            stuck = 0;
            teleports += 1;
        }
        w.snapshot_into(&mut snap);
        if i % 250_000 == 0 {
            println!(
                "step {i}: RSS {} KiB, {} actors",
                rss_kib(),
                snap.actors.len()
            );
        }
    }
    let end = rss_kib();
    println!(
        "end: RSS {end} KiB after {steps} steps in {:.1} s ({:.0} steps/s incl. snapshots); growth {:+.2} %; ticks with ego collisions {collisions}, ego re-placements {teleports}",
        t0.elapsed().as_secs_f64(),
        steps as f64 / t0.elapsed().as_secs_f64(),
        (end as f64 - start as f64) / start as f64 * 100.0
    );
}
