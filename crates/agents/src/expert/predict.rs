//! Short-horizon motion prediction of other actors from their current state and the map
//! only (never their scripted plans): moving vehicles follow their lane's centre line at
//! constant speed, branching at lane ends and holding at red lights and stop signs; every
//! other actor keeps its velocity.

use priboot_map::LaneType;
use priboot_sim::signals::{Signals, TrafficLightState};
use priboot_sim::LaneGraph;
use priboot_snapshot::{ActorClass, ActorState};

/// Below this speed an actor is treated as standing (m/s).
pub const MOVING_MPS: f64 = 0.3;
/// At most this many lane branches per actor.
const MAX_BRANCHES: usize = 6;

/// An actor's current state, in the units the planner uses.
#[derive(Clone, Debug)]
pub struct Track {
    pub id: u64,
    pub class: ActorClass,
    pub x: f64,
    pub y: f64,
    /// Heading, radians.
    pub yaw: f64,
    /// Half length / half width, metres.
    pub hx: f64,
    pub hy: f64,
    pub vx: f64,
    pub vy: f64,
}

impl Track {
    pub fn from_actor(a: &ActorState) -> Track {
        Track {
            id: a.id,
            class: a.class,
            x: a.pose.location.x,
            y: a.pose.location.y,
            yaw: a.pose.yaw_deg.to_radians(),
            hx: a.extent.x,
            hy: a.extent.y,
            vx: a.velocity.x,
            vy: a.velocity.y,
        }
    }
    pub fn speed(&self) -> f64 {
        self.vx.hypot(self.vy)
    }
    pub fn is_vehicle_like(&self) -> bool {
        matches!(
            self.class,
            ActorClass::Vehicle
                | ActorClass::EmergencyVehicle
                | ActorClass::Motorbike
                | ActorClass::Bicycle
        )
    }
    pub fn is_static_prop(&self) -> bool {
        matches!(
            self.class,
            ActorClass::Construction | ActorClass::StaticProp
        )
    }
}

/// A predicted pose: time (s), centre, heading (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

/// Predicted futures of `tr`, one `Vec` per branch, at `dt` steps up to `horizon_s`
/// (the current pose excluded).
pub fn predict(
    tr: &Track,
    graph: &LaneGraph,
    signals: &Signals,
    horizon_s: f64,
    dt: f64,
) -> Vec<Vec<Sample>> {
    let n = (horizon_s / dt).round().max(1.0) as usize;
    let v = tr.speed();
    if v < MOVING_MPS {
        let s = (1..=n)
            .map(|k| Sample {
                t: k as f64 * dt,
                x: tr.x,
                y: tr.y,
                yaw: tr.yaw,
            })
            .collect();
        return vec![s];
    }
    if tr.is_vehicle_like() {
        if let Some(b) = along_lanes(tr, graph, signals, n, dt) {
            return b;
        }
    }
    let heading = tr.vy.atan2(tr.vx);
    let yaw = if tr.is_vehicle_like() {
        tr.yaw
    } else {
        heading
    };
    vec![(1..=n)
        .map(|k| {
            let t = k as f64 * dt;
            Sample {
                t,
                x: tr.x + tr.vx * t,
                y: tr.y + tr.vy * t,
                yaw,
            }
        })
        .collect()]
}

/// Lane-following prediction; `None` when the actor is not on a lane in its direction.
fn along_lanes(
    tr: &Track,
    graph: &LaneGraph,
    signals: &Signals,
    n: usize,
    dt: f64,
) -> Option<Vec<Vec<Sample>>> {
    let lp = graph.locate(
        tr.x,
        tr.y,
        Some(tr.yaw.to_degrees()),
        LaneType::DRIVING,
        2.5,
    )?;
    let p0 = graph.path(lp.path);
    let (_, lane_yaw, _) = p0.pose_at(lp.d, lp.seg);
    if crate::expert::path::wrap_pi(lane_yaw.to_radians() - tr.yaw).abs() > 0.6 {
        return None;
    }
    let v = tr.speed();
    let reach = lp.d + v * n as f64 * dt + 1.0;
    // Enumerate lane sequences long enough to cover the horizon.
    let mut seqs: Vec<Vec<u32>> = vec![vec![lp.path]];
    let mut done: Vec<Vec<u32>> = Vec::new();
    while let Some(seq) = seqs.pop() {
        let len: f64 = seq.iter().map(|&p| graph.path(p).length).sum();
        let last = *seq.last().unwrap_or(&lp.path);
        let nexts: Vec<u32> = graph
            .path(last)
            .next
            .iter()
            .copied()
            .filter(|&q| graph.path(q).lane_type == LaneType::DRIVING)
            .collect();
        if len >= reach || nexts.is_empty() || seq.len() >= 4 {
            done.push(seq);
        } else {
            for (pushed, q) in nexts.into_iter().enumerate() {
                if pushed > 0 && done.len() + seqs.len() >= MAX_BRANCHES {
                    break;
                }
                let mut s = seq.clone();
                s.push(q);
                seqs.push(s);
            }
        }
        if done.len() >= MAX_BRANCHES {
            break;
        }
    }
    let lateral = lp.lateral;
    let mut out = Vec::with_capacity(done.len());
    for seq in done {
        // Where the vehicle would stop: a red light or a stop sign at a junction entry
        // ahead of it (it stops there, as traffic does).
        let mut cap = f64::INFINITY;
        let mut start = 0.0;
        for w in seq.windows(2) {
            let (a, b) = (graph.path(w[0]), graph.path(w[1]));
            let end = start + a.length;
            if !a.is_junction() && b.is_junction() {
                let to_line = end - lp.d - tr.hx;
                let stop_light = signals
                    .light_of_approach
                    .get(w[0] as usize)
                    .copied()
                    .flatten()
                    .is_some_and(|li| match signals.lights[li as usize].state {
                        TrafficLightState::Red => true,
                        TrafficLightState::Yellow => to_line > v * v / 7.0,
                        _ => false,
                    });
                let stop_sign = signals
                    .stop_of_approach
                    .get(w[0] as usize)
                    .copied()
                    .flatten()
                    .is_some()
                    && to_line > 2.0
                    && v > 2.0;
                if (stop_light || stop_sign) && to_line > -0.5 {
                    cap = end - tr.hx - 0.5;
                    break;
                }
            }
            start = end;
        }
        let mut samples = Vec::with_capacity(n);
        for k in 1..=n {
            let t = k as f64 * dt;
            let mut d = (lp.d + v * t).min(cap.max(lp.d));
            let mut idx = 0;
            while idx + 1 < seq.len() && d > graph.path(seq[idx]).length {
                d -= graph.path(seq[idx]).length;
                idx += 1;
            }
            let p = graph.path(seq[idx]);
            let (pt, yaw_deg, _) = p.pose_at(d, 0);
            let yaw = yaw_deg.to_radians();
            let (s, c) = yaw.sin_cos();
            samples.push(Sample {
                t,
                x: pt[0] - s * lateral,
                y: pt[1] + c * lateral,
                yaw,
            });
        }
        out.push(samples);
    }
    Some(out)
}
