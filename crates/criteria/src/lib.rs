//! `priboot-criteria`: Leaderboard 2.0's route criteria, the referee of the closed-loop
//! simulator.
//!
//! Every tick the simulator fills a [`TickInput`] (plain data: ego pose and motion, the
//! collisions of the tick, traffic-light states, background-traffic speeds, scenario hooks)
//! and calls [`RouteCriteria::tick`]; the referee detects infractions with LB2.0's rules and
//! thresholds (scenario_runner `atomic_criteria.py`, branch leaderboard-2.0), decides when
//! the route ends, and [`RouteCriteria::finish`] writes the route's record in the
//! Leaderboard's results layout, scored through `priboot-scoring`.
//!
//! ```no_run
//! use priboot_criteria::{CriteriaConfig, RouteCriteria, RunMeta, TickInput};
//! # fn demo(map: &priboot_map::Map, route: &[priboot_map::Transform]) -> Result<(), priboot_criteria::CriteriaError> {
//! let mut referee = RouteCriteria::new(map, route, CriteriaConfig::LB20)?;
//! let mut t = 0.0;
//! loop {
//!     t += 0.05;
//!     let input = TickInput::ego(t, route[0], Default::default()); // from the world
//!     if referee.tick(&input).ended.is_some() { break; }
//! #   break;
//! }
//! let record = referee.finish(RunMeta::new("RouteScenario_0_rep0", 0, t, 1.0));
//! # Ok(()) }
//! ```

pub mod config;
pub mod criteria;
mod error;
mod event;
pub mod geom;
pub mod input;
pub mod network;
mod referee;
pub mod route;
pub mod signals;
#[cfg(test)]
mod testnet;

pub use config::CriteriaConfig;
pub use criteria::actor_blocked::BlockedSwitch;
pub use error::CriteriaError;
pub use event::Infraction;
pub use input::{
    CollisionEvent, LightState, ScenarioHook, TickInput, DEFAULT_EGO_EXTENT, LB_FIXED_DELTA_S,
};
pub use network::{MapNetwork, RoadNetwork};
pub use referee::{
    EndReason, EvaluatorFailure, LightZone, RouteCriteria, RunMeta, StopZone, TickOutcome,
};
pub use route::{RoutePath, EGO_SPAWN_LIFT_M};
pub use signals::{
    signals_from_map, MapSignals, SignalActor, StopSignSpec, TrafficLightSpec, TriggerVolume,
};
