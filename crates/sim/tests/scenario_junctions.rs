//! Junction scenarios on real towns: the Bench2Drive instances on our towns, and the types
//! without one there on real junctions of those routes (same trigger, other type).

mod common;
#[path = "scenario_junctions/harness.rs"]
mod harness;

use harness::*;
use priboot_routes::{Param, ParamValue, RoutePoint, ScenarioConfig};
use priboot_sim::blueprints::VEHICLES;
use priboot_sim::scenario::junctions::geometry::{
    end_pose, line_intersection, path_of, route_junction, RouteJunction,
};
use priboot_sim::scenario::support::nearest_route_index;
use priboot_sim::signals::TrafficLightState::{self, Green, Red};
use priboot_sim::World;

fn junction_of(route: &[RoutePoint], cfg: &ScenarioConfig) -> RouteJunction {
    route_junction(route, nearest_route_index(route, &cfg.trigger.location)).expect("junction")
}

fn with_direction(mut cfg: ScenarioConfig, dir: &str) -> ScenarioConfig {
    cfg.params.push(Param {
        name: "direction".into(),
        value: ParamValue::Text(dir.into()),
        attributes: vec![("value".into(), dir.into())],
        line: 0,
    });
    cfg
}

/// (ego light, the junction's other lights), as indices into `signals().lights`.
fn junction_lights(world: &World, route: &[RoutePoint], j: &RouteJunction) -> (usize, Vec<usize>) {
    let s = world.signals();
    let p = path_of(world.graph(), &route[j.entry - 1]).expect("approach path");
    let ego = s.light_of_approach[p as usize].expect("the route's approach has a light") as usize;
    let others = s
        .lights_of_junction(j.junction_id)
        .into_iter()
        .filter(|&l| l != ego)
        .collect();
    (ego, others)
}

fn states(world: &World, lights: &[usize]) -> Vec<TrafficLightState> {
    lights
        .iter()
        .map(|&l| world.signals().lights[l].state)
        .collect()
}

fn running(t: &Tick<'_>) -> bool {
    !t.manager.running().is_empty()
}

#[test]
fn blocked_intersection_car_stays_on_the_exit_until_ten_seconds_after_the_ego_got_close() {
    let (ctx, route, sc) = b2d_route("27494");
    let cfg = only(&sc, "BlockedIntersection");
    let j = junction_of(&route, &cfg);
    let mut first: Option<([f64; 4], f64)> = None;
    let mut close_s: Option<f64> = None;
    let mut gone_s: Option<f64> = None;
    let mut moved = false;
    let mut min_gap = f64::INFINITY;
    let manager = run(&ctx, &route, &[cfg], CAREFUL, 90.0, |t| {
        let e = t.world.ego();
        let blocker = t
            .world
            .scripted()
            .iter()
            .find(|a| a.type_id.starts_with("vehicle."));
        match (blocker, first) {
            (Some(b), None) => first = Some((b.pose, t.world.time_s())),
            (Some(b), Some((p, _))) => {
                moved |= (b.pose[0] - p[0]).hypot(b.pose[1] - p[1]) > 1e-9;
                let d = (e.x - p[0]).hypot(e.y - p[1]);
                min_gap = min_gap.min(d);
                if d < 13.0 && close_s.is_none() {
                    close_s = Some(t.world.time_s());
                }
            }
            (None, Some(_)) if gone_s.is_none() => gone_s = Some(t.world.time_s()),
            _ => {}
        }
    });
    let (pose, _) = first.expect("the blocker appeared");
    assert!(!moved, "the blocker must stand still");
    // On the route, past the junction exit, in the route's lane.
    let k = nearest_route_index(
        &route,
        &priboot_map::Location::new(pose[0], pose[1], pose[2]),
    );
    let on = route[k].location();
    assert!(
        k > j.exit,
        "blocker at route index {k}, junction exit {}",
        j.exit
    );
    assert!(
        (on.x - pose[0]).hypot(on.y - pose[1]) < 0.3,
        "blocker off the route lane"
    );
    let (close, gone) = (
        close_s.expect("ego got within 13 m"),
        gone_s.expect("removed"),
    );
    assert!(
        (gone - close - 10.0).abs() < 0.11,
        "removed {:.2} s after the ego got close",
        gone - close
    );
    assert!(
        min_gap > 3.0,
        "the careful ego stopped behind it, gap {min_gap:.1}"
    );
    let o = &manager.outcomes()[0];
    assert!(o.ended_s.is_some() && !o.timed_out, "{o:?}");
}

/// The EV of OppositeVehicle*: (id, blueprint type id).
fn adversary(world: &World) -> Option<(u64, &'static str, f64, u32)> {
    world
        .vehicles()
        .iter()
        .find(|v| v.script.is_some())
        .map(|v| (v.id, VEHICLES[v.blueprint].type_id, v.speed_mps, v.path))
}

struct Crossing {
    type_id: &'static str,
    entered_junction_s: Option<f64>,
    speed_in_junction: f64,
    approach_light_state: Option<TrafficLightState>,
    /// When the adversary set off: the ego's (distance, speed) to the conflict point.
    start_ego_to_conflict: Option<(f64, f64)>,
    removed: bool,
}

fn watch_adversary(
    ctx: &std::sync::Arc<priboot_sim::MapContext>,
    route: &[RoutePoint],
    cfg: ScenarioConfig,
    watch_lights: Option<&mut Vec<(f64, Vec<TrafficLightState>)>>,
    light_set: &[usize],
) -> (Crossing, priboot_sim::scenario::ScenarioManager) {
    let mut c = Crossing {
        type_id: "",
        entered_junction_s: None,
        speed_in_junction: 0.0,
        approach_light_state: None,
        start_ego_to_conflict: None,
        removed: false,
    };
    let trigger = cfg.trigger.location;
    let mut approach: Option<u32> = None;
    let mut seen = false;
    let mut lights = watch_lights;
    let manager = run(ctx, route, &[cfg], CAREFUL, 60.0, |t| {
        if let (Some(l), true) = (lights.as_deref_mut(), running(t)) {
            l.push((t.world.time_s(), states(t.world, light_set)));
        }
        match adversary(t.world) {
            Some((_, ty, v, path)) => {
                seen = true;
                c.type_id = ty;
                let p = t.world.graph().path(path);
                if !p.is_junction() {
                    approach = Some(path);
                }
                if v > 1.0 && c.start_ego_to_conflict.is_none() {
                    // The conflict point: where the ego's and the adversary's entry lines
                    // cross (recomputed here from the lane graph).
                    let g = t.world.graph();
                    let a = end_pose(g, approach.expect("on its approach"));
                    let j = route_junction(route, nearest_route_index(route, &trigger)).unwrap();
                    let ein = route[j.entry].waypoint.transform;
                    let el = [ein.location.x, ein.location.y, 0.0];
                    let p = line_intersection(el, ein.rotation.yaw, [a[0], a[1], 0.0], a[3])
                        .expect("crossing lines");
                    let e = t.world.ego();
                    c.start_ego_to_conflict = Some(((e.x - p[0]).hypot(e.y - p[1]), e.speed_mps));
                }
                if p.is_junction() && c.entered_junction_s.is_none() {
                    c.entered_junction_s = Some(t.world.time_s());
                    c.speed_in_junction = v;
                    let a = approach.expect("came from an approach lane");
                    c.approach_light_state = t.world.signals().light_of_approach[a as usize]
                        .map(|l| t.world.signals().lights[l as usize].state);
                }
            }
            None if seen => c.removed = true,
            None => {}
        }
    });
    (c, manager)
}

/// The adversary set off when the ego was 2.2 s or 12 m from the conflict point (within the
/// tick it took to see it), and not much earlier.
fn assert_synchronised(c: &Crossing) {
    let (d, v) = c.start_ego_to_conflict.expect("the adversary set off");
    let reach = 12.0_f64.max(2.2 * v);
    assert!(
        d < reach + 0.1 && d > reach - 1.5,
        "ego {d:.1} m from the conflict point at {v:.1} m/s"
    );
}

#[test]
fn opposite_vehicle_running_red_light_real_instance_ev_crosses_at_60_kmh() {
    // Town04 route 26944: the junction has no lights in the map, so nothing is frozen (as
    // scenario_runner with no lights found); the EV still crosses from the right.
    let (ctx, route, sc) = b2d_route("26944");
    let cfg = only(&sc, "OppositeVehicleRunningRedLight");
    let (c, manager) = watch_adversary(&ctx, &route, cfg, None, &[]);
    assert!(
        ["ambulance", "police", "firetruck"]
            .iter()
            .any(|k| c.type_id.contains(k)),
        "{}",
        c.type_id
    );
    assert!(
        c.entered_junction_s.is_some(),
        "the EV entered the junction"
    );
    assert!(
        (c.speed_in_junction - 60.0 / 3.6).abs() < 0.5,
        "{}",
        c.speed_in_junction
    );
    assert!(c.removed, "the EV was removed after its crossing");
    assert_synchronised(&c);
    assert!(manager.outcomes()[0].ended_s.is_some());
}

#[test]
fn opposite_vehicle_running_red_light_ev_enters_on_red_while_the_ego_light_is_frozen_green() {
    // A signalised Town04 junction (route 27494), traffic from the ego's right.
    let (ctx, route, sc) = b2d_route("27494");
    let cfg = with_direction(retyped(&sc[0], "OppositeVehicleRunningRedLight"), "right");
    let j = junction_of(&route, &cfg);
    let probe = World::new(ctx.clone(), Default::default(), route[0].waypoint.transform);
    let (ego, others) = junction_lights(&probe, &route, &j);
    let mut set = vec![ego];
    set.extend(&others);
    let mut lights = Vec::new();
    let (c, manager) = watch_adversary(&ctx, &route, cfg, Some(&mut lights), &set);
    assert!(
        c.entered_junction_s.is_some(),
        "the EV entered the junction"
    );
    assert_eq!(c.approach_light_state, Some(Red), "the EV ran a red light");
    assert_synchronised(&c);
    assert!((c.speed_in_junction - 60.0 / 3.6).abs() < 0.5);
    assert!(lights.len() > 20);
    for (t, s) in &lights {
        assert_eq!(s[0], Green, "ego light at {t:.2}");
        assert!(s[1..].iter().all(|&x| x == Red), "others at {t:.2}: {s:?}");
    }
    assert!(manager.outcomes()[0].ended_s.is_some());
}

#[test]
fn opposite_vehicle_taking_priority_a_car_crosses_the_unsignalised_junction() {
    let (ctx, route, sc) = b2d_route("26944");
    let cfg = with_direction(retyped(&sc[0], "OppositeVehicleTakingPriority"), "right");
    let (c, _) = watch_adversary(&ctx, &route, cfg, None, &[]);
    assert!(c.type_id.starts_with("vehicle."), "{}", c.type_id);
    assert!(
        !["ambulance", "police", "firetruck"]
            .iter()
            .any(|k| c.type_id.contains(k)),
        "a normal car, got {}",
        c.type_id
    );
    assert!(c.entered_junction_s.is_some() && c.removed);
    assert_synchronised(&c);
    assert!((c.speed_in_junction - 60.0 / 3.6).abs() < 0.5);
}

#[test]
fn priority_at_junction_freezes_the_ego_light_green_until_it_leaves_the_junction() {
    let (ctx, route, sc) = b2d_route("25968");
    let cfg = retyped(&sc[0], "PriorityAtJunction");
    let j = junction_of(&route, &cfg);
    let probe = World::new(ctx.clone(), Default::default(), route[0].waypoint.transform);
    let (ego, others) = junction_lights(&probe, &route, &j);
    let mut during = Vec::new();
    let mut after = Vec::new();
    let mut exit_head = None;
    run(&ctx, &route, &[cfg], CAREFUL, 60.0, |t| {
        if running(t) {
            during.push((
                t.head,
                t.world.signals().lights[ego].state,
                states(t.world, &others),
            ));
        } else if !during.is_empty() {
            exit_head.get_or_insert(t.head);
            after.push(states(t.world, &others));
        }
    });
    assert!(during.len() > 20);
    for (h, e, o) in &during {
        assert_eq!(*e, Green, "head {h}");
        assert!(o.iter().all(|&x| x == Red), "head {h}: {o:?}");
    }
    assert!(
        exit_head.unwrap() >= j.exit,
        "ended when the ego left the junction"
    );
    // Back to the cycle: some other light turns green again later.
    assert!(after.iter().any(|s| s.contains(&Green)), "lights released");
}

/// (time, pose, velocity) of the crossing actor every tick it exists.
type Track = Vec<(f64, [f64; 4], [f64; 2])>;

/// The crossing actor's track, the exit lane line it crosses (point, yaw), and whether the
/// ego hit it.
/// Also checks the actor set off when the ego was `reaction_s` or 6 m from the collision
/// point `start_m` past the junction exit.
fn watch_crosser(
    route_id: &str,
    kind: &str,
    class_prefix: &str,
    start_m: f64,
    reaction_s: f64,
) -> (Track, [f64; 2], f64, bool) {
    let (ctx, route, sc) = b2d_route(route_id);
    let cfg = retyped(&sc[0], kind);
    let j = junction_of(&route, &cfg);
    let cl = ctx.map.next(&route[j.exit].waypoint, start_m)[0].location();
    let mut at_start: Option<(f64, f64)> = None;
    // The exit road's lane line (position, heading) the actor crosses.
    let exit = route[j.exit + 3].waypoint.transform;
    let line = [exit.location.x, exit.location.y];
    let mut track = Vec::new();
    let mut hit = false;
    let manager = run(&ctx, &route, &[cfg], CAREFUL, 60.0, |t| {
        if let Some(a) = t
            .world
            .scripted()
            .iter()
            .find(|a| a.type_id.starts_with(class_prefix))
        {
            track.push((t.world.time_s(), a.pose, a.velocity));
            hit |= a.hit;
            if at_start.is_none() && a.velocity != [0.0, 0.0] {
                let e = t.world.ego();
                at_start = Some(((e.x - cl.x).hypot(e.y - cl.y), e.speed_mps));
            }
        }
    });
    assert!(manager.outcomes()[0].triggered_s.is_some());
    let (d, v) = at_start.expect("the actor set off");
    let reach = 6.0_f64.max(reaction_s * v);
    assert!(
        d < reach + 0.1 && d > reach - 1.5,
        "{kind}: ego {d:.1} m from the collision point at {v:.1} m/s"
    );
    (track, line, exit.rotation.yaw, hit)
}

#[test]
fn vehicle_turning_route_cyclist_crosses_the_exit_road_from_the_right() {
    let (track, line, yaw, hit) = watch_crosser(
        "27494",
        "VehicleTurningRoute",
        "vehicle.diamondback.century",
        11.0,
        1.8,
    );
    assert!(!track.is_empty(), "the cyclist appeared");
    let lat: Vec<f64> = track
        .iter()
        .map(|(_, p, _)| lateral_of(line, yaw, p[0], p[1]))
        .collect();
    assert!(lat[0] > 2.0, "starts right of the exit lane: {:.1}", lat[0]);
    assert!(
        lat.iter().any(|&l| l < 0.0),
        "crossed the ego's exit lane: min {:.1}",
        lat.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    let v = track
        .iter()
        .map(|(_, _, v)| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    assert!((v - 1.8).abs() < 1e-6, "speed {v}");
    assert!(!hit, "the careful ego let it pass");
}

#[test]
fn vehicle_turning_route_pedestrian_after_a_right_turn_comes_from_the_far_side() {
    // Route 25968 turns right (Town07): the walker starts on the far (left) sidewalk.
    let (track, line, yaw, _) = watch_crosser(
        "25968",
        "VehicleTurningRoutePedestrian",
        "walker.pedestrian.",
        0.5,
        2.2,
    );
    assert!(!track.is_empty(), "the walker appeared");
    let lat: Vec<f64> = track
        .iter()
        .map(|(_, p, _)| lateral_of(line, yaw, p[0], p[1]))
        .collect();
    assert!(lat[0] < -2.0, "starts left of the exit lane: {:.1}", lat[0]);
    assert!(lat.iter().any(|&l| l > 0.0), "crossed the exit lane");
    let v = track
        .iter()
        .map(|(_, _, v)| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    assert!((v - 1.8).abs() < 1e-6, "speed {v}");
}

/// Ego and others' light states from the trigger on, with seconds since the trigger.
fn vanilla_lights(
    route_id: &str,
    kind: &str,
) -> (
    Vec<(f64, TrafficLightState, Vec<TrafficLightState>)>,
    priboot_sim::scenario::ScenarioOutcome,
) {
    let (ctx, route, sc) = b2d_route(route_id);
    let cfg = if sc[0].scenario_type == kind {
        sc[0].clone()
    } else {
        retyped(&sc[0], kind)
    };
    let j = junction_of(&route, &cfg);
    let probe = World::new(ctx.clone(), Default::default(), route[0].waypoint.transform);
    let (ego, others) = junction_lights(&probe, &route, &j);
    let mut seen = Vec::new();
    // Slow ego: it reaches the junction after the light phases.
    let slow = Driver {
        speed_mps: 1.5,
        careful: true,
    };
    let manager = run(&ctx, &route, &[cfg], slow, 40.0, |t| {
        if let Some(tr) = t.manager.outcomes()[0].triggered_s {
            seen.push((
                t.world.time_s() - tr,
                t.world.signals().lights[ego].state,
                states(t.world, &others),
            ));
        }
    });
    (seen, manager.outcomes()[0].clone())
}

#[test]
fn vanilla_signalized_turn_encounter_green_light_real_instances() {
    for id in ["25968", "25975"] {
        let (seen, o) = vanilla_lights(id, "VanillaSignalizedTurnEncounterGreenLight");
        // The watch sees the state after the step following the scenario's tick: allow a
        // tick of slack at the phase boundaries.
        for (t, e, others) in seen.iter().filter(|(t, _, _)| *t < 4.95) {
            assert_eq!(*e, Green, "{id}: ego at {t:.2}");
            assert!(others.iter().all(|&x| x == Red), "{id}: others at {t:.2}");
        }
        for (t, e, others) in seen.iter().filter(|(t, _, _)| (5.1..9.9).contains(t)) {
            assert_eq!(*e, Red, "{id}: ego at {t:.2}");
            assert!(others.iter().all(|&x| x == Red), "{id}: others at {t:.2}");
        }
        let end = o.ended_s.unwrap() - o.triggered_s.unwrap();
        assert!(
            (end - 10.0).abs() < 0.06,
            "{id}: ended {end:.2} s after the trigger"
        );
    }
}

#[test]
fn vanilla_signalized_turn_encounter_red_light_holds_the_ego_red_for_five_seconds() {
    let (seen, o) = vanilla_lights("25975", "VanillaSignalizedTurnEncounterRedLight");
    // Frozen until the ego is 10 m past the junction; then back to the cycle.
    let end = o.ended_s.expect("ended") - o.triggered_s.unwrap();
    assert!(end > 6.0, "{end}");
    for (t, e, others) in seen.iter().filter(|(t, _, _)| *t < end) {
        if *t < 4.95 {
            assert_eq!(*e, Red, "ego at {t:.2}");
        } else if *t > 5.1 {
            assert_eq!(*e, Green, "ego at {t:.2}");
        }
        assert!(others.iter().all(|&x| x == Red), "others at {t:.2}");
    }
}

#[test]
fn vanilla_non_signalized_turns_end_ten_metres_past_the_junction() {
    let (ctx, route, sc) = b2d_route("26458");
    for kind in [
        "VanillaNonSignalizedTurn",
        "VanillaNonSignalizedTurnEncounterStopsign",
    ] {
        let cfg = retyped(&sc[0], kind);
        let j = junction_of(&route, &cfg);
        let mut end_head = None;
        let mut actors = 0;
        run(&ctx, &route, &[cfg], CAREFUL, 60.0, |t| {
            actors = actors.max(t.world.scripted().len() + t.world.vehicles().len());
            if t.manager.outcomes()[0].ended_s.is_some() {
                end_head.get_or_insert(t.head);
            }
        });
        let h = end_head.expect("ended");
        let past = priboot_sim::scenario::junctions::geometry::route_distance(&route, j.exit, h);
        assert!(
            (9.0..13.0).contains(&past),
            "{kind}: ended {past:.1} m past the exit"
        );
        assert_eq!(actors, 0, "{kind} spawns nothing");
    }
}

#[test]
fn t_junction_real_instances_trigger_and_spawn_nothing() {
    for id in ["26458", "28035", "28048", "28111", "28154"] {
        let (ctx, route, sc) = b2d_route(id);
        let cfg = only(&sc, "T_Junction");
        let mut actors = 0;
        let manager = run(&ctx, &route, &[cfg], CAREFUL, 120.0, |t| {
            actors = actors.max(t.world.scripted().len() + t.world.vehicles().len());
        });
        let o = &manager.outcomes()[0];
        assert!(o.triggered_s.is_some(), "{id}: {o:?}");
        assert_eq!(actors, 0, "{id}");
        // The routes are shorter than T_Junction's 200 m drive: it runs until the route ends.
        let trig = nearest_route_index(&route, &sc[0].trigger.location);
        let left = priboot_sim::scenario::junctions::geometry::route_distance(
            &route,
            trig,
            route.len() - 1,
        );
        assert_eq!(
            o.ended_s.is_some(),
            left >= 200.0,
            "{id}: {left:.0} m after the trigger"
        );
        assert!(!o.timed_out);
    }
}

#[test]
fn every_type_of_the_family_is_implemented_and_bad_parameters_are_named() {
    for kind in [
        "BlockedIntersection",
        "PriorityAtJunction",
        "OppositeVehicleRunningRedLight",
        "OppositeVehicleTakingPriority",
        "VehicleTurningRoute",
        "VehicleTurningRoutePedestrian",
        "T_Junction",
        "VanillaNonSignalizedTurn",
        "VanillaNonSignalizedTurnEncounterStopsign",
        "VanillaSignalizedTurnEncounterGreenLight",
        "VanillaSignalizedTurnEncounterRedLight",
        "DynamicObjectCrossing",
        "ParkingCrossingPedestrian",
        "PedestrianCrossing",
    ] {
        assert!(priboot_sim::scenario::is_implemented(kind), "{kind}");
    }
    let (_, _, sc) = b2d_route("26944");
    let bad = with_direction(retyped(&sc[0], "OppositeVehicleRunningRedLight"), "up");
    let e = priboot_sim::scenario::build(&bad)
        .unwrap()
        .err()
        .expect("bad direction");
    assert!(e.to_string().contains("direction"), "{e}");
    let (_, _, sc) = b2d_route("24211");
    let mut bad = sc[0].clone();
    let angle = bad
        .params
        .iter_mut()
        .find(|p| p.name == "crossing_angle")
        .unwrap();
    angle.value = ParamValue::Number(95.0);
    let e = priboot_sim::scenario::build(&bad)
        .unwrap()
        .err()
        .expect("bad angle");
    assert!(
        e.to_string().contains("crossing_angle") && e.to_string().contains("95"),
        "{e}"
    );
}

#[test]
fn autopilot_in_traffic_runs_every_instance_on_our_towns_without_setup_errors() {
    let ids = [
        ("27494", "BlockedIntersection"),
        ("26944", "OppositeVehicleRunningRedLight"),
        ("24211", "DynamicObjectCrossing"),
        ("24224", "DynamicObjectCrossing"),
        ("24294", "ParkingCrossingPedestrian"),
        ("25863", "PedestrianCrossing"),
        ("27529", "PedestrianCrossing"),
        ("25968", "VanillaSignalizedTurnEncounterGreenLight"),
        ("25975", "VanillaSignalizedTurnEncounterGreenLight"),
        ("26458", "T_Junction"),
        ("28035", "T_Junction"),
        ("28048", "T_Junction"),
        ("28111", "T_Junction"),
        ("28154", "T_Junction"),
    ];
    let cfg = priboot_sim::RunConfig {
        world: priboot_sim::WorldConfig {
            vehicles: 12,
            walkers: 6,
            seed: 5,
            ..priboot_sim::WorldConfig::default()
        },
        ..priboot_sim::RunConfig::default()
    };
    for (id, kind) in ids {
        let (ctx, route, sc) = b2d_route(id);
        assert!(sc.iter().any(|s| s.scenario_type == kind), "{id}");
        let dense = priboot_routes::DenseRoute { points: route };
        let mut agent = priboot_agents::Autopilot::new();
        let run = priboot_sim::run_route_with(
            &ctx,
            &dense,
            &sc,
            &format!("RouteScenario_{id}_rep0"),
            0,
            &mut agent,
            &cfg,
            &mut priboot_sim::NoObserver,
        )
        .expect("run");
        assert!(run.skipped.is_empty(), "{id}: {:?}", run.skipped);
        for o in &run.scenarios {
            assert!(o.error.is_none(), "{id}: {o:?}");
            assert!(o.triggered_s.is_some(), "{id}: {o:?}");
        }
    }
}
