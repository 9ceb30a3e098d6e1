//! What `priboot scenarios list` prints: for every scenario type, the family module that
//! implements it and its XML parameters with scenario_runner's defaults (facts §8.3).

/// One XML parameter of a scenario type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamSpec {
    pub name: &'static str,
    /// scenario_runner's default, as text ("" when the parameter is required).
    pub default: &'static str,
    pub meaning: &'static str,
}

const fn p(name: &'static str, default: &'static str, meaning: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        default,
        meaning,
    }
}

// Parameters several types share, with the same default and meaning.
const SPEED_CAP: ParamSpec = p("speed", "60", "cap on background speed while active, km/h");
const OPPOSITE_GAP: ParamSpec = p(
    "frequency",
    "20-100",
    "gap between opposite-lane flow vehicles, m",
);
const OBSTACLE_DISTANCE: ParamSpec =
    p("distance", "120", "metres from the trigger to the obstacle");
const WORKS_DISTANCE: ParamSpec = p("distance", "100", "metres from the trigger to the works");
const BICYCLE_DISTANCE: ParamSpec = p(
    "distance",
    "100",
    "metres from the trigger to the first bicycle",
);
const BICYCLE_SPEED: ParamSpec = p("bicycle_speed", "10", "bicycle speed, km/h");
const BICYCLE_DRIVE: ParamSpec = p("bicycle_drive_distance", "50", "metres the bicycles ride");
const CROSSING_DISTANCE: ParamSpec = p(
    "distance",
    "12",
    "metres from the trigger to the crossing point",
);
const WALKER_SIDE: ParamSpec = p("direction", "right", "side the walker comes from");
const CROSSING_ANGLE: ParamSpec = p(
    "crossing_angle",
    "0",
    "heading offset of the walker, degrees",
);

const OBSTACLE: &[ParamSpec] = &[
    OBSTACLE_DISTANCE,
    p(
        "direction",
        "right",
        "side the obstacle leans to (left|right)",
    ),
    SPEED_CAP,
];
const OBSTACLE_TWO_WAYS: &[ParamSpec] = &[OBSTACLE_DISTANCE, OPPOSITE_GAP];
const CONSTRUCTION: &[ParamSpec] = &[
    WORKS_DISTANCE,
    p("direction", "right", "side (left|right)"),
    SPEED_CAP,
];
const CONSTRUCTION_TWO_WAYS: &[ParamSpec] = &[WORKS_DISTANCE, OPPOSITE_GAP];
const HAZARD: &[ParamSpec] = &[BICYCLE_DISTANCE, SPEED_CAP, BICYCLE_SPEED, BICYCLE_DRIVE];
const HAZARD_TWO_WAYS: &[ParamSpec] = &[
    BICYCLE_DISTANCE,
    p("frequency", "100", "opposite-lane spawn distance, m"),
    BICYCLE_SPEED,
    BICYCLE_DRIVE,
];
const DOOR: &[ParamSpec] = &[
    p(
        "distance",
        "50",
        "metres from the trigger to the parked car",
    ),
    p("direction", "right", "side the car is parked on"),
    SPEED_CAP,
    OPPOSITE_GAP,
];
const INVADING: &[ParamSpec] = &[
    p("distance", "100", "length of the invaded stretch, m"),
    p("offset", "0.25", "invasion, fraction of the lane width"),
];
const DIRECTION: &[ParamSpec] = &[p("direction", "right", "side the other actor comes from")];
const STATIC_CUT_IN: &[ParamSpec] = &[
    p(
        "distance",
        "100",
        "metres from the trigger to the cut-in car",
    ),
    p("direction", "right", "side of the stopped queue"),
];
const HIGHWAY_CUT_IN: &[ParamSpec] = &[p(
    "other_actor_location",
    "",
    "where the merging car starts (x, y, z)",
)];
const PARKING_EXIT: &[ParamSpec] = &[
    p("direction", "right", "side of the parking lane"),
    p(
        "front_vehicle_distance",
        "20",
        "metres to the car parked ahead",
    ),
    p(
        "behind_vehicle_distance",
        "10",
        "metres to the car parked behind",
    ),
    p("flow_distance", "25", "gap of the traffic to merge into, m"),
    SPEED_CAP,
];
const CROSSING: &[ParamSpec] = &[
    CROSSING_DISTANCE,
    WALKER_SIDE,
    CROSSING_ANGLE,
    p(
        "blocker_model",
        "static.prop.vendingmachine",
        "what hides the walker",
    ),
];
const PARKING_CROSSING: &[ParamSpec] = &[CROSSING_DISTANCE, WALKER_SIDE, CROSSING_ANGLE];
const JUNCTION_FLOW: &[ParamSpec] = &[
    p("flow_speed", "20", "flow speed, m/s"),
    p(
        "source_dist_interval",
        "25-50",
        "gap between flow vehicles, m",
    ),
];
const BICYCLE_FLOW: &[ParamSpec] = &[
    p(
        "start_actor_flow",
        "",
        "where the bicycle flow starts (x, y, z)",
    ),
    p("flow_speed", "10", "flow speed, m/s"),
    p("source_dist_interval", "20-50", "gap between bicycles, m"),
];
const ACTOR_FLOW: &[ParamSpec] = &[
    p("start_actor_flow", "", "flow source (x, y, z)"),
    p("end_actor_flow", "", "flow sink (x, y, z)"),
    p("flow_speed", "10", "flow speed, m/s"),
    p(
        "source_dist_interval",
        "20-50",
        "gap between flow vehicles, m",
    ),
];
const EMERGENCY: &[ParamSpec] = &[p(
    "distance",
    "140",
    "metres behind the ego where the emergency vehicle starts",
)];
const NONE: &[ParamSpec] = &[];

/// The family module implementing `scenario_type` (under `crates/sim/src/scenario/`) and
/// its documented parameters; `None` for a type outside the catalogue.
pub fn documented(scenario_type: &str) -> Option<(&'static str, &'static [ParamSpec])> {
    Some(match scenario_type {
        "Accident" | "ParkedObstacle" => ("obstacles", OBSTACLE),
        "AccidentTwoWays" | "ParkedObstacleTwoWays" => ("obstacles", OBSTACLE_TWO_WAYS),
        "ConstructionObstacle" => ("obstacles", CONSTRUCTION),
        "ConstructionObstacleTwoWays" => ("obstacles", CONSTRUCTION_TWO_WAYS),
        "HazardAtSideLane" => ("obstacles", HAZARD),
        "HazardAtSideLaneTwoWays" => ("obstacles", HAZARD_TWO_WAYS),
        "VehicleOpensDoorTwoWays" => ("obstacles", DOOR),
        "InvadingTurn" => ("obstacles", INVADING),
        "HardBreakRoute" | "ControlLoss" => ("cut_ins", NONE),
        "ParkingCutIn" => ("cut_ins", DIRECTION),
        "StaticCutIn" => ("cut_ins", STATIC_CUT_IN),
        "HighwayCutIn" => ("cut_ins", HIGHWAY_CUT_IN),
        "ParkingExit" => ("cut_ins", PARKING_EXIT),
        "YieldToEmergencyVehicle" => ("cut_ins", EMERGENCY),
        "BlockedIntersection"
        | "PriorityAtJunction"
        | "VehicleTurningRoute"
        | "VehicleTurningRoutePedestrian"
        | "T_Junction"
        | "VanillaNonSignalizedTurn"
        | "VanillaNonSignalizedTurnEncounterStopsign"
        | "VanillaSignalizedTurnEncounterGreenLight"
        | "VanillaSignalizedTurnEncounterRedLight" => ("junctions", NONE),
        "OppositeVehicleRunningRedLight" | "OppositeVehicleTakingPriority" => {
            ("junctions", DIRECTION)
        }
        "DynamicObjectCrossing" => ("crossings", CROSSING),
        "ParkingCrossingPedestrian" => ("crossings", PARKING_CROSSING),
        "PedestrianCrossing" => ("crossings", NONE),
        "SignalizedJunctionLeftTurn"
        | "SignalizedJunctionRightTurn"
        | "NonSignalizedJunctionLeftTurn"
        | "NonSignalizedJunctionRightTurn"
        | "SignalizedJunctionLeftTurnEnterFlow"
        | "NonSignalizedJunctionLeftTurnEnterFlow" => ("flows", JUNCTION_FLOW),
        "CrossingBicycleFlow" => ("flows", BICYCLE_FLOW),
        "EnterActorFlow"
        | "EnterActorFlowV2"
        | "HighwayExit"
        | "MergerIntoSlowTraffic"
        | "MergerIntoSlowTrafficV2"
        | "InterurbanActorFlow"
        | "InterurbanAdvancedActorFlow" => ("flows", ACTOR_FLOW),
        "SequentialLaneChange" => ("flows", NONE),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_catalogue_type_is_documented() {
        for t in priboot_routes::SCENARIO_TYPES.iter() {
            if t.name == "NoSuchScenario" {
                continue;
            }
            assert!(
                super::documented(t.name).is_some(),
                "{} undocumented",
                t.name
            );
        }
    }
}
