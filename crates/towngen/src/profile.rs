//! A street's cross-section, the same on both sides of the centre line: driving lanes, an
//! optional parking lane, a curb strip (`shoulder`, like CARLA's towns) and a sidewalk.

/// Width of the curb strip between the roadway and the sidewalk (CARLA's towns use 0.3 m).
pub(crate) const CURB_W: f64 = 0.3;
pub(crate) const PARKING_W: f64 = 2.4;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Profile {
    /// Driving lanes per direction, 1..=3.
    pub lanes: u32,
    pub lane_w: f64,
    /// Width of the parking lane, 0 when the street has none.
    pub parking_w: f64,
    pub sidewalk_w: f64,
    pub speed_kmh: u32,
}

impl Profile {
    pub fn has_parking(&self) -> bool {
        self.parking_w > 0.0
    }

    /// Centre line to the outer edge of the sidewalk.
    pub fn half_width(&self) -> f64 {
        self.roadway_half_width() + self.sidewalk_w
    }

    /// Centre line to the curb (driving + parking + curb strip).
    pub fn roadway_half_width(&self) -> f64 {
        self.lanes as f64 * self.lane_w + self.parking_w + CURB_W
    }

    /// From the inner edge of the outermost driving lane to the outer edge of the sidewalk: what
    /// a right turn carries around the corner.
    pub fn corner_stack(&self) -> f64 {
        self.lane_w + self.parking_w + CURB_W + self.sidewalk_w
    }

    /// |lane id| of the parking lane, if any.
    pub fn parking_index(&self) -> Option<i32> {
        self.has_parking().then_some(self.lanes as i32 + 1)
    }

    /// |lane id| of the curb strip.
    pub fn curb_index(&self) -> i32 {
        self.lanes as i32 + 1 + self.has_parking() as i32
    }

    /// |lane id| of the sidewalk.
    pub fn sidewalk_index(&self) -> i32 {
        self.curb_index() + 1
    }
}
