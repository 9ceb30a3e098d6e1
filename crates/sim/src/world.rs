//! The world: a fixed 20 Hz step of the ego, background vehicles, pedestrians, traffic
//! lights and static props, with ego collision detection. Seeded and deterministic.

use crate::blueprints::{
    LIGHT_POLE_EXTENT, LIGHT_POLE_TYPE, PROPS, VEHICLES, WALKER_EXTENT, WALKER_IDS,
};
use crate::ego::{Control, EgoState, VehicleParams};
use crate::geom::Obb;
use crate::lanes::{LaneGraph, LanePosition};
use crate::signals::Signals;
use crate::traffic::{
    self, Advance, Conflicts, CrossingWalker, EgoView, Forks, Occupancy, Occupant, Vehicle,
    VehicleScript, EGO_SLOT,
};
use crate::walkers::{self, SidewalkSlots, Walker, WalkerMode};
use priboot_map::{LaneType, Map, Transform};
use priboot_snapshot::{ActorClass, ActorState, Pose, TrafficLightSnapshot, Vec3, WorldSnapshot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// The fixed step, seconds (the Leaderboard's 20 FPS).
pub const DT_S: f64 = 0.05;
/// Id of the ego actor.
pub const EGO_ID: u64 = 1;
/// Occupant id of scenario actors in the lane occupancy lists.
const SCRIPTED_SLOT: u32 = u32::MAX - 1;
/// Seconds a background car waits behind a standing scenario actor before it is respawned.
const GIVE_UP_BEHIND_SCENARIO_S: f64 = 20.0;
/// The Traffic Manager's stuck-vehicle removal (its ALSM with the `VehicleRemoval`
/// constants): slower than this a vehicle is idle, m/s.
const TM_STOPPED_MPS: f64 = 0.8;
/// Idle this long, not stopped at a red light, a vehicle is stuck, seconds.
const TM_BLOCKED_S: f64 = 90.0;
/// Idle this long at a red light, seconds.
const TM_RED_LIGHT_BLOCKED_S: f64 = 180.0;
/// Least time between two removals (only the vehicle idle longest goes), seconds.
const TM_BETWEEN_REMOVALS_S: f64 = 10.0;
/// The ego's view: PRIBOOT's BEV (1000 x 800 px at 10 px/m, the ego at 70 % of its height)
/// covers 70 m ahead, 30 m behind and 40 m to each side. Actors must not pop up or vanish
/// there: the agent (and the recorded dataset) would see it.
const VIEW_AHEAD_M: f64 = 70.0;
const VIEW_BEHIND_M: f64 = 30.0;
const VIEW_SIDE_M: f64 = 40.0;
/// Kept clear beyond the view's edges, so that no part of an actor's body is in view (half
/// the longest blueprint, the bus, is 5.1 m).
const VIEW_MARGIN_M: f64 = 6.0;

/// World parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldConfig {
    pub seed: u64,
    /// Background vehicles kept alive.
    pub vehicles: usize,
    /// Pedestrians kept alive.
    pub walkers: usize,
    /// Static props beside sidewalks.
    pub props: usize,
    /// Keep traffic within this distance of the ego (respawning what drifts away), as the
    /// Leaderboard's BackgroundActivity does; `None` spreads it over the whole map.
    pub radius_m: Option<f64>,
    pub ego: VehicleParams,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            seed: 0,
            vehicles: 40,
            walkers: 30,
            props: 20,
            radius_m: Some(120.0),
            ego: VehicleParams::MKZ_2020,
        }
    }
}

/// A collision of the ego with another actor, as `sensor.other.collision` reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionEvent {
    pub frame: u64,
    /// The other actor's id (0 for static layout).
    pub other_id: u64,
    pub other_type_id: String,
    /// Where the ego was (CARLA reports the ego's location in the leaderboard message).
    pub location: [f64; 3],
    /// The other actor's location.
    pub other_location: [f64; 3],
}

/// A static prop or layout object.
#[derive(Clone, Debug)]
pub struct StaticObject {
    pub id: u64,
    pub type_id: String,
    pub pose: [f64; 4],
    pub extent: [f64; 3],
}

/// An actor a scenario places and moves itself, pose by pose: parked and crashed cars,
/// construction props, a pedestrian stepping out, a car cutting in. Background traffic sees
/// it as an obstacle on the lane it stands on; the ego collides with it.
#[derive(Clone, Debug)]
pub struct ScriptedActor {
    pub id: u64,
    /// Index of the owning scenario.
    pub owner: u32,
    pub type_id: String,
    pub class: ActorClass,
    /// Half sizes, metres.
    pub extent: [f64; 3],
    /// x, y, z, yaw (degrees).
    pub pose: [f64; 4],
    /// World-frame velocity (x, y), m/s: the scenario sets it with the pose it moves to.
    pub velocity: [f64; 2],
    /// Whether background vehicles queue behind it when it stands on their lane.
    pub blocks_traffic: bool,
    /// Set when the ego hit it (a pedestrian is knocked down and should stop).
    pub hit: bool,
    /// Whether the ego's collision sensor reports it (false for flat debris).
    pub collides: bool,
    /// CARLA `VehicleLightState` bits (police lights, hazard blinkers); 0 = off.
    pub light_state: u32,
}

impl ScriptedActor {
    pub fn obb(&self) -> Obb {
        Obb::new(
            self.pose[0],
            self.pose[1],
            self.pose[3],
            self.extent[0],
            self.extent[1],
        )
    }
}

/// What one step produced.
#[derive(Clone, Debug, Default)]
pub struct StepReport {
    pub collisions: Vec<CollisionEvent>,
}

/// The map data a world needs, built once per map and shared by every world on it.
#[derive(Debug)]
pub struct MapContext {
    pub map: Arc<Map>,
    pub graph: LaneGraph,
    /// Spawn slots for vehicles: (path, arc length), every 8 m of non-junction lane.
    pub vehicle_slots: Vec<(u32, f64, f64, f64)>,
    pub sidewalk_slots: SidewalkSlots,
    /// Lanes forking side by side (car following across connectors of one entry lane).
    pub forks: Forks,
}

impl MapContext {
    pub fn new(map: Arc<Map>) -> MapContext {
        let graph = LaneGraph::build(&map);
        let mut vehicle_slots = Vec::new();
        for (pi, p) in graph.paths.iter().enumerate() {
            if p.lane_type != LaneType::DRIVING || p.is_junction() || p.length < 8.0 {
                continue;
            }
            let mut d = 4.0;
            while d < p.length - 4.0 {
                let (pt, _, _) = p.pose_at(d, 0);
                vehicle_slots.push((pi as u32, d, pt[0], pt[1]));
                d += 8.0;
            }
        }
        let sidewalk_slots = SidewalkSlots::build(&graph, 5.0);
        let forks = Forks::build(&graph);
        MapContext {
            map,
            graph,
            vehicle_slots,
            sidewalk_slots,
            forks,
        }
    }
}

/// The simulated world.
pub struct World {
    ctx: Arc<MapContext>,
    cfg: WorldConfig,
    rng: ChaCha8Rng,
    frame: u64,
    time_s: f64,
    ego: EgoState,
    ego_lane: Option<LanePosition>,
    signals: Signals,
    vehicles: Vec<Vehicle>,
    walkers: Vec<Walker>,
    statics: Vec<StaticObject>,
    scripted: Vec<ScriptedActor>,
    next_id: u64,
    occupancy: Occupancy,
    conflicts: Conflicts,
    crossing: Vec<CrossingWalker>,
    report: StepReport,
    /// Time of the last stuck-vehicle removal (the Traffic Manager's clock starts at 0).
    last_tm_removal_s: f64,
    /// Per vehicle, this step: a scenario's own vehicle standing (reused buffer).
    standing_scenario: Vec<bool>,
}

impl World {
    /// A world on `ctx` with the ego at `ego_spawn` (the Leaderboard lifts it 0.5 m; here the
    /// ego stays on the ground) and traffic spawned around it.
    pub fn new(ctx: Arc<MapContext>, cfg: WorldConfig, ego_spawn: Transform) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let signals = {
            let r = &mut rng;
            Signals::build(&ctx.map, &ctx.graph, || r.gen::<f64>())
        };
        let l = ego_spawn.location;
        let ego = EgoState::at(l.x, l.y, l.z, ego_spawn.rotation.yaw);
        let n_paths = ctx.graph.paths.len();
        let mut w = World {
            ctx,
            cfg,
            rng,
            frame: 0,
            time_s: 0.0,
            ego,
            ego_lane: None,
            signals,
            vehicles: Vec::new(),
            walkers: Vec::new(),
            statics: Vec::new(),
            scripted: Vec::new(),
            next_id: 1000,
            occupancy: Occupancy::new(n_paths),
            conflicts: Conflicts::default(),
            crossing: Vec::new(),
            report: StepReport::default(),
            last_tm_removal_s: 0.0,
            standing_scenario: Vec::new(),
        };
        w.locate_ego();
        w.spawn_statics();
        for _ in 0..w.cfg.vehicles {
            w.spawn_vehicle(8.0, false);
        }
        for _ in 0..w.cfg.walkers {
            w.spawn_walker(3.0, false);
        }
        w
    }

    pub fn frame(&self) -> u64 {
        self.frame
    }
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    pub fn ego(&self) -> &EgoState {
        &self.ego
    }
    pub fn ego_params(&self) -> &VehicleParams {
        &self.cfg.ego
    }
    pub fn map(&self) -> &Map {
        &self.ctx.map
    }
    pub fn context(&self) -> &Arc<MapContext> {
        &self.ctx
    }
    pub fn graph(&self) -> &LaneGraph {
        &self.ctx.graph
    }
    pub fn signals(&self) -> &Signals {
        &self.signals
    }
    pub fn vehicles(&self) -> &[Vehicle] {
        &self.vehicles
    }
    pub fn walkers(&self) -> &[Walker] {
        &self.walkers
    }
    pub fn statics(&self) -> &[StaticObject] {
        &self.statics
    }
    /// Scenario actors placed by pose (see [`ScriptedActor`]).
    pub fn scripted(&self) -> &[ScriptedActor] {
        &self.scripted
    }
    pub fn scripted_mut(&mut self, id: u64) -> Option<&mut ScriptedActor> {
        self.scripted.iter_mut().find(|a| a.id == id)
    }
    pub fn signals_mut(&mut self) -> &mut Signals {
        &mut self.signals
    }
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }
    pub fn vehicle(&self, id: u64) -> Option<&Vehicle> {
        self.vehicles.iter().find(|v| v.id == id)
    }
    pub fn vehicle_mut(&mut self, id: u64) -> Option<&mut Vehicle> {
        self.vehicles.iter_mut().find(|v| v.id == id)
    }

    /// Places a scenario actor; its class comes from `type_id` (unknown ids count as static
    /// props). Returns its id.
    pub fn spawn_scripted(
        &mut self,
        owner: u32,
        type_id: &str,
        extent: [f64; 3],
        pose: [f64; 4],
        blocks_traffic: bool,
    ) -> u64 {
        let id = self.take_id();
        self.scripted.push(ScriptedActor {
            id,
            owner,
            type_id: type_id.to_string(),
            class: ActorClass::from_type_id(type_id).unwrap_or(ActorClass::StaticProp),
            extent,
            pose,
            velocity: [0.0, 0.0],
            blocks_traffic,
            hit: false,
            collides: true,
            light_state: 0,
        });
        id
    }

    /// Spawns a vehicle that the traffic model drives under `script`, on lane path `path` at
    /// arc length `d`, moving at `speed_mps`, with `plan` as its next paths (empty: chosen at
    /// random unless the script fixes the plan). `type_id` must be one of
    /// [`crate::blueprints::VEHICLES`]. Returns its id, or `None` for an unknown blueprint
    /// or path.
    pub fn spawn_scenario_vehicle(
        &mut self,
        type_id: &str,
        path: u32,
        d: f64,
        speed_mps: f64,
        plan: Vec<u32>,
        script: VehicleScript,
    ) -> Option<u64> {
        let bp = VEHICLES.iter().position(|b| b.type_id == type_id)?;
        if path as usize >= self.ctx.graph.paths.len() {
            return None;
        }
        let id = self.take_id();
        let ctx = Arc::clone(&self.ctx);
        let mut v = traffic::new_vehicle(&ctx.graph, id, bp, path, d, &mut self.rng);
        v.speed_mps = speed_mps;
        v.script = Some(script);
        if !plan.is_empty() {
            v.plan = plan;
        }
        traffic::extend_plan(&ctx.graph, &mut v, &mut self.rng);
        self.vehicles.push(v);
        Some(id)
    }

    /// Takes a background vehicle over for a scenario (e.g. `HardBreakRoute` brakes the
    /// traffic ahead). False if there is no such vehicle.
    pub fn script_vehicle(&mut self, id: u64, mut script: VehicleScript) -> bool {
        match self.vehicle_mut(id) {
            Some(v) => {
                script.taken_over = v.script.as_ref().is_none_or(|s| s.taken_over);
                v.script = Some(script);
                true
            }
            None => false,
        }
    }

    /// Gives a scripted vehicle back to background traffic.
    pub fn release_vehicle(&mut self, id: u64) {
        if let Some(v) = self.vehicle_mut(id) {
            v.script = None;
        }
    }

    /// Removes the actor with this id (vehicle, pedestrian or scripted actor), if any.
    pub fn remove_actor(&mut self, id: u64) {
        self.vehicles.retain(|v| v.id != id);
        self.walkers.retain(|w| w.id != id);
        self.scripted.retain(|a| a.id != id);
    }

    /// Removes background vehicles (not scenario ones) within `radius_m` of (x, y): clears
    /// the ground where a scenario places its actors. They respawn elsewhere later.
    pub fn clear_background_near(&mut self, x: f64, y: f64, radius_m: f64) {
        self.vehicles
            .retain(|v| v.script.is_some() || (v.pose[0] - x).hypot(v.pose[1] - y) > radius_m);
        self.walkers
            .retain(|w| (w.pose[0] - x).hypot(w.pose[1] - y) > radius_m);
    }

    /// The ego's lane position (nearest driving lane in its direction), if on a road.
    pub fn ego_lane(&self) -> Option<LanePosition> {
        self.ego_lane
    }
    pub fn ego_obb(&self) -> Obb {
        let e = self.cfg.ego.extent;
        Obb::new(self.ego.x, self.ego.y, self.ego.yaw_deg, e[0], e[1])
    }

    /// Moves the ego (a teleport: speed kept). For tests and scripted agents.
    pub fn set_ego_pose(&mut self, x: f64, y: f64, z: f64, yaw_deg: f64) {
        self.ego.x = x;
        self.ego.y = y;
        self.ego.z = z;
        self.ego.yaw_deg = yaw_deg;
        self.locate_ego();
    }

    /// Removes every background actor (an empty world around the ego).
    pub fn clear_traffic(&mut self) {
        self.vehicles.clear();
        self.walkers.clear();
        self.statics.retain(|s| s.type_id == LIGHT_POLE_TYPE);
    }

    /// Advances the world by one 50 ms step with the ego driven by `control`.
    pub fn step(&mut self, control: Control) -> &StepReport {
        self.report.collisions.clear();
        let dt = DT_S;
        let before = self.ego;
        self.ego.step(&self.cfg.ego, control, dt);
        self.locate_ego();
        self.time_s += dt;
        self.frame += 1;
        self.signals.update(self.time_s);
        self.update_walkers(dt);
        self.update_vehicles(dt);
        self.detect_collisions(&before);
        if self.frame % 20 == 0 {
            self.recycle_far_actors();
        }
        &self.report
    }

    fn locate_ego(&mut self) {
        let g = &self.ctx.graph;
        self.ego_lane = g.locate(
            self.ego.x,
            self.ego.y,
            Some(self.ego.yaw_deg),
            LaneType::DRIVING,
            4.0,
        );
        if let Some(lp) = self.ego_lane {
            let (pt, _, _) = g.path(lp.path).pose_at(lp.d, lp.seg);
            self.ego.z = pt[2];
        }
    }

    fn update_walkers(&mut self, dt: f64) {
        let g = &self.ctx.graph;
        self.crossing.clear();
        let mut respawn = Vec::new();
        for (i, w) in self.walkers.iter_mut().enumerate() {
            if !walkers::update_walker(
                g,
                &self.ctx.sidewalk_slots,
                w,
                self.time_s,
                dt,
                &mut self.rng,
            ) {
                respawn.push(i);
            } else if w.is_crossing() {
                self.crossing.push(CrossingWalker {
                    x: w.pose[0],
                    y: w.pose[1],
                });
            }
        }
        for i in respawn.into_iter().rev() {
            self.walkers.swap_remove(i);
            self.spawn_walker(25.0, true);
        }
    }

    fn update_vehicles(&mut self, dt: f64) {
        let g = &self.ctx.graph;
        self.occupancy.clear();
        for (i, v) in self.vehicles.iter().enumerate() {
            self.occupancy.push(
                v.path,
                Occupant {
                    d: v.d,
                    half_length: v.half_length(),
                    speed_mps: v.speed_mps,
                    who: i as u32,
                },
            );
        }
        // The ego blocks the lane it drives along; an ego crossing a lane (inside a junction
        // the nearest centre line may be a crossing connector) does not make the cars on it
        // queue behind it as their leader: that froze both (the ego waiting for the car,
        // the car for the ego). Cars still yield to it in junctions and never drive into it.
        let aligned = self.ego_lane.filter(|lp| {
            let p = g.path(lp.path);
            let seg = lp.seg.min(p.seg_yaw_deg.len().saturating_sub(1));
            p.seg_yaw_deg.get(seg).is_some_and(|&yaw| {
                crate::lanes::angle_diff_deg(yaw, self.ego.yaw_deg).abs() < 45.0
            })
        });
        if let Some(lp) = aligned {
            self.occupancy.push(
                lp.path,
                Occupant {
                    d: lp.d,
                    half_length: self.cfg.ego.extent[0],
                    speed_mps: self.ego.speed_mps.max(0.0),
                    who: EGO_SLOT,
                },
            );
        }
        // Scenario actors standing on a driving lane block it; pedestrians on the road are
        // crossing walkers for the vehicles.
        for a in &self.scripted {
            if !a.blocks_traffic {
                continue;
            }
            let Some(lp) = g.locate(a.pose[0], a.pose[1], None, LaneType::DRIVING, 4.0) else {
                continue;
            };
            let half_width = 0.5 * g.path(lp.path).width;
            // Traffic queues behind what takes over a metre of its lane (a car passes what
            // merely touches the edge: a parked car on a narrow shoulder must not stop a
            // lane, and the junction behind it, for the whole route).
            if lp.lateral.abs() > half_width + a.extent[1] - 1.0 {
                continue; // beside the lane, or barely in it
            }
            if a.class == ActorClass::Pedestrian {
                self.crossing.push(CrossingWalker {
                    x: a.pose[0],
                    y: a.pose[1],
                });
                continue;
            }
            self.occupancy.push(
                lp.path,
                Occupant {
                    d: lp.d,
                    half_length: a.extent[0],
                    speed_mps: a.velocity[0].hypot(a.velocity[1]),
                    who: SCRIPTED_SLOT,
                },
            );
        }
        let ctx = traffic::TrafficCtx {
            graph: g,
            forks: &self.ctx.forks,
            signals: &self.signals,
            ego: Some(EgoView {
                obb: Obb::new(
                    self.ego.x,
                    self.ego.y,
                    self.ego.yaw_deg,
                    self.cfg.ego.extent[0],
                    self.cfg.ego.extent[1],
                ),
                speed_mps: self.ego.speed_mps,
            }),
            walkers: &self.crossing,
            dt,
        };
        let view = self.ego_view();
        // Vehicles a scenario spawned (not background ones it took over) that stand: the
        // bicycles of HazardAtSideLane at the end of their ride, a held flow car.
        self.standing_scenario.clear();
        self.standing_scenario.extend(
            self.vehicles
                .iter()
                .map(|v| v.speed_mps < 0.1 && v.script.as_ref().is_some_and(|s| !s.taken_over)),
        );
        let mut dead = Vec::new();
        for (i, v) in self.vehicles.iter_mut().enumerate() {
            // A background car that has stood behind a scenario actor for a while gives up
            // and is respawned elsewhere (CARLA's traffic changes lanes around it; ours
            // cannot, and the queue would grow back into the junctions behind it).
            let behind_scenario = match v.reason {
                traffic::Reason::Leader(SCRIPTED_SLOT) => true,
                traffic::Reason::Leader(j) => self
                    .standing_scenario
                    .get(j as usize)
                    .copied()
                    .unwrap_or(false),
                _ => false,
            };
            if v.script.is_none() && v.speed_mps < 0.1 && behind_scenario {
                v.blocked_by_scenario_s += dt;
            } else {
                v.blocked_by_scenario_s = 0.0;
            }
            // This give-up is ours (in CARLA the queue waits for the Traffic Manager's
            // removal below): it happens only out of the ego's view, so that no car
            // vanishes where the agent sees it; in view the car waits as CARLA's would.
            if v.blocked_by_scenario_s > GIVE_UP_BEHIND_SCENARIO_S
                && !view.contains(v.pose[0], v.pose[1])
            {
                dead.push(i);
                continue;
            }
            let r = traffic::update_vehicle(
                &ctx,
                &mut self.occupancy,
                &mut self.conflicts,
                v,
                i as u32,
                &mut self.rng,
            );
            if r == Advance::DeadEnd {
                dead.push(i);
                continue;
            }
            if v.speed_mps < TM_STOPPED_MPS {
                v.idle_s += dt;
            } else {
                v.idle_s = 0.0;
            }
        }
        // The Traffic Manager destroys the registered vehicle idle longest once it is stuck,
        // at most one every 10 s (the Leaderboard's BackgroundActivity then fills the gap).
        if self.time_s - self.last_tm_removal_s > TM_BETWEEN_REMOVALS_S {
            let longest = (0..self.vehicles.len())
                .filter(|i| !dead.contains(i) && self.vehicles[*i].script.is_none())
                .max_by(|&a, &b| {
                    // Ties go to the lower index (max_by keeps the last maximum).
                    self.vehicles[a]
                        .idle_s
                        .total_cmp(&self.vehicles[b].idle_s)
                        .then(b.cmp(&a))
                });
            if let Some(i) = longest {
                let v = &self.vehicles[i];
                let limit = if v.reason == traffic::Reason::RedLight {
                    TM_RED_LIGHT_BLOCKED_S
                } else {
                    TM_BLOCKED_S
                };
                if v.idle_s >= limit {
                    dead.push(i);
                    dead.sort_unstable();
                    self.last_tm_removal_s = self.time_s;
                }
            }
        }
        for i in dead.into_iter().rev() {
            let scripted = self.vehicles[i].script.is_some();
            self.vehicles.swap_remove(i);
            if !scripted {
                self.spawn_vehicle(30.0, true);
            }
        }
    }

    /// Ego collisions: oriented-box overlap with every actor near it (circle broad phase).
    /// A vehicle or prop is solid (the ego is put back and stops); a pedestrian is knocked
    /// down.
    fn detect_collisions(&mut self, before: &EgoState) {
        let ego = self.ego_obb();
        let loc = [self.ego.x, self.ego.y, self.ego.z];
        let mut solid = false;
        for v in &self.vehicles {
            if v.obb().overlaps(&ego) {
                solid = true;
                self.report.collisions.push(CollisionEvent {
                    frame: self.frame,
                    other_id: v.id,
                    other_type_id: VEHICLES[v.blueprint].type_id.to_string(),
                    location: loc,
                    other_location: [v.pose[0], v.pose[1], v.pose[2]],
                });
            }
        }
        let now = self.time_s;
        for w in &mut self.walkers {
            if matches!(w.mode, WalkerMode::Down { .. }) {
                continue;
            }
            if w.obb().overlaps(&ego) {
                self.report.collisions.push(CollisionEvent {
                    frame: self.frame,
                    other_id: w.id,
                    other_type_id: WALKER_IDS[w.blueprint].to_string(),
                    location: loc,
                    other_location: [w.pose[0], w.pose[1], w.pose[2]],
                });
                w.mode = WalkerMode::Down { since_s: now };
                w.velocity = [0.0, 0.0];
            }
        }
        for s in &self.statics {
            let dx = s.pose[0] - ego.cx;
            let dy = s.pose[1] - ego.cy;
            if dx * dx + dy * dy > 100.0 {
                continue;
            }
            if Obb::new(s.pose[0], s.pose[1], s.pose[3], s.extent[0], s.extent[1]).overlaps(&ego) {
                solid = true;
                self.report.collisions.push(CollisionEvent {
                    frame: self.frame,
                    other_id: s.id,
                    other_type_id: s.type_id.clone(),
                    location: loc,
                    other_location: [s.pose[0], s.pose[1], s.pose[2]],
                });
            }
        }
        for a in &mut self.scripted {
            if !a.collides || (a.hit && a.class == ActorClass::Pedestrian) {
                continue;
            }
            let dx = a.pose[0] - ego.cx;
            let dy = a.pose[1] - ego.cy;
            if dx * dx + dy * dy > 400.0 || !a.obb().overlaps(&ego) {
                continue;
            }
            self.report.collisions.push(CollisionEvent {
                frame: self.frame,
                other_id: a.id,
                other_type_id: a.type_id.clone(),
                location: loc,
                other_location: [a.pose[0], a.pose[1], a.pose[2]],
            });
            if a.class == ActorClass::Pedestrian {
                a.hit = true;
                a.velocity = [0.0, 0.0];
            } else {
                solid = true;
                a.hit = true;
            }
        }
        if solid {
            let (x, y, yaw) = (before.x, before.y, before.yaw_deg);
            self.ego.x = x;
            self.ego.y = y;
            self.ego.yaw_deg = yaw;
            self.ego.speed_mps = 0.0;
            self.locate_ego();
        }
    }

    fn spawn_statics(&mut self) {
        for l in &self.signals.lights {
            self.statics.push(StaticObject {
                id: l.id,
                type_id: LIGHT_POLE_TYPE.to_string(),
                pose: [l.pole[0], l.pole[1], l.pole[2], 0.0],
                extent: LIGHT_POLE_EXTENT,
            });
        }
        let ctx = Arc::clone(&self.ctx);
        let slots = &ctx.sidewalk_slots.slots;
        if slots.is_empty() {
            return;
        }
        for _ in 0..self.cfg.props {
            for _try in 0..20 {
                let (p, d, x, y) = slots[self.rng.gen_range(0..slots.len())];
                if !self.within_radius(x, y, 2.0) {
                    continue;
                }
                let path = self.ctx.graph.path(p);
                if path.is_junction() {
                    continue;
                }
                let (pt, yaw, _) = path.pose_at(d, 0);
                let (kind, ext) = PROPS[self.rng.gen_range(0..PROPS.len())];
                // At the outer edge of the sidewalk, clear of the road.
                // Right of travel is the outer side for both lane signs (right-hand traffic).
                let off = (0.5 * path.width - ext[1]).max(0.0);
                let sign = 1.0;
                let (s, c) = yaw.to_radians().sin_cos();
                let id = self.take_id();
                self.statics.push(StaticObject {
                    id,
                    type_id: kind.to_string(),
                    pose: [pt[0] - s * off * sign, pt[1] + c * off * sign, pt[2], yaw],
                    extent: ext,
                });
                break;
            }
        }
    }

    fn take_id(&mut self) -> u64 {
        self.next_id += 1;
        self.next_id
    }

    /// Slot indices within the spawn ring around the ego (all slots without a radius); with
    /// `hidden`, only those out of the ego's view (every spawn after the world's first
    /// population: nothing may pop up where the agent sees it).
    fn candidates(&self, slots: &[(u32, f64, f64, f64)], min_m: f64, hidden: bool) -> Vec<usize> {
        let view = self.ego_view();
        (0..slots.len())
            .filter(|&i| {
                let (x, y) = (slots[i].2, slots[i].3);
                self.within_radius(x, y, min_m) && !(hidden && view.contains(x, y))
            })
            .collect()
    }

    /// The ego's view box (see `VIEW_AHEAD_M`).
    fn ego_view(&self) -> ViewBox {
        let (s, c) = self.ego.yaw_deg.to_radians().sin_cos();
        ViewBox {
            x: self.ego.x,
            y: self.ego.y,
            c,
            s,
        }
    }

    /// Whether (x, y) lies in the ego's view: its BEV's 70 m ahead, 30 m behind and 40 m to
    /// each side, plus a margin of 6 m. Background actors neither appear nor (except by the
    /// Traffic Manager's stuck-vehicle removal, as in CARLA) disappear there.
    pub fn in_ego_view(&self, x: f64, y: f64) -> bool {
        self.ego_view().contains(x, y)
    }

    fn within_radius(&self, x: f64, y: f64, min_m: f64) -> bool {
        let d = (x - self.ego.x).hypot(y - self.ego.y);
        d >= min_m && self.cfg.radius_m.is_none_or(|r| d <= r)
    }

    /// Spawns one vehicle on a free slot at least `min_m` from the ego (and out of its view
    /// when `hidden`); false if none found.
    fn spawn_vehicle(&mut self, min_m: f64, hidden: bool) -> bool {
        let ctx = Arc::clone(&self.ctx);
        let slots = &ctx.vehicle_slots;
        if slots.is_empty() {
            return false;
        }
        let total_w: u32 = VEHICLES
            .iter()
            .filter(|b| is_background_blueprint(b.type_id))
            .map(|b| b.weight)
            .sum();
        let cands = self.candidates(slots, min_m, hidden);
        if cands.is_empty() {
            return false;
        }
        for _try in 0..30 {
            let (p, d, x, y) = slots[cands[self.rng.gen_range(0..cands.len())]];
            let free = self
                .vehicles
                .iter()
                .all(|v| (v.pose[0] - x).hypot(v.pose[1] - y) > 12.0);
            if !free {
                continue;
            }
            let mut pick = self.rng.gen_range(0..total_w);
            let mut bp = 0;
            for (i, b) in VEHICLES
                .iter()
                .enumerate()
                .filter(|(_, b)| is_background_blueprint(b.type_id))
            {
                if pick < b.weight {
                    bp = i;
                    break;
                }
                pick -= b.weight;
            }
            let id = self.take_id();
            let v = traffic::new_vehicle(&self.ctx.graph, id, bp, p, d, &mut self.rng);
            self.vehicles.push(v);
            return true;
        }
        false
    }

    fn spawn_walker(&mut self, min_m: f64, hidden: bool) -> bool {
        let ctx = Arc::clone(&self.ctx);
        let slots = &ctx.sidewalk_slots.slots;
        if slots.is_empty() {
            return false;
        }
        let cands = self.candidates(slots, min_m, hidden);
        if cands.is_empty() {
            return false;
        }
        {
            let (p, d, _, _) = slots[cands[self.rng.gen_range(0..cands.len())]];
            let width = self.ctx.graph.path(p).width;
            let id = self.take_id();
            let mut w = Walker {
                id,
                blueprint: self.rng.gen_range(0..WALKER_IDS.len()),
                path: p,
                d,
                seg: 0,
                dir: if self.rng.gen_bool(0.5) { 1.0 } else { -1.0 },
                offset: self.rng.gen_range(-0.3..0.3) * width.max(0.5),
                speed_mps: self.rng.gen_range(1.0..1.6),
                mode: WalkerMode::Sidewalk,
                pose: [0.0; 4],
                velocity: [0.0; 2],
            };
            walkers::place(&self.ctx.graph, &mut w);
            self.walkers.push(w);
        }
        true
    }

    /// Keeps traffic around the ego: actors beyond the radius (+30 m) are respawned inside.
    fn recycle_far_actors(&mut self) {
        let Some(r) = self.cfg.radius_m else { return };
        let (ex, ey) = (self.ego.x, self.ego.y);
        let far = |x: f64, y: f64| (x - ex).hypot(y - ey) > r + 30.0;
        let before = self.vehicles.len();
        self.vehicles
            .retain(|v| v.script.is_some() || !far(v.pose[0], v.pose[1]));
        for _ in self.vehicles.len()..before {
            self.spawn_vehicle(0.5 * r, true);
        }
        while self.background_count() < self.cfg.vehicles && self.spawn_vehicle(0.5 * r, true) {}
        let before = self.walkers.len();
        self.walkers.retain(|w| !far(w.pose[0], w.pose[1]));
        for _ in self.walkers.len()..before {
            self.spawn_walker(0.4 * r, true);
        }
    }

    /// The ego as an actor.
    pub fn ego_actor(&self) -> ActorState {
        let e = self.cfg.ego.extent;
        let (vx, vy) = self.ego.velocity();
        ActorState {
            id: EGO_ID,
            class: ActorClass::Vehicle,
            type_id: self.cfg.ego.type_id.to_string(),
            pose: Pose {
                location: Vec3::new(self.ego.x, self.ego.y, self.ego.z),
                yaw_deg: self.ego.yaw_deg,
                pitch_deg: 0.0,
                roll_deg: 0.0,
            },
            extent: Vec3::new(e[0], e[1], e[2]),
            velocity: Vec3::new(vx, vy, 0.0),
        }
    }

    /// Writes the current state into `snap`, reusing its allocations (the route is left to
    /// the caller).
    pub fn snapshot_into(&self, snap: &mut WorldSnapshot) {
        snap.frame = self.frame;
        snap.time_s = self.time_s;
        snap.ego = self.ego_actor();
        let n = self.vehicles.len() + self.walkers.len() + self.statics.len() + self.scripted.len();
        snap.actors.truncate(n);
        let mut k = 0;
        let mut put = |snap: &mut WorldSnapshot,
                       id: u64,
                       type_id: &str,
                       pose: [f64; 4],
                       ext: [f64; 3],
                       vel: [f64; 2]| {
            let class = ActorClass::from_type_id(type_id).unwrap_or(ActorClass::StaticProp);
            let a = ActorState {
                id,
                class,
                type_id: String::new(),
                pose: Pose {
                    location: Vec3::new(pose[0], pose[1], pose[2]),
                    yaw_deg: pose[3],
                    pitch_deg: 0.0,
                    roll_deg: 0.0,
                },
                extent: Vec3::new(ext[0], ext[1], ext[2]),
                velocity: Vec3::new(vel[0], vel[1], 0.0),
            };
            if k < snap.actors.len() {
                let slot = &mut snap.actors[k];
                if slot.type_id != type_id {
                    slot.type_id.clear();
                    slot.type_id.push_str(type_id);
                }
                let t = std::mem::take(&mut slot.type_id);
                *slot = ActorState { type_id: t, ..a };
            } else {
                snap.actors.push(ActorState {
                    type_id: type_id.to_string(),
                    ..a
                });
            }
            k += 1;
        };
        for v in &self.vehicles {
            let (s, c) = v.pose[3].to_radians().sin_cos();
            let bp = &VEHICLES[v.blueprint];
            put(
                snap,
                v.id,
                bp.type_id,
                v.pose,
                bp.extent,
                [v.speed_mps * c, v.speed_mps * s],
            );
        }
        for w in &self.walkers {
            put(
                snap,
                w.id,
                WALKER_IDS[w.blueprint],
                w.pose,
                WALKER_EXTENT,
                w.velocity,
            );
        }
        for s in &self.statics {
            if s.type_id == LIGHT_POLE_TYPE {
                continue; // lights are listed as traffic lights, not actors
            }
            put(snap, s.id, &s.type_id, s.pose, s.extent, [0.0, 0.0]);
        }
        for a in &self.scripted {
            put(snap, a.id, &a.type_id, a.pose, a.extent, a.velocity);
        }
        snap.actors.truncate(k);
        snap.traffic_lights.clear();
        for l in &self.signals.lights {
            snap.traffic_lights.push(TrafficLightSnapshot {
                id: l.id,
                pole: Vec3::new(l.pole[0], l.pole[1], l.pole[2]),
                state: l.state,
                stop_lines: l
                    .stop_lines
                    .iter()
                    .map(|[a, b]| [Vec3::new(a[0], a[1], a[2]), Vec3::new(b[0], b[1], b[2])])
                    .collect(),
            });
        }
        snap.stop_zone = None;
    }

    /// A fresh snapshot.
    pub fn snapshot(&self) -> WorldSnapshot {
        let mut s = WorldSnapshot {
            frame: 0,
            time_s: 0.0,
            ego: self.ego_actor(),
            actors: Vec::new(),
            traffic_lights: Vec::new(),
            stop_zone: None,
            route: Vec::new(),
        };
        self.snapshot_into(&mut s);
        s
    }

    /// Mean speed of the background vehicles now (m/s), `None` without any: what the
    /// minimum-speed criterion compares the ego with.
    pub fn background_mean_speed(&self) -> Option<f64> {
        let (n, sum) = self
            .background_speeds()
            .fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
        (n > 0).then(|| sum / n as f64)
    }

    /// Speeds (m/s) of the background vehicles (role "background" in the Leaderboard: not
    /// the ones a scenario spawned; background vehicles a scenario took over, such as the
    /// ones HardBreakRoute stops, keep that role).
    pub fn background_speeds(&self) -> impl Iterator<Item = f64> + '_ {
        self.vehicles
            .iter()
            .filter(|v| v.script.as_ref().is_none_or(|s| s.taken_over))
            .map(|v| v.speed_mps)
    }

    fn background_count(&self) -> usize {
        self.vehicles.iter().filter(|v| v.script.is_none()).count()
    }
}

/// Blueprints the Leaderboard 2.0 BackgroundActivity spawns: its attribute filter asks for
/// CARLA's `base_type` "car" with no `special_type` (so no vans, trucks, buses, bicycles,
/// motorbikes or emergency vehicles; those appear only in scenarios). Its `has_lights`
/// condition is not applied (not modelled per blueprint here).
/// The cars are the scenarios' `base_type: car` list.
pub fn is_background_blueprint(type_id: &str) -> bool {
    crate::scenario::support::CARS.contains(&type_id)
}

/// The ego's view as a box in its frame (see `VIEW_AHEAD_M`).
#[derive(Clone, Copy, Debug)]
struct ViewBox {
    x: f64,
    y: f64,
    c: f64,
    s: f64,
}

impl ViewBox {
    fn contains(&self, x: f64, y: f64) -> bool {
        let (dx, dy) = (x - self.x, y - self.y);
        let fwd = self.c * dx + self.s * dy;
        let right = -self.s * dx + self.c * dy;
        (-(VIEW_BEHIND_M + VIEW_MARGIN_M)..=VIEW_AHEAD_M + VIEW_MARGIN_M).contains(&fwd)
            && right.abs() <= VIEW_SIDE_M + VIEW_MARGIN_M
    }
}
