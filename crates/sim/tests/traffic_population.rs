//! What background traffic is made of: the Leaderboard 2.0 BackgroundActivity spawns only
//! CARLA blueprints of `base_type` "car" without a `special_type`: no bicycles (which our
//! vehicles and the ego cannot pass, so they held up whole queues), motorbikes, vans,
//! trucks, buses or emergency vehicles. Those appear only where a scenario spawns them.

mod common;

use priboot_sim::blueprints::VEHICLES;
use priboot_sim::follow::lane_follow;
use priboot_sim::{MapContext, World, WorldConfig};
use std::collections::BTreeSet;

// The `base_type: car` blueprints, the list the scenarios draw their cars from.
use priboot_sim::scenario::support::CARS;

fn spawn(ctx: &MapContext) -> priboot_map::Transform {
    let (p, d, _, _) = ctx.vehicle_slots[ctx.vehicle_slots.len() / 3];
    common::pose_on_path(ctx, p, d, 0.0)
}

#[test]
fn background_traffic_is_cars_only_as_in_the_background_activity() {
    // Before the fix about one vehicle in six was a bicycle, motorbike, van, truck, bus or
    // emergency vehicle (bicycles at 45 % of the speed limit queued everything behind them).
    let ctx = common::town("Town01");
    let cfg = WorldConfig {
        seed: 31,
        vehicles: 60,
        ..WorldConfig::default()
    };
    let mut w = World::new(ctx.clone(), cfg, spawn(&ctx));
    let mut seen = BTreeSet::new();
    while w.time_s() < 120.0 {
        let c = lane_follow(&w, 8.0);
        w.step(c);
        for v in w.vehicles() {
            if seen.insert(v.id) {
                let t = VEHICLES[v.blueprint].type_id;
                assert!(CARS.contains(&t), "background vehicle {} is a {t}", v.id);
            }
        }
    }
    assert!(
        seen.len() > 60,
        "respawns are covered too: {} vehicles",
        seen.len()
    );
    assert!(CARS
        .iter()
        .all(|c| priboot_sim::world::is_background_blueprint(c)));
}
