//! The twelve Leaderboard 2.0 infraction kinds: JSON keys, labels and column names in one place.

use std::fmt;

/// One kind of infraction, in the order the Leaderboard writes the keys of `infractions`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum InfractionKind {
    CollisionLayout,
    CollisionPedestrian,
    CollisionVehicle,
    RedLight,
    StopSign,
    OutsideRouteLanes,
    MinSpeed,
    YieldToEmergencyVehicle,
    ScenarioTimeout,
    RouteDeviation,
    AgentBlocked,
    RouteTimeout,
}

impl InfractionKind {
    /// All kinds, in the Leaderboard's JSON key order.
    pub const ALL: [InfractionKind; 12] = [
        InfractionKind::CollisionLayout,
        InfractionKind::CollisionPedestrian,
        InfractionKind::CollisionVehicle,
        InfractionKind::RedLight,
        InfractionKind::StopSign,
        InfractionKind::OutsideRouteLanes,
        InfractionKind::MinSpeed,
        InfractionKind::YieldToEmergencyVehicle,
        InfractionKind::ScenarioTimeout,
        InfractionKind::RouteDeviation,
        InfractionKind::AgentBlocked,
        InfractionKind::RouteTimeout,
    ];

    /// The PRIBOOT paper's per-km columns, in the paper's order; route timeout is appended
    /// last because the paper has no column for it but the Leaderboard counts it.
    pub const PAPER_COLUMNS: [InfractionKind; 12] = [
        InfractionKind::CollisionPedestrian,
        InfractionKind::CollisionVehicle,
        InfractionKind::CollisionLayout,
        InfractionKind::RedLight,
        InfractionKind::StopSign,
        InfractionKind::OutsideRouteLanes,
        InfractionKind::RouteDeviation,
        InfractionKind::AgentBlocked,
        InfractionKind::YieldToEmergencyVehicle,
        InfractionKind::ScenarioTimeout,
        InfractionKind::MinSpeed,
        InfractionKind::RouteTimeout,
    ];

    /// Key in the results JSON (`infractions.<key>`).
    pub fn json_key(self) -> &'static str {
        match self {
            InfractionKind::CollisionLayout => "collisions_layout",
            InfractionKind::CollisionPedestrian => "collisions_pedestrian",
            InfractionKind::CollisionVehicle => "collisions_vehicle",
            InfractionKind::RedLight => "red_light",
            InfractionKind::StopSign => "stop_infraction",
            InfractionKind::OutsideRouteLanes => "outside_route_lanes",
            InfractionKind::MinSpeed => "min_speed_infractions",
            InfractionKind::YieldToEmergencyVehicle => "yield_emergency_vehicle_infractions",
            InfractionKind::ScenarioTimeout => "scenario_timeouts",
            InfractionKind::RouteDeviation => "route_dev",
            InfractionKind::AgentBlocked => "vehicle_blocked",
            InfractionKind::RouteTimeout => "route_timeout",
        }
    }

    /// Short column name used in the paper's tables.
    pub fn column(self) -> &'static str {
        match self {
            InfractionKind::CollisionPedestrian => "C.P",
            InfractionKind::CollisionVehicle => "C.V",
            InfractionKind::CollisionLayout => "C.L",
            InfractionKind::RedLight => "R.L",
            InfractionKind::StopSign => "Stop",
            InfractionKind::OutsideRouteLanes => "O.R",
            InfractionKind::RouteDeviation => "R.D",
            InfractionKind::AgentBlocked => "Block",
            InfractionKind::YieldToEmergencyVehicle => "Y.E",
            InfractionKind::ScenarioTimeout => "S.T",
            InfractionKind::MinSpeed => "M.S",
            InfractionKind::RouteTimeout => "R.T",
        }
    }

    /// Does this event end the route (and so carry no penalty factor)?
    pub fn ends_route(self) -> bool {
        matches!(
            self,
            InfractionKind::RouteDeviation
                | InfractionKind::AgentBlocked
                | InfractionKind::RouteTimeout
        )
    }

    pub fn from_json_key(key: &str) -> Option<InfractionKind> {
        InfractionKind::ALL
            .into_iter()
            .find(|k| k.json_key() == key)
    }
}

impl fmt::Display for InfractionKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.json_key())
    }
}

/// A fixed-size table indexed by infraction kind (cheap, ordered, no hashing).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerKind<T>(pub [T; 12]);

impl<T> PerKind<T> {
    pub fn get(&self, kind: InfractionKind) -> &T {
        &self.0[kind as usize]
    }
    pub fn get_mut(&mut self, kind: InfractionKind) -> &mut T {
        &mut self.0[kind as usize]
    }
}
