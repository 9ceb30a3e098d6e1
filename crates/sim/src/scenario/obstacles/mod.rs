//! Obstacles on the ego lane (facts §8.3, all blocking): Accident, ConstructionObstacle,
//! ParkedObstacle, HazardAtSideLane and their TwoWays variants, VehicleOpensDoorTwoWays,
//! InvadingTurn.
//!
//! - [`static_block`]: standing obstacles (police car + crashed cars, a parked car,
//!   a construction zone);
//! - [`hazard`]: slow bicycles near the lane edge;
//! - [`door`]: a parked car opening its door into the lane;
//! - [`invading`]: an oncoming flow cutting into the ego lane on a bend;
//! - [`phases`], [`flow`], [`common`]: the behaviour they share, the opposite-lane actor
//!   flow, placement helpers.

pub mod common;
pub mod door;
pub mod flow;
pub mod hazard;
pub mod invading;
pub mod parked;
pub mod phases;
pub mod static_block;

use super::{Scenario, ScenarioError};
use priboot_routes::ScenarioConfig;
use static_block::{Kind, StaticBlock};

/// The scenario types of this family.
pub const TYPES: [&str; 10] = [
    "Accident",
    "AccidentTwoWays",
    "ConstructionObstacle",
    "ConstructionObstacleTwoWays",
    "ParkedObstacle",
    "ParkedObstacleTwoWays",
    "HazardAtSideLane",
    "HazardAtSideLaneTwoWays",
    "VehicleOpensDoorTwoWays",
    "InvadingTurn",
];

/// This family's implementation of `cfg`'s type, `None` if the type is not one of ours.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    let block = |kind: Kind, two_ways: bool| {
        static_block::Params::from_config(cfg, kind, two_ways)
            .map(|p| Box::new(StaticBlock::new(p)) as Box<dyn Scenario>)
    };
    let hazard = |two_ways: bool| {
        hazard::Params::from_config(cfg, two_ways)
            .map(|p| Box::new(hazard::HazardAtSideLane::new(p)) as Box<dyn Scenario>)
    };
    Some(match cfg.scenario_type.as_str() {
        "Accident" => block(Kind::Accident, false),
        "AccidentTwoWays" => block(Kind::Accident, true),
        "ConstructionObstacle" => block(Kind::Construction, false),
        "ConstructionObstacleTwoWays" => block(Kind::Construction, true),
        "ParkedObstacle" => block(Kind::Parked, false),
        "ParkedObstacleTwoWays" => block(Kind::Parked, true),
        "HazardAtSideLane" => hazard(false),
        "HazardAtSideLaneTwoWays" => hazard(true),
        "VehicleOpensDoorTwoWays" => door::Params::from_config(cfg)
            .map(|p| Box::new(door::VehicleOpensDoor::new(p)) as Box<dyn Scenario>),
        "InvadingTurn" => invading::Params::from_config(cfg)
            .map(|p| Box::new(invading::InvadingTurn::new(p)) as Box<dyn Scenario>),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_map::Location;
    use priboot_routes::{Param, ParamValue, TriggerPoint};

    fn cfg(kind: &str, params: Vec<(&str, ParamValue)>) -> ScenarioConfig {
        ScenarioConfig {
            name: format!("{kind}_1"),
            scenario_type: kind.into(),
            trigger: TriggerPoint {
                location: Location::new(0.0, 0.0, 0.0),
                yaw_deg: 0.0,
            },
            params: params
                .into_iter()
                .map(|(n, v)| Param {
                    name: n.into(),
                    value: v,
                    attributes: Vec::new(),
                    line: 2,
                })
                .collect(),
            line: 1,
        }
    }

    #[test]
    fn every_type_of_the_family_is_claimed_and_others_are_not() {
        for t in TYPES {
            assert!(matches!(build(&cfg(t, vec![])), Some(Ok(_))), "{t}");
        }
        assert!(build(&cfg("ControlLoss", vec![])).is_none());
    }

    #[test]
    fn bad_parameters_are_errors_naming_the_scenario_and_parameter() {
        let c = cfg(
            "Accident",
            vec![("direction", ParamValue::Text("up".into()))],
        );
        let e = build(&c).unwrap().err().unwrap().to_string();
        assert!(e.contains("Accident_1") && e.contains("direction"), "{e}");
        let c = cfg(
            "HazardAtSideLane",
            vec![("bicycle_speed", ParamValue::Text("fast".into()))],
        );
        let e = build(&c).unwrap().err().unwrap().to_string();
        assert!(e.contains("bicycle_speed"), "{e}");
        let c = cfg(
            "ParkedObstacle",
            vec![("distance", ParamValue::Number(-3.0))],
        );
        assert!(build(&c).unwrap().is_err());
    }
}
