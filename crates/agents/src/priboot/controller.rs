//! Waypoints → steer / throttle / brake, PRIBOOT's `control_pid` (facts §5.2).
//!
//! Desired speed = 2 × the mean gap between consecutive waypoints (the points are 0.5 s
//! apart); the aim is the midpoint of the first two; steer = turn PID on the aim's bearing
//! / 90°; brake when the desired speed is below 0.4 m/s or the ego is more than 10 % too
//! fast; otherwise throttle = speed PID on the speed deficit clipped to [0, 0.25] m/s.
//! Both PIDs are stepped every call, whatever overrides the result later.

use super::pid::{PidGains, WindowPid};

/// The controller's thresholds (the original's `agent.yaml`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    pub turn: PidGains,
    pub speed: PidGains,
    /// Brake when the desired speed is below this, m/s (`brake_speed`).
    pub brake_speed_mps: f64,
    /// Brake when speed / desired speed exceeds this (`brake_ratio`).
    pub brake_ratio: f64,
    /// The speed deficit fed to the speed PID is clipped to [0, this], m/s (`clip_delta`).
    pub clip_delta_mps: f64,
    pub max_throttle: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            turn: PidGains::TURN,
            speed: PidGains::SPEED,
            brake_speed_mps: 0.4,
            brake_ratio: 1.1,
            clip_delta_mps: 0.25,
            max_throttle: 1.0,
        }
    }
}

/// What the controller computed, before the agent's overrides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidOutput {
    pub steer: f64,
    pub throttle: f64,
    /// 0 or 1 (the brake rule is a boolean).
    pub brake: f64,
    pub desired_speed_mps: f64,
    /// Aim point, ego frame (x forward, y right), metres.
    pub aim: [f64; 2],
    /// Whether the brake rule fired.
    pub brake_rule: bool,
}

/// The two PIDs of one route.
#[derive(Clone, Debug)]
pub struct WaypointController {
    cfg: ControllerConfig,
    turn: WindowPid,
    speed: WindowPid,
}

/// 2 × the mean distance between consecutive waypoints (m/s for points 0.5 s apart).
pub fn desired_speed_mps(waypoints: &[[f64; 2]]) -> f64 {
    if waypoints.len() < 2 {
        return 0.0;
    }
    let gaps: f64 = waypoints
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    2.0 * gaps / (waypoints.len() - 1) as f64
}

impl WaypointController {
    pub fn new(cfg: ControllerConfig) -> WaypointController {
        WaypointController {
            cfg,
            turn: WindowPid::new(cfg.turn),
            speed: WindowPid::new(cfg.speed),
        }
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.cfg
    }

    /// One control step for `waypoints` (ego frame, at least 2) at the ego speed `speed_mps`.
    pub fn step(&mut self, waypoints: &[[f64; 2]], speed_mps: f64) -> PidOutput {
        let c = &self.cfg;
        let desired = desired_speed_mps(waypoints);
        let aim = match waypoints {
            [a, b, ..] => [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0],
            [a] => *a,
            [] => [0.0, 0.0],
        };
        let angle = aim[1].atan2(aim[0]).to_degrees() / 90.0;
        let steer = self.turn.step(angle).clamp(-1.0, 1.0);
        // `desired < brake_speed` short-circuits the ratio, so no division by zero.
        let brake_rule = desired < c.brake_speed_mps || speed_mps / desired > c.brake_ratio;
        let delta = (desired - speed_mps).clamp(0.0, c.clip_delta_mps);
        let mut throttle = self.speed.step(delta).clamp(0.0, c.max_throttle);
        if brake_rule {
            throttle = 0.0;
        }
        PidOutput {
            steer,
            throttle,
            brake: if brake_rule { 1.0 } else { 0.0 },
            desired_speed_mps: desired,
            aim,
            brake_rule,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(gap: f64, y_per_point: f64) -> Vec<[f64; 2]> {
        (1..=4)
            .map(|i| [gap * i as f64, y_per_point * i as f64])
            .collect()
    }

    #[test]
    fn desired_speed_ignores_the_gap_to_the_first_point() {
        let w = [[10.0, 0.0], [11.0, 0.0], [12.0, 0.0], [13.0, 0.0]];
        assert!((desired_speed_mps(&w) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn steer_follows_the_side_of_the_aim() {
        let mut c = WaypointController::new(ControllerConfig::default());
        let right = c.step(&line(2.0, 0.5), 0.0);
        assert!(
            right.steer > 0.0,
            "points to the right steer right: {right:?}"
        );
        let mut c = WaypointController::new(ControllerConfig::default());
        let left = c.step(&line(2.0, -0.5), 0.0);
        assert!(left.steer < 0.0, "{left:?}");
        assert!((left.steer + right.steer).abs() < 1e-12, "symmetric");
        let mut c = WaypointController::new(ControllerConfig::default());
        assert_eq!(c.step(&line(2.0, 0.0), 0.0).steer, 0.0);
        // Aim (1.5, 0.375) → 14.04° / 90 = 0.156; first step: (1.75 + 0.75/20 + 0.3)·0.156.
        let angle = 0.375f64.atan2(1.5).to_degrees() / 90.0;
        assert!((right.steer - (1.75 + 0.0375 + 0.3) * angle).abs() < 1e-12);
    }

    #[test]
    fn throttle_when_too_slow_brake_when_too_fast() {
        let w = line(2.0, 0.0); // desired 4 m/s
        let mut c = WaypointController::new(ControllerConfig::default());
        let slow = c.step(&w, 1.0);
        assert!(!slow.brake_rule && slow.brake == 0.0);
        // Deficit clipped to 0.25: (5 + 0.5/20 + 1)·0.25 = 1.506, clipped to 1.
        assert_eq!(slow.throttle, 1.0);
        let mut c = WaypointController::new(ControllerConfig::default());
        let near = c.step(&w, 3.9); // deficit 0.1: P 0.5 + I 0.5·0.1/20 + D 0.1
        assert!((near.throttle - 0.6025).abs() < 1e-12, "{near:?}");
        let mut c = WaypointController::new(ControllerConfig::default());
        let fast = c.step(&w, 4.5); // ratio 1.125 > 1.1
        assert!(fast.brake_rule && fast.brake == 1.0 && fast.throttle == 0.0);
        let mut c = WaypointController::new(ControllerConfig::default());
        let ok = c.step(&w, 4.3); // ratio 1.075: no brake, no deficit
        assert!(!ok.brake_rule && ok.throttle == 0.0);
    }

    #[test]
    fn brake_when_the_network_asks_to_stop() {
        let mut c = WaypointController::new(ControllerConfig::default());
        let stop = c.step(&line(0.1, 0.0), 0.0); // desired 0.2 m/s < 0.4
        assert!(stop.brake_rule && stop.throttle == 0.0);
        let mut c = WaypointController::new(ControllerConfig::default());
        let zero = c.step(&[[0.0, 0.0]; 4], 0.0);
        assert!(zero.brake_rule && zero.steer == 0.0 && zero.throttle == 0.0);
    }

    #[test]
    fn pids_keep_integrating_while_braking() {
        // A braking step still pushes its deficit into the speed PID's window.
        let w = line(0.15, 0.0); // desired 0.3 m/s: brake rule, deficit 0.3 → 0.25
        let mut c = WaypointController::new(ControllerConfig::default());
        for _ in 0..5 {
            assert_eq!(c.step(&w, 0.0).throttle, 0.0);
        }
        let after = c.step(&line(2.0, 0.0), 3.9).throttle; // deficit 0.1, window holds 5 × 0.25
        let fresh = WaypointController::new(ControllerConfig::default())
            .step(&line(2.0, 0.0), 3.9)
            .throttle;
        assert!(after != fresh, "{after} vs {fresh}");
    }
}
