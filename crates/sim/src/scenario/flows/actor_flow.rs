//! scenario_runner's `ActorFlow` / `BicycleFlow`: vehicles spawned at a source every
//! U(min, max) metres (straight-line distance from the source to the last one spawned),
//! driven along a fixed lane plan at the flow speed, and removed at the sink.
//!
//! As in CARLA, flow cars hold the flow speed exactly and ignore other vehicles, lights and
//! signs (`enable_constant_velocity`, `ignore_vehicles_percentage 100`) until one of them
//! collides (here: with the ego); from then on they drive as traffic that reacts to
//! vehicles, still ignoring lights.

use super::geometry::LanePoint;
use crate::geom::Obb;
use crate::lanes::LaneGraph;
use crate::scenario::support::CARS;
use crate::scenario::ScenarioCtx;
use crate::traffic::VehicleScript;
use rand::Rng;
use std::collections::HashMap;

/// Time a flow vehicle takes to drift into the lane it changed to, seconds.
const LANE_CHANGE_S: f64 = 2.0;
/// Where a lane change happens: this far past where the vehicle entered the lane, metres.
const LANE_CHANGE_AFTER_M: f64 = 8.0;

/// What the flow is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlowKind {
    /// `base_type: car`, no special vehicles.
    Cars,
    /// `base_type: bicycle` (the `BicycleFlow` of CrossingBicycleFlow).
    Bicycles,
}

/// Bicycle blueprints (CARLA's `base_type == bicycle`).
pub const FLOW_BICYCLES: [&str; 3] = [
    "vehicle.bh.crossbike",
    "vehicle.diamondback.century",
    "vehicle.gazelle.omafiets",
];

/// Whether the flow is populated along its whole path when it starts (`initial_actors`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    None,
    /// Along the plan, skipping junction lanes.
    OutsideJunctions,
    /// Along the plan, junctions included (`initial_junction=True`).
    Everywhere,
}

/// A flow's fixed geometry and settings.
#[derive(Clone, Debug)]
pub struct FlowSpec {
    /// Lane paths from the source's to the sink's, in order.
    pub plan: Vec<u32>,
    pub source: LanePoint,
    pub sink: LanePoint,
    /// Spawn gap interval, metres.
    pub gap_m: (f64, f64),
    pub speed_mps: f64,
    /// Vehicles this close to the sink are removed, metres.
    pub sink_dist_m: f64,
    pub initial: Initial,
    pub kind: FlowKind,
}

/// One running flow.
#[derive(Debug)]
pub struct ActorFlow {
    pub spec: FlowSpec,
    /// Source and sink positions (x, y).
    pub source_xy: [f64; 2],
    pub sink_xy: [f64; 2],
    next_gap_m: f64,
    /// Ids of the flow vehicles alive, oldest first.
    alive: Vec<u64>,
    constant_speed: bool,
    started: bool,
    /// Vehicles spawned so far (initial ones included).
    pub spawned: usize,
    /// Vehicles removed at the sink so far.
    pub sunk: usize,
    /// `lane_change[i]`: the step from `plan[i]` to `plan[i + 1]` is a lane change.
    lane_change: Vec<bool>,
    /// Vehicles drifting into a new lane: (start time, initial lateral offset).
    drifting: HashMap<u64, (f64, f64)>,
    /// Lane changes done so far.
    pub lane_changes: usize,
    /// The plan up to its first junction: kept free of background traffic (the
    /// BackgroundActivity's `remove_entries` / `RemoveRoadLane` on the source lanes).
    entry_paths: Vec<u32>,
}

impl ActorFlow {
    /// A flow on `spec`, its first gap drawn from `rng`.
    pub fn new(graph: &LaneGraph, spec: FlowSpec, rng: &mut impl Rng) -> ActorFlow {
        let (s, _, _) = graph.path(spec.source.path).pose_at(spec.source.d, 0);
        let (k, _, _) = graph.path(spec.sink.path).pose_at(spec.sink.d, 0);
        let next_gap_m = draw_gap(spec.gap_m, rng);
        let lane_change = spec
            .plan
            .windows(2)
            .map(|w| !graph.path(w[0]).next.contains(&w[1]))
            .collect();
        let first_junction = spec
            .plan
            .iter()
            .position(|&p| graph.path(p).is_junction())
            .unwrap_or(0);
        let entry_paths = spec.plan[..=first_junction].to_vec();
        ActorFlow {
            entry_paths,
            lane_change,
            drifting: HashMap::new(),
            lane_changes: 0,
            source_xy: [s[0], s[1]],
            sink_xy: [k[0], k[1]],
            next_gap_m,
            alive: Vec::new(),
            constant_speed: true,
            started: false,
            spawned: 0,
            sunk: 0,
            spec,
        }
    }

    /// Ids of the flow's vehicles now, oldest first.
    pub fn vehicles(&self) -> &[u64] {
        &self.alive
    }

    /// Whether the flow still drives at constant speed (no collision yet).
    pub fn constant_speed(&self) -> bool {
        self.constant_speed
    }

    /// One tick: the initial population on the first call, then sink removal, collision
    /// check and spawning at the source.
    pub fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if !self.started {
            self.started = true;
            ctx.world
                .clear_background_near(self.source_xy[0], self.source_xy[1], 10.0);
            if self.spec.initial != Initial::None {
                self.populate(ctx);
            }
        }
        self.remove_at_sink(ctx);
        self.clear_entry_lanes(ctx);
        self.change_lanes(ctx);
        // Only the car flow reacts to a collision; BicycleFlow's agents keep ignoring
        // vehicles.
        if self.constant_speed && self.spec.kind == FlowKind::Cars && self.touches_ego(ctx) {
            self.stop_constant_speed(ctx);
        }
        let distance = match self.alive.last().and_then(|&id| ctx.world.vehicle(id)) {
            None => self.next_gap_m + 1.0,
            Some(v) => (v.pose[0] - self.source_xy[0]).hypot(v.pose[1] - self.source_xy[1]),
        };
        // A spawn fails where the ego stands on the source (CARLA's spawn collision check).
        let e = ctx.world.ego();
        let ego_on_source = (e.x - self.source_xy[0]).hypot(e.y - self.source_xy[1]) < 4.0;
        if distance > self.next_gap_m && !ego_on_source {
            self.spawn(ctx, 0, self.spec.source.d);
        }
    }

    /// Spawns the initial actors along the plan, a new gap apart each.
    fn populate(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let graph = ctx.world.context().clone();
        let graph = &graph.graph;
        let mut reference = self.source_xy;
        let mut spots = Vec::new();
        for (k, &p) in self.spec.plan.iter().enumerate() {
            let path = graph.path(p);
            let d0 = if k == 0 { self.spec.source.d } else { 0.0 };
            let d1 = if k + 1 == self.spec.plan.len() {
                self.spec.sink.d - self.spec.sink_dist_m
            } else {
                path.length
            };
            let skip = path.is_junction() && self.spec.initial == Initial::OutsideJunctions;
            let mut d = d0;
            while d < d1 {
                let (pt, _, _) = path.pose_at(d, 0);
                let gap = (pt[0] - reference[0]).hypot(pt[1] - reference[1]);
                if !skip && gap >= self.next_gap_m {
                    spots.push((k, d));
                    reference = [pt[0], pt[1]];
                    self.next_gap_m = draw_gap(self.spec.gap_m, ctx.rng);
                }
                d += 1.0;
            }
        }
        for (k, d) in spots {
            self.spawn(ctx, k, d);
        }
    }

    fn spawn(&mut self, ctx: &mut ScenarioCtx<'_>, k: usize, d: f64) {
        let ids: &[&str] = match self.spec.kind {
            FlowKind::Cars => &CARS,
            FlowKind::Bicycles => &FLOW_BICYCLES,
        };
        let type_id = ids[ctx.rng.gen_range(0..ids.len())];
        let script = self.script(ctx.id);
        let plan = self.leg_after(k);
        let path = self.spec.plan[k];
        if let Some(id) =
            ctx.world
                .spawn_scenario_vehicle(type_id, path, d, self.spec.speed_mps, plan, script)
        {
            self.alive.push(id);
            self.spawned += 1;
        }
        self.next_gap_m = draw_gap(self.spec.gap_m, ctx.rng);
    }

    /// Removes background vehicles from the flow's entry lanes (they respawn elsewhere).
    fn clear_entry_lanes(&self, ctx: &mut ScenarioCtx<'_>) {
        let ids: Vec<u64> = ctx
            .world
            .vehicles()
            .iter()
            .filter(|v| v.script.is_none() && self.entry_paths.contains(&v.path))
            .map(|v| v.id)
            .collect();
        for id in ids {
            ctx.world.remove_actor(id);
        }
    }

    /// The paths after `plan[k]` up to the next lane change (the vehicle's own plan).
    fn leg_after(&self, k: usize) -> Vec<u32> {
        let mut out = Vec::new();
        for i in k..self.lane_change.len() {
            if self.lane_change[i] {
                break;
            }
            out.push(self.spec.plan[i + 1]);
        }
        out
    }

    /// Moves vehicles due for a lane change onto the next lane of the plan, at the same
    /// road s, drawn at their old place and drifting over (the traffic model has no lane
    /// changes of its own).
    fn change_lanes(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let t = ctx.world.time_s();
        let map_ctx = ctx.world.context().clone();
        let graph = &map_ctx.graph;
        for &id in &self.alive {
            let Some(v) = ctx.world.vehicle(id) else {
                continue;
            };
            let Some(k) = self.spec.plan.iter().position(|&p| p == v.path) else {
                continue;
            };
            if k < self.lane_change.len() && self.lane_change[k] {
                let from = graph.path(v.path);
                let entry = if k == 0 { self.spec.source.d } else { 0.0 };
                let at = (entry + LANE_CHANGE_AFTER_M).min((from.length - 3.0).max(entry));
                if v.d >= at {
                    let to_path = self.spec.plan[k + 1];
                    let to = graph.path(to_path);
                    let d = to.d_at_road_s(from.road_s_at(v.d));
                    let (a, _, _) = from.pose_at(v.d, 0);
                    let (b, yaw, _) = to.pose_at(d, 0);
                    let (s, c) = yaw.to_radians().sin_cos();
                    // Right of travel in CARLA's frame: (-sin, cos).
                    let off = -s * (a[0] - b[0]) + c * (a[1] - b[1]);
                    let plan = self.leg_after(k + 1);
                    if let Some(v) = ctx.world.vehicle_mut(id) {
                        v.path = to_path;
                        v.d = d;
                        v.seg = 0;
                        v.plan = plan;
                    }
                    self.drifting.insert(id, (t, off));
                    self.lane_changes += 1;
                }
            }
        }
        self.drifting.retain(|id, (t0, off0)| {
            let f = 1.0 - (t - *t0) / LANE_CHANGE_S;
            let Some(s) = ctx.world.vehicle_mut(*id).and_then(|v| v.script.as_mut()) else {
                return false;
            };
            s.lateral_offset_m = *off0 * f.max(0.0);
            f > 0.0
        });
    }

    fn script(&self, owner: u32) -> VehicleScript {
        VehicleScript {
            target_speed_mps: Some(self.spec.speed_mps),
            ignore_signals: true,
            ignore_junctions: self.constant_speed,
            ignore_ego: self.constant_speed,
            fixed_plan: true,
            constant_speed: self.constant_speed,
            ..VehicleScript::new(owner)
        }
    }

    fn remove_at_sink(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let sink = self.spec.sink;
        let r = self.spec.sink_dist_m;
        let sink_xy = self.sink_xy;
        let mut keep = Vec::with_capacity(self.alive.len());
        for &id in &self.alive {
            let Some(v) = ctx.world.vehicle(id) else {
                // Its plan ended (removed by the world): it left through the sink lane.
                self.sunk += 1;
                continue;
            };
            let near = (v.pose[0] - sink_xy[0]).hypot(v.pose[1] - sink_xy[1]) < r;
            let past = v.path == sink.path && v.d >= sink.d - r;
            if near || past {
                ctx.world.remove_actor(id);
                self.sunk += 1;
            } else {
                keep.push(id);
            }
        }
        self.alive = keep;
    }

    fn touches_ego(&self, ctx: &ScenarioCtx<'_>) -> bool {
        let w = &*ctx.world;
        let e = w.ego();
        let ext = w.ego_params().extent;
        // A little margin: the world puts a colliding ego back where it was.
        let ego = Obb::new(e.x, e.y, e.yaw_deg, ext[0] + 0.3, ext[1] + 0.3);
        self.alive.iter().any(|&id| {
            w.vehicle(id).is_some_and(|v| {
                (v.pose[0] - e.x).hypot(v.pose[1] - e.y) < 12.0 && v.obb().overlaps(&ego)
            })
        })
    }

    /// After a collision: every flow vehicle starts reacting to others (CARLA's
    /// `stop_constant_velocity`).
    pub fn stop_constant_speed(&mut self, ctx: &mut ScenarioCtx<'_>) {
        self.constant_speed = false;
        let script = self.script(ctx.id);
        for &id in &self.alive {
            ctx.world.script_vehicle(id, script.clone());
        }
    }
}

fn draw_gap((lo, hi): (f64, f64), rng: &mut impl Rng) -> f64 {
    if hi > lo {
        rng.gen_range(lo..hi)
    } else {
        lo
    }
}
