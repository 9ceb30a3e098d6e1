//! The obstacle family on real towns: each type is built and triggered where it can act
//! (the Bench2Drive instances on our towns, and two-way roads found on Town01 for the
//! TwoWays types that only appear on Town12/13), and its defining behaviour is checked.

mod common;

use common::{b2d_instance, config_at, empty_world, param, town};
use priboot_agents::Autopilot;
use priboot_criteria::ScenarioHook;
use priboot_map::{LaneType, Location, Map, Waypoint};
use priboot_routes::{DenseRoute, Param, ParamValue, RoutePlanner, RoutePoint, ScenarioConfig};
use priboot_sim::scenario::obstacles::parked::{self, ParkedVehicles};
use priboot_sim::scenario::support;
use priboot_sim::traffic::VehicleScript;
use priboot_sim::{
    run_route_with, Control, MapContext, RunConfig, ScenarioManager, TickObserver, TickRecord,
    World,
};
use std::sync::Arc;

/// The part of a route around a trigger: its keypoints from ~60 m before the keypoint
/// nearest the trigger to ~200 m after it.
fn route_part(ctx: &MapContext, keypoints: &[Location], trigger: &Location) -> DenseRoute {
    let k = keypoints
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = a.1.distance_2d(trigger);
            let db = b.1.distance_2d(trigger);
            da.total_cmp(&db)
        })
        .map(|(i, _)| i)
        .unwrap();
    let (mut lo, mut back) = (k, 0.0);
    while lo > 0 && back < 60.0 {
        back += keypoints[lo].distance_2d(&keypoints[lo - 1]);
        lo -= 1;
    }
    let (mut hi, mut ahead) = (k, 0.0);
    while hi + 1 < keypoints.len() && ahead < 200.0 {
        ahead += keypoints[hi].distance_2d(&keypoints[hi + 1]);
        hi += 1;
    }
    let mut pts = keypoints[lo..=hi].to_vec();
    // Routes that end soon after the trigger go on along the trigger's lane, so that the
    // ego can drive past the scenario's end point.
    let after: f64 = pts
        .windows(2)
        .skip(k - lo)
        .map(|w| w[0].distance_2d(&w[1]))
        .sum();
    if after < 180.0 {
        let wp = ctx
            .map
            .get_waypoint(*trigger, true, LaneType::DRIVING)
            .unwrap();
        if let Some(far) = [250.0, 200.0, 150.0]
            .iter()
            .find_map(|&d| support::ahead(&ctx.map, &wp, d))
        {
            pts.push(far.location());
        }
    }
    RoutePlanner::new(&*ctx.map).plan(&pts).expect("plan")
}

/// A route through `wp` from `before` metres behind to `after` metres ahead.
fn route_through(ctx: &MapContext, wp: &Waypoint, before: f64, after: f64) -> DenseRoute {
    let map = &*ctx.map;
    let a = [before, 0.5 * before, 5.0]
        .iter()
        .find_map(|&d| support::behind(map, wp, d))
        .expect("behind");
    let b = support::ahead(map, wp, after).expect("ahead");
    RoutePlanner::new(map)
        .plan(&[a.location(), wp.location(), b.location()])
        .expect("plan")
}

/// A lane −1 of a two-way road of Town01 (opposite lane +1 driving) with `room` metres
/// of lane ahead outside junctions, 40 m into the lane.
fn two_way_spot(map: &Map, room: f64) -> Waypoint {
    for (k, li) in map.lanes().iter().enumerate() {
        if li.lane_type != LaneType::DRIVING || li.lane_id != -1 || li.junction_id >= 0 {
            continue;
        }
        if li.s1 - li.s0 < room + 50.0 {
            continue;
        }
        let wp = map.waypoint_on_lane(k as u32, li.s0 + 40.0);
        let left = map.left_lane(&wp);
        if !left.is_some_and(|l| l.lane_type == LaneType::DRIVING && l.lane_id == 1) {
            continue;
        }
        if support::ahead(map, &wp, room).is_some_and(|w| w.road_id == wp.road_id) {
            return wp;
        }
    }
    panic!("no two-way spot");
}

/// A hand-made `kind` instance on a [`two_way_spot`] of Town01 with `room` metres ahead.
fn town01_instance(
    kind: &str,
    room: f64,
    params: Vec<Param>,
) -> (Arc<MapContext>, Waypoint, ScenarioConfig) {
    let ctx = town("Town01");
    let wp = two_way_spot(&ctx.map, room);
    let cfg = config_at(kind, &wp, params);
    (ctx, wp, cfg)
}

/// The opposite flow's gap, `from`..`to` metres.
fn frequency(from: f64, to: f64) -> Param {
    param("frequency", ParamValue::Interval { from, to })
}

/// World + scenario manager + route bookkeeping, ticked by the test.
struct Harness {
    world: World,
    manager: ScenarioManager,
    route: Vec<RoutePoint>,
    follower: priboot_sim::RouteFollower,
    /// Every hook sent so far, with its tick.
    hooks: Vec<(u64, ScenarioHook)>,
    ticks: u64,
}

impl Harness {
    fn new(ctx: &Arc<MapContext>, route: &DenseRoute, cfgs: &[ScenarioConfig]) -> Harness {
        let start = route.points[0].waypoint.transform;
        let world = World::new(Arc::clone(ctx), empty_world(), start);
        let (manager, skipped) = ScenarioManager::new(&route.points, cfgs, 3);
        assert!(skipped.is_empty(), "{skipped:?}");
        Harness {
            world,
            manager,
            route: route.points.clone(),
            follower: Default::default(),
            hooks: Vec::new(),
            ticks: 0,
        }
    }

    fn step(&mut self, mut control: Control) {
        self.follower.truncate(&self.route, self.world.ego());
        let hooks = self.manager.tick(
            &mut self.world,
            &self.route,
            self.follower.head,
            &mut control,
        );
        self.hooks
            .extend(hooks.iter().cloned().map(|h| (self.ticks, h)));
        self.world.step(control);
        self.ticks += 1;
    }

    /// The ego put on the route at arc length `s` (metres from the route start).
    fn place_ego(&mut self, s: f64) {
        let mut acc = 0.0;
        for w in self.route.windows(2) {
            let (a, b) = (w[0].location(), w[1].location());
            let seg = a.distance_2d(&b);
            if acc + seg >= s && seg > 1e-6 {
                let t = (s - acc) / seg;
                let yaw = (b.y - a.y).atan2(b.x - a.x).to_degrees();
                self.world
                    .set_ego_pose(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z, yaw);
                return;
            }
            acc += seg;
        }
    }

    /// Rides the ego along the route at `speed` m/s (teleported each tick) for `secs`,
    /// starting at arc length `from`; returns where it ended.
    fn ride(&mut self, from: f64, speed: f64, secs: f64) -> f64 {
        let mut s = from;
        for _ in 0..(secs * 20.0) as usize {
            self.place_ego(s);
            self.step(Control::brake(1.0));
            s += speed * 0.05;
        }
        s
    }

    fn wait(&mut self, at: f64, secs: f64) {
        self.ride(at, 0.0, secs);
    }

    /// A standing car on `wp`'s lane, handed to the traffic model as background traffic.
    fn background_car(&mut self, wp: &Waypoint) -> u64 {
        let (path, d) = support::lane_position(self.world.graph(), wp).unwrap();
        let id = self
            .world
            .spawn_scenario_vehicle(
                "vehicle.audi.a2",
                path,
                d,
                0.0,
                Vec::new(),
                VehicleScript::new(900),
            )
            .unwrap();
        self.world.release_vehicle(id);
        id
    }

    fn owned_by(&self, scenario: u32) -> Vec<&priboot_sim::ScriptedActor> {
        self.world
            .scripted()
            .iter()
            .filter(|a| a.owner == scenario)
            .collect()
    }

    fn switches(&self) -> Vec<bool> {
        self.hooks
            .iter()
            .filter_map(|(_, h)| match h {
                ScenarioHook::SwitchWrongDirectionTest(b) => Some(*b),
                _ => None,
            })
            .collect()
    }

    /// Arc length of the route point nearest to `loc`.
    fn route_s(&self, loc: &Location) -> f64 {
        let i = support::nearest_route_index(&self.route, loc);
        self.route[..=i]
            .windows(2)
            .map(|w| w[0].location().distance_2d(&w[1].location()))
            .sum()
    }
}

/// A test vehicle the traffic model drives, `back` metres behind `wp` on its lane.
fn follower_behind(h: &mut Harness, wp: &Waypoint, back: f64) -> u64 {
    let map = h.world.map();
    let start = support::behind(map, wp, back).expect("room behind");
    let (path, d) = support::lane_position(h.world.graph(), &start).expect("lane");
    h.world
        .spawn_scenario_vehicle(
            "vehicle.audi.a2",
            path,
            d,
            5.0,
            Vec::new(),
            VehicleScript::new(900),
        )
        .expect("spawn")
}

/// Drives a traffic vehicle up to the obstacles of scenario 0 and checks it queues behind
/// them without touching them. Returns its final gap to the nearest obstacle, metres.
fn queues_behind_obstacle(h: &mut Harness, trigger: &Waypoint, distance: f64) -> f64 {
    // Build the scenario with the ego out of the way (150 m straight behind the trigger,
    // within the 500 m build radius), then send a car down its lane.
    let t = trigger.transform;
    let f = t.forward();
    let l = t.location;
    h.world
        .set_ego_pose(l.x - 150.0 * f.x, l.y - 150.0 * f.y, l.z, t.rotation.yaw);
    h.step(Control::brake(1.0));
    let car = follower_behind(h, trigger, 10.0);
    let start_xy = h
        .world
        .vehicle(car)
        .map(|v| [v.pose[0], v.pose[1]])
        .unwrap();
    for _ in 0..(40.0 * 20.0) as usize {
        h.step(Control::brake(1.0));
        let v = h.world.vehicle(car).expect("still there");
        for a in h.owned_by(0) {
            assert!(!a.obb().overlaps(&v.obb()), "{} driven into", a.type_id);
        }
    }
    let v = h.world.vehicle(car).expect("still there");
    assert!(v.speed_mps < 0.05, "not stopped: {} m/s", v.speed_mps);
    let driven = (v.pose[0] - start_xy[0]).hypot(v.pose[1] - start_xy[1]);
    assert!(
        driven > distance - 30.0,
        "stopped after only {driven:.1} m (obstacle at {distance} m): {:?}",
        v.reason
    );
    let gap = h
        .owned_by(0)
        .iter()
        .filter(|a| a.blocks_traffic)
        .map(|a| (a.pose[0] - v.pose[0]).hypot(a.pose[1] - v.pose[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(gap < 12.0, "stopped {gap:.1} m from the obstacle");
    gap
}

fn type_count(h: &Harness, type_id: &str) -> usize {
    h.owned_by(0)
        .iter()
        .filter(|a| a.type_id == type_id)
        .count()
}

// ---------------------------------------------------------------------------------------
// Accident

/// Watches an autopilot run: how long it stood still near the police car.
#[derive(Default)]
struct Watch {
    police_seen: bool,
    crashed_cars: usize,
    stopped_near_s: f64,
    min_gap_m: f64,
}

impl TickObserver for Watch {
    fn on_tick(&mut self, r: &TickRecord<'_>) {
        let e = &r.snapshot.ego;
        let police = r
            .snapshot
            .actors
            .iter()
            .find(|a| a.type_id == "vehicle.dodge.charger_police_2020");
        if let Some(p) = police {
            self.police_seen = true;
            let gap = (p.pose.location.x - e.pose.location.x)
                .hypot(p.pose.location.y - e.pose.location.y);
            if self.min_gap_m == 0.0 || gap < self.min_gap_m {
                self.min_gap_m = gap;
            }
            if gap < 15.0 && r.speed_mps < 0.1 {
                self.stopped_near_s += 0.05;
            }
            let crashed = r
                .snapshot
                .actors
                .iter()
                .filter(|a| {
                    a.type_id.starts_with("vehicle.")
                        && a.id != p.id
                        && (a.pose.location.x - p.pose.location.x)
                            .hypot(a.pose.location.y - p.pose.location.y)
                            < 20.0
                })
                .count();
            self.crashed_cars = self.crashed_cars.max(crashed);
        }
    }
}

/// The Autopilot drives `dense` with scenario `cfg` in an empty world, watched.
fn autopilot_run(
    ctx: &Arc<MapContext>,
    dense: &DenseRoute,
    cfg: &ScenarioConfig,
    route_id: &str,
) -> (priboot_sim::RouteRun, Watch) {
    let run_cfg = RunConfig {
        world: empty_world(),
        ..RunConfig::default()
    };
    let mut watch = Watch::default();
    let run = run_route_with(
        ctx,
        dense,
        std::slice::from_ref(cfg),
        route_id,
        0,
        &mut Autopilot::new(),
        &run_cfg,
        &mut watch,
    )
    .expect("run");
    (run, watch)
}

#[test]
fn autopilot_stops_behind_the_town10hd_accident_until_the_scenario_timeout() {
    let (town_name, keypoints, cfg) = b2d_instance("24240", "Accident");
    let ctx = town(&town_name);
    let dense = route_part(&ctx, &keypoints, &cfg.trigger.location);
    assert!(
        dense.is_scenario_at_route(&cfg.trigger),
        "trigger off the route"
    );
    let (run, watch) = autopilot_run(&ctx, &dense, &cfg, "RouteScenario_24240_rep0");
    assert!(watch.police_seen && watch.crashed_cars == 2, "actors");
    // It waits behind the police car (a vehicle in its lane) and never drives into it.
    assert!(
        watch.min_gap_m > 4.0 && watch.min_gap_m < 12.0,
        "{}",
        watch.min_gap_m
    );
    assert!(watch.stopped_near_s > 200.0, "{}", watch.stopped_near_s);
    let rec = &run.record;
    // On this bend the police car stands 1 m right of the lane centre: creeping up to it,
    // BasicAgent's forward cone (0..90°) loses its rear corner and the ego touches it at
    // walking pace, then keeps pushing (the same geometry as CARLA's agent).
    assert!(rec.infractions.collisions_vehicle.len() <= 1, "{rec:#?}");
    assert_eq!(rec.infractions.scenario_timeouts.len(), 1, "{rec:#?}");
    // LB2.0 pauses the blocked test while the ScenarioTimeout runs.
    assert!(rec.infractions.vehicle_blocked.is_empty(), "{rec:#?}");
    let o = &run.scenarios[0];
    assert!(o.timed_out, "{o:?}");
    let (t0, t1) = (o.triggered_s.unwrap(), o.ended_s.unwrap());
    assert!((t1 - t0 - 240.0).abs() < 0.2, "{t0} {t1}");
    // Once the timeout removed the obstacle it drove on and finished the route.
    assert_eq!(rec.scores.score_route, 100.0, "{rec:#?}");
}

#[test]
fn autopilot_waits_behind_a_straight_road_accident_until_the_scenario_timeout() {
    let (ctx, wp, cfg) = town01_instance(
        "Accident",
        110.0,
        vec![param("distance", ParamValue::Integer(40))],
    );
    let dense = route_through(&ctx, &wp, 30.0, 140.0);
    let (run, watch) = autopilot_run(&ctx, &dense, &cfg, "RouteScenario_t_rep0");
    let rec = &run.record;
    assert!(watch.stopped_near_s > 230.0, "{}", watch.stopped_near_s);
    assert!(watch.min_gap_m > 4.9, "{}", watch.min_gap_m);
    // BasicAgent ignores vehicles whose centre is beyond 5 m + speed: standing still 5.1 m
    // (centre to centre) behind the offset police car it creeps on and touches it at
    // walking pace once (then the collision test's 5 m rule holds further events back).
    let touches = rec.infractions.collisions_vehicle.len();
    assert!(touches <= 1, "{rec:#?}");
    assert_eq!(rec.infractions.scenario_timeouts.len(), 1, "{rec:#?}");
    assert!(rec.infractions.vehicle_blocked.is_empty(), "{rec:#?}");
    assert_eq!(rec.status, "Completed", "{rec:#?}");
    // IP: x 0.70 for the scenario timeout, x 0.60 per vehicle collision (lb2_scoring §1.1).
    let ip = 0.7 * 0.6f64.powi(touches as i32);
    assert!((rec.scores.score_penalty - ip).abs() < 1e-9, "{rec:#?}");
}

#[test]
fn accident_police_lights_and_a_car_queues_behind_it() {
    let (ctx, wp, cfg) = town01_instance(
        "Accident",
        120.0,
        vec![param("distance", ParamValue::Integer(40))],
    );
    let dense = route_through(&ctx, &wp, 30.0, 150.0);
    let mut h = Harness::new(&ctx, &dense, &[cfg]);
    let gap = queues_behind_obstacle(&mut h, &wp, 40.0);
    assert!(gap > 2.0);
    let police: Vec<_> = h
        .owned_by(0)
        .into_iter()
        .filter(|a| a.type_id == "vehicle.dodge.charger_police_2020")
        .collect();
    assert_eq!(police.len(), 1);
    // Special1 | Special2 | Position.
    assert_eq!(police[0].light_state & 0x301, 0x301);
    assert_eq!(type_count(&h, "static.prop.warningaccident"), 1);
    // The warning sign stands beside the road, right of the ego lane's outer edge, at the
    // trigger point.
    let sign = h
        .owned_by(0)
        .into_iter()
        .find(|a| a.type_id == "static.prop.warningaccident")
        .unwrap()
        .pose;
    let t = wp.transform;
    let (sn, cs) = t.rotation.yaw.to_radians().sin_cos();
    let (dx, dy) = (sign[0] - t.location.x, sign[1] - t.location.y);
    let (along, right) = (cs * dx + sn * dy, -sn * dx + cs * dy);
    assert!(along.abs() < 1.0, "{along}");
    assert!(right > wp.lane_width / 2.0 && right < 8.0, "{right}");
    // Offset towards `direction` (right): 0.6 × lane_width / 2 right of the lane centre.
    let p = police[0].pose;
    let lp = h
        .world
        .graph()
        .locate(p[0], p[1], Some(p[3]), LaneType::DRIVING, 4.0)
        .unwrap();
    let expect = 0.6 * wp.lane_width / 2.0;
    assert!(
        (lp.lateral - expect).abs() < 0.15,
        "{} vs {expect}",
        lp.lateral
    );
}

#[test]
fn accident_start_leaves_space_in_front_of_the_ego() {
    let (ctx, wp, cfg) = town01_instance(
        "Accident",
        120.0,
        vec![param("distance", ParamValue::Integer(40))],
    );
    let dense = route_through(&ctx, &wp, 30.0, 150.0);
    let mut h = Harness::new(&ctx, &dense, &[cfg]);
    let s_trig = h.route_s(&wp.location());
    h.wait(s_trig - 25.0, 0.1);
    // A background car between the ego and the accident, and one on the opposite lane.
    let ahead = support::ahead(&ctx.map, &wp, 15.0).unwrap();
    let opposite = ctx.map.left_lane(&ahead).unwrap();
    let mut ids = Vec::new();
    for w in [ahead, opposite] {
        ids.push(h.background_car(&w));
    }
    h.wait(s_trig - 25.0, 1.0);
    assert!(ids.iter().all(|&id| h.world.vehicle(id).is_some()));
    assert!(h.manager.outcomes()[0].triggered_s.is_none());
    h.ride(s_trig - 3.0, 5.0, 1.0);
    assert!(h.manager.outcomes()[0].triggered_s.is_some());
    assert!(
        h.world.vehicle(ids[0]).is_none(),
        "the car in front was left there"
    );
    assert!(
        h.world.vehicle(ids[1]).is_some(),
        "the oncoming car was removed"
    );
}

#[test]
fn accident_two_ways_switches_the_wrong_direction_test_and_runs_an_opposite_flow() {
    let (ctx, wp, cfg) = town01_instance(
        "AccidentTwoWays",
        130.0,
        vec![
            param("distance", ParamValue::Integer(40)),
            frequency(20.0, 40.0),
        ],
    );
    let dense = route_through(&ctx, &wp, 30.0, 170.0);
    two_ways_run(&ctx, &dense, cfg, &wp, 40.0 + 16.0);
}

/// Drives up to the obstacle, waits, checks the opposite flow and the hooks, then drives
/// past the end point.
fn two_ways_run(
    ctx: &Arc<MapContext>,
    dense: &DenseRoute,
    cfg: ScenarioConfig,
    trigger: &Waypoint,
    obstacle_end_m: f64,
) -> Harness {
    let mut h = Harness::new(ctx, dense, &[cfg]);
    let s_trig = h.route_s(&trigger.location());
    // To 20 m behind the trigger, then to the trigger.
    let s = h.ride((s_trig - 20.0).max(0.0), 5.0, 4.2);
    assert!(
        h.manager.outcomes()[0].triggered_s.is_some(),
        "not triggered"
    );
    assert!(h.switches().is_empty(), "switched before the wait");
    // Stand 10 m behind the obstacle start (near it) for 12 s: wait 5 s, then the flow.
    let hold = s_trig + obstacle_end_m - 26.0;
    h.ride(s, 5.0, ((hold - s) / 5.0).max(0.0));
    let mut waited = 0.0;
    while h.switches().is_empty() && waited < 12.0 {
        h.wait(hold, 0.05);
        waited += 0.05;
    }
    assert_eq!(
        h.switches(),
        vec![false],
        "wrong-direction test not switched off"
    );
    // Not before the 5 s idle that follows the ego coming near (at or after the trigger).
    let switch_s = h
        .hooks
        .iter()
        .find(|(_, k)| matches!(k, ScenarioHook::SwitchWrongDirectionTest(false)))
        .map(|(t, _)| *t as f64 * 0.05)
        .unwrap();
    let trig_s = h.manager.outcomes()[0].triggered_s.unwrap();
    assert!(switch_s - trig_s >= 5.0 - 1e-6, "{switch_s} vs {trig_s}");
    // The flow has the opposite lane to itself: a background car appearing on it beyond
    // the ego's near sight is removed.
    let end = support::ahead(&ctx.map, trigger, obstacle_end_m).unwrap();
    let opp = ctx.map.left_lane(&end).unwrap();
    let up = support::behind(&ctx.map, &opp, 20.0).unwrap();
    let intruder = h.background_car(&up);
    h.wait(hold, 0.1);
    assert!(
        h.world.vehicle(intruder).is_none(),
        "background car kept on the flow lane"
    );
    h.wait(hold, 7.0);
    let ego_yaw = h.world.ego().yaw_deg;
    let oncoming: Vec<_> = h
        .world
        .vehicles()
        .iter()
        .filter(|v| v.script.as_ref().is_some_and(|s| s.owner == 0))
        .filter(|v| priboot_sim::lanes::angle_diff_deg(v.pose[3], ego_yaw + 180.0).abs() < 30.0)
        .collect();
    assert!(!oncoming.is_empty(), "no opposite flow");
    assert!(
        oncoming.iter().any(|v| v.speed_mps > 2.0),
        "flow not moving"
    );
    // Past the obstacle and 50 m more: the scenario ends, the test is back on.
    let _ = h.ride(hold, 8.0, (obstacle_end_m + 70.0 - (hold - s_trig)) / 8.0);
    let o = &h.manager.outcomes()[0];
    assert!(o.ended_s.is_some() && !o.timed_out, "{o:?}");
    assert_eq!(h.switches(), vec![false, true]);
    assert!(h.owned_by(0).is_empty(), "actors left after cleanup");
    h
}

// ---------------------------------------------------------------------------------------
// ParkedObstacle

#[test]
fn parked_obstacle_on_the_town06_bench2drive_route_blocks_its_lane() {
    let (town_name, keypoints, cfg) = b2d_instance("24757", "ParkedObstacle");
    let ctx = town(&town_name);
    let dense = route_part(&ctx, &keypoints, &cfg.trigger.location);
    assert!(dense.is_scenario_at_route(&cfg.trigger));
    let wp = support::trigger_waypoint(&ctx.map, &cfg).unwrap();
    let mut h = Harness::new(&ctx, &dense, std::slice::from_ref(&cfg));
    queues_behind_obstacle(&mut h, &wp, 43.0);
    let cars: Vec<_> = h
        .owned_by(0)
        .into_iter()
        .filter(|a| a.type_id.starts_with("vehicle."))
        .collect();
    assert_eq!(cars.len(), 1);
    // Hazard blinkers: LeftBlinker | RightBlinker.
    assert_eq!(cars[0].light_state & 0x60, 0x60);
    assert_eq!(type_count(&h, "static.prop.warningaccident"), 1);
}

#[test]
fn parked_obstacle_two_ways_on_town01() {
    let (ctx, wp, cfg) = town01_instance(
        "ParkedObstacleTwoWays",
        120.0,
        vec![
            param("distance", ParamValue::Integer(40)),
            frequency(25.0, 50.0),
        ],
    );
    let dense = route_through(&ctx, &wp, 30.0, 160.0);
    let h = two_ways_run(&ctx, &dense, cfg, &wp, 40.0);
    assert!(h.ticks > 0);
}

// ---------------------------------------------------------------------------------------
// ConstructionObstacle

fn construction_props_and_queue(route_id: &str) {
    let (town_name, keypoints, cfg) = b2d_instance(route_id, "ConstructionObstacle");
    let ctx = town(&town_name);
    let dense = route_part(&ctx, &keypoints, &cfg.trigger.location);
    assert!(
        dense.is_scenario_at_route(&cfg.trigger),
        "{route_id}: off the route"
    );
    let wp = support::trigger_waypoint(&ctx.map, &cfg).unwrap();
    let dist = cfg.param("distance").and_then(|p| p.as_f64()).unwrap();
    let mut h = Harness::new(&ctx, &dense, std::slice::from_ref(&cfg));
    queues_behind_obstacle(&mut h, &wp, dist - 5.0);
    assert_eq!(
        type_count(&h, "static.prop.constructioncone"),
        7,
        "{route_id}"
    );
    assert_eq!(type_count(&h, "static.prop.trafficwarning"), 1);
    assert_eq!(type_count(&h, "static.prop.warningconstruction"), 1);
    assert_eq!(type_count(&h, "static.prop.dirtdebris02"), 1);
    let debris = h
        .owned_by(0)
        .into_iter()
        .find(|a| a.type_id == "static.prop.dirtdebris02")
        .unwrap();
    assert!(!debris.collides);
}

#[test]
fn construction_obstacles_of_the_bench2drive_routes_close_their_lane() {
    // Town06 24367, Town04 24785 and 24795.
    for r in ["24367", "24785", "24795"] {
        construction_props_and_queue(r);
    }
}

#[test]
fn autopilot_drives_into_the_town06_construction_and_times_the_scenario_out() {
    // BasicAgent looks for vehicles and lights only: the arrow board is no hazard to it.
    let (town_name, keypoints, cfg) = b2d_instance("24367", "ConstructionObstacle");
    let ctx = town(&town_name);
    let dense = route_part(&ctx, &keypoints, &cfg.trigger.location);
    let run_cfg = RunConfig {
        world: empty_world(),
        ..RunConfig::default()
    };
    let run = run_route_with(
        &ctx,
        &dense,
        std::slice::from_ref(&cfg),
        "RouteScenario_24367_rep0",
        0,
        &mut Autopilot::new(),
        &run_cfg,
        &mut priboot_sim::NoObserver,
    )
    .expect("run");
    let rec = &run.record;
    assert_eq!(rec.infractions.collisions_layout.len(), 1, "{rec:#?}");
    assert!(
        rec.infractions.collisions_layout[0].contains("static.prop.trafficwarning"),
        "{rec:#?}"
    );
    assert_eq!(rec.infractions.scenario_timeouts.len(), 1, "{rec:#?}");
    assert!(rec.infractions.vehicle_blocked.is_empty(), "{rec:#?}");
    assert!(run.scenarios[0].timed_out);
}

#[test]
fn construction_two_ways_on_town01() {
    let (ctx, wp, cfg) = town01_instance(
        "ConstructionObstacleTwoWays",
        110.0,
        vec![param("distance", ParamValue::Integer(40))],
    );
    let dense = route_through(&ctx, &wp, 30.0, 160.0);
    two_ways_run(&ctx, &dense, cfg, &wp, 48.0);
}

// ---------------------------------------------------------------------------------------
// HazardAtSideLane

fn bicycles(h: &Harness) -> Vec<&priboot_sim::traffic::Vehicle> {
    h.world
        .vehicles()
        .iter()
        .filter(|v| v.script.as_ref().is_some_and(|s| s.owner == 0))
        .filter(|v| {
            let t = priboot_sim::blueprints::VEHICLES[v.blueprint].type_id;
            priboot_sim::scenario::obstacles::hazard::BICYCLE_MODELS.contains(&t)
        })
        .collect()
}

/// Triggers the instance, stands at the trigger while the bicycles ride, checks their
/// speed, offset and stop; then drives past them. Returns the harness.
fn hazard_run(route_id: &str, kind: &str) -> Harness {
    let (town_name, keypoints, cfg) = b2d_instance(route_id, kind);
    let ctx = town(&town_name);
    let dense = route_part(&ctx, &keypoints, &cfg.trigger.location);
    assert!(
        dense.is_scenario_at_route(&cfg.trigger),
        "{route_id}: off the route"
    );
    let speed = cfg.param("bicycle_speed").and_then(|p| p.as_f64()).unwrap() / 3.6;
    let drive = cfg
        .param("bicycle_drive_distance")
        .and_then(|p| p.as_f64())
        .unwrap();
    let wp = support::trigger_waypoint(&ctx.map, &cfg).unwrap();
    let mut h = Harness::new(&ctx, &dense, std::slice::from_ref(&cfg));
    let s_trig = h.route_s(&wp.location());
    h.wait(s_trig - 15.0, 2.0);
    let before: Vec<[f64; 2]> = bicycles(&h)
        .iter()
        .map(|v| [v.pose[0], v.pose[1]])
        .collect();
    assert_eq!(before.len(), 2, "{route_id}: bicycles");
    assert!(
        bicycles(&h).iter().all(|v| v.speed_mps < 0.01),
        "rode before the trigger"
    );
    let s = h.ride(s_trig - 15.0, 5.0, 3.2);
    // Ride: at their speed, ahead of the ego, near the right edge of the lane.
    h.wait(s, 8.0);
    for v in bicycles(&h) {
        assert!(
            (v.speed_mps - speed).abs() < 0.25,
            "{} vs {speed}",
            v.speed_mps
        );
        let lp = h
            .world
            .graph()
            .locate(
                v.pose[0],
                v.pose[1],
                Some(v.pose[3]),
                LaneType::DRIVING,
                4.0,
            )
            .unwrap();
        let expect = 0.55 * wp.lane_width / 2.0;
        assert!(
            (lp.lateral - expect).abs() < 0.2,
            "{} vs {expect}",
            lp.lateral
        );
    }
    // Stop `bicycle_drive_distance` ahead along the lane (CARLA's `next(distance)`, in
    // road s: on a bend far from the reference line the path is longer than that).
    h.wait(s, 1.3 * drive / speed + 5.0);
    for (v, b) in bicycles(&h).iter().zip(&before) {
        assert!(v.speed_mps < 0.01);
        let start = ctx
            .map
            .get_waypoint(
                Location::new(b[0], b[1], v.pose[2]),
                true,
                LaneType::DRIVING,
            )
            .unwrap();
        let target = support::ahead(&ctx.map, &start, drive).unwrap().location();
        let off = (v.pose[0] - target.x).hypot(v.pose[1] - target.y);
        assert!(off < 3.5, "stopped {off:.1} m from its target");
    }
    h
}

#[test]
fn hazard_at_side_lane_bicycles_on_town04_ride_and_stop() {
    let mut h = hazard_run("25300", "HazardAtSideLane");
    assert!(h.switches().is_empty());
    // Past the last bicycle and 50 m more: done.
    let last = bicycles(&h).last().map(|v| v.pose).unwrap();
    let s_last = h.route_s(&Location::new(last[0], last[1], last[2]));
    h.ride(s_last - 5.0, 10.0, 7.0);
    let o = &h.manager.outcomes()[0];
    assert!(o.ended_s.is_some() && !o.timed_out, "{o:?}");
}

#[test]
fn hazard_at_side_lane_two_ways_on_town07_and_town04() {
    for r in ["24258", "25951"] {
        let mut h = hazard_run(r, "HazardAtSideLaneTwoWays");
        assert_eq!(h.switches(), vec![false], "{r}");
        let ego_yaw = h.world.ego().yaw_deg;
        let oncoming = h
            .world
            .vehicles()
            .iter()
            .filter(|v| v.script.as_ref().is_some_and(|s| s.owner == 0))
            .filter(|v| priboot_sim::lanes::angle_diff_deg(v.pose[3], ego_yaw + 180.0).abs() < 40.0)
            .count();
        assert!(oncoming > 0, "{r}: no opposite flow");
        let last = bicycles(&h).last().map(|v| v.pose).unwrap();
        let s_last = h.route_s(&Location::new(last[0], last[1], last[2]));
        h.ride(s_last - 5.0, 10.0, 7.0);
        assert!(h.manager.outcomes()[0].ended_s.is_some(), "{r}");
        assert_eq!(h.switches(), vec![false, true], "{r}");
    }
}

// ---------------------------------------------------------------------------------------
// VehicleOpensDoorTwoWays

#[test]
fn vehicle_opens_door_into_the_ego_lane_when_the_ego_is_10_m_away() {
    let (ctx, wp, cfg) = town01_instance(
        "VehicleOpensDoorTwoWays",
        110.0,
        vec![param("distance", ParamValue::Integer(40))],
    );
    let dense = route_through(&ctx, &wp, 30.0, 160.0);
    let mut h = Harness::new(&ctx, &dense, &[cfg]);
    let s_trig = h.route_s(&wp.location());
    let front = support::ahead(&ctx.map, &wp, 40.0).unwrap();
    let s_front = h.route_s(&front.location());
    let s = h.ride(s_trig - 10.0, 5.0, 3.0);
    let car = |h: &Harness| {
        h.owned_by(0)
            .into_iter()
            .find(|a| a.type_id.starts_with("vehicle."))
            .cloned()
            .expect("parked car")
    };
    let closed = car(&h);
    // Up to 12 m from the door point: still closed (the teleported ego has no speed, so
    // only the 10 m rule can open it).
    let s = h.ride(s, 5.0, (s_front - 12.0 - s) / 5.0);
    let c = car(&h);
    assert_eq!(c.extent, closed.extent);
    assert_eq!(h.switches(), Vec::<bool>::new());
    // Within 10 m: it opens over a second.
    let s = h.ride(s, 5.0, 0.6);
    h.wait(s, 1.5);
    let open = car(&h);
    let grow = open.extent[1] - closed.extent[1];
    assert!((grow - 0.45).abs() < 1e-6, "{grow}");
    // The box's inner edge is now 0.9 m further into the road, inside the ego lane.
    let lane = |p: [f64; 4]| {
        let lp = h
            .world
            .graph()
            .locate(
                p[0],
                p[1],
                Some(wp.transform.rotation.yaw),
                LaneType::DRIVING,
                6.0,
            )
            .unwrap();
        lp.lateral
    };
    let inner_closed = lane(closed.pose) - closed.extent[1];
    let inner_open = lane(open.pose) - open.extent[1];
    assert!(
        (inner_closed - inner_open - 0.9).abs() < 0.05,
        "{inner_closed} {inner_open}"
    );
    assert!(
        inner_open < wp.lane_width / 2.0,
        "door does not reach the ego lane: {inner_open}"
    );
    // 5 s later: the opposite flow and the switch.
    h.wait(s, 5.0);
    assert_eq!(h.switches(), vec![false]);
    let flow = h
        .world
        .vehicles()
        .iter()
        .filter(|v| v.script.as_ref().is_some_and(|s| s.owner == 0))
        .count();
    assert!(flow > 0, "no opposite flow");
    h.ride(s, 8.0, 90.0 / 8.0);
    assert!(h.manager.outcomes()[0].ended_s.is_some());
    assert_eq!(h.switches(), vec![false, true]);
}

// ---------------------------------------------------------------------------------------
// InvadingTurn

#[test]
fn invading_turn_flow_cuts_into_the_ego_lane_beside_cones() {
    let (ctx, wp, cfg) = town01_instance(
        "InvadingTurn",
        140.0,
        vec![
            param("distance", ParamValue::Integer(80)),
            param("offset", ParamValue::Number(0.4)),
        ],
    );
    let dense = route_through(&ctx, &wp, 30.0, 150.0);
    let mut h = Harness::new(&ctx, &dense, &[cfg]);
    let s_trig = h.route_s(&wp.location());
    let s = h.ride(s_trig - 5.0, 5.0, 1.2);
    assert!(h.manager.outcomes()[0].triggered_s.is_some());
    let cones = type_count(&h, "static.prop.constructioncone");
    assert_eq!(cones, 8, "cones over half of 80 m, every 5 m");
    h.wait(s, 6.0);
    let ego_yaw = h.world.ego().yaw_deg;
    let lw = wp.lane_width;
    let mut seen = 0;
    for v in h.world.vehicles() {
        if v.script.as_ref().is_none_or(|s| s.owner != 0) {
            continue;
        }
        assert!(priboot_sim::lanes::angle_diff_deg(v.pose[3], ego_yaw + 180.0).abs() < 30.0);
        // Shifted left of its travel by offset + w/2 − 0.7.
        let off = v.script.as_ref().unwrap().lateral_offset_m;
        assert!((off + (0.4 + lw / 2.0 - 0.7)).abs() < 1e-9, "{off}");
        // Its left side is over the centre line, in the ego lane.
        let half_w = priboot_sim::blueprints::VEHICLES[v.blueprint].extent[1];
        assert!(off.abs() + half_w > lw / 2.0 + 0.3, "{off} {half_w}");
        seen += 1;
    }
    assert!(seen >= 1, "no invading flow");
    // Past the source point: done.
    h.ride(s, 10.0, 12.0);
    let o = &h.manager.outcomes()[0];
    assert!(o.ended_s.is_some() && !o.timed_out, "{o:?}");
    assert!(h.owned_by(0).is_empty());
}

// ---------------------------------------------------------------------------------------
// Parked vehicles along parking lanes

#[test]
fn parked_vehicles_fill_town07_parking_lanes_near_the_route() {
    let ctx = town("Town07");
    let map = &*ctx.map;
    let slots = parked::map_slots(map, 5);
    assert!(!slots.is_empty(), "Town07 has Parking lanes");
    // Slots 6 m apart along their lane, on Parking lanes.
    for s in &slots {
        let wp = map
            .get_waypoint(
                Location::new(s.pose[0], s.pose[1], s.pose[2]),
                true,
                LaneType::PARKING,
            )
            .unwrap();
        assert!(
            wp.location()
                .distance_2d(&Location::new(s.pose[0], s.pose[1], 0.0))
                < 0.5
        );
    }
    // A route along the first parking lane's road.
    let slot = slots[slots.len() / 2];
    let near = map
        .get_waypoint(
            Location::new(slot.pose[0], slot.pose[1], slot.pose[2]),
            true,
            LaneType::DRIVING,
        )
        .unwrap();
    let dense = route_through(&ctx, &near, 40.0, 40.0);
    // A scenario that parks its own car there keeps a 10 m clearance.
    let door = config_at("VehicleOpensDoorTwoWays", &near, vec![]);
    let mut pv = ParkedVehicles::new(map, &dense.points, &[], 5);
    let near_route = pv.pending().len();
    assert!(near_route > 0);
    for s in pv.pending() {
        let d = dense
            .points
            .iter()
            .map(|p| {
                p.location()
                    .distance_2d(&Location::new(s.pose[0], s.pose[1], 0.0))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(d < 100.0 + 10.0, "slot {d:.0} m from the route");
    }
    let mut world = World::new(
        Arc::clone(&ctx),
        empty_world(),
        dense.points[0].waypoint.transform,
    );
    let n = pv.update(&mut world);
    assert_eq!(n, pv.spawned.len());
    assert!(n > 0 && n <= near_route);
    for id in &pv.spawned {
        let a = world.scripted().iter().find(|a| a.id == *id).unwrap();
        assert_eq!(a.owner, parked::PARKED_OWNER);
        assert!(a.type_id.starts_with("vehicle.") && !a.blocks_traffic);
        let d = (a.pose[0] - world.ego().x).hypot(a.pose[1] - world.ego().y);
        assert!(d < parked::SPAWN_DISTANCE_M);
    }
    // Same seed, same cars; an occupied position keeps its surroundings free.
    let mut pv2 = ParkedVehicles::new(map, &dense.points, &[], 5);
    let mut w2 = World::new(
        Arc::clone(&ctx),
        empty_world(),
        dense.points[0].waypoint.transform,
    );
    pv2.occupy(Location::new(slot.pose[0], slot.pose[1], slot.pose[2]));
    pv2.update(&mut w2);
    assert!(pv2.spawned.len() < n);
    for a in w2.scripted() {
        let d = (a.pose[0] - slot.pose[0]).hypot(a.pose[1] - slot.pose[1]);
        assert!(d >= parked::SCENARIO_CLEARANCE_M - 1e-9, "{d}");
    }
    let _ = door;
}
