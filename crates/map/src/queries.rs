//! CARLA's map queries on a built [`Map`]: waypoints by (road, lane, s), next/previous,
//! generate_waypoints, topology, left/right lanes, speed limits.

use crate::map::{LaneInfo, Map, MapBounds};
use crate::model::{record_at, Road};
use crate::types::{
    LaneChange, LaneMarkingType, LaneType, Location, Rotation, Transform, Waypoint,
};

/// libcarla's epsilon for s bookkeeping (10 * f64::EPSILON), kept for identical boundaries.
pub(crate) const EPSILON: f64 = 10.0 * f64::EPSILON;

/// Road-level pose at s: reference point shifted by the lane offset, OpenDRIVE frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RoadPose {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// Heading of the reference line, radians.
    pub hdg: f64,
    /// dz/ds of the elevation.
    pub slope: f64,
    /// d(lane offset)/ds.
    pub d_offset: f64,
}

pub(crate) fn road_pose(road: &Road, s: f64) -> RoadPose {
    let s = s.clamp(0.0, road.length);
    let gi = record_at(&road.plan_view, s, |g| g.s).unwrap_or(0);
    let g = &road.plan_view[gi];
    let p = g.eval(s - g.s);
    let (offset, d_offset) = record_at(&road.lane_offsets, s, |c| c.s0)
        .map(|i| (road.lane_offsets[i].eval(s), road.lane_offsets[i].deriv(s)))
        .unwrap_or((0.0, 0.0));
    let (z, slope) = match record_at(&road.elevation, s, |c| c.s0) {
        Some(i) => (road.elevation[i].eval(s), road.elevation[i].deriv(s)),
        None => (0.0, 0.0),
    };
    let (sh, ch) = p.hdg.sin_cos();
    RoadPose {
        x: p.x - offset * sh,
        y: p.y + offset * ch,
        z,
        hdg: p.hdg,
        slope,
        d_offset,
    }
}

impl Map {
    /// Width of a raw lane of a section at road s (and its d/ds).
    fn raw_width(&self, road: &Road, si: usize, raw: usize, s: f64) -> (f64, f64) {
        let sec = &road.sections[si];
        let lane = &sec.lanes[raw];
        let ds = s - sec.s;
        match record_at(&lane.widths, ds, |c| c.s0) {
            Some(i) => (lane.widths[i].eval(ds), lane.widths[i].deriv(ds)),
            None => (0.0, 0.0),
        }
    }

    /// Lateral position (OpenDRIVE t from the offset reference line) of the lane centre,
    /// its width, and the d/ds of that t (for the yaw correction).
    pub(crate) fn lane_lateral(&self, li: &LaneInfo, s: f64) -> (f64, f64, f64) {
        let road = &self.odr.roads[li.road_index as usize];
        let si = li.section_index as usize;
        let lanes = &road.sections[si].lanes;
        let raw = li.raw_index as usize;
        let (mut t, mut dt) = (0.0, 0.0);
        // Sum the lanes between the centre lane and this one.
        let centre = lanes.partition_point(|l| l.id < 0);
        if li.lane_id < 0 {
            for k in (raw + 1)..centre {
                let (w, dw) = self.raw_width(road, si, k, s);
                t -= w;
                dt -= dw;
            }
        } else {
            let start = if centre < lanes.len() && lanes[centre].id == 0 {
                centre + 1
            } else {
                centre
            };
            for k in start..raw {
                let (w, dw) = self.raw_width(road, si, k, s);
                t += w;
                dt += dw;
            }
        }
        let (w, dw) = self.raw_width(road, si, raw, s);
        let sign = if li.lane_id < 0 { -1.0 } else { 1.0 };
        t += sign * 0.5 * w;
        dt += sign * 0.5 * dw;
        (t, w, dt)
    }

    /// CARLA transform of a lane centre at road s.
    pub(crate) fn lane_transform(&self, li: &LaneInfo, s: f64) -> (Transform, f64) {
        let road = &self.odr.roads[li.road_index as usize];
        let p = road_pose(road, s);
        let (t, w, dt) = self.lane_lateral(li, s);
        let dt = dt + p.d_offset;
        let (sh, ch) = p.hdg.sin_cos();
        let x = p.x - t * sh;
        let y = p.y + t * ch;
        let hdg_deg = p.hdg.to_degrees();
        let slope_deg = p.slope.to_degrees();
        // libcarla turns the heading by the lateral drift of the lane centre (dt/ds, taken
        // as radians) and flips yaw/pitch for lanes driving against s, without normalising.
        let (yaw, pitch) = if li.lane_id < 0 {
            (-(hdg_deg + dt.to_degrees()), slope_deg)
        } else {
            (180.0 - (hdg_deg + dt.to_degrees()), 360.0 - slope_deg)
        };
        let tr = Transform {
            location: Location::new(x, -y, p.z),
            rotation: Rotation {
                pitch,
                yaw,
                roll: 0.0,
            },
        };
        (tr, w)
    }

    /// Lane-centre point (CARLA frame) and a unit tangent at s, for chord building: the
    /// tangent is libcarla's forward vector up to a sign shared by the whole lane (angles
    /// between two of them are libcarla's), computed without degree round trips.
    pub(crate) fn lane_point_dir(&self, li: &LaneInfo, s: f64) -> ([f64; 3], [f64; 3]) {
        let road = &self.odr.roads[li.road_index as usize];
        let p = road_pose(road, s);
        let (t, _, dt) = self.lane_lateral(li, s);
        let (sh, ch) = p.hdg.sin_cos();
        let (x, y) = (p.x - t * sh, p.y + t * ch);
        let (sy, cy) = (p.hdg + dt + p.d_offset).sin_cos();
        // libcarla's pitch is the slope taken as an angle in radians.
        let (sp, cp) = if p.slope == 0.0 {
            (0.0, 1.0)
        } else {
            p.slope.sin_cos()
        };
        (
            [x as f32 as f64, -y as f32 as f64, p.z as f32 as f64],
            [cp * cy, cp * sy, sp],
        )
    }

    /// The road marks that border a lane at s: (outer = own record, inner = the record of
    /// the neighbour towards the centre lane).
    pub fn road_marks_at(
        &self,
        li: &LaneInfo,
        s: f64,
    ) -> (
        Option<&crate::model::RoadMark>,
        Option<&crate::model::RoadMark>,
    ) {
        let road = &self.odr.roads[li.road_index as usize];
        let sec = &road.sections[li.section_index as usize];
        let ds = s - sec.s;
        let mark = |raw: usize| {
            let l = &sec.lanes[raw];
            record_at(&l.road_marks, ds, |m| m.s_offset).map(|i| &l.road_marks[i])
        };
        let raw = li.raw_index as usize;
        let inner_id = if li.lane_id < 0 {
            li.lane_id + 1
        } else {
            li.lane_id - 1
        };
        let inner = sec
            .lanes
            .binary_search_by_key(&inner_id, |l| l.id)
            .ok()
            .and_then(mark);
        (mark(raw), inner)
    }

    /// Builds the waypoint of flat lane `lane_index` at road s.
    pub fn waypoint_on_lane(&self, lane_index: u32, s: f64) -> Waypoint {
        let li = &self.lanes[lane_index as usize];
        let (transform, lane_width) = self.lane_transform(li, s);
        let (outer, inner) = self.road_marks_at(li, s);
        let kind =
            |m: Option<&crate::model::RoadMark>| m.map(|m| m.kind).unwrap_or(LaneMarkingType::None);
        let lane_change = lane_change_of(li.lane_id, outer, inner);
        Waypoint {
            road_id: li.road_id,
            section_id: li.section_index,
            lane_id: li.lane_id,
            s,
            transform,
            lane_width,
            is_junction: li.junction_id >= 0,
            junction_id: li.junction_id,
            lane_type: li.lane_type,
            lane_change,
            left_marking: kind(inner),
            right_marking: kind(outer),
            lane_index,
        }
    }

    /// Flat index of lane `lane_id` in section `si` of road index `ri`.
    pub(crate) fn find_lane(&self, ri: usize, si: usize, lane_id: i32) -> Option<u32> {
        let f = &self.section_first_lane[ri];
        (f[si]..f[si + 1]).find(|&k| self.lanes[k as usize].lane_id == lane_id)
    }

    /// `get_waypoint_xodr(road_id, lane_id, s)`: the waypoint on that lane at road s, or
    /// `None` when the road, the s (outside [0, length)) or the lane at s does not exist.
    /// As libcarla, s is taken in single precision.
    pub fn waypoint_xodr(&self, road_id: u32, lane_id: i32, s: f64) -> Option<Waypoint> {
        let s = s as f32 as f64;
        let &ri = self.road_by_id.get(&road_id)?;
        let road = &self.odr.roads[ri as usize];
        if !(0.0..road.length).contains(&s) || lane_id == 0 {
            return None;
        }
        // At a section boundary libcarla takes the later section when it has the lane.
        for (si, sec) in road.sections.iter().enumerate().rev() {
            if sec.s <= s && s <= sec.s_end {
                if let Some(k) = self.find_lane(ri as usize, si, lane_id) {
                    return Some(self.waypoint_on_lane(k, s));
                }
            }
        }
        None
    }

    /// The waypoint on (road, section index, lane) at road s, as a `carla.Waypoint` is
    /// identified; `None` when that lane does not exist. s is clamped into the section.
    pub fn waypoint_at(
        &self,
        road_id: u32,
        section_id: u32,
        lane_id: i32,
        s: f64,
    ) -> Option<Waypoint> {
        let &ri = self.road_by_id.get(&road_id)?;
        let road = &self.odr.roads[ri as usize];
        if section_id as usize >= road.sections.len() {
            return None;
        }
        let k = self.find_lane(ri as usize, section_id as usize, lane_id)?;
        let l = &self.lanes[k as usize];
        Some(self.waypoint_on_lane(k, s.clamp(l.s0, l.s1)))
    }

    fn lane_links(&self, range: (u32, u32)) -> &[u32] {
        &self.links[range.0 as usize..range.1 as usize]
    }

    /// The s where a lane begins in its driving direction (libcarla's start-of-lane rule).
    fn start_of_lane(&self, k: u32) -> f64 {
        let l = &self.lanes[k as usize];
        if l.lane_id <= 0 {
            l.s0 + 10.0 * EPSILON
        } else {
            l.s1 - 10.0 * EPSILON
        }
    }

    fn end_of_lane(&self, k: u32) -> f64 {
        let l = &self.lanes[k as usize];
        if l.lane_id <= 0 {
            l.s1 - 10.0 * EPSILON
        } else {
            l.s0 + 10.0 * EPSILON
        }
    }

    /// Waypoints at the start of each lane that follows this one (`GetSuccessors`).
    pub fn successors(&self, wp: &Waypoint) -> Vec<Waypoint> {
        let li = &self.lanes[wp.lane_index as usize];
        self.lane_links(li.next)
            .iter()
            .map(|&k| self.waypoint_on_lane(k, self.start_of_lane(k)))
            .collect()
    }

    /// Waypoints at the end of each lane that precedes this one (`GetPredecessors`).
    pub fn predecessors(&self, wp: &Waypoint) -> Vec<Waypoint> {
        let li = &self.lanes[wp.lane_index as usize];
        self.lane_links(li.prev)
            .iter()
            .map(|&k| self.waypoint_on_lane(k, self.end_of_lane(k)))
            .collect()
    }

    fn walk(
        &self,
        lane: u32,
        s: f64,
        distance: f64,
        forward: bool,
        out: &mut Vec<Waypoint>,
        depth: u32,
    ) {
        let li = &self.lanes[lane as usize];
        let along = (li.lane_id <= 0) == forward;
        let remaining = if along { li.s1 - s } else { s - li.s0 };
        if distance <= remaining {
            let step = if along { distance } else { -distance };
            let eps = if along { -EPSILON } else { EPSILON };
            out.push(self.waypoint_on_lane(lane, s + step + eps));
            return;
        }
        if depth > 10_000 {
            return; // a cycle of zero-length lanes: stop rather than loop
        }
        let links = if forward { li.next } else { li.prev };
        for &k in self.lane_links(links) {
            let s2 = if forward {
                self.start_of_lane(k)
            } else {
                self.end_of_lane(k)
            };
            self.walk(k, s2, distance - remaining, forward, out, depth + 1);
        }
    }

    /// `waypoint.next(distance)`: the waypoints `distance` ahead in the lane's driving
    /// direction, following every successor lane (several after a junction entry); empty
    /// at a dead end.
    pub fn next(&self, wp: &Waypoint, distance: f64) -> Vec<Waypoint> {
        let mut out = Vec::new();
        self.walk(wp.lane_index, wp.s, distance, true, &mut out, 0);
        out
    }

    /// `waypoint.previous(distance)`: as `next`, against the driving direction.
    pub fn previous(&self, wp: &Waypoint, distance: f64) -> Vec<Waypoint> {
        let mut out = Vec::new();
        self.walk(wp.lane_index, wp.s, distance, false, &mut out, 0);
        out
    }

    /// `waypoint.next_until_lane_end(distance)`: every `distance` to the end of this lane.
    pub fn next_until_lane_end(&self, wp: &Waypoint, distance: f64) -> Vec<Waypoint> {
        let mut out = Vec::new();
        let mut cur = *wp;
        loop {
            let n = self.next(&cur, distance);
            match n.first() {
                Some(w) if w.lane_index == wp.lane_index => {
                    cur = *w;
                    out.push(cur);
                }
                _ => break,
            }
        }
        out
    }

    /// `generate_waypoints(distance)`: on every road, every `distance` of road s from ~0,
    /// one waypoint per driving lane present at that s; roads in libcarla's order.
    pub fn generate_waypoints(&self, distance: f64) -> Vec<Waypoint> {
        let mut out = Vec::new();
        if distance.is_nan() || distance <= 0.0 {
            return out;
        }
        for &ri in &self.carla_road_order {
            let ri = ri as usize;
            let road = &self.odr.roads[ri];
            let mut s = EPSILON;
            let mut si = 0;
            while s < road.length - EPSILON {
                while si + 1 < road.sections.len() && road.sections[si + 1].s <= s {
                    si += 1;
                }
                let f = &self.section_first_lane[ri];
                for k in f[si]..f[si + 1] {
                    if self.lanes[k as usize].lane_type == LaneType::DRIVING {
                        out.push(self.waypoint_on_lane(k, s));
                    }
                }
                s += distance;
            }
        }
        out
    }

    /// `get_topology()`: for every driving lane of every section, (start of the lane,
    /// start of each successor); a dead end pairs the start with the lane's end.
    pub fn topology(&self) -> Vec<(Waypoint, Waypoint)> {
        let mut out = Vec::new();
        let order = self.carla_road_order.iter().flat_map(|&ri| {
            let f = &self.section_first_lane[ri as usize];
            f[0]..f[f.len() - 1]
        });
        for k in order {
            let li = &self.lanes[k as usize];
            if li.lane_type != LaneType::DRIVING {
                continue;
            }
            let entry = self.waypoint_on_lane(k, self.start_of_lane(k));
            let succ = self.successors(&entry);
            if succ.is_empty() {
                // As libcarla: the end-of-lane s in single precision, looked up like
                // get_waypoint_xodr (so it may land in a neighbouring section, or nowhere).
                if let Some(end) = self.waypoint_xodr(li.road_id, li.lane_id, self.end_of_lane(k)) {
                    out.push((entry, end));
                }
            } else {
                out.extend(succ.into_iter().map(|w| (entry, w)));
            }
        }
        out
    }

    fn neighbour(&self, wp: &Waypoint, lane_id: i32) -> Option<Waypoint> {
        let li = &self.lanes[wp.lane_index as usize];
        let k = self.find_lane(li.road_index as usize, li.section_index as usize, lane_id)?;
        Some(self.waypoint_on_lane(k, wp.s))
    }

    /// `waypoint.get_left_lane()`: the lane to the driver's left (across the centre line for
    /// lane +-1, then driving the other way), any type.
    pub fn left_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        let id = if wp.lane_id.abs() == 1 {
            -wp.lane_id
        } else if wp.lane_id > 0 {
            wp.lane_id - 1
        } else {
            wp.lane_id + 1
        };
        self.neighbour(wp, id)
    }

    /// `waypoint.get_right_lane()`: the lane to the driver's right (outwards), any type.
    pub fn right_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        let id = if wp.lane_id > 0 {
            wp.lane_id + 1
        } else {
            wp.lane_id - 1
        };
        self.neighbour(wp, id)
    }

    /// Speed limit in m/s at a waypoint (lane `<speed>`, else the road `<type>` record).
    pub fn speed_limit_mps(&self, wp: &Waypoint) -> Option<f64> {
        let li = &self.lanes[wp.lane_index as usize];
        let road = &self.odr.roads[li.road_index as usize];
        let lane = &road.sections[li.section_index as usize].lanes[li.raw_index as usize];
        let ds = wp.s - li.s0;
        if let Some(i) = record_at(&lane.speeds, ds, |r| r.0) {
            return Some(lane.speeds[i].1);
        }
        let i = record_at(&road.types, wp.s, |t| t.s)?;
        road.types[..=i]
            .iter()
            .rev()
            .find_map(|t| t.speed_limit_mps)
    }

    /// libcarla's straight-lane test: the section lies inside one `line` primitive and no
    /// lane-offset or elevation record has a quadratic or cubic term.
    pub(crate) fn lane_is_straight(&self, li: &LaneInfo) -> bool {
        let road = &self.odr.roads[li.road_index as usize];
        let Some(gi) = record_at(&road.plan_view, li.s0, |g| g.s) else {
            return false;
        };
        let g = &road.plan_view[gi];
        g.is_line()
            && li.s0 >= g.s
            && li.s1 <= g.s + g.length
            && road.lane_offsets.iter().all(|c| c.is_zero_above_linear())
            && road.elevation.iter().all(|c| c.is_zero_above_linear())
    }

    /// `get_waypoint(location, project_to_road, lane_type)`: the lane-centre point of the
    /// nearest lane whose type intersects `lane_type`, found as libcarla does (nearest chord
    /// of its segment R-tree, then the along-chord distance walked on the lane). With
    /// `project_to_road == false`, `None` unless the location lies within half the lane
    /// width (2-D) of that point.
    pub fn get_waypoint(
        &self,
        location: Location,
        project_to_road: bool,
        lane_type: LaneType,
    ) -> Option<Waypoint> {
        let seg = self.index.nearest(&location, lane_type)?;
        let k = seg.lane;
        let li = &self.lanes[k as usize];
        // Where two chords are equally near (outside a bend, at their shared end) libcarla's
        // tree answers from either; so do we: the answer s may then differ by up to a chord.
        let delta = seg.along_2d(&location);
        let right = li.lane_id < 0;
        let final_s = if right {
            seg.s_start + delta
        } else {
            seg.s_start - delta
        };
        let s = if (right && final_s >= seg.s_end) || (!right && final_s <= seg.s_end) {
            seg.s_end
        } else if delta <= 0.0 {
            seg.s_start
        } else if right {
            seg.s_start + delta - EPSILON
        } else {
            seg.s_start - delta + EPSILON
        };
        let wp = self.waypoint_on_lane(k, s);
        if !project_to_road && wp.location().distance_2d(&location) >= 0.5 * wp.lane_width {
            return None;
        }
        Some(wp)
    }

    /// The (s_start, s_end) chords the spatial index holds for one lane (diagnostics).
    pub fn index_chords(&self, lane_index: u32) -> Vec<(f64, f64)> {
        self.index.chords_of(lane_index)
    }

    /// Number of chords in the spatial index (for diagnostics and benchmarks).
    pub fn index_segments(&self) -> usize {
        self.index.len()
    }

    /// Lane borders (inner, outer: towards / away from the centre lane) sampled every
    /// ~`step` m over the lane's section, CARLA frame: for lane polygons (BEV, renderer).
    pub fn lane_borders(&self, lane_index: u32, step: f64) -> (Vec<Location>, Vec<Location>) {
        let li = &self.lanes[lane_index as usize];
        self.lane_borders_between(lane_index, li.s0, li.s1, step)
    }

    /// As [`Map::lane_borders`], between road s `a` and `b` (clamped to the section).
    pub fn lane_borders_between(
        &self,
        lane_index: u32,
        a: f64,
        b: f64,
        step: f64,
    ) -> (Vec<Location>, Vec<Location>) {
        let li = &self.lanes[lane_index as usize];
        let road = &self.odr.roads[li.road_index as usize];
        let (a, b) = (a.max(li.s0), b.min(li.s1));
        let len = (b - a).max(0.0);
        let n = ((len / step.max(0.01)).ceil() as usize).max(1);
        let (mut inner, mut outer) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
        for i in 0..=n {
            let s = a + len * i as f64 / n as f64;
            let p = road_pose(road, s);
            let (t, w, _) = self.lane_lateral(li, s);
            let sign = if li.lane_id < 0 { -1.0 } else { 1.0 };
            let (sh, ch) = p.hdg.sin_cos();
            for (tt, v) in [
                (t - sign * 0.5 * w, &mut inner),
                (t + sign * 0.5 * w, &mut outer),
            ] {
                v.push(Location::new(p.x - tt * sh, -(p.y + tt * ch), p.z));
            }
        }
        (inner, outer)
    }

    /// Bounds of all lane borders, CARLA frame (sampled every 5 m).
    pub fn bounds(&self) -> MapBounds {
        let mut b = MapBounds {
            min_x: f64::INFINITY,
            min_y: f64::INFINITY,
            max_x: f64::NEG_INFINITY,
            max_y: f64::NEG_INFINITY,
        };
        for k in 0..self.lanes.len() as u32 {
            let (a, c) = self.lane_borders(k, 5.0);
            for p in a.iter().chain(c.iter()) {
                b.min_x = b.min_x.min(p.x);
                b.min_y = b.min_y.min(p.y);
                b.max_x = b.max_x.max(p.x);
                b.max_y = b.max_y.max(p.y);
            }
        }
        b
    }
}

/// Lane-change permission from the two border marks, as libcarla answers it (probed with
/// `carla.Map`: the six towns use only "both"/"none"; increase/decrease from hand-made maps):
/// each mark's `laneChange` is increase = 1, decrease = 2, both = 3, none = 0 (a missing
/// record counts as both); lanes driving against s (id > 0) swap 1 and 2; then a mark with
/// bit 1 set permits crossing it, whichever side the lane is on. So on the right side
/// "increase" opens a line both ways and "decrease" closes it; on the left side the reverse.
/// The lane's own mark (outer border) gates Right, the inner neighbour's mark gates Left.
pub(crate) fn lane_change_of(
    lane_id: i32,
    outer: Option<&crate::model::RoadMark>,
    inner: Option<&crate::model::RoadMark>,
) -> LaneChange {
    let bits = |m: Option<&crate::model::RoadMark>| -> u8 {
        let b = match m.map(|m| m.lane_change.as_str()) {
            None | Some("both") => 3,
            Some("increase") => 1,
            Some("decrease") => 2,
            Some(_) => 0,
        };
        if lane_id > 0 && (b == 1 || b == 2) {
            3 - b
        } else {
            b
        }
    };
    let right = bits(outer) & 1 != 0;
    let left = bits(inner) & 1 != 0;
    LaneChange::from_bits(right as u8 | (left as u8) << 1)
}
