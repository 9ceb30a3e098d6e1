//! Junction scenarios without actor flows: `BlockedIntersection`, `PriorityAtJunction`,
//! `OppositeVehicleRunningRedLight`, `OppositeVehicleTakingPriority`,
//! `VehicleTurningRoute(Pedestrian)`, and Bench2Drive's `T_Junction` and `Vanilla*` turns.
//! (The junction turns with actor flows and `CrossingBicycleFlow` live in [`super::flows`].)
//!
//! Each finds the junction the route crosses next after its trigger point
//! ([`geometry::route_junction`]): scenario_runner walks the map from the trigger; the route
//! is the path the ego actually takes through it.

pub mod blocked;
pub mod geometry;
pub mod lights;
pub mod opposite;
pub mod turning;

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    if let Some(s) = lights::build(cfg) {
        return Some(Ok(Box::new(s)));
    }
    let built: Result<Box<dyn Scenario>, ScenarioError> = match cfg.scenario_type.as_str() {
        "BlockedIntersection" => Ok(Box::new(blocked::BlockedIntersection::new())),
        "OppositeVehicleRunningRedLight" => {
            opposite::OppositeVehicle::new(cfg, true).map(|s| Box::new(s) as Box<dyn Scenario>)
        }
        "OppositeVehicleTakingPriority" => {
            opposite::OppositeVehicle::new(cfg, false).map(|s| Box::new(s) as Box<dyn Scenario>)
        }
        "VehicleTurningRoute" => Ok(Box::new(turning::VehicleTurning::cyclist())),
        "VehicleTurningRoutePedestrian" => Ok(Box::new(turning::VehicleTurning::pedestrian())),
        _ => return None,
    };
    Some(built)
}
