//! The static layers (road, lane markings) as vector geometry, built once per map and culled
//! per frame with an R-tree. Memory grows with the vector map (a few tens of bytes per metre
//! of lane), never with the town's area: there is no raster of the town.
//!
//! Construction follows the original's cache builder: driving lanes sampled along their
//! driving direction, borders at +-lane_width/2 along the waypoint's right vector; road
//! polygons filled with the 5 px outline (0.25 m) added on each side; markings by road-mark
//! type (solid, broken = 1 m dash every 3 m, double lines 0.5 m further out), none inside
//! junctions.

use priboot_map::{LaneMarkingType, LaneType, Map};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

/// Sampling step along lanes, metres (the original walks 0.05 m; lanes here are smooth
/// curves, and 0.5 m chords deviate < 1.3 cm from a 10 m radius arc).
const STEP_M: f64 = 0.5;
/// Samples per road / solid-line polygon (20 m of lane): the culling granularity.
const CHUNK: usize = 40;
/// The original fills the road polygon and also strokes its outline 5 px wide.
const ROAD_OUTLINE_M: f64 = 0.25;
/// Lane markings are 1 px polylines: a 0.1 m strip.
const MARK_HALF_M: f64 = 0.05;
/// Second line of double markings, further out.
const DOUBLE_GAP_M: f64 = 0.5;
/// Broken lines repeat every 3 m (20 points of 0.05 m drawn, 40 skipped); the dashes
/// themselves are cut per frame (`scene.rs`).
const DASH_PERIOD_M: f64 = 3.0;
/// Vertices closer than this to the chord of their neighbours are dropped (0.2 px).
const SIMPLIFY_TOL_M: f64 = 0.02;

/// An index entry: the box of polygons `start..start + len`.
type Entry = GeomWithData<Rectangle<[f32; 2]>, (u32, u32)>;

/// Spatial-index granularity: consecutive polygons (e.g. the dashes of one line) share an
/// index entry while their joint box stays within this size and count.
const GROUP_SPAN_M: f32 = 25.0;
const GROUP_MAX: usize = 16;

/// A polygon: a range of `StaticLayers::points`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PolyRef {
    pub start: u32,
    pub len: u32,
}

/// Road and lane-marking polygons of one map, world frame (CARLA), with spatial indices.
pub struct StaticLayers {
    pub(crate) points: Vec<[f32; 2]>,
    pub(crate) road: Vec<PolyRef>,
    pub(crate) marks: Vec<PolyRef>,
    /// Broken lines: centre polylines (chunks of <= 20 m) and the distance from the start
    /// of each chunk to the previous dash start (mod 3 m).
    pub(crate) dashed: Vec<PolyRef>,
    pub(crate) dash_phase: Vec<f32>,
    road_index: RTree<Entry>,
    mark_index: RTree<Entry>,
    dash_index: RTree<Entry>,
}

/// One lane sample: centre, right vector, width.
#[derive(Clone, Copy)]
struct Sample {
    x: f64,
    y: f64,
    rx: f64,
    ry: f64,
    w: f64,
    left: LaneMarkingType,
    right: LaneMarkingType,
}

impl Sample {
    fn at(&self, off: f64) -> [f64; 2] {
        [self.x + off * self.rx, self.y + off * self.ry]
    }
}

/// Lines a marking type draws: (extra offset outwards, broken).
fn lines_of(kind: LaneMarkingType) -> &'static [(f64, bool)] {
    match kind {
        LaneMarkingType::Solid => &[(0.0, false)],
        LaneMarkingType::Broken => &[(0.0, true)],
        LaneMarkingType::SolidBroken => &[(0.0, true), (DOUBLE_GAP_M, false)],
        LaneMarkingType::BrokenSolid => &[(0.0, false), (DOUBLE_GAP_M, true)],
        LaneMarkingType::BrokenBroken => &[(0.0, true), (DOUBLE_GAP_M, true)],
        LaneMarkingType::SolidSolid => &[(0.0, false), (DOUBLE_GAP_M, false)],
        _ => &[],
    }
}

/// Greedy polyline simplification: keeps a vertex when skipping it would move the line by
/// more than `tol`.
fn simplify(pts: &[[f64; 2]], tol: f64, out: &mut Vec<[f64; 2]>) {
    let n = pts.len();
    if n <= 2 {
        out.extend_from_slice(pts);
        return;
    }
    out.push(pts[0]);
    let mut anchor = 0;
    let mut j = 2;
    while j < n {
        let (a, b) = (pts[anchor], pts[j]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy).max(1e-9);
        let ok = pts[anchor + 1..j]
            .iter()
            .all(|p| ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len <= tol);
        if !ok {
            anchor = j - 1;
            out.push(pts[anchor]);
        }
        j += 1;
    }
    out.push(pts[n - 1]);
}

struct Builder {
    points: Vec<[f32; 2]>,
    scratch_a: Vec<[f64; 2]>,
    scratch_b: Vec<[f64; 2]>,
    simp: Vec<[f64; 2]>,
}

impl Builder {
    /// The polygon between two sample runs: `a` offset by `fa`, then `b` offset by `fb`
    /// reversed.
    fn strip2(
        &mut self,
        a: &[Sample],
        b: &[Sample],
        fa: impl Fn(&Sample) -> f64,
        fb: impl Fn(&Sample) -> f64,
    ) -> PolyRef {
        self.scratch_a.clear();
        self.scratch_b.clear();
        self.scratch_a.extend(a.iter().map(|s| s.at(fa(s))));
        self.scratch_b.extend(b.iter().map(|s| s.at(fb(s))));
        let start = self.points.len() as u32;
        self.simp.clear();
        simplify(&self.scratch_a, SIMPLIFY_TOL_M, &mut self.simp);
        self.points
            .extend(self.simp.iter().map(|p| [p[0] as f32, p[1] as f32]));
        self.simp.clear();
        simplify(&self.scratch_b, SIMPLIFY_TOL_M, &mut self.simp);
        self.points
            .extend(self.simp.iter().rev().map(|p| [p[0] as f32, p[1] as f32]));
        PolyRef {
            start,
            len: self.points.len() as u32 - start,
        }
    }

    /// Adds the strip between offsets `lo` and `hi` (along the right vector) over `samples`
    /// as one polygon; returns it.
    fn strip(
        &mut self,
        samples: &[Sample],
        lo: impl Fn(&Sample) -> f64,
        hi: impl Fn(&Sample) -> f64,
    ) -> PolyRef {
        self.strip2(samples, samples, lo, hi)
    }
}

fn sample(map: &Map, lane: u32, s: f64) -> Sample {
    let wp = map.waypoint_on_lane(lane, s);
    let (sy, cy) = wp.transform.rotation.yaw.to_radians().sin_cos();
    Sample {
        x: wp.transform.location.x,
        y: wp.transform.location.y,
        rx: -sy,
        ry: cy,
        w: wp.lane_width,
        left: wp.left_marking,
        right: wp.right_marking,
    }
}

/// Road polygons: per lane section, one strip per run of adjacent driving lanes (the union
/// of the original's per-lane polygons with their 5 px outline), in chunks of 20 m.
fn road_polygons(map: &Map, b: &mut Builder, road: &mut Vec<PolyRef>) {
    let lanes = map.lanes();
    let mut g = 0;
    let mut lo_samples: Vec<Sample> = Vec::new();
    let mut hi_samples: Vec<Sample> = Vec::new();
    while g < lanes.len() {
        // Lanes of one section are contiguous in the flat table, ids ascending.
        let key = (lanes[g].road_index, lanes[g].section_index);
        let mut e = g;
        while e < lanes.len() && (lanes[e].road_index, lanes[e].section_index) == key {
            e += 1;
        }
        let mut a = g;
        while a < e {
            if lanes[a].lane_type != LaneType::DRIVING {
                a += 1;
                continue;
            }
            // Extend over neighbouring driving lanes (ids adjacent; -1 and 1 meet at 0).
            let mut z = a;
            while z + 1 < e && lanes[z + 1].lane_type == LaneType::DRIVING && {
                let (i0, i1) = (lanes[z].lane_id, lanes[z + 1].lane_id);
                i1 == i0 + 1 || (i0 == -1 && i1 == 1)
            } {
                z += 1;
            }
            let (lo, hi) = (&lanes[a], &lanes[z]);
            let (s0, s1) = (lo.s0, lo.s1);
            if s1.partial_cmp(&s0) == Some(std::cmp::Ordering::Greater) {
                let n = (((s1 - s0) / STEP_M).ceil() as usize).max(1);
                let at = |k: usize, i: usize| {
                    sample(map, k as u32, s0 + (s1 - s0) * i as f64 / n as f64)
                };
                lo_samples.clear();
                hi_samples.clear();
                lo_samples.extend((0..=n).map(|i| at(a, i)));
                hi_samples.extend((0..=n).map(|i| at(z, i)));
                // The border away from the run, along each lane's right vector: towards
                // lower ids is the right side for negative ids, the left side otherwise.
                let s_lo = if lo.lane_id < 0 { 1.0 } else { -1.0 };
                let s_hi = if hi.lane_id > 0 { 1.0 } else { -1.0 };
                let pad = |s: &Sample| 0.5 * s.w + ROAD_OUTLINE_M;
                let mut i = 0;
                while i < n {
                    let j = (i + CHUNK).min(n);
                    road.push(b.strip2(
                        &lo_samples[i..=j],
                        &hi_samples[i..=j],
                        |s| s_lo * pad(s),
                        |s| s_hi * pad(s),
                    ));
                    i = j;
                }
            }
            a = z + 1;
        }
        g = e;
    }
}

fn index(points: &[[f32; 2]], polys: &[PolyRef]) -> RTree<Entry> {
    let bbox = |p: &PolyRef| {
        let pts = &points[p.start as usize..(p.start + p.len) as usize];
        let mut lo = [f32::INFINITY; 2];
        let mut hi = [f32::NEG_INFINITY; 2];
        for q in pts {
            lo = [lo[0].min(q[0]), lo[1].min(q[1])];
            hi = [hi[0].max(q[0]), hi[1].max(q[1])];
        }
        (lo, hi)
    };
    let mut entries = Vec::new();
    let mut i = 0;
    while i < polys.len() {
        let (mut lo, mut hi) = bbox(&polys[i]);
        let mut j = i + 1;
        while j < polys.len() && j - i < GROUP_MAX {
            let (l, h) = bbox(&polys[j]);
            let nl = [lo[0].min(l[0]), lo[1].min(l[1])];
            let nh = [hi[0].max(h[0]), hi[1].max(h[1])];
            if nh[0] - nl[0] > GROUP_SPAN_M || nh[1] - nl[1] > GROUP_SPAN_M {
                break;
            }
            (lo, hi) = (nl, nh);
            j += 1;
        }
        entries.push(GeomWithData::new(
            Rectangle::from_corners(lo, hi),
            (i as u32, (j - i) as u32),
        ));
        i = j;
    }
    RTree::bulk_load(entries)
}

impl StaticLayers {
    /// Builds the road and marking geometry of every driving lane of `map`.
    pub fn build(map: &Map) -> StaticLayers {
        let mut b = Builder {
            points: Vec::new(),
            scratch_a: Vec::new(),
            scratch_b: Vec::new(),
            simp: Vec::new(),
        };
        let mut road = Vec::new();
        let mut marks = Vec::new();
        let mut dashed = Vec::new();
        let mut dash_phase = Vec::new();
        let mut samples: Vec<Sample> = Vec::new();
        road_polygons(map, &mut b, &mut road);
        for (k, li) in map.lanes().iter().enumerate() {
            if li.lane_type != LaneType::DRIVING
                || li.s1.partial_cmp(&li.s0) != Some(std::cmp::Ordering::Greater)
            {
                continue;
            }
            let k = k as u32;
            let len = li.s1 - li.s0;
            // s of a driving-direction distance d from the lane's start.
            let s_of = |d: f64| {
                if li.lane_id < 0 {
                    li.s0 + d
                } else {
                    li.s1 - d
                }
            };
            let n = ((len / STEP_M).ceil() as usize).max(1);
            samples.clear();
            samples.extend((0..=n).map(|i| sample(map, k, s_of(len * i as f64 / n as f64))));
            if li.junction_id >= 0 {
                continue; // render_lanes_on_junctions = False
            }
            for side in [-1.0f64, 1.0] {
                let kind_of = |s: &Sample| if side < 0.0 { s.left } else { s.right };
                let mut a = 0;
                while a <= n {
                    let kind = kind_of(&samples[a]);
                    let mut e = a;
                    while e < n && kind_of(&samples[e + 1]) == kind {
                        e += 1;
                    }
                    for &(extra, broken) in lines_of(kind) {
                        let centre = move |s: &Sample| side * (0.5 * s.w + extra);
                        let lo = move |s: &Sample| centre(s) - MARK_HALF_M;
                        let hi = move |s: &Sample| centre(s) + MARK_HALF_M;
                        if broken {
                            // Stored as the line's centre polyline in chunks with their dash
                            // phase; the dashes are cut per frame for the lines in view (a
                            // 10 km town has ~1M dashes: 4 vertices each would dominate).
                            b.scratch_a.clear();
                            b.scratch_a
                                .extend(samples[a..=e].iter().map(|s| s.at(centre(s))));
                            let line = std::mem::take(&mut b.scratch_a);
                            let mut dist = 0.0f64;
                            let mut i = 0;
                            let last = line.len() - 1;
                            while i < last {
                                let j = (i + CHUNK).min(last);
                                let start = b.points.len() as u32;
                                b.simp.clear();
                                simplify(&line[i..=j], SIMPLIFY_TOL_M, &mut b.simp);
                                b.points
                                    .extend(b.simp.iter().map(|p| [p[0] as f32, p[1] as f32]));
                                dashed.push(PolyRef {
                                    start,
                                    len: b.points.len() as u32 - start,
                                });
                                dash_phase.push(dist.rem_euclid(DASH_PERIOD_M) as f32);
                                for w in line[i..=j].windows(2) {
                                    dist += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                                }
                                i = j;
                            }
                            b.scratch_a = line;
                        } else {
                            let mut i = a;
                            while i < e {
                                let j = (i + CHUNK).min(e);
                                marks.push(b.strip(&samples[i..=j], lo, hi));
                                i = j;
                            }
                        }
                    }
                    a = e + 1;
                }
            }
        }
        let road_index = index(&b.points, &road);
        let mark_index = index(&b.points, &marks);
        let dash_index = index(&b.points, &dashed);
        b.points.shrink_to_fit();
        road.shrink_to_fit();
        marks.shrink_to_fit();
        dashed.shrink_to_fit();
        dash_phase.shrink_to_fit();
        StaticLayers {
            points: b.points,
            road,
            marks,
            dashed,
            dash_phase,
            road_index,
            mark_index,
            dash_index,
        }
    }

    /// Polygons of (road, markings) whose boxes meet the world box `lo..hi`.
    pub(crate) fn query<'a>(
        &'a self,
        lo: [f64; 2],
        hi: [f64; 2],
    ) -> (
        impl Iterator<Item = PolyRef> + 'a,
        impl Iterator<Item = PolyRef> + 'a,
    ) {
        let env = AABB::from_corners([lo[0] as f32, lo[1] as f32], [hi[0] as f32, hi[1] as f32]);
        let road = self
            .road_index
            .locate_in_envelope_intersecting(env)
            .flat_map(move |e| &self.road[e.data.0 as usize..(e.data.0 + e.data.1) as usize])
            .copied();
        let marks = self
            .mark_index
            .locate_in_envelope_intersecting(env)
            .flat_map(move |e| &self.marks[e.data.0 as usize..(e.data.0 + e.data.1) as usize])
            .copied();
        (road, marks)
    }

    /// Broken-line chunks (centre polyline, dash phase) whose boxes meet `lo..hi`.
    pub(crate) fn dashed_in<'a>(
        &'a self,
        lo: [f64; 2],
        hi: [f64; 2],
    ) -> impl Iterator<Item = (&'a [[f32; 2]], f32)> + 'a {
        let env = AABB::from_corners([lo[0] as f32, lo[1] as f32], [hi[0] as f32, hi[1] as f32]);
        self.dash_index
            .locate_in_envelope_intersecting(env)
            .flat_map(move |e| e.data.0..e.data.0 + e.data.1)
            .map(move |i| {
                (
                    self.poly(self.dashed[i as usize]),
                    self.dash_phase[i as usize],
                )
            })
    }

    pub(crate) fn poly(&self, p: PolyRef) -> &[[f32; 2]] {
        &self.points[p.start as usize..(p.start + p.len) as usize]
    }

    /// Number of road polygons, marking polygons + broken-line chunks, and vertices.
    pub fn counts(&self) -> (usize, usize, usize) {
        (
            self.road.len(),
            self.marks.len() + self.dashed.len(),
            self.points.len(),
        )
    }

    /// Approximate heap bytes held (vertices, polygon tables, index entries).
    pub fn heap_bytes(&self) -> usize {
        let polys = self.road.capacity() + self.marks.capacity() + self.dashed.capacity() * 3 / 2;
        let entries = self.road_index.size() + self.mark_index.size() + self.dash_index.size();
        // Index nodes: about one per entry's worth of child pointers again.
        self.points.capacity() * 8 + polys * 8 + entries * (std::mem::size_of::<Entry>() + 16)
    }
}
