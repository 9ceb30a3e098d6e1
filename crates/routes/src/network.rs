//! What the planner needs from a map: the five `carla.Map` / `carla.Waypoint` queries the
//! GlobalRoutePlanner uses. A trait so that tests can plan on tiny hand-made networks and a
//! simulator can plan on any map backend; [`priboot_map::Map`] implements it.

use priboot_map::{LaneType, Location, Map, Waypoint};

pub trait RoadNetwork {
    /// `map.get_topology()`: (entry, exit) waypoint pairs, one per lane segment and successor.
    fn topology(&self) -> Vec<(Waypoint, Waypoint)>;
    /// `waypoint.next(distance)`.
    fn next(&self, wp: &Waypoint, distance: f64) -> Vec<Waypoint>;
    /// `map.get_waypoint(location)` with CARLA's defaults: projected to the road, Driving lanes.
    fn driving_waypoint(&self, location: Location) -> Option<Waypoint>;
    /// `waypoint.get_left_lane()`.
    fn left_lane(&self, wp: &Waypoint) -> Option<Waypoint>;
    /// `waypoint.get_right_lane()`.
    fn right_lane(&self, wp: &Waypoint) -> Option<Waypoint>;
}

impl RoadNetwork for Map {
    fn topology(&self) -> Vec<(Waypoint, Waypoint)> {
        Map::topology(self)
    }
    fn next(&self, wp: &Waypoint, distance: f64) -> Vec<Waypoint> {
        Map::next(self, wp, distance)
    }
    fn driving_waypoint(&self, location: Location) -> Option<Waypoint> {
        self.get_waypoint(location, true, LaneType::DRIVING)
    }
    fn left_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        Map::left_lane(self, wp)
    }
    fn right_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        Map::right_lane(self, wp)
    }
}
