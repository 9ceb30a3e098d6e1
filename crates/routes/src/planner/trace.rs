//! `trace_route` and its turn decisions: from the node path A* found to waypoints with a
//! RoadOption each. The decision state (previous decision, end node of the junction being
//! crossed) lives across the keypoint pairs of one route, as it does in the one planner
//! object the Leaderboard uses per route.

use super::graph::{lane_key, EdgeKind, Graph, NodeId};
use super::{PlanError, RESOLUTION_M};
use crate::carla_math::carla_distance;
use crate::dense::RoadOption;
use crate::network::RoadNetwork;
use priboot_map::{Location, Waypoint};

/// Deviation under which crossing a junction counts as going straight (0.9.15: 35°).
const STRAIGHT_THRESHOLD_DEG: f64 = 35.0;

/// The planner's mutable turn state. `None` as decision stands for Python's `None`, which
/// the planner can produce when the turn is exactly ambiguous (reported as VOID).
pub(crate) struct TurnState {
    previous: Option<RoadOption>,
    junction_end: NodeId,
}

impl TurnState {
    pub fn new() -> TurnState {
        TurnState {
            previous: Some(RoadOption::Void),
            junction_end: -1,
        }
    }
}

fn option_of(kind: EdgeKind) -> RoadOption {
    match kind {
        EdgeKind::LaneFollow => RoadOption::LaneFollow,
        EdgeKind::ChangeLeft => RoadOption::ChangeLaneLeft,
        EdgeKind::ChangeRight => RoadOption::ChangeLaneRight,
    }
}

fn cross_z(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Missing edges are a graph inconsistency the Python planner would crash on (KeyError).
fn edge_err(from: NodeId, to: NodeId) -> PlanError {
    PlanError::Graph(format!("no edge {from} -> {to} on the planned node path"))
}

/// `_turn_decision(index, route)`.
fn decide(
    g: &Graph,
    st: &mut TurnState,
    i: usize,
    route: &[NodeId],
) -> Result<Option<RoadOption>, PlanError> {
    let cur = route[i];
    let nxt = route[i + 1];
    let mut next_edge = g.edge(cur, nxt).ok_or_else(|| edge_err(cur, nxt))?;
    if i == 0 {
        let d = Some(option_of(next_edge.kind));
        st.previous = d;
        return Ok(d);
    }
    let prev = route[i - 1];
    let next_is_junction_follow = next_edge.kind == EdgeKind::LaneFollow && next_edge.junction;
    let decision = if st.previous != Some(RoadOption::Void)
        && st.junction_end > 0
        && st.junction_end != prev
        && next_is_junction_follow
    {
        // Still inside the junction being crossed: keep the decision taken at its entry.
        st.previous
    } else {
        st.junction_end = -1;
        let cur_edge = g.edge(prev, cur).ok_or_else(|| edge_err(prev, cur))?;
        let entering =
            cur_edge.kind == EdgeKind::LaneFollow && !cur_edge.junction && next_is_junction_follow;
        if !entering {
            Some(option_of(next_edge.kind))
        } else {
            // Look past chains of short junction edges to the last one.
            let (last_node, tail) = last_junction_edge(g, i, route)?;
            st.junction_end = last_node.unwrap_or(-1);
            if let Some(t) = tail {
                next_edge = t;
            }
            let (Some(cv), Some(nv)) = (cur_edge.exit_vec, next_edge.exit_vec) else {
                // As in Python: return without recording the decision.
                return Ok(Some(option_of(next_edge.kind)));
            };
            let mut crosses: Vec<f64> = g
                .successors(cur)
                .filter(|(n, e)| e.kind == EdgeKind::LaneFollow && *n != nxt)
                .filter_map(|(_, e)| e.net_vec.map(|sv| cross_z(cv, sv)))
                .collect();
            let next_cross = cross_z(cv, nv);
            let dot = cv[0] * nv[0] + cv[1] * nv[1] + cv[2] * nv[2];
            let norms = (cv[0] * cv[0] + cv[1] * cv[1] + cv[2] * cv[2]).sqrt()
                * (nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]).sqrt();
            let deviation = (dot / norms).clamp(-1.0, 1.0).acos();
            if crosses.is_empty() {
                crosses.push(0.0);
            }
            let min = crosses.iter().copied().fold(f64::INFINITY, f64::min);
            let max = crosses.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if deviation < STRAIGHT_THRESHOLD_DEG.to_radians() {
                Some(RoadOption::Straight)
            } else if next_cross < min {
                Some(RoadOption::Left)
            } else if next_cross > max {
                Some(RoadOption::Right)
            } else if next_cross < 0.0 {
                Some(RoadOption::Left)
            } else if next_cross > 0.0 {
                Some(RoadOption::Right)
            } else {
                None
            }
        }
    };
    st.previous = decision;
    Ok(decision)
}

/// `_successive_last_intersection_edge`.
fn last_junction_edge<'g>(
    g: &'g Graph,
    index: usize,
    route: &[NodeId],
) -> Result<(Option<NodeId>, Option<&'g super::graph::Edge>), PlanError> {
    let mut last_edge = None;
    let mut last_node = None;
    for k in index..route.len() - 1 {
        let (a, b) = (route[k], route[k + 1]);
        let e = g.edge(a, b).ok_or_else(|| edge_err(a, b))?;
        if a == route[index] {
            last_edge = Some(e);
        }
        if e.kind == EdgeKind::LaneFollow && e.junction {
            last_edge = Some(e);
            last_node = Some(b);
        } else {
            break;
        }
    }
    Ok((last_node, last_edge))
}

/// `_find_closest_in_list`: first index of the minimum 3-D distance.
fn closest(to: &Waypoint, list: &[Waypoint]) -> usize {
    let p = to.transform.location;
    let mut best = f64::INFINITY;
    let mut bi = 0;
    for (i, w) in list.iter().enumerate() {
        let d = carla_distance(&w.transform.location, &p);
        if d < best {
            best = d;
            bi = i;
        }
    }
    bi
}

/// `trace_route(origin, destination)` given the node path (`route`, ending with the exit
/// node of the destination's edge) and the projected origin / destination waypoints.
#[allow(clippy::too_many_arguments)]
pub(crate) fn trace<M: RoadNetwork + ?Sized>(
    _map: &M,
    g: &Graph,
    st: &mut TurnState,
    route: &[NodeId],
    origin_wp: Waypoint,
    destination: Location,
    destination_wp: Waypoint,
    out: &mut Vec<(Waypoint, RoadOption)>,
) -> Result<(), PlanError> {
    let mut current = origin_wp;
    let dest_lane = lane_key(&destination_wp);
    for i in 0..route.len().saturating_sub(1) {
        let option = decide(g, st, i, route)?.unwrap_or(RoadOption::Void);
        let edge = g
            .edge(route[i], route[i + 1])
            .ok_or_else(|| edge_err(route[i], route[i + 1]))?;
        let last_edge = route.len() - i <= 2;
        if edge.kind != EdgeKind::LaneFollow {
            // A lane change: the point before, then a point ~5 samples into the target lane.
            out.push((current, option));
            let key = lane_key(&edge.exit);
            let &(n1, n2) = g.lane_edge.get(&key).ok_or_else(|| {
                PlanError::Graph(format!("lane-change target lane {key:?} has no edge"))
            })?;
            let target = g.edge(n1, n2).ok_or_else(|| edge_err(n1, n2))?;
            current = if target.path.is_empty() {
                target.exit
            } else {
                target.path[(closest(&current, &target.path) + 5).min(target.path.len() - 1)]
            };
            out.push((current, option));
            continue;
        }
        let mut path = Vec::with_capacity(edge.path.len() + 2);
        path.push(edge.entry);
        path.extend_from_slice(&edge.path);
        path.push(edge.exit);
        let start = closest(&current, &path);
        for w in &path[start..] {
            current = *w;
            out.push((current, option));
            if last_edge {
                if carla_distance(&w.transform.location, &destination) < 2.0 * RESOLUTION_M {
                    break;
                }
                if lane_key(&current) == dest_lane && start > closest(&destination_wp, &path) {
                    break;
                }
            }
        }
    }
    Ok(())
}
