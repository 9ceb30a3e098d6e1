//! MinimumSpeedRouteTest: the ego's mean speed against the background traffic's, per
//! route checkpoint.

use crate::route::RoutePath;
use priboot_map::Location;
use priboot_scoring::messages::round_to;

pub const WINDOW: usize = 2;
/// Progress beyond which the last checkpoint is evaluated at the route's end.
pub const FINAL_CHECKPOINT_PROGRESS: f64 = 0.95;

#[derive(Debug, Clone)]
pub struct MinimumSpeedRouteTest {
    checkpoint_dist: f64,
    log_all: bool,
    index: usize,
    current_dist: f64,
    mean_speed: f64,
    actor_speed: f64,
    speed_points: u64,
    values: Vec<f64>,
}

impl MinimumSpeedRouteTest {
    /// `checkpoints`: 4 in LB2.0, 20 in Bench2Drive; `log_all`: record every checkpoint
    /// (Bench2Drive) instead of only those below 100 %.
    pub fn new(route: &RoutePath, checkpoints: usize, log_all: bool) -> Self {
        MinimumSpeedRouteTest {
            checkpoint_dist: route.length_m() / checkpoints.max(1) as f64,
            log_all,
            index: 0,
            current_dist: 0.0,
            mean_speed: 0.0,
            actor_speed: 0.0,
            speed_points: 0,
            values: Vec::new(),
        }
    }

    /// Returns the percentage of a checkpoint recorded as an event this tick, if any.
    pub fn update(
        &mut self,
        route: &RoutePath,
        loc: &Location,
        ego_speed_mps: f64,
        background_speeds_mps: &[f64],
    ) -> Option<f64> {
        self.index = route.advance(self.index, WINDOW, loc);
        let mut event = None;
        if route.accum_m(self.index) - self.current_dist > self.checkpoint_dist {
            event = self.checkpoint();
            self.current_dist = route.accum_m(self.index);
            self.mean_speed = 0.0;
            self.actor_speed = 0.0;
            self.speed_points = 0;
        }
        if !background_speeds_mps.is_empty() {
            let frame_mean =
                background_speeds_mps.iter().sum::<f64>() / background_speeds_mps.len() as f64;
            self.mean_speed += frame_mean;
            self.actor_speed += ego_speed_mps;
            self.speed_points += 1;
        }
        event
    }

    /// Evaluates the running checkpoint; returns its value when it becomes an event.
    /// Like scenario_runner it leaves the accumulators divided (a second call gives the
    /// same value).
    fn checkpoint(&mut self) -> Option<f64> {
        let value = if self.speed_points > 0 && self.mean_speed != 0.0 {
            self.mean_speed /= self.speed_points as f64;
            self.actor_speed /= self.speed_points as f64;
            round_to(self.actor_speed / self.mean_speed * 100.0, 2)
        } else {
            100.0
        };
        self.values.push(value);
        (self.log_all || value < 100.0).then_some(value)
    }

    /// The route ended: the last checkpoint is evaluated `evaluations` times if the ego got
    /// past 95 % of the route (the Leaderboard terminates its criteria twice, so real results
    /// carry the final checkpoint twice). Returns the events.
    pub fn terminate(&mut self, route: &RoutePath, evaluations: u32) -> Vec<f64> {
        let mut out = Vec::new();
        if route.accum_m(self.index) / route.length_m() > FINAL_CHECKPOINT_PROGRESS {
            for _ in 0..evaluations {
                out.extend(self.checkpoint());
            }
        }
        out
    }

    /// Every checkpoint value so far.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::StraightRoad;

    /// 100 m route driven at `ego` m/s beside traffic at `traffic` m/s; all events.
    fn drive(ego: f64, traffic: &[f64], checkpoints: usize, log_all: bool) -> Vec<f64> {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut test = MinimumSpeedRouteTest::new(&route, checkpoints, log_all);
        let mut out = Vec::new();
        let mut x = 0.0;
        while x < 100.3 {
            out.extend(test.update(&route, &Location::new(x, 1.75, 0.0), ego, traffic));
            x += ego * 0.05;
        }
        out.extend(test.terminate(&route, 2));
        out
    }

    #[test]
    fn slower_than_traffic_fails_each_checkpoint() {
        let events = drive(4.0, &[6.0, 10.0], 4, false);
        // 3 checkpoints during the route (25, 50, 75 m) + the final one, evaluated twice.
        assert_eq!(events, vec![50.0; 5]);
    }

    #[test]
    fn as_fast_as_traffic_or_without_traffic_passes() {
        assert!(drive(8.0, &[8.0], 4, false).is_empty());
        assert!(drive(8.0, &[4.0, 6.0], 4, false).is_empty());
        assert!(
            drive(3.0, &[], 4, false).is_empty(),
            "no background vehicles: 100 %"
        );
    }

    #[test]
    fn bench2drive_logs_every_checkpoint() {
        let events = drive(8.0, &[4.0], 20, true);
        // A checkpoint fires once progress exceeds 5 m *strictly*, on whole route points
        // (6, 12, ..., 96 m): 16 during the route, then the final one twice. Real
        // Bench2Drive records show the same overshoot (17 to 21 entries per route).
        assert_eq!(events.len(), 18, "{events:?}");
        assert!(events.iter().all(|&p| p == 200.0));
    }

    #[test]
    fn no_final_checkpoint_before_95_percent() {
        let road = StraightRoad::new();
        let route = RoutePath::new(&road.route(0.0, 100.0)).unwrap();
        let mut test = MinimumSpeedRouteTest::new(&route, 4, false);
        let mut x = 0.0;
        while x < 90.0 {
            test.update(&route, &Location::new(x, 1.75, 0.0), 1.0, &[2.0]);
            x += 0.05;
        }
        assert_eq!(test.values(), &[50.0, 50.0, 50.0]);
        assert!(test.terminate(&route, 2).is_empty());
    }
}
