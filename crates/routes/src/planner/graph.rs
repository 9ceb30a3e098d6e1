//! The planner's graph, built from the map topology the way CARLA's GlobalRoutePlanner
//! (PythonAPI agents, 0.9.15) builds it, including the quirks that decide which path and
//! which points come out:
//! - nodes are topology endpoints keyed by their coordinates rounded to whole metres
//!   (half to even, as numpy), so lane ends closer than that merge into one node;
//! - a lane-follow edge per topology segment, weighted by its number of sampled points + 1;
//! - a "loose end" edge (nodes −1, −2, …) continuing a segment whose exit lane has no
//!   segment of its own;
//! - zero-weight lane-change edges from a segment's entry node to the neighbour lane's edge,
//!   at most one per side, where the lane change is permitted;
//! - adding an edge twice between the same nodes overwrites the first one's attributes in
//!   place (networkx `DiGraph.add_edge`), keeping its position among the successors.

use super::RESOLUTION_M;
use crate::carla_math::carla_distance;
use crate::network::RoadNetwork;
use priboot_map::{LaneType, Location, Waypoint};
use std::collections::HashMap;

/// Node id as the Python planner numbers them: 0, 1, … for topology endpoints in order of
/// first appearance, −1, −2, … for loose ends. (The turn logic compares ids with 0.)
pub(crate) type NodeId = i64;

/// (road_id, section_id, lane_id).
pub(crate) type LaneKey = (u32, u32, i32);

pub(crate) fn lane_key(wp: &Waypoint) -> LaneKey {
    (wp.road_id, wp.section_id, wp.lane_id)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EdgeKind {
    LaneFollow,
    ChangeLeft,
    ChangeRight,
}

#[derive(Clone, Debug)]
pub(crate) struct Edge {
    pub length: u32,
    /// Points sampled every `RESOLUTION_M` strictly between entry and exit.
    pub path: Vec<Waypoint>,
    pub entry: Waypoint,
    pub exit: Waypoint,
    /// Forward vector at the exit (None on loose ends and lane changes).
    pub exit_vec: Option<[f64; 3]>,
    /// Unit chord entry → exit (None on loose ends; kept from an overwritten edge).
    pub net_vec: Option<[f64; 3]>,
    pub junction: bool,
    pub kind: EdgeKind,
}

pub(crate) struct Graph {
    /// Vertex position per node id (index via `slot`).
    vertex: Vec<[f64; 3]>,
    ids: Vec<NodeId>,
    slot: HashMap<NodeId, usize>,
    /// Successors per node slot, in insertion order: (target id, edge index).
    succ: Vec<Vec<(NodeId, usize)>>,
    pub edges: Vec<Edge>,
    /// Lane → the edge (entry node, exit node) that runs along it.
    pub lane_edge: HashMap<LaneKey, (NodeId, NodeId)>,
}

struct Segment {
    entry: Waypoint,
    exit: Waypoint,
    entry_key: [i64; 3],
    exit_key: [i64; 3],
    path: Vec<Waypoint>,
}

fn round_key(l: Location) -> [i64; 3] {
    // numpy.round(x, 0) rounds half to even; +0.0 turns −0 into 0 like Python's dict keys.
    [l.x, l.y, l.z].map(|c| (c.round_ties_even() + 0.0) as i64)
}

fn forward(wp: &Waypoint) -> [f64; 3] {
    let f = wp.transform.forward();
    [f.x, f.y, f.z]
}

/// agents.tools.misc.vector: unit vector from a to b, with numpy's epsilon in the norm.
fn unit_chord(a: Location, b: Location) -> [f64; 3] {
    let d = [b.x - a.x, b.y - a.y, b.z - a.z];
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() + f64::EPSILON;
    d.map(|c| c / n)
}

impl Graph {
    pub fn build<M: RoadNetwork + ?Sized>(map: &M) -> Graph {
        let segments = sample_segments(map);
        let mut g = Graph {
            vertex: Vec::new(),
            ids: Vec::new(),
            slot: HashMap::new(),
            succ: Vec::new(),
            edges: Vec::new(),
            lane_edge: HashMap::new(),
        };
        let mut id_of_key: HashMap<[i64; 3], NodeId> = HashMap::new();
        let mut entry_node = Vec::with_capacity(segments.len());
        let mut exit_node = Vec::with_capacity(segments.len());
        for seg in &segments {
            for key in [seg.entry_key, seg.exit_key] {
                if !id_of_key.contains_key(&key) {
                    let id = id_of_key.len() as NodeId;
                    id_of_key.insert(key, id);
                    g.add_node(id, key.map(|c| c as f64));
                }
            }
            let (n1, n2) = (id_of_key[&seg.entry_key], id_of_key[&seg.exit_key]);
            entry_node.push(n1);
            exit_node.push(n2);
            g.lane_edge.insert(lane_key(&seg.entry), (n1, n2));
            g.add_edge(
                n1,
                n2,
                Edge {
                    length: seg.path.len() as u32 + 1,
                    path: seg.path.clone(),
                    entry: seg.entry,
                    exit: seg.exit,
                    exit_vec: Some(forward(&seg.exit)),
                    net_vec: Some(unit_chord(
                        seg.entry.transform.location,
                        seg.exit.transform.location,
                    )),
                    junction: seg.entry.is_junction,
                    kind: EdgeKind::LaneFollow,
                },
            );
        }
        g.add_loose_ends(map, &segments, &exit_node);
        g.add_lane_changes(map, &segments, &entry_node);
        g
    }

    fn add_node(&mut self, id: NodeId, vertex: [f64; 3]) {
        self.slot.insert(id, self.ids.len());
        self.ids.push(id);
        self.vertex.push(vertex);
        self.succ.push(Vec::new());
    }

    /// networkx semantics: a second edge between the same nodes updates the first in place.
    /// Lane-change edges carry no chord, so an overwritten edge keeps its `net_vec`.
    fn add_edge(&mut self, from: NodeId, to: NodeId, mut edge: Edge) {
        let s = self.slot[&from];
        if let Some(&(_, ei)) = self.succ[s].iter().find(|(t, _)| *t == to) {
            if edge.net_vec.is_none() {
                edge.net_vec = self.edges[ei].net_vec;
            }
            self.edges[ei] = edge;
        } else {
            self.edges.push(edge);
            let ei = self.edges.len() - 1;
            self.succ[s].push((to, ei));
        }
    }

    fn add_loose_ends<M: RoadNetwork + ?Sized>(
        &mut self,
        map: &M,
        segments: &[Segment],
        exit_node: &[NodeId],
    ) {
        let mut count: NodeId = 0;
        for (seg, &n1) in segments.iter().zip(exit_node) {
            let end = seg.exit;
            let key = lane_key(&end);
            if self.lane_edge.contains_key(&key) {
                continue;
            }
            count += 1;
            let n2 = -count;
            // Registered even when no edge follows, as in the Python planner.
            self.lane_edge.insert(key, (n1, n2));
            let mut path = Vec::new();
            let mut next = map.next(&end, RESOLUTION_M);
            while let Some(w) = next.first().copied() {
                if lane_key(&w) != key {
                    break;
                }
                path.push(w);
                next = map.next(&w, RESOLUTION_M);
            }
            if let Some(last) = path.last().copied() {
                let l = last.transform.location;
                self.add_node(n2, [l.x, l.y, l.z]);
                self.add_edge(
                    n1,
                    n2,
                    Edge {
                        length: path.len() as u32 + 1,
                        path,
                        entry: end,
                        exit: last,
                        exit_vec: None,
                        net_vec: None,
                        junction: end.is_junction,
                        kind: EdgeKind::LaneFollow,
                    },
                );
            }
        }
    }

    fn add_lane_changes<M: RoadNetwork + ?Sized>(
        &mut self,
        map: &M,
        segments: &[Segment],
        entry_node: &[NodeId],
    ) {
        for (seg, &from) in segments.iter().zip(entry_node) {
            if seg.entry.is_junction {
                continue;
            }
            let (mut left_found, mut right_found) = (false, false);
            for w in &seg.path {
                if !right_found && w.lane_change.allows_right() {
                    right_found = self.try_lane_change(
                        map,
                        from,
                        w,
                        map.right_lane(w),
                        EdgeKind::ChangeRight,
                    );
                }
                if !left_found && w.lane_change.allows_left() {
                    left_found =
                        self.try_lane_change(map, from, w, map.left_lane(w), EdgeKind::ChangeLeft);
                }
                if left_found && right_found {
                    break;
                }
            }
        }
    }

    /// One lane-change edge from `from` towards the edge of the neighbour lane; true when added.
    fn try_lane_change<M: RoadNetwork + ?Sized>(
        &mut self,
        map: &M,
        from: NodeId,
        w: &Waypoint,
        side: Option<Waypoint>,
        kind: EdgeKind,
    ) -> bool {
        let Some(o) = side else { return false };
        if o.lane_type != LaneType::DRIVING || o.road_id != w.road_id {
            return false;
        }
        let Some(target) = self.localize(map, o.transform.location) else {
            return false;
        };
        if !self.slot.contains_key(&target.0) {
            return false;
        }
        self.add_edge(
            from,
            target.0,
            Edge {
                length: 0,
                path: Vec::new(),
                entry: *w,
                exit: o,
                exit_vec: None,
                net_vec: None,
                junction: false,
                kind,
            },
        );
        true
    }

    /// `_localize`: the edge of the lane `get_waypoint(location)` lands on.
    pub fn localize<M: RoadNetwork + ?Sized>(
        &self,
        map: &M,
        location: Location,
    ) -> Option<(NodeId, NodeId)> {
        let wp = map.driving_waypoint(location)?;
        self.lane_edge.get(&lane_key(&wp)).copied()
    }

    pub fn has_node(&self, id: NodeId) -> bool {
        self.slot.contains_key(&id)
    }

    pub fn vertex(&self, id: NodeId) -> [f64; 3] {
        self.vertex[self.slot[&id]]
    }

    /// Successors of a node in insertion order: (target, edge).
    pub fn successors(&self, id: NodeId) -> impl Iterator<Item = (NodeId, &Edge)> {
        self.slot
            .get(&id)
            .map(|&s| self.succ[s].as_slice())
            .unwrap_or(&[])
            .iter()
            .map(|&(t, ei)| (t, &self.edges[ei]))
    }

    pub fn edge(&self, from: NodeId, to: NodeId) -> Option<&Edge> {
        self.successors(from)
            .find(|(t, _)| *t == to)
            .map(|(_, e)| e)
    }

    pub fn node_count(&self) -> usize {
        self.ids.len()
    }
}

/// `_build_topology`: each topology segment with its path sampled every `RESOLUTION_M` from
/// the entry while farther than that from the exit (at least one point).
fn sample_segments<M: RoadNetwork + ?Sized>(map: &M) -> Vec<Segment> {
    let mut out = Vec::new();
    for (entry, exit) in map.topology() {
        let end = exit.transform.location;
        let mut path = Vec::new();
        let first = map.next(&entry, RESOLUTION_M).first().copied();
        if carla_distance(&entry.transform.location, &end) > RESOLUTION_M {
            let mut w = first;
            while let Some(cur) = w {
                if carla_distance(&cur.transform.location, &end) <= RESOLUTION_M {
                    break;
                }
                path.push(cur);
                w = map.next(&cur, RESOLUTION_M).first().copied();
                // A lane that never comes within RESOLUTION_M of its exit (map defect) would
                // loop forever in the Python planner; stop at a generous bound instead.
                if path.len() > 100_000 {
                    break;
                }
            }
        } else if let Some(w) = first {
            path.push(w);
        }
        out.push(Segment {
            entry_key: round_key(entry.transform.location),
            exit_key: round_key(end),
            entry,
            exit,
            path,
        });
    }
    out
}
