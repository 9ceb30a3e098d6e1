//! Route files (Leaderboard 2.0 / Bench2Drive XML) and route planning.
//!
//! - [`read_route_file`] / [`parse_route_file`]: the XML as typed [`RouteFile`] data.
//! - [`catalogue`]: the scenario types route files use, with their families.

pub mod catalogue;
mod error;
mod model;
mod parse;

pub use catalogue::{scenario_type, ScenarioFamily, ScenarioOrigin, ScenarioType, SCENARIO_TYPES};
pub use error::RouteFileError;
pub use model::{
    Param, ParamValue, Route, RouteFile, ScenarioConfig, TriggerPoint, WeatherKeyframe,
};
pub use parse::{parse_route_file, read_route_file};

/// A point in CARLA's world frame, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Location {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Location {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Location { x, y, z }
    }
}
