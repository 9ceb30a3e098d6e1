//! VehicleOpensDoorTwoWays: a car parked beside the ego lane opens its door into the lane
//! when the ego is 3 s or 10 m from it; the ego must go around through the opposite lane.
//!
//! The door is modelled as the parked car's box growing towards the ego lane: over
//! [`DOOR_OPEN_S`] its half width grows by half of [`DOOR_REACH_M`] and its centre moves by
//! the same amount towards the door side, so the box's inner edge ends [`DOOR_REACH_M`]
//! further into the road (a ~1.1 m front door opened ~55°). The whole length of the box
//! grows, not only the door's metre: the box stays one oriented rectangle.

use super::super::support::{
    param_f64, param_interval, param_non_negative, param_side, trigger_waypoint, Side,
};
use super::super::{Scenario, ScenarioCtx, ScenarioError, Status};
use super::common::{move_forward, next_or_err, random_car, vehicle_extent};
use super::phases::{self, opposite_lane, Behaviour, OppositeFlowSpec};
use priboot_map::Waypoint;
use priboot_routes::ScenarioConfig;

/// How far the open door reaches out of the car's side, metres.
pub const DOOR_REACH_M: f64 = 0.9;
/// How long the door takes to open, seconds.
pub const DOOR_OPEN_S: f64 = 1.0;
/// `_reaction_time` and `_min_trigger_dist` of the door trigger.
const REACTION_S: f64 = 3.0;
const MIN_TRIGGER_M: f64 = 10.0;
const END_DISTANCE_M: f64 = 50.0;

#[derive(Clone, Debug)]
pub struct Params {
    pub distance_m: f64,
    pub side: Side,
    pub speed_kmh: f64,
    pub frequency_m: (f64, f64),
}

impl Params {
    pub fn from_config(cfg: &ScenarioConfig) -> Result<Params, ScenarioError> {
        Ok(Params {
            distance_m: param_non_negative(cfg, "distance", 50.0)?,
            side: param_side(cfg, Side::Right)?,
            speed_kmh: param_f64(cfg, "speed", 60.0)?,
            frequency_m: param_interval(cfg, "frequency", (20.0, 100.0))?,
        })
    }
}

/// Where the parked car stands for this instance: the lane beside the waypoint `distance`
/// ahead of the trigger, on `direction`'s side (`None` without such a lane).
pub fn parked_waypoint(
    map: &priboot_map::Map,
    cfg: &ScenarioConfig,
) -> Option<(Waypoint, Waypoint)> {
    let p = Params::from_config(cfg).ok()?;
    let start = trigger_waypoint(map, cfg).ok()?;
    let front = super::super::support::ahead(map, &start, p.distance_m)?;
    let parked = match p.side {
        Side::Left => map.left_lane(&front),
        Side::Right => map.right_lane(&front),
    }?;
    Some((front, parked))
}

pub struct VehicleOpensDoor {
    p: Params,
    car: Option<u64>,
    /// Unopened pose and extent of the car.
    closed: ([f64; 4], [f64; 3]),
    /// Unit vector (x, y) from the car towards the door side.
    door_dir: [f64; 2],
    front: Option<Waypoint>,
    end: priboot_map::Transform,
    opened_at: Option<f64>,
    behaviour: Option<Behaviour>,
    /// `LeaveSpaceInFront` done.
    space_left: bool,
}

impl VehicleOpensDoor {
    pub fn new(p: Params) -> VehicleOpensDoor {
        VehicleOpensDoor {
            p,
            car: None,
            closed: ([0.0; 4], [0.0; 3]),
            door_dir: [0.0; 2],
            front: None,
            end: priboot_map::Transform::default(),
            opened_at: None,
            behaviour: None,
            space_left: false,
        }
    }

    /// How far the door is open, 0..1.
    fn door_fraction(&self, now_s: f64) -> f64 {
        self.opened_at
            .map_or(0.0, |t0| ((now_s - t0) / DOOR_OPEN_S).clamp(0.0, 1.0))
    }
}

impl Scenario for VehicleOpensDoor {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config.clone();
        let start = trigger_waypoint(ctx.world.map(), &cfg)?;
        let front = next_or_err(
            ctx.world.map(),
            &cfg,
            &start,
            self.p.distance_m,
            "the parked car",
        )?;
        let (_, parked) = parked_waypoint(ctx.world.map(), &cfg)
            .ok_or_else(|| ScenarioError::setup(&cfg, "no side lane for the parked car"))?;
        let type_id = random_car(ctx.rng);
        let ext = vehicle_extent(type_id);
        // `_get_displaced_location`: towards the ego lane by (lane width − half width) / 4.
        let shift = (parked.lane_width - ext[1]) / 4.0;
        // Towards the ego lane, in the ego lane's frame: left for a car on the right.
        let towards = -self.p.side.sign();
        let yaw = front.transform.rotation.yaw;
        let (s, c) = yaw.to_radians().sin_cos();
        let dir = [-s * towards, c * towards];
        let l = parked.location();
        // Heading as its own lane (`parked_wp.transform`).
        let pose = [
            l.x + dir[0] * shift,
            l.y + dir[1] * shift,
            l.z,
            parked.transform.rotation.yaw,
        ];
        ctx.world.clear_background_near(pose[0], pose[1], 8.0);
        let id = ctx.world.spawn_scripted(ctx.id, type_id, ext, pose, true);
        self.car = Some(id);
        self.closed = (pose, ext);
        self.door_dir = dir;
        self.front = Some(front);
        let end = move_forward(ctx.world.map(), &front, END_DISTANCE_M);
        self.end = end.transform;
        let lane = opposite_lane(ctx, &cfg, &front)?;
        let flow = OppositeFlowSpec::beside(lane, self.p.frequency_m);
        // The opposite flow starts 5 s after the door opens: "near" is measured from the
        // door trigger, so the behaviour's approach test is satisfied at once.
        self.behaviour = Some(Behaviour::new(&front, f64::INFINITY, &end, Some(flow)));
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if !self.space_left {
            self.space_left = true;
            super::common::leave_space_in_front(ctx, self.p.distance_m + 20.0);
        }
        let Some(front) = self.front else {
            return Status::Done;
        };
        if self.opened_at.is_none() {
            let l = front.location();
            let reach = super::super::support::ego_within(ctx, l.x, l.y, REACTION_S, MIN_TRIGGER_M);
            if reach {
                self.opened_at = Some(ctx.time_s);
            }
            // The rest of the behaviour waits for the door.
            if self.opened_at.is_none() {
                if super::common::ego_in_front_of(ctx, &self.end) {
                    return Status::Done;
                }
                return Status::Running;
            }
        }
        let f = self.door_fraction(ctx.time_s);
        if let Some(id) = self.car {
            let (pose, ext) = self.closed;
            let grow = 0.5 * DOOR_REACH_M * f;
            if let Some(a) = ctx.world.scripted_mut(id) {
                a.pose = [
                    pose[0] + self.door_dir[0] * grow,
                    pose[1] + self.door_dir[1] * grow,
                    pose[2],
                    pose[3],
                ];
                a.extent = [ext[0], ext[1] + grow, ext[2]];
            }
        }
        phases::tick(self.behaviour.as_mut(), ctx)
    }

    fn blocking(&self) -> bool {
        true
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        phases::cleanup(self.behaviour.as_ref(), ctx);
    }

    fn phase(&self) -> &str {
        match (&self.behaviour, self.opened_at) {
            (_, None) => "door closed",
            (Some(b), Some(_)) => match b.phase() {
                "approach" | "waiting" => "door open",
                other => other,
            },
            (None, Some(_)) => "door open",
        }
    }
}
