//! `priboot-agents`: agents for the priboot simulator.
//!
//! - [`Autopilot`]: the paper's "Autopilot" baseline, CARLA's BasicAgent at 30 km/h.
//! - [`Expert`]: the privileged demonstrator (module `expert`).
//! - [`StandStill`]: holds the brake (a test agent: the route ends "Agent got blocked").
//! - [`priboot::PribootAgent`]: the PRIBOOT agent (controller, heuristics, light override)
//!   around any [`priboot::WaypointPolicy`]; not in [`by_name`], it needs a checkpoint.
//! - [`by_name`]: the agents the CLI offers.

mod autopilot;
pub mod expert;
pub mod priboot;

pub use autopilot::Autopilot;
pub use expert::Expert;
use priboot_sim::{Agent, Control, Observation};

/// Holds the brake forever.
#[derive(Debug, Default, Clone)]
pub struct StandStill;

impl Agent for StandStill {
    fn name(&self) -> &str {
        "standstill"
    }
    fn run_step(&mut self, _obs: &Observation<'_>) -> Control {
        Control::brake(1.0)
    }
}

/// Names accepted by [`by_name`].
pub const AGENT_NAMES: [&str; 3] = ["autopilot", "expert", "standstill"];

/// A new agent by CLI name; `None` for unknown names.
pub fn by_name(name: &str) -> Option<Box<dyn Agent>> {
    match name {
        "autopilot" => Some(Box::new(Autopilot::new())),
        "expert" => Some(Box::new(Expert::new())),
        "standstill" => Some(Box::new(StandStill)),
        _ => None,
    }
}
