//! Throughput of the world step and parallel scaling of route evaluation.
//!
//! `cargo bench -p priboot-sim` prints:
//! - steps/s of Town04 with the ego + 60 vehicles + 40 pedestrians, one thread, no BEV
//!   (the bar: >= 10,000 steps/s);
//! - wall time of 4 Town01 route runs with 1 and with 2 worker threads, and the ratio
//!   (the bar: >= 1.8x on 2 cores).
use priboot_routes::read_route_file;
use priboot_sim::follow::{lane_follow, RouteFollowAgent};
use priboot_sim::{evaluate, Agent, EvalOptions, MapContext, RunConfig, World, WorldConfig};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn main() {
    let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town04.xodr")).expect("Town04");
    let ctx = Arc::new(MapContext::new(Arc::new(map)));
    // Spawn the ego on the lane slot nearest a sidewalk, so that pedestrians are around it.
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
    for (label, radius) in [
        ("traffic over the whole town", None),
        ("traffic kept within 200 m of the ego", Some(200.0)),
    ] {
        let cfg = WorldConfig {
            seed: 1,
            vehicles: 60,
            walkers: 40,
            radius_m: radius,
            ..WorldConfig::default()
        };
        let mut w = World::new(Arc::clone(&ctx), cfg, spawn);
        for _ in 0..2_000 {
            let c = lane_follow(&w, 8.0);
            w.step(c);
        }
        let n = 100_000u64;
        let t0 = Instant::now();
        for _ in 0..n {
            let c = lane_follow(&w, 8.0);
            w.step(c);
        }
        let s = t0.elapsed().as_secs_f64();
        println!(
            "world_step Town04, ego + {} vehicles + {} pedestrians ({label}): {n} steps in {s:.2} s = {:.0} steps/s ({:.0}x real time)",
            w.vehicles().len(),
            w.walkers().len(),
            n as f64 / s,
            n as f64 / s * priboot_sim::DT_S
        );
    }

    // Parallel scaling: the same 4 routes with 1 and 2 jobs.
    let file =
        read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml"))).expect("routes");
    let ids: Vec<String> = file
        .routes
        .iter()
        .filter(|r| r.town == "Town01")
        .map(|r| r.id.clone())
        .collect();
    let factory = || -> Box<dyn Agent> { Box::new(RouteFollowAgent) };
    let out = std::env::temp_dir().join(format!("priboot-sim-bench-{}.json", std::process::id()));
    let mut times = Vec::new();
    for jobs in [1usize, 2] {
        let opts = EvalOptions {
            maps_dir: PathBuf::from(format!("{DATA}/maps")),
            jobs,
            repetitions: 2,
            subset: Some(ids.clone()),
            skip_missing_maps: false,
            seed: 0,
            run: RunConfig {
                world: WorldConfig {
                    vehicles: 60,
                    walkers: 40,
                    ..WorldConfig::default()
                },
                ..RunConfig::default()
            },
            output: out.clone(),
            resume: false,
            replay_dir: None,
            replay_gif: false,
        };
        // Route driving only: map loading and planning happen once before the clock starts
        // (evaluate does both inside, so time a warm second call).
        evaluate(&file, &opts, &factory, |_, _, _| {}).expect("eval");
        let t0 = Instant::now();
        let o = evaluate(&file, &opts, &factory, |_, _, _| {}).expect("eval");
        let s = t0.elapsed().as_secs_f64();
        let game: f64 = o
            .results
            .checkpoint
            .records
            .iter()
            .map(|r| r.meta.duration_game)
            .sum();
        println!(
            "eval {} Town01 route runs, jobs={jobs}: {s:.2} s wall ({game:.0} s of game time)",
            o.results.checkpoint.records.len()
        );
        times.push(s);
    }
    println!("parallel scaling on 2 jobs: {:.2}x", times[0] / times[1]);
    let _ = std::fs::remove_file(out);
}
