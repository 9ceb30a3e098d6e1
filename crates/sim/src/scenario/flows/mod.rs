//! Everything built on an actor flow (scenario_runner's `ActorFlow`: a source spawning
//! vehicles every U(source_dist_interval) metres along a lane plan toward a sink, at
//! `flow_speed`):
//! - [`turns`]: (Non)SignalizedJunctionLeftTurn / RightTurn and Bench2Drive's
//!   (Non)SignalizedJunctionLeftTurnEnterFlow;
//! - [`roads`]: EnterActorFlow(V2), HighwayExit, MergerIntoSlowTraffic(V2),
//!   InterurbanActorFlow, InterurbanAdvancedActorFlow, CrossingBicycleFlow, and Bench2Drive's
//!   SequentialLaneChange (no flow: drive 200 m);
//! - [`actor_flow`]: the flow itself; [`geometry`]: junction entries, sources, sinks and lane
//!   plans; [`ends`]: the end conditions; [`lights`]: the frozen junction lights.

pub mod actor_flow;
pub mod ends;
pub mod geometry;
pub mod lights;
pub mod roads;
pub mod turns;

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;

/// `flow_speed` must be positive and `source_dist_interval` a positive, ordered interval
/// (NaN fails both).
pub fn check_flow_params(
    cfg: &ScenarioConfig,
    speed_mps: f64,
    gap_m: (f64, f64),
) -> Result<(), ScenarioError> {
    if speed_mps.is_nan() || speed_mps <= 0.0 {
        return Err(ScenarioError::bad_parameter(
            cfg,
            "flow_speed",
            "must be > 0",
        ));
    }
    if gap_m.0.is_nan() || gap_m.1.is_nan() || gap_m.0 <= 0.0 || gap_m.1 < gap_m.0 {
        return Err(ScenarioError::bad_parameter(
            cfg,
            "source_dist_interval",
            "needs 0 < from <= to",
        ));
    }
    Ok(())
}

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    let t = cfg.scenario_type.as_str();
    if let Some(&(_, kind, signalized)) = turns::TYPES.iter().find(|(n, _, _)| *n == t) {
        return Some(
            turns::JunctionTurn::from_config(cfg, kind, signalized)
                .map(|s| Box::new(s) as Box<dyn Scenario>),
        );
    }
    if let Some(&(_, kind)) = roads::TYPES.iter().find(|(n, _)| *n == t) {
        return Some(
            roads::RoadFlow::from_config(cfg, kind).map(|s| Box::new(s) as Box<dyn Scenario>),
        );
    }
    None
}

/// The scenario types this family implements.
pub fn types() -> impl Iterator<Item = &'static str> {
    turns::TYPES
        .iter()
        .map(|t| t.0)
        .chain(roads::TYPES.iter().map(|t| t.0))
}
