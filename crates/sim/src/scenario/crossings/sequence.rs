//! What a one-actor crossing does once its actor stands, shared by `DynamicObjectCrossing`,
//! `ParkingCrossingPedestrian` ([`super::side`]) and `VehicleTurningRoute(Pedestrian)`
//! (`junctions::turning`), as scenario_runner's `object_crash_vehicle.py` and
//! `object_crash_intersection.py` (leaderboard-2.0) build the same tree: wait until the ego
//! would reach the collision point within the reaction time or is within 6 m of it, cross,
//! remove the actors, and end once the ego has driven 40 m more.

use super::mover::Crossing;
use crate::scenario::junctions::geometry::route_distance;
use crate::scenario::support::ego_within;
use crate::scenario::{ScenarioCtx, Status};

/// Distance to the collision point that starts the crossing regardless of speed, m.
const MIN_TRIGGER_DIST_M: f64 = 6.0;
/// The ego drives this far after the crossing before the scenario ends, m.
const END_DISTANCE_M: f64 = 40.0;

/// Where, when and how the actor crosses (fixed at setup).
#[derive(Clone, Copy, Debug)]
pub struct CrossingPlan {
    /// The driving-lane point the actor crosses, (x, y).
    pub collision: [f64; 2],
    /// The ego's time to the collision point that starts the actor, s.
    pub reaction_s: f64,
    /// Direction of the crossing, degrees (CARLA frame).
    pub heading_deg: f64,
    pub speed_mps: f64,
    /// Distance the actor goes, m.
    pub walk_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Waiting,
    Crossing,
    /// Actors gone; the ego drives on from this route index.
    Leaving(usize),
}

/// The wait → cross → leave sequence of one crossing.
#[derive(Clone, Debug)]
pub struct CrossingSequence {
    phase: Phase,
    crossing: Option<Crossing>,
}

impl Default for CrossingSequence {
    fn default() -> Self {
        CrossingSequence {
            phase: Phase::Waiting,
            crossing: None,
        }
    }
}

impl CrossingSequence {
    /// One tick. `crosser` is the actor that crosses; when the crossing is over it and then
    /// `blocker` (what hid it, if anything) are removed. A missing crosser ends the crossing
    /// at once.
    pub fn tick(
        &mut self,
        ctx: &mut ScenarioCtx<'_>,
        plan: &CrossingPlan,
        crosser: Option<u64>,
        blocker: Option<u64>,
    ) -> Status {
        match self.phase {
            Phase::Waiting => {
                let [cx, cy] = plan.collision;
                if ego_within(ctx, cx, cy, plan.reaction_s, MIN_TRIGGER_DIST_M) {
                    self.crossing = crosser
                        .map(|id| Crossing::new(id, plan.heading_deg, plan.speed_mps, plan.walk_m));
                    self.phase = Phase::Crossing;
                    // The actor takes its first step in the tick that starts it.
                    return self.tick(ctx, plan, crosser, blocker);
                }
                Status::Running
            }
            Phase::Crossing => {
                if self.crossing.as_mut().is_none_or(|c| c.step(ctx.world)) {
                    for id in [crosser, blocker].into_iter().flatten() {
                        ctx.world.remove_actor(id);
                    }
                    self.phase = Phase::Leaving(ctx.route_index);
                }
                Status::Running
            }
            Phase::Leaving(from) => {
                if route_distance(ctx.route, from, ctx.route_index) >= END_DISTANCE_M {
                    Status::Done
                } else {
                    Status::Running
                }
            }
        }
    }

    /// The phase's name, as `Scenario::phase` reports it.
    pub fn phase(&self) -> &'static str {
        match self.phase {
            Phase::Waiting => "waiting",
            Phase::Crossing => "crossing",
            Phase::Leaving(_) => "leaving",
        }
    }
}
