//! PRIBOOT's PID (`PIDControllerTCP`, facts §5.1): the integral term is the **mean** of the
//! last `n` errors (a moving window that starts full of zeros), the derivative the last
//! difference. No clamping here; the caller clips.

use std::collections::VecDeque;

/// Gains and window length of one PID.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Errors kept for the integral (window mean) and the derivative.
    pub window: usize,
}

impl PidGains {
    /// Lateral (steering) gains of the original's `agent.yaml`.
    pub const TURN: PidGains = PidGains {
        kp: 1.75,
        ki: 0.75,
        kd: 0.3,
        window: 20,
    };
    /// Longitudinal (throttle) gains of the original's `agent.yaml`.
    pub const SPEED: PidGains = PidGains {
        kp: 5.0,
        ki: 0.5,
        kd: 1.0,
        window: 20,
    };
}

/// A PID whose integral is the window mean of the errors.
#[derive(Clone, Debug)]
pub struct WindowPid {
    gains: PidGains,
    errors: VecDeque<f64>,
}

impl WindowPid {
    pub fn new(gains: PidGains) -> WindowPid {
        let n = gains.window.max(2);
        WindowPid {
            gains,
            errors: std::iter::repeat_n(0.0, n).collect(),
        }
    }

    pub fn gains(&self) -> PidGains {
        self.gains
    }

    /// Pushes `error` and returns KP·e + KI·mean(window) + KD·(e − previous e).
    pub fn step(&mut self, error: f64) -> f64 {
        self.errors.pop_front();
        self.errors.push_back(error);
        let n = self.errors.len();
        let integral = self.errors.iter().sum::<f64>() / n as f64;
        let derivative = self.errors[n - 1] - self.errors[n - 2];
        self.gains.kp * error + self.gains.ki * integral + self.gains.kd * derivative
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_uses_the_zero_filled_window() {
        let mut p = WindowPid::new(PidGains::TURN);
        // e = 0.2: P 0.35, I 0.75 · 0.2/20, D 0.3 · 0.2.
        let out = p.step(0.2);
        let want = 1.75 * 0.2 + 0.75 * 0.2 / 20.0 + 0.3 * 0.2;
        assert!((out - want).abs() < 1e-12, "{out} vs {want}");
    }

    #[test]
    fn integral_is_the_window_mean_and_saturates() {
        let g = PidGains {
            kp: 0.0,
            ki: 1.0,
            kd: 0.0,
            window: 4,
        };
        let mut p = WindowPid::new(g);
        let outs: Vec<f64> = (0..6).map(|_| p.step(1.0)).collect();
        assert_eq!(outs, vec![0.25, 0.5, 0.75, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn derivative_is_the_last_difference() {
        let g = PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 1.0,
            window: 3,
        };
        let mut p = WindowPid::new(g);
        assert_eq!(p.step(1.0), 1.0);
        assert_eq!(p.step(3.0), 2.0);
        assert_eq!(p.step(2.0), -1.0);
    }
}
