//! Signals in CARLA's frame: traffic lights, stop signs, speed limits, and which lanes
//! they govern (from `<validity>` and orientation, `<signalReference>` included).

use std::collections::HashMap;

use crate::map::Map;
use crate::model::record_at;
use crate::types::{Location, Rotation, Transform, Waypoint};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    TrafficLight,
    Stop,
    Yield,
    SpeedLimit,
    Other,
}

impl SignalKind {
    /// From the OpenDRIVE `type` (the codes CARLA's towns use: 1000001 traffic light,
    /// 206 stop, 205 yield, 274 speed limit).
    pub fn from_type(t: &str) -> SignalKind {
        match t {
            "1000001" => SignalKind::TrafficLight,
            "206" => SignalKind::Stop,
            "205" => SignalKind::Yield,
            "274" => SignalKind::SpeedLimit,
            _ => SignalKind::Other,
        }
    }
}

/// One `<signal>` (or a `<signalReference>` to one) placed on a road, CARLA frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalInfo {
    pub id: String,
    pub kind: SignalKind,
    /// Road the record sits on (for references: the referencing road).
    pub road_id: u32,
    pub s: f64,
    pub t: f64,
    /// Pose of the sign itself: road point at (s, t), yaw = CARLA yaw of the road at s
    /// (+180 for orientation "-").
    pub transform: Transform,
    /// "+", "-" or "none" (applies to lanes driving with / against s / both).
    pub orientation: String,
    /// Speed limit in m/s for `SpeedLimit` signals (value in the file's unit).
    pub speed_limit_mps: Option<f64>,
    /// Lane ids of `road_id` it governs (from validity, else every lane in its direction).
    pub lanes: Vec<i32>,
    /// True for a `<signalReference>` entry.
    pub is_reference: bool,
}

fn speed_mps(value: Option<f64>, unit: &str) -> Option<f64> {
    let v = value.filter(|v| *v > 0.0)?;
    Some(match unit {
        "mph" => v * 0.447_04,
        "m/s" => v,
        _ => v / 3.6, // km/h, OpenDRIVE's default for speed signs
    })
}

/// Lanes a record governs: its `<validity>` ranges (a lone 0..0 range only places the
/// sign and defers to the references), else every lane of the section at s in its
/// orientation ("+" lanes driving along s, i.e. right lanes; "-" left lanes).
fn governed_lanes(
    map: &Map,
    road_index: usize,
    s: f64,
    orientation: &str,
    validity: &[crate::model::Validity],
) -> Vec<i32> {
    let road = &map.odr.roads[road_index];
    let si = record_at(&road.sections, s, |x| x.s).unwrap_or(0);
    let ids = road.sections[si]
        .lanes
        .iter()
        .map(|l| l.id)
        .filter(|&id| id != 0);
    let real: Vec<_> = validity.iter().filter(|v| **v != (0, 0)).collect();
    if !validity.is_empty() {
        return ids
            .filter(|&id| real.iter().any(|&&(a, b)| a.min(b) <= id && id <= a.max(b)))
            .collect();
    }
    ids.filter(|&id| match orientation {
        "+" => id < 0,
        "-" => id > 0,
        _ => true,
    })
    .collect()
}

/// Collects every signal and signal reference of the map, CARLA frame.
pub(crate) fn collect(map: &Map) -> Vec<SignalInfo> {
    let mut by_id: HashMap<&str, (&crate::model::Signal, usize)> = HashMap::new();
    for (ri, r) in map.odr.roads.iter().enumerate() {
        for s in &r.signals {
            by_id.insert(s.id.as_str(), (s, ri));
        }
    }
    let mut out = Vec::new();
    for (ri, r) in map.odr.roads.iter().enumerate() {
        for s in &r.signals {
            out.push(SignalInfo {
                id: s.id.clone(),
                kind: SignalKind::from_type(&s.kind),
                road_id: r.id,
                s: s.s,
                t: s.t,
                transform: pose(r, s.s, s.t, s.z_offset, s.h_offset),
                orientation: s.orientation.clone(),
                speed_limit_mps: speed_mps(s.value, &s.unit)
                    .filter(|_| SignalKind::from_type(&s.kind) == SignalKind::SpeedLimit),
                lanes: governed_lanes(map, ri, s.s, &s.orientation, &s.validity),
                is_reference: false,
            });
        }
        for sr in &r.signal_references {
            // A reference to a signal that is not in the file keeps kind Other.
            let target = by_id.get(sr.id.as_str()).map(|(s, _)| *s);
            let kind = target
                .map(|s| SignalKind::from_type(&s.kind))
                .unwrap_or(SignalKind::Other);
            out.push(SignalInfo {
                id: sr.id.clone(),
                kind,
                road_id: r.id,
                s: sr.s,
                t: sr.t,
                transform: pose(r, sr.s, sr.t, 0.0, 0.0),
                orientation: sr.orientation.clone(),
                speed_limit_mps: target
                    .and_then(|s| speed_mps(s.value, &s.unit))
                    .filter(|_| kind == SignalKind::SpeedLimit),
                lanes: governed_lanes(map, ri, sr.s, &sr.orientation, &sr.validity),
                is_reference: true,
            });
        }
    }
    out
}

/// Road point at (s, t) from the reference line (OpenDRIVE signal convention), CARLA frame.
fn pose(road: &crate::model::Road, s: f64, t: f64, z_offset: f64, h_offset: f64) -> Transform {
    let s = s.clamp(0.0, road.length);
    let gi = record_at(&road.plan_view, s, |g| g.s).unwrap_or(0);
    let g = &road.plan_view[gi];
    let p = g.eval(s - g.s);
    let z = record_at(&road.elevation, s, |c| c.s0)
        .map(|i| road.elevation[i].eval(s))
        .unwrap_or(0.0);
    let (sh, ch) = p.hdg.sin_cos();
    Transform {
        location: Location::new(p.x - t * sh, -(p.y + t * ch), z + z_offset),
        rotation: Rotation {
            pitch: 0.0,
            yaw: -(p.hdg + h_offset).to_degrees(),
            roll: 0.0,
        },
    }
}

impl Map {
    /// Traffic lights, stop and yield signs that govern the waypoint's lane on its road
    /// (records on the same road whose governed lanes include it), nearest ahead first;
    /// for each, the s distance ahead along the driving direction (negative: behind).
    pub fn signals_for_lane(&self, wp: &Waypoint) -> Vec<(&SignalInfo, f64)> {
        let mut v: Vec<(&SignalInfo, f64)> = self
            .signals
            .iter()
            .filter(|s| {
                s.road_id == wp.road_id
                    && matches!(
                        s.kind,
                        SignalKind::TrafficLight | SignalKind::Stop | SignalKind::Yield
                    )
                    && s.lanes.contains(&wp.lane_id)
            })
            .map(|s| {
                let ahead = if wp.lane_id < 0 {
                    s.s - wp.s
                } else {
                    wp.s - s.s
                };
                (s, ahead)
            })
            .collect();
        v.sort_by(|a, b| {
            (a.1 < 0.0)
                .cmp(&(b.1 < 0.0))
                .then(a.1.abs().total_cmp(&b.1.abs()))
        });
        v
    }

    /// Stop line of a signal record: one waypoint per governed lane at the record's s.
    pub fn stop_waypoints(&self, sig: &SignalInfo) -> Vec<Waypoint> {
        sig.lanes
            .iter()
            .filter_map(|&id| self.waypoint_xodr(sig.road_id, id, self.s_on_road(sig)))
            .collect()
    }

    /// The record's s, moved just inside the road (references often sit at s = length).
    fn s_on_road(&self, sig: &SignalInfo) -> f64 {
        let len = self.road(sig.road_id).map(|r| r.length).unwrap_or(0.0);
        sig.s.min(len - 1e-3).max(0.0)
    }

    /// Trigger area of a signal on one governed lane: the lane polygon (CARLA frame, closed
    /// ring, counter-clockwise not guaranteed) from `length` m before the stop line to it,
    /// in the lane's driving direction.
    pub fn trigger_area(&self, sig: &SignalInfo, lane_id: i32, length: f64) -> Vec<Location> {
        let s = self.s_on_road(sig);
        let Some(stop) = self.waypoint_xodr(sig.road_id, lane_id, s) else {
            return Vec::new();
        };
        let li = &self.lanes[stop.lane_index as usize];
        let back = if lane_id < 0 { -length } else { length };
        let (a, b) = (s.min(s + back).max(li.s0), s.max(s + back).min(li.s1));
        let (inner, outer) = self.lane_borders_between(stop.lane_index, a, b, 1.0);
        inner.into_iter().chain(outer.into_iter().rev()).collect()
    }
}
