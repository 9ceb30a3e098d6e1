//! A vehicle crosses the junction straight across the ego's path without right of way:
//! `OppositeVehicleRunningRedLight` (an emergency vehicle runs its red light; the ego's
//! light is frozen green, the others red) and `OppositeVehicleTakingPriority` (a car at an
//! unsignalized junction), as scenario_runner's `opposite_vehicle_taking_priority.py`.
//!
//! Geometry: the junction the route crosses next; the approach lane whose traffic comes
//! from `direction` (left/right of the ego, default right); the adversary waits up to 30 m
//! back on it and aims 10 m past the straight-on exit. The conflict point is where the
//! ego's and the adversary's entry headings cross. When the ego would reach it within
//! 2.2 s or is within 12 m, the adversary drives at 60 km/h ignoring lights, junction
//! priority and the ego, for (spawn→sink distance)/speed seconds, then it is removed; the
//! scenario ends when the ego has left the junction. Not blocking. Lights stay frozen
//! from the trigger to the end (none to freeze at a junction without lights).

use super::geometry::{
    approaches, end_pose, line_intersection, path_of, relative_heading_deg, route_junction,
    straight_through, RouteJunction,
};
use crate::scenario::support::{ego_within, param_side, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::signals::TrafficLightState;
use crate::traffic::VehicleScript;
use priboot_routes::ScenarioConfig;
use rand::Rng;

/// How far back on its approach the adversary waits, m.
const SOURCE_DIST_M: f64 = 30.0;
/// How far past the junction it drives, m.
const SINK_DIST_M: f64 = 10.0;
/// Adversary speed: 60 km/h.
const ADVERSARY_SPEED_MPS: f64 = 60.0 / 3.6;
const SYNC_TIME_S: f64 = 2.2;
const MIN_TRIGGER_DIST_M: f64 = 12.0;
/// Half-width of the relative-heading window that sorts approaches into left/right.
const DIRECTION_TOLERANCE_DEG: f64 = 45.0;

const EMERGENCY: [&str; 3] = [
    "vehicle.ford.ambulance",
    "vehicle.dodge.charger_police_2020",
    "vehicle.carlamotors.firetruck",
];
const CARS: [&str; 4] = [
    "vehicle.tesla.model3",
    "vehicle.toyota.prius",
    "vehicle.lincoln.mkz_2020",
    "vehicle.mercedes.coupe_2020",
];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Adversary not placed yet (first tick).
    Start,
    Waiting,
    /// Driving since this game time.
    Crossing(f64),
    /// Adversary gone; waiting for the ego to leave the junction.
    WaitEnd,
}

#[derive(Clone, Debug)]
struct Plan {
    junction: RouteJunction,
    /// Lane path and arc length of the spawn point.
    spawn: (u32, f64),
    /// Paths after the spawn path: rest of the approach, junction lane, exit lane.
    plan: Vec<u32>,
    collision: [f64; 2],
    /// Seconds of driving (spawn→sink straight distance / speed).
    drive_s: f64,
    lights: Vec<usize>,
    ego_light: Option<usize>,
}

pub struct OppositeVehicle {
    /// Runs its red light (emergency vehicle, lights frozen) vs takes priority (car).
    red_light: bool,
    side: Side,
    plan: Option<Plan>,
    vehicle: Option<u64>,
    phase: Phase,
    frozen: bool,
}

impl OppositeVehicle {
    pub fn new(cfg: &ScenarioConfig, red_light: bool) -> Result<OppositeVehicle, ScenarioError> {
        Ok(OppositeVehicle {
            red_light,
            side: param_side(cfg, Side::Right)?,
            plan: None,
            vehicle: None,
            phase: Phase::Start,
            frozen: false,
        })
    }

    fn layout(&self, ctx: &ScenarioCtx<'_>) -> Result<Plan, String> {
        let g = ctx.world.graph();
        let j =
            route_junction(ctx.route, ctx.trigger_index).ok_or("no junction on the route ahead")?;
        let ego_in = ctx.route[j.entry].waypoint.transform;
        let ego_yaw = ego_in.rotation.yaw;
        let ego_path = path_of(g, &ctx.route[j.entry.saturating_sub(1)]);
        let target = -90.0 * self.side.sign();
        let e = [ego_in.location.x, ego_in.location.y, ego_in.location.z];
        // Approaches from `direction`, nearest to the ego's entry first.
        let mut cands: Vec<(f64, u32)> = approaches(g, j.junction_id)
            .into_iter()
            .filter(|&p| Some(p) != ego_path)
            .filter_map(|p| {
                let end = end_pose(g, p);
                let rel = relative_heading_deg(ego_yaw, end[3]);
                if (rel - target).abs() > DIRECTION_TOLERANCE_DEG {
                    return None;
                }
                // It must come from that side of the ego's path.
                let (s, c) = ego_yaw.to_radians().sin_cos();
                let lateral = -s * (end[0] - e[0]) + c * (end[1] - e[1]);
                (lateral * self.side.sign() > 0.0)
                    .then(|| ((end[0] - e[0]).hypot(end[1] - e[1]), p))
            })
            .collect();
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        let &(_, approach) = cands
            .first()
            .ok_or("no approach lane from the given direction")?;
        let (through, exit) =
            straight_through(g, approach).ok_or("no straight-on lane through the junction")?;
        // Back up to SOURCE_DIST_M along the approach, not into another junction.
        let mut path = approach;
        let mut back = g.path(approach).length;
        let mut rest = Vec::new();
        let mut remaining = SOURCE_DIST_M;
        loop {
            if back >= remaining {
                back -= remaining;
                break;
            }
            remaining -= back;
            let prev = g
                .path(path)
                .prev
                .iter()
                .copied()
                .find(|&q| !g.path(q).is_junction());
            match prev {
                Some(q) => {
                    rest.insert(0, path);
                    path = q;
                    back = g.path(q).length;
                }
                None => {
                    back = 0.0;
                    break;
                }
            }
        }
        let mut plan = rest;
        plan.push(through);
        plan.push(exit);
        let a = end_pose(g, approach);
        let collision = line_intersection(e, ego_yaw, [a[0], a[1], a[2]], a[3])
            .ok_or("the two entry lines are parallel")?;
        let (sp, _, _) = g.path(path).pose_at(back, 0);
        let exit_len = g.path(exit).length;
        let (sink, _, _) = g.path(exit).pose_at(SINK_DIST_M.min(exit_len), 0);
        let drive_s = (sink[0] - sp[0]).hypot(sink[1] - sp[1]) / ADVERSARY_SPEED_MPS;
        let signals = ctx.world.signals();
        let lights = signals.lights_of_junction(j.junction_id);
        let ego_light = super::geometry::ego_light(signals, g, ctx.route, &j);
        Ok(Plan {
            junction: j,
            spawn: (path, back),
            plan,
            collision,
            drive_s,
            lights,
            ego_light,
        })
    }

    fn freeze(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let Some(p) = &self.plan else { return };
        let signals = ctx.world.signals_mut();
        for &li in &p.lights {
            let state = if Some(li) == p.ego_light {
                TrafficLightState::Green
            } else {
                TrafficLightState::Red
            };
            signals.freeze(li, state);
        }
        self.frozen = true;
    }
}

impl Scenario for OppositeVehicle {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let plan = self
            .layout(ctx)
            .map_err(|e| ScenarioError::setup(ctx.config, e))?;
        // A junction without lights still gets its adversary: scenario_runner's freezer
        // then has nothing to freeze.
        self.plan = Some(plan);
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let Some(plan) = self.plan.clone() else {
            return Status::Done;
        };
        if self.red_light && !self.frozen {
            self.freeze(ctx);
        }
        match self.phase {
            Phase::Start => {
                let list: &[&str] = if self.red_light { &EMERGENCY } else { &CARS };
                let model = list[ctx.rng.gen_range(0..list.len())];
                let [cx, cy] = plan.collision;
                ctx.world.clear_background_near(cx, cy, 25.0);
                let mut script = VehicleScript::new(ctx.id);
                script.hold = true;
                script.ignore_signals = true;
                script.ignore_junctions = true;
                script.ignore_ego = true;
                script.fixed_plan = true;
                // ConstantVelocityAgent with ignore_vehicles: nothing slows it down.
                script.constant_speed = true;
                script.target_speed_mps = Some(ADVERSARY_SPEED_MPS);
                let (path, d) = plan.spawn;
                self.vehicle = ctx.world.spawn_scenario_vehicle(
                    model,
                    path,
                    d,
                    0.0,
                    plan.plan.clone(),
                    script,
                );
                self.phase = Phase::Waiting;
                Status::Running
            }
            Phase::Waiting => {
                let [cx, cy] = plan.collision;
                if ego_within(ctx, cx, cy, SYNC_TIME_S, MIN_TRIGGER_DIST_M) {
                    if let Some(v) = self.vehicle.and_then(|id| ctx.world.vehicle_mut(id)) {
                        if let Some(s) = v.script.as_mut() {
                            s.hold = false;
                        }
                        // scenario_runner's ConstantVelocityAgent sets the speed outright.
                        v.speed_mps = ADVERSARY_SPEED_MPS;
                    }
                    self.phase = Phase::Crossing(ctx.time_s);
                }
                Status::Running
            }
            Phase::Crossing(t0) => {
                let gone = self
                    .vehicle
                    .is_none_or(|id| ctx.world.vehicle(id).is_none());
                if gone || ctx.time_s - t0 >= plan.drive_s {
                    if let Some(id) = self.vehicle.take() {
                        ctx.world.remove_actor(id);
                    }
                    self.phase = Phase::WaitEnd;
                }
                Status::Running
            }
            Phase::WaitEnd => {
                if ctx.route_index >= plan.junction.exit {
                    Status::Done
                } else {
                    Status::Running
                }
            }
        }
    }

    fn blocking(&self) -> bool {
        false
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if self.frozen {
            if let Some(p) = &self.plan {
                for &li in &p.lights {
                    ctx.world.signals_mut().unfreeze(li);
                }
            }
            self.frozen = false;
        }
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        match self.phase {
            Phase::Start | Phase::Waiting => "waiting",
            Phase::Crossing(_) => "crossing",
            Phase::WaitEnd => "ego in junction",
        }
    }
}
