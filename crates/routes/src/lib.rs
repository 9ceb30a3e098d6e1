//! Route files (Leaderboard 2.0 / Bench2Drive XML) and route planning.
//!
//! - [`read_route_file`] / [`parse_route_file`]: the XML as typed [`RouteFile`] data.
//! - [`catalogue`]: the scenario types route files use, with their families.
//! - [`RoutePlanner`]: keypoints → [`DenseRoute`] as CARLA's GlobalRoutePlanner and the
//!   Leaderboard's `interpolate_trajectory` make it, on any [`RoadNetwork`] (e.g. a
//!   `priboot_map::Map`); [`DenseRoute::leaderboard_route_length_m`] is `meta.route_length`,
//!   [`DenseRoute::scenarios_on_route`] the scenarios the Leaderboard keeps,
//!   [`DenseRoute::gps_route`] the GPS copy agents get.
//! - [`generate_routes`]: seeded random routes on any map; [`write_route_file`] writes them.

mod carla_math;
pub mod catalogue;
mod dense;
mod error;
mod generate;
mod gps;
mod model;
mod network;
mod parse;
mod placement;
mod planner;
mod write;

pub use catalogue::{scenario_type, ScenarioFamily, ScenarioOrigin, ScenarioType, SCENARIO_TYPES};
pub use dense::{
    DenseRoute, RoadOption, RoutePoint, EGO_SPAWN_LIFT_M, SCENARIO_ANGLE_THRESHOLD_DEG,
    SCENARIO_DIST_THRESHOLD_M,
};
pub use error::RouteFileError;
pub use generate::{generate_routes, RouteGenError, RouteGenSpec};
pub use gps::{location_to_gps, GeoReference, GpsPoint};
pub use model::{
    Param, ParamValue, Route, RouteFile, ScenarioConfig, TriggerPoint, WeatherKeyframe,
};
pub use network::RoadNetwork;
pub use parse::{parse_route_file, read_route_file};
pub use placement::{place_scenarios, placeable_types, PlacementSpec};
pub use planner::{PlanError, RoutePlanner, RESOLUTION_M};
pub use priboot_map::Location;
pub use write::write_route_file;
