//! Pedestrians: they walk along sidewalk polylines and, where a sidewalk ends (at junctions,
//! where CARLA's crosswalks are), cross the road in a straight line to another sidewalk.

use crate::blueprints::WALKER_EXTENT;
use crate::geom::Obb;
use crate::lanes::LaneGraph;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Crossing targets are looked for this far from a sidewalk's end, metres.
const CROSS_MIN_M: f64 = 6.0;
const CROSS_MAX_M: f64 = 22.0;
/// Seconds a knocked-down pedestrian stays before being respawned.
pub const DOWN_S: f64 = 3.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WalkerMode {
    /// On sidewalk `path`, `dir` = +1 along it, -1 against it.
    Sidewalk,
    /// Walking straight from `from` to `to` (a point on sidewalk `path` at arc `d`).
    Crossing {
        from: [f64; 3],
        to: [f64; 3],
        travelled: f64,
    },
    /// Hit by the ego; respawned after `DOWN_S`.
    Down { since_s: f64 },
}

#[derive(Clone, Debug)]
pub struct Walker {
    pub id: u64,
    /// Index into `blueprints::WALKER_IDS`.
    pub blueprint: usize,
    pub path: u32,
    pub d: f64,
    pub seg: usize,
    pub dir: f64,
    /// Lateral offset from the sidewalk centre, metres (positive right of the path).
    pub offset: f64,
    pub speed_mps: f64,
    pub mode: WalkerMode,
    /// x, y, z, yaw (degrees).
    pub pose: [f64; 4],
    /// World velocity (vx, vy).
    pub velocity: [f64; 2],
}

impl Walker {
    pub fn obb(&self) -> Obb {
        Obb::new(
            self.pose[0],
            self.pose[1],
            self.pose[3],
            WALKER_EXTENT[0],
            WALKER_EXTENT[1],
        )
    }
    pub fn is_crossing(&self) -> bool {
        matches!(self.mode, WalkerMode::Crossing { .. })
    }
}

/// Candidate sidewalk points (path, arc length, x, y) for spawning and crossing targets.
#[derive(Clone, Debug, Default)]
pub struct SidewalkSlots {
    pub slots: Vec<(u32, f64, f64, f64)>,
}

impl SidewalkSlots {
    pub fn build(graph: &LaneGraph, step: f64) -> SidewalkSlots {
        let mut slots = Vec::new();
        for (pi, p) in graph.paths.iter().enumerate() {
            if p.lane_type != priboot_map::LaneType::SIDEWALK {
                continue;
            }
            let mut d = 0.5 * step.min(p.length);
            while d < p.length {
                let (pt, _, _) = p.pose_at(d, 0);
                slots.push((pi as u32, d, pt[0], pt[1]));
                d += step;
            }
        }
        SidewalkSlots { slots }
    }
}

pub fn place(graph: &LaneGraph, w: &mut Walker) {
    let p = &graph.paths[w.path as usize];
    let (pt, yaw, seg) = p.pose_at(w.d, w.seg);
    w.seg = seg;
    let (s, c) = yaw.to_radians().sin_cos();
    let heading = if w.dir > 0.0 { yaw } else { yaw + 180.0 };
    w.pose = [
        pt[0] - s * w.offset,
        pt[1] + c * w.offset,
        pt[2],
        crate::ego::wrap_deg(heading),
    ];
    let (hs, hc) = heading.to_radians().sin_cos();
    w.velocity = [w.speed_mps * hc, w.speed_mps * hs];
}

/// One step of a walker. Returns false when it should be respawned.
pub fn update_walker(
    graph: &LaneGraph,
    slots: &SidewalkSlots,
    w: &mut Walker,
    t_s: f64,
    dt: f64,
    rng: &mut ChaCha8Rng,
) -> bool {
    match w.mode {
        WalkerMode::Down { since_s } => {
            w.velocity = [0.0, 0.0];
            return t_s - since_s < DOWN_S;
        }
        WalkerMode::Crossing {
            from,
            to,
            travelled,
        } => {
            let len = (to[0] - from[0]).hypot(to[1] - from[1]);
            let t = travelled + w.speed_mps * dt;
            if t >= len {
                w.mode = WalkerMode::Sidewalk;
                place(graph, w);
                return true;
            }
            let f = t / len.max(1e-9);
            let yaw = (to[1] - from[1]).atan2(to[0] - from[0]);
            w.pose = [
                from[0] + (to[0] - from[0]) * f,
                from[1] + (to[1] - from[1]) * f,
                from[2] + (to[2] - from[2]) * f,
                yaw.to_degrees(),
            ];
            w.velocity = [w.speed_mps * yaw.cos(), w.speed_mps * yaw.sin()];
            w.mode = WalkerMode::Crossing {
                from,
                to,
                travelled: t,
            };
            return true;
        }
        WalkerMode::Sidewalk => {}
    }
    w.d += w.dir * w.speed_mps * dt;
    let len = graph.paths[w.path as usize].length;
    if w.d < 0.0 || w.d > len {
        let p = &graph.paths[w.path as usize];
        let links = if w.dir > 0.0 { &p.next } else { &p.prev };
        let sidewalks: Vec<u32> = links
            .iter()
            .copied()
            .filter(|&q| graph.paths[q as usize].lane_type == priboot_map::LaneType::SIDEWALK)
            .collect();
        if !sidewalks.is_empty() {
            let over = if w.d < 0.0 { -w.d } else { w.d - len };
            let q = sidewalks[rng.gen_range(0..sidewalks.len())];
            w.path = q;
            let ql = graph.paths[q as usize].length;
            w.d = if w.dir > 0.0 {
                over.min(ql)
            } else {
                (ql - over).max(0.0)
            };
            w.seg = if w.dir > 0.0 { 0 } else { usize::MAX };
        } else {
            w.d = w.d.clamp(0.0, len);
            if !start_crossing(graph, slots, w, rng) {
                // Nowhere to cross to: turn round.
                w.dir = -w.dir;
            }
            return true;
        }
    }
    place(graph, w);
    true
}

fn start_crossing(
    graph: &LaneGraph,
    slots: &SidewalkSlots,
    w: &mut Walker,
    rng: &mut ChaCha8Rng,
) -> bool {
    place(graph, w);
    let (x, y) = (w.pose[0], w.pose[1]);
    let road = graph.paths[w.path as usize].road_id;
    let mut cands: Vec<usize> = Vec::new();
    for (i, &(p, _, sx, sy)) in slots.slots.iter().enumerate() {
        let dist = (sx - x).hypot(sy - y);
        if (CROSS_MIN_M..CROSS_MAX_M).contains(&dist) && graph.paths[p as usize].road_id != road {
            cands.push(i);
        }
    }
    if cands.is_empty() {
        return false;
    }
    let (p, d, _, _) = slots.slots[cands[rng.gen_range(0..cands.len())]];
    let from = [w.pose[0], w.pose[1], w.pose[2]];
    w.path = p;
    w.d = d;
    w.seg = 0;
    w.dir = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    let pp = &graph.paths[p as usize];
    let (pt, yaw, seg) = pp.pose_at(d, 0);
    w.seg = seg;
    let (s, c) = yaw.to_radians().sin_cos();
    let to = [pt[0] - s * w.offset, pt[1] + c * w.offset, pt[2]];
    w.mode = WalkerMode::Crossing {
        from,
        to,
        travelled: 0.0,
    };
    true
}
