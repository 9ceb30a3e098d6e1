//! Junction scenarios: BlockedIntersection, PriorityAtJunction, OppositeVehicleRunningRedLight,
//! OppositeVehicleTakingPriority, the (Non)SignalizedJunction turns with actor flows,
//! VehicleTurningRoute(Pedestrian), CrossingBicycleFlow, T_Junction and the Vanilla* turns.

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    let _ = cfg;
    None
}
