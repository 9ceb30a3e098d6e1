//! ActorBlockedTest: ends the route when the ego stays slower than 0.1 m/s too long.

/// How a scenario's `AC_SwitchActorBlockedTest` message is handled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockedSwitch {
    /// Upstream: the message sets the test active or inactive, and restarts the timer.
    Upstream,
    /// PRIBOOT's fork: every message re-activates the test and restarts the timer, so the
    /// test never pauses, not even inside blocking scenarios.
    AlwaysActive,
}

#[derive(Debug, Clone)]
pub struct ActorBlockedTest {
    min_speed_mps: f64,
    max_time_s: f64,
    switch: BlockedSwitch,
    active: bool,
    time_last_valid_state: Option<f64>,
    failed: bool,
}

impl ActorBlockedTest {
    pub fn new(min_speed_mps: f64, max_time_s: f64, switch: BlockedSwitch) -> Self {
        ActorBlockedTest {
            min_speed_mps,
            max_time_s,
            switch,
            active: true,
            time_last_valid_state: None,
            failed: false,
        }
    }

    /// Returns true on the tick the ego is declared blocked.
    pub fn update(&mut self, time_s: f64, speed_mps: f64, switch: Option<bool>) -> bool {
        if let Some(active) = switch {
            self.active = match self.switch {
                BlockedSwitch::Upstream => active,
                BlockedSwitch::AlwaysActive => true,
            };
            self.time_last_valid_state = Some(time_s);
        }
        if !self.active || self.failed {
            return false;
        }
        match self.time_last_valid_state {
            Some(t0) if speed_mps < self.min_speed_mps => {
                if time_s - t0 > self.max_time_s {
                    self.failed = true;
                    return true;
                }
            }
            _ => self.time_last_valid_state = Some(time_s),
        }
        false
    }

    /// Seconds the ego has been below the minimum speed (0 when moving or paused).
    pub fn blocked_time_s(&self, time_s: f64) -> f64 {
        match self.time_last_valid_state {
            Some(t0) if self.active => (time_s - t0).max(0.0),
            _ => 0.0,
        }
    }

    pub fn is_active(&self) -> bool {
        self.active
    }

    pub fn failed(&self) -> bool {
        self.failed
    }
}
