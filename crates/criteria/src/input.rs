//! What the world tells the referee every tick: plain data, fillable by our simulator or
//! by a replayed CARLA log.

use priboot_map::{Location, Transform};

/// Simulation step of the Leaderboard (20 Hz).
pub const LB_FIXED_DELTA_S: f64 = 0.05;

/// One collision reported by the ego's collision sensor during this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionEvent<'a> {
    /// The other actor's id; CARLA gives static world geometry id 0.
    pub other_id: u64,
    /// The other actor's blueprint id, e.g. "vehicle.tesla.model3", "walker.pedestrian.0001",
    /// "static.prop.mesh", "traffic.traffic_light".
    pub other_type_id: &'a str,
}

/// A traffic light's colour, as `carla.TrafficLightState`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightState {
    Red,
    Yellow,
    Green,
    Off,
    Unknown,
}

/// Messages from the scenario library (scenario_runner's blackboard switches and the
/// scenario-level criteria's start/stop). `scenario` is any id unique per running scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScenarioHook {
    /// `AC_SwitchWrongDirectionTest`: false while the ego must use the opposite lane.
    SwitchWrongDirectionTest(bool),
    /// `AC_SwitchOutsideRouteLanesTest`: false while the ego must leave a parking spot
    /// (`ParkingExit`): the outside-lanes part of OutsideRouteLanesTest is not judged.
    SwitchOutsideRouteLanesTest(bool),
    /// `AC_SwitchActorBlockedTest`: false while a `ScenarioTimeout` runs (ignored by the
    /// PRIBOOT preset, where every message re-activates the test).
    SwitchActorBlockedTest(bool),
    /// A YieldToEmergencyVehicle scenario started its criterion.
    YieldTestStart { scenario: u32 },
    /// The emergency vehicle's pose this tick (send every tick while the scenario runs).
    EmergencyVehicle { scenario: u32, transform: Transform },
    /// The YieldToEmergencyVehicle scenario ended: its criterion terminates.
    YieldTestStop { scenario: u32 },
    /// A blocking scenario started (its `ScenarioTimeoutTest` exists from now on).
    ScenarioTimeoutTestStart { scenario: u32 },
    /// That scenario's `ScenarioTimeout` (240 s in LB2.0) expired.
    ScenarioTimeoutFired { scenario: u32 },
    /// The blocking scenario ended: its criterion terminates.
    ScenarioTimeoutTestStop { scenario: u32 },
}

/// Everything the criteria read in one tick (after the world has stepped).
#[derive(Debug, Clone, Copy)]
pub struct TickInput<'a> {
    /// Game time since the route started, seconds (CARLA's first tick reads one step, 0.05).
    pub game_time_s: f64,
    pub ego_transform: Transform,
    /// World-frame velocity, m/s (speed = its horizontal norm, as LB).
    pub ego_velocity: Location,
    /// Bounding-box half sizes, metres (only `x`, the half length, is used).
    pub ego_extent: Location,
    /// The ego's current speed limit, km/h (`vehicle.get_speed_limit()`).
    pub ego_speed_limit_kmh: f64,
    pub collisions: &'a [CollisionEvent<'a>],
    /// States of the traffic lights by id; lights not listed count as not red.
    pub traffic_lights: &'a [(u64, LightState)],
    /// Horizontal speeds (m/s) of every vehicle with role_name "background" in the world.
    pub background_speeds_mps: &'a [f64],
    pub hooks: &'a [ScenarioHook],
}

impl<'a> TickInput<'a> {
    /// A tick with the ego's pose and motion only; the slices empty.
    pub fn ego(game_time_s: f64, ego_transform: Transform, ego_velocity: Location) -> Self {
        TickInput {
            game_time_s,
            ego_transform,
            ego_velocity,
            ego_extent: DEFAULT_EGO_EXTENT,
            ego_speed_limit_kmh: 30.0,
            collisions: &[],
            traffic_lights: &[],
            background_speeds_mps: &[],
            hooks: &[],
        }
    }
}

/// Approximate half sizes of a mid-size sedan such as the Leaderboard's ego
/// (`vehicle.lincoln.mkz_2020`); pass the real blueprint's extent when you have it.
pub const DEFAULT_EGO_EXTENT: Location = Location {
    x: 2.45,
    y: 1.06,
    z: 0.76,
};
