//! Spatial index over lane-centre segments, built as libcarla builds its segment R-tree
//! (so that `get_waypoint` lands where CARLA's does): each lane is cut into chords where
//! its heading has turned by more than 1.8 degrees (every 1 m tested), straight lanes are one
//! chord. Nearest chord in 3-D, then the along-chord distance (2-D) is walked on the lane.
//!
//! Memory: the chords are the only geometry kept (their ends are single precision, as in
//! libcarla's tree, so they are stored as f32 without loss); the grids list chord indices per
//! cell, and the 4 m pieces that decide which cells a chord touches are recomputed, never
//! stored. A 10 km town has ~0.44 M chords and ~1.8 M pieces.

use std::sync::OnceLock;

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::map::Map;
use crate::model::record_at;
use crate::queries::{road_pose, EPSILON};
use crate::types::{LaneType, Location};

/// One chord of a lane centre between two waypoint s values.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    /// Chord ends, CARLA frame (already rounded to f32 when computed).
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub lane: u32,
    pub s_start: f64,
    pub s_end: f64,
}

/// A piece (at most `PIECE_M` long) of a chord: what the R-trees hold, and what decides the
/// grid cells a chord is listed in. Long chords (straight lanes are one chord) would have
/// huge boxes and defeat the tree's pruning; the nearest piece lies on the nearest chord, at
/// the same distance.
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

#[inline]
fn f64x3(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

/// A point whose coordinates are already f32 values, stored as f32 (lossless).
#[inline]
fn f32x3(p: [f64; 3]) -> [f32; 3] {
    debug_assert!(p.iter().all(|&v| v as f32 as f64 == v || !v.is_finite()));
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

impl Segment {
    /// The chord's ends in f64.
    #[inline]
    fn ends(&self) -> ([f64; 3], [f64; 3]) {
        (f64x3(self.a), f64x3(self.b))
    }

    /// Squared 3-D distance from p to the chord.
    #[inline]
    fn dist2(&self, p: &[f64; 3]) -> f64 {
        let (a, b) = self.ends();
        dist2(&a, &b, p)
    }

    /// Calls `f(a, b)` for each piece of the chord, in order (the last piece ends exactly at
    /// `b`).
    fn pieces(&self, mut f: impl FnMut([f64; 3], [f64; 3])) {
        let (a, b) = self.ends();
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        let n = ((len / PIECE_M).ceil() as usize).max(1);
        let lerp = |t: f64| {
            if t >= 1.0 {
                return b;
            }
            [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ]
        };
        for j in 0..n {
            f(lerp(j as f64 / n as f64), lerp((j + 1) as f64 / n as f64));
        }
    }

    /// libcarla's along-segment distance of p's projection, in the ground plane, clamped.
    pub fn along_2d(&self, p: &Location) -> f64 {
        let (a, b) = self.ends();
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        if l2 == 0.0 {
            return 0.0;
        }
        let t = ((p.x - a[0]) * dx + (p.y - a[1]) * dy) / l2;
        t.clamp(0.0, 1.0) * l2.sqrt()
    }
}

/// A uniform grid over all chords, one per lane type present (a type filter then costs one
/// grid walk, not a scan), and R-trees as the fallback for far queries.
#[derive(Debug, Default)]
pub(crate) struct SpatialIndex {
    chords: Vec<Segment>,
    /// Lane-type bits of each chord's lane.
    types: Vec<u32>,
    /// R-trees (per lane type, and one over every piece), built on the first query the
    /// grid cannot answer: far-from-lane queries are rare, and the build stays cheap.
    trees: OnceLock<Trees>,
    present: u32,
    /// Grid over every chord, and one per lane type present (a driving query then scans
    /// driving chords only).
    grid: Grid,
    type_grids: Vec<(u32, Grid)>,
}

#[derive(Debug)]
struct Trees {
    by_type: Vec<(LaneType, RTree<Piece>)>,
    all: RTree<Piece>,
}

/// Uniform 2-D grid over the chords: answers near-lane queries (the per-tick case) by
/// scanning a few cells; farther queries fall back to the R-trees. Same answer either way:
/// the nearest chord in 3-D (ties may resolve differently). A cell lists each chord one of
/// whose pieces' boxes meets it.
///
/// Cells are grouped in blocks of 8x8; only blocks that hold a chord have a cell table, so
/// the grid's size follows the lane network's footprint, not the town's bounding box (a
/// 10 km town's driving lanes meet a third of its blocks and a tenth of its cells).
#[derive(Debug, Default)]
struct Grid {
    x0: f64,
    y0: f64,
    nx: i64,
    ny: i64,
    /// Blocks per row.
    nbx: i64,
    /// Per block: the index of its cell table, `EMPTY` for a block without chords.
    blocks: Vec<u32>,
    /// Cell tables, `BLOCK * BLOCK` entries per occupied block (cells row-major in the
    /// block), then one end entry: cell k of the tables holds `items[starts[k]..starts[k +
    /// 1]]` (chord indices, ascending). Items are stored in table order, so a block's last
    /// cell ends where the next table begins.
    starts: Vec<u32>,
    items: Vec<u32>,
}

/// Cells per block side (a power of two).
const BLOCK: i64 = 8;
const BLOCK_CELLS: usize = (BLOCK * BLOCK) as usize;
const EMPTY: u32 = u32::MAX;

const CELL_M: f64 = 5.0;
/// Rings scanned before falling back to the R-trees (~ 8 cells = 40 m).
const MAX_RINGS: i64 = 8;

impl Grid {
    /// A grid over the chords whose type bits equal `only` (any chord with `None`).
    fn build(chords: &[Segment], types: &[u32], only: Option<u32>) -> Grid {
        let keep = |i: usize| only.is_none_or(|t| types[i] == t);
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        let mut any = false;
        for (i, c) in chords.iter().enumerate() {
            if !keep(i) {
                continue;
            }
            any = true;
            let (a, b) = c.ends();
            x0 = x0.min(a[0].min(b[0]));
            y0 = y0.min(a[1].min(b[1]));
            x1 = x1.max(a[0].max(b[0]));
            y1 = y1.max(a[1].max(b[1]));
        }
        if !any {
            return Grid::default();
        }
        let nx = ((x1 - x0) / CELL_M).floor() as i64 + 1;
        let ny = ((y1 - y0) / CELL_M).floor() as i64 + 1;
        let cell = |v: f64, o: f64, n: i64| (((v - o) / CELL_M).floor() as i64).clamp(0, n - 1);
        // The distinct cells the pieces of chord `c` touch, into `cells`.
        let cells_of = |c: &Segment, cells: &mut Vec<u32>| {
            cells.clear();
            c.pieces(|a, b| {
                let (cx0, cx1) = (cell(a[0].min(b[0]), x0, nx), cell(a[0].max(b[0]), x0, nx));
                let (cy0, cy1) = (cell(a[1].min(b[1]), y0, ny), cell(a[1].max(b[1]), y0, ny));
                for cy in cy0..=cy1 {
                    for cx in cx0..=cx1 {
                        cells.push((cy * nx + cx) as u32);
                    }
                }
            });
            cells.sort_unstable();
            cells.dedup();
        };
        let nbx = (nx + BLOCK - 1) / BLOCK;
        let nby = (ny + BLOCK - 1) / BLOCK;
        // A cell's rank: its position when cells are ordered block by block.
        let rank = |k: u32| {
            let (cx, cy) = (k as i64 % nx, k as i64 / nx);
            let b = (cy / BLOCK) * nbx + cx / BLOCK;
            b as usize * BLOCK_CELLS + ((cy % BLOCK) * BLOCK + cx % BLOCK) as usize
        };
        // Counts per ranked cell (dense, during the build only), then prefix sums.
        let mut cells = Vec::new();
        let mut counts = vec![0u32; (nbx * nby) as usize * BLOCK_CELLS + 1];
        for (i, c) in chords.iter().enumerate() {
            if keep(i) {
                cells_of(c, &mut cells);
                for &k in &cells {
                    counts[rank(k) + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; *counts.last().unwrap() as usize];
        for (i, c) in chords.iter().enumerate() {
            if keep(i) {
                cells_of(c, &mut cells);
                for &k in &cells {
                    let r = rank(k);
                    items[fill[r] as usize] = i as u32;
                    fill[r] += 1;
                }
            }
        }
        drop(fill);
        // Keep the cell tables of occupied blocks only.
        let mut blocks = vec![EMPTY; (nbx * nby) as usize];
        let mut starts = Vec::new();
        for (b, slot) in blocks.iter_mut().enumerate() {
            let t = &counts[b * BLOCK_CELLS..=(b + 1) * BLOCK_CELLS];
            if t[BLOCK_CELLS] > t[0] {
                *slot = (starts.len() / BLOCK_CELLS) as u32;
                starts.extend_from_slice(&t[..BLOCK_CELLS]);
            }
        }
        starts.push(items.len() as u32);
        starts.shrink_to_fit();
        Grid {
            x0,
            y0,
            nx,
            ny,
            nbx,
            blocks,
            starts,
            items,
        }
    }

    /// The chords listed in cell (cx, cy), inside the grid.
    #[inline]
    fn cell(&self, cx: i64, cy: i64) -> &[u32] {
        let t = self.blocks[((cy / BLOCK) * self.nbx + cx / BLOCK) as usize];
        if t == EMPTY {
            return &[];
        }
        let k = t as usize * BLOCK_CELLS + ((cy % BLOCK) * BLOCK + cx % BLOCK) as usize;
        &self.items[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// Nearest chord whose type bits meet `mask`, if certain within `MAX_RINGS` rings.
    fn nearest(
        &self,
        chords: &[Segment],
        types: &[u32],
        q: &[f64; 3],
        mask: u32,
    ) -> Option<Option<u32>> {
        if self.items.is_empty() {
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
                        for &i in self.cell(x, y) {
                            if types[i as usize] & mask == 0 {
                                continue;
                            }
                            // The chord's distance is its nearest piece's: a chord listed
                            // here is measured whole, which can only lower `best` to a true
                            // distance.
                            let d = chords[i as usize].dist2(q);
                            if best.is_none_or(|(bi, bd)| d < bd || (d == bd && i < bi)) {
                                best = Some((i, d));
                            }
                        }
                    }
                    // Inner rows of the ring: only its two end cells.
                    x += if edge || r == 0 { 1 } else { 2 * r };
                }
            }
            // Any chord with no piece inside the (2r+1)^2 block is at least `lb` away (2-D
            // bound); every chord with one inside was measured.
            let bx0 = self.x0 + (cx - r) as f64 * CELL_M;
            let bx1 = self.x0 + (cx + r + 1) as f64 * CELL_M;
            let by0 = self.y0 + (cy - r) as f64 * CELL_M;
            let by1 = self.y0 + (cy + r + 1) as f64 * CELL_M;
            let lb = (q[0] - bx0).min(bx1 - q[0]).min(q[1] - by0).min(by1 - q[1]);
            let covered =
                cx - r <= 0 && cy - r <= 0 && cx + r >= self.nx - 1 && cy + r >= self.ny - 1;
            if let Some((i, d)) = best {
                if covered || (lb > 0.0 && d <= lb * lb) {
                    return Some(Some(i));
                }
            } else if covered {
                return Some(None);
            }
        }
        None
    }

    fn heap_bytes(&self) -> usize {
        (self.blocks.capacity() + self.starts.capacity() + self.items.capacity()) * 4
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
        let types: Vec<u32> = segs
            .iter()
            .map(|s| map.lanes[s.lane as usize].lane_type.0)
            .collect();
        let present = types.iter().fold(0, |a, &t| a | t);
        let type_grids = (0..32)
            .map(|bit| 1u32 << bit)
            .filter(|tb| present & tb != 0)
            .map(|tb| (tb, Grid::build(&segs, &types, Some(tb))))
            .collect();
        SpatialIndex {
            grid: Grid::build(&segs, &types, None),
            chords: segs,
            types,
            trees: OnceLock::new(),
            present,
            type_grids,
        }
    }

    fn trees(&self) -> &Trees {
        self.trees.get_or_init(|| {
            let mut by_type: Vec<(LaneType, Vec<Piece>)> = Vec::new();
            let mut all = Vec::new();
            for (ci, (c, &t)) in self.chords.iter().zip(&self.types).enumerate() {
                let i = match by_type.iter().position(|(x, _)| x.0 == t) {
                    Some(i) => i,
                    None => {
                        by_type.push((LaneType(t), Vec::new()));
                        by_type.len() - 1
                    }
                };
                c.pieces(|a, b| {
                    let p = Piece {
                        a,
                        b,
                        chord: ci as u32,
                    };
                    all.push(p.clone());
                    by_type[i].1.push(p);
                });
            }
            Trees {
                by_type: by_type
                    .into_iter()
                    .map(|(t, v)| (t, RTree::bulk_load(v)))
                    .collect(),
                all: RTree::bulk_load(all),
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
        let (chords, types) = (&self.chords[..], &self.types[..]);
        if wanted.is_power_of_two() {
            if let Some((_, g)) = self.type_grids.iter().find(|(t, _)| *t == wanted) {
                if let Some(hit) = g.nearest(chords, types, &q, mask.0) {
                    return hit.map(|c| &chords[c as usize]);
                }
            }
        } else if let Some(hit) = self.grid.nearest(chords, types, &q, mask.0) {
            return hit.map(|c| &chords[c as usize]);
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

    /// Heap bytes held, by part (the lazily built R-trees count once built).
    pub(crate) fn heap_bytes(&self) -> Vec<(&'static str, usize)> {
        let trees = self.trees.get().map_or(0, |t| {
            let n = t.all.size() + t.by_type.iter().map(|(_, r)| r.size()).sum::<usize>();
            // Leaves plus roughly one node's worth of pointers again.
            n * (std::mem::size_of::<Piece>() + 16)
        });
        vec![
            (
                "index chords",
                self.chords.capacity() * std::mem::size_of::<Segment>() + self.types.capacity() * 4,
            ),
            (
                "index grids",
                self.grid.heap_bytes()
                    + self
                        .type_grids
                        .iter()
                        .map(|(_, g)| g.heap_bytes())
                        .sum::<usize>(),
            ),
            ("index R-trees (lazy)", trees),
        ]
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
                    a: f32x3(map.lane_point_dir(li, start).0),
                    b: f32x3(map.lane_point_dir(li, s2).0),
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
                        a: f32x3(cur[i].1),
                        b: f32x3(point(&p, ts[i])),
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
                        a: f32x3(cur[i].1),
                        b: f32x3(b),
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
                if let Some(Some(c)) = idx.grid.nearest(&idx.chords, &idx.types, &q, mask.0) {
                    let d = idx.chords[c as usize].dist2(&q);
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

    #[test]
    fn chords_are_listed_in_every_cell_their_pieces_touch() {
        let m = crate::Map::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/maps/Town02.xodr"
        ))
        .unwrap();
        let idx = &m.index;
        let g = &idx.grid;
        for (ci, c) in idx.chords.iter().enumerate().step_by(7) {
            c.pieces(|a, b| {
                for p in [a, b] {
                    let cx = (((p[0] - g.x0) / super::CELL_M).floor() as i64).clamp(0, g.nx - 1);
                    let cy = (((p[1] - g.y0) / super::CELL_M).floor() as i64).clamp(0, g.ny - 1);
                    assert!(
                        g.cell(cx, cy).contains(&(ci as u32)),
                        "chord {ci} missing in cell {cx},{cy}"
                    );
                }
            });
        }
    }
}
