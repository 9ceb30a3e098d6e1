//! `cargo bench -p priboot-criteria`: cost of `RouteCriteria::tick` on a real town.
//!
//! Town01, a 2 km dense route (1 m spacing, through junctions) from road 8; every traffic
//! light of the town listed each tick (states alternate red/green by id, so the red-light
//! logic runs), 40 background-vehicle speeds, one collision every 10 s. Ego poses are
//! precomputed so only the referee is timed. Two drives: on the lane centre at 8 m/s, and
//! the same 12 m beside the route (outside every lane: the nearest-lane search widens).

use priboot_criteria::*;
use priboot_map::{Location, Map, Rotation, Transform};
use std::time::Instant;

fn route(map: &Map, len: usize) -> Vec<Transform> {
    let mut wp = map.waypoint_xodr(8, -1, 5.0).expect("Town01 road 8");
    let mut out = vec![wp.transform];
    for _ in 0..len {
        match map.next(&wp, 1.0).into_iter().next() {
            Some(n) => {
                wp = n;
                out.push(n.transform);
            }
            None => break,
        }
    }
    out
}

/// Poses every 0.4 m (8 m/s at 20 Hz), offset `side` metres to the right.
fn poses(route: &[Transform], side: f64) -> Vec<Transform> {
    let mut out = Vec::new();
    for w in route.windows(2) {
        let (a, b) = (w[0].location, w[1].location);
        let yaw = (b.y - a.y).atan2(b.x - a.x);
        let (s, c) = yaw.sin_cos();
        for k in 0..(a.distance(&b) / 0.4).round().max(1.0) as usize {
            let f = k as f64 * 0.4 / a.distance(&b).max(1e-9);
            out.push(Transform {
                location: Location::new(
                    a.x + f * (b.x - a.x) - s * side,
                    a.y + f * (b.y - a.y) + c * side,
                    a.z,
                ),
                rotation: Rotation {
                    pitch: 0.0,
                    yaw: yaw.to_degrees(),
                    roll: 0.0,
                },
            });
        }
    }
    out
}

fn run(map: &Map, route: &[Transform], poses: &[Transform]) -> (usize, f64, usize) {
    let mut r = RouteCriteria::new(map, route, CriteriaConfig::LB20).unwrap();
    let states: Vec<(u64, LightState)> = r
        .traffic_lights()
        .iter()
        .map(|l| {
            (
                l.id,
                if l.id % 2 == 0 {
                    LightState::Red
                } else {
                    LightState::Green
                },
            )
        })
        .collect();
    let background: Vec<f64> = (0..40).map(|i| 5.0 + (i % 7) as f64).collect();
    let hit = [CollisionEvent {
        other_id: 77,
        other_type_id: "vehicle.audi.tt",
    }];
    let mut events = 0;
    let mut ticks = 0;
    let t0 = Instant::now();
    for (k, p) in poses.iter().enumerate() {
        let f = p.forward();
        let mut input = TickInput::ego(
            0.05 * (k + 1) as f64,
            *p,
            Location::new(8.0 * f.x, 8.0 * f.y, 0.0),
        );
        input.traffic_lights = &states;
        input.background_speeds_mps = &background;
        if k % 200 == 100 {
            input.collisions = &hit;
        }
        let out = r.tick(&input);
        events += out.events.len();
        ticks += 1;
        if out.ended.is_some() {
            break;
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    std::hint::black_box(r.finish(RunMeta::new("RouteScenario_0_rep0", 0, 1.0, 1.0)));
    (ticks, secs, events)
}

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town01.xodr"
    );
    let map = Map::from_file(path).expect("Town01.xodr (../shared/data/maps)");
    let route = route(&map, 2000);
    let t0 = Instant::now();
    let r = RouteCriteria::new(&map, &route, CriteriaConfig::LB20).unwrap();
    let build = t0.elapsed();
    println!(
        "Town01: route {} points ({:.0} m), {} traffic lights; RouteCriteria::new {:.1} ms",
        route.len(),
        r.route().length_m(),
        r.traffic_lights().len(),
        build.as_secs_f64() * 1e3
    );
    drop(r);
    for (name, side) in [("on the lane centre", 0.0), ("12 m beside the route", 12.0)] {
        let p = poses(&route, side);
        let mut per_tick = Vec::new();
        let mut last = (0, 0.0, 0);
        for _ in 0..7 {
            last = run(&map, &route, &p);
            per_tick.push(last.1 / last.0 as f64);
        }
        per_tick.sort_by(f64::total_cmp);
        let (best, median) = (per_tick[0], per_tick[per_tick.len() / 2]);
        println!(
            "{name}: {} ticks, {} events; tick best {:.2} us, median {:.2} us -> {:.0} ticks/s (median)",
            last.0,
            last.2,
            best * 1e6,
            median * 1e6,
            1.0 / median
        );
    }
}
