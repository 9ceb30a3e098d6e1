//! The agent interface: what an agent sees each tick and what it returns.
//!
//! The observation follows the Leaderboard agent wrapper as PRIBOOT uses it (facts §3):
//! the global route truncated as the ego passes it (window 5), the target point 30 route
//! points ahead in the ego frame, the command of the route head, the speed limit, the block
//! time, plus privileged access to the world (the snapshot, and the world itself).

use crate::ego::{Control, EgoState};
use crate::world::World;
use priboot_bev::RgbImage;
use priboot_routes::{RoadOption, RoutePoint};
use priboot_snapshot::WorldSnapshot;

/// Route points dropped at most per tick when truncating (`_truncate_global_route_till_target`).
pub const TRUNCATE_WINDOW: usize = 5;
/// The target point is this route index ahead (≈ 30 m at 1 m spacing).
pub const TARGET_INDEX: usize = 30;
/// Below this speed (m/s) the ego counts as stopped for the block time.
pub const BLOCK_SPEED_MPS: f64 = 0.1;

/// Everything an agent gets at one tick.
pub struct Observation<'a> {
    /// Privileged read-only world (actors, lights, map, lane graph).
    pub world: &'a World,
    /// The world snapshot (BEV input), with `route` = the remaining route locations.
    pub snapshot: &'a WorldSnapshot,
    pub ego: &'a EgoState,
    /// The global route from the current head on (truncated as the ego advances).
    pub route: &'a [RoutePoint],
    /// RoadOption of the route head (VOID read as LANEFOLLOW).
    pub command: RoadOption,
    /// Route point `TARGET_INDEX` ahead (or the last), ego frame: x forward, y right, metres.
    pub target_point: [f64; 2],
    /// The ego's lane speed limit, km/h.
    pub speed_limit_kmh: f64,
    /// Seconds the ego has been stopped (speed < 0.1 m/s), as of the previous tick.
    pub block_time_s: f64,
    /// Speed from the finite difference of the last two ego positions (xy), m/s.
    pub speed_mps: f64,
    /// Game time, seconds.
    pub time_s: f64,
    /// The BEV image, when the agent asked for it (1000×800, or 224×224 with
    /// `wants_network_bev`); none with [`BevView::NetworkMasks`].
    pub bev: Option<&'a RgbImage>,
    /// With [`BevView::NetworkMasks`]: the 14 BEV layer masks at the network's size, CHW f32
    /// 14×224×224, each pixel the layer's area coverage in [0, 1] (what the dataset's mask
    /// samples hold; `priboot_bev::BevRenderer::render_mask_tensor`).
    pub masks: Option<&'a [f32]>,
}

/// Which BEV the runner draws for an agent that `wants_bev`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BevView {
    /// The full 1000×800 RGB frame (`Observation::bev`).
    Full,
    /// The 224×224 RGB network view, drawn directly (`Observation::bev`).
    NetworkRgb,
    /// The 14-channel mask tensor at 224×224 (`Observation::masks`): the input of networks
    /// trained on masks (the "w/ masks" ablation).
    NetworkMasks,
}

/// A driving agent. One instance drives one route at a time; `setup` starts a route.
pub trait Agent: Send {
    fn name(&self) -> &str;
    /// Called before the first tick of each route with the full dense route.
    fn setup(&mut self, _route: &[RoutePoint]) {}
    /// Whether the runner should render the BEV every tick for this agent.
    fn wants_bev(&self) -> bool {
        false
    }
    /// With `wants_bev`: the BEV at the network's resolution (224×224, the same field of
    /// view, drawn directly as the dataset draws its samples) instead of the full 1000×800
    /// frame.
    fn wants_network_bev(&self) -> bool {
        false
    }
    /// With `wants_bev`: the view to draw. By default the one `wants_network_bev` picks.
    fn bev_view(&self) -> BevView {
        if self.wants_network_bev() {
            BevView::NetworkRgb
        } else {
            BevView::Full
        }
    }
    fn run_step(&mut self, obs: &Observation<'_>) -> Control;
}

/// Builds agents (one per worker thread).
pub type AgentFactory<'a> = dyn Fn() -> Box<dyn Agent> + Sync + 'a;

/// The route bookkeeping the Leaderboard wrapper does for the agent.
#[derive(Clone, Debug, Default)]
pub struct RouteFollower {
    /// Index of the current route head in the full route.
    pub head: usize,
    pub block_time_s: f64,
    last_xy: Option<[f64; 2]>,
    pub speed_mps: f64,
}

impl RouteFollower {
    /// Drops the passed route points: for i in 0..=window, if the ego is past point i
    /// (dot(ego - p_i, p_{i+1} - p_i) > 0, in 3-D) the head moves to i + 1.
    pub fn truncate(&mut self, route: &[RoutePoint], ego: &EgoState) {
        let mut closest = 0;
        let rest = &route[self.head.min(route.len())..];
        for i in 0..TRUNCATE_WINDOW.min(rest.len().saturating_sub(1)) + 1 {
            if i + 1 >= rest.len() {
                break;
            }
            let a = rest[i].location();
            let b = rest[i + 1].location();
            let d = (ego.x - a.x) * (b.x - a.x)
                + (ego.y - a.y) * (b.y - a.y)
                + (ego.z - a.z) * (b.z - a.z);
            if d > 0.0 {
                closest = i + 1;
            }
        }
        self.head = (self.head + closest).min(route.len().saturating_sub(1));
    }

    /// The finite-difference speed (the agent's own velocity estimate), updated each tick.
    pub fn update_speed(&mut self, ego: &EgoState, dt: f64) {
        let xy = [ego.x, ego.y];
        self.speed_mps = match self.last_xy {
            Some(p) => {
                let d = (xy[0] - p[0]).hypot(xy[1] - p[1]);
                // A jump (teleport) gives no speed, as the original's filter.
                if d / dt > 50.0 {
                    0.0
                } else {
                    d / dt
                }
            }
            None => 0.0,
        };
        self.last_xy = Some(xy);
    }

    /// After the observation: grows or resets the block time.
    pub fn update_block_time(&mut self, dt: f64) {
        if self.speed_mps < BLOCK_SPEED_MPS {
            self.block_time_s += dt;
        } else {
            self.block_time_s = 0.0;
        }
    }

    pub fn remaining<'r>(&self, route: &'r [RoutePoint]) -> &'r [RoutePoint] {
        &route[self.head.min(route.len())..]
    }

    pub fn command(&self, route: &[RoutePoint]) -> RoadOption {
        match self.remaining(route).first().map(|p| p.option) {
            None | Some(RoadOption::Void) => RoadOption::LaneFollow,
            Some(o) => o,
        }
    }

    /// Target point in the ego frame (x forward, y right).
    pub fn target_point(&self, route: &[RoutePoint], ego: &EgoState) -> [f64; 2] {
        let rest = self.remaining(route);
        let Some(p) = rest.get(TARGET_INDEX).or(rest.last()) else {
            return [0.0, 0.0];
        };
        let l = p.location();
        let (s, c) = ego.yaw_deg.to_radians().sin_cos();
        let (dx, dy) = (l.x - ego.x, l.y - ego.y);
        [c * dx + s * dy, -s * dx + c * dy]
    }
}

/// One-hot index of a command in PRIBOOT's order [LEFT, RIGHT, STRAIGHT, LANEFOLLOW,
/// CHANGELANELEFT, CHANGELANERIGHT].
pub fn command_index(c: RoadOption) -> usize {
    match c {
        RoadOption::Left => 0,
        RoadOption::Right => 1,
        RoadOption::Straight => 2,
        RoadOption::LaneFollow | RoadOption::Void => 3,
        RoadOption::ChangeLaneLeft => 4,
        RoadOption::ChangeLaneRight => 5,
    }
}
