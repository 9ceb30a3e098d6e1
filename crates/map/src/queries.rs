//! CARLA's map queries on a built [`Map`]. IN PROGRESS: the signatures are final; bodies
//! that still return empty answers say so.

use std::collections::HashMap;

use crate::error::MapError;
use crate::index::SpatialIndex;
use crate::map::{LaneInfo, Map, MapBounds};
use crate::model::OpenDrive;
use crate::signals::SignalInfo;
use crate::types::{LaneType, Location, Waypoint};

pub(crate) fn build_map(name: String, _file: &str, odr: OpenDrive) -> Result<Map, MapError> {
    let road_by_id: HashMap<u32, u32> = odr
        .roads
        .iter()
        .enumerate()
        .map(|(i, r)| (r.id, i as u32))
        .collect();
    let lanes: Vec<LaneInfo> = Vec::new();
    Ok(Map {
        name,
        odr,
        road_by_id,
        lanes,
        section_first_lane: Vec::new(),
        links: Vec::new(),
        index: SpatialIndex::default(),
        signals: Vec::new(),
    })
}

impl Map {
    /// `get_waypoint_xodr(road_id, lane_id, s)`: the waypoint on that lane at road s, or
    /// `None` when the road, the s (outside [0, length)) or the lane at s does not exist.
    pub fn waypoint_xodr(&self, _road_id: u32, _lane_id: i32, _s: f64) -> Option<Waypoint> {
        None // IN PROGRESS
    }

    /// `generate_waypoints(distance)`: waypoints every `distance` metres on every driving
    /// lane of every road.
    pub fn generate_waypoints(&self, _distance: f64) -> Vec<Waypoint> {
        Vec::new() // IN PROGRESS
    }

    /// `waypoint.next(distance)`: the waypoints `distance` ahead in the lane's driving
    /// direction, following every successor lane (several after a junction entry).
    pub fn next(&self, _wp: &Waypoint, _distance: f64) -> Vec<Waypoint> {
        Vec::new() // IN PROGRESS
    }

    /// `waypoint.previous(distance)`: as `next`, against the driving direction.
    pub fn previous(&self, _wp: &Waypoint, _distance: f64) -> Vec<Waypoint> {
        Vec::new() // IN PROGRESS
    }

    /// `get_topology()`: (entry, exit) pairs, one per driving lane section and successor.
    pub fn topology(&self) -> Vec<(Waypoint, Waypoint)> {
        Vec::new() // IN PROGRESS
    }

    /// `get_waypoint(location, project_to_road, lane_type)`: the nearest lane-centre point of
    /// a lane whose type intersects `lane_type`; with `project_to_road == false` only when the
    /// location lies inside that lane (within half its width).
    pub fn get_waypoint(
        &self,
        _location: Location,
        _project_to_road: bool,
        _lane_type: LaneType,
    ) -> Option<Waypoint> {
        None // IN PROGRESS
    }

    /// `waypoint.get_left_lane()`: the lane to the driver's left (across the centre line for
    /// lane +-1, then driving the other way), any type.
    pub fn left_lane(&self, _wp: &Waypoint) -> Option<Waypoint> {
        None // IN PROGRESS
    }

    /// `waypoint.get_right_lane()`: the lane to the driver's right, any type.
    pub fn right_lane(&self, _wp: &Waypoint) -> Option<Waypoint> {
        None // IN PROGRESS
    }

    /// Speed limit in m/s at a waypoint (lane `<speed>`, else the road `<type>` record).
    pub fn speed_limit_mps(&self, _wp: &Waypoint) -> Option<f64> {
        None // IN PROGRESS
    }

    /// Traffic lights and stop/yield signs that govern the waypoint's lane, on its road.
    pub fn signals_for_lane(&self, _wp: &Waypoint) -> Vec<&SignalInfo> {
        Vec::new() // IN PROGRESS
    }

    /// Lane borders (left, right in the driver's view) sampled every ~`step` m over the lane's
    /// section, CARLA frame: for lane polygons (BEV, renderer).
    pub fn lane_borders(&self, _lane_index: u32, _step: f64) -> (Vec<Location>, Vec<Location>) {
        (Vec::new(), Vec::new()) // IN PROGRESS
    }

    /// Bounds of all lanes, CARLA frame.
    pub fn bounds(&self) -> MapBounds {
        MapBounds::default() // IN PROGRESS
    }
}
