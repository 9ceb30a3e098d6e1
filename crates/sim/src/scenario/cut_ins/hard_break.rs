//! HardBreakRoute: the background vehicles in front of the ego brake to a standstill, stay
//! stopped for 10 s, then drive on (LB2.0's `StopFrontVehicles`, `Idle(10)`,
//! `StartFrontVehicles`, which the BackgroundActivity applies to its road vehicles ahead).

use super::common::route_paths;
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::traffic::VehicleScript;
use priboot_map::LaneType;
use std::collections::HashSet;

/// Seconds the front vehicles stay stopped.
pub const STOP_DURATION_S: f64 = 10.0;
/// How far ahead (straight line) a background vehicle counts as "in front", metres: about
/// the reach of the BackgroundActivity's road behaviour ahead of the ego.
pub const FRONT_RANGE_M: f64 = 80.0;

pub struct HardBreakRoute {
    stopped: Vec<u64>,
    started: bool,
    released: bool,
}

pub fn build() -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(HardBreakRoute {
        stopped: Vec::new(),
        started: false,
        released: false,
    }))
}

/// Lane paths of the road ahead of the ego: the route's lanes for `FRONT_RANGE_M` and their
/// same-direction neighbours.
fn front_paths(ctx: &ScenarioCtx<'_>) -> HashSet<u32> {
    let w = &*ctx.world;
    let (graph, map) = (w.graph(), w.map());
    let mut set: HashSet<u32> = route_paths(graph, ctx.route, ctx.route_index)
        .into_iter()
        .collect();
    let e = w.ego();
    for p in ctx.route.iter().skip(ctx.route_index).step_by(4) {
        let l = p.location();
        if (l.x - e.x).hypot(l.y - e.y) > FRONT_RANGE_M {
            break;
        }
        for step in [map.left_lane(&p.waypoint), map.right_lane(&p.waypoint)] {
            let mut cur = step;
            while let Some(wp) = cur {
                if wp.lane_type != LaneType::DRIVING
                    || wp.lane_id.signum() != p.waypoint.lane_id.signum()
                {
                    break;
                }
                if let Some(path) = graph.path_of_lane(wp.lane_index) {
                    set.insert(path);
                }
                cur = if wp.lane_id.abs() > p.waypoint.lane_id.abs() {
                    map.right_lane(&wp)
                } else {
                    map.left_lane(&wp)
                };
            }
        }
    }
    set
}

impl Scenario for HardBreakRoute {
    fn setup(&mut self, _ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if !self.started {
            self.started = true;
            let paths = front_paths(ctx);
            let e = *ctx.world.ego();
            let (s, c) = e.yaw_deg.to_radians().sin_cos();
            let picked: Vec<u64> = ctx
                .world
                .vehicles()
                .iter()
                .filter(|v| v.script.is_none() && paths.contains(&v.path))
                .filter(|v| {
                    let (dx, dy) = (v.pose[0] - e.x, v.pose[1] - e.y);
                    c * dx + s * dy > 0.0 && dx.hypot(dy) < FRONT_RANGE_M
                })
                .map(|v| v.id)
                .collect();
            for id in picked {
                let script = VehicleScript {
                    hold: true,
                    ..VehicleScript::new(ctx.id)
                };
                if ctx.world.script_vehicle(id, script) {
                    self.stopped.push(id);
                }
            }
        }
        if ctx.elapsed_s() >= STOP_DURATION_S {
            for &id in &self.stopped {
                let ours = ctx
                    .world
                    .vehicle(id)
                    .and_then(|v| v.script.as_ref())
                    .is_some_and(|s| s.owner == ctx.id);
                if ours {
                    ctx.world.release_vehicle(id);
                }
            }
            self.released = true;
            return Status::Done;
        }
        Status::Running
    }

    fn phase(&self) -> &str {
        match (self.started, self.released) {
            (false, _) => "waiting",
            (true, false) => "front vehicles stopped",
            (true, true) => "front vehicles released",
        }
    }
}

impl HardBreakRoute {
    /// Ids of the background vehicles this instance stopped.
    pub fn stopped(&self) -> &[u64] {
        &self.stopped
    }
}
