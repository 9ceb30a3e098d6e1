//! The two map queries the criteria need, behind a trait so any world (our OpenDRIVE map,
//! a hand-made test road) can answer them.
//!
//! [`MapNetwork`] answers with `priboot_map::Map::get_waypoint`, which follows libcarla's
//! `GetClosestWaypointOnRoad` (nearest chord of the lane segment tree, then the walk along
//! it). The one query LB2.0 makes that can be expensive, "nearest Parking lane" on a map
//! whose parking lanes are far away, goes through a small grid of parking-lane segments
//! first, so a parking lane farther than the driving one is never searched for.

use priboot_map::{LaneType, Location, Map, Waypoint};

/// What the criteria ask of a map. Both calls mirror `carla.Map` / `carla.Waypoint`.
pub trait RoadNetwork {
    /// `map.get_waypoint(loc, project_to_road=True, lane_type)`: the nearest lane-centre
    /// point of a lane whose type intersects `lane_type`; `None` when the map has none.
    fn waypoint(&self, loc: &Location, lane_type: LaneType) -> Option<Waypoint>;
    /// As [`Self::waypoint`], but only a waypoint within `max_distance` (3-D) counts. Lets a
    /// caller skip a far search when only a nearer answer would matter.
    fn waypoint_within(
        &self,
        loc: &Location,
        lane_type: LaneType,
        max_distance: f64,
    ) -> Option<Waypoint> {
        self.waypoint(loc, lane_type)
            .filter(|w| w.location().distance(loc) <= max_distance)
    }
    /// `waypoint.next(distance)[0]`: `None` at a dead end.
    fn next(&self, wp: &Waypoint, distance: f64) -> Option<Waypoint>;
}

/// Sampling step along lanes, metres (chord error on Town curves is far below 1 cm).
const SAMPLE_STEP_M: f64 = 1.0;
/// Grid cell size, metres.
const CELL_M: f64 = 8.0;

#[derive(Clone, Copy, Debug)]
struct Segment {
    a: Location,
    b: Location,
}

/// Lane-centre segments of one lane type in a uniform grid (compressed rows).
#[derive(Debug, Default)]
struct Grid {
    segments: Vec<Segment>,
    /// Cell c holds `ids[offsets[c]..offsets[c + 1]]`.
    offsets: Vec<u32>,
    ids: Vec<u32>,
    min_x: f64,
    min_y: f64,
    nx: i64,
    ny: i64,
}

impl Grid {
    fn new(segments: Vec<Segment>) -> Grid {
        if segments.is_empty() {
            return Grid::default();
        }
        let (mut min_x, mut min_y, mut max_x, mut max_y) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for s in &segments {
            for p in [&s.a, &s.b] {
                min_x = min_x.min(p.x);
                min_y = min_y.min(p.y);
                max_x = max_x.max(p.x);
                max_y = max_y.max(p.y);
            }
        }
        let nx = (((max_x - min_x) / CELL_M).floor() as i64 + 1).max(1);
        let ny = (((max_y - min_y) / CELL_M).floor() as i64 + 1).max(1);
        let mut grid = Grid {
            segments: Vec::new(),
            offsets: vec![0; (nx * ny) as usize + 1],
            ids: Vec::new(),
            min_x,
            min_y,
            nx,
            ny,
        };
        let cells = |g: &Grid, s: &Segment| {
            let (x0, y0) = g.cell(s.a.x.min(s.b.x), s.a.y.min(s.b.y));
            let (x1, y1) = g.cell(s.a.x.max(s.b.x), s.a.y.max(s.b.y));
            (x0, y0, x1, y1)
        };
        for s in &segments {
            let (x0, y0, x1, y1) = cells(&grid, s);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    grid.offsets[(cy * nx + cx) as usize + 1] += 1;
                }
            }
        }
        for c in 1..grid.offsets.len() {
            grid.offsets[c] += grid.offsets[c - 1];
        }
        let mut fill = grid.offsets.clone();
        grid.ids = vec![0; *grid.offsets.last().unwrap_or(&0) as usize];
        for (i, s) in segments.iter().enumerate() {
            let (x0, y0, x1, y1) = cells(&grid, s);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let c = (cy * nx + cx) as usize;
                    grid.ids[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        grid.segments = segments;
        grid
    }

    fn cell(&self, x: f64, y: f64) -> (i64, i64) {
        (
            (((x - self.min_x) / CELL_M).floor() as i64).clamp(0, self.nx - 1),
            (((y - self.min_y) / CELL_M).floor() as i64).clamp(0, self.ny - 1),
        )
    }

    /// Nearest segment within `max_d` (3-D): (segment, parameter along it, distance).
    fn nearest(&self, p: &Location, max_d: f64) -> Option<(usize, f64, f64)> {
        if self.segments.is_empty() || !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return None;
        }
        let (cx, cy) = self.cell(p.x, p.y);
        let mut best: Option<(usize, f64, f64)> = None;
        let max_ring = self.nx.max(self.ny);
        for r in 0..=max_ring {
            let mut visit = |gx: i64, gy: i64| {
                if gx < 0 || gy < 0 || gx >= self.nx || gy >= self.ny {
                    return;
                }
                let c = (gy * self.nx + gx) as usize;
                for &id in &self.ids[self.offsets[c] as usize..self.offsets[c + 1] as usize] {
                    let seg = &self.segments[id as usize];
                    let (t, d) = project(p, &seg.a, &seg.b);
                    // Ties keep the first found, as an R-tree's front element would.
                    if d <= max_d && best.is_none_or(|b| d < b.2) {
                        best = Some((id as usize, t, d));
                    }
                }
            };
            // The cells at Chebyshev distance exactly r from the start cell.
            for dy in -r..=r {
                if dy.abs() == r {
                    for dx in -r..=r {
                        visit(cx + dx, cy + dy);
                    }
                } else {
                    visit(cx - r, cy + dy);
                    visit(cx + r, cy + dy);
                }
            }
            // Every cell outside ring r is at least r cells away horizontally.
            let reach = r as f64 * CELL_M;
            if best.is_some_and(|b| b.2 <= reach) || reach > max_d {
                break;
            }
        }
        best
    }
}

/// A [`RoadNetwork`] over a `priboot_map::Map`.
#[derive(Debug)]
pub struct MapNetwork<'m> {
    map: &'m Map,
    /// Parking-lane centre segments (every metre), to rule far parking lanes out cheaply.
    parking: Grid,
}

/// How much nearer than our 1 m chords libcarla's answer may be (its chords follow 1.8 deg
/// of heading, its walk along them can land up to a chord away).
const PREFILTER_MARGIN_M: f64 = 1.0;

impl<'m> MapNetwork<'m> {
    pub fn new(map: &'m Map) -> MapNetwork<'m> {
        let mut parking = Vec::new();
        for (k, lane) in map.lanes().iter().enumerate() {
            if lane.lane_type != LaneType::PARKING {
                continue;
            }
            let len = lane.s1 - lane.s0;
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let n = ((len / SAMPLE_STEP_M).ceil() as usize).max(1);
            let mut prev: Option<Location> = None;
            for i in 0..=n {
                let s = lane.s0 + len * i as f64 / n as f64;
                let p = map.waypoint_on_lane(k as u32, s).location();
                if let Some(pa) = prev {
                    parking.push(Segment { a: pa, b: p });
                }
                prev = Some(p);
            }
        }
        MapNetwork {
            map,
            parking: Grid::new(parking),
        }
    }

    pub fn map(&self) -> &'m Map {
        self.map
    }
}

/// Parameter in [0, 1] of the point of segment ab nearest to p, and the 3-D distance.
fn project(p: &Location, a: &Location, b: &Location) -> (f64, f64) {
    let ab = Location::new(b.x - a.x, b.y - a.y, b.z - a.z);
    let len2 = ab.x * ab.x + ab.y * ab.y + ab.z * ab.z;
    let t = if len2 > 0.0 {
        (((p.x - a.x) * ab.x + (p.y - a.y) * ab.y + (p.z - a.z) * ab.z) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = Location::new(a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z);
    (t, q.distance(p))
}

impl RoadNetwork for MapNetwork<'_> {
    fn waypoint(&self, loc: &Location, lane_type: LaneType) -> Option<Waypoint> {
        if !(loc.x.is_finite() && loc.y.is_finite() && loc.z.is_finite()) {
            return None;
        }
        self.map.get_waypoint(*loc, true, lane_type)
    }

    fn waypoint_within(
        &self,
        loc: &Location,
        lane_type: LaneType,
        max_distance: f64,
    ) -> Option<Waypoint> {
        if lane_type == LaneType::PARKING
            && self
                .parking
                .nearest(loc, max_distance + PREFILTER_MARGIN_M)
                .is_none()
        {
            return None;
        }
        self.waypoint(loc, lane_type)
            .filter(|w| w.location().distance(loc) <= max_distance)
    }

    fn next(&self, wp: &Waypoint, distance: f64) -> Option<Waypoint> {
        self.map.next(wp, distance).into_iter().next()
    }
}
