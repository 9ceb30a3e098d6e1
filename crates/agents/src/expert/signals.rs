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
/// Gap kept between the ego front and a stop line, metres.
const LINE_GAP_M: f64 = 0.8;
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

/// Remembers the stop signs already honoured on this route.
#[derive(Clone, Debug, Default)]
pub struct StopSignMemory {
    done: BTreeSet<u64>,
    /// Sign being waited at and since when (game time).
    waiting: Option<(u64, f64)>,
}

impl StopSignMemory {
    pub fn reset(&mut self) {
        *self = StopSignMemory::default();
    }
    pub fn honoured(&self, id: u64) -> bool {
        self.done.contains(&id)
    }
}

/// Stop constraints for red / yellow lights and unhonoured stop signs ahead. `front` is
/// the ego front's station, `v` its speed, `time_s` the game time.
#[allow(clippy::too_many_arguments)]
pub fn signal_stops(
    path: &LocalPath,
    front: f64,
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
    for l in &signals.lights {
        if l.state == TrafficLightState::Green || l.state == TrafficLightState::Off {
            continue;
        }
        if !near(l.pole[0], l.pole[1]) {
            continue;
        }
        for (line, sp) in l.stop_lines.iter().zip(&l.stop_points) {
            let width = (line[0][0] - line[1][0]).hypot(line[0][1] - line[1][1]);
            let (a, b) = across(*sp, width);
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
    let zone = stop_zone.map(|z| z.stop_id);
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
        let gap = match best {
            Some(s) => s - front,
            // The referee says the ego is in this sign's area but the line is behind:
            // stop where it is.
            None if affected => 0.0,
            None => continue,
        };
        let at_rest = v < 0.05;
        if at_rest && (affected || gap < 4.0) {
            match memory.waiting {
                Some((id, since)) if id == st.id => {
                    if time_s - since >= STOP_WAIT_S {
                        memory.done.insert(st.id);
                        memory.waiting = None;
                        continue;
                    }
                }
                _ => memory.waiting = Some((st.id, time_s)),
            }
        }
        out.push(Stop {
            gap: if best.is_some() { gap } else { 0.0 },
            v_lead: 0.0,
            s0: if best.is_some() { LINE_GAP_M } else { 0.0 },
            headway_s: 0.0,
            why: Why::StopSign(st.id),
        });
    }
    out
}
