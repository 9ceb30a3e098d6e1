//! Where the flows run: junction entries and exits, the lane a flow comes from and goes to,
//! and the lane-path plan between two points (scenario_runner's `get_junction_topology`,
//! `filter_junction_wp_direction`, `generate_target_waypoint`, `get_same_dir_lanes` and the
//! route the Traffic Manager follows to a sink).

use crate::lanes::{angle_diff_deg, LaneGraph};
use crate::signals::Signals;
use priboot_map::{LaneType, Location, Map, Waypoint};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// Steps walked looking for a junction ahead (1 m each), before giving up.
const MAX_JUNCTION_SEARCH_M: usize = 1000;

/// The first junction waypoint ahead of `wp` along its lane, stepping 1 m
/// (`while not wp.is_junction: wp = wp.next(1)[0]`).
pub fn junction_ahead(map: &Map, wp: &Waypoint) -> Option<Waypoint> {
    let mut cur = *wp;
    for _ in 0..MAX_JUNCTION_SEARCH_M {
        if cur.is_junction {
            return Some(cur);
        }
        cur = *map.next(&cur, 1.0).first()?;
    }
    None
}

/// Relative direction of a junction entry lane, from the yaw difference as
/// scenario_runner's `filter_junction_wp_direction` classifies it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Ref,
    Left,
    Opposite,
    Right,
}

/// Classifies `yaw_deg` against `reference_deg` (CARLA yaws): (30, 135] left,
/// (135, 225] opposite, (225, 330] right, else the reference direction.
pub fn direction_of(yaw_deg: f64, reference_deg: f64) -> Direction {
    let diff = (yaw_deg - reference_deg).rem_euclid(360.0);
    if diff > 330.0 {
        Direction::Ref
    } else if diff > 225.0 {
        Direction::Right
    } else if diff > 135.0 {
        Direction::Opposite
    } else if diff > 30.0 {
        Direction::Left
    } else {
        Direction::Ref
    }
}

/// One lane entering a junction: its path and the waypoint just before the junction.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub path: u32,
    pub waypoint: Waypoint,
}

/// The driving lanes entering junction `junction_id`, one per lane, in lane-path order.
pub fn junction_entries(map: &Map, graph: &LaneGraph, junction_id: i32) -> Vec<Entry> {
    let mut out: Vec<Entry> = Vec::new();
    for (pi, p) in graph.paths.iter().enumerate() {
        if p.lane_type != LaneType::DRIVING || p.is_junction() {
            continue;
        }
        let enters = p
            .next
            .iter()
            .any(|&q| graph.path(q).junction_id == junction_id);
        if !enters {
            continue;
        }
        // 0.2 m before the junction, as `get_junction_topology` walks back out of it.
        let s = p.road_s_at((p.length - 0.2).max(0.0));
        out.push(Entry {
            path: pi as u32,
            waypoint: map.waypoint_on_lane(p.lane_index, s),
        });
    }
    out
}

/// Walks back from a junction entry in `step_m` steps until `distance_m` is covered or the
/// next step would enter a junction (how the junction scenarios place a flow's source).
/// Walks the lane graph, whose predecessor links include lanes fed by junction connectors.
/// Stops early at a lane with no predecessor (CARLA raises an error there).
pub fn source_behind(
    map: &Map,
    graph: &LaneGraph,
    entry: &Entry,
    distance_m: f64,
    step_m: f64,
) -> Waypoint {
    let mut path = entry.path;
    let mut d = graph.path(path).d_at_road_s(entry.waypoint.s);
    let mut covered = 0.0;
    while covered < distance_m {
        let mut nd = d - step_m;
        let mut np = path;
        while nd < 0.0 {
            let Some(&prev) = graph
                .path(np)
                .prev
                .iter()
                .find(|&&q| graph.path(q).lane_type == LaneType::DRIVING)
            else {
                break;
            };
            if graph.path(prev).is_junction() {
                break;
            }
            np = prev;
            nd += graph.path(prev).length;
        }
        if nd < 0.0 {
            break;
        }
        path = np;
        d = nd;
        covered += step_m;
    }
    let p = graph.path(path);
    map.waypoint_on_lane(p.lane_index, p.road_s_at(d))
}

/// Which way to go through a junction (`generate_target_waypoint`'s `turn`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    Left,
    Straight,
    Right,
}

/// The first waypoint after the next junction along `wp`'s lane, taking `turn` there
/// (scenario_runner's `generate_target_waypoint` with `choose_at_junction`: the branch whose
/// point 10 m in has the largest (right), smallest (left) or smallest absolute (straight)
/// cross product with the current heading).
pub fn exit_after_junction(map: &Map, wp: &Waypoint, turn: Turn) -> Option<Waypoint> {
    let mut cur = *wp;
    let mut reached = false;
    for _ in 0..MAX_JUNCTION_SEARCH_M {
        let choices = map.next(&cur, 1.0);
        if choices.is_empty() {
            return None;
        }
        if !reached && (choices.len() > 1 || choices[0].is_junction) {
            reached = true;
            cur = choose_branch(map, &cur, &choices, turn)?;
        } else {
            cur = choices[0];
        }
        if reached && !cur.is_junction {
            return Some(cur);
        }
    }
    None
}

fn choose_branch(map: &Map, cur: &Waypoint, choices: &[Waypoint], turn: Turn) -> Option<Waypoint> {
    let l = cur.location();
    let (s, c) = cur.transform.rotation.yaw.to_radians().sin_cos();
    let mut best: Option<(f64, Waypoint)> = None;
    for ch in choices {
        let Some(ahead) = map.next(ch, 10.0).first().copied() else {
            continue;
        };
        let a = ahead.location();
        let (dx, dy) = (a.x - l.x, a.y - l.y);
        let cross = c * dy - s * dx;
        let key = match turn {
            Turn::Right => -cross,
            Turn::Left => cross,
            Turn::Straight => cross.abs(),
        };
        if best.as_ref().is_none_or(|(k, _)| key < *k) {
            // Keep the branch itself (not the point 10 m in), as the walk goes on from it.
            best = Some((key, *ch));
        }
    }
    best.map(|(_, w)| w)
}

/// The driving lanes of `wp`'s road in its direction, outermost first
/// (`get_same_dir_lanes`).
pub fn same_dir_lanes(map: &Map, wp: &Waypoint) -> Vec<Waypoint> {
    let mut out = vec![*wp];
    let mut cur = *wp;
    while let Some(r) = map.right_lane(&cur) {
        if r.lane_type != LaneType::DRIVING {
            break;
        }
        out.push(r);
        cur = r;
    }
    let mut cur = *wp;
    while let Some(l) = map.left_lane(&cur) {
        if l.lane_type != LaneType::DRIVING || l.lane_id * cur.lane_id < 0 {
            break;
        }
        out.insert(0, l);
        cur = l;
    }
    out
}

/// The driving-lane waypoint nearest to `loc` (`map.get_waypoint(loc)`).
pub fn driving_waypoint(map: &Map, loc: Location) -> Option<Waypoint> {
    map.get_waypoint(loc, true, LaneType::DRIVING)
}

/// A point on the lane network: lane path and arc length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanePoint {
    pub path: u32,
    pub d: f64,
}

/// The lane point of a waypoint.
pub fn lane_point(graph: &LaneGraph, wp: &Waypoint) -> Option<LanePoint> {
    let path = graph.path_of_lane(wp.lane_index)?;
    Some(LanePoint {
        path,
        d: graph.path(path).d_at_road_s(wp.s),
    })
}

/// Cost of a lane change in the plan search, metres (few lane changes are preferred).
const LANE_CHANGE_COST_M: f64 = 30.0;

/// Same-direction driving neighbours (left, right) of a lane path, at its middle.
pub fn neighbours(map: &Map, graph: &LaneGraph, path: u32) -> Vec<u32> {
    let p = graph.path(path);
    let wp = map.waypoint_on_lane(p.lane_index, p.road_s_at(0.5 * p.length));
    [map.left_lane(&wp), map.right_lane(&wp)]
        .into_iter()
        .flatten()
        .filter(|w| w.lane_type == LaneType::DRIVING && w.lane_id * p.lane_id > 0)
        .filter_map(|w| graph.path_of_lane(w.lane_index))
        .filter(|&q| q != path)
        .collect()
}

/// The shortest lane-path sequence from `from` to `to`, both included, following lane
/// successors and, where needed, lane changes to a same-direction neighbour (the Traffic
/// Manager's route to the sink). Consecutive paths that are not successors are lane changes.
pub fn plan_between(
    map: &Map,
    graph: &LaneGraph,
    from: LanePoint,
    to: LanePoint,
) -> Option<Vec<u32>> {
    if from.path == to.path && to.d >= from.d {
        return Some(vec![from.path]);
    }
    // Lane changes inside junctions only where there is no other way.
    search(map, graph, from, to, false).or_else(|| search(map, graph, from, to, true))
}

fn search(
    map: &Map,
    graph: &LaneGraph,
    from: LanePoint,
    to: LanePoint,
    change_in_junctions: bool,
) -> Option<Vec<u32>> {
    // Dijkstra over paths; the cost of a path is the length driven to reach it.
    let mut dist: HashMap<u32, f64> = HashMap::new();
    let mut parent: HashMap<u32, u32> = HashMap::new();
    let mut heap = BinaryHeap::new();
    dist.insert(from.path, 0.0);
    heap.push(Reverse((0u64, from.path)));
    while let Some(Reverse((c, p))) = heap.pop() {
        let c = c as f64 / 1000.0;
        if dist.get(&p).is_some_and(|&d| c > d + 0.01) {
            continue;
        }
        if p == to.path && p != from.path {
            let mut seq = vec![p];
            let mut cur = p;
            while let Some(&q) = parent.get(&cur) {
                seq.push(q);
                if q == from.path {
                    break;
                }
                cur = q;
            }
            seq.reverse();
            return (seq.first() == Some(&from.path)).then_some(seq);
        }
        if c > 5000.0 {
            continue;
        }
        let left = if p == from.path {
            graph.path(p).length - from.d
        } else {
            graph.path(p).length
        };
        let succ = graph
            .path(p)
            .next
            .iter()
            .filter(|&&n| graph.path(n).lane_type == LaneType::DRIVING)
            .map(|&n| (n, c + left));
        let may_change = change_in_junctions || !graph.path(p).is_junction();
        let changes = neighbours(map, graph, p)
            .into_iter()
            .filter(|_| may_change)
            .filter(|&n| change_in_junctions || !graph.path(n).is_junction())
            .map(|n| (n, c + LANE_CHANGE_COST_M));
        for (n, cost) in succ.collect::<Vec<_>>().into_iter().chain(changes) {
            if n == from.path {
                continue;
            }
            if dist.get(&n).is_none_or(|&d| cost < d) {
                dist.insert(n, cost);
                parent.insert(n, p);
                heap.push(Reverse((ordered(cost), n)));
            }
        }
    }
    None
}

/// Millimetre integer of a cost, for the heap.
fn ordered(c: f64) -> u64 {
    (c * 1000.0).round() as u64
}

/// Index (into `signals.lights`) of the light of `junction_id` whose stop point is nearest to
/// `loc` (`get_closest_traffic_light`).
pub fn closest_light(signals: &Signals, junction_id: i32, loc: Location) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for i in signals.lights_of_junction(junction_id) {
        for p in &signals.lights[i].stop_points {
            let d = (p[0] - loc.x).hypot(p[1] - loc.y);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, i));
            }
        }
    }
    best.map(|(_, i)| i)
}

/// Whether a lane path's start heading is within 90° of `yaw_deg`.
pub fn heads_like(graph: &LaneGraph, path: u32, yaw_deg: f64) -> bool {
    graph
        .path(path)
        .seg_yaw_deg
        .first()
        .is_some_and(|&y| angle_diff_deg(y, yaw_deg).abs() < 90.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_follow_scenario_runner_bands() {
        assert_eq!(direction_of(0.0, 0.0), Direction::Ref);
        assert_eq!(direction_of(180.0, 0.0), Direction::Opposite);
        // CARLA's yaw grows clockwise seen from above: +90 is a lane heading to the ego's
        // right, i.e. traffic coming from its left.
        assert_eq!(direction_of(90.0, 0.0), Direction::Left);
        assert_eq!(direction_of(-90.0, 0.0), Direction::Right);
        assert_eq!(direction_of(-20.0, 10.0), Direction::Right);
        assert_eq!(direction_of(350.0, 0.0), Direction::Ref);
    }
}
