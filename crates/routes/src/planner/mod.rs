//! Route planning with CARLA's behaviour: the GlobalRoutePlanner of the PythonAPI agents
//! (0.9.15) and the Leaderboard's `interpolate_trajectory`, re-implemented so that the dense
//! route, its RoadOptions and its length come out as CARLA makes them.
//!
//! How close: answering from a record of CARLA's own map answers (tests/grp_replay.rs), the
//! planner reproduces 120 long random routes in the six towns point for point, RoadOptions
//! included; on priboot-map it reproduces the recorded `route_length` of the 35 six-town
//! Bench2Drive routes to the millimetre. Remaining differences on long routes come from map
//! answers (see examples/compare_map_answers.rs), mostly samples landing exactly on a lane end.

mod graph;
mod search;
mod trace;

use crate::dense::{DenseRoute, RoadOption, RoutePoint};
use crate::network::RoadNetwork;
use graph::Graph;
use priboot_map::Location;

/// Sampling / hop resolution the Leaderboard plans with, metres.
pub const RESOLUTION_M: f64 = 1.0;

/// Why a route could not be planned.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("a route needs at least 2 keypoints, got {0}")]
    TooFewKeypoints(usize),
    #[error("keypoint {index} at ({:.3}, {:.3}, {:.3}) lies on no lane of the planning graph", .location.x, .location.y, .location.z)]
    Localize { index: usize, location: Location },
    #[error("no path from keypoint {from} to keypoint {} on the road graph", .from + 1)]
    NoPath { from: usize },
    #[error("inconsistent planning graph: {0}")]
    Graph(String),
}

/// The planning graph of one map; build once per map, then plan any number of routes.
pub struct RoutePlanner<'m, M: RoadNetwork + ?Sized> {
    map: &'m M,
    graph: Graph,
}

impl<'m, M: RoadNetwork + ?Sized> RoutePlanner<'m, M> {
    /// Sample the topology and build the graph (the costly part: 10-70 ms per town in release).
    pub fn new(map: &'m M) -> Self {
        RoutePlanner {
            map,
            graph: Graph::build(map),
        }
    }

    /// Number of graph nodes (topology endpoints and loose ends).
    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    /// The dense route through `keypoints`, as `interpolate_trajectory(keypoints, 1.0)`:
    /// `trace_route` for every consecutive pair, concatenated, with one turn state per route.
    pub fn plan(&self, keypoints: &[Location]) -> Result<DenseRoute, PlanError> {
        if keypoints.len() < 2 {
            return Err(PlanError::TooFewKeypoints(keypoints.len()));
        }
        let mut state = trace::TurnState::new();
        let mut out = Vec::new();
        for (i, pair) in keypoints.windows(2).enumerate() {
            self.trace_pair(&mut state, i, pair[0], pair[1], &mut out)?;
        }
        Ok(DenseRoute {
            points: out
                .into_iter()
                .map(|(waypoint, option)| RoutePoint { waypoint, option })
                .collect(),
        })
    }

    /// `trace_route(origin, destination)` alone, with a fresh turn state.
    pub fn trace_route(
        &self,
        origin: Location,
        destination: Location,
    ) -> Result<DenseRoute, PlanError> {
        let mut state = trace::TurnState::new();
        let mut out = Vec::new();
        self.trace_pair(&mut state, 0, origin, destination, &mut out)?;
        Ok(DenseRoute {
            points: out
                .into_iter()
                .map(|(waypoint, option)| RoutePoint { waypoint, option })
                .collect(),
        })
    }

    fn trace_pair(
        &self,
        state: &mut trace::TurnState,
        index: usize,
        origin: Location,
        destination: Location,
        out: &mut Vec<(priboot_map::Waypoint, RoadOption)>,
    ) -> Result<(), PlanError> {
        let locate = |k: usize, l: Location| {
            let wp = self.map.driving_waypoint(l);
            let edge = self.graph.localize(self.map, l);
            match (wp, edge) {
                (Some(wp), Some(edge)) => Ok((wp, edge)),
                _ => Err(PlanError::Localize {
                    index: k,
                    location: l,
                }),
            }
        };
        let (origin_wp, start) = locate(index, origin)?;
        let (dest_wp, end) = locate(index + 1, destination)?;
        let mut route =
            search::astar(&self.graph, start.0, end.0).ok_or(PlanError::NoPath { from: index })?;
        route.push(end.1);
        trace::trace(
            self.map,
            &self.graph,
            state,
            &route,
            origin_wp,
            destination,
            dest_wp,
            out,
        )
    }
}
