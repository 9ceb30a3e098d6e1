//! Traffic-light groups (one per signalised junction, CARLA-like cycle) and stop signs.
//!
//! The light and stop-sign actors are the referee's (`priboot_criteria::signals::
//! signals_from_map`: same ids, same trigger volumes), so what the world shows and what the
//! criteria judge agree. Each actor governs the approach lanes whose junction entry lies in
//! its trigger volume; the lights of one junction form a group that gives one approach at a
//! time 10 s of green and 3 s of yellow, the others red.

use crate::lanes::LaneGraph;
use priboot_criteria::signals::{signals_from_map, SignalActor};
use priboot_map::{LaneType, Map};
pub use priboot_snapshot::TrafficLightState;
use std::collections::BTreeMap;

/// Green time of each light in a group, seconds (CARLA's default).
pub const GREEN_S: f64 = 10.0;
/// Yellow time, seconds (CARLA's default).
pub const YELLOW_S: f64 = 3.0;

/// One traffic light: the approach lanes it stops and the junction lanes it releases.
#[derive(Clone, Debug)]
pub struct TrafficLight {
    pub id: u64,
    pub junction_id: i32,
    /// Road of the approach.
    pub road_id: u32,
    /// The light's pole (beside the rightmost approach lane, at the stop line).
    pub pole: [f64; 3],
    pub state: TrafficLightState,
    /// Approach lane paths whose end is this light's stop line.
    pub approach_paths: Vec<u32>,
    /// Junction lane paths entered from those approaches.
    pub junction_paths: Vec<u32>,
    /// Stop-line segments, one per approach lane (across the lane end, full lane width).
    pub stop_lines: Vec<[[f64; 3]; 2]>,
    /// Approach lane ends (x, y, z, yaw_deg), per lane: where vehicles stop.
    pub stop_points: Vec<[f64; 4]>,
    /// World centre of the trigger volume (what BasicAgent projects to a waypoint).
    pub trigger_center: [f64; 3],
}

/// A stop sign on one approach.
#[derive(Clone, Debug)]
pub struct StopSign {
    pub id: u64,
    pub junction_id: i32,
    pub road_id: u32,
    pub approach_paths: Vec<u32>,
    /// Trigger volume: centre (x, y, z), half sizes (x, y, z), yaw in degrees. It covers the
    /// last metres of the approach lanes.
    pub trigger_center: [f64; 3],
    pub trigger_extent: [f64; 3],
    pub trigger_yaw_deg: f64,
}

/// All lights of one junction, cycling one approach at a time.
#[derive(Clone, Debug)]
pub struct LightGroup {
    pub junction_id: i32,
    /// Indices into `Signals::lights`.
    pub lights: Vec<usize>,
    /// Cycle slot of each of `lights` (lights of one approach share a slot).
    pub slot_of: Vec<usize>,
    pub slots: usize,
    /// Time offset of the cycle, seconds (seeded, so junctions are not in phase).
    pub offset_s: f64,
}

#[derive(Clone, Debug, Default)]
pub struct Signals {
    pub lights: Vec<TrafficLight>,
    pub groups: Vec<LightGroup>,
    pub stops: Vec<StopSign>,
    /// Per lane path: the light that governs entering the junction from it, if any.
    pub light_of_approach: Vec<Option<u32>>,
    /// Per lane path: the stop sign at its end, if any.
    pub stop_of_approach: Vec<Option<u32>>,
    /// Lights frozen by a scenario (scenario_runner's `TrafficLightFreezer`), by light index.
    frozen: BTreeMap<usize, TrafficLightState>,
}

impl Signals {
    /// Builds lights and stop signs from the referee's signal actors. `phase` (0..1 per
    /// group, from the world's seed) staggers the group cycles.
    pub fn build(map: &Map, graph: &LaneGraph, mut phase: impl FnMut() -> f64) -> Signals {
        let n = graph.paths.len();
        let actors = signals_from_map(map);
        // Approach paths: non-junction driving lanes that lead into a junction.
        let approaches: Vec<u32> = (0..n as u32)
            .filter(|&p| {
                let path = &graph.paths[p as usize];
                path.lane_type == LaneType::DRIVING
                    && !path.is_junction()
                    && path
                        .next
                        .iter()
                        .any(|&q| graph.paths[q as usize].is_junction())
            })
            .collect();
        let inside = |a: &SignalActor, p: u32, margin_x: f64, margin_y: f64| -> bool {
            let e = end_point(graph, p);
            let c = a.trigger_centre();
            let (s, co) = a.transform.rotation.yaw.to_radians().sin_cos();
            let (dx, dy) = (e[0] - c.x, e[1] - c.y);
            let (lx, ly) = (co * dx + s * dy, -s * dx + co * dy);
            lx.abs() <= a.trigger.extent.x + margin_x && ly.abs() <= a.trigger.extent.y + margin_y
        };
        let mut s = Signals {
            light_of_approach: vec![None; n],
            stop_of_approach: vec![None; n],
            ..Signals::default()
        };
        for a in &actors.traffic_lights {
            let paths: Vec<u32> = approaches
                .iter()
                .copied()
                .filter(|&p| s.light_of_approach[p as usize].is_none() && inside(a, p, 0.3, 1.5))
                .collect();
            if paths.is_empty() {
                continue;
            }
            let j = first_junction(graph, paths[0]);
            let junction_paths = paths
                .iter()
                .flat_map(|&p| graph.paths[p as usize].next.iter().copied())
                .filter(|&q| graph.paths[q as usize].junction_id == j)
                .collect();
            let ends: Vec<[f64; 4]> = paths.iter().map(|&p| end_point(graph, p)).collect();
            let idx = s.lights.len() as u32;
            for &p in &paths {
                s.light_of_approach[p as usize] = Some(idx);
            }
            let c = a.trigger_centre();
            let l = a.transform.location;
            s.lights.push(TrafficLight {
                id: a.id,
                junction_id: j,
                road_id: graph.paths[paths[0] as usize].road_id,
                pole: [l.x, l.y, l.z],
                state: TrafficLightState::Red,
                stop_lines: paths
                    .iter()
                    .zip(&ends)
                    .map(|(&p, e)| across(e, graph.paths[p as usize].width))
                    .collect(),
                approach_paths: paths,
                junction_paths,
                stop_points: ends,
                trigger_center: [c.x, c.y, c.z],
            });
        }
        for a in &actors.stop_signs {
            let paths: Vec<u32> = approaches
                .iter()
                .copied()
                .filter(|&p| s.stop_of_approach[p as usize].is_none() && inside(a, p, 1.0, 1.0))
                .collect();
            if paths.is_empty() {
                continue;
            }
            let idx = s.stops.len() as u32;
            for &p in &paths {
                s.stop_of_approach[p as usize] = Some(idx);
            }
            let c = a.trigger_centre();
            let e = a.trigger.extent;
            s.stops.push(StopSign {
                id: a.id,
                junction_id: first_junction(graph, paths[0]),
                road_id: graph.paths[paths[0] as usize].road_id,
                approach_paths: paths,
                trigger_center: [c.x, c.y, c.z],
                trigger_extent: [e.x, e.y, e.z],
                trigger_yaw_deg: a.transform.rotation.yaw,
            });
        }
        // Group per junction; lights on the same approach road and direction share a slot.
        let mut by_junction: BTreeMap<i32, Vec<usize>> = BTreeMap::new();
        for (i, l) in s.lights.iter().enumerate() {
            by_junction.entry(l.junction_id).or_default().push(i);
        }
        for (j, lights) in by_junction {
            let mut keys: Vec<(u32, bool)> = Vec::new();
            let mut slot_of = Vec::new();
            for &li in &lights {
                let p = s.lights[li].approach_paths[0];
                let key = (
                    graph.paths[p as usize].road_id,
                    graph.paths[p as usize].lane_id < 0,
                );
                let k = keys.iter().position(|&x| x == key).unwrap_or_else(|| {
                    keys.push(key);
                    keys.len() - 1
                });
                slot_of.push(k);
            }
            let cycle = keys.len() as f64 * (GREEN_S + YELLOW_S);
            s.groups.push(LightGroup {
                junction_id: j,
                lights,
                slot_of,
                slots: keys.len(),
                offset_s: phase() * cycle,
            });
        }
        s.update(0.0);
        s
    }

    /// Sets every light's state at simulation time `t_s`: in each group one light is green
    /// (10 s) then yellow (3 s), all the others red.
    pub fn update(&mut self, t_s: f64) {
        for g in &self.groups {
            let slot = GREEN_S + YELLOW_S;
            let cycle = slot * g.slots as f64;
            let t = (t_s + g.offset_s).rem_euclid(cycle);
            let active = ((t / slot).floor() as usize).min(g.slots - 1);
            let within = t - active as f64 * slot;
            for (k, &li) in g.lights.iter().enumerate() {
                self.lights[li].state = if g.slot_of[k] != active {
                    TrafficLightState::Red
                } else if within < GREEN_S {
                    TrafficLightState::Green
                } else {
                    TrafficLightState::Yellow
                };
            }
        }
        for (&li, &state) in &self.frozen {
            self.lights[li].state = state;
        }
    }

    /// Freezes light `index` (into `lights`) in `state` until [`Self::unfreeze`]; the state
    /// applies from now on (not only from the next update).
    pub fn freeze(&mut self, index: usize, state: TrafficLightState) {
        if index < self.lights.len() {
            self.frozen.insert(index, state);
            self.lights[index].state = state;
        }
    }

    /// Gives light `index` back to its group's cycle (from the next update).
    pub fn unfreeze(&mut self, index: usize) {
        self.frozen.remove(&index);
    }

    /// The lights of junction `junction_id`, as indices into `lights`.
    pub fn lights_of_junction(&self, junction_id: i32) -> Vec<usize> {
        (0..self.lights.len())
            .filter(|&i| self.lights[i].junction_id == junction_id)
            .collect()
    }

    /// Light states by id, as the referee reads them.
    pub fn light_states(&self) -> impl Iterator<Item = (u64, TrafficLightState)> + '_ {
        self.lights.iter().map(|l| (l.id, l.state))
    }
}

fn first_junction(graph: &LaneGraph, p: u32) -> i32 {
    graph.paths[p as usize]
        .next
        .iter()
        .map(|&q| graph.paths[q as usize].junction_id)
        .find(|&j| j >= 0)
        .unwrap_or(-1)
}

fn end_point(graph: &LaneGraph, p: u32) -> [f64; 4] {
    let path = &graph.paths[p as usize];
    let (pt, yaw, _) = path.pose_at(path.length, usize::MAX);
    [pt[0], pt[1], pt[2], yaw]
}

/// A segment across the lane at `e`, `width` long.
fn across(e: &[f64; 4], width: f64) -> [[f64; 3]; 2] {
    let (s, c) = e[3].to_radians().sin_cos();
    // Right of travel in CARLA's frame: (-sin, cos).
    let h = 0.5 * width;
    [
        [e[0] + s * h, e[1] - c * h, e[2]],
        [e[0] - s * h, e[1] + c * h, e[2]],
    ]
}
