//! The cut-in family on real towns: HardBreakRoute, ControlLoss and StaticCutIn on their
//! Bench2Drive instances; ParkingCutIn, HighwayCutIn, ParkingExit and
//! YieldToEmergencyVehicle on hand-made instances on Town04's highway (whose 3.5 m
//! shoulders stand in for parking lanes: our towns have no usable Parking lane).

mod common;

use common::{bench2drive, config_at, param, seeded_empty_world, town};
use priboot_agents::Autopilot;
use priboot_map::{LaneType, Location, Waypoint};
use priboot_routes::{DenseRoute, ParamValue, RoutePlanner, RoutePoint, ScenarioConfig};
use priboot_sim::scenario::ScenarioManager;
use priboot_sim::{
    run_route_with, Agent, Control, MapContext, Observation, RouteFollower, RunConfig,
    TickObserver, TickRecord, World, WorldConfig, DT_S,
};
use priboot_snapshot::{ActorClass, WorldSnapshot};
use std::sync::Arc;

/// A Bench2Drive route of ours by id: (town, its scenarios, keypoints).
fn b2d_route(id: &str) -> (String, Vec<ScenarioConfig>, Vec<Location>) {
    let r = bench2drive().route(id).expect("route id");
    (r.town.clone(), r.scenarios.clone(), r.keypoints.clone())
}

fn plan(ctx: &MapContext, keypoints: &[Location]) -> DenseRoute {
    RoutePlanner::new(&*ctx.map).plan(keypoints).expect("plan")
}

fn config(kind: &str, at: &Waypoint, params: Vec<(&str, ParamValue)>) -> ScenarioConfig {
    let params = params.into_iter().map(|(n, v)| param(n, v)).collect();
    config_at(kind, at, params)
}

fn wp_at(ctx: &MapContext, x: f64, y: f64) -> Waypoint {
    ctx.map
        .get_waypoint(Location::new(x, y, 0.0), true, LaneType::DRIVING)
        .expect("driving lane")
}

/// The route runner's loop, open: agent → scenarios → world, with the world at hand.
struct Drive {
    world: World,
    manager: ScenarioManager,
    follower: RouteFollower,
    points: Vec<RoutePoint>,
    snap: WorldSnapshot,
    started: bool,
}

/// What one tick did to the ego's control.
struct Tick {
    agent: Control,
    applied: Control,
}

impl Drive {
    fn new(
        ctx: &Arc<MapContext>,
        route: &DenseRoute,
        cfgs: &[ScenarioConfig],
        w: WorldConfig,
    ) -> Drive {
        let start = route.points[0].waypoint.transform;
        let world = World::new(Arc::clone(ctx), w.clone(), start);
        let (manager, skipped) = ScenarioManager::new(&route.points, cfgs, w.seed);
        assert!(skipped.is_empty(), "{skipped:?}");
        let snap = world.snapshot();
        Drive {
            world,
            manager,
            follower: RouteFollower::default(),
            points: route.points.clone(),
            snap,
            started: false,
        }
    }

    fn tick(&mut self, agent: &mut dyn Agent) -> Tick {
        if self.world.frame() == 0 && !self.started {
            agent.setup(&self.points);
            self.started = true;
        }
        self.follower.truncate(&self.points, self.world.ego());
        self.world.snapshot_into(&mut self.snap);
        self.snap.route = self
            .follower
            .remaining(&self.points)
            .iter()
            .take(120)
            .map(|p| p.location().into())
            .collect();
        let control = {
            let obs = Observation {
                world: &self.world,
                snapshot: &self.snap,
                ego: self.world.ego(),
                route: self.follower.remaining(&self.points),
                command: self.follower.command(&self.points),
                target_point: self.follower.target_point(&self.points, self.world.ego()),
                speed_limit_kmh: priboot_sim::runner::ego_speed_limit_kmh(&self.world),
                block_time_s: self.follower.block_time_s,
                speed_mps: self.follower.speed_mps,
                time_s: self.world.time_s(),
                bev: None,
                masks: None,
            };
            agent.run_step(&obs)
        };
        self.follower.update_block_time(DT_S);
        let mut applied = control;
        self.manager.tick(
            &mut self.world,
            &self.points,
            self.follower.head,
            &mut applied,
        );
        self.world.step(applied);
        self.follower.update_speed(self.world.ego(), DT_S);
        Tick {
            agent: control,
            applied,
        }
    }

    fn running(&self) -> bool {
        !self.manager.running().is_empty()
    }

    fn ended(&self) -> bool {
        self.manager
            .outcomes()
            .iter()
            .all(|o| o.ended_s.is_some() || o.error.is_some())
    }
}

/// Longitudinal / lateral offset of (x, y) from the ego (x forward, y right).
fn ego_frame(w: &World, x: f64, y: f64) -> (f64, f64) {
    let e = w.ego();
    let (s, c) = e.yaw_deg.to_radians().sin_cos();
    let (dx, dy) = (x - e.x, y - e.y);
    (c * dx + s * dy, -s * dx + c * dy)
}

/// Scripted vehicles of the scenarios, by id.
fn scripted_vehicles(w: &World) -> Vec<(u64, [f64; 4], f64)> {
    w.scripted()
        .iter()
        .filter(|a| a.type_id.starts_with("vehicle."))
        .map(|a| (a.id, a.pose, a.velocity[0].hypot(a.velocity[1])))
        .collect()
}

// ---------------------------------------------------------------- HardBreakRoute

/// Puts a background vehicle on the route `ahead_m` metres from its start.
fn background_vehicle_ahead(d: &mut Drive, ahead_m: f64) -> u64 {
    let mut acc = 0.0;
    let mut k = 0;
    while k + 1 < d.points.len() && acc < ahead_m {
        let (p, q) = (d.points[k].location(), d.points[k + 1].location());
        acc += (q.x - p.x).hypot(q.y - p.y);
        k += 1;
    }
    let g = d.world.graph();
    let path = g.path_of_lane(d.points[k].waypoint.lane_index).unwrap();
    let dd = g.path(path).d_at_road_s(d.points[k].waypoint.s);
    let script = priboot_sim::traffic::VehicleScript::new(999);
    let id = d
        .world
        .spawn_scenario_vehicle("vehicle.toyota.prius", path, dd, 8.0, Vec::new(), script)
        .unwrap();
    d.world.release_vehicle(id); // plain background traffic from now on
    id
}

fn hard_break_on(route_id: &str) {
    let (town_name, cfgs, keypoints) = b2d_route(route_id);
    let ctx = town(&town_name);
    let route = plan(&ctx, &keypoints);
    assert_eq!(cfgs[0].scenario_type, "HardBreakRoute");
    let mut d = Drive::new(&ctx, &route, &cfgs, seeded_empty_world(3));
    let lead = background_vehicle_ahead(&mut d, 45.0);
    let mut agent = Autopilot::new();
    let mut trigger_s = None;
    let mut speed_at_trigger = 0.0;
    let mut max_decel: f64 = 0.0;
    let mut stopped_by_8s = false;
    let mut resumed = false;
    let mut last_speed = d.world.vehicle(lead).unwrap().speed_mps;
    for _ in 0..20 * 40 {
        d.tick(&mut agent);
        let t = d.world.time_s();
        let Some(v) = d.world.vehicle(lead) else {
            panic!("{route_id}: lead vehicle gone at {t} s");
        };
        if trigger_s.is_none() && d.running() {
            trigger_s = Some(t);
            speed_at_trigger = v.speed_mps;
            let (ahead, _) = ego_frame(&d.world, v.pose[0], v.pose[1]);
            assert!(ahead > 0.0, "the lead vehicle is in front at the trigger");
        }
        if let Some(t0) = trigger_s {
            max_decel = max_decel.max((last_speed - v.speed_mps) / DT_S);
            let since = t - t0;
            if (8.0..9.5).contains(&since) {
                stopped_by_8s |= v.speed_mps < 0.05;
                // Still a background vehicle for the minimum-speed criterion.
                let bg: Vec<f64> = d.world.background_speeds().collect();
                assert!(
                    bg.len() == 1 && bg[0] < 0.5,
                    "{route_id}: background speeds {bg:?}"
                );
            }
            if since > 10.5 && v.speed_mps > 2.0 {
                resumed = true;
                break;
            }
        }
        last_speed = v.speed_mps;
    }
    assert!(
        trigger_s.is_some(),
        "{route_id}: never triggered; ego {:?} outcomes {:?}",
        d.world.ego(),
        d.manager.outcomes()
    );
    assert!(
        speed_at_trigger > 3.0,
        "{route_id}: lead moving at the trigger ({speed_at_trigger})"
    );
    assert!(
        max_decel > 6.0,
        "{route_id}: hard braking, got {max_decel} m/s²"
    );
    assert!(
        stopped_by_8s,
        "{route_id}: lead stands still during the 10 s"
    );
    assert!(resumed, "{route_id}: lead drives on after 10 s");
}

#[test]
fn hard_break_route_town01_front_vehicle_brakes_hard_then_resumes() {
    hard_break_on("24781");
}

#[test]
fn hard_break_route_town10hd_front_vehicle_brakes_hard_then_resumes() {
    hard_break_on("24330");
}

#[test]
fn hard_break_route_town04_front_vehicle_brakes_hard_then_resumes() {
    hard_break_on("26406");
}

// ---------------------------------------------------------------- ControlLoss

/// Runs a ControlLoss instance; returns the applied controls and the number of noisy ticks.
fn control_loss_on(route_id: &str, seed: u64) -> (Vec<Control>, usize) {
    let (town_name, cfgs, keypoints) = b2d_route(route_id);
    let ctx = town(&town_name);
    let route = plan(&ctx, &keypoints);
    assert_eq!(cfgs[0].scenario_type, "ControlLoss");
    let mut d = Drive::new(&ctx, &route, &cfgs, seeded_empty_world(seed));
    let mut agent = Autopilot::new();
    let mut applied = Vec::new();
    let mut noisy = 0;
    let mut near_debris = [0usize; 3];
    let mut throttle_noise = [0.0f64; 3];
    let mut seen_debris = false;
    for _ in 0..20 * 30 {
        let debris: Vec<_> = d
            .world
            .scripted()
            .iter()
            .filter(|a| a.type_id.starts_with("static.prop.dirtdebris"))
            .map(|a| (a.pose, a.collides))
            .collect();
        if !debris.is_empty() {
            seen_debris = true;
            assert_eq!(debris.len(), 3, "three debris props");
            assert!(debris.iter().all(|(_, c)| !c), "debris does not collide");
        }
        let e = *d.world.ego();
        let near = debris
            .iter()
            .position(|(p, _)| (p[0] - e.x).hypot(p[1] - e.y) < 2.0);
        let running_before = d.running();
        let t = d.tick(&mut agent);
        let changed = t.applied != t.agent;
        if changed {
            noisy += 1;
            let k = near.unwrap_or_else(|| panic!("{route_id}: noise away from the debris"));
            near_debris[k] += 1;
            throttle_noise[k] += t.applied.throttle - t.agent.throttle;
            // The quirk: steer clamped to [0, 1] on noisy ticks.
            assert!((0.0..=1.0).contains(&t.applied.steer));
        } else {
            assert!(
                near.is_none() || !running_before,
                "{route_id}: no noise near debris"
            );
        }
        applied.push(t.applied);
        if d.ended() && seen_debris {
            break;
        }
    }
    assert!(seen_debris, "{route_id}: debris spawned");
    assert!(
        near_debris.iter().all(|&n| n > 0),
        "{route_id}: noise at each debris {near_debris:?}"
    );
    (applied, noisy)
}

#[test]
fn control_loss_noise_only_near_debris_on_three_real_routes() {
    for id in ["24841", "24784", "24340"] {
        let (_, noisy) = control_loss_on(id, 5);
        assert!(noisy >= 6, "{id}: {noisy} noisy ticks");
    }
}

#[test]
fn control_loss_noise_is_seeded() {
    let (a, _) = control_loss_on("24841", 5);
    let (b, _) = control_loss_on("24841", 5);
    let (c, _) = control_loss_on("24841", 6);
    assert_eq!(a, b, "same seed, same perturbed controls");
    assert_ne!(a, c, "another seed, other noise");
}

// ---------------------------------------------------------------- cut-ins

/// Watches the scripted car that starts moving: true once it stands in the ego's lane
/// (|lateral| < 0.5 m of the ego's lane centre, heading along it) ahead of the ego within
/// `max_ahead_m`. Returns (cut-in seen, ego collided with it).
fn watch_cut_in(
    d: &mut Drive,
    agent: &mut dyn Agent,
    ticks: usize,
    max_ahead_m: f64,
) -> (bool, Option<u64>) {
    let mut mover: Option<u64> = None;
    let mut seen = false;
    for _ in 0..ticks {
        d.tick(agent);
        if mover.is_none() {
            mover = scripted_vehicles(&d.world)
                .into_iter()
                .find(|(_, _, v)| *v > 0.5)
                .map(|(id, _, _)| id);
        }
        if let (Some(id), Some(lane)) = (mover, d.world.ego_lane()) {
            if let Some(a) = d.world.scripted().iter().find(|a| a.id == id) {
                let g = d.world.graph();
                let here = g.locate(
                    a.pose[0],
                    a.pose[1],
                    Some(a.pose[3]),
                    LaneType::DRIVING,
                    3.0,
                );
                let (ahead, _) = ego_frame(&d.world, a.pose[0], a.pose[1]);
                let same_lane = here.is_some_and(|h| {
                    h.lateral.abs() < 0.5
                        && (h.path == lane.path || g.path(lane.path).next.contains(&h.path))
                });
                if same_lane && ahead > 0.0 && ahead < max_ahead_m {
                    if !seen && std::env::var_os("CUTINS_DEBUG").is_some() {
                        eprintln!(
                            "cut-in at t={:.2}: {ahead:.1} m ahead, ego {:.1} m/s, car {:.1} m/s",
                            d.world.time_s(),
                            d.world.ego().speed_mps,
                            a.velocity[0].hypot(a.velocity[1])
                        );
                    }
                    seen = true;
                }
            }
        }
        if seen && d.ended() {
            break;
        }
    }
    (seen, mover)
}

#[test]
fn static_cut_in_town06_queue_then_one_car_cuts_into_the_ego_lane() {
    let (town_name, cfgs, keypoints) = b2d_route("25358");
    let ctx = town(&town_name);
    let route = plan(&ctx, &keypoints);
    assert_eq!(cfgs[0].scenario_type, "StaticCutIn");
    let mut d = Drive::new(&ctx, &route, &cfgs, seeded_empty_world(2));
    let mut agent = Autopilot::new();
    // Until the trigger there is no queue; at the trigger six stopped cars appear beside
    // the ego lane, 11 m apart.
    let mut queue = Vec::new();
    for _ in 0..20 * 20 {
        d.tick(&mut agent);
        queue = scripted_vehicles(&d.world);
        if !queue.is_empty() {
            break;
        }
    }
    assert_eq!(queue.len(), 6, "2 behind + the cut-in car + 3 in front");
    assert!(queue.iter().all(|(_, _, v)| *v == 0.0));
    let trig = wp_at(&ctx, cfgs[0].trigger.location.x, cfgs[0].trigger.location.y);
    for w in queue.windows(2) {
        let (a, b) = (w[0].1, w[1].1);
        let gap = (a[0] - b[0]).hypot(a[1] - b[1]);
        // 11 m along the lane; the chord is shorter where the lane bends.
        assert!(gap > 10.0 && gap < 11.2, "gap {gap}");
    }
    for (_, p, _) in &queue {
        let lane = wp_at(&ctx, p[0], p[1]);
        assert_ne!(
            lane.lane_id, trig.lane_id,
            "the queue stands in the side lane"
        );
        assert_eq!(lane.lane_id.signum(), trig.lane_id.signum());
    }
    let (seen, mover) = watch_cut_in(&mut d, &mut agent, 20 * 30, 40.0);
    assert_eq!(
        mover,
        Some(queue[2].0),
        "the third car of the queue cuts in"
    );
    assert!(
        seen,
        "the cut-in car ends up in the ego lane ahead of the ego"
    );
}

/// Town04's eastern highway (road 40), driving towards −x: lanes −1..−4 and a 3.5 m shoulder.
fn town04_highway() -> (Arc<MapContext>, Waypoint) {
    let ctx = town("Town04");
    let outer = wp_at(&ctx, -150.0, 5.8);
    assert_eq!((outer.road_id, outer.lane_id), (40, -4), "{outer:?}");
    let shoulder = ctx.map.right_lane(&outer).expect("shoulder");
    assert!(shoulder.lane_type == LaneType::SHOULDER && shoulder.lane_width > 3.0);
    (ctx, outer)
}

fn along(ctx: &MapContext, wp: &Waypoint, d: f64) -> Waypoint {
    if d >= 0.0 {
        ctx.map.next(wp, d)[0]
    } else {
        ctx.map.previous(wp, -d)[0]
    }
}

#[test]
fn parking_cut_in_town04_parked_car_pulls_into_the_ego_lane() {
    let (ctx, outer) = town04_highway();
    let trigger = along(&ctx, &outer, 20.0);
    let cfg = config("ParkingCutIn", &trigger, vec![]);
    let end = along(&ctx, &trigger, 130.0);
    let route = plan(&ctx, &[outer.location(), end.location()]);
    let mut d = Drive::new(&ctx, &route, &[cfg], seeded_empty_world(4));
    let mut agent = Autopilot::new();
    d.tick(&mut agent);
    let parked = scripted_vehicles(&d.world);
    assert_eq!(parked.len(), 2, "blocker and cut-in car parked");
    for (_, p, _) in &parked {
        let lane = ctx
            .map
            .get_waypoint(Location::new(p[0], p[1], 0.0), true, LaneType::ANY)
            .unwrap();
        assert_eq!(
            lane.lane_type,
            LaneType::SHOULDER,
            "parked on the side lane"
        );
    }
    let (seen, mover) = watch_cut_in(&mut d, &mut agent, 20 * 30, 30.0);
    assert_eq!(
        mover,
        Some(parked[1].0),
        "the car 35 m past the trigger pulls out"
    );
    assert!(
        seen,
        "the cut-in car ends up in the ego lane ahead of the ego"
    );
}

/// Town04's on-ramp (road 23) that joins lane −4 of road 41 after the junction at x ≈ −400.
fn town04_ramp_start(ctx: &MapContext, back_m: f64) -> Waypoint {
    let ramp_end = wp_at(ctx, -383.0, -14.0);
    assert_eq!(
        (ramp_end.road_id, ramp_end.lane_id),
        (23, -3),
        "{ramp_end:?}"
    );
    along(ctx, &ramp_end, -back_m)
}

#[test]
fn highway_cut_in_town04_ramp_car_merges_in_front_of_the_ego() {
    let (ctx, outer) = town04_highway();
    let start = wp_at(&ctx, -200.0, 5.8);
    let trigger = along(&ctx, &start, 20.0);
    let ramp = town04_ramp_start(&ctx, 70.0);
    let l = ramp.location();
    let cfg = config(
        "HighwayCutIn",
        &trigger,
        vec![(
            "other_actor_location",
            ParamValue::Location {
                location: l,
                yaw_deg: None,
            },
        )],
    );
    let after = wp_at(&ctx, -425.0, 6.0);
    assert_eq!((after.road_id, after.lane_id), (41, -4), "{after:?}");
    let end = along(&ctx, &after, 60.0);
    let route = plan(&ctx, &[start.location(), end.location()]);
    let _ = outer;
    let mut d = Drive::new(&ctx, &route, &[cfg], seeded_empty_world(5));
    let mut agent = Autopilot::new();
    let mut car = None;
    let mut speeds = Vec::new();
    let mut in_front = false;
    for _ in 0..20 * 60 {
        d.tick(&mut agent);
        if car.is_none() {
            car = d
                .world
                .vehicles()
                .iter()
                .find(|v| v.script.is_some())
                .map(|v| {
                    let at = (v.pose[0] - l.x).hypot(v.pose[1] - l.y);
                    assert!(at < 2.0, "spawned at other_actor_location ({at} m)");
                    v.id
                });
        }
        let Some(id) = car else { continue };
        let Some(v) = d.world.vehicle(id) else { break };
        speeds.push(v.speed_mps);
        if let Some(lane) = d.world.ego_lane() {
            let (ahead, _) = ego_frame(&d.world, v.pose[0], v.pose[1]);
            if v.path == lane.path && ahead > 0.0 && ahead < 30.0 {
                if !in_front && std::env::var_os("CUTINS_DEBUG").is_some() {
                    eprintln!(
                        "merged at t={:.2}: {ahead:.1} m ahead, ego {:.1} m/s, car {:.1} m/s",
                        d.world.time_s(),
                        d.world.ego().speed_mps,
                        v.speed_mps
                    );
                }
                in_front = true;
            }
        }
    }
    assert!(car.is_some(), "the ramp car appears at the trigger");
    let (lo, hi) = speeds
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        hi - lo > 1.0,
        "its speed is adapted to the ego's arrival ({lo}..{hi})"
    );
    assert!(
        in_front,
        "it merges into the ego's lane just in front of the ego"
    );
}

// ---------------------------------------------------------------- ParkingExit

struct Watch<F: FnMut(&TickRecord<'_>)>(F);
impl<F: FnMut(&TickRecord<'_>)> TickObserver for Watch<F> {
    fn on_tick(&mut self, r: &TickRecord<'_>) {
        (self.0)(r)
    }
}

fn parking_exit_run(agent: &mut dyn Agent) -> (priboot_sim::RouteRun, Vec<WorldSnapshot>) {
    let (ctx, outer) = town04_highway();
    let start = along(&ctx, &outer, 10.0);
    let cfg = config(
        "ParkingExit",
        &start,
        vec![
            ("front_vehicle_distance", ParamValue::Integer(9)),
            ("behind_vehicle_distance", ParamValue::Integer(9)),
        ],
    );
    let end = along(&ctx, &start, 120.0);
    let route = plan(&ctx, &[start.location(), end.location()]);
    let run_cfg = RunConfig {
        world: seeded_empty_world(8),
        ..RunConfig::default()
    };
    let mut first = Vec::new();
    let mut obs = Watch(|r: &TickRecord<'_>| {
        if r.tick < 2 || r.tick % 20 == 0 {
            first.push(r.snapshot.clone());
        }
    });
    let run = run_route_with(
        &ctx,
        &route,
        &[cfg],
        "RouteScenario_parking_exit_rep0",
        0,
        agent,
        &run_cfg,
        &mut obs,
    )
    .expect("run");
    (run, first)
}

#[test]
fn parking_exit_town04_ego_starts_between_two_parked_cars_and_autopilot_pulls_out_into_the_flow() {
    let (run, first) = parking_exit_run(&mut Autopilot::new());
    // Tick 1 (after the setup at tick 0): the ego on the shoulder, between the parked cars.
    let snap = &first[1];
    let e = &snap.ego.pose;
    let (ctx, _) = town04_highway();
    let l = Location::new(e.location.x, e.location.y, e.location.z);
    let under = ctx.map.get_waypoint(l, true, LaneType::ANY).unwrap();
    assert_eq!(
        under.lane_type,
        LaneType::SHOULDER,
        "the ego starts in the parking lane"
    );
    let (s, c) = e.yaw_deg.to_radians().sin_cos();
    let mut ahead = Vec::new();
    for a in snap
        .actors
        .iter()
        .filter(|a| a.class == ActorClass::Vehicle && a.velocity.x.hypot(a.velocity.y) < 0.01)
    {
        let (dx, dy) = (
            a.pose.location.x - e.location.x,
            a.pose.location.y - e.location.y,
        );
        let (fwd, lat) = (c * dx + s * dy, -s * dx + c * dy);
        if lat.abs() < 0.8 {
            ahead.push(fwd);
        }
    }
    ahead.sort_by(f64::total_cmp);
    assert_eq!(
        ahead.len(),
        2,
        "two parked cars in line with the ego: {ahead:?}"
    );
    assert!(
        ahead[0] < -8.0 && ahead[0] > -10.0,
        "behind at 9 m: {ahead:?}"
    );
    assert!(ahead[1] > 8.0 && ahead[1] < 10.0, "ahead at 9 m: {ahead:?}");
    // A flow of vehicles at up to 60 km/h drives past the spot.
    let fast = first
        .iter()
        .flat_map(|s| s.actors.iter())
        .filter(|a| a.class == ActorClass::Vehicle && a.velocity.x.hypot(a.velocity.y) > 12.0)
        .map(|a| a.id)
        .collect::<std::collections::HashSet<_>>();
    assert!(fast.len() >= 3, "flow vehicles passing: {}", fast.len());
    // The autopilot pulls out without looking back: it hits the flow.
    let outcome = &run.scenarios[0];
    if std::env::var_os("CUTINS_DEBUG").is_some() {
        eprintln!(
            "{outcome:?}\n{:#?}\n{:?}",
            run.record.infractions, run.record.scores
        );
    }
    assert!(outcome.triggered_s.is_some(), "{outcome:?}");
    assert!(
        !run.record.infractions.collisions_vehicle.is_empty(),
        "autopilot leaves the spot without checking traffic: {:#?}",
        run.record.infractions
    );
    assert!(run.record.scores.score_penalty < 1.0);
    // Leaving the parking lane is not judged as outside the route lanes (LB2.0 switches
    // that test off until front_vehicle_distance + 15 m).
    assert!(
        run.record.infractions.outside_route_lanes.is_empty(),
        "{:?}",
        run.record.infractions.outside_route_lanes
    );
}

// ---------------------------------------------------------------- YieldToEmergencyVehicle

/// Follows the route with a pure-pursuit controller at 30 km/h, moving one lane to the right
/// (and staying there) as soon as an emergency vehicle is within 60 m: a driver that yields.
struct Yielder {
    offset_m: f64,
}

impl Agent for Yielder {
    fn name(&self) -> &str {
        "yielder"
    }
    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let e = obs.ego;
        let ev_close = obs.snapshot.actors.iter().any(|a| {
            a.class == ActorClass::EmergencyVehicle
                && (a.pose.location.x - e.x).hypot(a.pose.location.y - e.y) < 60.0
        });
        if ev_close {
            self.offset_m = 3.5;
        }
        let Some(p) = obs
            .route
            .iter()
            .find(|p| (p.location().x - e.x).hypot(p.location().y - e.y) > 10.0)
            .or(obs.route.last())
        else {
            return Control::brake(1.0);
        };
        let t = p.waypoint.transform;
        let (ts, tc) = t.rotation.yaw.to_radians().sin_cos();
        let (gx, gy) = (
            t.location.x - ts * self.offset_m,
            t.location.y + tc * self.offset_m,
        );
        let (s, c) = e.yaw_deg.to_radians().sin_cos();
        let (dx, dy) = (gx - e.x, gy - e.y);
        let (fwd, lat) = (c * dx + s * dy, -s * dx + c * dy);
        let ld = fwd.hypot(lat).max(1.0);
        let delta = (2.0 * 2.85 * (lat / ld) / ld).atan();
        let steer = (delta.to_degrees() / 70.0).clamp(-1.0, 1.0);
        let dv = 30.0 / 3.6 - e.speed_mps;
        Control {
            throttle: (0.4 * dv).clamp(0.0, 0.75),
            brake: (-0.3 * dv).clamp(0.0, 1.0),
            steer,
            ..Control::default()
        }
    }
}

/// Per tick: ego (x, y, yaw, speed) and the EV's (x, y, speed) when there is one.
type YieldTrace = Vec<([f64; 4], Option<[f64; 3]>)>;

fn yield_run(
    agent: &mut dyn Agent,
    distance: i64,
    world: WorldConfig,
) -> (priboot_sim::RouteRun, YieldTrace) {
    let (ctx, outer) = town04_highway();
    let lane3 = ctx
        .map
        .left_lane(&along(&ctx, &outer, 20.0))
        .expect("lane -3");
    assert_eq!(lane3.lane_id, -3);
    let trigger = along(&ctx, &lane3, 30.0);
    let cfg = config(
        "YieldToEmergencyVehicle",
        &trigger,
        vec![("distance", ParamValue::Integer(distance))],
    );
    let after = ctx
        .map
        .left_lane(&wp_at(&ctx, -425.0, 6.0))
        .expect("road 41 lane -3");
    let end = along(&ctx, &after, 60.0);
    let route = plan(&ctx, &[lane3.location(), end.location()]);
    let run_cfg = RunConfig {
        world,
        ..RunConfig::default()
    };
    let mut trace = Vec::new();
    let mut obs = Watch(|r: &TickRecord<'_>| {
        let s = r.snapshot;
        let e = &s.ego.pose;
        let ev = s
            .actors
            .iter()
            .find(|a| a.class == ActorClass::EmergencyVehicle)
            .map(|a| {
                [
                    a.pose.location.x,
                    a.pose.location.y,
                    a.velocity.x.hypot(a.velocity.y),
                ]
            });
        let speed = s.ego.velocity.x.hypot(s.ego.velocity.y);
        trace.push(([e.location.x, e.location.y, e.yaw_deg, speed], ev));
    });
    let run = run_route_with(
        &ctx,
        &route,
        &[cfg],
        "RouteScenario_yield_rep0",
        0,
        agent,
        &run_cfg,
        &mut obs,
    )
    .expect("run");
    (run, trace)
}

/// Longitudinal offset of the EV from the ego (+ ahead).
fn ev_ahead(ego: &[f64; 4], ev: &[f64; 3]) -> f64 {
    let (s, c) = ego[2].to_radians().sin_cos();
    c * (ev[0] - ego[0]) + s * (ev[1] - ego[1])
}

/// The tick the EV appears in and how far behind the ego it is then, metres.
fn ev_appears(trace: &YieldTrace) -> (usize, f64) {
    let first = trace
        .iter()
        .position(|(_, ev)| ev.is_some())
        .expect("the EV appears");
    let (ego, ev) = (trace[first].0, trace[first].1.unwrap());
    (first, -ev_ahead(&ego, &ev))
}

#[test]
fn yield_to_emergency_vehicle_autopilot_stays_in_front_and_is_scored() {
    let (run, trace) = yield_run(&mut Autopilot::new(), 90, seeded_empty_world(9));
    let (first, behind) = ev_appears(&trace);
    assert!(
        (80.0..100.0).contains(&behind),
        "spawned ~90 m behind the ego: {behind}"
    );
    // It closes in from behind, faster than the ego, to within 50 m.
    let faster = trace[first..]
        .iter()
        .filter_map(|(e, ev)| ev.map(|v| (e, v)))
        .filter(|(e, v)| -ev_ahead(e, v) > 50.0)
        .any(|(e, v)| v[2] > e[3] + 6.0 && e[3] > 5.0);
    assert!(faster, "the EV drives at the ego's speed + 25 km/h");
    let closest = trace
        .iter()
        .filter_map(|(e, ev)| ev.map(|v| (e[0] - v[0]).hypot(e[1] - v[1])))
        .fold(f64::MAX, f64::min);
    assert!(closest < 50.0, "it comes within 50 m ({closest})");
    assert!(
        trace
            .iter()
            .all(|(e, ev)| ev.is_none_or(|v| ev_ahead(e, &v) < 0.0)),
        "never passes"
    );
    let outcome = &run.scenarios[0];
    assert!(outcome.ended_s.is_some(), "{outcome:?}");
    assert_eq!(
        run.record
            .infractions
            .yield_emergency_vehicle_infractions
            .len(),
        1,
        "{:#?}",
        run.record.infractions
    );
}

#[test]
fn yield_to_emergency_vehicle_a_driver_that_gives_way_is_not_scored() {
    let (run, trace) = yield_run(&mut Yielder { offset_m: 0.0 }, 90, seeded_empty_world(9));
    let passed = trace
        .iter()
        .any(|(e, ev)| ev.is_some_and(|v| ev_ahead(e, &v) > 5.0));
    assert!(passed, "the EV overtakes the ego");
    assert!(run.scenarios[0].ended_s.is_some());
    assert!(
        run.record
            .infractions
            .yield_emergency_vehicle_infractions
            .is_empty(),
        "{:#?}",
        run.record.infractions
    );
    assert!(run.record.infractions.collisions_vehicle.is_empty());
}

// ---------------------------------------------------------------- registry

#[test]
fn the_family_claims_its_types_with_parameters_and_blocking_as_lb20() {
    use priboot_sim::scenario::{build, is_implemented};
    let (ctx, outer) = town04_highway();
    let _ = ctx;
    for kind in priboot_sim::scenario::cut_ins::TYPES {
        assert!(is_implemented(kind), "{kind}");
    }
    let blocking = |kind: &str, params| {
        build(&config(kind, &outer, params))
            .unwrap()
            .unwrap()
            .blocking()
    };
    assert!(
        blocking("ParkingExit", vec![]),
        "ParkingExit runs a ScenarioTimeout"
    );
    for kind in [
        "HardBreakRoute",
        "ParkingCutIn",
        "StaticCutIn",
        "ControlLoss",
        "YieldToEmergencyVehicle",
    ] {
        assert!(!blocking(kind, vec![]), "{kind}");
    }
    let bad = build(&config(
        "ParkingExit",
        &outer,
        vec![("direction", ParamValue::Text("up".into()))],
    ));
    let e = bad.unwrap().err().expect("bad direction").to_string();
    assert!(
        e.contains("ParkingExit_1") && e.contains("direction"),
        "{e}"
    );
    let e = build(&config("HighwayCutIn", &outer, vec![]))
        .unwrap()
        .err()
        .expect("location required");
    assert!(e.to_string().contains("other_actor_location"), "{e}");
    let e = build(&config(
        "YieldToEmergencyVehicle",
        &outer,
        vec![("distance", ParamValue::Integer(-5))],
    ));
    assert!(e.unwrap().is_err());
}

#[test]
fn yield_to_emergency_vehicle_with_traffic_the_ev_lane_is_cleared_and_the_autopilot_scored() {
    let world = WorldConfig {
        seed: 21,
        vehicles: 30,
        walkers: 0,
        props: 0,
        ..WorldConfig::default()
    };
    let (run, trace) = yield_run(&mut Autopilot::new(), 140, world);
    let (_, behind) = ev_appears(&trace);
    assert!(
        (130.0..150.0).contains(&behind),
        "default-like distance: {behind}"
    );
    if std::env::var_os("CUTINS_DEBUG").is_some() {
        eprintln!("{:?}\n{:#?}", run.scenarios, run.record.infractions);
    }
    assert_eq!(
        run.record
            .infractions
            .yield_emergency_vehicle_infractions
            .len(),
        1
    );
}
