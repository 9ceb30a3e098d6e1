//! InRouteTest (route deviation): ends the route when the ego is too far from the route.

use crate::route::RoutePath;
use priboot_map::Location;

/// Points checked beyond the current one.
pub const WINDOW: usize = 5;
/// Route deviation when more than this share of the route is driven far from it.
pub const MAX_ROUTE_PERCENTAGE: f64 = 30.0;

#[derive(Debug, Clone)]
pub struct InRouteTest {
    offroad_max_m: f64,
    offroad_min_m: f64,
    current_index: usize,
    out_route_distance: f64,
    in_safe_route: bool,
    failed: bool,
}

impl InRouteTest {
    /// `offroad_max_m`: 30 in LB2.0, 20 in PRIBOOT's fork; the safe distance is half of it.
    pub fn new(offroad_max_m: f64) -> Self {
        InRouteTest {
            offroad_max_m,
            offroad_min_m: offroad_max_m / 2.0,
            current_index: 0,
            out_route_distance: 0.0,
            in_safe_route: true,
            failed: false,
        }
    }

    /// Returns true on the tick the ego deviates.
    pub fn update(&mut self, route: &RoutePath, loc: &Location) -> bool {
        if self.failed {
            return false;
        }
        let end = (self.current_index + WINDOW + 1).min(route.len());
        let mut shortest = f64::INFINITY;
        let mut closest = None;
        for i in self.current_index..end {
            let r = route.location(i);
            let d = ((loc.x - r.x).powi(2) + (loc.y - r.y).powi(2)).sqrt();
            if d <= shortest {
                closest = Some(i);
                shortest = d;
            }
        }
        let Some(closest) = closest else { return false };
        if shortest == f64::INFINITY {
            return false;
        }
        let mut off_route = true;
        if shortest < self.offroad_max_m {
            off_route = false;
            self.in_safe_route = shortest < self.offroad_min_m;
        }
        if closest != self.current_index {
            let new_dist = route.accum_m(closest) - route.accum_m(self.current_index);
            if !self.in_safe_route {
                self.out_route_distance += new_dist;
                let pct = 100.0 * self.out_route_distance / route.length_m();
                if pct > MAX_ROUTE_PERCENTAGE {
                    off_route = true;
                }
            }
            self.current_index = closest;
        }
        if off_route {
            self.failed = true;
        }
        off_route
    }

    pub fn failed(&self) -> bool {
        self.failed
    }

    /// Route metres advanced while farther than the safe distance.
    pub fn out_route_distance_m(&self) -> f64 {
        self.out_route_distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::StraightRoad;

    /// Drives x 0..300 at 0.4 m/tick with lateral offset `dy(x)`; the x of the deviation.
    fn deviation_at(offroad_max: f64, dy: impl Fn(f64) -> f64) -> Option<f64> {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 300.0)).unwrap();
        let mut test = InRouteTest::new(offroad_max);
        let mut x = 0.0;
        while x < 300.0 {
            if test.update(&route, &Location::new(x, 1.75 + dy(x), 0.0)) {
                return Some(x);
            }
            x += 0.4;
        }
        None
    }

    #[test]
    fn thirty_metres_away_is_an_immediate_deviation() {
        let x = deviation_at(30.0, |x| if x > 100.0 { 30.5 } else { 0.0 });
        assert!(x.is_some_and(|x| (x - 100.0).abs() < 1.0), "{x:?}");
        assert_eq!(
            deviation_at(30.0, |x| if x > 100.0 { 29.0 } else { 0.0 }).map(|_| ()),
            Some(()),
            "29 m is beyond the 15 m safe distance: 30 % of the route ends it"
        );
        assert_eq!(
            deviation_at(30.0, |_| 14.0),
            None,
            "inside the safe distance"
        );
    }

    #[test]
    fn far_for_more_than_thirty_percent_of_the_route_deviates() {
        // 20 m away (between 15 and 30) from x = 100: the route ends once more than 90 m
        // (30 % of 300 m) have been driven that far.
        let x = deviation_at(30.0, |x| if x > 100.0 { 20.0 } else { 0.0 }).unwrap();
        assert!((x - 191.0).abs() < 2.0, "{x}");
        // 20 m for 80 m only, then back: no deviation.
        assert_eq!(
            deviation_at(30.0, |x| if (100.0..180.0).contains(&x) {
                20.0
            } else {
                0.0
            }),
            None
        );
    }

    #[test]
    fn priboot_deviates_at_twenty_metres() {
        let dy = |x: f64| {
            if (100.0..120.0).contains(&x) {
                21.0
            } else {
                0.0
            }
        };
        assert_eq!(deviation_at(30.0, dy), None);
        assert!(deviation_at(20.0, dy).is_some());
    }
}
