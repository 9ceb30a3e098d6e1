//! Spatial index over lane-centre segments, built as libcarla builds its segment R-tree
//! (so that `get_waypoint` lands where CARLA's does): each lane is cut into chords where
//! its heading has turned by more than 1.8 degrees (every 1 m tested), straight lanes are one
//! chord. Nearest chord in 3-D, then the along-chord distance (2-D) is walked on the lane.

use std::sync::OnceLock;

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::map::Map;
use crate::model::record_at;
use crate::queries::{road_pose, EPSILON};
use crate::types::{LaneType, Location};

/// One chord of a lane centre between two waypoint s values.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub lane: u32,
    pub s_start: f64,
    pub s_end: f64,
}

/// A piece (at most `PIECE_M` long) of a chord: what the R-trees hold. Long chords (straight
/// lanes are one chord) would have huge boxes and defeat the tree's pruning; the nearest
/// piece lies on the nearest chord, at the same distance.
#[derive(Clone, Debug)]
pub(crate) struct Piece {
    a: [f64; 3],
    b: [f64; 3],
    chord: u32,
}

const PIECE_M: f64 = 4.0;

impl RTreeObject for Piece {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a, self.b)
    }
}

impl PointDistance for Piece {
    fn distance_2(&self, p: &[f64; 3]) -> f64 {
        dist2(&self.a, &self.b, p)
    }
}

/// Squared 3-D distance from p to the segment a-b.
fn dist2(a: &[f64; 3], b: &[f64; 3], p: &[f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let t = if l2 > 0.0 {
        ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let e = [w[0] - t * d[0], w[1] - t * d[1], w[2] - t * d[2]];
    e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
}

impl Segment {
    /// Squared 3-D distance from p to the chord.
    #[allow(dead_code)]
    fn dist2(&self, p: &[f64; 3]) -> f64 {
        let d = [
            self.b[0] - self.a[0],
            self.b[1] - self.a[1],
            self.b[2] - self.a[2],
        ];
        let w = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let t = if l2 > 0.0 {
            ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let e = [w[0] - t * d[0], w[1] - t * d[1], w[2] - t * d[2]];
        e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    }

    /// libcarla's along-segment distance of p's projection, in the ground plane, clamped.
    pub fn along_2d(&self, p: &Location) -> f64 {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let l2 = dx * dx + dy * dy;
        if l2 == 0.0 {
            return 0.0;
        }
        let t = ((p.x - self.a[0]) * dx + (p.y - self.a[1]) * dy) / l2;
        t.clamp(0.0, 1.0) * l2.sqrt()
    }
}

/// One R-tree per lane type present (a type filter then costs one tree walk, not a scan).
#[derive(Debug, Default)]
pub(crate) struct SpatialIndex {
    chords: Vec<Segment>,
    /// R-trees (per lane type, and one over every piece), built on the first query the
    /// grid cannot answer: far-from-lane queries are rare, and the build stays cheap.
    trees: OnceLock<Trees>,
    present: u32,
    /// Grid over every piece, and one per lane type present (a driving query then scans
    /// driving pieces only).
    grid: Grid,
    type_grids: Vec<(u32, Grid)>,
}

#[derive(Debug)]
struct Trees {
    by_type: Vec<(LaneType, RTree<Piece>)>,
    all: RTree<Piece>,
}

/// Uniform 2-D grid over the pieces: answers near-lane queries (the per-tick case) by
/// scanning a few cells; farther queries fall back to the R-trees. Same answer either way:
/// the nearest piece in 3-D (ties may resolve differently).
#[derive(Debug, Default)]
struct Grid {
    x0: f64,
    y0: f64,
    nx: i64,
    ny: i64,
    /// CSR: cell c holds items[start[c]..start[c + 1]] (piece indices into `pieces`).
    start: Vec<u32>,
    items: Vec<u32>,
    pieces: Vec<Piece>,
    /// Lane-type bits of each piece.
    types: Vec<u32>,
}

const CELL_M: f64 = 5.0;
/// Rings scanned before falling back to the R-trees (~ 8 cells = 40 m).
const MAX_RINGS: i64 = 8;

impl Grid {
    fn build(pieces: Vec<Piece>, types: Vec<u32>) -> Grid {
        if pieces.is_empty() {
            return Grid::default();
        }
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &pieces {
            x0 = x0.min(p.a[0].min(p.b[0]));
            y0 = y0.min(p.a[1].min(p.b[1]));
            x1 = x1.max(p.a[0].max(p.b[0]));
            y1 = y1.max(p.a[1].max(p.b[1]));
        }
        let nx = ((x1 - x0) / CELL_M).floor() as i64 + 1;
        let ny = ((y1 - y0) / CELL_M).floor() as i64 + 1;
        let cell = |v: f64, o: f64, n: i64| (((v - o) / CELL_M).floor() as i64).clamp(0, n - 1);
        let mut counts = vec![0u32; (nx * ny) as usize + 1];
        let span = |p: &Piece| {
            let (cx0, cx1) = (
                cell(p.a[0].min(p.b[0]), x0, nx),
                cell(p.a[0].max(p.b[0]), x0, nx),
            );
            let (cy0, cy1) = (
                cell(p.a[1].min(p.b[1]), y0, ny),
                cell(p.a[1].max(p.b[1]), y0, ny),
            );
            (cx0, cx1, cy0, cy1)
        };
        for p in &pieces {
            let (cx0, cx1, cy0, cy1) = span(p);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    counts[(cy * nx + cx) as usize + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; *counts.last().unwrap() as usize];
        for (i, p) in pieces.iter().enumerate() {
            let (cx0, cx1, cy0, cy1) = span(p);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    let c = (cy * nx + cx) as usize;
                    items[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
        Grid {
            x0,
            y0,
            nx,
            ny,
            start: counts,
            items,
            pieces,
            types,
        }
    }

    /// Nearest piece whose type bits meet `mask`, if certain within `MAX_RINGS` rings.
    fn nearest(&self, q: &[f64; 3], mask: u32) -> Option<Option<&Piece>> {
        if self.pieces.is_empty() {
            return Some(None);
        }
        let cx = (((q[0] - self.x0) / CELL_M).floor() as i64).clamp(0, self.nx - 1);
        let cy = (((q[1] - self.y0) / CELL_M).floor() as i64).clamp(0, self.ny - 1);
        let mut best: Option<(u32, f64)> = None;
        for r in 0..=MAX_RINGS {
            for y in (cy - r)..=(cy + r) {
                if y < 0 || y >= self.ny {
                    continue;
                }
                let edge = y == cy - r || y == cy + r;
                let mut x = cx - r;
                while x <= cx + r {
                    if x >= 0 && x < self.nx {
                        let c = (y * self.nx + x) as usize;
                        for &i in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                            if self.types[i as usize] & mask == 0 {
                                continue;
                            }
                            let p = &self.pieces[i as usize];
                            let d = dist2(&p.a, &p.b, q);
                            if best.is_none_or(|(bi, bd)| d < bd || (d == bd && i < bi)) {
                                best = Some((i, d));
                            }
                        }
                    }
                    // Inner rows of the ring: only its two end cells.
                    x += if edge || r == 0 { 1 } else { 2 * r };
                }
            }
            // Anything outside the (2r+1)^2 block is at least `lb` away (2-D bound).
            let bx0 = self.x0 + (cx - r) as f64 * CELL_M;
            let bx1 = self.x0 + (cx + r + 1) as f64 * CELL_M;
            let by0 = self.y0 + (cy - r) as f64 * CELL_M;
            let by1 = self.y0 + (cy + r + 1) as f64 * CELL_M;
            let lb = (q[0] - bx0).min(bx1 - q[0]).min(q[1] - by0).min(by1 - q[1]);
            let covered =
                cx - r <= 0 && cy - r <= 0 && cx + r >= self.nx - 1 && cy + r >= self.ny - 1;
            if let Some((i, d)) = best {
                if covered || (lb > 0.0 && d <= lb * lb) {
                    return Some(Some(&self.pieces[i as usize]));
                }
            } else if covered {
                return Some(None);
            }
        }
        None
    }
}

const MIN_DELTA_S: f64 = 1.0;
const MICRO: f64 = 1e-6;
const ANGLE_THRESHOLD: f64 = std::f64::consts::PI / 100.0;
const MAX_SEGMENT_LENGTH: f64 = 100.0;

/// cos of the chord-breaking angle: a new chord starts when the tangent has turned more.
fn cos_threshold() -> f64 {
    ANGLE_THRESHOLD.cos()
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl SpatialIndex {
    pub(crate) fn build(map: &Map) -> SpatialIndex {
        // One thread: the build is measured against libcarla's (single-threaded) in CPU
        // time as well as wall time.
        let mut segs = Vec::new();
        for (ri, road) in map.odr.roads.iter().enumerate() {
            for si in 0..road.sections.len() {
                section_segments(map, ri, si, &mut segs);
            }
        }
        segs.shrink_to_fit();
        // Pieces of the chords, with their lane types.
        let mut every = Vec::with_capacity(segs.len() * 2);
        let mut every_types = Vec::with_capacity(segs.len() * 2);
        let mut present = 0;
        for (ci, s) in segs.iter().enumerate() {
            let lt = map.lanes[s.lane as usize].lane_type;
            present |= lt.0;
            let len =
                ((s.b[0] - s.a[0]).powi(2) + (s.b[1] - s.a[1]).powi(2) + (s.b[2] - s.a[2]).powi(2))
                    .sqrt();
            let n = ((len / PIECE_M).ceil() as usize).max(1);
            let lerp = |f: f64| {
                if f >= 1.0 {
                    return s.b;
                }
                [
                    s.a[0] + f * (s.b[0] - s.a[0]),
                    s.a[1] + f * (s.b[1] - s.a[1]),
                    s.a[2] + f * (s.b[2] - s.a[2]),
                ]
            };
            for j in 0..n {
                every.push(Piece {
                    a: lerp(j as f64 / n as f64),
                    b: lerp((j + 1) as f64 / n as f64),
                    chord: ci as u32,
                });
                every_types.push(lt.0);
            }
        }
        let mut type_grids = Vec::new();
        for bit in 0..32 {
            let tb = 1u32 << bit;
            if present & tb == 0 {
                continue;
            }
            let (p, ty): (Vec<Piece>, Vec<u32>) = every
                .iter()
                .zip(&every_types)
                .filter(|(_, &t)| t == tb)
                .map(|(p, &t)| (p.clone(), t))
                .unzip();
            type_grids.push((tb, Grid::build(p, ty)));
        }
        SpatialIndex {
            chords: segs,
            trees: OnceLock::new(),
            present,
            grid: Grid::build(every, every_types),
            type_grids,
        }
    }

    fn trees(&self) -> &Trees {
        self.trees.get_or_init(|| {
            let mut by_type: Vec<(LaneType, Vec<Piece>)> = Vec::new();
            for (p, &t) in self.grid.pieces.iter().zip(&self.grid.types) {
                match by_type.iter().position(|(x, _)| x.0 == t) {
                    Some(i) => by_type[i].1.push(p.clone()),
                    None => by_type.push((LaneType(t), vec![p.clone()])),
                }
            }
            Trees {
                by_type: by_type
                    .into_iter()
                    .map(|(t, v)| (t, RTree::bulk_load(v)))
                    .collect(),
                all: RTree::bulk_load(self.grid.pieces.clone()),
            }
        })
    }

    /// Nearest segment of a lane whose type intersects `mask`.
    pub(crate) fn nearest(&self, p: &Location, mask: LaneType) -> Option<&Segment> {
        let q = [p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64];
        let wanted = mask.0 & self.present;
        if wanted == 0 {
            return None;
        }
        if wanted.is_power_of_two() {
            if let Some((_, g)) = self.type_grids.iter().find(|(t, _)| *t == wanted) {
                if let Some(hit) = g.nearest(&q, mask.0) {
                    return hit.map(|pc| &self.chords[pc.chord as usize]);
                }
            }
        } else if let Some(hit) = self.grid.nearest(&q, mask.0) {
            return hit.map(|pc| &self.chords[pc.chord as usize]);
        }
        let trees = self.trees();
        if mask.0 & self.present == self.present {
            return trees
                .all
                .nearest_neighbor(q)
                .map(|pc| &self.chords[pc.chord as usize]);
        }
        let mut best: Option<(&Piece, f64)> = None;
        for (t, tree) in &trees.by_type {
            if !t.intersects(mask) {
                continue;
            }
            if let Some(pc) = tree.nearest_neighbor(q) {
                let d = pc.distance_2(&q);
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((pc, d));
                }
            }
        }
        best.map(|(pc, _)| &self.chords[pc.chord as usize])
    }

    /// Chords of one lane, (s_start, s_end), for diagnostics.
    pub(crate) fn chords_of(&self, lane: u32) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self
            .chords
            .iter()
            .filter(|s| s.lane == lane)
            .map(|s| (s.s_start, s.s_end))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }

    pub(crate) fn len(&self) -> usize {
        self.chords.len()
    }
}

/// The chords of every lane of one section. All lanes on one side of the centre line are
/// walked at the same s values (libcarla steps each from its start by 1 m), so the road pose
/// and the running lane widths are evaluated once per step for the whole side.
fn section_segments(map: &Map, ri: usize, si: usize, out: &mut Vec<Segment>) {
    let f = &map.section_first_lane[ri];
    let (lo, hi) = (f[si], f[si + 1]);
    if lo == hi {
        return;
    }
    let road = &map.odr.roads[ri];
    for right in [true, false] {
        // Lanes of this side, from the centre outwards.
        let mut side: Vec<u32> = (lo..hi)
            .filter(|&k| (map.lanes[k as usize].lane_id < 0) == right)
            .collect();
        if right {
            side.reverse();
        }
        let Some(&k0) = side.first() else { continue };
        let l0 = &map.lanes[k0 as usize];
        let (s0, s1) = (l0.s0, l0.s1);
        let start = if right {
            s0 + 10.0 * EPSILON
        } else {
            s1 - 10.0 * EPSILON
        };
        let remaining = |s: f64| if right { s1 - s } else { s - s0 };
        let advance = |s: f64, d: f64| {
            if right {
                s + d - EPSILON
            } else {
                s - d + EPSILON
            }
        };
        if map.lane_is_straight(l0) {
            let d = remaining(start) - MICRO;
            if d < MICRO {
                continue;
            }
            let s2 = advance(start, d);
            for &k in &side {
                let li = &map.lanes[k as usize];
                out.push(Segment {
                    a: map.lane_point_dir(li, start).0,
                    b: map.lane_point_dir(li, s2).0,
                    lane: k,
                    s_start: start,
                    s_end: s2,
                });
            }
            continue;
        }
        let sec = &road.sections[si];
        let raws: Vec<usize> = side
            .iter()
            .map(|&k| map.lanes[k as usize].raw_index as usize)
            .collect();
        let n = side.len();
        let sign = if right { -1.0 } else { 1.0 };
        // One step: the road pose and, per lane, its lateral t and centre heading.
        let mut ts = vec![0.0; n];
        let mut heads = vec![0.0; n];
        let eval = |s: f64, ts: &mut [f64], heads: &mut [f64]| {
            let p = road_pose(road, s);
            let ds = s - sec.s;
            let (mut acc, mut dacc) = (0.0, 0.0);
            for (i, &raw) in raws.iter().enumerate() {
                let lane = &sec.lanes[raw];
                let (w, dw) = match record_at(&lane.widths, ds, |c| c.s0) {
                    Some(j) => (lane.widths[j].eval(ds), lane.widths[j].deriv(ds)),
                    None => (0.0, 0.0),
                };
                ts[i] = sign * (acc + 0.5 * w);
                heads[i] = p.hdg + sign * (dacc + 0.5 * dw) + p.d_offset;
                acc += w;
                dacc += dw;
            }
            p
        };
        // Chord ends in single precision, as libcarla's tree stores them.
        let point = |p: &crate::queries::RoadPose, t: f64| {
            let (sh, ch) = p.hdg.sin_cos();
            let (x, y) = (p.x - t * sh, p.y + t * ch);
            [x as f32 as f64, -y as f32 as f64, p.z as f32 as f64]
        };
        // libcarla compares forward vectors (pitch = slope taken in radians); on flat
        // ground that is the heading difference, no trigonometry needed.
        let turned = |h0: f64, z0: f64, h1: f64, z1: f64| {
            if z0 == 0.0 && z1 == 0.0 {
                let d = (h1 - h0).rem_euclid(std::f64::consts::TAU);
                d.min(std::f64::consts::TAU - d) > ANGLE_THRESHOLD
            } else {
                let (s0, c0) = h0.sin_cos();
                let (s1, c1) = h1.sin_cos();
                let (sp0, cp0) = z0.sin_cos();
                let (sp1, cp1) = z1.sin_cos();
                let v0 = [cp0 * c0, cp0 * s0, sp0];
                let v1 = [cp1 * c1, cp1 * s1, sp1];
                dot(&v0, &v1) < cos_threshold()
            }
        };
        let p0 = eval(start, &mut ts, &mut heads);
        // Per lane: chord start (s, point, heading, slope).
        let mut cur: Vec<(f64, [f64; 3], f64, f64)> = (0..n)
            .map(|i| (start, point(&p0, ts[i]), heads[i], p0.slope))
            .collect();
        let mut next_s = start;
        loop {
            let d = MIN_DELTA_S.min(remaining(next_s) - MICRO);
            if d < MICRO {
                let p = eval(next_s, &mut ts, &mut heads);
                for i in 0..n {
                    out.push(Segment {
                        a: cur[i].1,
                        b: point(&p, ts[i]),
                        lane: side[i],
                        s_start: cur[i].0,
                        s_end: next_s,
                    });
                }
                break;
            }
            next_s = advance(next_s, d);
            let p = eval(next_s, &mut ts, &mut heads);
            for i in 0..n {
                if turned(cur[i].2, cur[i].3, heads[i], p.slope)
                    || (cur[i].0 - next_s).abs() > MAX_SEGMENT_LENGTH
                {
                    let b = point(&p, ts[i]);
                    out.push(Segment {
                        a: cur[i].1,
                        b,
                        lane: side[i],
                        s_start: cur[i].0,
                        s_end: next_s,
                    });
                    cur[i] = (next_s, b, heads[i], p.slope);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::dist2;
    use crate::{LaneType, Location};

    #[test]
    fn grid_and_trees_agree_on_distance() {
        let m = crate::Map::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/maps/Town01.xodr"
        ))
        .unwrap();
        let idx = &m.index;
        assert!(idx
            .chords
            .iter()
            .all(|c| c.a.iter().chain(c.b.iter()).all(|v| v.is_finite())));
        for i in 0..400 {
            let q = [
                -20.0 + (i % 20) as f64 * 22.0,
                -20.0 + (i / 20) as f64 * 18.0,
                0.0,
            ];
            for mask in [LaneType::DRIVING, LaneType::SIDEWALK, LaneType::ANY] {
                let tree = idx
                    .trees()
                    .by_type
                    .iter()
                    .filter(|(t, _)| t.intersects(mask))
                    .filter_map(|(_, t)| t.nearest_neighbor(q).map(|p| dist2(&p.a, &p.b, &q)))
                    .fold(f64::MAX, f64::min);
                if let Some(Some(p)) = idx.grid.nearest(&q, mask.0) {
                    let d = dist2(&p.a, &p.b, &q);
                    assert!(
                        (d - tree).abs() < 1e-9,
                        "{q:?} {mask:?}: grid {d} tree {tree}"
                    );
                }
                let loc = Location::new(q[0], q[1], q[2]);
                assert!(idx.nearest(&loc, mask).is_some());
            }
        }
    }
}
