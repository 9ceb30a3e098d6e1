//! Spatial index over lane-centre segments, built as libcarla builds its segment R-tree
//! (so that `get_waypoint` lands where CARLA's does): each lane is cut into chords where
//! its heading has turned by more than 1.8 degrees (every 1 m tested), straight lanes are one
//! chord. Nearest chord in 3-D, then the along-chord distance (2-D) is walked on the lane.

use rstar::{PointDistance, RTree, RTreeObject, AABB};

use crate::map::Map;
use crate::queries::EPSILON;
use crate::types::{LaneType, Location, Transform};

/// One chord of a lane centre between two waypoint s values.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub lane: u32,
    pub s_start: f64,
    pub s_end: f64,
    /// Last chord of its lane (no chord of the same lane starts at its end).
    pub last: bool,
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

/// Chord ends in single precision, as libcarla stores them: near-ties between coincident
/// lane ends then resolve the same way more often.
fn pt(t: &Transform) -> [f64; 3] {
    let l = t.location;
    [l.x as f32 as f64, l.y as f32 as f64, l.z as f32 as f64]
}

fn angle_between(a: &Transform, b: &Transform) -> f64 {
    let (fa, fb) = (a.forward(), b.forward());
    let dot = fa.x * fb.x + fa.y * fb.y + fa.z * fb.z;
    dot.clamp(-1.0, 1.0).acos()
}

impl SpatialIndex {
    pub(crate) fn build(map: &Map) -> SpatialIndex {
        let mut by_type: Vec<(LaneType, Vec<Segment>)> = Vec::new();
        for (k, li) in map.lanes.iter().enumerate() {
            let k = k as u32;
            let segs = match by_type.iter().position(|(t, _)| *t == li.lane_type) {
                Some(i) => &mut by_type[i].1,
                None => {
                    by_type.push((li.lane_type, Vec::new()));
                    &mut by_type.last_mut().unwrap().1
                }
            };
            lane_segments(map, k, segs);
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

/// The s left to the lane's end in its driving direction.
fn remaining(map: &Map, k: u32, s: f64) -> f64 {
    let l = &map.lanes[k as usize];
    if l.lane_id <= 0 {
        l.s1 - s
    } else {
        s - l.s0
    }
}

/// Same-lane advance as libcarla's `GetNext` when the distance fits in the lane.
fn advance(map: &Map, k: u32, s: f64, d: f64) -> f64 {
    if map.lanes[k as usize].lane_id <= 0 {
        s + d - EPSILON
    } else {
        s - d + EPSILON
    }
}

fn lane_segments(map: &Map, k: u32, out: &mut Vec<Segment>) {
    let li = &map.lanes[k as usize];
    let start = if li.lane_id <= 0 {
        li.s0 + 10.0 * EPSILON
    } else {
        li.s1 - 10.0 * EPSILON
    };
    let tf = |s: f64| map.lane_transform(li, s).0;
    let push = |out: &mut Vec<Segment>, a: &Transform, b: &Transform, sa: f64, sb: f64| {
        out.push(Segment {
            a: pt(a),
            b: pt(b),
            lane: k,
            s_start: sa,
            s_end: sb,
            last: false,
        })
    };
    let first = out.len();
    let mut cur_s = start;
    let mut cur_t = tf(cur_s);
    if map.lane_is_straight(li) {
        let d = remaining(map, k, cur_s) - MICRO;
        if d < MICRO {
            return;
        }
        let s2 = advance(map, k, cur_s, d);
        push(out, &cur_t, &tf(s2), cur_s, s2);
        out.last_mut().unwrap().last = true;
        return;
    }
    let mut next_s = cur_s;
    loop {
        let d = MIN_DELTA_S.min(remaining(map, k, next_s) - MICRO);
        if d < MICRO {
            push(out, &cur_t, &tf(next_s), cur_s, next_s);
            break;
        }
        next_s = advance(map, k, next_s, d);
        let next_t = tf(next_s);
        if angle_between(&cur_t, &next_t) > ANGLE_THRESHOLD || (cur_s - next_s).abs() > MAX_SEGMENT_LENGTH {
            push(out, &cur_t, &next_t, cur_s, next_s);
            cur_s = next_s;
            cur_t = next_t;
        }
    }
    if out.len() > first {
        out.last_mut().unwrap().last = true;
    }
}
