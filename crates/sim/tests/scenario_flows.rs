//! The actor-flow scenario family on real towns: flows spawn at their source at the
//! configured gaps and speed, reach their sink, lights are frozen as scenario_runner does,
//! and each type ends on its own condition. Real Bench2Drive instances on Town04 / Town06
//! are run from bench2drive220.xml; the other types use hand-made configs at junctions and
//! ramps of Town01 / Town04 / Town06.

mod common;

use common::{b2d_instance, config, empty_world, town};
use priboot_criteria::ScenarioHook;
use priboot_map::{LaneType, Location, Waypoint};
use priboot_routes::{Param, ParamValue, RoutePlanner, RoutePoint, ScenarioConfig, TriggerPoint};
use priboot_sim::ego::Control;
use priboot_sim::scenario::flows::actor_flow::{ActorFlow, FLOW_BICYCLES};
use priboot_sim::scenario::flows::roads::{RoadFlow, RoadKind};
use priboot_sim::scenario::flows::turns::{JunctionTurn, TurnKind};
use priboot_sim::scenario::support::nearest_route_index;
use priboot_sim::scenario::{Scenario, ScenarioCtx, ScenarioManager, Status};
use priboot_sim::signals::TrafficLightState;
use priboot_sim::{MapContext, World, WorldConfig, DT_S};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::Arc;

/// A scenario instance driven tick by tick the way the ScenarioManager does, with the ego
/// moved along the route by the test (a scripted ego: teleported, no dynamics).
struct Harness<S: Scenario> {
    world: World,
    route: Vec<RoutePoint>,
    cfg: ScenarioConfig,
    scen: S,
    rng: ChaCha8Rng,
    trigger_index: usize,
    /// Ego position along the route, in route points (~1 m each).
    pos: f64,
    triggered_s: Option<f64>,
    hooks: Vec<ScenarioHook>,
}

impl<S: Scenario> Harness<S> {
    fn new(ctx: &Arc<MapContext>, route: Vec<RoutePoint>, cfg: ScenarioConfig, scen: S) -> Self {
        let trigger_index = nearest_route_index(&route, &cfg.trigger.location);
        let start = route[0].waypoint.transform;
        let world = World::new(Arc::clone(ctx), empty_world(), start);
        Harness {
            world,
            route,
            cfg,
            scen,
            rng: ChaCha8Rng::seed_from_u64(3),
            trigger_index,
            pos: 0.0,
            triggered_s: None,
            hooks: Vec::new(),
        }
    }

    fn with<R>(&mut self, f: impl FnOnce(&mut S, &mut ScenarioCtx<'_>) -> R) -> R {
        let mut control = Control::default();
        let time_s = self.world.time_s();
        let mut ctx = ScenarioCtx {
            world: &mut self.world,
            route: &self.route,
            route_index: self.pos as usize,
            trigger_index: self.trigger_index,
            config: &self.cfg,
            id: 0,
            time_s,
            triggered_s: self.triggered_s.unwrap_or(time_s),
            control: &mut control,
            hooks: &mut self.hooks,
            rng: &mut self.rng,
        };
        f(&mut self.scen, &mut ctx)
    }

    /// Ego at route point `i`.
    fn place(&mut self, i: f64) {
        self.pos = i.clamp(0.0, (self.route.len() - 1) as f64);
        let t = self.route[self.pos as usize].waypoint.transform;
        self.world
            .set_ego_pose(t.location.x, t.location.y, t.location.z, t.rotation.yaw);
    }

    /// Sets the scenario up and triggers it with the ego at the trigger point.
    fn start(&mut self) {
        self.place(self.trigger_index as f64);
        self.with(|s, c| s.setup(c)).expect("setup");
        self.triggered_s = Some(self.world.time_s());
    }

    /// One tick with the ego advancing `speed_mps` along the route; true when done.
    fn tick(&mut self, speed_mps: f64) -> bool {
        let done = self.with(|s, c| s.tick(c)) == Status::Done;
        self.world.step(Control::default());
        if speed_mps > 0.0 {
            self.place(self.pos + speed_mps * DT_S);
        }
        done
    }

    fn elapsed_s(&self) -> f64 {
        self.world.time_s() - self.triggered_s.unwrap_or(0.0)
    }
}

fn route_points(ctx: &MapContext, keypoints: &[Location]) -> Vec<RoutePoint> {
    RoutePlanner::new(&*ctx.map)
        .plan(keypoints)
        .expect("plan")
        .points
}

fn param_value(name: &str, v: f64) -> Param {
    Param {
        name: name.into(),
        value: ParamValue::Number(v),
        attributes: vec![("value".into(), v.to_string())],
        line: 0,
    }
}

fn param_interval(name: &str, from: f64, to: f64) -> Param {
    Param {
        name: name.into(),
        value: ParamValue::Interval { from, to },
        attributes: vec![
            ("from".into(), from.to_string()),
            ("to".into(), to.to_string()),
        ],
        line: 0,
    }
}

fn param_loc(name: &str, x: f64, y: f64, z: f64) -> Param {
    Param {
        name: name.into(),
        value: ParamValue::Location {
            location: Location::new(x, y, z),
            yaw_deg: None,
        },
        attributes: vec![],
        line: 0,
    }
}

/// What a watched flow did.
#[derive(Debug, Default)]
struct FlowLog {
    /// Per vehicle id: first and last seen (time, x, y).
    first: HashMap<u64, (f64, [f64; 2])>,
    last: HashMap<u64, (f64, [f64; 2])>,
    /// The last vehicle first seen at the source.
    last_at_source: Option<u64>,
    /// Distance from each vehicle spawned at the source to the previous one, when first seen.
    spawn_gaps: Vec<f64>,
    speeds: Vec<f64>,
    /// Every position seen.
    trail: Vec<[f64; 2]>,
}

impl FlowLog {
    fn observe(&mut self, world: &World, flow: &ActorFlow) {
        let t = world.time_s();
        for &id in flow.vehicles() {
            let Some(v) = world.vehicle(id) else { continue };
            let xy = [v.pose[0], v.pose[1]];
            if !self.first.contains_key(&id) {
                let at_source = (xy[0] - flow.source_xy[0]).hypot(xy[1] - flow.source_xy[1]) < 3.0;
                if at_source {
                    if let Some(prev) = self.last_at_source.and_then(|p| world.vehicle(p)) {
                        self.spawn_gaps
                            .push((prev.pose[0] - xy[0]).hypot(prev.pose[1] - xy[1]));
                    }
                    self.last_at_source = Some(id);
                }
                self.first.insert(id, (t, xy));
            }
            self.last.insert(id, (t, xy));
            // After a collision the flow reacts to traffic (CARLA's stop_constant_velocity).
            if flow.constant_speed() {
                self.speeds.push(v.speed_mps);
            }
            self.trail.push(xy);
        }
    }

    /// Vehicles first seen within `r` of the source.
    fn born_at_source(&self, flow: &ActorFlow, r: f64) -> usize {
        self.first
            .values()
            .filter(|(_, p)| (p[0] - flow.source_xy[0]).hypot(p[1] - flow.source_xy[1]) < r)
            .count()
    }

    /// Vehicles last seen within `r` of the sink and gone now.
    fn sunk(&self, world: &World, flow: &ActorFlow, r: f64) -> usize {
        self.last
            .iter()
            .filter(|(id, (_, p))| {
                world.vehicle(**id).is_none()
                    && (p[0] - flow.sink_xy[0]).hypot(p[1] - flow.sink_xy[1]) < r
            })
            .count()
    }
}

/// Checks the flow's defining behaviour after a run: spawns at the source with gaps in the
/// interval, cruising at the flow speed, vehicles removed at the sink.
fn assert_flow(log: &FlowLog, world: &World, flow: &ActorFlow, gap: (f64, f64), speed: f64) {
    let spec = &flow.spec;
    assert!(
        log.born_at_source(flow, 3.0) >= 2,
        "too few spawns at the source: {log:?}"
    );
    assert!(!log.spawn_gaps.is_empty(), "no spawn gap measured");
    for g in &log.spawn_gaps {
        // Spawned as soon as the previous one is more than the drawn gap away.
        assert!(
            *g >= gap.0 - 0.5 && *g <= gap.1 + speed * DT_S + 1.0,
            "spawn gap {g:.2} outside {gap:?}: {:?}",
            log.spawn_gaps
        );
    }
    let cruise = log
        .speeds
        .iter()
        .filter(|v| (**v - speed).abs() < 0.05)
        .count();
    assert!(
        !log.speeds.is_empty() && cruise == log.speeds.len(),
        "flow not at {speed} m/s: {cruise} of {}",
        log.speeds.len()
    );
    assert!(
        log.sunk(world, flow, spec.sink_dist_m + speed * DT_S + 1.0) >= 1,
        "no vehicle reached the sink {:?}",
        flow.sink_xy
    );
    assert!(flow.sunk >= 1);
}

fn light_state(world: &World, index: usize) -> TrafficLightState {
    world.signals().lights[index].state
}

/// Access to a scenario's flows.
trait HasFlows {
    fn flow_list(&self) -> Vec<&ActorFlow>;
}
impl HasFlows for JunctionTurn {
    fn flow_list(&self) -> Vec<&ActorFlow> {
        self.flow().into_iter().collect()
    }
}
impl HasFlows for RoadFlow {
    fn flow_list(&self) -> Vec<&ActorFlow> {
        self.flows().iter().collect()
    }
}

/// A run: the ego waits `wait_s` at the trigger, then drives the route at `speed_mps`
/// until the scenario ends (or `max_s`). `each` sees the harness every tick.
struct Outcome {
    logs: Vec<FlowLog>,
    done_s: Option<f64>,
}

fn run<S: Scenario + HasFlows>(
    h: &mut Harness<S>,
    wait_s: f64,
    speed_mps: f64,
    max_s: f64,
    mut each: impl FnMut(&Harness<S>),
) -> Outcome {
    h.start();
    let n = h.scen.flow_list().len();
    let mut logs: Vec<FlowLog> = (0..n).map(|_| FlowLog::default()).collect();
    let mut done_s = None;
    while h.elapsed_s() < max_s {
        let v = if h.elapsed_s() < wait_s {
            0.0
        } else {
            speed_mps
        };
        let done = h.tick(v);
        for (log, f) in logs.iter_mut().zip(h.scen.flow_list()) {
            log.observe(&h.world, f);
        }
        each(h);
        if done {
            done_s = Some(h.elapsed_s());
            break;
        }
    }
    Outcome { logs, done_s }
}

fn yaw_at(ctx: &MapContext, p: priboot_sim::scenario::flows::geometry::LanePoint) -> f64 {
    ctx.graph.path(p.path).pose_at(p.d, 0).1
}

fn angle(a: f64, b: f64) -> f64 {
    priboot_sim::lanes::angle_diff_deg(a, b).abs()
}

/// A junction-turn instance run on its route: the flow's defining behaviour, the light
/// timing when signalized, and the end after the ego leaves the junction.
fn check_turn(
    town_name: &str,
    keypoints: &[Location],
    cfg: ScenarioConfig,
    kind: TurnKind,
    signalized: bool,
) -> (Harness<JunctionTurn>, Outcome) {
    let ctx = town(town_name);
    let route = route_points(&ctx, keypoints);
    let speed = priboot_sim::scenario::support::param_f64(&cfg, "flow_speed", 20.0).unwrap();
    let gap =
        priboot_sim::scenario::support::param_interval(&cfg, "source_dist_interval", (25.0, 50.0))
            .unwrap();
    let scen = JunctionTurn::from_config(&cfg, kind, signalized).expect("config");
    let mut h = Harness::new(&ctx, route, cfg, scen);
    let mut light_log: Vec<(f64, TrafficLightState, TrafficLightState)> = Vec::new();
    let out = run(&mut h, 25.0, 6.0, 120.0, |h| {
        if let Some(lp) = h.scen.light_plan() {
            light_log.push((
                h.elapsed_s(),
                light_state(&h.world, lp.ego),
                light_state(&h.world, lp.source),
            ));
        }
    });
    let flow = h.scen.flow().expect("flow");
    assert_flow(&out.logs[0], &h.world, flow, gap, speed);
    assert!(
        out.done_s.is_some_and(|t| t > 25.0),
        "did not end after the junction: {:?}",
        out.done_s
    );
    // The end came once the ego had left the junction and driven 10 m more.
    let (e, t) = (h.world.ego(), h.route[h.trigger_index].location());
    assert!(
        (e.x - t.x).hypot(e.y - t.y) > 20.0,
        "ended before the junction"
    );
    if signalized {
        let lp = h.scen.light_plan().expect("light plan");
        assert_ne!(lp.ego, lp.source);
        assert!(light_log.len() > 100);
        for &(t, ego, src) in &light_log {
            // Red for the first 5 s, green after (to the 50 ms tick).
            if t < 5.0 - 1e-6 {
                assert_eq!(ego, TrafficLightState::Red, "ego light at {t:.2} s");
            } else if t > 5.1 + 1e-6 {
                assert_eq!(ego, TrafficLightState::Green, "ego light at {t:.2} s");
            }
            assert_eq!(src, TrafficLightState::Green, "source light at {t:.2} s");
        }
    }
    // Source and sink headings: straight flows keep their heading through the junction.
    let spec = &flow.spec;
    let (ys, yk) = (yaw_at(&ctx, spec.source), yaw_at(&ctx, spec.sink));
    let ego_yaw = h.route[h.trigger_index].waypoint.transform.rotation.yaw;
    match kind {
        TurnKind::Left => {
            assert!(
                angle(ys, ego_yaw + 180.0) < 45.0,
                "flow not from the opposite side: {ys} vs ego {ego_yaw}"
            );
            assert!(angle(ys, yk) < 30.0, "flow not straight: {ys} -> {yk}");
        }
        TurnKind::LeftEnterFlow => {
            assert!(
                angle(ys, ego_yaw + 180.0) < 45.0,
                "flow not from the opposite side: {ys} vs ego {ego_yaw}"
            );
            // It turns right into the road the ego turns left into: its sink is on the route.
            let near = h.route.iter().any(|p| {
                let l = p.location();
                (l.x - flow.sink_xy[0]).hypot(l.y - flow.sink_xy[1]) < 2.0
            });
            assert!(
                near,
                "the flow's sink {:?} is not on the ego's route",
                flow.sink_xy
            );
        }
        TurnKind::Right => {
            // From the ego's left: its heading is the ego's + (30, 135] degrees.
            let diff = (ys - ego_yaw).rem_euclid(360.0);
            assert!(
                diff > 30.0 && diff <= 135.0,
                "flow not from the left: {ys} vs ego {ego_yaw}"
            );
            assert!(angle(ys, yk) < 30.0, "flow not straight: {ys} -> {yk}");
        }
    }
    (h, out)
}

#[test]
fn bench2drive_non_signalized_left_turn_enter_flow_town04() {
    for rid in ["28087", "28093"] {
        let (t, kp, cfg) = b2d_instance(rid, "NonSignalizedJunctionLeftTurnEnterFlow");
        check_turn(&t, &kp, cfg, TurnKind::LeftEnterFlow, false);
    }
}

#[test]
fn bench2drive_signalized_left_turn_enter_flow_town04() {
    let (t, kp, cfg) = b2d_instance("28099", "SignalizedJunctionLeftTurnEnterFlow");
    check_turn(&t, &kp, cfg, TurnKind::LeftEnterFlow, true);
}

/// The same junctions, left turns with the flow going straight.
#[test]
fn left_turns_flow_straight_from_the_opposite_direction() {
    let (t, kp, mut cfg) = b2d_instance("28099", "SignalizedJunctionLeftTurnEnterFlow");
    cfg.scenario_type = "SignalizedJunctionLeftTurn".into();
    check_turn(&t, &kp, cfg, TurnKind::Left, true);
    let (t, kp, mut cfg) = b2d_instance("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    cfg.scenario_type = "NonSignalizedJunctionLeftTurn".into();
    check_turn(&t, &kp, cfg, TurnKind::Left, false);
}

/// A route from the trigger of a Bench2Drive instance turning right at its junction.
fn right_turn_route(
    rid: &str,
    ty: &str,
    new_type: &str,
) -> (String, Vec<Location>, ScenarioConfig) {
    use priboot_sim::scenario::flows::geometry::{exit_after_junction, Turn};
    let (t, _, mut cfg) = b2d_instance(rid, ty);
    let ctx = town(&t);
    let map = &*ctx.map;
    let wp = map
        .get_waypoint(cfg.trigger.location, true, LaneType::DRIVING)
        .unwrap();
    let exit = exit_after_junction(map, &wp, Turn::Right).expect("exit");
    let far = map.next(&exit, 30.0)[0];
    cfg.scenario_type = new_type.into();
    (t, vec![wp.location(), far.location()], cfg)
}

#[test]
fn right_turns_flow_straight_from_the_left() {
    let (t, kp, cfg) = right_turn_route(
        "28099",
        "SignalizedJunctionLeftTurnEnterFlow",
        "SignalizedJunctionRightTurn",
    );
    check_turn(&t, &kp, cfg, TurnKind::Right, true);
    let (t, kp, cfg) = right_turn_route(
        "28087",
        "NonSignalizedJunctionLeftTurnEnterFlow",
        "NonSignalizedJunctionRightTurn",
    );
    check_turn(&t, &kp, cfg, TurnKind::Right, false);
}

/// A road-flow run: every flow spawns at its source at the configured gaps and speed and
/// feeds its sink; the scenario ends (not by timeout).
fn check_road(
    town_name: &str,
    route: Vec<RoutePoint>,
    cfg: ScenarioConfig,
    kind: RoadKind,
    wait_s: f64,
) -> (Harness<RoadFlow>, Outcome) {
    let ctx = town(town_name);
    let speed = priboot_sim::scenario::support::param_f64(&cfg, "flow_speed", 10.0).unwrap();
    let gap =
        priboot_sim::scenario::support::param_interval(&cfg, "source_dist_interval", (20.0, 50.0))
            .unwrap();
    let scen = RoadFlow::from_config(&cfg, kind).expect("config");
    let mut h = Harness::new(&ctx, route, cfg, scen);
    let out = run(&mut h, wait_s, 8.0, 150.0, |_| {});
    assert!(!h.scen.flows().is_empty() || kind == RoadKind::SequentialLaneChange);
    for (log, flow) in out.logs.iter().zip(h.scen.flows()) {
        assert_flow(log, &h.world, flow, gap, speed);
    }
    assert!(
        out.done_s.is_some_and(|t| t > wait_s),
        "{kind:?} did not end: {:?}",
        out.done_s
    );
    (h, out)
}

fn b2d_route(rid: &str, ty: &str) -> (String, Vec<RoutePoint>, ScenarioConfig) {
    let (t, kp, cfg) = b2d_instance(rid, ty);
    let route = route_points(&town(&t), &kp);
    (t, route, cfg)
}

#[test]
fn bench2drive_merger_into_slow_traffic_v2_town06() {
    for rid in ["26394", "26401", "26408"] {
        let (t, route, cfg) = b2d_route(rid, "MergerIntoSlowTrafficV2");
        let (h, _) = check_road(&t, route, cfg, RoadKind::MergerIntoSlowTrafficV2, 25.0);
        // It ended with the ego at the flow's sink (within 2 m of one of its lanes).
        let (e, f) = (h.world.ego(), &h.scen.flows()[0]);
        assert!(
            (e.x - f.sink_xy[0]).hypot(e.y - f.sink_xy[1]) < 15.0,
            "{rid}: ended away from the sink"
        );
    }
}

/// The on-ramp of Bench2Drive route 26394 (Town06) with the other merge / entry types.
#[test]
fn highway_entries_merge_into_the_flow_town06() {
    for (ty, kind) in [
        ("MergerIntoSlowTraffic", RoadKind::MergerIntoSlowTraffic),
        ("EnterActorFlowV2", RoadKind::EnterActorFlowV2),
        ("EnterActorFlow", RoadKind::EnterActorFlow),
    ] {
        let (t, route, mut cfg) = b2d_route("26394", "MergerIntoSlowTrafficV2");
        cfg.scenario_type = ty.into();
        let (h, _) = check_road(&t, route, cfg, kind, 20.0);
        // The flow's plan leaves the ramp and ends on the highway lanes the ego drives.
        let f = &h.scen.flows()[0];
        let on_route = h.route.iter().any(|p| {
            let l = p.location();
            (l.x - f.sink_xy[0]).hypot(l.y - f.sink_xy[1]) < 12.0
        });
        assert!(on_route, "{ty}: sink not beside the ego route");
    }
}

/// The first route index at or after `from` inside a junction, and the first after it.
fn route_junction(route: &[RoutePoint], from: usize) -> (usize, usize) {
    let a = (from..route.len())
        .find(|&i| route[i].waypoint.is_junction)
        .expect("a junction on the route");
    let b = (a..route.len())
        .find(|&i| !route[i].waypoint.is_junction)
        .expect("its exit");
    (a, b)
}

/// HighwayExit on Town06: a flow in the lane beside the ego, through the next highway
/// junction; it ends when the ego leaves that junction.
#[test]
fn highway_exit_ends_when_the_ego_leaves_the_flows_junction_town06() {
    let (t, route, mut cfg) = b2d_route("26394", "MergerIntoSlowTrafficV2");
    let ctx = town(&t);
    let map = &*ctx.map;
    let ti = nearest_route_index(&route, &cfg.trigger.location);
    let (_, exit) = route_junction(&route, ti);
    let side = |wp: &priboot_map::Waypoint| {
        [map.left_lane(wp), map.right_lane(wp)]
            .into_iter()
            .flatten()
            .find(|w| w.lane_type == LaneType::DRIVING && w.lane_id * wp.lane_id > 0)
    };
    let start = side(&route[ti.saturating_sub(25)].waypoint).expect("a lane beside the ego");
    let end =
        side(&route[(exit + 60).min(route.len() - 1)].waypoint).expect("a lane beside the ego");
    cfg.scenario_type = "HighwayExit".into();
    cfg.params = vec![
        param_loc(
            "start_actor_flow",
            start.location().x,
            start.location().y,
            0.0,
        ),
        param_loc("end_actor_flow", end.location().x, end.location().y, 0.0),
        param_value("flow_speed", 12.0),
        param_interval("source_dist_interval", 15.0, 30.0),
    ];
    let (h, out) = check_road(&t, route.clone(), cfg, RoadKind::HighwayExit, 15.0);
    // Done on leaving the junction: the ego is just past the junction exit.
    let e = h.world.ego();
    let x = route[exit].location();
    assert!(
        (e.x - x.x).hypot(e.y - x.y) < 5.0,
        "ended {:.1} m from the junction exit",
        (e.x - x.x).hypot(e.y - x.y)
    );
    let _ = out;
}

/// The left-turn geometry of a Bench2Drive Town04 junction instance: (flow source xy, sink
/// xy) of a straight flow from the opposite direction.
fn opposite_flow(rid: &str, ty: &str) -> ([f64; 2], [f64; 2]) {
    let (t, kp, mut cfg) = b2d_instance(rid, ty);
    cfg.scenario_type = "NonSignalizedJunctionLeftTurn".into();
    let ctx = town(&t);
    let scen = JunctionTurn::from_config(&cfg, TurnKind::Left, false).unwrap();
    let mut h = Harness::new(&ctx, route_points(&ctx, &kp), cfg, scen);
    h.start();
    let f = h.scen.flow().unwrap();
    (f.source_xy, f.sink_xy)
}

#[test]
fn interurban_actor_flow_ego_turns_left_across_the_flow_town04() {
    let (src, sink) = opposite_flow("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    let (t, route, mut cfg) = b2d_route("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    cfg.scenario_type = "InterurbanActorFlow".into();
    cfg.params = vec![
        param_loc("start_actor_flow", src[0], src[1], 0.0),
        param_loc("end_actor_flow", sink[0], sink[1], 0.0),
    ];
    let (h, out) = check_road(&t, route, cfg, RoadKind::InterurbanActorFlow, 20.0);
    // No initial population: every flow vehicle appeared at the source.
    let f = &h.scen.flows()[0];
    assert_eq!(out.logs[0].born_at_source(f, 3.0), out.logs[0].first.len());
}

/// The trigger's waypoint, the junction ahead of it (its first waypoint) and the entry of
/// the side road on that junction's left.
fn left_side_road(
    ctx: &MapContext,
    cfg: &ScenarioConfig,
) -> (
    Waypoint,
    Waypoint,
    priboot_sim::scenario::flows::geometry::Entry,
) {
    use priboot_sim::scenario::flows::geometry::*;
    let map = &*ctx.map;
    let wp = map
        .get_waypoint(cfg.trigger.location, true, LaneType::DRIVING)
        .unwrap();
    let j = junction_ahead(map, &wp).unwrap();
    let side = junction_entries(map, &ctx.graph, j.junction_id)
        .into_iter()
        .find(|e| {
            direction_of(e.waypoint.transform.rotation.yaw, j.transform.rotation.yaw)
                == Direction::Left
        })
        .expect("a side road on the left");
    (wp, j, side)
}

/// The ego enters the interurban road from the side road on the left of the Town04
/// junction of route 28087, turning left: it crosses the westbound flow and merges into
/// the eastbound one; done once in front of the second flow's sink.
#[test]
fn interurban_advanced_actor_flow_two_flows_town04() {
    use priboot_sim::scenario::flows::geometry::*;
    let (src, sink) = opposite_flow("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    let (t, _, mut cfg) = b2d_instance("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    let ctx = town(&t);
    let map = &*ctx.map;
    let (_, _, side) = left_side_road(&ctx, &cfg);
    let trigger = source_behind(map, &ctx.graph, &side, 15.0, 5.0);
    let exit = exit_after_junction(map, &trigger, Turn::Left).expect("left exit");
    let far = map.next(&exit, 40.0)[0];
    let route = route_points(&ctx, &[trigger.location(), far.location()]);
    cfg.scenario_type = "InterurbanAdvancedActorFlow".into();
    cfg.trigger = TriggerPoint {
        location: trigger.location(),
        yaw_deg: trigger.transform.rotation.yaw,
    };
    cfg.params = vec![
        param_loc("start_actor_flow", src[0], src[1], 0.0),
        param_loc("end_actor_flow", sink[0], sink[1], 0.0),
    ];
    let (h, _) = check_road(&t, route, cfg, RoadKind::InterurbanAdvancedActorFlow, 20.0);
    let flows = h.scen.flows();
    assert_eq!(flows.len(), 2);
    // Opposite directions: the second flow runs back beside the first.
    let y1 = yaw_at(&ctx, flows[0].spec.source);
    let y2 = yaw_at(&ctx, flows[1].spec.source);
    assert!(
        angle(y1, y2 + 180.0) < 30.0,
        "flows not opposite: {y1} {y2}"
    );
}

/// Bicycles from the side road cross the ego's path at the junction; with lights, the
/// ego's is red for 5 s, then green, the others red.
fn check_bicycles(rid: &str, ty: &str, signalized: bool) {
    use priboot_sim::scenario::flows::geometry::*;
    let (t, route, mut cfg) = b2d_route(rid, ty);
    let ctx = town(&t);
    let map = &*ctx.map;
    let (wp, j, side) = left_side_road(&ctx, &cfg);
    let start = source_behind(map, &ctx.graph, &side, 30.0, 5.0).location();
    cfg.scenario_type = "CrossingBicycleFlow".into();
    cfg.params = vec![
        param_loc("start_actor_flow", start.x, start.y, 0.0),
        param_value("flow_speed", 5.0),
        param_interval("source_dist_interval", 15.0, 25.0),
    ];
    let ego_light = priboot_sim::scenario::flows::geometry::closest_light;
    let scen = RoadFlow::from_config(&cfg, RoadKind::CrossingBicycleFlow).unwrap();
    let mut h = Harness::new(&ctx, route, cfg, scen);
    let mut states: Vec<(f64, Vec<TrafficLightState>)> = Vec::new();
    let lights = h.world.signals().lights_of_junction(j.junction_id);
    let ego_index = ego_light(h.world.signals(), j.junction_id, wp.location());
    assert_eq!(ego_index.is_some(), signalized);
    let mut kinds: Vec<&str> = Vec::new();
    let out = run(&mut h, 25.0, 6.0, 120.0, |h| {
        for &id in h.scen.flows()[0].vehicles() {
            if let Some(v) = h.world.vehicle(id) {
                let k = priboot_sim::blueprints::VEHICLES[v.blueprint].type_id;
                if !kinds.contains(&k) {
                    kinds.push(k);
                }
            }
        }
        states.push((
            h.elapsed_s(),
            lights.iter().map(|&i| light_state(&h.world, i)).collect(),
        ));
    });
    let f = &h.scen.flows()[0];
    assert_flow(&out.logs[0], &h.world, f, (15.0, 25.0), 5.0);
    assert!(out.done_s.is_some(), "did not end");
    // Only bicycles.
    assert!(
        kinds.len() >= 2 && kinds.iter().all(|k| FLOW_BICYCLES.contains(k)),
        "{kinds:?}"
    );
    // They cross the ego's route inside the junction.
    let crossing = out.logs[0].trail.iter().any(|b| {
        h.route.iter().any(|p| {
            let l = p.location();
            p.waypoint.is_junction && (l.x - b[0]).hypot(l.y - b[1]) < 1.0
        })
    });
    assert!(
        crossing,
        "the bicycles never crossed the ego's route in the junction"
    );
    if let Some(ego) = ego_index {
        let k = lights.iter().position(|&i| i == ego).unwrap();
        for (t, s) in &states {
            for (i, st) in s.iter().enumerate() {
                if i == k {
                    if *t < 5.0 - 1e-6 {
                        assert_eq!(*st, TrafficLightState::Red, "ego light at {t:.2}");
                    } else if *t > 5.1 + 1e-6 {
                        assert_eq!(*st, TrafficLightState::Green, "ego light at {t:.2}");
                    }
                } else {
                    assert_eq!(*st, TrafficLightState::Red, "other light at {t:.2}");
                }
            }
        }
    }
}

#[test]
fn crossing_bicycle_flow_crosses_the_ego_route_town04() {
    check_bicycles("28087", "NonSignalizedJunctionLeftTurnEnterFlow", false);
    check_bicycles("28099", "SignalizedJunctionLeftTurnEnterFlow", true);
}

#[test]
fn sequential_lane_change_ends_after_200_m() {
    let (t, route, mut cfg) = b2d_route("26394", "MergerIntoSlowTrafficV2");
    cfg.scenario_type = "SequentialLaneChange".into();
    cfg.params.clear();
    // A 320 m route from the start of that one, triggered at its start.
    let ctx0 = town(&t);
    let first = route[0].waypoint;
    let far = ctx0.map.next(&first, 320.0)[0];
    let route = route_points(&ctx0, &[first.location(), far.location()]);
    let t0 = route[0].waypoint.transform;
    cfg.trigger = TriggerPoint {
        location: t0.location,
        yaw_deg: t0.rotation.yaw,
    };
    let ctx = town(&t);
    let scen = RoadFlow::from_config(&cfg, RoadKind::SequentialLaneChange).unwrap();
    let mut h = Harness::new(&ctx, route, cfg, scen);
    assert!(h.route.len() > h.trigger_index + 230, "route too short");
    let out = run(&mut h, 0.0, 10.0, 60.0, |_| {});
    let t = out.done_s.expect("ended");
    // 200 m at 10 m/s (route points are ~1 m apart; the odometer is straight-line).
    assert!((19.0..21.5).contains(&t), "ended at {t} s");
    assert!(h.world.vehicles().is_empty());
    assert!(h.scen.blocking());
}

/// The real instance through the ScenarioManager: built within 500 m, triggered at its
/// trigger point, the ScenarioTimeout hooks, the end, and its vehicles removed.
#[test]
fn manager_runs_a_real_instance_to_its_end() {
    manager_run("26394", "MergerIntoSlowTrafficV2", empty_world(), 3);
}

/// The same among background traffic (which the flows drive through at constant speed).
#[test]
fn manager_runs_real_instances_among_traffic() {
    let traffic = WorldConfig {
        seed: 5,
        ..WorldConfig::default()
    };
    manager_run("26401", "MergerIntoSlowTrafficV2", traffic.clone(), 3);
    // No initial actors here and the ego does not wait: one or two flow cars.
    manager_run("28099", "SignalizedJunctionLeftTurnEnterFlow", traffic, 1);
}

fn manager_run(rid: &str, ty: &str, world_cfg: WorldConfig, min_flow: usize) {
    let (t, route, cfg) = b2d_route(rid, ty);
    let ctx = town(&t);
    let start = route[0].waypoint.transform;
    let traffic = world_cfg.vehicles;
    let mut world = World::new(Arc::clone(&ctx), world_cfg, start);
    let (mut m, skipped) = ScenarioManager::new(&route, &[cfg], 11);
    assert_eq!(world.vehicles().is_empty(), traffic == 0);
    assert!(skipped.is_empty(), "{skipped:?}");
    let mut pos = 0.0f64;
    let mut hooks = Vec::new();
    let mut max_flow = 0;
    while world.time_s() < 200.0 {
        let i = pos as usize;
        let tr = route[i.min(route.len() - 1)].waypoint.transform;
        world.set_ego_pose(tr.location.x, tr.location.y, tr.location.z, tr.rotation.yaw);
        let mut c = Control::default();
        hooks.extend_from_slice(m.tick(&mut world, &route, i, &mut c));
        world.step(c);
        max_flow = max_flow.max(
            world
                .vehicles()
                .iter()
                .filter(|v| v.script.is_some())
                .count(),
        );
        if m.outcomes()[0].ended_s.is_some() {
            break;
        }
        pos = (pos + 8.0 * DT_S).min((route.len() - 1) as f64);
    }
    let o = &m.outcomes()[0];
    assert!(o.built_s.is_some() && o.triggered_s.is_some(), "{o:?}");
    assert!(
        o.ended_s.is_some() && !o.timed_out && o.error.is_none(),
        "{o:?}"
    );
    assert!(
        max_flow >= min_flow,
        "{rid}: flow vehicles seen at once: {max_flow}"
    );
    assert!(hooks
        .iter()
        .any(|h| matches!(h, ScenarioHook::ScenarioTimeoutTestStart { .. })));
    assert!(hooks
        .iter()
        .any(|h| matches!(h, ScenarioHook::ScenarioTimeoutTestStop { .. })));
    assert!(!hooks
        .iter()
        .any(|h| matches!(h, ScenarioHook::ScenarioTimeoutFired { .. })));
    assert_eq!(
        world
            .vehicles()
            .iter()
            .filter(|v| v.script.is_some())
            .count(),
        0
    );
}

#[test]
fn every_type_is_claimed_and_bad_parameters_are_errors() {
    let types: Vec<&str> = priboot_sim::scenario::flows::types().collect();
    assert_eq!(types.len(), 15);
    for ty in &types {
        let mut params = vec![];
        if !ty.contains("Junction") && *ty != "SequentialLaneChange" {
            params.push(param_loc("start_actor_flow", 1.0, 2.0, 0.0));
            params.push(param_loc("end_actor_flow", 3.0, 4.0, 0.0));
        }
        let cfg = config(ty, Location::new(0.0, 0.0, 0.0), 0.0, params.clone());
        let b = priboot_sim::scenario::build(&cfg).expect("claimed");
        assert!(b.is_ok(), "{ty}");
        assert!(b.unwrap().blocking(), "{ty} is blocking");
        params.push(Param {
            name: "flow_speed".into(),
            value: ParamValue::Text("fast".into()),
            attributes: vec![("value".into(), "fast".into())],
            line: 7,
        });
        let cfg = config(ty, Location::new(0.0, 0.0, 0.0), 0.0, params);
        let e = priboot_sim::scenario::flows::build(&cfg).expect("claimed");
        match e {
            Err(e) => assert!(e.to_string().contains("flow_speed"), "{e}"),
            Ok(_) => panic!("{ty}: bad flow_speed accepted"),
        }
    }
    // A flow without its start point.
    let cfg = config("EnterActorFlow", Location::new(0.0, 0.0, 0.0), 0.0, vec![]);
    let e = priboot_sim::scenario::flows::build(&cfg)
        .unwrap()
        .err()
        .expect("error");
    assert!(e.to_string().contains("start_actor_flow"), "{e}");
    assert!(priboot_sim::scenario::flows::build(&config(
        "Accident",
        Location::new(0.0, 0.0, 0.0),
        0.0,
        vec![]
    ))
    .is_none());
}

/// The Autopilot (CARLA's BasicAgent) on the real Bench2Drive left turns into a flow and
/// highway merges (four world seeds each): it only brakes for vehicles in its own lane
/// ahead, so now and then it turns or merges into a flow car instead of waiting for a gap;
/// that collision is what the route score pays for. (Until flow cars saw vehicles on the
/// sibling connector of a fork, 5427bae, Town06 26394 seed 0 also stalled after such a
/// collision into a 240 s ScenarioTimeout; that stall was the world's bug, not the agent's.)
#[test]
fn autopilot_turns_across_the_flow_and_is_scored() {
    use priboot_agents::Autopilot;
    use priboot_sim::{run_route_with, NoObserver, RunConfig};
    let mut results = Vec::new();
    for (rid, ty, seed) in [
        ("28099", "SignalizedJunctionLeftTurnEnterFlow"),
        ("28087", "NonSignalizedJunctionLeftTurnEnterFlow"),
        ("28093", "NonSignalizedJunctionLeftTurnEnterFlow"),
        ("26394", "MergerIntoSlowTrafficV2"),
        ("26401", "MergerIntoSlowTrafficV2"),
    ]
    .into_iter()
    .flat_map(|x| (0..4u64).map(move |seed| (x.0, x.1, seed)))
    {
        let (t, kp, cfg) = b2d_instance(rid, ty);
        let ctx = town(&t);
        let dense = RoutePlanner::new(&*ctx.map).plan(&kp).expect("plan");
        let run_cfg = RunConfig {
            world: WorldConfig {
                seed,
                ..empty_world()
            },
            ..RunConfig::default()
        };
        let run = run_route_with(
            &ctx,
            &dense,
            std::slice::from_ref(&cfg),
            &format!("RouteScenario_{rid}_rep0"),
            0,
            &mut Autopilot::new(),
            &run_cfg,
            &mut NoObserver,
        )
        .expect("run");
        let o = &run.scenarios[0];
        assert!(o.triggered_s.is_some() && o.error.is_none(), "{rid}: {o:?}");
        let rec = &run.record;
        eprintln!(
            "{rid} seed {seed}: status {} score {:.1} collisions {} timeouts {} ended {:?} timed out {}",
            rec.status,
            rec.scores.score_composed,
            rec.infractions.collisions_vehicle.len(),
            rec.infractions.scenario_timeouts.len(),
            o.ended_s,
            o.timed_out
        );
        results.push((
            rec.infractions.collisions_vehicle.len(),
            o.timed_out,
            rec.scores.score_composed,
        ));
    }
    // Somewhere it hits the flow, and that costs score.
    assert!(
        results.iter().any(|&(c, to, s)| c > 0 && !to && s < 100.0),
        "no scored collision: {results:?}"
    );
}

/// Background traffic is kept off the flow's entry lanes while it runs.
#[test]
fn background_traffic_is_kept_off_the_flow_entry() {
    let (t, kp, cfg) = b2d_instance("28087", "NonSignalizedJunctionLeftTurnEnterFlow");
    let ctx = town(&t);
    let route = route_points(&ctx, &kp);
    let scen = JunctionTurn::from_config(&cfg, TurnKind::LeftEnterFlow, false).unwrap();
    let mut h = Harness::new(&ctx, route, cfg, scen);
    h.start();
    let source_path = h.scen.flow().unwrap().spec.source.path;
    let mut background_on_source = 0;
    for k in 0..400 {
        if k % 20 == 0 {
            // A background car dropped on the source lane.
            let p = ctx.graph.path(source_path);
            let id = h
                .world
                .spawn_scenario_vehicle(
                    "vehicle.audi.a2",
                    source_path,
                    0.5 * p.length,
                    5.0,
                    vec![],
                    priboot_sim::traffic::VehicleScript::new(9),
                )
                .unwrap();
            priboot_sim::World::release_vehicle(&mut h.world, id);
        }
        h.tick(0.0);
        background_on_source += h
            .world
            .vehicles()
            .iter()
            .filter(|v| v.script.is_none() && v.path == source_path)
            .count();
    }
    assert_eq!(background_on_source, 0);
}
