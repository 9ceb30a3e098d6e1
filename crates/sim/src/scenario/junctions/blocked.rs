//! `BlockedIntersection`: after turning at the junction, the ego finds the exit blocked by a
//! stopped car (scenario_runner's `blocked_intersection.py`, leaderboard-2.0).
//!
//! The car stands 5 m past the first route point out of the junction, in the route's lane,
//! from the trigger on (brake lights on, a solid obstacle traffic queues behind). Once the
//! ego is within 13 m of it, it stays 10 s more and is then removed, which ends the
//! scenario. Blocking: the ScenarioTimeout (240 s) runs meanwhile. At the trigger the
//! background vehicles inside the junction are removed (`HandleJunctionScenario` with
//! `clear_junction`; its stopping of the other entries is not reproduced).

use super::geometry::{junction_area, route_junction};
use crate::scenario::crossings::sides::pick_car;
use crate::scenario::support::{ahead, ego_distance, offset_pose};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};

/// Distance of the blocker past the junction exit, m.
const BLOCKER_DISTANCE_M: f64 = 5.0;
/// Ego distance to the blocker that starts the countdown, m.
const TRIGGER_DISTANCE_M: f64 = 13.0;
/// Seconds the blocker stays after that.
const STOP_TIME_S: f64 = 10.0;

#[derive(Default)]
pub struct BlockedIntersection {
    pose: [f64; 4],
    /// Centre and radius of the junction area cleared at the trigger.
    area: ([f64; 2], f64),
    blocker: Option<u64>,
    /// Game time the ego came within 13 m.
    close_since: Option<f64>,
}

impl BlockedIntersection {
    pub fn new() -> BlockedIntersection {
        BlockedIntersection::default()
    }
}

impl Scenario for BlockedIntersection {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let j = route_junction(ctx.route, ctx.trigger_index)
            .ok_or_else(|| ScenarioError::setup(ctx.config, "no junction on the route ahead"))?;
        let exit = ctx.route[j.exit].waypoint;
        let wp = ahead(ctx.world.map(), &exit, BLOCKER_DISTANCE_M)
            .ok_or_else(|| ScenarioError::setup(ctx.config, "no lane past the junction exit"))?;
        self.pose = offset_pose(&wp, 0.0);
        self.area = junction_area(ctx.route, &j);
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let Some(id) = self.blocker else {
            let (model, ext) = pick_car(ctx.rng);
            let ([jx, jy], r) = self.area;
            ctx.world.clear_background_near(jx, jy, r);
            ctx.world
                .clear_background_near(self.pose[0], self.pose[1], 2.0 * ext[0]);
            self.blocker = Some(
                ctx.world
                    .spawn_scripted(ctx.id, model, ext, self.pose, true),
            );
            return Status::Running;
        };
        match self.close_since {
            None => {
                if ego_distance(ctx, self.pose[0], self.pose[1]) < TRIGGER_DISTANCE_M {
                    self.close_since = Some(ctx.time_s);
                }
                Status::Running
            }
            Some(t0) if ctx.time_s - t0 >= STOP_TIME_S => {
                ctx.world.remove_actor(id);
                Status::Done
            }
            Some(_) => Status::Running,
        }
    }

    fn blocking(&self) -> bool {
        true
    }

    fn phase(&self) -> &str {
        match self.close_since {
            None => "blocking",
            Some(_) => "ego close",
        }
    }
}
