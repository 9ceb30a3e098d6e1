//! RouteCompletionTest: RC from the furthest passed route point (window 2), success when
//! RC > 99 % and the ego is within 10 m of the last point.

use crate::route::RoutePath;
use priboot_map::Location;
use priboot_scoring::messages::round_to;

pub const WINDOW: usize = 2;
pub const DISTANCE_THRESHOLD_M: f64 = 10.0;
pub const PERCENTAGE_THRESHOLD: f64 = 99.0;

#[derive(Debug, Clone, Default)]
pub struct RouteCompletionTest {
    index: usize,
    /// RC in percent, rounded to 2 decimals (100 once successful).
    rc: f64,
    success: bool,
}

impl RouteCompletionTest {
    pub fn new() -> Self {
        Self::default()
    }

    /// Returns true on the tick the route is completed (and on every later one).
    pub fn update(&mut self, route: &RoutePath, loc: &Location) -> bool {
        if self.success {
            return true;
        }
        let end = (self.index + WINDOW + 1).min(route.len());
        let mut value = self.rc;
        for i in self.index..end {
            if route.passed(i, loc) {
                self.index = i;
                value = route.accum_pct(i);
            }
        }
        self.rc = round_to(value, 2);
        let last = route.location(route.len() - 1);
        if self.rc > PERCENTAGE_THRESHOLD && loc.distance(last) < DISTANCE_THRESHOLD_M {
            self.success = true;
            self.rc = 100.0;
        }
        self.success
    }

    pub fn route_completion(&self) -> f64 {
        self.rc
    }

    pub fn index(&self) -> usize {
        self.index
    }

    pub fn succeeded(&self) -> bool {
        self.success
    }
}
