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
        self.outside_lane_active = is_outside_driving_lanes(loc, driving, parking);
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
