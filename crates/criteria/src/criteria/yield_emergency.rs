//! YieldToEmergencyVehicleTest: at the scenario's end, the ego must not be in front of the
//! emergency vehicle.

use crate::geom::{dot, sub};
use priboot_map::{Location, Transform};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    Init,
    Success,
    Failure,
}

#[derive(Debug, Clone)]
pub struct YieldToEmergencyVehicleTest {
    pub scenario: u32,
    status: Status,
}

impl YieldToEmergencyVehicleTest {
    pub fn new(scenario: u32) -> Self {
        YieldToEmergencyVehicleTest {
            scenario,
            status: Status::Init,
        }
    }

    pub fn update(&mut self, ego: &Location, ev: &Transform) {
        let ahead = dot(&ev.forward(), &sub(ego, &ev.location)) > 0.0;
        self.status = if ahead {
            Status::Failure
        } else {
            Status::Success
        };
    }

    /// True if terminating now raises the infraction.
    pub fn terminate(&self) -> bool {
        self.status == Status::Failure
    }
}
