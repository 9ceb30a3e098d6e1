//! HighwayCutIn (`highway_cut_in.py`): at the trigger a car appears on the on-ramp at
//! `other_actor_location` and drives to the highway with its speed set every tick so that
//! it reaches a point 10 m past the end of the merge junction when the ego reaches the
//! junction's end on its route (`SyncArrivalWithAgent`): it merges just in front of the
//! ego. Then `CutIn`: 0.3 s on its lane, a 2 s lane change into the ego's lane when the
//! ego is on the lane beside it (on Town04's ramps the ramp lane itself becomes the ego's
//! lane, so no change is needed), 3 s on, at 80 % of the ego's speed; then it is removed.

use super::common::lane_at;
use super::common::{clear_background_on, pick_car, route_paths};
use crate::scenario::support::param_location;
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::traffic::VehicleScript;
use crate::world::DT_S;
use priboot_map::{LaneType, Location};
use priboot_routes::ScenarioConfig;

pub const CUT_IN_DISTANCE_M: f64 = 10.0;
pub const SPEED_PERC: f64 = 80.0;
pub const SAME_LANE_TIME_S: f64 = 0.3;
pub const CHANGE_TIME_S: f64 = 2.0;
pub const OTHER_LANE_TIME_S: f64 = 3.0;
/// Fastest the synchronised car may go, m/s (our bound).
const MAX_SYNC_SPEED_MPS: f64 = 35.0;
/// Safety net: the scenario ends if the car never reaches its target, seconds.
const SYNC_TIMEOUT_S: f64 = 90.0;
/// Paths searched from the ramp for the route's lane, at most.
const SEARCH_DEPTH: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Sync,
    CutIn { since_s: f64 },
}

pub struct HighwayCutIn {
    start: Location,
    /// Ramp path, arc length of the start, and the paths after it to the route's lane.
    start_path: u32,
    start_d: f64,
    plan: Vec<u32>,
    /// Arc length along the car's plan (from its start) of the sync target.
    target_along_m: f64,
    /// Route index of the ego's reference point (the end of the merge junction).
    reference_index: usize,
    id: Option<u64>,
    driven_m: f64,
    lateral_goal_m: f64,
    phase: Phase,
}

pub fn build(cfg: &ScenarioConfig) -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(HighwayCutIn {
        start: param_location(cfg, "other_actor_location")?,
        start_path: 0,
        start_d: 0.0,
        plan: Vec::new(),
        target_along_m: 0.0,
        reference_index: 0,
        id: None,
        driven_m: 0.0,
        lateral_goal_m: 0.0,
        phase: Phase::Sync,
    }))
}

impl HighwayCutIn {
    /// The cut-in car's id once spawned.
    pub fn actor(&self) -> Option<u64> {
        self.id
    }
}

/// Depth-first search from `from` for the first path of `targets` (following driving
/// successors), returning the paths after `from` up to and including it.
fn path_to(
    graph: &crate::lanes::LaneGraph,
    from: u32,
    targets: &[u32],
    depth: usize,
) -> Option<Vec<u32>> {
    if depth == 0 {
        return None;
    }
    for &n in &graph.path(from).next {
        if graph.path(n).lane_type != LaneType::DRIVING {
            continue;
        }
        if targets.contains(&n) {
            return Some(vec![n]);
        }
        if let Some(mut rest) = path_to(graph, n, targets, depth - 1) {
            rest.insert(0, n);
            return Some(rest);
        }
    }
    None
}

impl Scenario for HighwayCutIn {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let w = &*ctx.world;
        let (map, graph) = (w.map(), w.graph());
        let wp = map
            .get_waypoint(self.start, true, LaneType::DRIVING)
            .ok_or_else(|| {
                ScenarioError::setup(ctx.config, "no driving lane at other_actor_location")
            })?;
        let (path, d) = lane_at(graph, &wp).ok_or_else(|| {
            ScenarioError::setup(ctx.config, "other_actor_location is not on a lane path")
        })?;
        let route = route_paths(graph, ctx.route, ctx.trigger_index);
        let mut plan = path_to(graph, path, &route, SEARCH_DEPTH).ok_or_else(|| {
            ScenarioError::setup(
                ctx.config,
                "the on-ramp at other_actor_location does not lead to the route",
            )
        })?;
        // The first route path reached is the end of the merge (the junction exit, as
        // `generate_target_waypoint`); keep two more route paths to drive on.
        let joined = *plan.last().unwrap_or(&path);
        let mut along = graph.path(path).length - d;
        for &p in &plan[..plan.len() - 1] {
            along += graph.path(p).length;
        }
        self.target_along_m = along + CUT_IN_DISTANCE_M;
        if let Some(k) = route.iter().position(|&p| p == joined) {
            plan.extend(route.iter().skip(k + 1).take(3));
        }
        self.reference_index = ctx
            .route
            .iter()
            .enumerate()
            .skip(ctx.trigger_index)
            .find(|(_, p)| graph.path_of_lane(p.waypoint.lane_index) == Some(joined))
            .map(|(i, _)| i)
            .ok_or_else(|| {
                ScenarioError::setup(ctx.config, "the route does not reach the merge")
            })?;
        self.start_path = path;
        self.start_d = d;
        self.plan = plan;
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if self.id.is_none() {
            // HandleJunctionScenario(remove_entries=[ramp], clear_junction): no background
            // traffic on the ramp car's lanes (ramp, merge junction, the lane after it).
            let mut lanes = self.plan.clone();
            lanes.push(self.start_path);
            clear_background_on(ctx.world, &lanes, -1000.0, 1000.0);
            let car = pick_car(ctx.rng);
            let script = VehicleScript {
                ignore_signals: true,
                ignore_junctions: true,
                fixed_plan: true,
                ..VehicleScript::new(ctx.id)
            };
            let spawned = ctx.world.spawn_scenario_vehicle(
                car,
                self.start_path,
                self.start_d,
                0.0,
                self.plan.clone(),
                script,
            );
            let Some(id) = spawned else {
                return Status::Done;
            };
            self.id = Some(id);
        }
        let id = self.id.unwrap_or_default();
        let Some(v) = ctx.world.vehicle(id) else {
            return Status::Done; // left the lane network
        };
        let speed_now = v.speed_mps;
        let v_ego = ctx.world.ego().speed_mps.max(0.0);
        self.driven_m += speed_now * DT_S;
        let speed = match self.phase {
            Phase::Sync => {
                let left = self.target_along_m - self.driven_m;
                if left <= 0.0 {
                    self.phase = Phase::CutIn {
                        since_s: ctx.time_s,
                    };
                    self.lateral_goal_m = lane_change_offset(ctx, id);
                    v_ego * SPEED_PERC / 100.0
                } else {
                    // Ego's route distance to its reference point, and its time there.
                    let mut d_ego = 0.0;
                    for i in ctx.route_index..self.reference_index.min(ctx.route.len() - 1) {
                        let (p, q) = (ctx.route[i].location(), ctx.route[i + 1].location());
                        d_ego += (q.x - p.x).hypot(q.y - p.y);
                    }
                    if d_ego <= 0.5 {
                        MAX_SYNC_SPEED_MPS
                    } else {
                        let t_ego = d_ego / v_ego.max(0.5);
                        (left / t_ego).min(MAX_SYNC_SPEED_MPS)
                    }
                }
            }
            Phase::CutIn { .. } => v_ego * SPEED_PERC / 100.0,
        };
        let lateral = match self.phase {
            Phase::CutIn { since_s } => {
                let t = ctx.time_s - since_s - SAME_LANE_TIME_S;
                let x = (t / CHANGE_TIME_S).clamp(0.0, 1.0);
                self.lateral_goal_m * x * x * (3.0 - 2.0 * x)
            }
            Phase::Sync => 0.0,
        };
        if let Some(v) = ctx.world.vehicle_mut(id) {
            v.speed_mps = speed;
            if let Some(s) = v.script.as_mut() {
                s.target_speed_mps = Some(speed);
                s.lateral_offset_m = lateral;
            }
        }
        match self.phase {
            Phase::CutIn { since_s }
                if ctx.time_s - since_s >= SAME_LANE_TIME_S + CHANGE_TIME_S + OTHER_LANE_TIME_S =>
            {
                Status::Done
            }
            _ if ctx.elapsed_s() > SYNC_TIMEOUT_S => Status::Done,
            _ => Status::Running,
        }
    }

    fn phase(&self) -> &str {
        match self.phase {
            Phase::Sync => "synchronising",
            Phase::CutIn { .. } => "cutting in",
        }
    }
}

/// Lateral shift that puts the car on the ego's lane when that lane is beside the car's
/// (− left, + right); 0 when the car already shares the ego's lane or the ego is elsewhere.
fn lane_change_offset(ctx: &ScenarioCtx<'_>, id: u64) -> f64 {
    let w = &*ctx.world;
    let (Some(v), Some(ego_lane)) = (w.vehicle(id), w.ego_lane()) else {
        return 0.0;
    };
    if ego_lane.path == v.path {
        return 0.0;
    }
    let p = w.graph().path(v.path);
    let wp = w.map().waypoint_on_lane(p.lane_index, p.road_s_at(v.d));
    let ego_lane_index = w.graph().path(ego_lane.path).lane_index;
    for (side, sign) in [
        (w.map().left_lane(&wp), -1.0),
        (w.map().right_lane(&wp), 1.0),
    ] {
        if let Some(n) = side.filter(|n| n.lane_index == ego_lane_index) {
            return sign * n.location().distance_2d(&wp.location());
        }
    }
    0.0
}
