//! RunningRedLightTest: the ego's tail crosses a red light's stop line; and PRIBOOT's
//! traffic-light zone ([`zone_light`]), the authors' `check_tl_state` in their modified copy
//! of this test.
//!
//! The two rules differ on purpose and are not merged: the infraction follows Leaderboard 2.0
//! (lb2_scoring.md: red only, lights within [`DISTANCE_LIGHT_M`] = 15 m, the tail *segment*
//! crossing the stop line, the same light not counted twice in a row), the zone follows the
//! original PRIBOOT (priboot_facts.md §5.5: any colour, lights within [`ZONE_DISTANCE_M`] =
//! 5 m, only the lane under the far tail point, no crossing). What they share is the lane
//! test on the stop waypoints: the waypoint `extent.x + 1` m behind the ego on the same road
//! and lane as a stop waypoint, both facing the same way.

use crate::geom::{dot, rotate_yaw, segments_intersect_2d};
use crate::input::LightState;
use crate::network::RoadNetwork;
use crate::signals::TrafficLightSpec;
use priboot_map::{LaneType, Location, Transform, Waypoint};

/// Only lights whose trigger-volume centre is this close are checked.
pub const DISTANCE_LIGHT_M: f64 = 15.0;
/// PRIBOOT's zone radius around a light's area centre, metres (facts §5.5).
pub const ZONE_DISTANCE_M: f64 = 5.0;
/// Walking limit when advancing stop waypoints to the junction (a ring road has none).
const MAX_ADVANCE_STEPS: usize = 10_000;

/// A light with its precomputed area centre and stop waypoints.
#[derive(Debug, Clone)]
pub struct PreparedLight {
    pub spec: TrafficLightSpec,
    pub centre: Location,
    pub stop_waypoints: Vec<Waypoint>,
}

/// scenario_runner's `get_traffic_light_waypoints`: sample the trigger box along its x axis
/// (−0.9..0.9 of the extent, every metre, rotated by the actor's yaw), map the samples to
/// lane waypoints (consecutive duplicates removed), and walk each forward in 0.5 m steps to
/// the last waypoint before the junction.
pub fn prepare_light(spec: &TrafficLightSpec, net: &dyn RoadNetwork) -> PreparedLight {
    let centre = spec.trigger_centre();
    let ext = spec.trigger.extent;
    let start = -0.9 * ext.x;
    let stop = 0.9 * ext.x;
    // numpy.arange(start, stop, 1.0): ceil((stop - start) / step) values.
    let n = ((stop - start) / 1.0).ceil().max(0.0) as usize;
    let mut initial: Vec<Waypoint> = Vec::new();
    for k in 0..n {
        let x = start + k as f64;
        let (dx, dy) = rotate_yaw(x, 0.0, spec.transform.rotation.yaw);
        let pt = Location::new(centre.x + dx, centre.y + dy, centre.z);
        if let Some(wp) = net.waypoint(&pt, LaneType::DRIVING) {
            let dup = initial
                .last()
                .is_some_and(|l| l.road_id == wp.road_id && l.lane_id == wp.lane_id);
            if !dup {
                initial.push(wp);
            }
        }
    }
    let stop_waypoints = initial
        .into_iter()
        .map(|mut wp| {
            let mut steps = 0;
            while !wp.is_junction && steps < MAX_ADVANCE_STEPS {
                match net.next(&wp, 0.5) {
                    Some(n) if !n.is_junction => wp = n,
                    _ => break,
                }
                steps += 1;
            }
            wp
        })
        .collect();
    PreparedLight {
        spec: spec.clone(),
        centre,
        stop_waypoints,
    }
}

/// A light as PRIBOOT's zone test reads it: the referee's [`PreparedLight`], or the agent's
/// view of a simulated light (`priboot-agents`, `priboot::light`).
pub trait ZoneLight {
    /// World location of the trigger volume's centre.
    fn area_centre(&self) -> Location;
    /// (road id, lane id, lane forward) of each stop waypoint.
    fn stop_lanes(&self) -> impl Iterator<Item = (u32, i32, Location)> + '_;
}

impl ZoneLight for PreparedLight {
    fn area_centre(&self) -> Location {
        self.centre
    }

    fn stop_lanes(&self) -> impl Iterator<Item = (u32, i32, Location)> + '_ {
        self.stop_waypoints
            .iter()
            .map(|wp| (wp.road_id, wp.lane_id, wp.transform.forward()))
    }
}

/// PRIBOOT's `check_tl_state` (facts §5.5): the first of `lights` whose area centre is within
/// [`ZONE_DISTANCE_M`] of `ego` and one of whose stop lanes is the lane under the tail point
/// (`ego − (extent_x + 1 m)·forward`), facing the same way (`forward · lane forward > 0`).
/// `tail_lane` gives the (road, lane) of the driving-lane waypoint at a point; it is asked
/// only when some light is near.
pub fn zone_light<'a, L: ZoneLight>(
    lights: &'a [L],
    ego: &Location,
    forward: &Location,
    extent_x: f64,
    tail_lane: impl FnOnce(&Location) -> Option<(u32, i32)>,
) -> Option<&'a L> {
    let mut near = lights
        .iter()
        .filter(|l| l.area_centre().distance(ego) <= ZONE_DISTANCE_M)
        .peekable();
    near.peek()?;
    let back = extent_x + 1.0;
    let tail = Location::new(
        ego.x - back * forward.x,
        ego.y - back * forward.y,
        ego.z - back * forward.z,
    );
    let (road, lane) = tail_lane(&tail)?;
    near.find(|l| {
        l.stop_lanes()
            .any(|(r, ln, f)| r == road && ln == lane && dot(forward, &f) > 0.0)
    })
}

#[derive(Debug, Clone)]
pub struct RunningRedLightTest {
    lights: Vec<PreparedLight>,
    last_red_light_id: Option<u64>,
}

impl RunningRedLightTest {
    pub fn new(lights: Vec<PreparedLight>) -> Self {
        RunningRedLightTest {
            lights,
            last_red_light_id: None,
        }
    }

    pub fn lights(&self) -> &[PreparedLight] {
        &self.lights
    }

    /// Returns the indices (into [`Self::lights`]) of lights run this tick.
    pub fn update(
        &mut self,
        ego: &Transform,
        extent_x: f64,
        states: &[(u64, LightState)],
        net: &dyn RoadNetwork,
    ) -> Vec<usize> {
        let mut run = Vec::new();
        let loc = ego.location;
        let yaw = ego.rotation.yaw;
        let (cx, cy) = rotate_yaw(-0.8 * extent_x, 0.0, yaw);
        let tail_close = (loc.x + cx, loc.y + cy);
        let (fx, fy) = rotate_yaw(-extent_x - 1.0, 0.0, yaw);
        let tail_far = Location::new(loc.x + fx, loc.y + fy, loc.z);
        let ego_fwd = ego.forward();
        let mut tail_wp: Option<Option<Waypoint>> = None;
        for (li, light) in self.lights.iter().enumerate() {
            let id = light.spec.id;
            if self.last_red_light_id == Some(id) {
                continue;
            }
            if light.centre.distance(&loc) > DISTANCE_LIGHT_M {
                continue;
            }
            let red = states
                .iter()
                .find(|(sid, _)| *sid == id)
                .is_some_and(|(_, s)| *s == LightState::Red);
            if !red {
                continue;
            }
            let Some(tail) =
                *tail_wp.get_or_insert_with(|| net.waypoint(&tail_far, LaneType::DRIVING))
            else {
                continue;
            };
            for wp in &light.stop_waypoints {
                if tail.road_id != wp.road_id
                    || tail.lane_id != wp.lane_id
                    || dot(&ego_fwd, &wp.transform.forward()) <= 0.0
                {
                    continue;
                }
                let wl = wp.location();
                let half = 0.6 * wp.lane_width;
                let (lx, ly) = rotate_yaw(half, 0.0, wp.transform.rotation.yaw + 90.0);
                let (rx, ry) = rotate_yaw(half, 0.0, wp.transform.rotation.yaw - 90.0);
                if segments_intersect_2d(
                    tail_close,
                    (tail_far.x, tail_far.y),
                    (wl.x + lx, wl.y + ly),
                    (wl.x + rx, wl.y + ry),
                ) {
                    run.push(li);
                    self.last_red_light_id = Some(id);
                    break;
                }
            }
        }
        run
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testnet::{pose, StraightRoad};

    const EXT_X: f64 = 2.45;

    fn light(road: &StraightRoad) -> PreparedLight {
        let spec = road.signal(42, 1.0, Location::new(1.75, 1.0, 1.0));
        prepare_light(&spec, road)
    }

    /// Drives lane -1 from x = 150 to `until` at `v` m/s under `state`; ids of lights run.
    fn drive(state: LightState, until: f64, v: f64) -> Vec<u64> {
        let road = StraightRoad::new();
        let mut test = RunningRedLightTest::new(vec![light(&road)]);
        let mut run = Vec::new();
        let mut x = 150.0;
        while x < until {
            let idx = test.update(&pose(x, 1.75, 0.0), EXT_X, &[(42, state)], &road);
            run.extend(idx.into_iter().map(|i| test.lights()[i].spec.id));
            x += v * 0.05;
        }
        run
    }

    #[test]
    fn stop_waypoints_sit_just_before_the_junction() {
        let road = StraightRoad::new();
        let l = light(&road);
        assert_eq!(l.stop_waypoints.len(), 1);
        let wp = l.stop_waypoints[0];
        assert_eq!((wp.road_id, wp.lane_id), (1, -1));
        assert!((wp.s - 199.5).abs() < 1e-9, "{}", wp.s);
        assert!((l.centre.x - 199.0).abs() < 1e-9 && (l.centre.y - 1.75).abs() < 1e-9);
    }

    #[test]
    fn driving_through_red_is_an_infraction_green_is_not() {
        assert_eq!(drive(LightState::Red, 260.0, 8.0), vec![42]);
        assert!(drive(LightState::Green, 260.0, 8.0).is_empty());
        assert!(drive(LightState::Yellow, 260.0, 8.0).is_empty());
    }

    #[test]
    fn stopping_before_the_line_is_not() {
        // The tail reaches the stop line (x = 199.5) once the ego is 1.96 m past it.
        assert!(drive(LightState::Red, 201.4, 2.0).is_empty());
        assert_eq!(drive(LightState::Red, 201.6, 2.0), vec![42]);
    }

    #[test]
    fn the_same_light_is_not_counted_twice_in_a_row() {
        let road = StraightRoad::new();
        let mut test = RunningRedLightTest::new(vec![light(&road)]);
        let mut n = 0;
        for _ in 0..2 {
            // Reverse and cross again.
            let mut x = 190.0;
            while x < 210.0 {
                n += test
                    .update(&pose(x, 1.75, 0.0), EXT_X, &[(42, LightState::Red)], &road)
                    .len();
                x += 0.4;
            }
        }
        assert_eq!(n, 1);
    }

    #[test]
    fn a_light_for_the_other_direction_does_not_apply() {
        // Driving lane +1 (towards -x) past the same stop line: other lane, no infraction.
        let road = StraightRoad::new();
        let mut test = RunningRedLightTest::new(vec![light(&road)]);
        let mut x = 230.0;
        while x > 150.0 {
            assert!(test
                .update(
                    &pose(x, -1.75, 180.0),
                    EXT_X,
                    &[(42, LightState::Red)],
                    &road
                )
                .is_empty());
            x -= 0.4;
        }
    }
}
