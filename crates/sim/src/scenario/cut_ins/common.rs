//! Helpers shared by this family: car blueprints, side-lane and parking poses, route lane
//! paths, and a car that a scenario moves pose by pose from a side lane into a lane.

use crate::blueprints::VEHICLES;
use crate::lanes::LaneGraph;
pub use crate::scenario::support::pick_car;
use crate::scenario::support::{lane_position, offset_pose, Side};
use crate::world::{World, DT_S};
use priboot_map::{LaneType, Map, Waypoint};
use priboot_routes::RoutePoint;

/// Half sizes of a drivable blueprint (a mid-size car for unknown ids).
pub fn extent_of(type_id: &str) -> [f64; 3] {
    VEHICLES
        .iter()
        .find(|b| b.type_id == type_id)
        .map(|b| b.extent)
        .unwrap_or([2.4, 1.05, 0.75])
}

/// `get_right_lane()` / `get_left_lane()` by `direction`.
pub fn side_lane(map: &Map, wp: &Waypoint, side: Side) -> Option<Waypoint> {
    match side {
        Side::Left => map.left_lane(wp),
        Side::Right => map.right_lane(wp),
    }
}

/// The pose of a car parked at the outer edge of `wp`'s lane: scenario_runner's
/// `_get_displaced_location`, which shifts it by (lane_width − half width) / 4 towards
/// `side`.
pub fn parked_pose(wp: &Waypoint, side: Side, half_width_m: f64) -> [f64; 4] {
    let displacement = (wp.lane_width - half_width_m) / 4.0;
    offset_pose(wp, side.sign() * displacement)
}

/// The lane path and arc length of a waypoint, with the arc length found by projecting the
/// waypoint's location on the path's polyline (`support::lane_position` maps road s to arc
/// length linearly, which is metres off on curved lanes with an offset from the reference
/// line).
pub fn lane_at(graph: &LaneGraph, wp: &Waypoint) -> Option<(u32, f64)> {
    let (path, _) = lane_position(graph, wp)?;
    let l = wp.location();
    Some((path, project_on_path(graph, path, l.x, l.y)))
}

/// Arc length of the point of `path` nearest to (x, y).
pub fn project_on_path(graph: &LaneGraph, path: u32, x: f64, y: f64) -> f64 {
    let p = graph.path(path);
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..p.points.len().saturating_sub(1) {
        let (a, b) = (p.points[i], p.points[i + 1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = (dx * dx + dy * dy).max(1e-12);
        let t = (((x - a[0]) * dx + (y - a[1]) * dy) / l2).clamp(0.0, 1.0);
        let dist = (x - a[0] - t * dx).hypot(y - a[1] - t * dy);
        if dist < best.0 {
            best = (dist, p.cum[i] + t * (p.cum[i + 1] - p.cum[i]));
        }
    }
    best.1
}

/// Signed lateral offset (metres, + to the right of travel) of (x, y) from a pose.
pub fn lateral_of(pose: [f64; 4], x: f64, y: f64) -> f64 {
    let (s, c) = pose[3].to_radians().sin_cos();
    -s * (x - pose[0]) + c * (y - pose[1])
}

/// Longitudinal offset (metres, + ahead) of (x, y) from a pose.
pub fn longitudinal_of(pose: [f64; 4], x: f64, y: f64) -> f64 {
    let (s, c) = pose[3].to_radians().sin_cos();
    c * (x - pose[0]) + s * (y - pose[1])
}

/// Lane paths of the route from point `from` on, in driving order, each once, as long as
/// consecutive ones are linked in the lane graph (a lane change in the route ends the list).
pub fn route_paths(graph: &LaneGraph, route: &[RoutePoint], from: usize) -> Vec<u32> {
    let mut out: Vec<u32> = Vec::new();
    for p in route.iter().skip(from) {
        let Some(path) = graph.path_of_lane(p.waypoint.lane_index) else {
            continue;
        };
        match out.last() {
            Some(&last) if last == path => {}
            Some(&last) => {
                if !graph.path(last).next.contains(&path) {
                    break;
                }
                out.push(path);
            }
            None => out.push(path),
        }
    }
    out
}

/// The driving-lane successor of `path` to take: one in `prefer` if any, else the first.
pub fn next_path(graph: &LaneGraph, path: u32, prefer: &[u32]) -> Option<u32> {
    let nexts = &graph.path(path).next;
    let driving = |q: &&u32| graph.path(**q).lane_type == LaneType::DRIVING;
    nexts
        .iter()
        .filter(driving)
        .find(|q| prefer.contains(q))
        .or_else(|| nexts.iter().find(driving))
        .copied()
}

/// A position on the lane graph that moves forward by arc length, into successor paths.
#[derive(Clone, Debug)]
pub struct LaneCursor {
    pub path: u32,
    pub d: f64,
    seg: usize,
    /// Paths to prefer at forks (the route's).
    prefer: Vec<u32>,
}

impl LaneCursor {
    pub fn at_waypoint(graph: &LaneGraph, wp: &Waypoint, prefer: Vec<u32>) -> Option<Self> {
        let (path, d) = lane_at(graph, wp)?;
        Some(LaneCursor {
            path,
            d,
            seg: 0,
            prefer,
        })
    }

    /// Moves `ds` metres on; false when the lane network ends.
    pub fn advance(&mut self, graph: &LaneGraph, ds: f64) -> bool {
        self.d += ds;
        while self.d > graph.path(self.path).length {
            let Some(n) = next_path(graph, self.path, &self.prefer) else {
                self.d = graph.path(self.path).length;
                return false;
            };
            self.d -= graph.path(self.path).length;
            self.path = n;
            self.seg = 0;
        }
        true
    }

    /// Lane-centre pose (x, y, z, yaw).
    pub fn pose(&mut self, graph: &LaneGraph) -> [f64; 4] {
        let (pt, yaw, seg) = graph.path(self.path).pose_at(self.d, self.seg);
        self.seg = seg;
        [pt[0], pt[1], pt[2], yaw]
    }
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A scripted car that leaves a side position and merges into a lane: it accelerates to its
/// target speed while its lateral offset from the lane centre goes smoothly to zero over
/// `change_time_s`, then follows the lane (scenario_runner's `CutIn` / a `BasicAgent`
/// leaving a parking spot, without their controllers).
#[derive(Clone, Debug)]
pub struct CutInCar {
    /// Scripted actor id.
    pub id: u64,
    cursor: LaneCursor,
    lateral0_m: f64,
    change_time_s: f64,
    target_speed_mps: f64,
    accel_mps2: f64,
    pub speed_mps: f64,
    pub elapsed_s: f64,
    /// Distance driven since the start, metres.
    pub driven_m: f64,
}

impl CutInCar {
    /// The car `id` (standing at its current pose) merging into the lane at `cursor`.
    pub fn new(
        world: &World,
        id: u64,
        mut cursor: LaneCursor,
        change_time_s: f64,
        target_speed_mps: f64,
        accel_mps2: f64,
    ) -> Option<CutInCar> {
        let a = world.scripted().iter().find(|a| a.id == id)?;
        let centre = cursor.pose(world.graph());
        // Start level with the car: move the cursor by its longitudinal offset.
        let ahead = longitudinal_of(centre, a.pose[0], a.pose[1]);
        cursor.d = (cursor.d + ahead).max(0.0);
        let centre = cursor.pose(world.graph());
        Some(CutInCar {
            id,
            lateral0_m: lateral_of(centre, a.pose[0], a.pose[1]),
            cursor,
            change_time_s: change_time_s.max(DT_S),
            target_speed_mps,
            accel_mps2,
            speed_mps: 0.0,
            elapsed_s: 0.0,
            driven_m: 0.0,
        })
    }

    /// Whether the lateral move is over (the car drives on the lane centre).
    pub fn merged(&self) -> bool {
        self.elapsed_s >= self.change_time_s
    }

    /// Lane path the car is merging into / driving on now.
    pub fn path(&self) -> u32 {
        self.cursor.path
    }

    /// Sets a new cruise speed (m/s).
    pub fn set_target_speed(&mut self, v: f64) {
        self.target_speed_mps = v.max(0.0);
    }

    /// One tick: moves the actor; false when the lane network ended or the actor is gone.
    pub fn step(&mut self, world: &mut World) -> bool {
        let v0 = self.speed_mps;
        let v1 = if v0 < self.target_speed_mps {
            (v0 + self.accel_mps2 * DT_S).min(self.target_speed_mps)
        } else {
            (v0 - 8.0 * DT_S).max(self.target_speed_mps)
        };
        let ds = 0.5 * (v0 + v1) * DT_S;
        self.speed_mps = v1;
        self.elapsed_s += DT_S;
        self.driven_m += ds;
        let ok = self.cursor.advance(world.graph(), ds);
        let centre = self.cursor.pose(world.graph());
        let x = self.elapsed_s / self.change_time_s;
        let lateral = self.lateral0_m * (1.0 - smoothstep(x));
        // d(lateral)/dt of the smoothstep profile.
        let lat_rate = if x < 1.0 {
            -self.lateral0_m * 6.0 * x * (1.0 - x) / self.change_time_s
        } else {
            0.0
        };
        let (s, c) = centre[3].to_radians().sin_cos();
        let pose = [
            centre[0] - s * lateral,
            centre[1] + c * lateral,
            centre[2],
            centre[3] + lat_rate.atan2(v1.max(0.5)).to_degrees(),
        ];
        let velocity = [v1 * c - s * lat_rate, v1 * s + c * lat_rate];
        match world.scripted_mut(self.id) {
            Some(a) => {
                a.pose = pose;
                a.velocity = velocity;
                ok
            }
            None => false,
        }
    }
}

/// The lane position `distance` metres behind (path, d) along lane predecessors (at forks
/// the one arriving straightest), with the paths driven from there back to `path`
/// (excluding the start path, including `path` when it differs). `None` when the lane
/// network ends first.
pub fn walk_back(
    graph: &LaneGraph,
    path: u32,
    d: f64,
    distance: f64,
) -> Option<(u32, f64, Vec<u32>)> {
    let (mut p, mut dd) = (path, d - distance);
    let mut chain = Vec::new();
    while dd < 0.0 {
        let start_yaw = graph.path(p).seg_yaw_deg.first().copied().unwrap_or(0.0);
        let prev = graph
            .path(p)
            .prev
            .iter()
            .copied()
            .filter(|&q| graph.path(q).lane_type == LaneType::DRIVING)
            .min_by(|&a, &b| {
                let turn = |q: u32| {
                    let end = graph.path(q).seg_yaw_deg.last().copied().unwrap_or(0.0);
                    ((end - start_yaw + 540.0).rem_euclid(360.0) - 180.0).abs()
                };
                turn(a).total_cmp(&turn(b))
            })?;
        chain.insert(0, p);
        p = prev;
        dd += graph.path(p).length;
    }
    Some((p, dd, chain))
}

/// Removes the background vehicles on `paths` whose centre lies between `from_m` and `to_m`
/// metres ahead of the ego (along its heading): the BackgroundActivity's
/// `LeaveSpaceInFront` / `RemoveRoadLane` for the stretch a scenario needs free. They
/// respawn elsewhere, as the Leaderboard's traffic does.
pub fn clear_background_on(world: &mut World, paths: &[u32], from_m: f64, to_m: f64) {
    let e = *world.ego();
    let pose = [e.x, e.y, e.z, e.yaw_deg];
    let doomed: Vec<u64> = world
        .vehicles()
        .iter()
        .filter(|v| v.script.is_none() && paths.contains(&v.path))
        .filter(|v| (from_m..=to_m).contains(&longitudinal_of(pose, v.pose[0], v.pose[1])))
        .map(|v| v.id)
        .collect();
    for id in doomed {
        world.remove_actor(id);
    }
}

/// The lane paths within `distance` metres of road ahead of and behind `wp` on its lane.
pub fn lane_paths_around(graph: &LaneGraph, wp: &Waypoint, distance: f64) -> Vec<u32> {
    let Some((path, d)) = lane_at(graph, wp) else {
        return Vec::new();
    };
    let mut out = vec![path];
    if let Some((_, _, chain)) = walk_back(graph, path, d, distance) {
        out.extend(chain);
    }
    let mut cur = LaneCursor {
        path,
        d,
        seg: 0,
        prefer: Vec::new(),
    };
    let mut left = distance;
    while left > 0.0 {
        let step = (graph.path(cur.path).length - cur.d).max(0.1) + 0.01;
        if !cur.advance(graph, step) {
            break;
        }
        left -= step;
        out.push(cur.path);
    }
    out.sort_unstable();
    out.dedup();
    out
}
