//! `PedestrianCrossing`: three walkers cross the road at the crosswalk in front of the next
//! junction, as scenario_runner's `pedestrian_crossing.py` (leaderboard-2.0).
//!
//! The collision point is the last lane point before the junction ahead of the trigger; the
//! walkers stand on the sidewalk to its right, at fixed offsets (forward, right) of
//! (0.4, 1.5), (1.0, 2.5), (1.6, 0.5) m, facing across the road. When the ego would reach the
//! collision point within 3.5 s or is within 12 m of it, each walker waits its own idle
//! time U(0, 1.5) s and walks 2.3 × its distance to the collision point at U(1.3, 2.0) m/s;
//! then it is removed. The scenario ends when all have crossed and the ego has driven 40 m
//! since they started. Not blocking. At the trigger, background traffic on the route up to
//! the crosswalk is removed (`HandleJunctionScenario` with `clear_ego_entry`).

use super::mover::Crossing;
use super::sides::{pick_walker, towards_sidewalk, WALKER};
use crate::scenario::junctions::geometry::{clear_route_ahead, route_distance};
use crate::scenario::support::{ego_within, nearest_route_index, trigger_waypoint, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use priboot_map::LaneType;
use rand::Rng;

const REACTION_S: f64 = 3.5;
const MIN_TRIGGER_DIST_M: f64 = 12.0;
const END_DISTANCE_M: f64 = 40.0;
/// (forward, right) offsets of the three walkers from the sidewalk point, metres.
const OFFSETS: [(f64, f64); 3] = [(0.4, 1.5), (1.0, 2.5), (1.6, 0.5)];
/// Steps (1 m) searched for the junction ahead of the trigger.
const MAX_STEPS: usize = 500;

#[derive(Clone, Debug)]
struct Walker {
    pose: [f64; 4],
    speed_mps: f64,
    delay_s: f64,
    walk_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Waiting,
    /// Walking since this route index.
    Crossing(usize),
}

#[derive(Default)]
pub struct PedestrianCrossing {
    walkers: Vec<Walker>,
    collision: [f64; 2],
    crossings: Vec<Crossing>,
    spawned: Vec<u64>,
    phase: Option<Phase>,
}

impl PedestrianCrossing {
    pub fn new() -> PedestrianCrossing {
        PedestrianCrossing::default()
    }

    fn collision_loc(&self) -> priboot_map::Location {
        priboot_map::Location::new(self.collision[0], self.collision[1], 0.0)
    }
}

impl Scenario for PedestrianCrossing {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config;
        let map = ctx.world.map();
        let mut wp = trigger_waypoint(map, cfg)?;
        let mut found = false;
        for _ in 0..MAX_STEPS {
            let Some(n) = map.next(&wp, 1.0).into_iter().next() else {
                break;
            };
            if n.is_junction {
                found = true;
                break;
            }
            wp = n;
        }
        if !found {
            return Err(ScenarioError::setup(
                cfg,
                "no junction ahead of the trigger",
            ));
        }
        let start = towards_sidewalk(map, &wp, Side::Right);
        if start.lane_type != LaneType::SIDEWALK {
            return Err(ScenarioError::setup(
                cfg,
                "no sidewalk right of the crossing",
            ));
        }
        let c = wp.location();
        self.collision = [c.x, c.y];
        let t = start.transform;
        let yaw = t.rotation.yaw;
        let (s, co) = yaw.to_radians().sin_cos();
        for &(fwd, right) in &OFFSETS {
            // Right of travel in CARLA's frame is (-sin, cos).
            let x = t.location.x + fwd * co - right * s;
            let y = t.location.y + fwd * s + right * co;
            let dist = (x - c.x).hypot(y - c.y);
            self.walkers.push(Walker {
                pose: [x, y, t.location.z, yaw + 270.0],
                delay_s: ctx.rng.gen_range(0.0..1.5),
                speed_mps: ctx.rng.gen_range(1.3..2.0),
                walk_m: 2.3 * dist,
            });
        }
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let phase = match self.phase {
            None => {
                // HandleJunctionScenario(clear_ego_entry): the ego's way to the crosswalk.
                let to = nearest_route_index(ctx.route, &self.collision_loc());
                let m = route_distance(ctx.route, ctx.route_index, to);
                clear_route_ahead(ctx.world, ctx.route, ctx.route_index, m);
                for w in &self.walkers {
                    let id = ctx.world.spawn_scripted(
                        ctx.id,
                        pick_walker(ctx.rng),
                        WALKER,
                        w.pose,
                        true,
                    );
                    self.spawned.push(id);
                }
                self.phase = Some(Phase::Waiting);
                Phase::Waiting
            }
            Some(p) => p,
        };
        match phase {
            Phase::Waiting => {
                let [cx, cy] = self.collision;
                if ego_within(ctx, cx, cy, REACTION_S, MIN_TRIGGER_DIST_M) {
                    self.crossings = self
                        .walkers
                        .iter()
                        .zip(&self.spawned)
                        .map(|(w, &id)| {
                            Crossing::new(id, w.pose[3], w.speed_mps, w.walk_m)
                                .with_delay(w.delay_s)
                        })
                        .collect();
                    self.phase = Some(Phase::Crossing(ctx.route_index));
                    return self.tick(ctx);
                }
                Status::Running
            }
            Phase::Crossing(from) => {
                for c in &mut self.crossings {
                    if !c.is_finished() && c.step(ctx.world) {
                        ctx.world.remove_actor(c.id);
                    }
                }
                let all = self.crossings.iter().all(Crossing::is_finished);
                if all && route_distance(ctx.route, from, ctx.route_index) >= END_DISTANCE_M {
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

    fn phase(&self) -> &str {
        match self.phase {
            None | Some(Phase::Waiting) => "waiting",
            Some(Phase::Crossing(_)) => "crossing",
        }
    }
}
