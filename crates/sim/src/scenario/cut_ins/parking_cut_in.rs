//! ParkingCutIn (`parking_cut_in.py`): two cars are parked at the edge of the side lane
//! (`direction`, default right): a blocker 28 m past the trigger and, 35 m past it, the car
//! that pulls out. When the ego is 2.35 s or 10 m from the spot beside it, that car leaves
//! the parking spot into the ego lane at 13 m/s; both are removed once it drove 30 m.

use super::common::{
    clear_background_on, extent_of, parked_pose, pick_car, route_paths, side_lane, CutInCar,
    LaneCursor,
};
use crate::scenario::support::{ahead, ego_within, param_side, trigger_waypoint, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use priboot_map::Waypoint;
use priboot_routes::ScenarioConfig;

pub const CUT_IN_DISTANCE_M: f64 = 35.0;
pub const BLOCKER_DISTANCE_M: f64 = 28.0;
pub const ADVERSARY_SPEED_MPS: f64 = 13.0;
pub const REACTION_TIME_S: f64 = 2.35;
pub const MIN_TRIGGER_DIST_M: f64 = 10.0;
pub const END_DISTANCE_M: f64 = 30.0;
/// Our estimate of how long a `BasicAgent` takes to steer out of the spot, seconds.
const CHANGE_TIME_S: f64 = 2.5;
/// A car pulling away from rest, m/s².
const ACCEL_MPS2: f64 = 4.0;

pub struct ParkingCutIn {
    side: Side,
    collision: Option<Waypoint>,
    blocker: Option<u64>,
    parked: Option<u64>,
    adversary: Option<CutInCar>,
    started: bool,
    cleared: bool,
}

pub fn build(cfg: &ScenarioConfig) -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(ParkingCutIn {
        side: param_side(cfg, Side::Right)?,
        collision: None,
        blocker: None,
        parked: None,
        adversary: None,
        started: false,
        cleared: false,
    }))
}

impl ParkingCutIn {
    /// (blocker, cut-in car) actor ids, once set up.
    pub fn actors(&self) -> Option<(u64, u64)> {
        Some((self.blocker?, self.parked?))
    }
}

impl Scenario for ParkingCutIn {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let map = ctx.world.map();
        let wp = trigger_waypoint(map, ctx.config)?;
        let side = self.side;
        let place = |d: f64, ctx: &mut ScenarioCtx<'_>| -> Result<(Waypoint, u64), ScenarioError> {
            let map = ctx.world.map();
            let at = ahead(map, &wp, d).ok_or_else(|| {
                ScenarioError::setup(ctx.config, format!("no lane {d} m past the trigger"))
            })?;
            let spot = side_lane(map, &at, side)
                .ok_or_else(|| ScenarioError::setup(ctx.config, "no side lane to park in"))?;
            let car = pick_car(ctx.rng);
            let ext = extent_of(car);
            let pose = parked_pose(&spot, side, ext[1]);
            ctx.world.clear_background_near(pose[0], pose[1], 6.0);
            Ok((at, ctx.world.spawn_scripted(ctx.id, car, ext, pose, true)))
        };
        let (_, blocker) = place(BLOCKER_DISTANCE_M, ctx)?;
        self.blocker = Some(blocker);
        let (at, parked) = place(CUT_IN_DISTANCE_M, ctx)?;
        self.parked = Some(parked);
        self.collision = Some(at);
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let (Some(collision), Some(parked)) = (self.collision, self.parked) else {
            return Status::Done;
        };
        if !self.cleared {
            // LeaveSpaceInFront(cut_in_distance + 10) at the start of the behaviour.
            self.cleared = true;
            let ego_lane = route_paths(ctx.world.graph(), ctx.route, ctx.route_index);
            clear_background_on(ctx.world, &ego_lane, 0.0, CUT_IN_DISTANCE_M + 10.0);
        }
        if !self.started {
            let l = collision.location();
            if !ego_within(ctx, l.x, l.y, REACTION_TIME_S, MIN_TRIGGER_DIST_M) {
                return Status::Running;
            }
            self.started = true;
            let prefer = route_paths(ctx.world.graph(), ctx.route, ctx.route_index);
            self.adversary = LaneCursor::at_waypoint(ctx.world.graph(), &collision, prefer)
                .and_then(|c| {
                    CutInCar::new(
                        ctx.world,
                        parked,
                        c,
                        CHANGE_TIME_S,
                        ADVERSARY_SPEED_MPS,
                        ACCEL_MPS2,
                    )
                });
        }
        let Some(car) = self.adversary.as_mut() else {
            return Status::Done;
        };
        if !car.step(ctx.world) || car.driven_m >= END_DISTANCE_M {
            return Status::Done;
        }
        Status::Running
    }

    fn phase(&self) -> &str {
        match &self.adversary {
            None => "parked",
            Some(c) if !c.merged() => "pulling out",
            Some(_) => "driving off",
        }
    }
}
