//! ParkingExit (`parking_exit.py`): the route starts with the ego parked at the edge of the
//! side lane (`direction`, default right) beside the trigger, between two parked cars
//! `front_vehicle_distance` ahead and `behind_vehicle_distance` behind. A car stands in the
//! driving lane beside the ego and drives off (removed after 50 m), and the road gets a
//! traffic flow with a vehicle every `flow_distance` metres at up to `speed` km/h (the
//! BackgroundActivity's `ChangeRoadBehavior(spawn_dist)`). The ego must pull out into that
//! flow. Ends when the ego drove front_vehicle_distance + 15 m; blocking (ScenarioTimeout).
//!
//! Flow vehicles ignore the ego while no part of it is inside their lane (so they pass the
//! parked ego, where our lane locator would put it on their lane) and react to it once it
//! noses in, as CARLA's Traffic Manager does for an obstacle on its path.

use super::common::{extent_of, next_path, parked_pose, pick_car, route_paths, side_lane};
use super::common::{lane_at, longitudinal_of, walk_back};
use crate::scenario::support::{ahead, behind, param_f64, param_side, trigger_waypoint, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::traffic::{VehicleScript, DEFAULT_SPEED_LIMIT_MPS};
use priboot_routes::ScenarioConfig;

/// The side car is removed after driving this far, metres.
pub const SIDE_END_DISTANCE_M: f64 = 50.0;
/// The scenario ends this far past `front_vehicle_distance` of ego driving, metres.
pub const END_EXTRA_M: f64 = 15.0;
/// Where the flow enters, metres behind the parking spot along the lane (our choice: past
/// the ego's sight behind, within the Leaderboard's traffic radius).
const FLOW_SOURCE_BEHIND_M: f64 = 90.0;
/// Lane length a flow vehicle drives before it is handed to background traffic, metres.
const FLOW_PLAN_M: f64 = 250.0;
/// Flow vehicles alive at once, at most.
const MAX_FLOW: usize = 16;
/// The ego counts as inside a lane once it overlaps it by this much, metres.
const INTRUSION_M: f64 = 0.2;

pub struct ParkingExit {
    side: Side,
    front_m: f64,
    behind_m: f64,
    flow_distance_m: f64,
    max_speed_mps: f64,
    /// Parked cars (scripted) and the side car (traffic-driven).
    parked: Vec<u64>,
    side_car: Option<u64>,
    /// Flow lane: source (path, d), plan after the source path, its paths, cruise speed.
    source: (u32, f64),
    plan: Vec<u32>,
    flow_paths: Vec<u32>,
    flow_speed_mps: f64,
    flow: Vec<u64>,
    /// Background vehicles on the flow lane, taken over while the scenario runs.
    taken: Vec<u64>,
    last_spawn: Option<u64>,
    /// Ego location where it was parked, and the distance it drove since.
    parking_xy: [f64; 2],
    last_ego: [f64; 2],
    ego_driven_m: f64,
}

pub fn build(cfg: &ScenarioConfig) -> Result<Box<dyn Scenario>, ScenarioError> {
    let positive = |name: &str, default: f64| -> Result<f64, ScenarioError> {
        let v = param_f64(cfg, name, default)?;
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(ScenarioError::bad_parameter(
                cfg,
                name,
                format!("must be > 0, got {v}"),
            ))
        }
    };
    Ok(Box::new(ParkingExit {
        side: param_side(cfg, Side::Right)?,
        front_m: positive("front_vehicle_distance", 20.0)?,
        behind_m: positive("behind_vehicle_distance", 10.0)?,
        flow_distance_m: positive("flow_distance", 25.0)?,
        max_speed_mps: positive("speed", 60.0)? / 3.6,
        parked: Vec::new(),
        side_car: None,
        source: (0, 0.0),
        plan: Vec::new(),
        flow_paths: Vec::new(),
        flow_speed_mps: 0.0,
        flow: Vec::new(),
        taken: Vec::new(),
        last_spawn: None,
        parking_xy: [0.0; 2],
        last_ego: [0.0; 2],
        ego_driven_m: 0.0,
    }))
}

impl ParkingExit {
    /// Ids of the two parked cars (front, behind).
    pub fn parked(&self) -> &[u64] {
        &self.parked
    }
    /// Ids of the flow vehicles alive (the side car first while it drives).
    pub fn flow(&self) -> &[u64] {
        &self.flow
    }

    fn flow_script(&self, owner: u32) -> VehicleScript {
        VehicleScript {
            target_speed_mps: Some(self.flow_speed_mps),
            ignore_ego: true,
            fixed_plan: true,
            ..VehicleScript::new(owner)
        }
    }

    /// Whether any part of the ego is inside the flow lane.
    fn ego_in_flow_lane(&self, ctx: &ScenarioCtx<'_>) -> bool {
        let w = &*ctx.world;
        let Some(lp) = w.ego_lane() else { return false };
        if !self.flow_paths.contains(&lp.path) {
            return false;
        }
        let half_lane = 0.5 * w.graph().path(lp.path).width;
        let e = w.ego();
        let ext = w.ego_params().extent;
        let (_, lane_yaw, _) = w.graph().path(lp.path).pose_at(lp.d, lp.seg);
        let rel = (e.yaw_deg - lane_yaw).to_radians();
        let half_across = ext[0] * rel.sin().abs() + ext[1] * rel.cos().abs();
        lp.lateral.abs() < half_lane + half_across - INTRUSION_M
    }
}

impl Scenario for ParkingExit {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let map = ctx.world.map();
        let reference = trigger_waypoint(map, ctx.config)?;
        let t = ctx.config.trigger.location;
        let e = ctx.world.ego();
        if (e.x - t.x).hypot(e.y - t.y) > 10.0 {
            return Err(ScenarioError::setup(
                ctx.config,
                "ParkingExit must be the first scenario of its route (trigger at the route start)",
            ));
        }
        let spot = side_lane(map, &reference, self.side).ok_or_else(|| {
            ScenarioError::setup(ctx.config, "no parking lane beside the trigger")
        })?;
        let front = ahead(map, &reference, self.front_m)
            .and_then(|w| side_lane(map, &w, self.side))
            .ok_or_else(|| {
                ScenarioError::setup(ctx.config, "no parking place for the front car")
            })?;
        let back = behind(map, &reference, self.behind_m)
            .and_then(|w| side_lane(map, &w, self.side))
            .ok_or_else(|| {
                ScenarioError::setup(ctx.config, "no parking place for the car behind")
            })?;
        let graph = ctx.world.graph();
        let (ref_path, ref_d) = lane_at(graph, &reference)
            .ok_or_else(|| ScenarioError::setup(ctx.config, "the trigger lane is not drivable"))?;
        // Flow source: FLOW_SOURCE_BEHIND_M behind the spot, along the lane.
        let (src_path, src_d, _) = walk_back(graph, ref_path, ref_d, FLOW_SOURCE_BEHIND_M)
            .unwrap_or((ref_path, 0.0, Vec::new()));
        let route = route_paths(graph, ctx.route, 0);
        let mut plan = Vec::new();
        let mut len = graph.path(src_path).length - src_d;
        let mut cur = src_path;
        while len < FLOW_PLAN_M {
            let Some(n) = next_path(graph, cur, &route) else {
                break;
            };
            plan.push(n);
            len += graph.path(n).length;
            cur = n;
        }
        let limit = graph
            .path(ref_path)
            .speed_limit_mps
            .unwrap_or(DEFAULT_SPEED_LIMIT_MPS);
        self.flow_speed_mps = limit.min(self.max_speed_mps);
        self.flow_paths = std::iter::once(src_path)
            .chain(plan.iter().copied())
            .collect();
        self.source = (src_path, src_d);
        self.plan = plan;

        // The two parked cars.
        for wp in [front, back] {
            let car = pick_car(ctx.rng);
            let ext = extent_of(car);
            let pose = parked_pose(&wp, self.side, ext[1]);
            ctx.world.clear_background_near(pose[0], pose[1], 8.0);
            self.parked
                .push(ctx.world.spawn_scripted(ctx.id, car, ext, pose, true));
        }
        // The ego, moved to the spot.
        let ego_half_w = ctx.world.ego_params().extent[1];
        let p = parked_pose(&spot, self.side, ego_half_w);
        ctx.world.clear_background_near(p[0], p[1], 10.0);
        ctx.world.set_ego_pose(p[0], p[1], p[2], p[3]);
        self.parking_xy = [p[0], p[1]];
        self.last_ego = self.parking_xy;

        // The side car beside the ego, then the flow behind it, already moving.
        let side_plan: Vec<u32> = {
            let k = self.flow_paths.iter().position(|&q| q == ref_path);
            k.map(|k| self.flow_paths[k + 1..].to_vec())
                .unwrap_or_default()
        };
        let car = pick_car(ctx.rng);
        let script = VehicleScript {
            target_speed_mps: Some(self.flow_speed_mps),
            ignore_ego: true,
            ..VehicleScript::new(ctx.id)
        };
        self.side_car = ctx
            .world
            .spawn_scenario_vehicle(car, ref_path, ref_d, 0.0, side_plan, script);
        self.flow.extend(self.side_car);
        // Initial flow between the source and the spot, already moving.
        let mut d = FLOW_SOURCE_BEHIND_M - self.flow_distance_m;
        while d > 0.5 * self.flow_distance_m {
            if let Some((path, pd, _)) = walk_back(ctx.world.graph(), ref_path, ref_d, d) {
                let plan = self.plan_after(path);
                let car = pick_car(ctx.rng);
                let script = self.flow_script(ctx.id);
                let speed = self.flow_speed_mps;
                if let Some(id) = ctx
                    .world
                    .spawn_scenario_vehicle(car, path, pd, speed, plan, script)
                {
                    self.flow.push(id);
                }
            }
            d -= self.flow_distance_m;
        }
        // LB2.0 pauses the outside-lanes judgement while the ego leaves the parking lane
        // (until front_vehicle_distance + 15 m): it starts off the driving lanes.
        ctx.hooks
            .push(priboot_criteria::ScenarioHook::SwitchOutsideRouteLanesTest(
                false,
            ));
        Ok(())
    }

    fn blocking(&self) -> bool {
        true
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let e = *ctx.world.ego();
        self.ego_driven_m += (e.x - self.last_ego[0]).hypot(e.y - self.last_ego[1]);
        self.last_ego = [e.x, e.y];
        // Forget flow vehicles that left (end of their plan).
        self.flow.retain(|&id| ctx.world.vehicle(id).is_some());
        // The side car leaves after SIDE_END_DISTANCE_M.
        if let Some(id) = self.side_car {
            let gone = ctx.world.vehicle(id).is_none_or(|v| {
                (v.pose[0] - self.parking_xy[0]).hypot(v.pose[1] - self.parking_xy[1])
                    > SIDE_END_DISTANCE_M
            });
            if gone {
                ctx.world.remove_actor(id);
                self.flow.retain(|&f| f != id);
                self.side_car = None;
            }
        }
        // A new flow vehicle once the last one is flow_distance from the source.
        let (sp, sd) = self.source;
        let room = match self.last_spawn.and_then(|id| ctx.world.vehicle(id)) {
            None => true,
            Some(v) if v.path == sp => v.d - sd >= self.flow_distance_m,
            Some(_) => true,
        };
        if room && self.flow.len() < MAX_FLOW {
            let car = pick_car(ctx.rng);
            let script = self.flow_script(ctx.id);
            let speed = self.flow_speed_mps;
            let plan = self.plan_after(sp);
            self.last_spawn = ctx
                .world
                .spawn_scenario_vehicle(car, sp, sd, speed, plan, script);
            self.flow.extend(self.last_spawn);
        }
        // Background vehicles on the flow lane come under the same rule as the flow: taken
        // over (given back at the end), so that none queues behind the parked ego where the
        // lane locator puts it on their lane.
        let newcomers: Vec<u64> = ctx
            .world
            .vehicles()
            .iter()
            .filter(|v| v.script.is_none() && self.flow_paths.contains(&v.path))
            .map(|v| v.id)
            .collect();
        for id in newcomers {
            let script = VehicleScript {
                ignore_ego: true,
                ..VehicleScript::new(ctx.id)
            };
            if ctx.world.script_vehicle(id, script) {
                self.taken.push(id);
            }
        }
        // Flow vehicles see the ego once it is in their lane and ahead of them (one it
        // pulls out beside keeps going: the ego runs into its side).
        let intrudes = self.ego_in_flow_lane(ctx);
        let ego_half_len = ctx.world.ego_params().extent[0];
        self.taken.retain(|&id| ctx.world.vehicle(id).is_some());
        for &id in self.flow.iter().chain(&self.taken) {
            let Some(v) = ctx.world.vehicle_mut(id) else {
                continue;
            };
            let ahead = longitudinal_of(v.pose, e.x, e.y) > ego_half_len;
            if let Some(s) = v.script.as_mut() {
                s.ignore_ego = !(intrudes && ahead);
            }
        }
        if self.ego_driven_m >= self.front_m + END_EXTRA_M {
            Status::Done
        } else {
            Status::Running
        }
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        ctx.hooks
            .push(priboot_criteria::ScenarioHook::SwitchOutsideRouteLanesTest(
                true,
            ));
        // Parked cars and the side car go; the flow stays on as background traffic.
        for id in self.parked.drain(..).chain(self.side_car.take()) {
            ctx.world.remove_actor(id);
        }
        for id in self.flow.drain(..).chain(self.taken.drain(..)) {
            ctx.world.release_vehicle(id);
        }
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        "leaving the parking spot"
    }
}

impl ParkingExit {
    fn plan_after(&self, path: u32) -> Vec<u32> {
        match self.flow_paths.iter().position(|&q| q == path) {
            Some(k) => self.flow_paths[k + 1..].to_vec(),
            None => self.plan.clone(),
        }
    }
}
