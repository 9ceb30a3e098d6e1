//! Spatial index over lane-centre segments, built as libcarla builds its segment R-tree
//! (so that `get_waypoint` lands where CARLA's does): each lane is cut into chords where
//! its heading has turned by more than 1.8 degrees (every 1 m tested), straight lanes are one
//! chord. Nearest chord in 3-D, then the along-chord distance (2-D) is walked on the lane.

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

impl RTreeObject for Segment {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a, self.b)
    }
}

impl Segment {
    /// Squared 3-D distance from p to the chord.
    fn dist2(&self, p: &[f64; 3]) -> f64 {
        let d = [self.b[0] - self.a[0], self.b[1] - self.a[1], self.b[2] - self.a[2]];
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

impl PointDistance for Segment {
    fn distance_2(&self, p: &[f64; 3]) -> f64 {
        self.dist2(p)
    }
}

/// One R-tree per lane type present (a type filter then costs one tree walk, not a scan).
#[derive(Debug, Default)]
pub(crate) struct SpatialIndex {
    trees: Vec<(LaneType, RTree<Segment>)>,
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
        let mut segs = Vec::new();
        for (ri, road) in map.odr.roads.iter().enumerate() {
            for si in 0..road.sections.len() {
                section_segments(map, ri, si, &mut segs);
            }
        }
        // One tree per lane type present.
        let mut by_type: Vec<(LaneType, Vec<Segment>)> = Vec::new();
        for s in segs {
            let lt = map.lanes[s.lane as usize].lane_type;
            match by_type.iter().position(|(t, _)| *t == lt) {
                Some(i) => by_type[i].1.push(s),
                None => by_type.push((lt, vec![s])),
            }
        }
        SpatialIndex {
            trees: by_type
                .into_iter()
                .map(|(t, v)| (t, RTree::bulk_load(v)))
                .collect(),
        }
    }

    /// Nearest segment of a lane whose type intersects `mask`.
    pub(crate) fn nearest(&self, p: &Location, mask: LaneType) -> Option<&Segment> {
        let q = [p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64];
        let mut best: Option<(&Segment, f64)> = None;
        for (t, tree) in &self.trees {
            if !t.intersects(mask) {
                continue;
            }
            if let Some(s) = tree.nearest_neighbor(q) {
                let d = s.dist2(&q);
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((s, d));
                }
            }
        }
        best.map(|(s, _)| s)
    }

    /// Chords of one lane, (s_start, s_end), for diagnostics.
    pub(crate) fn chords_of(&self, lane: u32) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self
            .trees
            .iter()
            .flat_map(|(_, t)| t.iter())
            .filter(|s| s.lane == lane)
            .map(|s| (s.s_start, s.s_end))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }

    pub(crate) fn len(&self) -> usize {
        self.trees.iter().map(|(_, t)| t.size()).sum()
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
        let start = if right { s0 + 10.0 * EPSILON } else { s1 - 10.0 * EPSILON };
        let remaining = |s: f64| if right { s1 - s } else { s - s0 };
        let advance = |s: f64, d: f64| if right { s + d - EPSILON } else { s - d + EPSILON };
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
        let mut pts = vec![[0.0; 3]; n];
        let mut dirs = vec![[0.0; 3]; n];
        // Per lane: chord start (s, point, tangent).
        let mut cur: Vec<(f64, [f64; 3], [f64; 3])> = Vec::with_capacity(n);
        let eval = |s: f64, pts: &mut [[f64; 3]], dirs: &mut [[f64; 3]]| {
            let p = road_pose(road, s);
            let ds = s - sec.s;
            let (sh, ch) = p.hdg.sin_cos();
            let (sp, cp) = if p.slope == 0.0 { (0.0, 1.0) } else { p.slope.sin_cos() };
            let sign = if right { -1.0 } else { 1.0 };
            let (mut acc, mut dacc) = (0.0, 0.0);
            for (i, &raw) in raws.iter().enumerate() {
                let lane = &sec.lanes[raw];
                let (w, dw) = match record_at(&lane.widths, ds, |c| c.s0) {
                    Some(j) => (lane.widths[j].eval(ds), lane.widths[j].deriv(ds)),
                    None => (0.0, 0.0),
                };
                let t = sign * (acc + 0.5 * w);
                let dt = sign * (dacc + 0.5 * dw);
                acc += w;
                dacc += dw;
                let (x, y) = (p.x - t * sh, p.y + t * ch);
                pts[i] = [x as f32 as f64, -y as f32 as f64, p.z as f32 as f64];
                let (sy, cy) = (p.hdg + dt + p.d_offset).sin_cos();
                dirs[i] = [cp * cy, cp * sy, sp];
            }
        };
        eval(start, &mut pts, &mut dirs);
        for i in 0..n {
            cur.push((start, pts[i], dirs[i]));
        }
        let cos_max = cos_threshold();
        let mut next_s = start;
        loop {
            let d = MIN_DELTA_S.min(remaining(next_s) - MICRO);
            if d < MICRO {
                eval(next_s, &mut pts, &mut dirs);
                for i in 0..n {
                    out.push(Segment {
                        a: cur[i].1,
                        b: pts[i],
                        lane: side[i],
                        s_start: cur[i].0,
                        s_end: next_s,
                    });
                }
                break;
            }
            next_s = advance(next_s, d);
            eval(next_s, &mut pts, &mut dirs);
            for i in 0..n {
                if dot(&cur[i].2, &dirs[i]) < cos_max || (cur[i].0 - next_s).abs() > MAX_SEGMENT_LENGTH {
                    out.push(Segment {
                        a: cur[i].1,
                        b: pts[i],
                        lane: side[i],
                        s_start: cur[i].0,
                        s_end: next_s,
                    });
                    cur[i] = (next_s, pts[i], dirs[i]);
                }
            }
        }
    }
}
