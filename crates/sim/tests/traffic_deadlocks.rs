//! Background traffic that must not freeze for good: small scripted scenes on Town01 that
//! reproduce the gridlocks seen in the dataset collection (issue #7), and the Traffic
//! Manager's stuck-vehicle removal that CARLA applies to them.

mod common;

use priboot_map::LaneType;
use priboot_sim::signals::TrafficLightState;
use priboot_sim::traffic::{Reason, VehicleScript};
use priboot_sim::{Control, MapContext, World, WorldConfig};

/// The `n` longest plain driving lanes (outside junctions) of the map, longest first.
fn long_lanes(ctx: &MapContext, n: usize) -> Vec<u32> {
    let mut v: Vec<u32> = (0..ctx.graph.paths.len() as u32)
        .filter(|&p| {
            let l = ctx.graph.path(p);
            l.lane_type == LaneType::DRIVING && !l.is_junction()
        })
        .collect();
    v.sort_by(|&a, &b| {
        ctx.graph
            .path(b)
            .length
            .total_cmp(&ctx.graph.path(a).length)
            .then(a.cmp(&b))
    });
    v.truncate(n);
    v
}

/// Places a background vehicle (a scenario spawn given back to traffic at once).
fn background_car(w: &mut World, path: u32, d: f64) -> u64 {
    let id = w
        .spawn_scenario_vehicle(
            "vehicle.tesla.model3",
            path,
            d,
            0.0,
            Vec::new(),
            VehicleScript::new(0),
        )
        .expect("spawn");
    w.release_vehicle(id);
    id
}

fn hold() -> VehicleScript {
    VehicleScript {
        hold: true,
        ..VehicleScript::new(0)
    }
}

/// A background car that a scenario took over and holds at a standstill (as HardBreakRoute
/// does): a queue head that never moves and is no scenario obstacle.
fn held_car(w: &mut World, path: u32, d: f64) -> u64 {
    let id = background_car(w, path, d);
    assert!(w.script_vehicle(id, hold()));
    id
}

/// Steps the world with the ego braked until `t_s`, collecting collision events.
fn run_until(w: &mut World, t_s: f64) -> usize {
    let mut collisions = 0;
    while w.time_s() < t_s - 1e-9 {
        collisions += w.step(Control::brake(1.0)).collisions.len();
    }
    collisions
}

#[test]
fn a_car_held_by_a_standing_ego_across_its_lane_stays_in_view_until_the_traffic_manager_removes_it()
{
    // The gridlock of collected routes 5, 8 and 14: the ego stands across a lane (inside a
    // junction, or half in the lane while merging), not along it, so the car on that lane
    // does not queue behind it but would drive into it and holds; the ego waits for the car
    // in its way. Session 3 made such a car give up after 10 s and respawn elsewhere: it
    // vanished a few metres in front of the ego. Now it stays while in the ego's view (no
    // actor pops out of the agent's BEV) until CARLA's Traffic Manager rule removes it,
    // idle 90 s, as CARLA removes a stuck vehicle wherever it is.
    let ctx = common::town("Town01");
    let lane = long_lanes(&ctx, 1)[0];
    let mut w = World::new(
        ctx.clone(),
        common::seeded_empty_world(3),
        common::pose_on_path(&ctx, lane, 60.0, 80.0),
    );
    let car = background_car(&mut w, lane, 30.0);
    let mut collisions = run_until(&mut w, 8.0);
    let v = w.vehicle(car).expect("still there after 8 s");
    assert_eq!(v.reason, Reason::Ego, "the scene is the mutual block");
    assert!(v.speed_mps < 0.1);
    collisions += run_until(&mut w, 60.0);
    let v = w
        .vehicle(car)
        .expect("the held car vanished in front of the ego");
    assert_eq!(v.reason, Reason::Ego);
    collisions += run_until(&mut w, 100.0);
    assert!(
        w.vehicle(car).is_none(),
        "the Traffic Manager did not remove the car idle for 90 s"
    );
    assert_eq!(collisions, 0, "the car never touched the ego");
    assert_eq!(w.vehicles().len(), 1, "it was respawned elsewhere");
    assert!(
        !w.in_ego_view(w.vehicles()[0].pose[0], w.vehicles()[0].pose[1]),
        "respawned out of the ego's view"
    );
}

#[test]
fn the_traffic_manager_removes_the_longest_idle_car_after_90_s_one_every_10_s() {
    // Two queues on two lanes, each stuck behind a background car a scenario took over and
    // holds (no scenario obstacle, so the give-up-behind-a-scenario-actor rule does not
    // apply). CARLA's Traffic
    // Manager destroys a vehicle idle for 90 s, the longest idle first, at most one every
    // 10 s. Before the fix both stood for good.
    let ctx = common::town("Town01");
    let lanes = long_lanes(&ctx, 2);
    let cfg = WorldConfig {
        radius_m: None,
        ..common::seeded_empty_world(4)
    };
    let mut w = World::new(
        ctx.clone(),
        cfg,
        common::pose_on_path(&ctx, lanes[0], 5.0, 0.0),
    );
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    let mut cars = Vec::new();
    for &lane in &lanes {
        held_car(&mut w, lane, 80.0);
        cars.push(background_car(&mut w, lane, 70.0));
    }
    run_until(&mut w, 85.0);
    for &c in &cars {
        let v = w.vehicle(c).expect("no removal before 90 s idle");
        assert!(v.speed_mps < 0.1 && matches!(v.reason, Reason::Leader(_)));
    }
    let mut gone_at = [None, None];
    while w.time_s() < 120.0 {
        w.step(Control::brake(1.0));
        for (k, &c) in cars.iter().enumerate() {
            if gone_at[k].is_none() && w.vehicle(c).is_none() {
                gone_at[k] = Some(w.time_s());
            }
        }
    }
    let (a, b) = (gone_at[0].expect("removed"), gone_at[1].expect("removed"));
    let (first, second) = (a.min(b), a.max(b));
    // Idle from when it came to rest behind the held car, a few seconds in.
    assert!((90.0..100.0).contains(&first), "first removal at {first} s");
    assert!(
        second - first >= 10.0 - 1e-6,
        "removals {first} s, {second} s"
    );
    assert!(second - first < 10.5, "second removal late: {second} s");
}

#[test]
fn a_car_at_a_red_light_is_removed_only_after_180_s() {
    // The Traffic Manager waits twice as long for a vehicle stopped at a red light.
    let ctx = common::town("Town01");
    let cfg = WorldConfig {
        radius_m: None,
        ..common::seeded_empty_world(5)
    };
    let probe = World::new(
        ctx.clone(),
        cfg.clone(),
        common::pose_on_path(&ctx, 0, 1.0, 0.0),
    );
    let (li, approach) = probe
        .signals()
        .lights
        .iter()
        .enumerate()
        .flat_map(|(i, l)| l.approach_paths.iter().map(move |&p| (i, p)))
        .find(|&(_, p)| ctx.graph.path(p).length > 40.0)
        .expect("a light with a 40 m approach");
    let mut w = World::new(
        ctx.clone(),
        cfg,
        common::pose_on_path(&ctx, approach, 1.0, 0.0),
    );
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    w.signals_mut().freeze(li, TrafficLightState::Red);
    let len = ctx.graph.path(approach).length;
    let car = background_car(&mut w, approach, len - 25.0);
    run_until(&mut w, 150.0);
    let v = w.vehicle(car).expect("kept past 90 s at the red light");
    assert_eq!(v.reason, Reason::RedLight);
    run_until(&mut w, 200.0);
    assert!(w.vehicle(car).is_none(), "still there after 200 s at red");
}

#[test]
fn a_car_waits_at_the_junction_entry_while_the_ego_drives_across_its_connector() {
    // The start of the gridlock of collected route 8: cars entered a junction connector
    // while the ego was crossing it, then stood in front of the ego, which waited for them.
    // An ego crossing a lane is on no occupancy list, so nothing made the car wait.
    let ctx = common::town("Town01");
    let g = &ctx.graph;
    let probe = World::new(
        ctx.clone(),
        common::seeded_empty_world(6),
        common::pose_on_path(&ctx, 0, 1.0, 0.0),
    );
    // An approach without a stop sign, at least 40 m long, into a connector of 10 m or more.
    let (approach, connector) = (0..g.paths.len() as u32)
        .filter(|&a| {
            let p = g.path(a);
            p.lane_type == LaneType::DRIVING
                && !p.is_junction()
                && p.length > 40.0
                && probe.signals().stop_of_approach[a as usize].is_none()
        })
        .find_map(|a| {
            g.path(a)
                .next
                .iter()
                .copied()
                .find(|&c| g.path(c).is_junction() && g.path(c).length > 10.0)
                .map(|c| (a, c))
        })
        .expect("an approach and its connector");
    let mut w = World::new(
        ctx.clone(),
        common::seeded_empty_world(6),
        common::pose_on_path(&ctx, connector, 0.5 * g.path(connector).length, 90.0),
    );
    if let Some(li) = w.signals().light_of_approach[approach as usize] {
        w.signals_mut()
            .freeze(li as usize, TrafficLightState::Green);
    }
    let len = g.path(approach).length;
    let car = w
        .spawn_scenario_vehicle(
            "vehicle.tesla.model3",
            approach,
            len - 35.0,
            0.0,
            vec![connector],
            VehicleScript::new(0),
        )
        .expect("spawn");
    w.release_vehicle(car);
    let e = *w.ego();
    let mut collisions = 0;
    for _ in 0..(20 * 20) {
        // The ego keeps crossing there: driving (throttle), put back on the spot each tick.
        collisions += w
            .step(Control {
                throttle: 0.3,
                ..Control::default()
            })
            .collisions
            .len();
        w.set_ego_pose(e.x, e.y, e.z, e.yaw_deg);
        let v = w.vehicle(car).expect("car");
        assert_eq!(
            v.path,
            approach,
            "the car entered the connector the ego is crossing at {:.1} s",
            w.time_s()
        );
    }
    assert!(w.ego().speed_mps > 0.5, "the ego was moving");
    let v = w.vehicle(car).expect("car");
    assert_eq!(v.reason, Reason::Yield);
    assert!(v.speed_mps < 0.1 && v.d > len - 8.0, "stopped at the line");
    assert_eq!(collisions, 0);
}

#[test]
fn a_car_behind_a_standing_scenario_vehicle_gives_up_after_20_s() {
    // Collected route 3: background cars (and the ego behind them) queued for good behind a
    // HazardAtSideLane bicycle that had stopped at the end of its ride. The give-up rule for
    // scenario props did not cover a scenario's own vehicles.
    let ctx = common::town("Town01");
    let lane = long_lanes(&ctx, 1)[0];
    let cfg = WorldConfig {
        radius_m: None,
        ..common::seeded_empty_world(7)
    };
    let mut w = World::new(ctx.clone(), cfg, common::pose_on_path(&ctx, lane, 5.0, 0.0));
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    let bike = w
        .spawn_scenario_vehicle(
            "vehicle.diamondback.century",
            lane,
            80.0,
            0.0,
            Vec::new(),
            hold(),
        )
        .expect("spawn");
    let car = background_car(&mut w, lane, 60.0);
    run_until(&mut w, 15.0);
    let v = w.vehicle(car).expect("waits a while first");
    assert!(v.speed_mps < 0.1 && matches!(v.reason, Reason::Leader(_)));
    run_until(&mut w, 40.0);
    assert!(
        w.vehicle(car).is_none(),
        "still queued behind the scenario bicycle"
    );
    assert!(
        w.vehicle(bike).is_some(),
        "the scenario's own vehicle stays"
    );
}
