//! The dense route: what `interpolate_trajectory` hands the agent and the scorer measures.

use crate::carla_math::carla_distance;
use crate::model::{Route, ScenarioConfig, TriggerPoint};
use priboot_map::{Location, Waypoint};

/// CARLA's `agents.navigation.local_planner.RoadOption`, with its integer values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadOption {
    Void = -1,
    Left = 1,
    Right = 2,
    Straight = 3,
    LaneFollow = 4,
    ChangeLaneLeft = 5,
    ChangeLaneRight = 6,
}

impl RoadOption {
    /// CARLA's Python name, e.g. "LANEFOLLOW".
    pub fn name(self) -> &'static str {
        match self {
            RoadOption::Void => "VOID",
            RoadOption::Left => "LEFT",
            RoadOption::Right => "RIGHT",
            RoadOption::Straight => "STRAIGHT",
            RoadOption::LaneFollow => "LANEFOLLOW",
            RoadOption::ChangeLaneLeft => "CHANGELANELEFT",
            RoadOption::ChangeLaneRight => "CHANGELANERIGHT",
        }
    }
}

/// One point of the dense route: a lane-centre waypoint and the manoeuvre it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoutePoint {
    pub waypoint: Waypoint,
    pub option: RoadOption,
}

impl RoutePoint {
    pub fn location(&self) -> Location {
        self.waypoint.transform.location
    }
}

/// The dense route through a route's keypoints, as the Leaderboard builds it: the concatenated
/// `trace_route` of every consecutive keypoint pair, points ~1 m apart. Consecutive pairs may
/// repeat a point at their seam, exactly as in the Leaderboard (the repeat adds 0 m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DenseRoute {
    pub points: Vec<RoutePoint>,
}

/// Route-point distance under which a trigger counts as on the route (LB `DIST_THRESHOLD`), m.
pub const SCENARIO_DIST_THRESHOLD_M: f64 = 2.0;
/// Yaw difference under which a trigger counts as on the route (LB `ANGLE_THRESHOLD`), degrees.
pub const SCENARIO_ANGLE_THRESHOLD_DEG: f64 = 10.0;
/// The Leaderboard spawns the ego at the first route point raised by this much (m).
pub const EGO_SPAWN_LIFT_M: f64 = 0.5;

impl DenseRoute {
    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Sum of 3-D distances between consecutive points (each in single precision, as CARLA's
    /// `Location` arithmetic), metres, unrounded.
    pub fn length_m(&self) -> f64 {
        path_length(self.points.iter().map(RoutePoint::location))
    }

    /// The route length the Leaderboard records as `meta.route_length`, metres, rounded to
    /// 3 decimals. The Leaderboard raises the ego's spawn transform by 0.5 m, and that
    /// transform *is* the first route point (shared object), so the first gap is measured
    /// from 0.5 m above the first point. This reproduces CARLA's recorded lengths exactly;
    /// [`Self::length_m`] is the plain geometric length.
    pub fn leaderboard_route_length_m(&self) -> f64 {
        let mut locs: Vec<Location> = self.points.iter().map(RoutePoint::location).collect();
        if let Some(first) = locs.first_mut() {
            first.z += EGO_SPAWN_LIFT_M;
        }
        round3(path_length(locs.into_iter()))
    }

    /// LB's `is_scenario_at_route`: the trigger is kept when some route point lies within
    /// 2.0 m in the ground plane, the signed height difference (trigger − point) is below
    /// 2.0 m, and the yaw difference (mod 360) is within 10°.
    pub fn is_scenario_at_route(&self, trigger: &TriggerPoint) -> bool {
        self.points.iter().any(|p| {
            let t = &p.waypoint.transform;
            let dx = trigger.location.x - t.location.x;
            let dy = trigger.location.y - t.location.y;
            let dz = trigger.location.z - t.location.z;
            let dyaw = (trigger.yaw_deg - t.rotation.yaw).rem_euclid(360.0);
            dz < SCENARIO_DIST_THRESHOLD_M
                && dx.hypot(dy) < SCENARIO_DIST_THRESHOLD_M
                && !(SCENARIO_ANGLE_THRESHOLD_DEG..=360.0 - SCENARIO_ANGLE_THRESHOLD_DEG)
                    .contains(&dyaw)
        })
    }
}

impl DenseRoute {
    /// The route's scenarios the Leaderboard keeps (`_filter_scenarios`): those whose trigger
    /// point passes [`Self::is_scenario_at_route`], in file order.
    pub fn scenarios_on_route<'r>(&self, route: &'r Route) -> Vec<&'r ScenarioConfig> {
        route
            .scenarios
            .iter()
            .filter(|s| self.is_scenario_at_route(&s.trigger))
            .collect()
    }
}

fn path_length(mut it: impl Iterator<Item = Location>) -> f64 {
    let Some(mut prev) = it.next() else {
        return 0.0;
    };
    let mut total = 0.0;
    for l in it {
        total += carla_distance(&l, &prev);
        prev = l;
    }
    total
}

/// Python's `round(x, 3)` for the values at hand (ties at exactly .0005 aside).
fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}
