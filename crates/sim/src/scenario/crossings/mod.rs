//! Vulnerable road users crossing straight roads: `DynamicObjectCrossing` (a walker steps
//! out from behind a prop on the sidewalk), `ParkingCrossingPedestrian` (from behind a
//! parked car) and `PedestrianCrossing` (a group of three at the crosswalk before a
//! junction). Walkers are scripted actors (class Pedestrian, `walker.pedestrian.*`) moved
//! here tick by tick; one the ego hits stops.

pub mod group;
pub mod mover;
pub mod sequence;
pub mod side;
pub mod sides;

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    fn boxed<S: Scenario + 'static>(
        r: Result<S, ScenarioError>,
    ) -> Result<Box<dyn Scenario>, ScenarioError> {
        r.map(|s| Box::new(s) as Box<dyn Scenario>)
    }
    Some(match cfg.scenario_type.as_str() {
        "DynamicObjectCrossing" => boxed(side::SideCrossing::dynamic_object(cfg)),
        "ParkingCrossingPedestrian" => boxed(side::SideCrossing::parking(cfg)),
        "PedestrianCrossing" => boxed(Ok(group::PedestrianCrossing::new())),
        _ => return None,
    })
}
