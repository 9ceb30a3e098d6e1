//! Traffic lights and stop signs on the path: the stop lines the route crosses ahead, and
//! the stop-sign memory (stop once at rest inside the sign's area, then go).

use super::hazards::{Stop, Why};
use super::path::{wrap_pi, LocalPath};
use priboot_sim::signals::{Signals, TrafficLightState};
use priboot_sim::LaneGraph;
use priboot_snapshot::StopZone;
use std::collections::BTreeSet;

/// Lines are looked for this far ahead of the ego front, metres.
const LOOKAHEAD_M: f64 = 80.0;
/// Gap kept between the ego front and a red light's stop line, metres (the referee's line
/// test runs on the lane geometry under the ego's tail, so stay clear of it).
const LINE_GAP_M: f64 = 3.0;
/// The ego front stays this far short of a stop sign's line, metres.
const STOP_SIGN_GAP_M: f64 = 0.3;
/// Closer than this to a stop sign's line the ego creeps, metres.
const CREEP_FROM_M: f64 = 4.0;
/// An honoured stop sign farther than this is forgotten, metres.
const FORGET_STOP_M: f64 = 30.0;
/// Creeping speed, m/s.
const CREEP_MPS: f64 = 1.0;
/// Seconds at rest at a stop sign before going on.
const STOP_WAIT_S: f64 = 1.0;

/// Station where the path first crosses segment a-b, heading within 60 degrees of
/// `yaw` (radians), between stations `from` and `to`.
fn crossing(
    path: &LocalPath,
    a: [f64; 2],
    b: [f64; 2],
    yaw: f64,
    from: f64,
    to: f64,
) -> Option<f64> {
    let pts = &path.pts;
    for w in pts.windows(2) {
        let (p, q) = (&w[0], &w[1]);
        if q.s < from {
            continue;
        }
        if p.s > to {
            break;
        }
        let (r0, r1) = (q.x - p.x, q.y - p.y);
        let (s0, s1) = (b[0] - a[0], b[1] - a[1]);
        let den = r0 * s1 - r1 * s0;
        if den.abs() < 1e-12 {
            continue;
        }
        let (qx, qy) = (a[0] - p.x, a[1] - p.y);
        let t = (qx * s1 - qy * s0) / den;
        let u = (qx * r1 - qy * r0) / den;
        if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
            if wrap_pi(r1.atan2(r0) - yaw).abs() > 1.05 {
                continue;
            }
            return Some(p.s + t * (q.s - p.s));
        }
    }
    None
}

/// A segment across a lane end (x, y, yaw in degrees), `width` long plus a margin.
fn across(e: [f64; 4], width: f64) -> ([f64; 2], [f64; 2]) {
    let (s, c) = e[3].to_radians().sin_cos();
    let h = 0.5 * width + 0.3;
    ([e[0] + s * h, e[1] - c * h], [e[0] - s * h, e[1] + c * h])
}

/// A lane end where a light stops traffic: (x, y, z, yaw in degrees) and the lane width.
type StopPoint = ([f64; 4], f64);

/// Remembers the stop signs already honoured on this route, and the stop points of every
/// light (built once per map).
#[derive(Clone, Debug, Default)]
pub struct StopSignMemory {
    done: BTreeSet<u64>,
    /// Sign being waited at and since when (game time).
    waiting: Option<(u64, f64)>,
    /// Speed cap set by the last [`signal_stops`] call (creeping up to a stop sign).
    pub speed_cap_mps: Option<f64>,
    /// Per light (index in `Signals::lights`): stop points (x, y, z, yaw) and lane widths.
    light_lines: Option<Vec<Vec<StopPoint>>>,
}

/// Every approach lane end a light's trigger volume reaches. The world assigns each lane
/// to one light only, but the referee judges every light whose trigger covers the lane
/// (so a lane may have two lights): stop for either.
fn light_lines(signals: &Signals, graph: &LaneGraph) -> Vec<Vec<StopPoint>> {
    let ends: Vec<([f64; 4], f64)> = (0..graph.paths.len() as u32)
        .filter(|&p| {
            let l = graph.path(p);
            l.lane_type == priboot_map::LaneType::DRIVING
                && !l.is_junction()
                && l.next.iter().any(|&q| graph.path(q).is_junction())
        })
        .map(|p| {
            let l = graph.path(p);
            let (pt, yaw, _) = l.pose_at(l.length, usize::MAX);
            ([pt[0], pt[1], pt[2], yaw], l.width)
        })
        .collect();
    signals
        .lights
        .iter()
        .map(|l| {
            let mut v: Vec<([f64; 4], f64)> = l
                .stop_points
                .iter()
                .zip(&l.stop_lines)
                .map(|(sp, line)| {
                    (
                        *sp,
                        (line[0][0] - line[1][0]).hypot(line[0][1] - line[1][1]),
                    )
                })
                .collect();
            let yaw0 = l.stop_points.first().map(|sp| sp[3]);
            let c = l.trigger_center;
            for (e, w) in &ends {
                let near = (e[0] - c[0]).hypot(e[1] - c[1]) < 5.0;
                let aligned = yaw0.is_some_and(|y| wrap_pi((e[3] - y).to_radians()).abs() < 0.5);
                let known = v
                    .iter()
                    .any(|(sp, _)| (sp[0] - e[0]).hypot(sp[1] - e[1]) < 0.5);
                if near && aligned && !known {
                    v.push((*e, *w));
                }
            }
            v
        })
        .collect()
}

impl StopSignMemory {
    pub fn honoured(&self, id: u64) -> bool {
        self.done.contains(&id)
    }
}

/// Stop constraints for red / yellow lights and unhonoured stop signs ahead. `front` is
/// the ego front's station `v` its speed, `time_s` the game time.
#[allow(clippy::too_many_arguments)]
pub fn signal_stops(
    path: &LocalPath,
    front: f64,
    half_length: f64,
    v: f64,
    time_s: f64,
    signals: &Signals,
    graph: &LaneGraph,
    stop_zone: Option<&StopZone>,
    memory: &mut StopSignMemory,
) -> Vec<Stop> {
    let mut out = Vec::new();
    let Some(p0) = path.pts.first() else {
        return out;
    };
    let near = |x: f64, y: f64| (x - p0.x).hypot(y - p0.y) < LOOKAHEAD_M + path.length();
    let (from, to) = (front - 1.5, front + LOOKAHEAD_M);
    let lines = memory
        .light_lines
        .get_or_insert_with(|| light_lines(signals, graph));
    for (l, stop_points) in signals.lights.iter().zip(lines.iter()) {
        if l.state == TrafficLightState::Green || l.state == TrafficLightState::Off {
            continue;
        }
        if !near(l.pole[0], l.pole[1]) {
            continue;
        }
        for (sp, width) in stop_points {
            let (a, b) = across(*sp, *width);
            let Some(s_line) = crossing(path, a, b, sp[3].to_radians(), from, to) else {
                continue;
            };
            let gap = s_line - front;
            // On yellow, go on when a comfortable stop is no longer possible.
            if l.state == TrafficLightState::Yellow && gap < v * v / (2.0 * 3.0) + 1.0 {
                continue;
            }
            out.push(Stop {
                gap,
                v_lead: 0.0,
                s0: LINE_GAP_M,
                headway_s: 0.0,
                why: Why::RedLight(l.id),
            });
        }
    }
    // A sign honoured is forgotten once the ego is away from it (a route may pass twice).
    let ego_xy = path.pose_at(front - half_length, 0.0).0;
    memory.done.retain(|id| {
        signals.stops.iter().any(|st| {
            st.id == *id
                && (st.trigger_center[0] - ego_xy[0]).hypot(st.trigger_center[1] - ego_xy[1])
                    < FORGET_STOP_M
        })
    });
    let zone = stop_zone.map(|z| z.stop_id);
    memory.speed_cap_mps = None;
    for st in &signals.stops {
        if memory.honoured(st.id) {
            continue;
        }
        let c = st.trigger_center;
        if !near(c[0], c[1]) {
            continue;
        }
        let mut best: Option<f64> = None;
        for &p in &st.approach_paths {
            let lane = graph.path(p);
            let (pt, yaw, _) = lane.pose_at(lane.length, usize::MAX);
            let (a, b) = across([pt[0], pt[1], pt[2], yaw], lane.width);
            if let Some(s) = crossing(path, a, b, yaw.to_radians(), from, to) {
                best = Some(best.map_or(s, |x: f64| x.min(s)));
            }
        }
        let affected = zone == Some(st.id);
        let gap = best.map_or(f64::INFINITY, |s| s - front);
        // Stop at the line, or at once inside the referee's stop area; at rest inside it
        // the stop counts. Without an area (geometry off), rest at the line longer.
        if best.is_none() && !affected {
            continue;
        }
        // The referee's area is where the ego's lane point is within a few metres of the
        // trigger centre, which may lie beside the lane: aim the ego centre at the path
        // point nearest to it (never past the line).
        let nearest = path
            .project(c[0], c[1])
            .filter(|p| p.l.abs() < 6.0)
            .map(|p| p.s + half_length - front)
            .filter(|&t| t > -1.0);
        let gap = match nearest {
            Some(t) => t.min(gap - STOP_SIGN_GAP_M),
            None => gap - STOP_SIGN_GAP_M,
        };
        // The referee's stop area can be well under a metre long: roll the last metres
        // at walking pace, so a stop on entering it ends inside it.
        if gap < CREEP_FROM_M {
            memory.speed_cap_mps = Some(CREEP_MPS);
        }
        let at_rest = v < 0.05;
        let wait = if affected {
            Some(STOP_WAIT_S)
        } else if gap < 0.5 {
            Some(3.0 * STOP_WAIT_S)
        } else {
            None
        };
        if let (true, Some(wait)) = (at_rest, wait) {
            match memory.waiting {
                Some((id, since)) if id == st.id => {
                    if time_s - since >= wait {
                        memory.done.insert(st.id);
                        memory.waiting = None;
                        continue;
                    }
                }
                _ => memory.waiting = Some((st.id, time_s)),
            }
        }
        out.push(Stop {
            gap: if affected { 0.0 } else { gap },
            v_lead: 0.0,
            s0: 0.0,
            headway_s: 0.0,
            why: Why::StopSign(st.id),
        });
    }
    out
}
