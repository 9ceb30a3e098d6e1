//! The actor-flow scenario family on real towns: flows spawn at their source at the
//! configured gaps and speed, reach their sink, lights are frozen as scenario_runner does,
//! and each type ends on its own condition. Real Bench2Drive instances on Town04 / Town06
//! are run from bench2drive220.xml; the other types use hand-made configs at junctions and
//! ramps of Town01 / Town04 / Town06.

use priboot_criteria::ScenarioHook;
use priboot_map::{LaneType, Location, Map};
use priboot_routes::{
    read_route_file, Param, ParamValue, RouteFile, RoutePlanner, RoutePoint, ScenarioConfig,
    TriggerPoint,
};
use priboot_sim::ego::Control;
use priboot_sim::scenario::flows::actor_flow::ActorFlow;
use priboot_sim::scenario::flows::roads::{RoadFlow, RoadKind};
use priboot_sim::scenario::flows::turns::{JunctionTurn, TurnKind};
use priboot_sim::scenario::support::nearest_route_index;
use priboot_sim::scenario::{Scenario, ScenarioCtx, ScenarioManager, Status};
use priboot_sim::signals::TrafficLightState;
use priboot_sim::{MapContext, World, WorldConfig, DT_S};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, OnceLock};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn town(name: &str) -> Arc<MapContext> {
    static TOWNS: OnceLock<std::sync::Mutex<HashMap<String, Arc<MapContext>>>> = OnceLock::new();
    let towns = TOWNS.get_or_init(Default::default);
    let mut t = towns.lock().unwrap();
    t.entry(name.to_string())
        .or_insert_with(|| {
            let map = Map::from_file(format!("{DATA}/maps/{name}.xodr")).expect("map");
            Arc::new(MapContext::new(Arc::new(map)))
        })
        .clone()
}

fn bench2drive() -> &'static RouteFile {
    static FILE: OnceLock<RouteFile> = OnceLock::new();
    FILE.get_or_init(|| {
        read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml"))).expect("routes")
    })
}

fn empty() -> WorldConfig {
    WorldConfig {
        vehicles: 0,
        walkers: 0,
        props: 0,
        ..WorldConfig::default()
    }
}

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
        let world = World::new(Arc::clone(ctx), empty(), start);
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

/// The route of a bench2drive220 instance and its scenario config.
fn b2d_instance(route_id: &str, scenario_type: &str) -> (String, Vec<Location>, ScenarioConfig) {
    let file = bench2drive();
    let r = file.route(route_id).expect("route id");
    let cfg = r
        .scenarios
        .iter()
        .find(|s| s.scenario_type == scenario_type)
        .expect("scenario")
        .clone();
    (r.town.clone(), r.keypoints.clone(), cfg)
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

fn config(
    scenario_type: &str,
    trigger: Location,
    yaw_deg: f64,
    params: Vec<Param>,
) -> ScenarioConfig {
    ScenarioConfig {
        name: format!("{scenario_type}_1"),
        scenario_type: scenario_type.into(),
        trigger: TriggerPoint {
            location: trigger,
            yaw_deg,
        },
        params,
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
