//! Shared by the junction and crossing scenario tests: real towns loaded once, Bench2Drive
//! routes planned, and a closed loop (world + ScenarioManager + a scripted driver) whose
//! every tick a closure can inspect with full access to the world.

#![allow(dead_code)]

use priboot_routes::{RoutePlanner, RoutePoint, ScenarioConfig};
use priboot_sim::agent::RouteFollower;
use priboot_sim::follow::pursue;
use priboot_sim::scenario::ScenarioManager;
use priboot_sim::{Control, MapContext, World, WorldConfig};
use std::sync::Arc;

pub use crate::common::{bench2drive, town};

/// A Bench2Drive route: its town, dense route and the scenarios the Leaderboard keeps on it.
pub fn b2d_route(id: &str) -> (Arc<MapContext>, Vec<RoutePoint>, Vec<ScenarioConfig>) {
    let r = bench2drive()
        .route(id)
        .unwrap_or_else(|| panic!("route {id}"));
    let ctx = town(&r.town);
    let dense = RoutePlanner::new(&*ctx.map)
        .plan(&r.keypoints)
        .expect("plan");
    let scen = dense.scenarios_on_route(r).into_iter().cloned().collect();
    (ctx, dense.points, scen)
}

/// The one scenario of `kind` on a route.
pub fn only(scenarios: &[ScenarioConfig], kind: &str) -> ScenarioConfig {
    let v: Vec<_> = scenarios
        .iter()
        .filter(|s| s.scenario_type == kind)
        .collect();
    assert_eq!(v.len(), 1, "{kind} instances: {scenarios:?}");
    v[0].clone()
}

/// The same instance as another type (a real spot reused for a type our towns lack).
pub fn retyped(cfg: &ScenarioConfig, kind: &str) -> ScenarioConfig {
    let mut c = cfg.clone();
    c.scenario_type = kind.to_string();
    c.name = format!("{kind}_1");
    c.params.clear();
    c
}

/// How the scripted ego drives.
#[derive(Clone, Copy, Debug)]
pub struct Driver {
    pub speed_mps: f64,
    /// Brake for actors (vehicles, scenario actors) in the corridor ahead.
    pub careful: bool,
}

pub const CAREFUL: Driver = Driver {
    speed_mps: 6.0,
    careful: true,
};
pub const RECKLESS: Driver = Driver {
    speed_mps: 6.0,
    careful: false,
};

/// Pure pursuit along the route; a careful driver stops for anything in a 2 m-wide corridor
/// within its stopping distance.
pub fn drive_control(world: &World, route: &[RoutePoint], head: usize, d: Driver) -> Control {
    let rest = &route[head.min(route.len() - 1)..];
    if rest.len() < 3 {
        return Control::brake(1.0);
    }
    let p = rest.get(6).unwrap_or(rest.last().unwrap()).location();
    let mut c = pursue(world.ego(), world.ego_params(), p.x, p.y, d.speed_mps);
    if d.careful {
        let e = world.ego();
        let (s, co) = e.yaw_deg.to_radians().sin_cos();
        let reach = 5.0 + 1.2 * e.speed_mps + 0.5 * e.speed_mps * e.speed_mps / 4.0;
        let blocked = |x: f64, y: f64| {
            let (dx, dy) = (x - e.x, y - e.y);
            let fx = co * dx + s * dy;
            let fy = -s * dx + co * dy;
            fx > 0.0 && fx < reach && fy.abs() < 2.0
        };
        let hit = world
            .vehicles()
            .iter()
            .any(|v| blocked(v.pose[0], v.pose[1]))
            || world
                .scripted()
                .iter()
                .any(|a| a.collides && blocked(a.pose[0], a.pose[1]));
        if hit {
            c = Control::brake(1.0);
        }
    }
    c
}

/// One tick as a test sees it.
pub struct Tick<'a> {
    pub tick: u64,
    pub world: &'a World,
    pub manager: &'a ScenarioManager,
    pub head: usize,
}

/// Runs the route in an empty world with `scenarios` for at most `max_s` game seconds (or
/// until the route end), calling `watch` after every step. Returns the manager.
pub fn run(
    ctx: &Arc<MapContext>,
    route: &[RoutePoint],
    scenarios: &[ScenarioConfig],
    driver: Driver,
    max_s: f64,
    watch: impl FnMut(&Tick<'_>),
) -> ScenarioManager {
    let cfg = crate::common::seeded_empty_world(11);
    run_in(cfg, ctx, route, scenarios, driver, max_s, watch)
}

/// [`run`] in a world with `cfg`'s traffic.
pub fn run_in(
    cfg: WorldConfig,
    ctx: &Arc<MapContext>,
    route: &[RoutePoint],
    scenarios: &[ScenarioConfig],
    driver: Driver,
    max_s: f64,
    mut watch: impl FnMut(&Tick<'_>),
) -> ScenarioManager {
    let mut world = World::new(Arc::clone(ctx), cfg, route[0].waypoint.transform);
    let (mut manager, skipped) = ScenarioManager::new(route, scenarios, 11);
    assert!(skipped.is_empty(), "skipped: {skipped:?}");
    let mut follower = RouteFollower::default();
    let mut tick = 0;
    while world.time_s() < max_s && follower.head + 3 < route.len() {
        follower.truncate(route, world.ego());
        let control = drive_control(&world, route, follower.head, driver);
        let mut applied = control;
        manager.tick(&mut world, route, follower.head, &mut applied);
        world.step(applied);
        watch(&Tick {
            tick,
            world: &world,
            manager: &manager,
            head: follower.head,
        });
        tick += 1;
    }
    for o in manager.outcomes() {
        assert!(o.error.is_none(), "{}: {:?}", o.name, o.error);
    }
    manager
}

/// Lateral offset (m, + right) of (x, y) from the line through `p` heading `yaw_deg`.
pub fn lateral_of(p: [f64; 2], yaw_deg: f64, x: f64, y: f64) -> f64 {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    -s * (x - p[0]) + c * (y - p[1])
}
