//! The dense route as every criterion sees it: transforms, forward vectors and the
//! cumulative distances scenario_runner precomputes.

use crate::error::CriteriaError;
use crate::geom::{carla_distance, dot, sub};
use priboot_map::{Location, Transform};
use priboot_scoring::messages::round_to;

/// The Leaderboard spawns the ego at the route's first transform raised by this much, and
/// raises it *in place* (`route[0][0].location.z += 0.5`), so every criterion and
/// `meta.route_length` see the first point 0.5 m up.
pub const EGO_SPAWN_LIFT_M: f64 = 0.5;

#[derive(Debug, Clone)]
pub struct RoutePath {
    transforms: Vec<Transform>,
    forwards: Vec<Location>,
    /// Cumulative distance to each point, metres (point 0: 0).
    accum_m: Vec<f64>,
    /// Cumulative distance as a percentage of the total.
    accum_pct: Vec<f64>,
}

impl RoutePath {
    /// The route as the Leaderboard's criteria hold it: `route` as planned, with the first
    /// point lifted by [`EGO_SPAWN_LIFT_M`].
    pub fn leaderboard(route: &[Transform]) -> Result<RoutePath, CriteriaError> {
        let mut lifted = route.to_vec();
        if let Some(first) = lifted.first_mut() {
            first.location.z += EGO_SPAWN_LIFT_M;
        }
        RoutePath::new(&lifted)
    }

    /// The route exactly as given. Needs at least two points and a positive length
    /// (scenario_runner divides by it).
    pub fn new(route: &[Transform]) -> Result<RoutePath, CriteriaError> {
        if route.len() < 2 {
            return Err(CriteriaError::RouteTooShort {
                points: route.len(),
            });
        }
        if let Some(i) = route.iter().position(|t| {
            ![
                t.location.x,
                t.location.y,
                t.location.z,
                t.rotation.pitch,
                t.rotation.yaw,
                t.rotation.roll,
            ]
            .iter()
            .all(|v| v.is_finite())
        }) {
            return Err(CriteriaError::NonFiniteRoutePoint { index: i });
        }
        let mut accum_m = Vec::with_capacity(route.len());
        let mut total = 0.0;
        for (i, t) in route.iter().enumerate() {
            if i > 0 {
                total += carla_distance(&t.location, &route[i - 1].location);
            }
            accum_m.push(total);
        }
        if total.is_nan() || total <= 0.0 {
            return Err(CriteriaError::ZeroLengthRoute);
        }
        let accum_pct = accum_m.iter().map(|d| d / total * 100.0).collect();
        Ok(RoutePath {
            transforms: route.to_vec(),
            forwards: route.iter().map(|t| t.forward()).collect(),
            accum_m,
            accum_pct,
        })
    }

    pub fn len(&self) -> usize {
        self.transforms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.transforms.is_empty()
    }

    pub fn transforms(&self) -> &[Transform] {
        &self.transforms
    }

    pub fn location(&self, i: usize) -> &Location {
        &self.transforms[i].location
    }

    pub fn accum_m(&self, i: usize) -> f64 {
        self.accum_m[i]
    }

    pub fn accum_pct(&self, i: usize) -> f64 {
        self.accum_pct[i]
    }

    /// Total length, metres (unrounded).
    pub fn length_m(&self) -> f64 {
        self.accum_m[self.accum_m.len() - 1]
    }

    /// `meta.route_length` as the Leaderboard writes it: rounded to 3 decimals.
    pub fn lb_route_length(&self) -> f64 {
        round_to(self.length_m(), 3)
    }

    /// scenario_runner's "passed" test: (ego − point) · point forward > 0.
    pub fn passed(&self, i: usize, loc: &Location) -> bool {
        dot(&sub(loc, &self.transforms[i].location), &self.forwards[i]) > 0.0
    }

    /// Furthest passed point among `from..=from + window` (clipped), or `from` if none.
    pub fn advance(&self, from: usize, window: usize, loc: &Location) -> usize {
        let end = (from + window + 1).min(self.len());
        (from..end)
            .rev()
            .find(|&i| self.passed(i, loc))
            .unwrap_or(from)
    }
}
