//! A* over the planner graph with the Euclidean distance between node vertices as heuristic,
//! following networkx's `astar_path` step for step (queue ordered by (f, push counter), lazy
//! deletion, "enqueued" costs), so that among equally short paths the same one wins.

use super::graph::{Graph, NodeId};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

struct Entry {
    f: f64,
    counter: u64,
    node: NodeId,
    cost: u64,
    parent: Option<NodeId>,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    /// Reversed so that `BinaryHeap` pops the smallest (f, counter) first.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f).then(o.counter.cmp(&self.counter))
    }
}

fn heuristic(g: &Graph, a: NodeId, b: NodeId) -> f64 {
    let (p, q) = (g.vertex(a), g.vertex(b));
    let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Node ids from `source` to `target`, both included; `None` when unreachable.
pub(crate) fn astar(g: &Graph, source: NodeId, target: NodeId) -> Option<Vec<NodeId>> {
    if !g.has_node(source) || !g.has_node(target) {
        return None;
    }
    let mut counter = 0u64;
    let mut queue = BinaryHeap::new();
    queue.push(Entry {
        f: 0.0,
        counter,
        node: source,
        cost: 0,
        parent: None,
    });
    // node -> (cost when queued, heuristic)
    let mut enqueued: HashMap<NodeId, (u64, f64)> = HashMap::new();
    // node -> parent (None for the source)
    let mut explored: HashMap<NodeId, Option<NodeId>> = HashMap::new();
    while let Some(Entry {
        node, cost, parent, ..
    }) = queue.pop()
    {
        if node == target {
            let mut path = vec![node];
            let mut p = parent;
            while let Some(n) = p {
                path.push(n);
                p = explored[&n];
            }
            path.reverse();
            return Some(path);
        }
        if let Some(prev) = explored.get(&node) {
            // The source is never expanded twice; other nodes only if reached cheaper.
            if prev.is_none() {
                continue;
            }
            if enqueued[&node].0 < cost {
                continue;
            }
        }
        explored.insert(node, parent);
        for (next, edge) in g.successors(node) {
            let ncost = cost + edge.length as u64;
            let h = match enqueued.get(&next) {
                Some(&(qcost, h)) => {
                    if qcost <= ncost {
                        continue;
                    }
                    h
                }
                None => heuristic(g, next, target),
            };
            enqueued.insert(next, (ncost, h));
            counter += 1;
            queue.push(Entry {
                f: ncost as f64 + h,
                counter,
                node: next,
                cost: ncost,
                parent: Some(node),
            });
        }
    }
    None
}
