//! Crossing scenarios on their Bench2Drive instances on our towns: the walker appears where
//! scenario_runner puts it, crosses the ego's lane at its speed, and the Autopilot (which
//! ignores pedestrians, as CARLA's BasicAgent) runs it over and is scored for it.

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

fn track(route_id: &str, kind: &str) -> (Vec<RoutePoint>, Tracks, Props) {
    let (ctx, route, sc) = b2d_route(route_id);
    let cfg = only(&sc, kind);
    let mut walkers = Tracks::new();
    let mut others: Props = Vec::new();
    let manager = run(&ctx, &route, &[cfg], CAREFUL, 90.0, |t| {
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
    (route, walkers, others)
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
    for (id, prop) in [
        ("24211", "static.prop.container"),
        ("24224", "static.prop.advertisement"),
    ] {
        let (route, walkers, others) = track(id, "DynamicObjectCrossing");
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
        assert_crosses_from_the_right(&route, w, 2.0);
    }
}

#[test]
fn parking_crossing_pedestrian_crosses_from_between_parked_cars() {
    let (route, walkers, others) = track("24294", "ParkingCrossingPedestrian");
    let (ty, car) = others
        .iter()
        .find(|(t, _)| t.starts_with("vehicle."))
        .expect("parked car");
    let k = nearest_route_index(&route, &priboot_map::Location::new(car[0], car[1], car[2]));
    let t = route[k].waypoint.transform;
    let lat = lateral_of([t.location.x, t.location.y], t.rotation.yaw, car[0], car[1]);
    let width = route[k].waypoint.lane_width;
    assert!(
        (lat - width).abs() < 0.3,
        "{ty} parked one lane to the right: {lat:.2}"
    );
    let w = walkers.values().next().expect("walker");
    assert_crosses_from_the_right(&route, w, 2.0);
    // 8 m walked.
    let (a, b) = (w[0].1, w.last().unwrap().1);
    assert!(((a[0] - b[0]).hypot(a[1] - b[1]) - 8.0).abs() < 0.15);
}

#[test]
fn pedestrian_crossing_three_walkers_cross_at_the_junction() {
    for id in ["25863", "27529"] {
        let (route, walkers, _) = track(id, "PedestrianCrossing");
        assert_eq!(walkers.len(), 3, "{id}");
        let mut starts = Vec::new();
        for w in walkers.values() {
            let v = w.iter().map(|x| x.2).fold(0.0, f64::max);
            assert!((1.3..2.0).contains(&v), "{id}: speed {v}");
            let lat = laterals(&route, w);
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
        world: WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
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
