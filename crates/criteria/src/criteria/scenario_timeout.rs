//! ScenarioTimeoutTest: one event when a blocking scenario's ScenarioTimeout expired.

#[derive(Debug, Clone)]
pub struct ScenarioTimeoutTest {
    pub scenario: u32,
    fired: bool,
}

impl ScenarioTimeoutTest {
    pub fn new(scenario: u32) -> Self {
        ScenarioTimeoutTest {
            scenario,
            fired: false,
        }
    }

    pub fn fire(&mut self) {
        self.fired = true;
    }

    /// True if terminating now raises the infraction.
    pub fn terminate(&self) -> bool {
        self.fired
    }
}
