//! A hand-made straight road for unit tests: x from 0 to `length`, two driving lanes
//! (lane -1 at y = +1.75 driving +x, lane +1 at y = -1.75 driving -x, 3.5 m wide) and a
//! junction between `junction.0` and `junction.1` (road 2; road 1 before it, road 3 after).

use crate::network::RoadNetwork;
use crate::signals::{SignalActor, TriggerVolume};
use priboot_map::{LaneChange, LaneMarkingType, LaneType, Location, Rotation, Transform, Waypoint};

pub const LANE_WIDTH: f64 = 3.5;

pub struct StraightRoad {
    pub length: f64,
    pub junction: (f64, f64),
}

impl StraightRoad {
    pub fn new() -> Self {
        StraightRoad {
            length: 400.0,
            junction: (200.0, 215.0),
        }
    }

    pub fn lane_point(&self, lane_id: i32, x: f64) -> Waypoint {
        let x = x.clamp(0.0, self.length);
        let (y, yaw) = if lane_id < 0 {
            (1.75, 0.0)
        } else {
            (-1.75, 180.0)
        };
        let in_junction = x >= self.junction.0 && x < self.junction.1;
        let road_id = if x < self.junction.0 {
            1
        } else if in_junction {
            2
        } else {
            3
        };
        Waypoint {
            road_id,
            section_id: 0,
            lane_id,
            s: x,
            transform: Transform {
                location: Location::new(x, y, 0.0),
                rotation: Rotation {
                    pitch: 0.0,
                    yaw,
                    roll: 0.0,
                },
            },
            lane_width: LANE_WIDTH,
            is_junction: in_junction,
            junction_id: if in_junction { 2 } else { -1 },
            lane_type: LaneType::DRIVING,
            lane_change: LaneChange::Both,
            left_marking: LaneMarkingType::Broken,
            right_marking: LaneMarkingType::Solid,
            lane_index: if lane_id < 0 { 0 } else { 1 },
        }
    }

    /// The dense route along lane -1 every metre from x0 to x1.
    pub fn route(&self, x0: f64, x1: f64) -> Vec<Transform> {
        let n = (x1 - x0).round() as usize;
        (0..=n)
            .map(|i| self.lane_point(-1, x0 + i as f64).transform)
            .collect()
    }

    /// An actor (light or stop) for lane -1 with its box centred `back` metres before the
    /// junction, pole at the roadside.
    pub fn signal(&self, id: u64, back: f64, extent: Location) -> SignalActor {
        let pole = Transform {
            location: Location::new(self.junction.0 - back, 5.0, 0.0),
            rotation: Rotation {
                pitch: 0.0,
                yaw: 90.0,
                roll: 0.0,
            },
        };
        // Box centre at (junction - back, 1.75): in the pole's frame (yaw 90) that is
        // x = dy = -3.25, y = -dx = 0.
        SignalActor {
            id,
            xodr_id: String::new(),
            transform: pole,
            trigger: TriggerVolume {
                location: Location::new(-3.25, 0.0, 0.0),
                extent,
            },
        }
    }
}

impl RoadNetwork for StraightRoad {
    fn waypoint(&self, loc: &Location, lane_type: LaneType) -> Option<Waypoint> {
        if !lane_type.intersects(LaneType::DRIVING) {
            return None;
        }
        let lane = if loc.y >= 0.0 { -1 } else { 1 };
        Some(self.lane_point(lane, loc.x))
    }

    fn next(&self, wp: &Waypoint, distance: f64) -> Option<Waypoint> {
        let x = if wp.lane_id < 0 {
            wp.s + distance
        } else {
            wp.s - distance
        };
        (0.0..=self.length)
            .contains(&x)
            .then(|| self.lane_point(wp.lane_id, x))
    }
}

/// An ego pose on the road facing +x (yaw 0) or another yaw.
pub fn pose(x: f64, y: f64, yaw: f64) -> Transform {
    Transform {
        location: Location::new(x, y, 0.0),
        rotation: Rotation {
            pitch: 0.0,
            yaw,
            roll: 0.0,
        },
    }
}
