//! The expert's behaviours, each in a small closed loop on Town01 (or a generated town)
//! with background traffic cleared and scripted actors added to the snapshot the agent
//! sees. Collisions with scripted actors are checked here with the same box test as the
//! world's.

use priboot_agents::expert::hazards::Why;
use priboot_agents::expert::path::LocalPath;
use priboot_agents::Expert;
use priboot_map::{LaneType, Location, Rotation, Transform};
use priboot_routes::{DenseRoute, RoadOption, RoutePoint};
use priboot_sim::geom::Obb;
use priboot_sim::runner::ego_speed_limit_kmh;
use priboot_sim::{
    run_route, Agent, MapContext, Observation, RouteFollower, RunConfig, World, WorldConfig, DT_S,
};
use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3};
use std::sync::{Arc, OnceLock};

fn town01() -> Arc<MapContext> {
    static CTX: OnceLock<Arc<MapContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/maps/Town01.xodr"
        );
        let map = priboot_map::Map::from_file(path).expect("Town01");
        Arc::new(MapContext::new(Arc::new(map)))
    })
    .clone()
}

fn towngen() -> Arc<MapContext> {
    static CTX: OnceLock<Arc<MapContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        let spec = priboot_towngen::TownSpec::new(700.0, 3);
        let text = priboot_towngen::generate_town(&spec).expect("town");
        let map = priboot_map::Map::from_xodr_str("gen", &text).expect("map");
        Arc::new(MapContext::new(Arc::new(map)))
    })
    .clone()
}

/// Route points every metre along a sequence of lane paths.
fn route_along(ctx: &MapContext, paths: &[u32], d0: f64, d_end_last: f64) -> Vec<RoutePoint> {
    let mut out = Vec::new();
    for (k, &p) in paths.iter().enumerate() {
        let lane = ctx.graph.path(p);
        let start = if k == 0 { d0 } else { 0.5 };
        let end = if k + 1 == paths.len() {
            d_end_last.min(lane.length)
        } else {
            lane.length - 0.5
        };
        let mut d = start;
        while d <= end {
            let wp = ctx.map.waypoint_on_lane(lane.lane_index, lane.road_s_at(d));
            out.push(RoutePoint {
                waypoint: wp,
                option: RoadOption::LaneFollow,
            });
            d += 1.0;
        }
    }
    out
}

/// A straight-ish driving lane at least `len` metres long outside junctions; with
/// `two_way`, its left neighbour drives the other way.
fn long_lane(ctx: &MapContext, len: f64, two_way: bool) -> u32 {
    (0..ctx.graph.paths.len() as u32)
        .filter(|&p| {
            let l = ctx.graph.path(p);
            if l.lane_type != LaneType::DRIVING || l.is_junction() || l.length < len {
                return false;
            }
            let turn = l
                .seg_yaw_deg
                .iter()
                .map(|y| priboot_sim::lanes::angle_diff_deg(*y, l.seg_yaw_deg[0]).abs())
                .fold(0.0, f64::max);
            let mid = ctx
                .map
                .waypoint_on_lane(l.lane_index, l.road_s_at(0.5 * l.length));
            let left = ctx.map.left_lane(&mid);
            let ok_left = left.is_some_and(|n| {
                n.lane_type == LaneType::DRIVING && (n.lane_id * mid.lane_id < 0) == two_way
            });
            turn < 3.0 && ok_left
        })
        .max_by(|&a, &b| {
            ctx.graph
                .path(a)
                .length
                .total_cmp(&ctx.graph.path(b).length)
        })
        .expect("a long lane")
}

/// How a scripted actor moves.
#[derive(Clone)]
enum Motion {
    /// Along `path` from station `s0` at `speed` (negative: against the path), `lateral`
    /// metres right of it, from time `t0`.
    Along {
        path: LocalPath,
        s0: f64,
        speed: f64,
        lateral: f64,
        t0: f64,
    },
}

#[derive(Clone)]
struct Scripted {
    id: u64,
    type_id: &'static str,
    extent: [f64; 3],
    motion: Motion,
}

impl Scripted {
    fn state(&self, t: f64) -> ActorState {
        let Motion::Along {
            path,
            s0,
            speed,
            lateral,
            t0,
        } = &self.motion;
        let dt = (t - t0).max(0.0);
        let moving = t >= *t0 && {
            let s = s0 + speed * dt;
            s > 0.0 && s < path.length()
        };
        let s = (s0 + speed * dt).clamp(0.0, path.length());
        let (xy, mut yaw) = path.pose_at(s, *lateral);
        if *speed < 0.0 {
            yaw += std::f64::consts::PI;
        }
        let v = if moving { speed.abs() } else { 0.0 };
        ActorState {
            id: self.id,
            class: ActorClass::from_type_id(self.type_id).unwrap_or(ActorClass::StaticProp),
            type_id: self.type_id.to_string(),
            pose: Pose {
                location: Vec3::new(xy[0], xy[1], 0.0),
                yaw_deg: yaw.to_degrees(),
                pitch_deg: 0.0,
                roll_deg: 0.0,
            },
            extent: Vec3::new(self.extent[0], self.extent[1], self.extent[2]),
            velocity: Vec3::new(v * yaw.cos(), v * yaw.sin(), 0.0),
        }
    }
}

/// One tick of a run, as the test sees it.
#[derive(Clone, Debug)]
struct Tick {
    t: f64,
    speed: f64,
    /// Ego centre and heading (degrees), world frame.
    x: f64,
    y: f64,
    yaw_deg: f64,
    /// Ego centre on the route: station, lateral.
    s: f64,
    l: f64,
    limited_by: Option<Why>,
    passing: bool,
    aside: bool,
    backing: bool,
    /// Smallest box distance proxy: true when the ego box overlaps a scripted actor.
    hit: bool,
}

/// Drives `route` with the expert for `seconds` (or to the route end) among `actors`.
fn drive(
    ctx: &Arc<MapContext>,
    route: &[RoutePoint],
    actors: &[Scripted],
    seconds: f64,
    ego_lateral: f64,
) -> Vec<Tick> {
    drive_among(ctx, route, actors, seconds, ego_lateral, &[], false)
}

/// How far the ego must get from a giving-way actor (beyond its closest approach) before
/// that actor can leave, metres.
const GIVE_WAY_M: f64 = 2.0;

/// As [`drive`]; the actors listed in `give_way` stand until the ego has backed away from
/// them by `GIVE_WAY_M` beyond its closest approach, then leave the world (a car that
/// cannot drive while the ego stands in its way, as the world's traffic does). With
/// `green`, every traffic light stays green.
fn drive_among(
    ctx: &Arc<MapContext>,
    route: &[RoutePoint],
    actors: &[Scripted],
    seconds: f64,
    ego_lateral: f64,
    give_way: &[u64],
    green: bool,
) -> Vec<Tick> {
    let mut closest: Vec<f64> = vec![f64::INFINITY; actors.len()];
    let mut gone: Vec<bool> = vec![false; actors.len()];
    let cfg = WorldConfig {
        vehicles: 0,
        walkers: 0,
        props: 0,
        ..WorldConfig::default()
    };
    let start = route[0].waypoint.transform;
    let mut world = World::new(Arc::clone(ctx), cfg, start);
    world.clear_traffic();
    if green {
        for i in 0..world.signals().lights.len() {
            world
                .signals_mut()
                .freeze(i, priboot_sim::signals::TrafficLightState::Green);
        }
    }
    let yaw = start.rotation.yaw.to_radians();
    let l = start.location;
    world.set_ego_pose(
        l.x - yaw.sin() * ego_lateral,
        l.y + yaw.cos() * ego_lateral,
        l.z,
        start.rotation.yaw,
    );
    let full = LocalPath::from_route(route, f64::INFINITY);
    let mut expert = Expert::new();
    expert.setup(route);
    let mut follower = RouteFollower::default();
    let mut snap = world.snapshot();
    let mut out = Vec::new();
    let ext = world.ego_params().extent;
    for _ in 0..(seconds / DT_S) as usize {
        follower.truncate(route, world.ego());
        world.snapshot_into(&mut snap);
        let t = world.time_s();
        snap.actors.extend(
            actors
                .iter()
                .zip(&gone)
                .filter(|(_, g)| !**g)
                .map(|(a, _)| a.state(t)),
        );
        let control = {
            let obs = Observation {
                world: &world,
                snapshot: &snap,
                ego: world.ego(),
                route: follower.remaining(route),
                command: follower.command(route),
                target_point: follower.target_point(route, world.ego()),
                speed_limit_kmh: ego_speed_limit_kmh(&world),
                block_time_s: follower.block_time_s,
                speed_mps: follower.speed_mps,
                time_s: t,
                bev: None,
                masks: None,
            };
            expert.run_step(&obs)
        };
        follower.update_block_time(DT_S);
        world.step(control);
        follower.update_speed(world.ego(), DT_S);
        let e = *world.ego();
        let ego_box = Obb::new(e.x, e.y, e.yaw_deg, ext[0], ext[1]);
        let t = world.time_s();
        for (k, a) in actors.iter().enumerate() {
            if give_way.contains(&a.id) && !gone[k] {
                let p = a.state(t).pose.location;
                let d = (p.x - e.x).hypot(p.y - e.y);
                closest[k] = closest[k].min(d);
                gone[k] = d > closest[k] + GIVE_WAY_M;
            }
        }
        let hit = actors
            .iter()
            .zip(&gone)
            .filter(|(_, g)| !**g)
            .any(|(a, _)| {
                let s = a.state(t);
                Obb::new(
                    s.pose.location.x,
                    s.pose.location.y,
                    s.pose.yaw_deg,
                    s.extent.x,
                    s.extent.y,
                )
                .overlaps(&ego_box)
            });
        let p = full.project(e.x, e.y).expect("on the route");
        out.push(Tick {
            t,
            speed: e.speed_mps,
            x: e.x,
            y: e.y,
            yaw_deg: e.yaw_deg,
            s: p.s,
            l: p.l,
            limited_by: expert.last.limited_by,
            passing: expert.last.passing,
            aside: expert.last.aside,
            backing: expert.last.backing,
            hit,
        });
        if p.s > full.route_end_s.unwrap_or(full.length()) && e.speed_mps < 0.1 {
            break;
        }
    }
    out
}

fn no_hits(ticks: &[Tick]) {
    if let Some(t) = ticks.iter().find(|t| t.hit) {
        panic!("the ego hit a scripted actor at {t:?}");
    }
}

const CAR: [f64; 3] = [2.45, 1.06, 0.75];

#[test]
fn follows_a_straight_lane_to_its_end_near_the_speed_limit() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let ticks = drive(&ctx, &route, &[], 60.0, 0.0);
    let last = ticks.last().unwrap();
    assert!(last.s > 185.0, "stopped at the end: {last:?}");
    let vmax = ticks.iter().map(|t| t.speed).fold(0.0, f64::max);
    let limit = ctx.graph.path(lane).speed_limit_mps.unwrap_or(30.0 / 3.6);
    assert!(
        vmax > limit - 0.5 && vmax < limit + 0.2,
        "top speed {vmax}, limit {limit}"
    );
    let dev = ticks.iter().map(|t| t.l.abs()).fold(0.0, f64::max);
    assert!(dev < 0.3, "lateral deviation {dev}");
    assert!(last.speed < 0.1, "stops at the route end");
}

#[test]
fn follows_a_slower_leader_at_a_safe_gap() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let leader = Scripted {
        id: 7,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 30.0,
            speed: 5.0,
            lateral: 0.0,
            t0: 0.0,
        },
    };
    // 5 m/s is 60 % of Town01's limit: followed, not passed (slower movers are passed).
    let ticks = drive(&ctx, &route, std::slice::from_ref(&leader), 30.0, 0.0);
    no_hits(&ticks);
    assert!(!ticks.iter().any(|t| t.passing), "passed the leader");
    let min_gap = ticks
        .iter()
        .map(|t| 30.0 + 5.0 * t.t - t.s - 2.0 * CAR[0])
        .fold(f64::INFINITY, f64::min);
    assert!(min_gap > 2.5, "bumper gap {min_gap}");
    let end = ticks.last().unwrap();
    assert!((end.speed - 5.0).abs() < 0.5, "matches the leader: {end:?}");
    assert!(matches!(end.limited_by, Some(Why::Leader(7))));
}

#[test]
fn follows_a_car_that_starts_slowly_from_a_queue_at_the_usual_gap() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // Stands 1.5 s (too short to be passed as a standing obstacle), then drives off at
    // 3 m/s: a slow car the ego may not pass (two-way road), so it follows.
    let leader = Scripted {
        id: 8,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 20.0,
            speed: 3.0,
            lateral: 0.0,
            t0: 1.5,
        },
    };
    let ticks = drive(&ctx, &route, std::slice::from_ref(&leader), 28.0, 0.0);
    no_hits(&ticks);
    assert!(!ticks.iter().any(|t| t.passing), "passed the car");
    let end = ticks.last().unwrap();
    let gap = 20.0 + 3.0 * (end.t - 1.5) - end.s - 2.0 * CAR[0];
    // Following: 3 m + 1 s of headway; holding back for a pass it cannot make: 7 m + 1 s.
    assert!(gap > 2.5 && gap < 8.0, "bumper gap {gap} at {end:?}");
    assert!((end.speed - 3.0).abs() < 0.5, "matches the leader: {end:?}");
}

#[test]
fn stops_for_a_pedestrian_crossing_then_goes_on() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 150.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // A walker crossing from the right kerb at station 40, 1.2 m/s, starting at t = 2 s.
    let (p, yaw) = full.pose_at(40.0, 6.0);
    let across = yaw - std::f64::consts::FRAC_PI_2;
    let line: Vec<[f64; 2]> = (0..=14)
        .map(|k| {
            let d = k as f64;
            [p[0] + d * across.cos(), p[1] + d * across.sin()]
        })
        .collect();
    let walker = Scripted {
        id: 9,
        type_id: "walker.pedestrian.0001",
        extent: [0.3, 0.3, 0.9],
        motion: Motion::Along {
            path: LocalPath::from_points(&line, 1.0),
            s0: 0.0,
            speed: 1.2,
            lateral: 0.0,
            t0: 2.0,
        },
    };
    let ticks = drive(&ctx, &route, &[walker], 40.0, 0.0);
    no_hits(&ticks);
    assert!(
        ticks
            .iter()
            .any(|t| t.limited_by == Some(Why::Yield(9)) || t.limited_by == Some(Why::Leader(9))),
        "the walker slowed the ego"
    );
    assert!(ticks.last().unwrap().s > 120.0, "went on after the walker");
}

fn parked_car_ahead(full: &LocalPath, at: f64) -> Scripted {
    Scripted {
        id: 11,
        type_id: "vehicle.lincoln.mkz_2020",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: at,
            speed: 0.0,
            lateral: 0.3,
            t0: 0.0,
        },
    }
}

#[test]
fn passes_a_parked_car_through_the_opposite_lane_and_returns() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let ticks = drive(&ctx, &route, &[parked_car_ahead(&full, 60.0)], 50.0, 0.0);
    no_hits(&ticks);
    assert!(ticks.iter().any(|t| t.passing), "never passed");
    let beside = ticks
        .iter()
        .find(|t| (t.s - 60.0).abs() < 1.0)
        .expect("reached the car");
    assert!(
        beside.l < -2.0,
        "beside the car in the other lane: {beside:?}"
    );
    let end = ticks.last().unwrap();
    assert!(end.s > 150.0 && end.l.abs() < 0.3, "back in lane: {end:?}");
}

#[test]
fn waits_for_oncoming_traffic_before_passing() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let w = route[0].waypoint.lane_width;
    // Oncoming in the other lane, from station 120 at 8 m/s: too close to pass before it.
    let oncoming = Scripted {
        id: 12,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 120.0,
            speed: -8.0,
            lateral: -w,
            t0: 0.0,
        },
    };
    let ticks = drive(
        &ctx,
        &route,
        &[parked_car_ahead(&full, 50.0), oncoming],
        50.0,
        0.0,
    );
    no_hits(&ticks);
    let first_pass = ticks.iter().find(|t| t.passing).expect("passed at last");
    // The oncoming car is abreast of the ego when 190 - 8 t = s.
    let meet = ticks
        .iter()
        .find(|t| 120.0 - 8.0 * t.t <= t.s)
        .expect("they met");
    assert!(
        first_pass.t > meet.t - 1.0,
        "pulled out at {} before the oncoming car went by at {}",
        first_pass.t,
        meet.t
    );
    assert!(ticks.last().unwrap().s > 120.0);
}

#[test]
fn leaves_a_parking_spot_after_the_approaching_car() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 40.0, 150.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // The route lane continues behind the spot: a car comes from 15 m behind at 8 m/s.
    let behind_route = route_along(&ctx, &[lane], 0.5, 200.0);
    let behind = LocalPath::from_route(&behind_route, f64::INFINITY);
    let car = Scripted {
        id: 13,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: behind,
            s0: 25.0,
            speed: 8.0,
            lateral: 0.0,
            t0: 0.0,
        },
    };
    let ticks = drive(&ctx, &route, &[car], 30.0, 2.6);
    no_hits(&ticks);
    // It has to wait: the car's rear passes the spot (station 0 of the route) at 2.2 s.
    let merged = ticks.iter().find(|t| t.l.abs() < 1.0).expect("merged");
    assert!(merged.t > 2.2, "merged at {} in front of the car", merged.t);
    let end = ticks.last().unwrap();
    assert!(end.s > 60.0 && end.l.abs() < 0.3, "{end:?}");
    assert!(full.length() > 100.0);
}

/// A bicycle riding at `speed` near the right edge of the ego's lane from station `at`.
fn bicycle_ahead(full: &LocalPath, at: f64, speed: f64, w: f64) -> Scripted {
    Scripted {
        id: 15,
        type_id: "vehicle.bh.crossbike",
        extent: [0.74, 0.43, 0.55],
        motion: Motion::Along {
            path: full.clone(),
            s0: at,
            speed,
            lateral: 0.25 * w,
            t0: 0.0,
        },
    }
}

#[test]
fn passes_a_slow_bicycle_through_the_opposite_lane_and_returns() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let w = route[0].waypoint.lane_width;
    let bike = bicycle_ahead(&full, 35.0, 2.5, w);
    let ticks = drive(&ctx, &route, &[bike], 45.0, 0.0);
    no_hits(&ticks);
    assert!(ticks.iter().any(|t| t.passing), "never passed");
    // Following it, the ego would be behind the bicycle (35 + 2.5 t) all along.
    let at20 = ticks.iter().find(|t| t.t >= 20.0).expect("20 s driven");
    assert!(
        at20.s > 35.0 + 2.5 * at20.t + 5.0,
        "still behind the bicycle: {at20:?}"
    );
    let beside = ticks
        .iter()
        .find(|t| (t.s - (35.0 + 2.5 * t.t)).abs() < 1.0)
        .expect("beside the bicycle once");
    assert!(
        beside.l < -1.0,
        "beside the bicycle, shifted left: {beside:?}"
    );
    let end = ticks.last().unwrap();
    assert!(
        end.s > 180.0 && end.l.abs() < 0.3 && !end.passing,
        "back in lane at the end: {end:?}"
    );
}

#[test]
fn waits_for_oncoming_traffic_before_passing_a_slow_bicycle() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let w = route[0].waypoint.lane_width;
    let bike = bicycle_ahead(&full, 35.0, 2.5, w);
    // Oncoming from station 150 at 8 m/s: it meets the ego while the ego is behind the
    // bicycle, too soon for a pass before it.
    let oncoming = Scripted {
        id: 16,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 150.0,
            speed: -8.0,
            lateral: -w,
            t0: 0.0,
        },
    };
    let ticks = drive(&ctx, &route, &[bike, oncoming], 45.0, 0.0);
    no_hits(&ticks);
    let first_pass = ticks.iter().find(|t| t.passing).expect("passed at last");
    let meet = ticks
        .iter()
        .find(|t| 150.0 - 8.0 * t.t <= t.s)
        .expect("they met");
    assert!(
        first_pass.t > meet.t - 1.0,
        "pulled out at {} before the oncoming car went by at {}",
        first_pass.t,
        meet.t
    );
    let end = ticks.last().unwrap();
    assert!(
        end.s > 35.0 + 2.5 * end.t + 5.0,
        "still behind the bicycle: {end:?}"
    );
}

#[test]
fn moves_aside_for_an_emergency_vehicle_from_behind() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 40.0, 200.0);
    let behind_route = route_along(&ctx, &[lane], 0.5, 200.0);
    let behind = LocalPath::from_route(&behind_route, f64::INFINITY);
    // A police car overtakes half in the oncoming lane: only room if the ego keeps right.
    let ev = Scripted {
        id: 14,
        type_id: "vehicle.dodge.charger_police_2020",
        extent: [2.5, 1.0, 0.8],
        motion: Motion::Along {
            path: behind,
            s0: 0.0,
            speed: 16.0,
            lateral: -1.9,
            t0: 4.0,
        },
    };
    let ticks = drive(&ctx, &route, &[ev], 25.0, 0.0);
    no_hits(&ticks);
    assert!(ticks.iter().any(|t| t.aside), "never moved aside");
    let end = ticks.last().unwrap();
    assert!(!end.aside && end.l.abs() < 0.4, "back in lane: {end:?}");
}

#[test]
fn stops_making_room_for_a_standing_emergency_vehicle_and_passes_an_obstacle() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 40.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // A police car closes from behind, then stops 10 m behind the start (queued, or
    // waiting itself) and never comes; a car is parked in the lane ahead.
    let behind_route = route_along(&ctx, &[lane], 0.5, 30.0);
    let behind = LocalPath::from_route(&behind_route, f64::INFINITY);
    let ev = Scripted {
        id: 15,
        type_id: "vehicle.dodge.charger_police_2020",
        extent: [2.5, 1.0, 0.8],
        motion: Motion::Along {
            path: behind,
            s0: 0.0,
            speed: 10.0,
            lateral: 0.0,
            t0: 1.0,
        },
    };
    let ticks = drive(
        &ctx,
        &route,
        &[ev, parked_car_ahead(&full, 40.0)],
        45.0,
        0.0,
    );
    no_hits(&ticks);
    assert!(ticks.iter().any(|t| t.aside), "never moved aside");
    assert!(
        ticks.iter().any(|t| t.passing),
        "never passed the parked car"
    );
    let end = ticks.last().unwrap();
    assert!(end.s > 100.0, "stuck behind the parked car: {end:?}");
}

#[test]
fn drives_over_flat_debris() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 150.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // ControlLoss's dirt patch lies in the lane: the world lets cars drive over it.
    let debris = Scripted {
        id: 18,
        type_id: "static.prop.dirtdebris01",
        extent: [1.0, 1.0, 0.05],
        motion: Motion::Along {
            path: full.clone(),
            s0: 40.0,
            speed: 0.0,
            lateral: 0.0,
            t0: 0.0,
        },
    };
    let ticks = drive(&ctx, &route, &[debris], 30.0, 0.0);
    assert!(
        !ticks
            .iter()
            .any(|t| t.passing || t.limited_by == Some(Why::Leader(18))),
        "treated the debris as an obstacle"
    );
    let beside = ticks
        .iter()
        .find(|t| (t.s - 40.0).abs() < 1.0)
        .expect("reached it");
    assert!(beside.l.abs() < 0.3 && beside.speed > 5.0, "{beside:?}");
}

#[test]
fn backs_off_for_a_car_that_waits_nose_to_nose() {
    let ctx = town01();
    let lane = long_lane(&ctx, 200.0, true);
    let route = route_along(&ctx, &[lane], 5.0, 200.0);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    // A car standing half in the ego lane facing the ego (a negligible negative speed
    // turns it round), that cannot move on while the ego stands in front of it.
    let car = Scripted {
        id: 16,
        type_id: "vehicle.audi.a2",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 40.0,
            speed: -1e-9,
            lateral: -0.6,
            t0: 0.0,
        },
    };
    // A parked car in the opposite lane beside it: no room to pass.
    let w = route[0].waypoint.lane_width;
    let parked = Scripted {
        id: 17,
        type_id: "vehicle.lincoln.mkz_2020",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: 40.0,
            speed: -1e-9,
            lateral: -w - 0.3,
            t0: 0.0,
        },
    };
    let ticks = drive_among(&ctx, &route, &[car, parked], 60.0, 0.0, &[16], false);
    no_hits(&ticks);
    let first = ticks.iter().position(|t| t.backing).unwrap_or_else(|| {
        panic!(
            "never backed off: {:?}",
            ticks.iter().step_by(100).collect::<Vec<_>>()
        )
    });
    assert!(
        ticks[..first]
            .iter()
            .rev()
            .take(200)
            .all(|t| t.speed.abs() < 0.1),
        "backed off before standing 10 s"
    );
    let stood = ticks[first].s;
    let lowest = ticks[first..]
        .iter()
        .map(|t| t.s)
        .fold(f64::INFINITY, f64::min);
    assert!(stood - lowest < 3.6, "backed off {} m", stood - lowest);
    let end = ticks.last().unwrap();
    assert!(end.s > 100.0, "stuck in front of the waiting car: {end:?}");
}

/// A route across a junction from approach `a` through junction lane `j` onward.
fn across_junction(ctx: &MapContext, a: u32, j: u32) -> Vec<RoutePoint> {
    let jl = ctx.graph.path(j);
    let exit = jl.next[0];
    let al = ctx.graph.path(a);
    route_along(ctx, &[a, j, exit], (al.length - 60.0).max(0.5), 40.0)
}

/// The straightest junction lane out of `a`.
fn straight_on(ctx: &MapContext, a: u32) -> Option<u32> {
    ctx.graph
        .path(a)
        .next
        .iter()
        .copied()
        .filter(|&j| !ctx.graph.path(j).next.is_empty())
        .min_by(|&x, &y| {
            let turn = |p: u32| {
                let l = ctx.graph.path(p);
                priboot_sim::lanes::angle_diff_deg(
                    l.seg_yaw_deg[l.seg_yaw_deg.len() - 1],
                    l.seg_yaw_deg[0],
                )
                .abs()
            };
            turn(x).total_cmp(&turn(y))
        })
}

#[test]
fn stops_at_red_lights_and_never_crosses_one() {
    let ctx = town01();
    // Every lit approach of Town01 with a long enough lane, one run each would be slow:
    // drive several approaches for 40 s each, in order, until one met a red light.
    let world = World::new(
        Arc::clone(&ctx),
        WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
        Transform {
            location: Location::new(0.0, 0.0, 0.0),
            rotation: Rotation::default(),
        },
    );
    let approaches: Vec<u32> = world
        .signals()
        .lights
        .iter()
        .flat_map(|l| l.approach_paths.iter().copied())
        .filter(|&p| ctx.graph.path(p).length > 70.0)
        .take(4)
        .collect();
    let mut stopped_at_red = 0;
    for a in approaches {
        let Some(j) = straight_on(&ctx, a) else {
            continue;
        };
        let route = across_junction(&ctx, a, j);
        let dense = DenseRoute { points: route };
        let run = run_route(
            &ctx,
            &dense,
            "RouteScenario_0_rep0",
            0,
            &mut Expert::new(),
            &RunConfig {
                world: WorldConfig {
                    vehicles: 0,
                    walkers: 0,
                    props: 0,
                    ..WorldConfig::default()
                },
                max_ticks: 20 * 60,
                ..RunConfig::default()
            },
        )
        .expect("run");
        assert!(
            run.record.infractions.red_light.is_empty(),
            "{:#?}",
            run.record.infractions
        );
        assert!(run.record.infractions.collisions_layout.is_empty());
        // A 100 m route at 8.3 m/s takes ~15 s; much longer means it waited at a red.
        if run.record.meta.duration_game > 20.0 {
            stopped_at_red += 1;
        }
        assert!(
            run.record.scores.score_route > 99.0,
            "{:#?}",
            run.record.scores
        );
    }
    assert!(stopped_at_red > 0, "no approach met a red light");
}

#[test]
fn stops_at_a_stop_sign_then_goes_on() {
    let ctx = towngen();
    let world = World::new(
        Arc::clone(&ctx),
        WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
        Transform {
            location: Location::new(0.0, 0.0, 0.0),
            rotation: Rotation::default(),
        },
    );
    let a = world
        .signals()
        .stops
        .iter()
        .flat_map(|s| s.approach_paths.iter().copied())
        .find(|&p| ctx.graph.path(p).length > 40.0)
        .expect("a stop-sign approach");
    let j = straight_on(&ctx, a).expect("a way on");
    let route = across_junction(&ctx, a, j);
    let run = run_route(
        &ctx,
        &DenseRoute { points: route },
        "RouteScenario_0_rep0",
        0,
        &mut Expert::new(),
        &RunConfig {
            world: WorldConfig {
                vehicles: 0,
                walkers: 0,
                props: 0,
                ..WorldConfig::default()
            },
            max_ticks: 20 * 60,
            ..RunConfig::default()
        },
    )
    .expect("run");
    assert!(
        run.record.infractions.stop_infraction.is_empty(),
        "{:#?}",
        run.record.infractions
    );
    assert!(
        run.record.scores.score_route > 99.0,
        "{:#?}",
        run.record.scores
    );
}

/// Do two lane polylines cross (away from a shared start)?
fn crosses(a: &priboot_sim::LanePath, b: &priboot_sim::LanePath) -> bool {
    let s0 = a.points[0];
    let t0 = b.points[0];
    if (s0[0] - t0[0]).hypot(s0[1] - t0[1]) < 1.0 {
        return false;
    }
    for p in a.points.windows(2) {
        for q in b.points.windows(2) {
            let (r0, r1) = (p[1][0] - p[0][0], p[1][1] - p[0][1]);
            let (u0, u1) = (q[1][0] - q[0][0], q[1][1] - q[0][1]);
            let den = r0 * u1 - r1 * u0;
            if den.abs() < 1e-9 {
                continue;
            }
            let (dx, dy) = (q[0][0] - p[0][0], q[0][1] - p[0][1]);
            let t = (dx * u1 - dy * u0) / den;
            let u = (dx * r1 - dy * r0) / den;
            if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                return true;
            }
        }
    }
    false
}

#[test]
fn yields_to_crossing_traffic_after_a_stop_sign() {
    let ctx = towngen();
    let world = World::new(
        Arc::clone(&ctx),
        WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
        Transform {
            location: Location::new(0.0, 0.0, 0.0),
            rotation: Rotation::default(),
        },
    );
    let g = &ctx.graph;
    // A stop approach, its straight way on, and a crossing junction lane fed by a long
    // enough lane of another road.
    let (a, j, k) = world
        .signals()
        .stops
        .iter()
        .flat_map(|s| s.approach_paths.iter().copied())
        .filter(|&p| g.path(p).length > 40.0)
        .find_map(|a| {
            let j = straight_on(&ctx, a)?;
            let jl = g.path(j);
            let k = (0..g.paths.len() as u32).find(|&k| {
                let kl = g.path(k);
                kl.junction_id == jl.junction_id
                    && kl.road_id != jl.road_id
                    && !kl.next.is_empty()
                    && kl.prev.iter().any(|&p| g.path(p).length > 40.0 && p != a)
                    && crosses(jl, kl)
            })?;
            Some((a, j, k))
        })
        .expect("a stop junction with crossing lanes");
    let route = across_junction(&ctx, a, j);
    let feeder = *g
        .path(k)
        .prev
        .iter()
        .find(|&&p| g.path(p).length > 40.0)
        .unwrap();
    let cross_route = route_along(&ctx, &[feeder, k, g.path(k).next[0]], 0.5, 60.0);
    let cross = LocalPath::from_route(&cross_route, f64::INFINITY);
    // A stream of three cars, 20 m apart, crossing at 6 m/s while the ego arrives.
    let to_junction = g.path(feeder).length;
    let cars: Vec<Scripted> = (0..3)
        .map(|i| Scripted {
            id: 20 + i,
            type_id: "vehicle.audi.a2",
            extent: CAR,
            motion: Motion::Along {
                path: cross.clone(),
                s0: to_junction - 60.0 - 20.0 * i as f64,
                speed: 6.0,
                lateral: 0.0,
                t0: 0.0,
            },
        })
        .collect();
    let ticks = drive(&ctx, &route, &cars, 60.0, 0.0);
    no_hits(&ticks);
    assert!(
        ticks
            .iter()
            .any(|t| matches!(t.limited_by, Some(Why::Yield(20..=22)))),
        "never yielded to the crossing cars"
    );
    assert!(
        ticks
            .iter()
            .any(|t| matches!(t.limited_by, Some(Why::StopSign(_)))),
        "stopped at the sign"
    );
    let end = ticks.last().unwrap();
    assert!(end.s > 90.0, "crossed the junction: {end:?}");
}

/// A loop around a block: a straight lane `a` (at least 30 m) and the lanes that lead from
/// its end back to its start, the loop shorter than `max_loop` metres and longer than
/// `min_total` together with `a` (first found, in lane order).
fn block_loop(ctx: &MapContext, max_loop: f64, min_total: f64) -> Option<(u32, Vec<u32>)> {
    fn search(
        ctx: &MapContext,
        a: u32,
        at: u32,
        len: f64,
        max_loop: f64,
        chain: &mut Vec<u32>,
    ) -> bool {
        if chain.len() > 12 {
            return false;
        }
        for &n in &ctx.graph.path(at).next {
            if n == a {
                return true;
            }
            let l = ctx.graph.path(n);
            if l.lane_type != LaneType::DRIVING || len + l.length > max_loop || chain.contains(&n) {
                continue;
            }
            chain.push(n);
            if search(ctx, a, n, len + l.length, max_loop, chain) {
                return true;
            }
            chain.pop();
        }
        false
    }
    (0..ctx.graph.paths.len() as u32).find_map(|a| {
        let l = ctx.graph.path(a);
        if l.lane_type != LaneType::DRIVING || l.is_junction() || l.length < 30.0 {
            return None;
        }
        let turn = l
            .seg_yaw_deg
            .iter()
            .map(|y| priboot_sim::lanes::angle_diff_deg(*y, l.seg_yaw_deg[0]).abs())
            .fold(0.0, f64::max);
        if turn > 2.0 {
            return None;
        }
        let mut chain = Vec::new();
        let found = search(ctx, a, a, 0.0, max_loop, &mut chain);
        let loop_len: f64 = chain.iter().map(|&p| ctx.graph.path(p).length).sum();
        (found && loop_len + l.length > min_total).then_some((a, chain))
    })
}

/// Dataset route 12 (Town04) went round a block and back onto the lane it was on: at the
/// turn into the block the expert's path, cut at its length limit, ended on that lane
/// behind the ego, the ego's station jumped to the extension of the path's last segment
/// (175 m on) and the ego drove straight through its turn ("Agent deviated from the
/// route"). Here the same block of Town04 (the first loop found: road 10, 36 m, and 139 m
/// round the block): the lane, round the block back onto it, along it again and on.
#[test]
fn drives_a_route_that_loops_round_a_block_back_onto_its_lane() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town04.xodr"
    );
    let ctx = Arc::new(MapContext::new(Arc::new(
        priboot_map::Map::from_file(path).expect("Town04"),
    )));
    // The path is 150 m: a loop shorter than that and longer with its lane makes the path
    // end on the lane behind the ego once the ego is at the turn.
    let (a, ring) = block_loop(&ctx, 140.0, 170.0).expect("a block loop");
    let j = straight_on(&ctx, a).expect("a lane on");
    let exit = ctx.graph.path(j).next[0];
    let mut lanes = vec![a];
    lanes.extend(&ring);
    lanes.extend([a, j, exit]);
    // From the lane's start, lights green: the ego reaches the turn at about 8 m/s, as
    // route 12 did. (Whether the ego then stays on the extension line, as in route 12, or
    // the turn pulls it back after a second, as here, depends on centimetres; the jump
    // shows as a turn entered far too fast.)
    let route = route_along(&ctx, &lanes, 0.5, 30.0);
    let ticks = drive_among(&ctx, &route, &[], 120.0, 0.0, &[], true);
    // Never off the route (the nearest route segment, looping or not), and round the
    // whole block: every route point passed within 2 m (the tight corners are cut by up to 1.3 m).
    let off = ticks.iter().map(|t| t.l.abs()).fold(0.0, f64::max);
    let worst = ticks
        .iter()
        .max_by(|a, b| a.l.abs().total_cmp(&b.l.abs()))
        .unwrap();
    assert!(off < 2.0, "left the route by {off:.1} m: {worst:?}");
    for (i, p) in route.iter().enumerate() {
        let l = p.location();
        let d = ticks
            .iter()
            .map(|t| (l.x - t.x).hypot(l.y - t.y))
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 2.0,
            "route point {i} of {} at ({:.1}, {:.1}) missed by {d:.1} m",
            route.len(),
            l.x,
            l.y
        );
    }
    // Through the turns at the curve speed (2.8 m/s^2 planned): lateral acceleration,
    // speed x yaw rate, over 0.5 s windows.
    let w = (0.5 / DT_S) as usize;
    let lat = ticks
        .windows(w + 1)
        .map(|k| {
            let (a, b) = (&k[0], &k[w]);
            let turn = priboot_sim::lanes::angle_diff_deg(b.yaw_deg, a.yaw_deg).to_radians();
            0.5 * (a.speed + b.speed) * turn.abs() / (b.t - a.t)
        })
        .fold(0.0, f64::max);
    // (Before the fix: 8.8 m/s^2 at the turn into the block, entered at 9.5 m/s with the
    // station 175 m on; 3.8 after.)
    assert!(lat < 5.0, "lateral acceleration {lat:.1} m/s^2");
    let end = route.last().unwrap().location();
    let last = ticks.last().unwrap();
    let d_end = (end.x - last.x).hypot(end.y - last.y);
    assert!(
        d_end < 6.0,
        "did not reach the route end ({d_end:.1} m away): {last:?}"
    );
}

/// Town07 route 101 (the validation set of docs/agents.md): a car parked askew in a
/// tapered parking bay just before a junction stuck its nose into the ego's lane; no pass
/// is planned that close to a junction, and the ego waited behind it until "Agent got
/// blocked" at 10 % of the route. Here: a car standing beside the lane, 0.9 m of it inside,
/// 8 m before a junction the route crosses. The ego nudges by within its lane.
#[test]
fn nudges_by_a_car_sticking_into_the_lane_before_a_junction() {
    let ctx = town01();
    // The first straight two-way lane of at least 80 m that ends at a junction.
    let (a, j) = (0..ctx.graph.paths.len() as u32)
        .filter(|&p| {
            let l = ctx.graph.path(p);
            l.lane_type == LaneType::DRIVING && !l.is_junction() && l.length >= 80.0
        })
        .find_map(|p| {
            let j = straight_on(&ctx, p)?;
            ctx.graph.path(j).is_junction().then_some((p, j))
        })
        .expect("an approach");
    let route = across_junction(&ctx, a, j);
    let full = LocalPath::from_route(&route, f64::INFINITY);
    let entry = full
        .pts
        .iter()
        .find(|p| p.in_junction)
        .map(|p| p.s)
        .expect("a junction on the route");
    let half_lane = 0.5 * full.pts[0].lane_width;
    // Parallel to the lane, its inner side 0.9 m inside the lane, its rear 8 m before
    // the junction.
    let car = Scripted {
        id: 21,
        type_id: "vehicle.lincoln.mkz_2020",
        extent: CAR,
        motion: Motion::Along {
            path: full.clone(),
            s0: entry - 8.0 - CAR[0],
            speed: 0.0,
            lateral: half_lane - 0.9 + CAR[1],
            t0: 0.0,
        },
    };
    let ticks = drive_among(&ctx, &route, &[car], 60.0, 0.0, &[], true);
    no_hits(&ticks);
    let end = ticks.last().unwrap();
    assert!(
        end.s > entry + 20.0,
        "stuck behind the car (junction at {entry:.1}): {end:?}"
    );
    // Within its own lane all along: never more than the lane allows to the left.
    let ext = priboot_sim::VehicleParams::MKZ_2020.extent;
    let left = ticks.iter().map(|t| -t.l).fold(0.0, f64::max);
    assert!(
        left < half_lane - ext[1],
        "shifted {left:.2} m, out of the lane"
    );
    assert!(ticks.iter().any(|t| t.passing), "no nudge");
}
