//! YieldToEmergencyVehicle: at the trigger an emergency vehicle (firetruck, ambulance or
//! police car, seeded) appears `distance` metres (default 140) behind the trigger on the
//! ego's route and follows the route at the ego's speed + 25 km/h (scenario_runner's
//! `AdaptiveConstantVelocityAgentBehavior(speed_increment=25)`: km/h, so facts §8.3's
//! "+25 %" reads the increment as a percentage; we follow the code), with no acceleration
//! limit while its road is free (a `ConstantVelocityAgent`). Once it is within 50 m the ego has
//! 10 s to let it pass; the scenario ends when the EV is in front of the ego and has driven
//! 50 m since, or when those 10 s expire. The EV queues behind the ego rather than hit it,
//! so an ego that stays in its lane ends the scenario in front of it: the criteria's
//! YieldToEmergencyVehicleTest (fed by the hooks sent here) then scores the infraction.

use super::common::{clear_background_on, route_paths};
use crate::lanes::LaneGraph;
use crate::scenario::support::param_f64;
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::traffic::{Reason, VehicleScript};
use priboot_criteria::ScenarioHook;
use priboot_map::{Location, Rotation, Transform};
use priboot_routes::{RoutePoint, ScenarioConfig};
use rand::Rng;

pub const EV_TYPES: [&str; 3] = [
    "vehicle.carlamotors.firetruck",
    "vehicle.ford.ambulance",
    "vehicle.dodge.charger_police_2020",
];
/// Background traffic is removed from the EV's lanes up to this far ahead of the ego, metres.
const REMOVE_AHEAD_M: f64 = 150.0;
/// How much faster than the ego the EV drives, m/s (25 km/h).
pub const SPEED_INCREMENT_MPS: f64 = 25.0 / 3.6;
/// The yield window opens when the EV is this close, metres.
pub const CLOSE_DISTANCE_M: f64 = 50.0;
/// Seconds the ego has to give way once the EV is close.
pub const YIELD_TIME_S: f64 = 10.0;
/// The scenario ends once the EV, in front, drove this far, metres.
pub const PASSED_DRIVE_M: f64 = 50.0;

pub struct YieldToEmergencyVehicle {
    distance_m: f64,
    ev: Option<u64>,
    close_since_s: Option<f64>,
    front_driven_m: f64,
    last_ev_xy: Option<[f64; 2]>,
    ended: bool,
}

pub fn build(cfg: &ScenarioConfig) -> Result<Box<dyn Scenario>, ScenarioError> {
    let distance_m = param_f64(cfg, "distance", 140.0)?;
    if !(distance_m > 0.0 && distance_m.is_finite()) {
        return Err(ScenarioError::bad_parameter(
            cfg,
            "distance",
            format!("must be > 0, got {distance_m}"),
        ));
    }
    Ok(Box::new(YieldToEmergencyVehicle {
        distance_m,
        ev: None,
        close_since_s: None,
        front_driven_m: 0.0,
        last_ev_xy: None,
        ended: false,
    }))
}

impl YieldToEmergencyVehicle {
    /// The emergency vehicle's id once spawned.
    pub fn ev(&self) -> Option<u64> {
        self.ev
    }
}

/// The lane position `distance` metres behind route point `from` along the route, then
/// along lane predecessors where the route starts too soon; with the paths from there to
/// the route's (`route_paths`) appended as the EV's plan.
fn start_behind(
    graph: &LaneGraph,
    route: &[RoutePoint],
    from: usize,
    distance: f64,
) -> Option<(u32, f64, Vec<u32>)> {
    let mut k = from.min(route.len().checked_sub(1)?);
    let mut left = distance;
    while k > 0 && left > 0.0 {
        let (p, q) = (route[k - 1].location(), route[k].location());
        let step = (q.x - p.x).hypot(q.y - p.y);
        if step > left {
            break;
        }
        left -= step;
        k -= 1;
    }
    let (path, d) = super::common::lane_at(graph, &route[k].waypoint)?;
    let forward = route_paths(graph, route, k);
    let (path, d, mut plan) = super::common::walk_back(graph, path, d, left)?;
    let seen = plan.clone();
    plan.extend(
        forward
            .into_iter()
            .skip_while(|&q| q == path || seen.contains(&q)),
    );
    Some((path, d, plan))
}

impl Scenario for YieldToEmergencyVehicle {
    fn setup(&mut self, _ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let v_ego = ctx.world.ego().speed_mps.max(0.0);
        let target = v_ego + SPEED_INCREMENT_MPS;
        if self.ev.is_none() {
            let Some((path, d, plan)) = start_behind(
                ctx.world.graph(),
                ctx.route,
                ctx.route_index,
                self.distance_m,
            ) else {
                return Status::Done;
            };
            let kind = EV_TYPES[ctx.rng.gen_range(0..EV_TYPES.len())];
            let script = VehicleScript {
                target_speed_mps: Some(target),
                ignore_signals: true,
                ignore_junctions: true,
                fixed_plan: true,
                ..VehicleScript::new(ctx.id)
            };
            let mut lane = plan.clone();
            lane.push(path);
            let Some(id) = ctx
                .world
                .spawn_scenario_vehicle(kind, path, d, target, plan, script)
            else {
                return Status::Done;
            };
            self.ev = Some(id);
            ctx.hooks
                .push(ScenarioHook::YieldTestStart { scenario: ctx.id });
            // RemoveRoadLane(reference): the lanes the EV drives are emptied of traffic
            // from the EV to REMOVE_AHEAD_M ahead of the ego.
            clear_background_on(ctx.world, &lane, -(self.distance_m + 10.0), REMOVE_AHEAD_M);
        }
        let id = self.ev.unwrap_or_default();
        let Some(v) = ctx.world.vehicle(id) else {
            // The EV reached the end of the route.
            self.ended = true;
            ctx.hooks
                .push(ScenarioHook::YieldTestStop { scenario: ctx.id });
            return Status::Done;
        };
        let pose = v.pose;
        let e = *ctx.world.ego();
        ctx.hooks.push(ScenarioHook::EmergencyVehicle {
            scenario: ctx.id,
            transform: Transform {
                location: Location::new(pose[0], pose[1], pose[2]),
                rotation: Rotation {
                    pitch: 0.0,
                    yaw: pose[3],
                    roll: 0.0,
                },
            },
        });
        if let Some(v) = ctx.world.vehicle_mut(id) {
            // Constant velocity while nothing holds it back; braking is the traffic model's.
            if v.reason == Reason::Free {
                v.speed_mps = target;
            }
            if let Some(s) = v.script.as_mut() {
                s.target_speed_mps = Some(target);
            }
        }
        let (dx, dy) = (e.x - pose[0], e.y - pose[1]);
        if self.close_since_s.is_none() && dx.hypot(dy) < CLOSE_DISTANCE_M {
            self.close_since_s = Some(ctx.time_s);
        }
        let (s, c) = pose[3].to_radians().sin_cos();
        let ev_in_front = c * dx + s * dy < 0.0;
        if ev_in_front && self.close_since_s.is_some() {
            if let Some(last) = self.last_ev_xy {
                self.front_driven_m += (pose[0] - last[0]).hypot(pose[1] - last[1]);
            }
        }
        self.last_ev_xy = Some([pose[0], pose[1]]);
        let expired = self
            .close_since_s
            .is_some_and(|t| ctx.time_s - t >= YIELD_TIME_S);
        if expired || self.front_driven_m >= PASSED_DRIVE_M {
            self.ended = true;
            ctx.hooks
                .push(ScenarioHook::YieldTestStop { scenario: ctx.id });
            return Status::Done;
        }
        Status::Running
    }

    fn phase(&self) -> &str {
        match (self.ev, self.close_since_s, self.ended) {
            (_, _, true) => "ended",
            (None, _, _) => "spawning",
            (Some(_), None, _) => "approaching",
            (Some(_), Some(_), _) => "yield window",
        }
    }
}
