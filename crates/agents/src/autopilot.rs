//! The paper's "Autopilot" baseline: CARLA's `BasicAgent` (PythonAPI agents, 0.9.15
//! defaults) at a fixed 30 km/h, driving the route (facts §10).
//!
//! - Local planner: waypoints every 2 m along the route; waypoints nearer than
//!   3 m + 0.5 s × speed are dropped; PID tracking (lateral K = 1.95 / 0.05 / 0.2 on the
//!   heading error in radians, longitudinal K = 1.0 / 0.05 / 0 on the speed error in km/h),
//!   throttle ≤ 0.75, brake ≤ 0.3, steer ≤ 0.8 changing at most 0.1 per tick; full brake
//!   when the plan is used up.
//! - Hazards: a `vehicle.*` actor in its lane (or in the lane 3 plan waypoints ahead) in
//!   front within 5 m + 1 s × speed, or, inside junctions, overlapping the route corridor;
//!   a red light whose trigger waypoint is on the ego's road, same direction, ahead within
//!   5 m + 1 s × speed. Either → emergency stop (throttle 0, brake 0.5).
//! - It ignores pedestrians, stop signs and static props, and never changes lane.

use priboot_map::{LaneType, Location, Waypoint};
use priboot_routes::RoutePoint;
use priboot_sim::blueprints::VEHICLES;
use priboot_sim::signals::TrafficLightState;
use priboot_sim::{Agent, Control, Observation};
use std::collections::{HashMap, VecDeque};

const TARGET_SPEED_KMH: f64 = 30.0;
const DT: f64 = 0.05;
const BASE_MIN_DISTANCE_M: f64 = 3.0;
const DISTANCE_RATIO: f64 = 0.5;
const BASE_VEHICLE_THRESHOLD_M: f64 = 5.0;
const BASE_TLIGHT_THRESHOLD_M: f64 = 5.0;
const DETECTION_SPEED_RATIO: f64 = 1.0;
const MAX_BRAKE: f64 = 0.5;
const MAX_THROTTLE: f64 = 0.75;
const PLANNER_MAX_BRAKE: f64 = 0.3;
const MAX_STEER: f64 = 0.8;
const PLAN_SPACING_M: f64 = 2.0;

/// CARLA's `PIDLateralController` / `PIDLongitudinalController`: error buffer of 10.
#[derive(Clone, Debug)]
struct Pid {
    kp: f64,
    ki: f64,
    kd: f64,
    buf: VecDeque<f64>,
}

impl Pid {
    fn new(kp: f64, ki: f64, kd: f64) -> Pid {
        Pid {
            kp,
            ki,
            kd,
            buf: VecDeque::with_capacity(10),
        }
    }
    fn step(&mut self, error: f64) -> f64 {
        if self.buf.len() == 10 {
            self.buf.pop_front();
        }
        self.buf.push_back(error);
        let (de, ie) = if self.buf.len() >= 2 {
            let n = self.buf.len();
            (
                (self.buf[n - 1] - self.buf[n - 2]) / DT,
                self.buf.iter().sum::<f64>() * DT,
            )
        } else {
            (0.0, 0.0)
        };
        (self.kp * error + self.kd * de + self.ki * ie).clamp(-1.0, 1.0)
    }
}

/// BasicAgent at 30 km/h.
pub struct Autopilot {
    plan: VecDeque<Waypoint>,
    lateral: Pid,
    longitudinal: Pid,
    past_steering: f64,
    /// BasicAgent's `_lights_map`: trigger waypoint per light id.
    lights_map: HashMap<u64, Option<Waypoint>>,
    last_light: Option<u64>,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self::new()
    }
}

impl Autopilot {
    pub fn new() -> Autopilot {
        Autopilot {
            plan: VecDeque::new(),
            lateral: Pid::new(1.95, 0.05, 0.2),
            longitudinal: Pid::new(1.0, 0.05, 0.0),
            past_steering: 0.0,
            lights_map: HashMap::new(),
            last_light: None,
        }
    }

    /// Local planner step: purge reached waypoints, PID towards the first remaining one.
    fn local_planner(&mut self, obs: &Observation<'_>) -> Control {
        let e = obs.ego;
        let speed_mps = e.speed_mps.abs();
        let min_distance = BASE_MIN_DISTANCE_M + DISTANCE_RATIO * speed_mps;
        let mut removed = 0;
        for (i, wp) in self.plan.iter().enumerate() {
            let md = if self.plan.len() - i == 1 {
                1.0
            } else {
                min_distance
            };
            let l = wp.location();
            if (l.x - e.x).hypot(l.y - e.y).hypot(l.z - e.z) < md {
                removed += 1;
            } else {
                break;
            }
        }
        self.plan.drain(..removed);
        let Some(target) = self.plan.front().copied() else {
            return Control::brake(1.0);
        };
        // Longitudinal: speed error in km/h.
        let acc = self.longitudinal.step(TARGET_SPEED_KMH - speed_mps * 3.6);
        let (throttle, brake) = if acc >= 0.0 {
            (acc.min(MAX_THROTTLE), 0.0)
        } else {
            (0.0, (-acc).min(PLANNER_MAX_BRAKE))
        };
        // Lateral: signed angle between heading and the vector to the target waypoint.
        let (s, c) = e.yaw_deg.to_radians().sin_cos();
        let l = target.location();
        let (wx, wy) = (l.x - e.x, l.y - e.y);
        let wn = wx.hypot(wy);
        let mut dot = if wn == 0.0 {
            0.0
        } else {
            ((c * wx + s * wy) / wn).clamp(-1.0, 1.0).acos()
        };
        if c * wy - s * wx < 0.0 {
            dot = -dot;
        }
        let mut steer = self.lateral.step(dot);
        steer = steer.clamp(self.past_steering - 0.1, self.past_steering + 0.1);
        steer = steer.clamp(-MAX_STEER, MAX_STEER);
        self.past_steering = steer;
        Control {
            throttle,
            steer,
            brake,
            hand_brake: false,
            reverse: false,
        }
    }

    fn vehicle_hazard(&self, obs: &Observation<'_>, max_distance: f64) -> bool {
        let w = obs.world;
        let map = w.map();
        let e = obs.ego;
        let ego_loc = Location::new(e.x, e.y, e.z);
        let Some(ego_wpt) = map.get_waypoint(ego_loc, true, LaneType::DRIVING) else {
            return false;
        };
        let (s, c) = e.yaw_deg.to_radians().sin_cos();
        let ext = w.ego_params().extent;
        let front = [e.x + ext[0] * c, e.y + ext[0] * s];
        let use_bbs = ego_wpt.is_junction;
        let corridor = self.route_corridor(e.x, e.y, e.yaw_deg, ext[1], max_distance);
        let next_wpt = self.plan.get(3).or(self.plan.back()).copied();
        // Every vehicle actor, as CARLA's `get_actors().filter("*vehicle*")`: traffic and the
        // vehicles a scenario placed (parked, crashed, cutting in); props are not vehicles.
        let vehicles = w
            .vehicles()
            .iter()
            .map(|v| (v.pose, VEHICLES[v.blueprint].extent[0], v.obb()))
            .chain(
                w.scripted()
                    .iter()
                    .filter(|a| a.type_id.starts_with("vehicle."))
                    .map(|a| (a.pose, a.extent[0], a.obb())),
            );
        for (pose, hx, obb) in vehicles {
            let (vx, vy) = (pose[0], pose[1]);
            if (vx - e.x).hypot(vy - e.y) > max_distance {
                continue;
            }
            let loc = Location::new(vx, vy, pose[2]);
            let Some(t_wpt) = map.get_waypoint(loc, true, LaneType::ANY) else {
                continue;
            };
            if (use_bbs || t_wpt.is_junction) && corridor.len() >= 2 {
                if corridor
                    .windows(2)
                    .any(|seg| obb.near_segment(seg[0], seg[1], ext[1]))
                {
                    return true;
                }
                continue;
            }
            let same = |a: &Waypoint| a.road_id == t_wpt.road_id && a.lane_id == t_wpt.lane_id;
            if !same(&ego_wpt) && !next_wpt.is_some_and(|n| same(&n)) {
                continue;
            }
            // Rear of the target against the ego's front, ahead within 0..90 degrees.
            let (ts, tc) = pose[3].to_radians().sin_cos();
            let rear = [vx - hx * tc, vy - hx * ts];
            if is_within_distance(rear, front, e.yaw_deg, max_distance, 0.0, 90.0) {
                return true;
            }
        }
        false
    }

    /// The ego's footprint along its plan within `max_distance` (centre line points; the
    /// corridor half width is the ego's half width).
    fn route_corridor(
        &self,
        x: f64,
        y: f64,
        _yaw: f64,
        _half_w: f64,
        max_distance: f64,
    ) -> Vec<[f64; 2]> {
        let mut pts = vec![[x, y]];
        for wp in &self.plan {
            let l = wp.location();
            if (l.x - x).hypot(l.y - y).hypot(0.0) > max_distance {
                break;
            }
            pts.push([l.x, l.y]);
        }
        pts
    }

    fn light_hazard(&mut self, obs: &Observation<'_>, max_distance: f64) -> bool {
        let w = obs.world;
        let lights = &w.signals().lights;
        if let Some(id) = self.last_light {
            match lights.iter().find(|l| l.id == id) {
                Some(l) if l.state == TrafficLightState::Red => return true,
                _ => self.last_light = None,
            }
        }
        let map = w.map();
        let e = obs.ego;
        let ego_loc = Location::new(e.x, e.y, e.z);
        let Some(ego_wpt) = map.get_waypoint(ego_loc, true, LaneType::DRIVING) else {
            return false;
        };
        for l in lights {
            let trig = *self.lights_map.entry(l.id).or_insert_with(|| {
                let c = l.trigger_center;
                map.get_waypoint(Location::new(c[0], c[1], c[2]), true, LaneType::DRIVING)
            });
            let Some(trig) = trig else { continue };
            let tl = trig.location();
            if tl.distance(&ego_loc) > max_distance || trig.road_id != ego_wpt.road_id {
                continue;
            }
            let (a, b) = (ego_wpt.transform.forward(), trig.transform.forward());
            if a.x * b.x + a.y * b.y + a.z * b.z < 0.0 || l.state != TrafficLightState::Red {
                continue;
            }
            if is_within_distance([tl.x, tl.y], [e.x, e.y], e.yaw_deg, max_distance, 0.0, 90.0) {
                self.last_light = Some(l.id);
                return true;
            }
        }
        false
    }
}

/// CARLA's `is_within_distance`: target within `max_distance` of the reference and at an
/// angle from the reference's heading between `lo` and `hi` degrees. CARLA tests
/// `lo < angle`; here the lower bound is inclusive, because our kinematic actors sit
/// exactly on the lane centre, where the angle is exactly 0 (CARLA's physics never is).
fn is_within_distance(
    target: [f64; 2],
    reference: [f64; 2],
    ref_yaw_deg: f64,
    max_distance: f64,
    lo: f64,
    hi: f64,
) -> bool {
    let (dx, dy) = (target[0] - reference[0], target[1] - reference[1]);
    let norm = dx.hypot(dy);
    if norm < 0.001 {
        return true;
    }
    if norm > max_distance {
        return false;
    }
    let (s, c) = ref_yaw_deg.to_radians().sin_cos();
    let angle = ((c * dx + s * dy) / norm)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    lo <= angle && angle < hi
}

impl Agent for Autopilot {
    fn name(&self) -> &str {
        "autopilot"
    }

    fn setup(&mut self, route: &[RoutePoint]) {
        *self = Autopilot::new();
        // The route traced at 2 m, as BasicAgent's planner samples it.
        let mut acc = f64::INFINITY;
        let mut prev: Option<Location> = None;
        for (i, p) in route.iter().enumerate() {
            let l = p.location();
            if let Some(q) = prev {
                acc += l.distance(&q);
            }
            prev = Some(l);
            if acc >= PLAN_SPACING_M || i + 1 == route.len() {
                self.plan.push_back(p.waypoint);
                acc = 0.0;
            }
        }
    }

    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let speed = obs.ego.speed_mps.abs();
        let hazard = self.vehicle_hazard(
            obs,
            BASE_VEHICLE_THRESHOLD_M + DETECTION_SPEED_RATIO * speed,
        ) | self
            .light_hazard(obs, BASE_TLIGHT_THRESHOLD_M + DETECTION_SPEED_RATIO * speed);
        let mut control = self.local_planner(obs);
        if hazard {
            control.throttle = 0.0;
            control.brake = MAX_BRAKE;
            control.hand_brake = false;
        }
        control
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_distance_is_a_forward_cone() {
        assert!(is_within_distance(
            [5.0, 1.0],
            [0.0, 0.0],
            0.0,
            10.0,
            0.0,
            90.0
        ));
        assert!(!is_within_distance(
            [-5.0, 1.0],
            [0.0, 0.0],
            0.0,
            10.0,
            0.0,
            90.0
        ));
        assert!(!is_within_distance(
            [11.0, 0.5],
            [0.0, 0.0],
            0.0,
            10.0,
            0.0,
            90.0
        ));
        assert!(
            is_within_distance([5.0, 0.0], [0.0, 0.0], 0.0, 10.0, 0.0, 90.0),
            "dead ahead"
        );
        // Facing +y (yaw 90): a point at +y is ahead.
        assert!(is_within_distance(
            [0.2, 5.0],
            [0.0, 0.0],
            90.0,
            10.0,
            0.0,
            90.0
        ));
    }

    #[test]
    fn pid_is_clipped_and_integrates() {
        let mut p = Pid::new(1.0, 0.05, 0.0);
        assert_eq!(p.step(30.0), 1.0);
        let mut p = Pid::new(1.0, 0.05, 0.0);
        let a = p.step(0.5);
        let b = p.step(0.5);
        assert!(b > a && (a - 0.5).abs() < 1e-12);
    }
}
