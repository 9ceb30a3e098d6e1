//! Actor flows on highways and interurban roads: EnterActorFlow(V2), HighwayExit,
//! MergerIntoSlowTraffic(V2), InterurbanActorFlow, InterurbanAdvancedActorFlow,
//! SequentialLaneChange.

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    let _ = cfg;
    None
}
