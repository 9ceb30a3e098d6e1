//! What limits the ego's speed along its path: leaders in the path corridor (car
//! following), actors predicted to enter the corridor ahead (junction yielding, crossing
//! pedestrians, merging traffic), each as a stop constraint with a gap and a lead speed.

use super::offset::Offset;
use super::path::LocalPath;
use super::predict::{predict, Track, MOVING_MPS};
use priboot_sim::signals::Signals;
use priboot_sim::LaneGraph;
use priboot_snapshot::ActorClass;

/// Comfortable deceleration for planned stops, m/s^2.
pub const COMFORT_DECEL: f64 = 2.5;
/// Acceleration assumed when the ego estimates when it reaches a point, m/s^2.
const GO_ACCEL: f64 = 1.5;
/// Prediction step, seconds.
const PRED_DT: f64 = 0.25;

/// Why the ego has to slow down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Why {
    Leader(u64),
    Yield(u64),
    RedLight(u64),
    StopSign(u64),
    EndOfRoute,
}

/// Keep `gap` metres (ego front to the obstacle) at least `s0`, the obstacle moving at
/// `v_lead` along the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    pub gap: f64,
    pub v_lead: f64,
    pub s0: f64,
    /// Time headway behind moving leaders, seconds.
    pub headway_s: f64,
    pub why: Why,
}

impl Stop {
    /// The highest speed from which the ego can still keep the gap braking comfortably.
    pub fn allowed_speed(&self) -> f64 {
        let free = self.gap - self.s0 - self.headway_s * self.v_lead;
        if free <= 0.0 {
            return if self.gap > self.s0 {
                self.v_lead * 0.8
            } else {
                0.0
            };
        }
        (self.v_lead * self.v_lead + 2.0 * COMFORT_DECEL * free).sqrt()
    }
    /// Deceleration needed to reach the lead speed before the gap is used up (<= 0).
    pub fn required_accel(&self, v: f64) -> f64 {
        if v <= self.v_lead {
            return 0.0;
        }
        let room = (self.gap - 0.5 * self.s0).max(0.1);
        -(v * v - self.v_lead * self.v_lead) / (2.0 * room)
    }
}

/// An actor box seen from the path: centre station and lateral offset, half extents
/// along and across the path.
#[derive(Clone, Copy, Debug)]
pub struct OnPath {
    pub s: f64,
    pub l: f64,
    pub half_lon: f64,
    pub half_lat: f64,
    pub path_yaw: f64,
}

/// Projects a box (centre, heading in radians, half sizes) onto the path; `None` far away
/// from it.
pub fn on_path(path: &LocalPath, x: f64, y: f64, yaw: f64, hx: f64, hy: f64) -> Option<OnPath> {
    let p = path.project(x, y)?;
    if p.l.abs() > 15.0 || p.s < -60.0 || p.s > path.length() + 5.0 {
        return None;
    }
    let rel = yaw - p.yaw;
    let (s, c) = rel.sin_cos();
    Some(OnPath {
        s: p.s,
        l: p.l,
        half_lon: (hx * c).abs() + (hy * s).abs(),
        half_lat: (hx * s).abs() + (hy * c).abs(),
        path_yaw: p.yaw,
    })
}

/// The ego on its path.
#[derive(Clone, Copy, Debug)]
pub struct EgoOnPath {
    /// Station of the ego centre.
    pub s: f64,
    /// Lateral offset of the ego centre from the (unshifted) path.
    pub l: f64,
    pub v: f64,
    pub half_length: f64,
    pub half_width: f64,
    /// The speed the ego would drive without obstacles, m/s.
    pub v_go: f64,
}

impl EgoOnPath {
    pub fn front(&self) -> f64 {
        self.s + self.half_length
    }
}

/// Lateral clearance (metres) of a box from the ego corridor at its station; negative
/// when they overlap.
pub fn clearance(b: &OnPath, ego: &EgoOnPath, offset: &Offset) -> f64 {
    (b.l - offset.at(b.s)).abs() - b.half_lat - ego.half_width
}

/// Lateral margin kept from actors of `class`, metres.
pub fn margin(class: ActorClass) -> f64 {
    match class {
        ActorClass::Pedestrian | ActorClass::Bicycle => 0.7,
        _ => 0.35,
    }
}

/// Time (s) to travel `d` metres from speed `v`, accelerating at `GO_ACCEL` up to `v_max`.
pub fn travel_time(d: f64, v: f64, v_max: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let v_max = v_max.max(v).max(0.5);
    let t1 = (v_max - v) / GO_ACCEL;
    let d1 = v * t1 + 0.5 * GO_ACCEL * t1 * t1;
    if d <= d1 {
        (-v + (v * v + 2.0 * GO_ACCEL * d).sqrt()) / GO_ACCEL
    } else {
        t1 + (d - d1) / v_max
    }
}

/// The stop constraints that the actors put on the ego, and the nearest leader.
#[derive(Clone, Debug, Default)]
pub struct ActorHazards {
    pub stops: Vec<Stop>,
    /// Nearest actor in the corridor ahead: (track index, gap from the ego front).
    pub leader: Option<(usize, f64)>,
}

/// Scans every track against the corridor of `path` shifted by `offset`.
pub fn scan(
    path: &LocalPath,
    ego: &EgoOnPath,
    offset: &Offset,
    tracks: &[Track],
    graph: &LaneGraph,
    signals: &Signals,
    skip: &dyn Fn(&Track) -> bool,
) -> ActorHazards {
    let mut out = ActorHazards::default();
    let horizon = (ego.v * 4.0 + 25.0).max(40.0);
    let ego_on_path = (ego.l - offset.at(ego.s)).abs() < 1.0;
    let p0 = path.pose_at(ego.s, 0.0).0;
    for (i, tr) in tracks.iter().enumerate() {
        if skip(tr) || (tr.x - p0[0]).hypot(tr.y - p0[1]) > horizon + 40.0 {
            continue;
        }
        let m = margin(tr.class);
        let Some(b) = on_path(path, tr.x, tr.y, tr.yaw, tr.hx, tr.hy) else {
            continue;
        };
        let in_now = clearance(&b, ego, offset) < m;
        let gap = b.s - b.half_lon - ego.front();
        if in_now {
            if gap > -0.5 && gap < horizon {
                let (s, c) = b.path_yaw.sin_cos();
                let v_lead = (tr.vx * c + tr.vy * s).max(0.0);
                let (s0, headway_s) = match tr.class {
                    ActorClass::Pedestrian => (4.0, 0.0),
                    _ if tr.is_static_prop() => (4.0, 0.0),
                    _ => (3.0, 1.0),
                };
                out.stops.push(Stop {
                    gap,
                    v_lead,
                    s0,
                    headway_s,
                    why: Why::Leader(tr.id),
                });
                if out.leader.is_none_or(|(_, g)| gap < g) {
                    out.leader = Some((i, gap));
                }
                continue;
            }
            // A follower in our own lane is its own business, unless the ego is off its
            // path (leaving a parking spot, returning from a pass) and has to merge.
            if b.s < ego.s && ego_on_path {
                continue;
            }
            if gap >= horizon {
                continue;
            }
        }
        if tr.speed() < MOVING_MPS {
            continue;
        }
        let walker = tr.class == ActorClass::Pedestrian;
        let (t_h, buffer) = if walker { (3.0, 1.5) } else { (4.0, 1.0) };
        for branch in predict(tr, graph, signals, t_h, PRED_DT) {
            let mut entry: Option<(f64, f64, f64)> = None; // (t_in, s_near, s_far)
            let mut t_out = f64::INFINITY;
            for smp in &branch {
                let Some(bp) = on_path(path, smp.x, smp.y, smp.yaw, tr.hx, tr.hy) else {
                    if entry.is_some() {
                        t_out = smp.t;
                        break;
                    }
                    continue;
                };
                let inside = clearance(&bp, ego, offset) < m
                    && bp.s + bp.half_lon > ego.front() - 0.5
                    && bp.s - bp.half_lon < ego.front() + horizon;
                match (&mut entry, inside) {
                    (None, true) => {
                        entry = Some((
                            smp.t,
                            bp.s - bp.half_lon - ego.front(),
                            bp.s + bp.half_lon - ego.front(),
                        ))
                    }
                    (Some(e), true) => {
                        e.1 = e.1.min(bp.s - bp.half_lon - ego.front());
                        e.2 = e.2.max(bp.s + bp.half_lon - ego.front());
                    }
                    (Some(_), false) => {
                        t_out = smp.t;
                        break;
                    }
                    (None, false) => {}
                }
            }
            let Some((t_in, s_near, s_far)) = entry else {
                continue;
            };
            let s_near = s_near.max(0.0);
            let t_arrive = travel_time(s_near - 0.5, ego.v, ego.v_go);
            let t_clear = travel_time(s_far + 2.0 * ego.half_length + 1.0, ego.v, ego.v_go);
            if t_arrive < t_out + buffer && t_clear > t_in - buffer {
                out.stops.push(Stop {
                    gap: s_near,
                    v_lead: 0.0,
                    s0: if walker { 3.0 } else { 2.5 },
                    headway_s: 0.0,
                    why: Why::Yield(tr.id),
                });
                break;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn travel_time_accelerates_then_cruises() {
        assert!((travel_time(10.0, 10.0, 10.0) - 1.0).abs() < 1e-9);
        // From rest at 1.5 m/s^2: 3 m in 2 s.
        assert!((travel_time(3.0, 0.0, 10.0) - 2.0).abs() < 1e-9);
        assert_eq!(travel_time(-1.0, 0.0, 10.0), 0.0);
    }

    #[test]
    fn allowed_speed_falls_to_zero_at_the_stop_gap() {
        let s = Stop {
            gap: 2.0,
            v_lead: 0.0,
            s0: 2.0,
            headway_s: 0.0,
            why: Why::EndOfRoute,
        };
        assert_eq!(s.allowed_speed(), 0.0);
        let far = Stop { gap: 22.0, ..s };
        assert!((far.allowed_speed() - (2.0 * COMFORT_DECEL * 20.0).sqrt()).abs() < 1e-9);
    }
}
