//! After the ego turns at a junction, someone crosses the road it turned into:
//! `VehicleTurningRoute` (a cyclist, `vehicle.diamondback.century`) and
//! `VehicleTurningRoutePedestrian` (a walker), as scenario_runner's
//! `object_crash_intersection.py` (leaderboard-2.0).
//!
//! - Cyclist: the collision point is 11 m past the first route point out of the junction;
//!   the cyclist waits on the sidewalk to its right (1.5 m further out where there is no
//!   sidewalk), facing across, and when the ego would reach the collision point within
//!   1.8 s or is within 6 m, rides at 1.8 m/s for twice its distance to that point.
//! - Walker: the collision point is 0.5 m past the exit; the walker starts on the exit
//!   road's right sidewalk after a left turn and on the far (left) one after a right turn,
//!   facing across; triggered at 2.2 s or 6 m, it walks the sidewalk-to-sidewalk distance
//!   at 1.8 m/s.
//!
//! Then the actor is removed, and the scenario ends once the ego has driven 40 m more.
//! Not blocking.

use super::geometry::route_junction;
use crate::scenario::crossings::sequence::{CrossingPlan, CrossingSequence};
use crate::scenario::crossings::sides::{
    is_opposite, pick_walker, towards_sidewalk, DIAMONDBACK, DIAMONDBACK_EXTENT, WALKER,
};
use crate::scenario::support::{ahead, offset_pose, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use priboot_map::{LaneType, Waypoint};

const SPEED_MPS: f64 = 1.8;
/// Cyclist: collision point this far past the junction exit, m.
const CYCLIST_START_M: f64 = 11.0;
const CYCLIST_REACTION_S: f64 = 1.8;
/// Walker: collision point past the exit (some exit points are still in the junction), m.
const WALKER_START_M: f64 = 0.5;
const WALKER_REACTION_S: f64 = 2.2;

#[derive(Clone, Debug)]
struct Layout {
    pose: [f64; 4],
    plan: CrossingPlan,
}

pub struct VehicleTurning {
    pedestrian: bool,
    layout: Option<Layout>,
    actor: Option<u64>,
    sequence: CrossingSequence,
}

impl VehicleTurning {
    pub fn cyclist() -> VehicleTurning {
        VehicleTurning::new(false)
    }
    pub fn pedestrian() -> VehicleTurning {
        VehicleTurning::new(true)
    }
    fn new(pedestrian: bool) -> VehicleTurning {
        VehicleTurning {
            pedestrian,
            layout: None,
            actor: None,
            sequence: CrossingSequence::default(),
        }
    }

    /// The actor standing at `pose` (facing its crossing), to go `walk_m` across `collision`.
    fn layout_at(&self, pose: [f64; 4], collision: [f64; 2], walk_m: f64) -> Layout {
        let reaction_s = if self.pedestrian {
            WALKER_REACTION_S
        } else {
            CYCLIST_REACTION_S
        };
        Layout {
            pose,
            plan: CrossingPlan {
                collision,
                reaction_s,
                heading_deg: pose[3],
                speed_mps: SPEED_MPS,
                walk_m,
            },
        }
    }
}

/// Where an actor on (or beside, `k` m further out than) side lane `wp` stands, facing
/// `yaw_offset` from that lane's heading.
fn sidewalk_pose(wp: &Waypoint, k: f64, yaw_offset: f64) -> [f64; 4] {
    let mut p = if wp.lane_type == LaneType::SIDEWALK {
        offset_pose(wp, 0.0)
    } else {
        offset_pose(wp, k)
    };
    p[3] = wp.transform.rotation.yaw + yaw_offset;
    p
}

fn dist2(a: [f64; 4], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl Scenario for VehicleTurning {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config;
        let j = route_junction(ctx.route, ctx.trigger_index)
            .ok_or_else(|| ScenarioError::setup(cfg, "no junction on the route ahead"))?;
        let exit = ctx.route[j.exit].waypoint;
        let map = ctx.world.map();
        let start = if self.pedestrian {
            WALKER_START_M
        } else {
            CYCLIST_START_M
        };
        let cwp = ahead(map, &exit, start)
            .ok_or_else(|| ScenarioError::setup(cfg, "no lane past the junction exit"))?;
        let c = cwp.location();
        let collision = [c.x, c.y];
        let right = towards_sidewalk(map, &cwp, Side::Right);
        let layout = if !self.pedestrian {
            let pose = sidewalk_pose(&right, 1.5, 270.0);
            let walk = 2.0 * dist2(pose, collision);
            let id = ctx
                .world
                .spawn_scripted(ctx.id, DIAMONDBACK, DIAMONDBACK_EXTENT, pose, true);
            self.actor = Some(id);
            self.layout_at(pose, collision, walk)
        } else {
            let left = towards_sidewalk(map, &cwp, Side::Left);
            // A far sidewalk on the other carriageway faces the other way: +270° from its
            // heading points back across the road; one on a one-way road needs +90°.
            let left_offset = if is_opposite(&cwp, &left) {
                270.0
            } else {
                90.0
            };
            let rp = sidewalk_pose(&right, 1.5, 270.0);
            let lp = sidewalk_pose(&left, 1.5, left_offset);
            let walk = (rp[0] - lp[0]).hypot(rp[1] - lp[1]);
            // Entry × exit heading (z of the cross product, CARLA frame): > 0 for a right
            // turn, where the walker comes from the far side.
            let entry = ctx.route[j.entry.saturating_sub(1)]
                .waypoint
                .transform
                .rotation
                .yaw;
            let exit_yaw = exit.transform.rotation.yaw;
            let (s1, c1) = entry.to_radians().sin_cos();
            let (s2, c2) = exit_yaw.to_radians().sin_cos();
            let cross = c1 * s2 - s1 * c2;
            let pose = if cross < 0.0 { rp } else { lp };
            self.layout_at(pose, collision, walk)
        };
        self.layout = Some(layout);
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let Some(layout) = self.layout.clone() else {
            return Status::Done;
        };
        if self.actor.is_none() {
            let id =
                ctx.world
                    .spawn_scripted(ctx.id, pick_walker(ctx.rng), WALKER, layout.pose, true);
            self.actor = Some(id);
        }
        self.sequence.tick(ctx, &layout.plan, self.actor, None)
    }

    fn blocking(&self) -> bool {
        false
    }

    fn phase(&self) -> &str {
        self.sequence.phase()
    }
}
