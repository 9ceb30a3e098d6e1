//! Which evaluator the criteria imitate: Leaderboard 2.0, PRIBOOT's fork of it, or
//! Bench2Drive's copy.

use crate::criteria::actor_blocked::BlockedSwitch;
use crate::error::CriteriaError;
use priboot_scoring::PenaltyPreset;
use std::str::FromStr;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriteriaConfig {
    pub name: &'static str,
    /// Penalties used for `scores` in the record.
    pub penalty: PenaltyPreset,
    /// InRouteTest: immediate deviation distance (the safe distance is half of it).
    pub offroad_max_m: f64,
    pub blocked_min_speed_mps: f64,
    pub blocked_max_time_s: f64,
    pub blocked_switch: BlockedSwitch,
    pub min_speed_checkpoints: usize,
    /// Record every min-speed checkpoint as an event, not only those below 100 %.
    pub min_speed_log_all: bool,
    /// How often the final min-speed checkpoint is evaluated at the route's end. The
    /// Leaderboard terminates its criteria twice, and every real results file (LB2.0's and
    /// Bench2Drive's) repeats the final checkpoint's message; 2 reproduces that.
    pub min_speed_final_evaluations: u32,
}

impl CriteriaConfig {
    /// Leaderboard 2.0 (`route_scenario.py` @ a87a3419, scenario_runner @ d7bcaf0d).
    pub const LB20: CriteriaConfig = CriteriaConfig {
        name: "lb2.0",
        penalty: PenaltyPreset::Lb20,
        offroad_max_m: 30.0,
        blocked_min_speed_mps: 0.1,
        blocked_max_time_s: 180.0,
        blocked_switch: BlockedSwitch::Upstream,
        min_speed_checkpoints: 4,
        min_speed_log_all: false,
        min_speed_final_evaluations: 2,
    };

    /// PRIBOOT's fork: route deviation at 20 m, blocked test never suspended.
    pub const PRIBOOT: CriteriaConfig = CriteriaConfig {
        name: "priboot",
        offroad_max_m: 20.0,
        blocked_switch: BlockedSwitch::AlwaysActive,
        ..CriteriaConfig::LB20
    };

    /// Bench2Drive: min-speed penalty off, 20 checkpoints all logged, blocked after 60 s.
    pub const BENCH2DRIVE: CriteriaConfig = CriteriaConfig {
        name: "bench2drive",
        penalty: PenaltyPreset::Bench2Drive,
        blocked_max_time_s: 60.0,
        min_speed_checkpoints: 20,
        min_speed_log_all: true,
        ..CriteriaConfig::LB20
    };

    pub const ALL: [CriteriaConfig; 3] = [Self::LB20, Self::PRIBOOT, Self::BENCH2DRIVE];
}

impl Default for CriteriaConfig {
    fn default() -> Self {
        CriteriaConfig::LB20
    }
}

impl FromStr for CriteriaConfig {
    type Err = CriteriaError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        CriteriaConfig::ALL
            .into_iter()
            .find(|c| c.name == s)
            .ok_or_else(|| CriteriaError::UnknownPreset(s.to_string()))
    }
}
