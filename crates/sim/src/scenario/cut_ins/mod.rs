//! Cut-ins, sudden braking and ego-side scenarios: HardBreakRoute, ParkingCutIn, StaticCutIn,
//! HighwayCutIn, ParkingExit, ControlLoss, YieldToEmergencyVehicle (facts §8.3; one module
//! per type, shared helpers in [`common`]).
//!
//! Blocking (LB2.0 `ScenarioTimeout`): ParkingExit only. YieldToEmergencyVehicle brings its
//! own criterion through the `YieldTest*` / `EmergencyVehicle` hooks.

pub mod common;
pub mod control_loss;
pub mod hard_break;
pub mod highway_cut_in;
pub mod parking_cut_in;
pub mod parking_exit;
pub mod static_cut_in;
pub mod yield_ev;

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// The types this family implements.
pub const TYPES: [&str; 7] = [
    "HardBreakRoute",
    "ParkingCutIn",
    "StaticCutIn",
    "HighwayCutIn",
    "ParkingExit",
    "ControlLoss",
    "YieldToEmergencyVehicle",
];

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    Some(match cfg.scenario_type.as_str() {
        "HardBreakRoute" => hard_break::build(),
        "ParkingCutIn" => parking_cut_in::build(cfg),
        "StaticCutIn" => static_cut_in::build(cfg),
        "HighwayCutIn" => highway_cut_in::build(cfg),
        "ParkingExit" => parking_exit::build(cfg),
        "ControlLoss" => control_loss::build(),
        "YieldToEmergencyVehicle" => yield_ev::build(cfg),
        _ => return None,
    })
}
