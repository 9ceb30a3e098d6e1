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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::StraightRoad;

    fn at(x: f64) -> Location {
        Location::new(x, 1.75, 0.0)
    }

    #[test]
    fn completes_near_the_end_and_never_decreases() {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut rc = RouteCompletionTest::new();
        let mut last = 0.0;
        let mut x = 0.0;
        while !rc.update(&route, &at(x)) {
            assert!(rc.route_completion() >= last);
            last = rc.route_completion();
            x += 0.4;
            assert!(x < 101.0, "never completed, RC {last}");
        }
        assert_eq!(rc.route_completion(), 100.0);
        // Passing point 99 gives RC = 99, not > 99: the last point must be passed.
        assert!(x > 100.0 && x < 100.5, "{x}");
    }

    #[test]
    fn stopping_short_or_turning_back_keeps_rc() {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut rc = RouteCompletionTest::new();
        let mut x = 0.0;
        while x <= 50.0 {
            rc.update(&route, &at(x));
            x += 0.4;
        }
        // Last update at x = 50.0 - tiny: point 49 passed, point 50 not.
        assert_eq!(rc.route_completion(), 50.0 - 1.0);
        for back in [40.0, 10.0, 0.0] {
            assert!(!rc.update(&route, &at(back)));
        }
        assert_eq!(rc.route_completion(), 49.0);
    }

    #[test]
    fn the_window_moves_at_most_two_points_per_tick() {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut rc = RouteCompletionTest::new();
        // Teleported to the end: RC only creeps forward by the window, and a route end
        // reached that way still completes once the index gets there.
        rc.update(&route, &at(100.2));
        assert_eq!(rc.route_completion(), 2.0);
        let mut ticks = 1;
        loop {
            ticks += 1;
            if rc.update(&route, &at(100.2)) {
                break;
            }
            assert!(ticks < 100);
        }
        // Index 2k after k ticks: the last point (100) is reached on tick 50.
        assert_eq!(ticks, 50);
        // Just short of the last point it can never complete: RC 99 is not > 99.
        let mut rc = RouteCompletionTest::new();
        for _ in 0..100 {
            assert!(!rc.update(&route, &at(99.9)));
        }
        assert_eq!(rc.route_completion(), 99.0);
    }
}
