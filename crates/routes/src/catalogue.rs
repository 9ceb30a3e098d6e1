//! The scenario types route files name (`<scenario type="...">`), each with the family it
//! belongs to, so a simulator can group them and report a type it does not know.
//! The list is every type used by the Leaderboard 2.0 route files (38) plus the eight that
//! Bench2Drive adds (46 in all).

/// What kind of situation a scenario sets up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ScenarioFamily {
    /// Other traffic crossing or turning at a junction (signalised or not).
    Junction,
    /// A stream of vehicles or bicycles the ego must merge into, cross or pass.
    ActorFlow,
    /// Something blocking the ego lane (accident, works, parked car, opening door…) that must be
    /// passed, possibly by invading the opposite lane.
    LaneObstacle,
    /// A vehicle cutting into the ego lane.
    CutIn,
    /// A pedestrian or cyclist crossing in front of the ego.
    VulnerableRoadUser,
    /// The ego starts parked and must leave the parking spot.
    ParkingExit,
    /// An emergency vehicle approaching from behind.
    EmergencyVehicle,
    /// The vehicle ahead brakes hard.
    HardBrake,
    /// Loss of control of the ego (slippery road).
    ControlLoss,
    /// Several lane changes in a row (Bench2Drive).
    LaneChange,
}

impl ScenarioFamily {
    pub fn name(self) -> &'static str {
        match self {
            ScenarioFamily::Junction => "junction",
            ScenarioFamily::ActorFlow => "actor-flow",
            ScenarioFamily::LaneObstacle => "lane-obstacle",
            ScenarioFamily::CutIn => "cut-in",
            ScenarioFamily::VulnerableRoadUser => "vulnerable-road-user",
            ScenarioFamily::ParkingExit => "parking-exit",
            ScenarioFamily::EmergencyVehicle => "emergency-vehicle",
            ScenarioFamily::HardBrake => "hard-brake",
            ScenarioFamily::ControlLoss => "control-loss",
            ScenarioFamily::LaneChange => "lane-change",
        }
    }
}

/// Which benchmark defined a scenario type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScenarioOrigin {
    /// CARLA Leaderboard 2.0 (scenario_runner `leaderboard-2.0` branch).
    Leaderboard20,
    /// Added by Bench2Drive on top of Leaderboard 2.0.
    Bench2Drive,
}

/// One known scenario type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScenarioType {
    /// The XML `type` attribute (the scenario class name).
    pub name: &'static str,
    pub family: ScenarioFamily,
    pub origin: ScenarioOrigin,
}

const fn lb(name: &'static str, family: ScenarioFamily) -> ScenarioType {
    ScenarioType {
        name,
        family,
        origin: ScenarioOrigin::Leaderboard20,
    }
}

const fn b2d(name: &'static str, family: ScenarioFamily) -> ScenarioType {
    ScenarioType {
        name,
        family,
        origin: ScenarioOrigin::Bench2Drive,
    }
}

use ScenarioFamily as F;

/// Every known scenario type, sorted by name.
pub const SCENARIO_TYPES: [ScenarioType; 46] = [
    lb("Accident", F::LaneObstacle),
    lb("AccidentTwoWays", F::LaneObstacle),
    lb("BlockedIntersection", F::Junction),
    lb("ConstructionObstacle", F::LaneObstacle),
    lb("ConstructionObstacleTwoWays", F::LaneObstacle),
    lb("ControlLoss", F::ControlLoss),
    lb("CrossingBicycleFlow", F::ActorFlow),
    lb("DynamicObjectCrossing", F::VulnerableRoadUser),
    lb("EnterActorFlow", F::ActorFlow),
    lb("EnterActorFlowV2", F::ActorFlow),
    lb("HardBreakRoute", F::HardBrake),
    lb("HazardAtSideLane", F::LaneObstacle),
    lb("HazardAtSideLaneTwoWays", F::LaneObstacle),
    lb("HighwayCutIn", F::CutIn),
    lb("HighwayExit", F::ActorFlow),
    lb("InterurbanActorFlow", F::ActorFlow),
    lb("InterurbanAdvancedActorFlow", F::ActorFlow),
    lb("InvadingTurn", F::LaneObstacle),
    lb("MergerIntoSlowTraffic", F::ActorFlow),
    lb("MergerIntoSlowTrafficV2", F::ActorFlow),
    lb("NonSignalizedJunctionLeftTurn", F::Junction),
    b2d("NonSignalizedJunctionLeftTurnEnterFlow", F::Junction),
    lb("NonSignalizedJunctionRightTurn", F::Junction),
    lb("OppositeVehicleRunningRedLight", F::Junction),
    lb("OppositeVehicleTakingPriority", F::Junction),
    lb("ParkedObstacle", F::LaneObstacle),
    lb("ParkedObstacleTwoWays", F::LaneObstacle),
    lb("ParkingCrossingPedestrian", F::VulnerableRoadUser),
    lb("ParkingCutIn", F::CutIn),
    lb("ParkingExit", F::ParkingExit),
    lb("PedestrianCrossing", F::VulnerableRoadUser),
    lb("PriorityAtJunction", F::Junction),
    b2d("SequentialLaneChange", F::LaneChange),
    lb("SignalizedJunctionLeftTurn", F::Junction),
    b2d("SignalizedJunctionLeftTurnEnterFlow", F::Junction),
    lb("SignalizedJunctionRightTurn", F::Junction),
    lb("StaticCutIn", F::CutIn),
    b2d("T_Junction", F::Junction),
    b2d("VanillaNonSignalizedTurn", F::Junction),
    b2d("VanillaNonSignalizedTurnEncounterStopsign", F::Junction),
    b2d("VanillaSignalizedTurnEncounterGreenLight", F::Junction),
    b2d("VanillaSignalizedTurnEncounterRedLight", F::Junction),
    lb("VehicleOpensDoorTwoWays", F::LaneObstacle),
    lb("VehicleTurningRoute", F::VulnerableRoadUser),
    lb("VehicleTurningRoutePedestrian", F::VulnerableRoadUser),
    lb("YieldToEmergencyVehicle", F::EmergencyVehicle),
];

/// The catalogue entry for an XML `type`, `None` when the type is unknown.
pub fn scenario_type(name: &str) -> Option<&'static ScenarioType> {
    SCENARIO_TYPES
        .binary_search_by(|t| t.name.cmp(name))
        .ok()
        .map(|i| &SCENARIO_TYPES[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorted_and_unique_so_binary_search_works() {
        for w in SCENARIO_TYPES.windows(2) {
            assert!(w[0].name < w[1].name, "{} !< {}", w[0].name, w[1].name);
        }
    }

    #[test]
    fn lookup() {
        assert_eq!(scenario_type("ParkingExit").unwrap().family, F::ParkingExit);
        assert_eq!(
            scenario_type("T_Junction").unwrap().origin,
            ScenarioOrigin::Bench2Drive
        );
        assert!(scenario_type("parkingexit").is_none());
        assert!(scenario_type("NoSuchScenario").is_none());
    }
}
