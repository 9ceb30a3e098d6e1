//! Lane-centre polylines, built once per map, so that actors advance by arc length instead of
//! asking the map every tick (the world step is the hot path).

use priboot_map::{LaneType, Map, Waypoint};
use std::collections::HashMap;

/// Sampling step of the lane-centre polylines, metres. Lane curvature in the CARLA towns is
/// small enough that 2 m chords stay within a few centimetres of the arc.
const SAMPLE_STEP_M: f64 = 2.0;
/// Cell size of the lane locator grid, metres.
const GRID_CELL_M: f64 = 8.0;

/// One lane of one lane section, in its driving direction (CARLA: right lanes along s, left
/// lanes against s).
#[derive(Clone, Debug)]
pub struct LanePath {
    /// Index in `Map::lanes()`.
    pub lane_index: u32,
    pub road_id: u32,
    pub lane_id: i32,
    pub junction_id: i32,
    pub lane_type: LaneType,
    /// Points (x, y, z), CARLA frame.
    pub points: Vec<[f64; 3]>,
    /// Arc length at each point, starting at 0.
    pub cum: Vec<f64>,
    /// CARLA yaw (degrees) of each segment `points[i] -> points[i + 1]`.
    pub seg_yaw_deg: Vec<f64>,
    pub length: f64,
    pub width: f64,
    /// Road s at each end: `s_at_start`, `s_at_end` (decreasing for left lanes).
    pub s_start: f64,
    pub s_end: f64,
    /// Successor / predecessor paths (indices into `LaneGraph::paths`).
    pub next: Vec<u32>,
    pub prev: Vec<u32>,
    pub speed_limit_mps: Option<f64>,
}

impl LanePath {
    /// Segment containing arc length `d`, starting the search at `hint` (the cached index of
    /// the last query, so a moving actor costs O(1) amortised).
    pub fn segment_at(&self, d: f64, hint: usize) -> usize {
        let last = self.points.len().saturating_sub(2);
        let mut i = hint.min(last);
        while i < last && self.cum[i + 1] <= d {
            i += 1;
        }
        while i > 0 && self.cum[i] > d {
            i -= 1;
        }
        i
    }

    /// Position (x, y, z) and yaw (degrees) at arc length `d` (clamped to the lane).
    pub fn pose_at(&self, d: f64, hint: usize) -> ([f64; 3], f64, usize) {
        if self.points.len() < 2 {
            let p = self.points.first().copied().unwrap_or([0.0; 3]);
            return (p, 0.0, 0);
        }
        let i = self.segment_at(d, hint);
        let (a, b) = (self.points[i], self.points[i + 1]);
        let seg = (self.cum[i + 1] - self.cum[i]).max(1e-9);
        let t = ((d - self.cum[i]) / seg).clamp(0.0, 1.0);
        let p = [
            a[0] + (b[0] - a[0]) * t,
            a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t,
        ];
        (p, self.seg_yaw_deg[i], i)
    }

    /// Road s at arc length `d`.
    pub fn road_s_at(&self, d: f64) -> f64 {
        let f = if self.length > 0.0 {
            (d / self.length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.s_start + (self.s_end - self.s_start) * f
    }

    /// Arc length at road s (the inverse of [`Self::road_s_at`], clamped to the lane).
    pub fn d_at_road_s(&self, s: f64) -> f64 {
        let span = self.s_end - self.s_start;
        if span.abs() < 1e-9 {
            return 0.0;
        }
        (((s - self.s_start) / span).clamp(0.0, 1.0)) * self.length
    }

    pub fn is_junction(&self) -> bool {
        self.junction_id >= 0
    }
}

/// Where a point lies on the lane network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanePosition {
    pub path: u32,
    /// Arc length along the path, metres.
    pub d: f64,
    /// Signed lateral offset (positive to the lane's right), metres.
    pub lateral: f64,
    /// Segment index (a hint for later queries).
    pub seg: usize,
}

/// Every driving and sidewalk lane as a polyline, with links and a locator grid.
#[derive(Debug)]
pub struct LaneGraph {
    pub paths: Vec<LanePath>,
    /// `Map::lanes()` index -> path index.
    by_lane_index: HashMap<u32, u32>,
    grid: Grid,
}

#[derive(Debug, Default)]
struct Grid {
    min_x: f64,
    min_y: f64,
    nx: usize,
    ny: usize,
    /// (path, segment) per cell.
    cells: Vec<Vec<(u32, u32)>>,
}

impl Grid {
    fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let cx = ((x - self.min_x) / GRID_CELL_M).floor();
        let cy = ((y - self.min_y) / GRID_CELL_M).floor();
        if cx < 0.0 || cy < 0.0 || cx >= self.nx as f64 || cy >= self.ny as f64 {
            return None;
        }
        Some((cx as usize, cy as usize))
    }
}

impl LaneGraph {
    /// Builds the polylines of every Driving and Sidewalk lane of `map`.
    pub fn build(map: &Map) -> LaneGraph {
        let wanted = LaneType::DRIVING | LaneType::SIDEWALK;
        let mut paths = Vec::new();
        let mut by_lane_index = HashMap::new();
        for (k, li) in map.lanes().iter().enumerate() {
            if !li.lane_type.intersects(wanted) || li.s1 - li.s0 < 1e-6 {
                continue;
            }
            let k = k as u32;
            let len = li.s1 - li.s0;
            let n = ((len / SAMPLE_STEP_M).ceil() as usize).max(1);
            let eps = (1e-3f64).min(len * 0.01);
            let forward = li.lane_id < 0;
            let mut pts = Vec::with_capacity(n + 1);
            let mut width = 0.0;
            for i in 0..=n {
                let f = i as f64 / n as f64;
                let f = if forward { f } else { 1.0 - f };
                let s = (li.s0 + eps + (len - 2.0 * eps) * f).clamp(li.s0, li.s1);
                let wp = map.waypoint_on_lane(k, s);
                let l = wp.transform.location;
                pts.push([l.x, l.y, l.z]);
                width += wp.lane_width;
            }
            width /= (n + 1) as f64;
            let (s_start, s_end) = if forward {
                (li.s0, li.s1)
            } else {
                (li.s1, li.s0)
            };
            let mid = map.waypoint_on_lane(k, 0.5 * (li.s0 + li.s1));
            let speed = map.speed_limit_mps(&mid);
            by_lane_index.insert(k, paths.len() as u32);
            paths.push(make_path(k, li, pts, width, s_start, s_end, speed));
        }
        // Links from CARLA's successor / predecessor rules.
        for path in paths.iter_mut() {
            let k = path.lane_index;
            let li = map.lane(k);
            let s_mid = 0.5 * (li.s0 + li.s1);
            let wp = map.waypoint_on_lane(k, s_mid);
            let next: Vec<u32> = dedup(
                map.successors(&wp)
                    .iter()
                    .filter_map(|w: &Waypoint| by_lane_index.get(&w.lane_index).copied()),
            );
            path.next = next;
        }
        for pi in 0..paths.len() {
            let nexts = paths[pi].next.clone();
            for n in nexts {
                let p = &mut paths[n as usize].prev;
                if !p.contains(&(pi as u32)) {
                    p.push(pi as u32);
                }
            }
        }
        let grid = build_grid(&paths);
        LaneGraph {
            paths,
            by_lane_index,
            grid,
        }
    }

    pub fn path_of_lane(&self, lane_index: u32) -> Option<u32> {
        self.by_lane_index.get(&lane_index).copied()
    }

    pub fn path(&self, i: u32) -> &LanePath {
        &self.paths[i as usize]
    }

    /// Nearest lane of `types` to (x, y). With `yaw_deg`, lanes whose direction differs by
    /// more than 90° are skipped (so an actor is placed in its own direction's lane).
    pub fn locate(
        &self,
        x: f64,
        y: f64,
        yaw_deg: Option<f64>,
        types: LaneType,
        max_dist: f64,
    ) -> Option<LanePosition> {
        let g = &self.grid;
        let (cx, cy) = g.cell_of(x, y)?;
        let r = (max_dist / GRID_CELL_M).ceil() as usize;
        let mut best: Option<(f64, LanePosition)> = None;
        for gx in cx.saturating_sub(r)..=(cx + r).min(g.nx - 1) {
            for gy in cy.saturating_sub(r)..=(cy + r).min(g.ny - 1) {
                for &(pi, si) in &g.cells[gy * g.nx + gx] {
                    let p = &self.paths[pi as usize];
                    if !p.lane_type.intersects(types) {
                        continue;
                    }
                    let si = si as usize;
                    if let Some(yaw) = yaw_deg {
                        if angle_diff_deg(p.seg_yaw_deg[si], yaw).abs() > 90.0 {
                            continue;
                        }
                    }
                    let (a, b) = (p.points[si], p.points[si + 1]);
                    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                    let l2 = (dx * dx + dy * dy).max(1e-12);
                    let t = (((x - a[0]) * dx + (y - a[1]) * dy) / l2).clamp(0.0, 1.0);
                    let (px, py) = (a[0] + t * dx, a[1] + t * dy);
                    let dist = (x - px).hypot(y - py);
                    // Inside a lane beats nearer centre lines of wider neighbours: rank by
                    // distance beyond the half width first.
                    let rank = (dist - 0.5 * p.width).max(0.0) * 1000.0 + dist;
                    if dist <= max_dist && best.as_ref().is_none_or(|(r0, _)| rank < *r0) {
                        // CARLA's frame is left-handed: right of travel is +90° from yaw.
                        let cross = dx * (y - a[1]) - dy * (x - a[0]);
                        let lateral = cross.signum() * dist;
                        let d = p.cum[si] + t * (p.cum[si + 1] - p.cum[si]);
                        best = Some((
                            rank,
                            LanePosition {
                                path: pi,
                                d,
                                lateral,
                                seg: si,
                            },
                        ));
                    }
                }
            }
        }
        best.map(|(_, p)| p)
    }

    /// Total length of the driving lanes, metres.
    pub fn driving_length(&self) -> f64 {
        self.paths
            .iter()
            .filter(|p| p.lane_type == LaneType::DRIVING)
            .map(|p| p.length)
            .sum()
    }
}

fn make_path(
    k: u32,
    li: &priboot_map::LaneInfo,
    pts: Vec<[f64; 3]>,
    width: f64,
    s_start: f64,
    s_end: f64,
    speed_limit_mps: Option<f64>,
) -> LanePath {
    let mut cum = Vec::with_capacity(pts.len());
    let mut yaw = Vec::with_capacity(pts.len().saturating_sub(1));
    let mut acc = 0.0;
    cum.push(0.0);
    for w in pts.windows(2) {
        let (dx, dy, dz) = (w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]);
        acc += (dx * dx + dy * dy + dz * dz).sqrt();
        cum.push(acc);
        yaw.push(dy.atan2(dx).to_degrees());
    }
    LanePath {
        lane_index: k,
        road_id: li.road_id,
        lane_id: li.lane_id,
        junction_id: li.junction_id,
        lane_type: li.lane_type,
        points: pts,
        cum,
        seg_yaw_deg: yaw,
        length: acc,
        width,
        s_start,
        s_end,
        next: Vec::new(),
        prev: Vec::new(),
        speed_limit_mps,
    }
}

fn build_grid(paths: &[LanePath]) -> Grid {
    let (mut min_x, mut min_y, mut max_x, mut max_y) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in paths {
        for q in &p.points {
            min_x = min_x.min(q[0]);
            min_y = min_y.min(q[1]);
            max_x = max_x.max(q[0]);
            max_y = max_y.max(q[1]);
        }
    }
    if paths.is_empty() {
        return Grid::default();
    }
    // A margin so that points just off the outermost lanes still find a cell.
    let margin = 4.0 * GRID_CELL_M;
    min_x -= margin;
    min_y -= margin;
    let nx = (((max_x + margin - min_x) / GRID_CELL_M).ceil() as usize).max(1);
    let ny = (((max_y + margin - min_y) / GRID_CELL_M).ceil() as usize).max(1);
    let mut g = Grid {
        min_x,
        min_y,
        nx,
        ny,
        cells: vec![Vec::new(); nx * ny],
    };
    for (pi, p) in paths.iter().enumerate() {
        for si in 0..p.points.len().saturating_sub(1) {
            let (a, b) = (p.points[si], p.points[si + 1]);
            let (Some((x0, y0)), Some((x1, y1))) = (
                g.cell_of(a[0].min(b[0]), a[1].min(b[1])),
                g.cell_of(a[0].max(b[0]), a[1].max(b[1])),
            ) else {
                continue;
            };
            for gx in x0..=x1 {
                for gy in y0..=y1 {
                    g.cells[gy * nx + gx].push((pi as u32, si as u32));
                }
            }
        }
    }
    g
}

fn dedup(it: impl Iterator<Item = u32>) -> Vec<u32> {
    let mut v: Vec<u32> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// `a - b` wrapped to [-180, 180) degrees.
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}
