//! StaticCutIn (`cut_in_with_static_vehicle.py`): a queue of stopped cars stands in the
//! lane beside the ego's, `distance` past the trigger — 2 behind the cut-in car and 3 in
//! front of it, 11 m apart. When the ego is 2.7 s or 15 m from the cut-in car's spot, that
//! car pulls out of the queue into the ego lane (lateral move over 3 s, `CutIn`'s
//! change_time) and drives on at 60 km/h for 70 m (its `BasicAgent` plan).
//! The queue appears at the trigger (scenario_runner keeps it under the map until then).

use super::common::{
    clear_background_on, extent_of, lane_paths_around, pick_car, route_paths, side_lane, CutInCar,
    LaneCursor,
};
use crate::scenario::support::{ahead, ego_within, param_f64, param_side, trigger_waypoint, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use priboot_map::Waypoint;
use priboot_routes::ScenarioConfig;

pub const BACK_VEHICLES: usize = 2;
pub const FRONT_VEHICLES: usize = 3;
pub const VEHICLE_GAP_M: f64 = 11.0;
pub const SPEED_MPS: f64 = 60.0 / 3.6;
pub const REACTION_TIME_S: f64 = 2.7;
pub const MIN_TRIGGER_DIST_M: f64 = 15.0;
pub const ADVERSARY_END_DISTANCE_M: f64 = 70.0;
pub const CHANGE_TIME_S: f64 = 3.0;
/// "Timeout in case a collision happened" (`Idle(30)`).
pub const CUT_IN_TIMEOUT_S: f64 = 30.0;
/// The adversary's engine is started beforehand so it moves at once: hard acceleration.
const ACCEL_MPS2: f64 = 5.0;

pub struct StaticCutIn {
    distance_m: f64,
    side: Side,
    /// The ego-lane waypoint level with the cut-in car (scenario_runner's collision wp).
    collision: Option<Waypoint>,
    /// (type id, pose) of the queue; the adversary is `queue[BACK_VEHICLES]`.
    queue: Vec<(&'static str, [f64; 4])>,
    /// The side-lane waypoints of the queue.
    side_wps: Vec<Waypoint>,
    ids: Vec<u64>,
    adversary: Option<CutInCar>,
    cut_in_started_s: Option<f64>,
    placed: bool,
}

pub fn build(cfg: &ScenarioConfig) -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(StaticCutIn {
        distance_m: param_f64(cfg, "distance", 100.0)?,
        side: param_side(cfg, Side::Right)?,
        collision: None,
        queue: Vec::new(),
        side_wps: Vec::new(),
        ids: Vec::new(),
        adversary: None,
        cut_in_started_s: None,
        placed: false,
    }))
}

impl StaticCutIn {
    /// The queue's actor ids (index [`BACK_VEHICLES`] is the cut-in car), once placed.
    pub fn actors(&self) -> &[u64] {
        &self.ids
    }
}

impl Scenario for StaticCutIn {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let map = ctx.world.map();
        let wp = trigger_waypoint(map, ctx.config)?;
        let mut at = ahead(map, &wp, self.distance_m).ok_or_else(|| {
            ScenarioError::setup(ctx.config, "no lane at `distance` past the trigger")
        })?;
        let n = BACK_VEHICLES + 1 + FRONT_VEHICLES;
        for i in 0..n {
            let side = side_lane(map, &at, self.side).ok_or_else(|| {
                ScenarioError::setup(ctx.config, "no lane beside the ego lane for the queue")
            })?;
            if i == BACK_VEHICLES {
                self.collision = Some(at);
            }
            self.side_wps.push(side);
            let t = side.transform;
            let car = pick_car(ctx.rng);
            self.queue.push((
                car,
                [t.location.x, t.location.y, t.location.z, t.rotation.yaw],
            ));
            if i + 1 < n {
                at = ahead(map, &at, VEHICLE_GAP_M).ok_or_else(|| {
                    ScenarioError::setup(ctx.config, "the lane ends inside the queue")
                })?;
            }
        }
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if !self.placed {
            self.placed = true;
            let g = ctx.world.graph();
            let total =
                self.distance_m + VEHICLE_GAP_M * (BACK_VEHICLES + FRONT_VEHICLES + 1) as f64;
            let ego_lane = route_paths(g, ctx.route, ctx.route_index);
            let side: Vec<u32> = self
                .side_wps
                .iter()
                .flat_map(|w| lane_paths_around(g, w, 2.0 * VEHICLE_GAP_M))
                .collect();
            clear_background_on(ctx.world, &ego_lane, 0.0, total);
            clear_background_on(ctx.world, &side, -60.0, total + 30.0);
            for &(car, pose) in &self.queue {
                ctx.world.clear_background_near(pose[0], pose[1], 6.0);
                let id = ctx
                    .world
                    .spawn_scripted(ctx.id, car, extent_of(car), pose, true);
                self.ids.push(id);
            }
        }
        let Some(collision) = self.collision else {
            return Status::Done;
        };
        if self.cut_in_started_s.is_none() {
            let l = collision.location();
            if !ego_within(ctx, l.x, l.y, REACTION_TIME_S, MIN_TRIGGER_DIST_M) {
                return Status::Running;
            }
            let prefer = route_paths(ctx.world.graph(), ctx.route, ctx.route_index);
            let cursor = LaneCursor::at_waypoint(ctx.world.graph(), &collision, prefer);
            self.adversary = cursor.and_then(|c| {
                CutInCar::new(
                    ctx.world,
                    self.ids[BACK_VEHICLES],
                    c,
                    CHANGE_TIME_S,
                    SPEED_MPS,
                    ACCEL_MPS2,
                )
            });
            self.cut_in_started_s = Some(ctx.time_s);
        }
        let Some(car) = self.adversary.as_mut() else {
            return Status::Done;
        };
        let alive = car.step(ctx.world);
        let timed_out =
            ctx.time_s - self.cut_in_started_s.unwrap_or(ctx.time_s) >= CUT_IN_TIMEOUT_S;
        if !alive || timed_out || car.driven_m >= ADVERSARY_END_DISTANCE_M {
            return Status::Done;
        }
        Status::Running
    }

    fn phase(&self) -> &str {
        match (&self.adversary, self.cut_in_started_s) {
            (_, None) => "queue waiting",
            (Some(c), Some(_)) if !c.merged() => "cutting in",
            _ => "driving off",
        }
    }
}
