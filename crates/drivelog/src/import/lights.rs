//! Recorded traffic-light actors matched to the map's traffic-light signals by position, so
//! each imported light carries the stop lines of the lanes it governs.

use super::keyframe::KeyLight;
use priboot_criteria::signals::{signals_from_map, SignalActor};
use priboot_map::Map;
use priboot_snapshot::{Pose, TrafficLightSnapshot, Vec3};
use std::collections::HashMap;

/// A recorded light is the map signal whose pole is nearest, if within this (2-D, metres).
/// CARLA's light actors stand at their OpenDRIVE signal's pole give or take a few metres;
/// poles of one junction are over 10 m apart.
pub const MATCH_RADIUS_M: f64 = 8.0;

/// One map traffic light: pole and stop lines.
#[derive(Debug, Clone)]
pub struct MapLight {
    pub signal_id: String,
    pub pole: Vec3,
    pub stop_lines: Vec<[Vec3; 2]>,
}

/// The stop line of a light's trigger volume: its edge on the junction side, across the
/// lanes it governs (the volume's x axis runs across the lanes; −y points down the lane).
fn stop_line(a: &SignalActor) -> [Vec3; 2] {
    let t = &a.transform;
    let pose = Pose::flat(t.location.x, t.location.y, t.rotation.yaw);
    let (c, e) = (a.trigger.location, a.trigger.extent);
    let z = a.trigger_centre().z - e.z;
    let (x0, y0) = pose.to_world_2d(c.x - e.x, c.y - e.y);
    let (x1, y1) = pose.to_world_2d(c.x + e.x, c.y - e.y);
    [Vec3::new(x0, y0, z), Vec3::new(x1, y1, z)]
}

/// Matches recorded light actors to map lights, remembering each answer.
pub struct LightMatcher {
    lights: Vec<MapLight>,
    matched: HashMap<u64, Option<(usize, f64)>>,
}

impl LightMatcher {
    pub fn new(map: &Map) -> LightMatcher {
        let lights = signals_from_map(map)
            .traffic_lights
            .iter()
            .map(|a| MapLight {
                signal_id: a.xodr_id.clone(),
                pole: Vec3::from(a.transform.location),
                stop_lines: vec![stop_line(a)],
            })
            .collect();
        LightMatcher {
            lights,
            matched: HashMap::new(),
        }
    }

    pub fn map_lights(&self) -> &[MapLight] {
        &self.lights
    }

    /// The map light of a recorded light actor and the pole distance, if one is near.
    pub fn lookup(&mut self, light: &KeyLight) -> Option<(&MapLight, f64)> {
        let lights = &self.lights;
        let m = *self.matched.entry(light.id).or_insert_with(|| {
            lights
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    (
                        i,
                        (l.pole.x - light.location.x).hypot(l.pole.y - light.location.y),
                    )
                })
                .filter(|(_, d)| *d <= MATCH_RADIUS_M)
                .min_by(|a, b| a.1.total_cmp(&b.1))
        });
        m.map(|(i, d)| (&self.lights[i], d))
    }

    /// Recorded lights seen so far, how many matched a map light, and the largest pole
    /// distance of a match (metres).
    pub fn stats(&self) -> (usize, usize, f64) {
        let n = self.matched.len();
        let matched = self.matched.values().flatten();
        let max = matched.clone().map(|m| m.1).fold(0.0, f64::max);
        (n, matched.count(), max)
    }

    /// The snapshot of a recorded light: its recorded pole and state, the map's stop lines.
    pub fn snapshot(&mut self, light: &KeyLight) -> TrafficLightSnapshot {
        let stop_lines = self
            .lookup(light)
            .map(|(m, _)| m.stop_lines.clone())
            .unwrap_or_default();
        TrafficLightSnapshot {
            id: light.id,
            pole: light.location,
            state: light.state,
            stop_lines,
        }
    }
}
