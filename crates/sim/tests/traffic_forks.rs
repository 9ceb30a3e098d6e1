//! Cars on lanes that fork from one lane end (two junction connectors leaving the same entry
//! lane and diverging inside the junction) share the road near the fork: one on a connector
//! must queue behind one standing on the sibling connector instead of driving through it.

mod common;

use priboot_map::LaneType;
use priboot_sim::geom::Obb;
use priboot_sim::traffic::{Reason, VehicleScript};
use priboot_sim::{Control, MapContext, World, WorldConfig};

/// Bumper-to-bumper overlap of two vehicles' boxes.
fn overlap(a: &Obb, b: &Obb) -> bool {
    a.overlaps(b)
}

/// An approach lane (no stop sign, 40 m or more) whose end forks into two junction
/// connectors whose centre lines are still within 1 m of each other 6 m past the fork.
fn fork(ctx: &MapContext, w: &World) -> (u32, u32, u32) {
    let g = &ctx.graph;
    let close = |a: u32, b: u32, d: f64| {
        let (pa, _, _) = g.path(a).pose_at(d, 0);
        let (pb, _, _) = g.path(b).pose_at(d, 0);
        (pa[0] - pb[0]).hypot(pa[1] - pb[1]) < 1.0
    };
    (0..g.paths.len() as u32)
        .filter(|&a| {
            let p = g.path(a);
            p.lane_type == LaneType::DRIVING
                && !p.is_junction()
                && p.length > 40.0
                && w.signals().stop_of_approach[a as usize].is_none()
        })
        .find_map(|a| {
            let nexts: Vec<u32> = g
                .path(a)
                .next
                .iter()
                .copied()
                .filter(|&c| g.path(c).is_junction() && g.path(c).length > 10.0)
                .collect();
            nexts.iter().enumerate().find_map(|(i, &x)| {
                nexts[i + 1..]
                    .iter()
                    .find(|&&y| close(x, y, 6.0))
                    .map(|&y| (a, x, y))
            })
        })
        .expect("a forking entry")
}

#[test]
fn a_car_queues_behind_a_car_standing_on_the_sibling_connector_of_a_fork() {
    // Before the fix a car only looked for leaders on its own lane and plan: the car standing
    // just past the fork on the other connector was invisible and the two overlapped.
    let ctx = common::town("Town01");
    let probe = World::new(
        ctx.clone(),
        common::seeded_empty_world(11),
        priboot_map::Transform::default(),
    );
    let (_, conn_a, conn_b) = fork(&ctx, &probe);
    let cfg = WorldConfig {
        radius_m: None,
        ..common::seeded_empty_world(11)
    };
    let mut w = World::new(ctx.clone(), cfg, priboot_map::Transform::default());
    w.set_ego_pose(1e5, 1e5, 0.0, 0.0);
    // The car ahead stands 6 m past the fork (a background car a scenario took over and
    // holds, as HardBreakRoute does); the other has just entered the sibling connector.
    let hold = VehicleScript {
        hold: true,
        ..VehicleScript::new(0)
    };
    let front = w
        .spawn_scenario_vehicle(
            "vehicle.tesla.model3",
            conn_a,
            6.0,
            0.0,
            Vec::new(),
            VehicleScript::new(0),
        )
        .expect("spawn");
    w.release_vehicle(front);
    assert!(w.script_vehicle(front, hold));
    let back = w
        .spawn_scenario_vehicle(
            "vehicle.toyota.prius",
            conn_b,
            0.0,
            3.0,
            Vec::new(),
            VehicleScript::new(0),
        )
        .expect("spawn");
    w.release_vehicle(back);
    let index_of = |w: &World, id: u64| w.vehicles().iter().position(|v| v.id == id).unwrap();
    for _ in 0..(15 * 20) {
        w.step(Control::brake(1.0));
        let (a, b) = (w.vehicle(front).unwrap(), w.vehicle(back).unwrap());
        assert!(
            !overlap(&a.obb(), &b.obb()),
            "the car on the sibling connector drove into the standing one at {:.1} s \
             (path {} d {:.1}, reason {:?})",
            w.time_s(),
            b.path,
            b.d,
            b.reason
        );
    }
    let b = w.vehicle(back).unwrap();
    assert!(b.speed_mps < 0.1, "it waits behind the standing car");
    assert_eq!(b.reason, Reason::Leader(index_of(&w, front) as u32));
}

#[test]
fn forked_connectors_are_siblings_only_over_their_shared_stretch() {
    // The map data behind the fix: each connector of a fork lists the other with the length
    // they run side by side, which is shorter than either connector (they diverge).
    let ctx = common::town("Town01");
    let probe = World::new(
        ctx.clone(),
        common::seeded_empty_world(11),
        priboot_map::Transform::default(),
    );
    let (_, a, b) = fork(&ctx, &probe);
    let ab = ctx
        .forks
        .of(a)
        .iter()
        .find(|s| s.0 == b)
        .expect("b beside a")
        .1;
    let ba = ctx
        .forks
        .of(b)
        .iter()
        .find(|s| s.0 == a)
        .expect("a beside b")
        .1;
    assert!(ab >= 4.0 && ba >= 4.0, "shared {ab} / {ba} m");
    let shortest = ctx.graph.path(a).length.min(ctx.graph.path(b).length);
    assert!(
        ab < shortest && ba < shortest,
        "they diverge: {ab} / {ba} of {shortest} m"
    );
    // A plain lane outside junctions with a single successor has no siblings.
    let lone = (0..ctx.graph.paths.len() as u32)
        .find(|&p| {
            let l = ctx.graph.path(p);
            !l.is_junction()
                && l.lane_type == LaneType::DRIVING
                && l.prev.iter().all(|&q| ctx.graph.path(q).next.len() == 1)
        })
        .expect("a lane that does not fork");
    assert!(ctx.forks.of(lone).is_empty());
}
