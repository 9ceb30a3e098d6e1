//! How well ego poses agree with the map's driving lanes: the check that an import put the
//! hero where CARLA had it (on a lane, facing along it).

use priboot_map::{LaneType, Location, Map};
use priboot_snapshot::Pose;

/// Heading within this of the lane's counts as agreeing, degrees.
pub const HEADING_TOLERANCE_DEG: f64 = 20.0;

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LaneAgreement {
    pub frames: usize,
    /// Frames within half a lane width of the nearest driving-lane centre.
    pub on_lane: usize,
    /// Frames whose yaw is within [`HEADING_TOLERANCE_DEG`] of that lane's direction.
    pub heading_agrees: usize,
    pub max_distance_m: f64,
    pub mean_heading_error_deg: f64,
    pub max_heading_error_deg: f64,
}

impl LaneAgreement {
    pub fn on_lane_fraction(&self) -> f64 {
        self.on_lane as f64 / self.frames.max(1) as f64
    }
    pub fn heading_fraction(&self) -> f64 {
        self.heading_agrees as f64 / self.frames.max(1) as f64
    }
}

/// Signed difference `a - b` of two angles in degrees, in [-180, 180).
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}

/// Compares each pose with the nearest driving lane.
pub fn lane_agreement<'a>(map: &Map, poses: impl IntoIterator<Item = &'a Pose>) -> LaneAgreement {
    let mut s = LaneAgreement::default();
    let mut heading_sum = 0.0;
    for p in poses {
        s.frames += 1;
        let l = p.location;
        let Some(wp) = map.get_waypoint(Location::new(l.x, l.y, l.z), true, LaneType::DRIVING)
        else {
            continue;
        };
        let d = wp.location().distance_2d(&Location::new(l.x, l.y, l.z));
        s.max_distance_m = s.max_distance_m.max(d);
        if d <= 0.5 * wp.lane_width {
            s.on_lane += 1;
        }
        let h = angle_diff_deg(p.yaw_deg, wp.transform.rotation.yaw).abs();
        heading_sum += h;
        s.max_heading_error_deg = s.max_heading_error_deg.max(h);
        if h <= HEADING_TOLERANCE_DEG {
            s.heading_agrees += 1;
        }
    }
    s.mean_heading_error_deg = heading_sum / s.frames.max(1) as f64;
    s
}
