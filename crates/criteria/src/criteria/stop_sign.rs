//! RunningStopTest: the ego must come to a halt (< 0.1 m/s) while a stop sign affects it.

use crate::geom::dot;
use crate::network::RoadNetwork;
use crate::signals::StopSignSpec;
use priboot_map::{Location, Transform, Waypoint};

/// Stops whose trigger centre is farther than this from the ego's waypoint are ignored;
/// also the probe length ahead of the ego.
pub const PROXIMITY_THRESHOLD_M: f64 = 4.0;
pub const SPEED_THRESHOLD_MPS: f64 = 0.1;
pub const WAYPOINT_STEP_M: f64 = 0.5;
/// Trigger boxes are enlarged by this factor.
pub const BOX_MULTIPLIER: f64 = 1.2;
/// Cosine below which the ego counts as moving backwards / facing against the lane (~100°).
pub const DIRECTION_COS: f64 = -0.17;

#[derive(Debug, Clone)]
pub struct PreparedStop {
    pub spec: StopSignSpec,
    pub centre: Location,
}

#[derive(Debug, Clone)]
pub struct RunningStopTest {
    stops: Vec<PreparedStop>,
    target: Option<usize>,
    completed: bool,
    last_failed: Option<u64>,
}

/// scenario_runner's `point_inside_boundingbox`: axis-aligned in world x/y (the sign's
/// rotation is ignored), strict inequalities, extent × 1.2.
pub fn point_inside_box(point: &Location, centre: &Location, extent: &Location) -> bool {
    let m = BOX_MULTIPLIER;
    let (ax, ay) = (centre.x - m * extent.x, centre.y - m * extent.y);
    let (abx, aby) = (2.0 * m * extent.x, 0.0);
    let (adx, ady) = (0.0, 2.0 * m * extent.y);
    let (amx, amy) = (point.x - ax, point.y - ay);
    let am_ab = amx * abx + amy * aby;
    let ab_ab = abx * abx + aby * aby;
    let am_ad = amx * adx + amy * ady;
    let ad_ad = adx * adx + ady * ady;
    am_ab > 0.0 && am_ab < ab_ab && am_ad > 0.0 && am_ad < ad_ad
}

/// The ego's probe: its waypoint and up to 8 successors every 0.5 m.
struct Probe<'n> {
    first: Waypoint,
    rest: Option<Vec<Waypoint>>,
    net: &'n dyn RoadNetwork,
}

impl Probe<'_> {
    fn rest(&mut self) -> &[Waypoint] {
        let (first, net) = (self.first, self.net);
        self.rest.get_or_insert_with(|| {
            let steps = (PROXIMITY_THRESHOLD_M / WAYPOINT_STEP_M) as usize;
            let mut out = Vec::with_capacity(steps);
            let mut wp = first;
            for _ in 0..steps {
                match net.next(&wp, WAYPOINT_STEP_M) {
                    Some(n) => {
                        out.push(n);
                        wp = n;
                    }
                    None => break,
                }
            }
            out
        })
    }

    fn affected_by(&mut self, stop: &PreparedStop) -> bool {
        if stop.centre.distance(&self.first.location()) > PROXIMITY_THRESHOLD_M {
            return false;
        }
        let ext = stop.spec.trigger.extent;
        if point_inside_box(&self.first.location(), &stop.centre, &ext) {
            return true;
        }
        let centre = stop.centre;
        self.rest()
            .iter()
            .any(|w| point_inside_box(&w.location(), &centre, &ext))
    }
}

impl RunningStopTest {
    pub fn new(stops: &[StopSignSpec]) -> Self {
        RunningStopTest {
            stops: stops
                .iter()
                .map(|s| PreparedStop {
                    spec: s.clone(),
                    centre: s.trigger_centre(),
                })
                .collect(),
            target: None,
            completed: false,
            last_failed: None,
        }
    }

    pub fn stops(&self) -> &[PreparedStop] {
        &self.stops
    }

    /// `ego_wp`: the driving waypoint under the ego. Returns the index of a stop run.
    pub fn update(
        &mut self,
        ego: &Transform,
        velocity: &Location,
        speed_mps: f64,
        ego_wp: Option<&Waypoint>,
        net: &dyn RoadNetwork,
    ) -> Option<usize> {
        let first = *ego_wp?;
        let mut probe = Probe {
            first,
            rest: None,
            net,
        };
        let Some(target) = self.target else {
            let fwd = ego.forward();
            if dot(velocity, &fwd) < DIRECTION_COS {
                return None;
            }
            if dot(&fwd, &first.transform.forward()) < DIRECTION_COS {
                return None;
            }
            self.target = (0..self.stops.len()).find(|&i| probe.affected_by(&self.stops[i]));
            return None;
        };
        if !self.completed && speed_mps < SPEED_THRESHOLD_MPS {
            self.completed = true;
        }
        let mut failed = None;
        if !probe.affected_by(&self.stops[target]) {
            let id = self.stops[target].spec.id;
            if !self.completed && self.last_failed != Some(id) {
                failed = Some(target);
                self.last_failed = Some(id);
            }
            self.target = None;
            self.completed = false;
        }
        failed
    }

    /// The stop sign the BEV draws: tracked and not yet respected.
    pub fn active_zone(&self) -> Option<&StopSignSpec> {
        match self.target {
            Some(i) if !self.completed => Some(&self.stops[i].spec),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::{pose, StraightRoad};

    fn stop(road: &StraightRoad) -> StopSignSpec {
        road.signal(7, 1.5, Location::new(1.75, 1.75, 1.0))
    }

    /// Drives lane -1 from x = 170 to 240; `speed(x)` m/s (0 = stand for `wait` ticks).
    /// Returns (stops run, ticks with an active zone, ticks with an active zone after the
    /// halt).
    fn drive(speed: impl Fn(f64) -> f64, wait: u32) -> (Vec<u64>, u32, u32) {
        let road = StraightRoad::new();
        let mut test = RunningStopTest::new(&[stop(&road)]);
        let (mut run, mut zone, mut zone_after) = (Vec::new(), 0, 0);
        let mut x = 170.0;
        let mut waited = 0;
        let mut halted = false;
        while x < 240.0 {
            let mut v = speed(x);
            if v == 0.0 {
                if waited >= wait {
                    v = 2.0;
                    halted = true;
                }
                waited += 1;
            }
            let ego = pose(x, 1.75, 0.0);
            let vel = Location::new(v, 0.0, 0.0);
            let wp = road.waypoint(&ego.location, priboot_map::LaneType::DRIVING);
            if let Some(i) = test.update(&ego, &vel, v, wp.as_ref(), &road) {
                run.push(test.stops()[i].spec.id);
            }
            if test.active_zone().is_some() {
                zone += 1;
                if halted {
                    zone_after += 1;
                }
            }
            x += v * 0.05;
        }
        (run, zone, zone_after)
    }

    #[test]
    fn rolling_through_a_stop_fails() {
        let (run, zone, _) = drive(|_| 5.0, 0);
        assert_eq!(run, vec![7]);
        assert!(zone > 0, "the zone is shown while approaching");
        // 3 m/s is still rolling.
        assert_eq!(drive(|_| 3.0, 0).0, vec![7]);
    }

    #[test]
    fn a_stop_at_the_line_passes_and_clears_the_zone() {
        // Brake to zero at x ≈ 198 (1.5 m before the junction), wait 1 s, drive on.
        let (run, zone, zone_after) = drive(
            |x| {
                if (198.0..198.1).contains(&x) {
                    0.0
                } else {
                    2.0
                }
            },
            20,
        );
        assert!(run.is_empty(), "{run:?}");
        assert!(zone > 0);
        assert_eq!(
            zone_after, 0,
            "the zone disappears once the ego has stopped"
        );
    }

    #[test]
    fn stopping_far_before_the_zone_does_not_count() {
        let (run, _, _) = drive(
            |x| {
                if (185.0..185.1).contains(&x) {
                    0.0
                } else {
                    3.0
                }
            },
            20,
        );
        assert_eq!(run, vec![7]);
    }

    #[test]
    fn the_box_test_is_axis_aligned_and_strict() {
        let c = Location::new(0.0, 0.0, 0.0);
        let e = Location::new(1.0, 2.0, 1.0);
        assert!(point_inside_box(&Location::new(1.19, 2.39, 0.0), &c, &e));
        assert!(!point_inside_box(&Location::new(1.2, 0.0, 0.0), &c, &e));
        assert!(!point_inside_box(&Location::new(0.0, -2.41, 0.0), &c, &e));
    }
}
