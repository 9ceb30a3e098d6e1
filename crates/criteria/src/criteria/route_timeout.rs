//! RouteTimeoutBehavior (scenario_runner `timer.py`): a time budget that grows as the ego
//! advances along the route.

use crate::route::RoutePath;
use priboot_map::Location;

pub const MIN_TIMEOUT_S: f64 = 300.0;
/// Seconds granted per metre advanced = 1 / (this % of the speed limit in m/s).
pub const TIMEOUT_ROUTE_PERC: f64 = 10.0;
pub const WINDOW: usize = 3;
/// Used when the tick's speed limit is not a positive number (CARLA would divide by zero).
pub const FALLBACK_SPEED_LIMIT_KMH: f64 = 30.0;

#[derive(Debug, Clone)]
pub struct RouteTimeout {
    start_time: Option<f64>,
    timeout_value: f64,
    current_index: usize,
    timed_out: bool,
}

impl Default for RouteTimeout {
    fn default() -> Self {
        RouteTimeout {
            start_time: None,
            timeout_value: MIN_TIMEOUT_S,
            current_index: 0,
            timed_out: false,
        }
    }
}

impl RouteTimeout {
    pub fn new() -> Self {
        Self::default()
    }

    /// Returns true on the tick the budget runs out.
    pub fn update(
        &mut self,
        route: &RoutePath,
        loc: &Location,
        speed_limit_kmh: f64,
        time_s: f64,
    ) -> bool {
        let start = *self.start_time.get_or_insert(time_s);
        if self.timed_out {
            return false;
        }
        let new_index = route.advance(self.current_index, WINDOW, loc);
        if new_index > self.current_index {
            let dist = route.accum_m(new_index) - route.accum_m(self.current_index);
            let limit = if speed_limit_kmh > 0.0 && speed_limit_kmh.is_finite() {
                speed_limit_kmh
            } else {
                FALLBACK_SPEED_LIMIT_KMH
            };
            let timeout_speed = limit / 3.6 * TIMEOUT_ROUTE_PERC / 100.0;
            self.timeout_value += dist / timeout_speed;
            self.current_index = new_index;
        }
        if time_s - start > self.timeout_value {
            self.timed_out = true;
            return true;
        }
        false
    }

    /// The budget so far, seconds since the route started.
    pub fn budget_s(&self) -> f64 {
        self.timeout_value
    }

    pub fn timed_out(&self) -> bool {
        self.timed_out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::StraightRoad;

    #[test]
    fn budget_is_300_s_plus_ten_seconds_per_metre_at_one_mps() {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 300.0)).unwrap();
        // Creeping at 0.2 m/s under a 36 km/h limit (10 m/s → 1 s per metre): the budget
        // grows 0.2 s per second, so it runs out at t0 + 300 / 0.8 = 375 s.
        let mut rt = RouteTimeout::new();
        let mut k = 0u32;
        let end = loop {
            k += 1;
            let t = 0.05 * k as f64;
            let loc = Location::new(0.2 * t, 1.75, 0.0);
            if rt.update(&route, &loc, 36.0, t) {
                break t;
            }
            assert!(k < 20_000);
        };
        assert!((end - 375.0).abs() < 1.5, "{end}");
        // Standing still: exactly the 300 s minimum.
        let mut rt = RouteTimeout::new();
        let mut k = 0u32;
        let end = loop {
            k += 1;
            let t = 0.05 * k as f64;
            if rt.update(&route, &Location::new(-1.0, 1.75, 0.0), 36.0, t) {
                break t;
            }
        };
        assert!(end > 300.05 && end < 300.15, "{end}");
    }
}
