//! `priboot-map`: an OpenDRIVE map engine with CARLA's semantics.
//!
//! Load a `.xodr` with [`Map::from_file`] / [`Map::from_xodr_str`]; ask it what `carla.Map`
//! answers: [`Map::waypoint_xodr`] (`get_waypoint_xodr`), [`Map::generate_waypoints`],
//! [`Map::next`] / [`Map::previous`], [`Map::topology`], [`Map::get_waypoint`] (nearest lane,
//! spatial index), [`Map::left_lane`] / [`Map::right_lane`], lane-change permission,
//! junctions, speed limits, and the traffic lights / stop signs that govern a lane.
//!
//! Every answer is in CARLA's world frame: x = x_odr, y = -y_odr, z = elevation, yaw in
//! degrees as CARLA reports it (right lanes -heading, left lanes 180 - heading, not
//! normalised). The raw parsed file ([`model::OpenDrive`], OpenDRIVE frame) is public
//! read-only data for renderers ([`Map::opendrive`]).

mod build;
pub mod carla_csv;
mod carla_order;
mod error;
pub mod geometry;
mod index;
mod map;
pub mod model;
mod parse;
mod queries;
pub mod signals;
mod types;

pub use error::MapError;
pub use map::{LaneInfo, Map, MapBounds};
pub use signals::{SignalInfo, SignalKind};
pub use types::{
    LaneChange, LaneMarkingColor, LaneMarkingType, LaneType, Location, Rotation, Transform,
    Waypoint,
};
