//! Crossing scenarios on their Bench2Drive instances on our towns: the walker appears where
//! scenario_runner puts it, crosses the ego's lane at its speed, and the Autopilot (which
//! ignores pedestrians, as CARLA's BasicAgent) runs it over and is scored for it.

mod common;
#[path = "scenario_junctions/harness.rs"]
mod harness;

use harness::*;
use priboot_routes::RoutePoint;
use priboot_sim::scenario::support::nearest_route_index;
use priboot_sim::{run_route_with, NoObserver, RunConfig, WorldConfig};

/// Per walker id: (time, pose, speed, hit) every tick it exists.
type Tracks = std::collections::BTreeMap<u64, Vec<(f64, [f64; 4], f64, bool)>>;

/// Other scenario actors: (type id, pose when first seen).
type Props = Vec<(String, [f64; 4])>;

/// The ego every tick: (time, x, y, speed).
type Egos = Vec<(f64, f64, f64, f64)>;

struct Run {
    route: Vec<RoutePoint>,
    walkers: Tracks,
    others: Props,
    egos: Egos,
}

/// The ego's (distance to `p`, speed) when walker track `w` first moved.
fn ego_when_moving(egos: &Egos, w: &[(f64, [f64; 4], f64, bool)], p: [f64; 2]) -> (f64, f64) {
    let t0 = w.iter().find(|x| x.2 > 0.0).expect("the walker moved").0;
    let e = egos.iter().find(|e| e.0 >= t0 - 1e-9).unwrap();
    ((e.1 - p[0]).hypot(e.2 - p[1]), e.3)
}

/// Set off when the ego was `reaction_s` or `dist_m` from the collision point (within the
/// tick it took to see it), not much earlier.
fn assert_synchronised((d, v): (f64, f64), reaction_s: f64, dist_m: f64) {
    assert_synchronised_within((d, v), reaction_s, dist_m, 0.1);
}

/// The same with `slack` metres of uncertainty in the collision point.
fn assert_synchronised_within((d, v): (f64, f64), reaction_s: f64, dist_m: f64, slack: f64) {
    let reach = dist_m.max(reaction_s * v);
    assert!(
        d < reach + slack && d > reach - 1.5 - slack,
        "ego {d:.1} m from the collision point at {v:.1} m/s (expected ~{reach:.1})"
    );
}

fn track_run(route_id: &str, kind: &str) -> Run {
    let (ctx, route, sc) = b2d_route(route_id);
    let cfg = only(&sc, kind);
    let mut walkers = Tracks::new();
    let mut others: Props = Vec::new();
    let mut egos = Egos::new();
    let manager = run(&ctx, &route, &[cfg], CAREFUL, 90.0, |t| {
        let e = t.world.ego();
        egos.push((t.world.time_s(), e.x, e.y, e.speed_mps));
        for a in t.world.scripted() {
            if a.type_id.starts_with("walker.") {
                walkers.entry(a.id).or_default().push((
                    t.world.time_s(),
                    a.pose,
                    a.velocity[0].hypot(a.velocity[1]),
                    a.hit,
                ));
            } else if !others.iter().any(|(id, _)| *id == a.type_id) {
                others.push((a.type_id.clone(), a.pose));
            }
        }
    });
    let o = &manager.outcomes()[0];
    assert!(o.ended_s.is_some(), "{route_id}: {o:?}");
    Run {
        route,
        walkers,
        others,
        egos,
    }
}

/// The driving-lane point `distance` ahead of a scenario's trigger (its collision point).
fn lane_point_ahead(route_id: &str, kind: &str, distance: f64) -> [f64; 2] {
    let (ctx, _, sc) = b2d_route(route_id);
    let cfg = only(&sc, kind);
    let wp = ctx
        .map
        .get_waypoint(cfg.trigger.location, true, priboot_map::LaneType::DRIVING)
        .unwrap();
    let l = ctx.map.next(&wp, distance)[0].location();
    [l.x, l.y]
}

/// Lateral offsets (m, + right) of a walker's positions from the route lane beside its start.
fn laterals(route: &[RoutePoint], w: &[(f64, [f64; 4], f64, bool)]) -> Vec<f64> {
    let p0 = w[0].1;
    let k = nearest_route_index(route, &priboot_map::Location::new(p0[0], p0[1], p0[2]));
    let t = route[k].waypoint.transform;
    let line = [t.location.x, t.location.y];
    w.iter()
        .map(|(_, p, _, _)| lateral_of(line, t.rotation.yaw, p[0], p[1]))
        .collect()
}

fn assert_crosses_from_the_right(
    route: &[RoutePoint],
    w: &[(f64, [f64; 4], f64, bool)],
    speed: f64,
) {
    let lat = laterals(route, w);
    assert!(lat[0] > 2.0, "starts right of the ego lane: {:.2}", lat[0]);
    let min = lat.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        min < 0.0,
        "crossed the ego lane centre: min lateral {min:.2}"
    );
    let v = w.iter().map(|x| x.2).fold(0.0, f64::max);
    assert!((v - speed).abs() < 1e-6, "speed {v}");
    assert!(w.iter().all(|x| !x.3), "the careful ego did not hit it");
}

#[test]
fn dynamic_object_crossing_walker_steps_out_from_behind_the_prop() {
    // (route, blocker, distance, reaction time: 2.1 s + 0.1 s per 5 degrees of angle)
    for (id, prop, dist, reaction) in [
        ("24211", "static.prop.container", 44.0, 2.2),
        ("24224", "static.prop.advertisement", 40.0, 2.1),
    ] {
        let r = track_run(id, "DynamicObjectCrossing");
        let (route, walkers, others) = (&r.route, &r.walkers, &r.others);
        let c = lane_point_ahead(id, "DynamicObjectCrossing", dist);
        assert_synchronised(
            ego_when_moving(&r.egos, walkers.values().next().unwrap(), c),
            reaction,
            6.0,
        );
        assert_eq!(walkers.len(), 1, "{id}");
        let (_, blocker) = others
            .iter()
            .find(|(t, _)| t == prop)
            .unwrap_or_else(|| panic!("{id}: blocker {prop} in {others:?}"));
        let w = walkers.values().next().unwrap();
        // Hidden just past the blocker, on the same side.
        let p = w[0].1;
        let gap = (p[0] - blocker[0]).hypot(p[1] - blocker[1]);
        assert!(gap < 3.0, "{id}: walker {gap:.1} m from the blocker");
        assert_crosses_from_the_right(route, w, 2.0);
    }
}

#[test]
fn parking_crossing_pedestrian_crosses_from_between_parked_cars() {
    let r = track_run("24294", "ParkingCrossingPedestrian");
    let (route, walkers, others) = (&r.route, &r.walkers, &r.others);
    let (ty, car) = others
        .iter()
        .find(|(t, _)| t.starts_with("vehicle."))
        .expect("parked car");
    let k = nearest_route_index(route, &priboot_map::Location::new(car[0], car[1], car[2]));
    let t = route[k].waypoint.transform;
    let lat = lateral_of([t.location.x, t.location.y], t.rotation.yaw, car[0], car[1]);
    let width = route[k].waypoint.lane_width;
    assert!(
        (lat - width).abs() < 0.3,
        "{ty} parked one lane to the right: {lat:.2}"
    );
    let w = walkers.values().next().expect("walker");
    assert_crosses_from_the_right(route, w, 2.0);
    // Collision point: the lane point level with the walker (nearest route point, ~1 m
    // spacing); reaction 2.15 s + 0.1 s per 5 degrees of the 12 degree angle.
    let p0 = w[0].1;
    let k = nearest_route_index(route, &priboot_map::Location::new(p0[0], p0[1], p0[2]));
    let c = route[k].location();
    assert_synchronised_within(ego_when_moving(&r.egos, w, [c.x, c.y]), 2.35, 6.0, 0.6);
    // 8 m walked.
    let (a, b) = (w[0].1, w.last().unwrap().1);
    assert!(((a[0] - b[0]).hypot(a[1] - b[1]) - 8.0).abs() < 0.15);
}

#[test]
fn pedestrian_crossing_three_walkers_cross_at_the_junction() {
    for id in ["25863", "27529"] {
        let r = track_run(id, "PedestrianCrossing");
        let (route, walkers) = (&r.route, &r.walkers);
        // Collision point: the last lane point before the junction ahead of the trigger.
        let (ctx, _, sc) = b2d_route(id);
        let mut wp = ctx
            .map
            .get_waypoint(sc[0].trigger.location, true, priboot_map::LaneType::DRIVING)
            .unwrap();
        while let Some(n) = ctx.map.next(&wp, 1.0).into_iter().next() {
            if n.is_junction {
                break;
            }
            wp = n;
        }
        let c = [wp.location().x, wp.location().y];
        let first = walkers
            .values()
            .min_by(|a, b| {
                let ta = a.iter().find(|x| x.2 > 0.0).unwrap().0;
                let tb = b.iter().find(|x| x.2 > 0.0).unwrap().0;
                ta.total_cmp(&tb)
            })
            .unwrap();
        // The walkers start after their idle time: the trigger is at most 1.5 s earlier.
        let (d, v) = ego_when_moving(&r.egos, first, c);
        let reach = 12.0_f64.max(3.5 * v);
        assert!(
            d < reach + 0.1 && d > reach - 1.5 * v - 1.5,
            "{id}: ego {d:.1} m away"
        );
        assert_eq!(walkers.len(), 3, "{id}");
        let mut starts = Vec::new();
        for w in walkers.values() {
            let v = w.iter().map(|x| x.2).fold(0.0, f64::max);
            assert!((1.3..2.0).contains(&v), "{id}: speed {v}");
            let lat = laterals(route, w);
            assert!(lat[0] > 1.5, "{id}: starts right: {:.2}", lat[0]);
            assert!(lat.iter().any(|&l| l < -1.0), "{id}: crossed the road");
            starts.push(w.iter().find(|x| x.2 > 0.0).unwrap().0);
        }
        let spread = starts.iter().cloned().fold(f64::MIN, f64::max)
            - starts.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            spread < 1.55,
            "{id}: start delays within U(0, 1.5): {spread}"
        );
    }
}

#[test]
fn autopilot_ignores_the_crossing_pedestrian_and_is_scored_for_hitting_it() {
    let (ctx, route, sc) = b2d_route("24211");
    let dense = priboot_routes::DenseRoute { points: route };
    let cfg = RunConfig {
        world: common::empty_world(),
        ..RunConfig::default()
    };
    let mut agent = priboot_agents::Autopilot::new();
    let run = run_route_with(
        &ctx,
        &dense,
        &sc,
        "RouteScenario_24211_rep0",
        0,
        &mut agent,
        &cfg,
        &mut NoObserver,
    )
    .expect("run");
    let hits = &run.record.infractions.collisions_pedestrian;
    assert_eq!(hits.len(), 1, "{:#?}", run.record.infractions);
    assert!(hits[0].contains("walker.pedestrian."), "{}", hits[0]);
    // Scored: IP × 0.5 for a pedestrian collision.
    assert!(
        run.record.scores.score_penalty <= 0.5 + 1e-9,
        "{:?}",
        run.record.scores
    );
}

#[test]
fn a_walker_the_ego_hits_stops_where_it_was_hit() {
    let (ctx, route, sc) = b2d_route("24211");
    let cfg = only(&sc, "DynamicObjectCrossing");
    let mut after_hit: Vec<([f64; 4], [f64; 2])> = Vec::new();
    run(&ctx, &route, &[cfg], RECKLESS, 60.0, |t| {
        if let Some(a) = t
            .world
            .scripted()
            .iter()
            .find(|a| a.type_id.starts_with("walker."))
        {
            if a.hit {
                after_hit.push((a.pose, a.velocity));
            }
        }
    });
    assert!(after_hit.len() > 5, "the reckless ego hit the walker");
    let p0 = after_hit[0].0;
    for (p, v) in &after_hit {
        assert_eq!(p, &p0, "a knocked-down walker does not move");
        assert_eq!(v, &[0.0, 0.0]);
    }
}

#[test]
fn at_the_trigger_background_traffic_leaves_space_in_front_of_the_ego() {
    let (ctx, route, sc) = b2d_route("24224");
    let cfg = only(&sc, "DynamicObjectCrossing");
    let world = WorldConfig {
        vehicles: 40,
        walkers: 0,
        props: 0,
        seed: 3,
        radius_m: Some(80.0),
        ..WorldConfig::default()
    };
    let mut checked = false;
    run_in(world, &ctx, &route, &[cfg], RECKLESS, 60.0, |t| {
        let o = &t.manager.outcomes()[0];
        if checked || o.triggered_s.is_none() {
            return;
        }
        checked = true;
        // distance 40 + 10 m of route ahead of the ego: no background vehicle on it.
        let end = (t.head + 50).min(route.len() - 1);
        for p in &route[t.head..end] {
            let l = p.location();
            for v in t.world.vehicles().iter().filter(|v| v.script.is_none()) {
                let d = (v.pose[0] - l.x).hypot(v.pose[1] - l.y);
                assert!(d > 1.5, "vehicle {} {d:.1} m from the route ahead", v.id);
            }
        }
    });
    assert!(checked, "triggered");
}
