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
