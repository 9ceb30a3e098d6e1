//! A minimal route-following driver (pure pursuit + speed P-control) for benchmarks, soak
//! runs and examples that need a moving ego without a real agent.

use crate::agent::{Agent, Observation};
use crate::ego::{Control, EgoState, VehicleParams};
use crate::lanes::LaneGraph;
use crate::world::World;

/// Steering towards (tx, ty) with pure pursuit, throttle towards `target_mps`.
pub fn pursue(e: &EgoState, p: &VehicleParams, tx: f64, ty: f64, target_mps: f64) -> Control {
    let (s, c) = e.yaw_deg.to_radians().sin_cos();
    let (dx, dy) = (tx - e.x, ty - e.y);
    let (fx, fy) = (c * dx + s * dy, -s * dx + c * dy);
    let l2 = (fx * fx + fy * fy).max(1.0);
    let curvature = 2.0 * fy / l2;
    let delta = (curvature * p.wheelbase_m).atan().to_degrees();
    let steer = (delta / p.max_steer_deg).clamp(-1.0, 1.0);
    let err = target_mps - e.speed_mps;
    Control {
        throttle: (0.5 * err).clamp(0.0, 0.8),
        brake: (-0.5 * err).clamp(0.0, 1.0),
        steer,
        ..Control::default()
    }
}

/// Follows the ego's current lane (and the first successor at each lane end): a control for
/// the world alone, without a route.
pub fn lane_follow(world: &World, target_mps: f64) -> Control {
    let Some(lp) = world.ego_lane() else {
        return Control::brake(1.0);
    };
    let g: &LaneGraph = world.graph();
    let mut path = lp.path;
    let mut d = lp.d + 6.0 + 0.5 * world.ego().speed_mps;
    loop {
        let p = g.path(path);
        if d <= p.length || p.next.is_empty() {
            let (pt, _, _) = p.pose_at(d.min(p.length), lp.seg);
            return pursue(world.ego(), world.ego_params(), pt[0], pt[1], target_mps);
        }
        d -= p.length;
        path = p.next[0];
    }
}

/// Drives the route: pure pursuit on the route point 6 m ahead, 6 m/s, no hazard logic.
#[derive(Clone, Debug, Default)]
pub struct RouteFollowAgent;

impl Agent for RouteFollowAgent {
    fn name(&self) -> &str {
        "route-follow"
    }
    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let Some(p) = obs.route.get(6).or(obs.route.last()) else {
            return Control::brake(1.0);
        };
        let l = p.location();
        if obs.route.len() < 3 {
            return Control::brake(1.0);
        }
        pursue(obs.ego, obs.world.ego_params(), l.x, l.y, 6.0)
    }
}
