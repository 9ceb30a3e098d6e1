//! What the agent did at one tick, for replays and for checking the rules.

use super::hazard::{HazardClass, HazardDistances};
use super::light::{LightColor, LightZone};
use priboot_sim::Control;

/// The rule that decided the final control (the highest-priority one that fired).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// The PID on the network's waypoints, nothing overridden.
    Drive,
    /// The controller's brake rule (desired speed < 0.4 m/s, or > 10 % too fast).
    PidBrake,
    /// Throttle scaled down by a hazard band.
    SlowDown,
    /// Emergency brake for a hazard inside its brake distance.
    Emergency(HazardClass),
    /// Full brake: the ego is in the zone of a red or yellow light.
    Light(LightColor),
    /// Stopped for more than the stuck threshold: straight creeping waypoints.
    Creep,
    /// The policy failed or returned non-finite waypoints: full brake.
    PolicyError,
}

impl Rule {
    /// Short label for overlays and logs.
    pub fn label(self) -> &'static str {
        match self {
            Rule::Drive => "drive",
            Rule::PidBrake => "pid-brake",
            Rule::SlowDown => "slow-down",
            Rule::Emergency(HazardClass::Vehicle) => "brake-vehicle",
            Rule::Emergency(HazardClass::Pedestrian) => "brake-pedestrian",
            Rule::Emergency(HazardClass::Construction) => "brake-construction",
            Rule::Light(LightColor::Red) => "red-light",
            Rule::Light(LightColor::Yellow) => "yellow-light",
            Rule::Light(LightColor::Green) => "green-light",
            Rule::Creep => "creep",
            Rule::PolicyError => "policy-error",
        }
    }
}

/// One tick of the agent.
#[derive(Clone, Debug, PartialEq)]
pub struct StepDebug {
    /// Tick of the route (0 = first `run_step` after `setup`).
    pub tick: u64,
    /// The measurement vector fed to the network.
    pub measurements: [f32; 11],
    /// The network's waypoints, ego frame (x forward, y right), metres.
    pub network_waypoints: [[f64; 2]; 4],
    /// The network's speed head.
    pub network_speed: f64,
    /// The waypoints the controller followed (the creeping line when creeping).
    pub waypoints: [[f64; 2]; 4],
    /// Aim point (midpoint of the first two waypoints), ego frame, metres.
    pub aim: [f64; 2],
    pub desired_speed_mps: f64,
    /// The agent's speed estimate (finite difference), m/s.
    pub speed_mps: f64,
    pub rule: Rule,
    pub hazards: HazardDistances,
    /// Throttle multiplier of the slow-down bands (1 when none applies).
    pub slow_down_multiplier: f64,
    pub light: Option<LightZone>,
    /// Consecutive stopped ticks as of this tick's check.
    pub stuck_ticks: u32,
    pub creeping: bool,
    pub control: Control,
    /// Wall time of the policy and of the rest of `step_with` (heuristics, controller),
    /// milliseconds; not deterministic. (`run_step`'s light-zone lookup runs before it.)
    pub policy_ms: f64,
    pub control_ms: f64,
}
