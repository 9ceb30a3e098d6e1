//! Traffic lights and stop signs as the criteria see them: an actor pose plus a trigger
//! volume, exactly the two things scenario_runner reads from a CARLA actor.
//!
//! The Leaderboard's towns get their trigger volumes from hand-placed Unreal actors, which
//! no OpenDRIVE file contains. [`signals_from_map`] therefore builds them from the map's
//! signals in the way those towns are laid out: one box per signal, across the lanes that
//! enter the junction it guards, just before the junction entry.

use crate::geom::{inverse_transform_point, transform_point};
use priboot_map::model::record_at;
use priboot_map::{LaneType, Location, Map, Rotation, Transform, Waypoint};
use std::collections::{BTreeMap, HashSet};

/// A trigger volume: centre in the actor's local frame, and half sizes (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriggerVolume {
    pub location: Location,
    pub extent: Location,
}

/// A traffic light or stop sign actor.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalActor {
    /// Actor id: used in messages (`Agent ran a red light <id>`) and in tick states.
    pub id: u64,
    /// The OpenDRIVE signal id it was built from (empty when hand-made).
    pub xodr_id: String,
    /// Actor pose (the pole), CARLA frame.
    pub transform: Transform,
    pub trigger: TriggerVolume,
}

impl SignalActor {
    /// World location of the trigger volume's centre (`transform.transform(trigger.location)`).
    pub fn trigger_centre(&self) -> Location {
        transform_point(&self.transform, &self.trigger.location)
    }
}

pub type TrafficLightSpec = SignalActor;
pub type StopSignSpec = SignalActor;

/// Result of [`signals_from_map`].
#[derive(Debug, Clone, Default)]
pub struct MapSignals {
    pub traffic_lights: Vec<TrafficLightSpec>,
    pub stop_signs: Vec<StopSignSpec>,
    /// Signals that got no volume, with the reason (no governed driving lane found, ...).
    pub skipped: Vec<String>,
    /// Signals whose governed lanes come from more than one approach: only the approach
    /// with the most lanes got the volume (a CARLA actor has a single trigger volume).
    pub multi_approach: Vec<String>,
}

const TRAFFIC_LIGHT: &str = "1000001";
const STOP: &str = "206";
/// Box centre distance before the junction entry, metres.
const LIGHT_BACK_M: f64 = 1.0;
const STOP_BACK_M: f64 = 1.5;
/// Half length of a traffic light's box along the lane, and every box's half height.
const LIGHT_HALF_DEPTH_M: f64 = 1.0;
const HALF_HEIGHT_M: f64 = 1.0;
/// Smallest half size of a stop box (its test is axis-aligned, so it is made square).
const STOP_MIN_HALF_M: f64 = 1.5;
/// Walking limit when looking for the junction ahead of a signal on an open road.
const MAX_ADVANCE_STEPS: usize = 400;

/// Builds the traffic-light and stop-sign actors of a map from its OpenDRIVE signals and
/// signal references. Ids are the numeric OpenDRIVE ids (non-numeric ones get
/// 1_000_000 + their position).
pub fn signals_from_map(map: &Map) -> MapSignals {
    let odr = map.opendrive();
    // Every (road, lane, s) a signal id governs, from its own validity and its references.
    let mut governed: BTreeMap<String, Vec<(u32, i32, f64)>> = BTreeMap::new();
    let mut records = Vec::new();
    for road in &odr.roads {
        for sig in &road.signals {
            if sig.kind == TRAFFIC_LIGHT || sig.kind == STOP {
                records.push((road, sig));
                govern(&mut governed, &sig.id, road.id, &sig.validity, sig.s);
            }
        }
        for r in &road.signal_references {
            govern(&mut governed, &r.id, road.id, &r.validity, r.s);
        }
    }
    let mut out = MapSignals::default();
    for (pos, (road, sig)) in records.iter().enumerate() {
        let is_light = sig.kind == TRAFFIC_LIGHT;
        let id = sig.id.parse::<u64>().unwrap_or(1_000_000 + pos as u64);
        let entries =
            junction_entries(map, governed.get(&sig.id).map(Vec::as_slice).unwrap_or(&[]));
        if entries.is_empty() {
            out.skipped.push(format!(
                "signal {} (road {}): no governed driving lane",
                sig.id, road.id
            ));
            continue;
        }
        // Group by approach (road and driving direction); keep the biggest.
        let mut groups: BTreeMap<(u32, bool), Vec<Waypoint>> = BTreeMap::new();
        for e in entries {
            groups
                .entry((e.road_id, e.lane_id < 0))
                .or_default()
                .push(e);
        }
        if groups.len() > 1 {
            out.multi_approach.push(sig.id.clone());
        }
        let lanes = groups
            .into_values()
            .max_by_key(|g| g.len())
            .unwrap_or_default();
        let back = if is_light { LIGHT_BACK_M } else { STOP_BACK_M };
        let mut centre = Location::default();
        let mut width = 0.0;
        for wp in &lanes {
            let f = wp.transform.forward();
            let l = wp.location();
            centre.x += l.x - back * f.x;
            centre.y += l.y - back * f.y;
            centre.z += l.z;
            width += wp.lane_width;
        }
        let n = lanes.len() as f64;
        // At lane height: scenario_runner measures 3-D distances to this centre.
        centre = Location::new(centre.x / n, centre.y / n, centre.z / n);
        let lane_yaw = lanes[0].transform.rotation.yaw;
        // The map's own pose of the record when it has one (z and lane offsets included).
        let pole_loc = map
            .signals()
            .iter()
            .find(|i| !i.is_reference && i.id == sig.id && i.road_id == road.id)
            .map(|i| i.transform.location)
            .unwrap_or_else(|| pole_location(road, sig.s, sig.t, centre.z));
        let pole = Transform {
            location: pole_loc,
            // As CARLA spawns signal actors: x axis across the lanes it faces.
            rotation: Rotation {
                pitch: 0.0,
                yaw: lane_yaw + 90.0,
                roll: 0.0,
            },
        };
        let extent = if is_light {
            Location::new(width / 2.0, LIGHT_HALF_DEPTH_M, HALF_HEIGHT_M)
        } else {
            let m = (width / 2.0).max(STOP_MIN_HALF_M);
            Location::new(m, m, HALF_HEIGHT_M)
        };
        let actor = SignalActor {
            id,
            xodr_id: sig.id.clone(),
            transform: pole,
            trigger: TriggerVolume {
                location: inverse_transform_point(&pole, &centre),
                extent,
            },
        };
        if is_light {
            out.traffic_lights.push(actor);
        } else {
            out.stop_signs.push(actor);
        }
    }
    out
}

/// Records every lane of `validity` (from–to lane id ranges, lane 0 skipped) on `road` at
/// `s` as governed by signal `id`.
fn govern(
    governed: &mut BTreeMap<String, Vec<(u32, i32, f64)>>,
    id: &str,
    road: u32,
    validity: &[(i32, i32)],
    s: f64,
) {
    for &(a, b) in validity {
        for lane in a.min(b)..=a.max(b) {
            if lane != 0 {
                governed
                    .entry(id.to_string())
                    .or_default()
                    .push((road, lane, s));
            }
        }
    }
}

/// For each governed lane position, the driving-lane waypoint just before the junction it
/// leads into (deduplicated by road and lane).
fn junction_entries(map: &Map, governed: &[(u32, i32, f64)]) -> Vec<Waypoint> {
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for &(road_id, lane_id, s) in governed {
        let Some(road) = map.road(road_id) else {
            continue;
        };
        let s = s.clamp(0.0, (road.length - 1e-3).max(0.0));
        let Some(wp) = map.waypoint_xodr(road_id, lane_id, s) else {
            continue;
        };
        let candidates = if wp.is_junction {
            map.predecessors(&wp)
        } else {
            vec![advance_to_junction(map, wp)]
        };
        for c in candidates {
            if c.is_junction || c.lane_type != LaneType::DRIVING {
                continue;
            }
            if seen.insert((c.road_id, c.lane_id)) {
                out.push(c);
            }
        }
    }
    out
}

/// Steps 0.5 m along the lane to the last waypoint before a junction (as scenario_runner
/// places a light's stop waypoints).
fn advance_to_junction(map: &Map, mut wp: Waypoint) -> Waypoint {
    for _ in 0..MAX_ADVANCE_STEPS {
        match map.next(&wp, 0.5).into_iter().next() {
            Some(n) if !n.is_junction => wp = n,
            _ => break,
        }
    }
    wp
}

/// The sign's pole: road reference point at (s, t), CARLA frame (lane offset ignored).
fn pole_location(road: &priboot_map::model::Road, s: f64, t: f64, z: f64) -> Location {
    let Some(gi) = record_at(&road.plan_view, s, |g| g.s) else {
        return Location::new(0.0, 0.0, z);
    };
    let g = &road.plan_view[gi];
    let p = g.eval(s - g.s);
    let (sh, ch) = p.hdg.sin_cos();
    Location::new(p.x - t * sh, -(p.y + t * ch), z)
}
