//! `priboot-criteria`: Leaderboard 2.0's route criteria, the referee of the closed-loop
//! simulator.
//!
//! Every tick the simulator fills a [`TickInput`] (plain data: ego pose and motion, the
//! collisions of the tick, traffic-light states, background-traffic speeds, scenario hooks)
//! and calls [`RouteCriteria::tick`]; the referee detects infractions with LB2.0's rules and
//! thresholds (scenario_runner `atomic_criteria.py` and `timer.py`, branch leaderboard-2.0),
//! decides when the route ends, and [`RouteCriteria::finish`] writes the route's record in the
//! Leaderboard's results layout, scored through `priboot-scoring`.
//!
//! The calls, in order:
//! 1. [`RouteCriteria::new`]`(&map, &dense_route, CriteriaConfig::LB20)` (or `PRIBOOT`,
//!    `BENCH2DRIVE`, or `"lb2.0".parse()`): the dense route as planned, 1 m spacing. Traffic
//!    lights and stop signs come from the map's signals ([`signals_from_map`]); their ids are
//!    the ones to report states for ([`RouteCriteria::traffic_lights`]). Any other world:
//!    [`RouteCriteria::with_network`] with a [`RoadNetwork`] and explicit [`SignalActor`]s.
//! 2. Every 0.05 s, after the world stepped: [`RouteCriteria::tick`]`(&TickInput)` →
//!    [`TickOutcome`]: events of the tick, `ended` (completion, deviation, blocked, route
//!    timeout), RC so far, the stop zone the BEV draws, PRIBOOT's traffic-light zone.
//! 3. Once: [`RouteCriteria::finish`]`(RunMeta)` → `priboot_scoring::results::RouteRecord`.
//!
//! Scenario libraries talk to the referee through [`ScenarioHook`]s in the tick's input
//! (scenario_runner's blackboard switches, and start / stop of the scenario-level criteria
//! YieldToEmergencyVehicleTest and ScenarioTimeoutTest). A blocking scenario sends
//! `ScenarioTimeoutTestStart` and `SwitchActorBlockedTest(false)` when it starts,
//! `ScenarioTimeoutFired` if its 240 s run out, and `ScenarioTimeoutTestStop` with
//! `SwitchActorBlockedTest(true)` when it ends.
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
