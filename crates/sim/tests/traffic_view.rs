//! Background actors neither pop up nor vanish in the ego's view (PRIBOOT's BEV: 70 m ahead,
//! 30 m behind, 40 m to each side): respawns go outside it, and our own give-up rules wait
//! until the car is out of view. The one exception is CARLA's Traffic Manager removing a
//! vehicle stuck for 90 s, which CARLA does wherever the vehicle is.

mod common;

use priboot_map::LaneType;
use priboot_sim::follow::lane_follow;
use priboot_sim::traffic::{Reason, VehicleScript};
use priboot_sim::{Control, MapContext, World, WorldConfig};
use std::collections::BTreeMap;

/// The BEV's box around the ego, metres (the world keeps 6 m more clear).
fn in_bev(w: &World, x: f64, y: f64) -> bool {
    let e = w.ego();
    let (s, c) = e.yaw_deg.to_radians().sin_cos();
    let (dx, dy) = (x - e.x, y - e.y);
    let fwd = c * dx + s * dy;
    let right = -s * dx + c * dy;
    (-30.0..=70.0).contains(&fwd) && right.abs() <= 40.0
}

fn longest_lane(ctx: &MapContext) -> u32 {
    (0..ctx.graph.paths.len() as u32)
        .filter(|&p| {
            let l = ctx.graph.path(p);
            l.lane_type == LaneType::DRIVING && !l.is_junction()
        })
        .max_by(|&a, &b| {
            ctx.graph
                .path(a)
                .length
                .total_cmp(&ctx.graph.path(b).length)
                .then(b.cmp(&a))
        })
        .expect("a lane")
}

#[test]
fn respawned_traffic_never_appears_in_the_ego_view_and_only_stuck_cars_vanish_there() {
    // Before the fix, respawns went 30 m (after a removal) or 60 m (recycling) from the ego,
    // in any direction: well inside the 70 m the BEV shows ahead; and a car held by a
    // standing ego vanished after 10 s right in front of it.
    let ctx = common::town("Town01");
    let lane = longest_lane(&ctx);
    let cfg = WorldConfig {
        seed: 21,
        ..WorldConfig::default()
    };
    let mut w = World::new(
        ctx.clone(),
        cfg,
        common::pose_on_path(&ctx, lane, 10.0, 0.0),
    );
    // Last sighting of each vehicle: in view, and idle seconds (below 0.8 m/s).
    let mut seen: BTreeMap<u64, (bool, f64)> =
        w.vehicles().iter().map(|v| (v.id, (false, 0.0))).collect();
    let mut walkers: Vec<u64> = w.walkers().iter().map(|p| p.id).collect();
    let (mut spawned, mut vanished) = (0, 0);
    while w.time_s() < 240.0 {
        // Stand 5 s in every 20 (a standing ego made cars give up in front of it).
        let c = if w.frame() % 400 >= 300 {
            Control::brake(1.0)
        } else {
            lane_follow(&w, 7.0)
        };
        w.step(c);
        for v in w.vehicles() {
            let view = in_bev(&w, v.pose[0], v.pose[1]);
            match seen.get_mut(&v.id) {
                Some(s) => {
                    s.0 = view;
                    s.1 = if v.speed_mps < 0.8 {
                        s.1 + priboot_sim::DT_S
                    } else {
                        0.0
                    };
                }
                None => {
                    spawned += 1;
                    assert!(
                        !view,
                        "vehicle {} appeared in the ego's view at {:.1} s ({:.1}, {:.1})",
                        v.id,
                        w.time_s(),
                        v.pose[0],
                        v.pose[1]
                    );
                    seen.insert(v.id, (false, 0.0));
                }
            }
        }
        let alive: Vec<u64> = w.vehicles().iter().map(|v| v.id).collect();
        seen.retain(|id, (view, idle)| {
            if alive.contains(id) {
                return true;
            }
            vanished += 1;
            assert!(
                !*view || *idle >= 89.9,
                "vehicle {id} vanished in the ego's view after {idle:.1} s idle"
            );
            false
        });
        for p in w.walkers() {
            if !walkers.contains(&p.id) {
                assert!(
                    !in_bev(&w, p.pose[0], p.pose[1]),
                    "pedestrian {} appeared in the ego's view at {:.1} s",
                    p.id,
                    w.time_s()
                );
                walkers.push(p.id);
            }
        }
    }
    assert!(
        spawned > 5 && vanished > 5,
        "the run recycles traffic: {spawned} spawned, {vanished} removed"
    );
}

#[test]
fn a_car_queued_behind_a_scenario_vehicle_in_view_waits_instead_of_vanishing() {
    // Session 3's give-up (20 s behind a standing scenario vehicle, then respawn elsewhere)
    // made a car disappear 30 m in front of the ego. In view it now waits; CARLA's Traffic
    // Manager removes it once idle for 90 s. Out of view the give-up stays
    // (tests/traffic_deadlocks.rs).
    let ctx = common::town("Town01");
    let lane = longest_lane(&ctx);
    let cfg = WorldConfig {
        radius_m: None,
        ..common::seeded_empty_world(22)
    };
    let mut w = World::new(
        ctx.clone(),
        cfg,
        common::pose_on_path(&ctx, lane, 30.0, 0.0),
    );
    let hold = VehicleScript {
        hold: true,
        ..VehicleScript::new(0)
    };
    let bike = w
        .spawn_scenario_vehicle(
            "vehicle.diamondback.century",
            lane,
            80.0,
            0.0,
            Vec::new(),
            hold,
        )
        .expect("spawn");
    let car = w
        .spawn_scenario_vehicle(
            "vehicle.tesla.model3",
            lane,
            60.0,
            0.0,
            Vec::new(),
            VehicleScript::new(0),
        )
        .expect("spawn");
    w.release_vehicle(car);
    while w.time_s() < 60.0 {
        w.step(Control::brake(1.0));
    }
    let v = w
        .vehicle(car)
        .expect("the queued car vanished in front of the ego");
    assert!(v.speed_mps < 0.1 && matches!(v.reason, Reason::Leader(_)));
    assert!(in_bev(&w, v.pose[0], v.pose[1]));
    while w.time_s() < 100.0 {
        w.step(Control::brake(1.0));
    }
    assert!(
        w.vehicle(car).is_none(),
        "idle 90 s: the Traffic Manager removes it"
    );
    assert!(
        w.vehicle(bike).is_some(),
        "the scenario's own vehicle stays"
    );
}
