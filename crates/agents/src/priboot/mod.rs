//! The PRIBOOT agent (facts §4–5): a waypoint network behind [`WaypointPolicy`], the
//! original's PID controller, brake rule, creeping after a long standstill, the privileged
//! safety heuristic and the red-light override. Torch-free: the libtorch policy lives with
//! the model (see the CLI's `learned` module).
//!
//! ```no_run
//! use priboot_agents::priboot::{PribootAgent, TargetPointPolicy};
//! let agent = PribootAgent::new(TargetPointPolicy { speed_mps: 4.0 });
//! // `agent` implements `priboot_sim::Agent`; after a route, `agent.debug_log()` holds one
//! // `StepDebug` per tick (waypoints, aim, desired speed, the rule that decided the control).
//! ```

mod agent;
pub mod controller;
pub mod debug;
pub mod hazard;
pub mod light;
pub mod measurements;
pub mod overlay;
pub mod pid;
pub mod policy;

pub use agent::{PribootAgent, PribootConfig, StepInputs};
pub use controller::{ControllerConfig, PidOutput, WaypointController};
pub use debug::{Rule, StepDebug};
pub use hazard::{HazardClass, HazardDistances, SafetyConfig, SafetyDecision};
pub use light::{LightColor, LightZone};
pub use measurements::{measurement_vector, measurement_vector_from};
pub use pid::{PidGains, WindowPid};
pub use policy::{
    BevInput, ConstantPolicy, PolicyError, PolicyInput, PolicyOutput, TargetPointPolicy,
    WaypointPolicy,
};
