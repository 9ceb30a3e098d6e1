//! Lateral manoeuvres as an offset of the route: passing a blocked lane (through the
//! adjacent lane, either direction, when the gap is safe) and moving aside for an
//! emergency vehicle approaching from behind.

use super::hazards::{clearance, on_path, EgoOnPath, OnPath};
use super::offset::Offset;
use super::path::LocalPath;
use super::predict::{predict, Track, MOVING_MPS};
use priboot_map::{LaneType, Map};
use priboot_routes::RoutePoint;
use priboot_sim::signals::Signals;
use priboot_sim::LaneGraph;
use priboot_snapshot::ActorClass;

/// Lateral room kept from an obstacle being passed (a parked car may open a door), m.
const PASS_MARGIN_M: f64 = 0.8;
/// Speed cap while passing, m/s.
pub const PASS_SPEED_MPS: f64 = 7.0;
/// Obstacles closer than this (gap from the front) along the path belong to one group, m.
const GROUP_GAP_M: f64 = 10.0;

/// Everything a manoeuvre decision reads.
pub struct Ctx<'a> {
    pub path: &'a LocalPath,
    pub route: &'a [RoutePoint],
    pub map: &'a Map,
    pub graph: &'a LaneGraph,
    pub signals: &'a Signals,
    pub ego: &'a EgoOnPath,
    pub tracks: &'a [Track],
}

/// A group of obstacles being passed.
#[derive(Clone, Debug)]
pub struct Pass {
    pub obstacles: Vec<Track>,
    pub shift: f64,
    /// World point where the ramp into the shifted path starts.
    ramp_start: [f64; 2],
}

/// The current lateral plan.
#[derive(Clone, Debug, Default)]
pub enum Lateral {
    #[default]
    Lane,
    Pass(Pass),
    /// Moved aside for emergency vehicle `ev`; `clear_since` counts once it is gone.
    Aside {
        shift: f64,
        ev: u64,
        clear_since: Option<f64>,
    },
    /// Back to the route from wherever the ego is.
    Return,
}

/// Extent of a group along and across the path: (s_min, s_max, l_min, l_max).
fn span(path: &LocalPath, obstacles: &[Track]) -> Option<(f64, f64, f64, f64)> {
    let mut r: Option<(f64, f64, f64, f64)> = None;
    for o in obstacles {
        let Some(b) = on_path(path, o.x, o.y, o.yaw, o.hx, o.hy) else {
            continue;
        };
        let v = (
            b.s - b.half_lon,
            b.s + b.half_lon,
            b.l - b.half_lat,
            b.l + b.half_lat,
        );
        r = Some(match r {
            None => v,
            Some(a) => (a.0.min(v.0), a.1.max(v.1), a.2.min(v.2), a.3.max(v.3)),
        });
    }
    r
}

/// The offset profile of a pass, and the station where it ends.
fn pass_offset(p: &Pass, path: &LocalPath, ego: &EgoOnPath) -> Option<(Offset, f64)> {
    let (s_a, s_b, _, _) = span(path, &p.obstacles)?;
    let s_r = path.project(p.ramp_start[0], p.ramp_start[1])?.s;
    let hl = ego.half_length;
    let in_end = (s_a - hl - 1.5).max(s_r + 5.0);
    let out_start = (s_b + hl + 1.5).max(in_end);
    let out_end = out_start + (1.5 * ego.v).max(10.0);
    Some((
        Offset {
            knots: vec![
                (s_r, 0.0),
                (in_end, p.shift),
                (out_start, p.shift),
                (out_end, 0.0),
            ],
        },
        out_end,
    ))
}

/// Lateral room on one side along the path between stations `s0` and `s1`: how far the
/// ego centre may shift (metres, positive) and whether the neighbour lane there drives the
/// same way. `None` where a junction or a non-driving neighbour is in the way.
fn room(c: &Ctx, s0: f64, s1: f64, left: bool) -> Option<(f64, bool)> {
    let mut best: Option<(f64, bool)> = None;
    let mut any = false;
    for pp in &c.path.pts {
        if pp.s < s0 || pp.s > s1 {
            continue;
        }
        any = true;
        if pp.in_junction {
            return None;
        }
        let wp = &c.route.get(pp.route_index)?.waypoint;
        let n = if left {
            c.map.left_lane(wp)
        } else {
            c.map.right_lane(wp)
        };
        let own = 0.5 * wp.lane_width - c.ego.half_width - 0.1;
        let (r, same) = match n {
            Some(n) if n.lane_type.intersects(LaneType::DRIVING) && !n.is_junction => (
                0.5 * wp.lane_width + n.lane_width - c.ego.half_width - 0.2,
                n.lane_id * wp.lane_id > 0,
            ),
            _ => (own.max(0.0), true),
        };
        best = Some(match best {
            None => (r, same),
            Some((r0, s)) => (r0.min(r), s && same),
        });
    }
    if !any {
        return None;
    }
    best
}

/// Is the shifted corridor free of everyone but `ignore` for as long as the manoeuvre
/// takes, between stations `s_from` and `s_to`?
fn gap_is_safe(c: &Ctx, cand: &Offset, s_from: f64, s_to: f64, ignore: &[u64]) -> bool {
    let ego = c.ego;
    let dist = s_to - ego.s;
    let t_h = (super::hazards::travel_time(dist, ego.v, PASS_SPEED_MPS) + 2.0).min(12.0);
    let shifted = |b: &OnPath| cand.at(b.s).abs() > 0.3 || cand.at(ego.s).abs() > 0.3;
    for tr in c.tracks {
        if ignore.contains(&tr.id) {
            continue;
        }
        let m = super::hazards::margin(tr.class) + 0.5;
        if let Some(b) = on_path(c.path, tr.x, tr.y, tr.yaw, tr.hx, tr.hy) {
            let inside = clearance(&b, ego, cand) < m
                && b.s + b.half_lon > s_from
                && b.s - b.half_lon < s_to + 10.0
                && shifted(&b);
            if inside {
                return false;
            }
        }
        if tr.speed() < MOVING_MPS {
            continue;
        }
        for branch in predict(tr, c.graph, c.signals, t_h, 0.5) {
            for smp in branch {
                let Some(b) = on_path(c.path, smp.x, smp.y, smp.yaw, tr.hx, tr.hy) else {
                    continue;
                };
                // Where the ego will be then, roughly: it cannot be further than this.
                if clearance(&b, ego, cand) < m
                    && b.s + b.half_lon > s_from - 5.0
                    && b.s - b.half_lon < s_to + 5.0
                    && shifted(&b)
                {
                    return false;
                }
            }
        }
    }
    true
}

/// Plans a pass around the obstacle `first` (a track index) and whatever stands close
/// after it; `None` when no side is drivable or the gap is unsafe now.
pub fn plan_pass(c: &Ctx, first: usize, now_xy: [f64; 2]) -> Option<Pass> {
    let ego = c.ego;
    // Group the standing obstacles in a row.
    let mut group = vec![c.tracks[first].clone()];
    let (_, mut end, _, _) = span(c.path, &group)?;
    let mut cands: Vec<(f64, &Track)> = c
        .tracks
        .iter()
        .filter(|t| t.id != c.tracks[first].id && t.speed() < MOVING_MPS)
        .filter_map(|t| {
            let b = on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy)?;
            (clearance(&b, ego, &Offset::zero()) < PASS_MARGIN_M).then_some((b.s - b.half_lon, t))
        })
        .collect();
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (s_near, t) in cands {
        if s_near > ego.front() && s_near < end + GROUP_GAP_M {
            group.push(t.clone());
            end = span(c.path, &group)?.1;
        }
    }
    let (s_a, s_b, l_min, l_max) = span(c.path, &group)?;
    let hw = ego.half_width;
    // Shifts (magnitudes) that put the ego's side PASS_MARGIN_M clear of the group.
    let need_left = (hw + PASS_MARGIN_M - l_min).max(0.0);
    let need_right = (l_max + PASS_MARGIN_M + hw).max(0.0);
    let zone = (s_a - 12.0, s_b + 12.0);
    // A queue (something standing just past the group in our lane) is not an obstacle.
    let queue = c.tracks.iter().any(|t| {
        !group.iter().any(|g| g.id == t.id)
            && on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy).is_some_and(|b| {
                clearance(&b, ego, &Offset::zero()) < 0.3
                    && b.s - b.half_lon > s_b
                    && b.s - b.half_lon < s_b + 15.0
            })
    });
    if queue {
        return None;
    }
    let mut options: Vec<f64> = Vec::new();
    if let Some((r, same)) = room(c, zone.0, zone.1, true) {
        let need = need_left;
        if need <= r {
            // Into a same-direction lane: its centre; into the oncoming lane: no further
            // than needed.
            let full = c.path.pts[c.path.index_at(s_a)].lane_width;
            let shift = if same && need > 0.5 * full - hw - 0.1 {
                full.min(r).max(need)
            } else {
                need + 0.2
            };
            options.push(-shift.min(r));
        }
    }
    if let Some((r, same)) = room(c, zone.0, zone.1, false) {
        if need_right <= r {
            let full = c.path.pts[c.path.index_at(s_a)].lane_width;
            let shift = if same && need_right > 0.5 * full - hw - 0.1 {
                full.min(r).max(need_right)
            } else {
                need_right + 0.2
            };
            options.push(shift.min(r));
        }
    }
    options.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let ids: Vec<u64> = group.iter().map(|g| g.id).collect();
    for shift in options {
        let p = Pass {
            obstacles: group.clone(),
            shift,
            ramp_start: now_xy,
        };
        let (cand, out_end) = pass_offset(&p, c.path, ego)?;
        if gap_is_safe(c, &cand, ego.s - ego.half_length, out_end, &ids) {
            return Some(p);
        }
    }
    None
}

/// The emergency vehicle approaching from behind in or next to the ego's lane, if any.
pub fn emergency_behind(c: &Ctx, offset: &Offset) -> Option<u64> {
    let ego = c.ego;
    c.tracks
        .iter()
        .filter(|t| t.class == ActorClass::EmergencyVehicle)
        .find(|t| {
            on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy).is_some_and(|b| {
                b.s < ego.s
                    && ego.s - b.s < 45.0
                    && (b.l - offset.at(b.s)).abs() < 2.5
                    && t.speed() > (ego.v + 1.0).max(3.0)
            })
        })
        .map(|t| t.id)
}

/// Where to move for an emergency vehicle: a same-direction lane (right first) when the
/// gap is safe, else the right edge of the own lane.
pub fn aside_shift(c: &Ctx, ev: u64) -> f64 {
    let ego = c.ego;
    let (z0, z1) = (ego.s, ego.s + 40.0);
    let w = c.path.pts[c.path.index_at(ego.s)].lane_width;
    for left in [false, true] {
        if let Some((r, true)) = room(c, z0, z1, left) {
            if r >= w - 0.3 {
                let shift = if left { -w } else { w };
                let cand = Offset::ramp(ego.s, ego.l, ego.s + (2.5 * ego.v).max(12.0), shift);
                if gap_is_safe(c, &cand, ego.s - 10.0, z1, &[ev]) {
                    return shift;
                }
            }
        }
    }
    (0.5 * w - ego.half_width - 0.15).max(0.0)
}

impl Lateral {
    /// The offset profile for this tick, advancing the state machine. `time_s` is the game
    /// time.
    pub fn offset(&mut self, c: &Ctx, time_s: f64) -> Offset {
        let ego = c.ego;
        let back = Offset::ramp(ego.s, ego.l, ego.s + (2.0 * ego.v).max(10.0), 0.0);
        match self {
            Lateral::Lane => Offset::zero(),
            Lateral::Pass(p) => match pass_offset(p, c.path, ego) {
                Some((o, end)) if ego.s < end => o,
                _ => {
                    *self = Lateral::Return;
                    back
                }
            },
            Lateral::Aside {
                shift,
                ev,
                clear_since,
            } => {
                let here = Offset::ramp(ego.s, ego.l, ego.s + (2.5 * ego.v).max(12.0), *shift);
                let ev_close = c.tracks.iter().any(|t| {
                    t.id == *ev
                        && on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy).is_some_and(|b| {
                            b.s - b.half_lon < ego.front() + 10.0 && ego.s - b.s < 60.0
                        })
                });
                if ev_close {
                    *clear_since = None;
                    here
                } else {
                    let since = *clear_since.get_or_insert(time_s);
                    if time_s - since > 2.0 {
                        *self = Lateral::Return;
                        back
                    } else {
                        here
                    }
                }
            }
            Lateral::Return => {
                if ego.l.abs() < 0.3 {
                    *self = Lateral::Lane;
                    Offset::zero()
                } else {
                    back
                }
            }
        }
    }
}
