//! One Leaderboard 2.0 route in the world: spawn the ego at the route start, tick agent →
//! world → criteria at 20 Hz until the referee ends the route, and write its record.

use crate::agent::{Agent, BevView, Observation, RouteFollower};
use crate::ego::Control;
use crate::scenario::{ScenarioManager, ScenarioOutcome, SkippedScenario};
use crate::world::{MapContext, World, WorldConfig, DT_S};
use priboot_bev::{BevConfig, BevRenderer, Preset, RgbImage};
use priboot_criteria::{
    CollisionEvent as RefCollision, CriteriaConfig, EndReason, Infraction, LightState,
    RouteCriteria, RunMeta, TickInput,
};
use priboot_map::{Location, Rotation, Transform};
use priboot_routes::{DenseRoute, RoadOption, RoutePoint, ScenarioConfig};
use priboot_scoring::results::RouteRecord;
use priboot_snapshot::{StopZone, TrafficLightState, Vec3, WorldSnapshot};
use std::sync::Arc;
use std::time::Instant;

/// Settings of one route run.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub world: WorldConfig,
    pub criteria: CriteriaConfig,
    /// Record the ego trajectory (for the replay plot).
    pub record_trajectory: bool,
    /// Keep a BEV frame every this many ticks for the replay GIF (0 = none).
    pub gif_every: u64,
    /// Hard stop in ticks, beyond the criteria's own route timeout (a safety net).
    pub max_ticks: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            world: WorldConfig::default(),
            criteria: CriteriaConfig::LB20,
            record_trajectory: false,
            gif_every: 0,
            max_ticks: 20 * 3600 * 4,
        }
    }
}

/// What a route run produced.
#[derive(Clone, Debug)]
pub struct RouteRun {
    pub record: RouteRecord,
    pub end: Option<EndReason>,
    pub ticks: u64,
    /// Every event, with where and when (for the replay plot).
    pub infractions: Vec<Infraction>,
    /// Ego (x, y) per tick when recorded.
    pub trajectory: Vec<[f64; 2]>,
    /// Downsampled BEV frames when asked for.
    pub frames: Vec<RgbImage>,
    /// What became of each acting scenario instance, in route-file order.
    pub scenarios: Vec<ScenarioOutcome>,
    /// Scenario instances that did not act (type not implemented, bad parameters).
    pub skipped: Vec<SkippedScenario>,
}

/// One tick as the agent saw it and what followed, for driving logs and clips.
pub struct TickRecord<'a> {
    /// Ticks done before this one.
    pub tick: u64,
    /// The world the agent observed (state before the step), with the remaining route.
    pub snapshot: &'a WorldSnapshot,
    pub command: RoadOption,
    pub target_point: [f64; 2],
    pub speed_limit_kmh: f64,
    pub block_time_s: f64,
    pub speed_mps: f64,
    /// The control the agent returned (before any scenario perturbation).
    pub control: Control,
    /// Infractions the criteria recorded in this tick.
    pub events: &'a [Infraction],
    /// (name, type, phase) of the scenarios running after this tick.
    pub scenarios: &'a [(String, String, String)],
}

/// Watches a route run tick by tick (a driving-log writer, a clip recorder).
pub trait TickObserver {
    fn on_tick(&mut self, record: &TickRecord<'_>);
    /// Asked after every tick: true ends the run there (a clip recorder that has what it
    /// wanted). The record then has no end reason.
    fn wants_stop(&self) -> bool {
        false
    }
}

/// An observer that ignores everything.
pub struct NoObserver;

impl TickObserver for NoObserver {
    fn on_tick(&mut self, _record: &TickRecord<'_>) {}
}

#[derive(Default)]
struct Progress {
    end: Option<EndReason>,
    ticks: u64,
    infractions: Vec<Infraction>,
    trajectory: Vec<[f64; 2]>,
    frames: Vec<RgbImage>,
}

fn light_state(s: TrafficLightState) -> LightState {
    match s {
        TrafficLightState::Red => LightState::Red,
        TrafficLightState::Yellow => LightState::Yellow,
        TrafficLightState::Green => LightState::Green,
        TrafficLightState::Off => LightState::Off,
        TrafficLightState::Unknown => LightState::Unknown,
    }
}

/// Runs `route` (already planned) with `agent` and no scenarios. `route_id` is
/// `RouteScenario_<id>_rep<k>`.
pub fn run_route(
    ctx: &Arc<MapContext>,
    route: &DenseRoute,
    route_id: &str,
    index: i64,
    agent: &mut dyn Agent,
    cfg: &RunConfig,
) -> Result<RouteRun, priboot_criteria::CriteriaError> {
    run_route_with(
        ctx,
        route,
        &[],
        route_id,
        index,
        agent,
        cfg,
        &mut NoObserver,
    )
}

/// Runs `route` with `agent`, the scenario instances `scenarios` acting (those the
/// Leaderboard keeps: see `DenseRoute::scenarios_on_route`), and `observer` told of every
/// tick.
#[allow(clippy::too_many_arguments)]
pub fn run_route_with(
    ctx: &Arc<MapContext>,
    route: &DenseRoute,
    scenarios: &[ScenarioConfig],
    route_id: &str,
    index: i64,
    agent: &mut dyn Agent,
    cfg: &RunConfig,
    observer: &mut dyn TickObserver,
) -> Result<RouteRun, priboot_criteria::CriteriaError> {
    let started = Instant::now();
    let transforms: Vec<Transform> = route.points.iter().map(|p| p.waypoint.transform).collect();
    let mut referee = RouteCriteria::new(&ctx.map, &transforms, cfg.criteria)?;
    let start = transforms[0];
    let mut world = World::new(Arc::clone(ctx), cfg.world.clone(), start);
    let points: &[RoutePoint] = &route.points;
    agent.setup(points);
    let mut bev = (agent.wants_bev() || cfg.gif_every > 0)
        .then(|| BevRenderer::new(&ctx.map, BevConfig::new(Preset::Faithful)));
    let mut bev_img: Option<RgbImage> = None;
    let mut masks: Option<Vec<f32>> = None;
    let mut follower = RouteFollower::default();
    let mut snap = world.snapshot();
    let mut run = Progress::default();
    let mut lights: Vec<(u64, LightState)> = Vec::new();
    let mut speeds: Vec<f64> = Vec::new();
    let mut stop_zone: Option<StopZone> = None;
    let (mut manager, skipped) = ScenarioManager::new(points, scenarios, cfg.world.seed);
    // LB2.0's parked cars in the parking slots near the route (`spawn_parked_vehicles`).
    let mut parked = crate::scenario::obstacles::parked::ParkedVehicles::new(
        &ctx.map,
        points,
        scenarios,
        cfg.world.seed,
    );
    let mut hooks = Vec::new();
    let mut running = Vec::new();
    loop {
        // Observation (the agent acts on the state after the previous tick).
        follower.truncate(points, world.ego());
        world.snapshot_into(&mut snap);
        snap.route.clear();
        snap.route.extend(
            follower
                .remaining(points)
                .iter()
                .take(crate::agent::TARGET_INDEX * 4)
                .map(|p| Vec3::from(p.location())),
        );
        snap.stop_zone = stop_zone.clone();
        if let Some(b) = bev.as_mut() {
            let gif_tick = cfg.gif_every > 0 && run.ticks % cfg.gif_every == 0;
            // The network-resolution view is drawn directly (as the dataset draws its
            // samples); the full frame only when the agent or the replay wants it.
            let view = agent.bev_view();
            let network = view != BevView::Full;
            if gif_tick || (agent.wants_bev() && !network) {
                let img = b.render_rgb(&snap);
                if gif_tick {
                    run.frames.push(img.clone());
                }
                if !network {
                    bev_img = Some(img);
                }
            }
            if agent.wants_bev() && view == BevView::NetworkRgb {
                bev_img = Some(b.render_network_rgb(&snap));
            }
            if agent.wants_bev() && view == BevView::NetworkMasks {
                masks = Some(b.render_mask_tensor(&snap));
            }
        }
        let speed_limit_kmh = ego_speed_limit_kmh(&world);
        let command = follower.command(points);
        let target_point = follower.target_point(points, world.ego());
        let (block_time_s, speed_mps) = (follower.block_time_s, follower.speed_mps);
        let control = {
            let obs = Observation {
                world: &world,
                snapshot: &snap,
                ego: world.ego(),
                route: follower.remaining(points),
                command,
                target_point,
                speed_limit_kmh,
                block_time_s,
                speed_mps,
                time_s: world.time_s(),
                bev: if agent.wants_bev() {
                    bev_img.as_ref()
                } else {
                    None
                },
                masks: if agent.wants_bev() {
                    masks.as_deref()
                } else {
                    None
                },
            };
            agent.run_step(&obs)
        };
        follower.update_block_time(DT_S);
        let mut applied = control;
        hooks.clear();
        parked.update(&mut world);
        hooks.extend_from_slice(manager.tick(&mut world, points, follower.head, &mut applied));
        let v_before = world.ego().velocity();
        let collisions = world.step(applied).collisions.clone();
        follower.update_speed(world.ego(), DT_S);
        run.ticks += 1;
        if cfg.record_trajectory {
            run.trajectory.push([world.ego().x, world.ego().y]);
        }

        // Referee.
        let e = world.ego();
        // A solid hit stops the ego inside the step; the collision sensor fires while it
        // still moves, so the referee sees the speed before the impact on such ticks.
        let (vx, vy) = if collisions.is_empty() {
            e.velocity()
        } else {
            v_before
        };
        let ego_transform = Transform {
            location: Location::new(e.x, e.y, e.z),
            rotation: Rotation {
                pitch: 0.0,
                yaw: e.yaw_deg,
                roll: 0.0,
            },
        };
        lights.clear();
        lights.extend(
            world
                .signals()
                .light_states()
                .map(|(id, s)| (id, light_state(s))),
        );
        speeds.clear();
        speeds.extend(world.background_speeds());
        let refs: Vec<RefCollision> = collisions
            .iter()
            .map(|c| RefCollision {
                other_id: c.other_id,
                other_type_id: &c.other_type_id,
            })
            .collect();
        let ext = world.ego_params().extent;
        let input = TickInput {
            game_time_s: world.time_s(),
            ego_transform,
            ego_velocity: Location::new(vx, vy, 0.0),
            ego_extent: Location::new(ext[0], ext[1], ext[2]),
            ego_speed_limit_kmh: ego_speed_limit_kmh(&world),
            collisions: &refs,
            traffic_lights: &lights,
            background_speeds_mps: &speeds,
            hooks: &hooks,
        };
        let out = referee.tick(&input);
        running.clear();
        running.extend(manager.running());
        observer.on_tick(&TickRecord {
            tick: run.ticks - 1,
            snapshot: &snap,
            command,
            target_point,
            speed_limit_kmh,
            block_time_s,
            speed_mps,
            control,
            events: &out.events,
            scenarios: &running,
        });
        run.infractions.extend(out.events);
        if observer.wants_stop() {
            break;
        }
        stop_zone = out.active_stop_zone.map(|z| stop_polygon(&z));
        if let Some(end) = out.ended {
            if end == EndReason::Completed {
                manager.route_completed();
            }
            run.end = Some(end);
            break;
        }
        if run.ticks >= cfg.max_ticks {
            break;
        }
    }
    if let Some(dbg) = std::env::var_os("PRIBOOT_SIM_DEBUG") {
        // The value is the radius around the ego, metres (40 when not a number).
        let radius: f64 = dbg.to_str().and_then(|r| r.parse().ok()).unwrap_or(40.0);
        let e = world.ego();
        for (name, kind, phase) in manager.running() {
            eprintln!("running {name} ({kind}) phase '{phase}'");
        }
        for a in world.scripted() {
            let d = (a.pose[0] - e.x).hypot(a.pose[1] - e.y);
            if d < radius {
                eprintln!(
                    "scripted {} {} (scenario {}) at {d:.1} m: ({:.1}, {:.1})",
                    a.id, a.type_id, a.owner, a.pose[0], a.pose[1]
                );
            }
        }
        for v in world.vehicles() {
            let d = (v.pose[0] - e.x).hypot(v.pose[1] - e.y);
            if d < radius {
                eprintln!(
                    "vehicle {} at {:.1} m ({:.1}, {:.1}): speed {:.2} reason {:?} path {} d {:.1} scripted by {:?}",
                    v.id,
                    d,
                    v.pose[0],
                    v.pose[1],
                    v.speed_mps,
                    v.reason,
                    v.path,
                    v.d,
                    v.script.as_ref().map(|s| s.owner)
                );
            }
        }
        for w in world.walkers() {
            let d = (w.pose[0] - e.x).hypot(w.pose[1] - e.y);
            if d < radius {
                eprintln!("walker {} at {:.1} m: {:?}", w.id, d, w.mode);
            }
        }
    }
    let meta = RunMeta::new(
        route_id,
        index,
        world.time_s(),
        started.elapsed().as_secs_f64(),
    );
    Ok(RouteRun {
        record: referee.finish(meta),
        end: run.end,
        ticks: run.ticks,
        infractions: run.infractions,
        trajectory: run.trajectory,
        frames: run.frames,
        scenarios: manager.outcomes(),
        skipped,
    })
}

/// The ego's speed limit: its lane's, else CARLA's town default of 30 km/h.
pub fn ego_speed_limit_kmh(world: &World) -> f64 {
    world
        .ego_lane()
        .and_then(|lp| world.graph().path(lp.path).speed_limit_mps)
        .map(|v| v * 3.6)
        .unwrap_or(30.0)
}

fn stop_polygon(z: &priboot_criteria::StopZone) -> StopZone {
    let t = &z.transform;
    let c = priboot_criteria::geom::transform_point(t, &z.trigger.location);
    let (s, co) = t.rotation.yaw.to_radians().sin_cos();
    let (ex, ey) = (z.trigger.extent.x, z.trigger.extent.y);
    let polygon = [(ex, ey), (ex, -ey), (-ex, -ey), (-ex, ey)]
        .iter()
        .map(|&(a, b)| Vec3::new(c.x + co * a - s * b, c.y + s * a + co * b, c.z))
        .collect();
    StopZone {
        stop_id: z.id,
        polygon,
    }
}
