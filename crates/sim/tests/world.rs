//! World invariants on a real town: determinism, collision events, light cycles.

use priboot_map::{Location, Rotation, Transform};
use priboot_sim::signals::TrafficLightState;
use priboot_sim::{Control, MapContext, World, WorldConfig};
use std::sync::{Arc, OnceLock};

fn town01() -> Arc<MapContext> {
    static CTX: OnceLock<Arc<MapContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/maps/Town01.xodr"
        );
        let map = priboot_map::Map::from_file(path).expect("Town01");
        Arc::new(MapContext::new(Arc::new(map)))
    })
    .clone()
}

fn spawn(ctx: &MapContext) -> Transform {
    let (p, d, _, _) = ctx.vehicle_slots[0];
    let (pt, yaw, _) = ctx.graph.path(p).pose_at(d, 0);
    Transform {
        location: Location::new(pt[0], pt[1], pt[2]),
        rotation: Rotation {
            pitch: 0.0,
            yaw,
            roll: 0.0,
        },
    }
}

fn cfg(seed: u64) -> WorldConfig {
    WorldConfig {
        seed,
        vehicles: 25,
        walkers: 15,
        props: 10,
        ..WorldConfig::default()
    }
}

#[test]
fn same_seed_same_world_other_seed_other_world() {
    let ctx = town01();
    let run = |seed| {
        let mut w = World::new(ctx.clone(), cfg(seed), spawn(&ctx));
        for i in 0..400 {
            let throttle = if i < 200 { 0.4 } else { 0.0 };
            w.step(Control {
                throttle,
                ..Control::default()
            });
        }
        let s = w.snapshot();
        serde_json::to_string(&s).unwrap()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn overlapping_a_vehicle_raises_a_collision_event_with_its_id_and_type() {
    let ctx = town01();
    let mut w = World::new(ctx.clone(), cfg(1), spawn(&ctx));
    let v = w.vehicles()[0].clone();
    w.set_ego_pose(v.pose[0], v.pose[1], v.pose[2], v.pose[3]);
    let ev = w.step(Control::brake(1.0)).collisions.clone();
    let hit = ev
        .iter()
        .find(|c| c.other_id == v.id)
        .expect("collision with the overlapped vehicle");
    assert!(
        hit.other_type_id.starts_with("vehicle."),
        "{}",
        hit.other_type_id
    );
    assert!(priboot_snapshot::ActorClass::from_type_id(&hit.other_type_id).is_some());
    // Far from everything: no events.
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    assert!(w.step(Control::brake(1.0)).collisions.is_empty());
}

#[test]
fn each_junction_group_shows_one_approach_at_a_time_with_carla_timings() {
    let ctx = town01();
    let mut w = World::new(ctx.clone(), cfg(2), spawn(&ctx));
    assert!(
        !w.signals().groups.is_empty(),
        "Town01 has signalised junctions"
    );
    let mut green_ticks = vec![0u32; w.signals().lights.len()];
    let mut yellow_ticks = vec![0u32; w.signals().lights.len()];
    for _ in 0..(20 * 60) {
        w.step(Control::brake(1.0));
        let s = w.signals();
        for g in &s.groups {
            let open: std::collections::BTreeSet<usize> = g
                .lights
                .iter()
                .zip(&g.slot_of)
                .filter(|(&l, _)| s.lights[l].state != TrafficLightState::Red)
                .map(|(_, &slot)| slot)
                .collect();
            assert!(open.len() <= 1, "junction {} opens {open:?}", g.junction_id);
        }
        for (i, l) in s.lights.iter().enumerate() {
            match l.state {
                TrafficLightState::Green => green_ticks[i] += 1,
                TrafficLightState::Yellow => yellow_ticks[i] += 1,
                _ => {}
            }
        }
    }
    // In 60 s every light had its turn: green and yellow in the 10 : 3 ratio.
    let (g, y): (u32, u32) = (green_ticks.iter().sum(), yellow_ticks.iter().sum());
    assert!(green_ticks.iter().all(|&t| t > 0));
    let ratio = g as f64 / y as f64;
    assert!((ratio - 10.0 / 3.0).abs() < 0.3, "green/yellow = {ratio}");
}

#[test]
fn background_traffic_moves_and_keeps_its_count() {
    let ctx = town01();
    // Traffic over the whole town (no ring around the ego), the ego out of the way.
    let c = WorldConfig {
        radius_m: None,
        ..cfg(3)
    };
    let mut w = World::new(ctx.clone(), c, spawn(&ctx));
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    let start: Vec<[f64; 4]> = w.vehicles().iter().map(|v| v.pose).collect();
    for _ in 0..600 {
        w.step(Control::brake(1.0));
    }
    assert_eq!(w.vehicles().len(), 25);
    let moved = w
        .vehicles()
        .iter()
        .zip(&start)
        .filter(|(v, s)| (v.pose[0] - s[0]).hypot(v.pose[1] - s[1]) > 5.0)
        .count();
    assert!(moved > 10, "only {moved} of 25 vehicles moved in 30 s");
}
