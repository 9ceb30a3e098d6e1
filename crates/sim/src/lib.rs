//! `priboot-sim`: a closed-loop driving simulator at CARLA's 20 Hz, and the Leaderboard 2.0
//! route runner on top of it.
//!
//! - [`World`]: ego (kinematic bicycle, CARLA controls), background vehicles (IDM along lane
//!   polylines, lights, stop signs, junction yielding), pedestrians, traffic-light groups,
//!   static props, ego collision events; seeded and deterministic. [`World::snapshot`] gives
//!   the [`priboot_snapshot::WorldSnapshot`] the BEV and agents read.
//! - [`LaneGraph`]: lane-centre polylines built once per map (the step never queries the map).

pub mod agent;
pub mod blueprints;
pub mod ego;
pub mod eval;
pub mod follow;
pub mod geom;
pub mod lanes;
pub mod record;
pub mod replay;
pub mod runner;
pub mod scenario;
pub mod scenario_stats;
pub mod signals;
pub mod traffic;
pub mod walkers;
pub mod world;

pub use agent::{Agent, AgentFactory, BevView, Observation, RouteFollower};
pub use ego::{Control, EgoState, VehicleParams};
pub use eval::{evaluate, parse_subset, EvalError, EvalOptions, EvalOutput, LogWritten, RouteDone};
pub use lanes::{LaneGraph, LanePath, LanePosition};
pub use record::LogRecorder;
pub use runner::{
    run_route, run_route_with, NoObserver, RouteRun, RunConfig, TickObserver, TickRecord,
};
pub use scenario::{ScenarioManager, ScenarioOutcome, SkippedScenario};
pub use world::{
    CollisionEvent, MapContext, ScriptedActor, StepReport, World, WorldConfig, DT_S, EGO_ID,
};
