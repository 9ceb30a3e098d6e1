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

#[cfg(test)]
mod tests {
    use super::*;

    /// Ticks at 20 Hz; `speed(t)` per tick; `switch(t)` messages. The time it fails.
    fn fails_at(
        max_time: f64,
        mode: BlockedSwitch,
        speed: impl Fn(f64) -> f64,
        switch: impl Fn(u32) -> Option<bool>,
        seconds: u32,
    ) -> Option<f64> {
        let mut test = ActorBlockedTest::new(0.1, max_time, mode);
        for k in 1..=seconds * 20 {
            let t = 0.05 * k as f64;
            if test.update(t, speed(t), switch(k)) {
                return Some(t);
            }
        }
        None
    }

    #[test]
    fn standing_more_than_180_s_blocks() {
        let t = fails_at(180.0, BlockedSwitch::Upstream, |_| 0.0, |_| None, 200).unwrap();
        // Timer starts at the first tick (0.05 s); fails once strictly more than 180 s passed.
        assert!((t - 180.1).abs() < 1e-6, "{t}");
        // Creeping at 0.1 m/s is not blocked.
        assert_eq!(
            fails_at(180.0, BlockedSwitch::Upstream, |_| 0.1, |_| None, 400),
            None
        );
        // Moving once every 150 s restarts the timer.
        let pulse = |t: f64| if (t % 150.0) < 0.06 { 1.0 } else { 0.0 };
        assert_eq!(
            fails_at(180.0, BlockedSwitch::Upstream, pulse, |_| None, 400),
            None
        );
    }

    #[test]
    fn a_blocking_scenario_suspends_it_upstream_but_not_in_priboot() {
        // A ScenarioTimeout runs from 10 s to 250 s.
        let switch = |k: u32| match k {
            200 => Some(false),
            5000 => Some(true),
            _ => None,
        };
        let t = fails_at(180.0, BlockedSwitch::Upstream, |_| 0.0, switch, 500).unwrap();
        assert!(
            (t - 430.05).abs() < 1e-6,
            "timer restarts at the end of the scenario: {t}"
        );
        let t = fails_at(180.0, BlockedSwitch::AlwaysActive, |_| 0.0, switch, 500).unwrap();
        assert!(
            (t - 190.05).abs() < 1e-6,
            "PRIBOOT: the message only restarts the timer: {t}"
        );
    }

    #[test]
    fn bench2drive_blocks_after_60_s() {
        let t = fails_at(60.0, BlockedSwitch::Upstream, |_| 0.0, |_| None, 100).unwrap();
        // Strictly more than 60 s after the first tick (the float sum decides 60.05 vs 60.1).
        assert!(t > 60.0 && t < 60.1 + 1e-6, "{t}");
        assert_eq!(
            fails_at(60.0, BlockedSwitch::Upstream, |_| 0.0, |_| None, 59),
            None
        );
    }
}
