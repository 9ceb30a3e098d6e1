//! OutsideRouteLanesTest: the share of the completed route driven outside the driving /
//! parking lanes or in a lane of the opposite direction. One event per route, updated as
//! the ego advances.

use crate::geom::carla_distance;
use crate::route::RoutePath;
use priboot_map::{Location, Waypoint};

/// Allowed distance beyond half the lane width (the mini-shoulder between lane and sidewalk).
pub const ALLOWED_OUT_DISTANCE_M: f64 = 0.5;
/// Leaving a junction, the ego must face within this angle of the lane.
pub const MAX_VEHICLE_ANGLE_DEG: f64 = 120.0;
/// A lane-yaw jump larger than this between ticks means the ego crossed into the other
/// direction (or back).
pub const MAX_WAYPOINT_ANGLE_DEG: f64 = 150.0;
pub const WINDOW: usize = 3;

#[derive(Debug, Clone)]
pub struct OutsideRouteLanesTest {
    current_index: usize,
    outside_lane_active: bool,
    wrong_lane_active: bool,
    last_road_lane: Option<(u32, i32)>,
    last_ego_waypoint: Option<Waypoint>,
    total_distance: f64,
    wrong_distance: f64,
    wrong_direction_active: bool,
    /// False while a scenario suspends the outside-lanes judgement (ParkingExit).
    outside_lanes_judged: bool,
    /// (metres, percentage) once the event exists.
    event: Option<(f64, f64)>,
}

impl Default for OutsideRouteLanesTest {
    fn default() -> Self {
        OutsideRouteLanesTest {
            current_index: 0,
            outside_lane_active: false,
            wrong_lane_active: false,
            last_road_lane: None,
            last_ego_waypoint: None,
            total_distance: 0.0,
            wrong_distance: 0.0,
            wrong_direction_active: true,
            outside_lanes_judged: true,
            event: None,
        }
    }
}

impl OutsideRouteLanesTest {
    pub fn new() -> Self {
        Self::default()
    }

    /// `driving` / `parking`: nearest lane waypoints of those types at the ego location.
    /// Returns true on the tick the event is first created.
    pub fn update(
        &mut self,
        route: &RoutePath,
        loc: &Location,
        ego_yaw_deg: f64,
        driving: Option<&Waypoint>,
        parking: Option<&Waypoint>,
        switch: Option<bool>,
    ) -> bool {
        if let Some(active) = switch {
            self.wrong_direction_active = active;
        }
        self.outside_lane_active =
            self.outside_lanes_judged && is_outside_driving_lanes(loc, driving, parking);
        if let Some(wp) = driving {
            self.update_wrong_lane(wp, ego_yaw_deg);
        }
        let off = self.is_off();
        let created_before = self.event.is_some();
        let start = self.current_index + 1;
        let end = (self.current_index + WINDOW + 1).min(route.len());
        for i in start..end {
            if route.passed(i, loc) {
                let d = carla_distance(route.location(self.current_index), route.location(i));
                self.total_distance += d;
                if off {
                    self.wrong_distance += d;
                }
                if self.wrong_distance != 0.0 {
                    self.event = Some((
                        self.wrong_distance,
                        self.wrong_distance / self.total_distance * 100.0,
                    ));
                }
                self.current_index = i;
            }
        }
        !created_before && self.event.is_some()
    }

    fn update_wrong_lane(&mut self, wp: &Waypoint, ego_yaw_deg: f64) {
        let key = (wp.road_id, wp.lane_id);
        // The first tick compares against the ego's own waypoint (scenario_runner takes it
        // at construction, before the ego moves).
        let last = self.last_ego_waypoint.unwrap_or(*wp);
        if wp.is_junction {
            self.wrong_lane_active = false;
        } else if self.last_road_lane != Some(key) {
            if last.is_junction {
                let wp_yaw = wp.transform.rotation.yaw.rem_euclid(360.0);
                let ego_yaw = ego_yaw_deg.rem_euclid(360.0);
                let angle = (wp_yaw - ego_yaw).rem_euclid(360.0);
                // Right direction: angle < 120 or angle > 240.
                self.wrong_lane_active =
                    (MAX_VEHICLE_ANGLE_DEG..=360.0 - MAX_VEHICLE_ANGLE_DEG).contains(&angle);
            } else {
                let last_yaw = last.transform.rotation.yaw.rem_euclid(360.0);
                let wp_yaw = wp.transform.rotation.yaw.rem_euclid(360.0);
                let angle = (last_yaw - wp_yaw).rem_euclid(360.0);
                if angle > MAX_WAYPOINT_ANGLE_DEG && angle < 360.0 - MAX_WAYPOINT_ANGLE_DEG {
                    self.wrong_lane_active = !self.wrong_lane_active;
                }
            }
        }
        self.last_road_lane = Some(key);
        self.last_ego_waypoint = Some(*wp);
    }

    /// `AC_SwitchOutsideRouteLanesTest`: whether being outside the lanes is judged.
    pub fn set_outside_lanes_active(&mut self, judged: bool) {
        self.outside_lanes_judged = judged;
    }

    /// Outside the lanes, or (while not suspended) in a wrong-direction lane, this tick.
    pub fn is_off(&self) -> bool {
        self.outside_lane_active || (self.wrong_direction_active && self.wrong_lane_active)
    }

    pub fn outside_lane_active(&self) -> bool {
        self.outside_lane_active
    }

    pub fn wrong_lane_active(&self) -> bool {
        self.wrong_lane_active
    }

    /// (metres outside, unrounded percentage of the completed route), once there is any.
    pub fn event(&self) -> Option<(f64, f64)> {
        self.event
    }

    pub fn total_distance_m(&self) -> f64 {
        self.total_distance
    }
}

/// Outside when farther from the nearer of the two lane centres than its half width + 0.5 m.
pub fn is_outside_driving_lanes(
    loc: &Location,
    driving: Option<&Waypoint>,
    parking: Option<&Waypoint>,
) -> bool {
    let d = driving.map(|w| (loc.distance(&w.location()), w.lane_width));
    let p = parking.map(|w| (loc.distance(&w.location()), w.lane_width));
    // On a tie the parking lane wins, as in scenario_runner (`driving >= parking`).
    let chosen = match (d, p) {
        (Some(d), Some(p)) => {
            if d.0 >= p.0 {
                p
            } else {
                d
            }
        }
        (Some(d), None) => d,
        (None, Some(p)) => p,
        (None, None) => return true,
    };
    chosen.0 > chosen.1 / 2.0 + ALLOWED_OUT_DISTANCE_M
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::RoadNetwork;
    use crate::testnet::StraightRoad;
    use priboot_map::LaneType;

    /// Drives x from 0 to 100 at 0.4 m per tick with (y, yaw) from `lateral(x)`.
    fn drive(
        switch_at_start: Option<bool>,
        lateral: impl Fn(f64) -> (f64, f64),
    ) -> OutsideRouteLanesTest {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut test = OutsideRouteLanesTest::new();
        let mut x = 0.0;
        let mut first = true;
        while x < 100.5 {
            let (y, yaw) = lateral(x);
            let loc = Location::new(x, y, 0.0);
            let wp = road.waypoint(&loc, LaneType::DRIVING);
            let switch = if first { switch_at_start } else { None };
            test.update(&route, &loc, yaw, wp.as_ref(), None, switch);
            first = false;
            x += 0.4;
        }
        test
    }

    #[test]
    fn driving_on_the_sidewalk_counts_its_share_of_the_route() {
        let t = drive(None, |x| {
            if (40.0..60.0).contains(&x) {
                (6.0, 0.0)
            } else {
                (1.75, 0.0)
            }
        });
        let (m, p) = t.event().expect("an event");
        // Points passed while outside: those crossed between x = 40 and 60 (one metre each;
        // the window bookkeeping credits a point on the tick it is passed).
        assert!((m - 20.0).abs() <= 1.0, "{m}");
        assert!((p - m).abs() < 1e-9, "{p} vs {m} on a 100 m route");
        assert!((t.total_distance_m() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn the_half_metre_allowance_is_not_outside() {
        // 1.75 (half lane) + 0.5 allowance − 5 cm from the lane centre.
        let t = drive(None, |_| (1.75 + 2.2, 0.0));
        assert_eq!(t.event(), None);
        let t = drive(None, |x| {
            if x > 50.0 {
                (1.75 + 2.3, 0.0)
            } else {
                (1.75, 0.0)
            }
        });
        assert!(t.event().is_some());
    }

    #[test]
    fn invading_the_opposite_lane_counts_unless_a_scenario_allows_it() {
        let overtake = |x: f64| {
            if (40.0..60.0).contains(&x) {
                (-1.75, 0.0)
            } else {
                (1.75, 0.0)
            }
        };
        let t = drive(None, overtake);
        let (m, _) = t.event().expect("wrong-lane event");
        assert!((m - 20.0).abs() <= 1.0, "{m}");
        assert!(!t.wrong_lane_active(), "back in its lane");
        let t = drive(Some(false), overtake);
        assert_eq!(t.event(), None, "suspended by AC_SwitchWrongDirectionTest");
        let t = drive(None, |_| (1.75, 0.0));
        assert_eq!(t.event(), None);
    }

    #[test]
    fn leaving_a_junction_against_the_lane_is_wrong() {
        // Enter the junction in lane -1, leave it in lane +1 still heading +x (yaw 0): the
        // lane there points the other way (yaw 180), 180 deg off.
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(150.0, 260.0)).unwrap();
        let mut test = OutsideRouteLanesTest::new();
        let mut x = 150.0;
        while x < 260.0 {
            let y = if x < 205.0 { 1.75 } else { -1.75 };
            let loc = Location::new(x, y, 0.0);
            let wp = road.waypoint(&loc, LaneType::DRIVING);
            test.update(&route, &loc, 0.0, wp.as_ref(), None, None);
            x += 0.4;
        }
        assert!(test.wrong_lane_active());
        let (m, _) = test.event().unwrap();
        assert!((m - 45.0).abs() <= 1.0, "{m}");
    }
}
