//! Throughput of the world step and parallel scaling of route evaluation.
//!
//! `cargo bench -p priboot-sim` prints:
//! - steps/s of Town04 with the ego + 60 vehicles + 40 pedestrians, one thread, no BEV
//!   (the bar: >= 10,000 steps/s);
//! - wall time of 16 Town01 route runs with 1 and with 2 worker threads, and the ratio
//!   (the bar: >= 1.8x on 2 cores; meaningful only on a quiet machine).
use priboot_routes::{read_route_file, RoutePlanner};
use priboot_sim::follow::{lane_follow, RouteFollowAgent};
use priboot_sim::{run_route, MapContext, RunConfig, World, WorldConfig};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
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

    // Parallel scaling: the same 16 route runs (Town01's 4 Bench2Drive routes x 4 seeds)
    // on 1 and on 2 worker threads, map and plans prepared beforehand (what `priboot eval
    // --jobs` parallelises: whole routes, one world and one agent per thread).
    let file =
        read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml"))).expect("routes");
    let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("Town01");
    let ctx = Arc::new(MapContext::new(Arc::new(map)));
    let planner = RoutePlanner::new(&*ctx.map);
    let plans: Vec<_> = file
        .routes
        .iter()
        .filter(|r| r.town == "Town01")
        .map(|r| planner.plan(&r.keypoints).expect("plan"))
        .collect();
    let runs: Vec<(usize, u64)> = (0..16).map(|k| (k % plans.len(), k as u64)).collect();
    let mut times = Vec::new();
    for jobs in [1usize, 2] {
        let next = AtomicUsize::new(0);
        let t0 = Instant::now();
        let game: f64 = std::thread::scope(|sc| {
            let hs: Vec<_> = (0..jobs)
                .map(|_| {
                    sc.spawn(|| {
                        let mut agent = RouteFollowAgent;
                        let mut game = 0.0;
                        loop {
                            let k = next.fetch_add(1, Ordering::Relaxed);
                            let Some(&(route, seed)) = runs.get(k) else {
                                break;
                            };
                            let mut cfg = RunConfig {
                                world: WorldConfig {
                                    vehicles: 60,
                                    walkers: 40,
                                    ..WorldConfig::default()
                                },
                                ..RunConfig::default()
                            };
                            cfg.world.seed = seed;
                            let r = run_route(
                                &ctx,
                                &plans[route],
                                "RouteScenario_0_rep0",
                                0,
                                &mut agent,
                                &cfg,
                            )
                            .expect("run");
                            game += r.record.meta.duration_game;
                        }
                        game
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().expect("worker")).sum()
        });
        let s = t0.elapsed().as_secs_f64();
        println!("{} Town01 route runs (ego + 60 vehicles + 40 pedestrians), {jobs} thread(s): {s:.2} s wall, {game:.0} s of game time", runs.len());
        times.push(s);
    }
    println!("parallel scaling on 2 threads: {:.2}x", times[0] / times[1]);
}
