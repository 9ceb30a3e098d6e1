//! Lateral manoeuvres as an offset of the route: passing a blocked lane (a standing
//! obstacle, or a slow mover such as a bicycle, through the adjacent lane of either
//! direction when the gap is safe) and moving aside for an emergency vehicle approaching
//! from behind.

use super::hazards::{clearance, margin, on_path, EgoOnPath, OnPath};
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
/// A mover slower than this share of the lane's speed (and `SLOW_MAX_MPS`) is worth
/// passing rather than following.
pub const SLOW_SHARE: f64 = 0.5;
pub const SLOW_MAX_MPS: f64 = 6.0;
/// While passing a mover the ego may go this much faster than it, m/s.
const PASS_SPEED_OVER_MPS: f64 = 6.0;
/// Longitudinal room kept from other traffic while in the passing lane: metres, plus
/// seconds of their speed difference.
const PASS_ROOM_M: f64 = 4.0;
const PASS_ROOM_S: f64 = 1.5;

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
    /// Speed of the group along the path (0 for standing obstacles), m/s.
    pub v_obs: f64,
}

impl Pass {
    /// A group that moves: the pass has to outrun it.
    pub fn moving(&self) -> bool {
        self.v_obs >= MOVING_MPS
    }
    pub fn ids(&self) -> Vec<u64> {
        self.obstacles.iter().map(|o| o.id).collect()
    }
    /// Speed cap while passing, m/s.
    pub fn speed_cap(&self) -> f64 {
        PASS_SPEED_MPS.max(self.v_obs + PASS_SPEED_OVER_MPS)
    }
    /// Takes the group's current states from `tracks` (a moving group moves on).
    fn refresh(&mut self, path: &LocalPath, tracks: &[Track]) {
        for o in self.obstacles.iter_mut() {
            if let Some(t) = tracks.iter().find(|t| t.id == o.id) {
                *o = t.clone();
            }
        }
        self.v_obs = group_speed(path, &self.obstacles);
    }
}

/// Speed along the path of `t` (negative: against it), m/s.
pub fn along_speed(path: &LocalPath, t: &Track) -> f64 {
    match path.project(t.x, t.y) {
        Some(p) => {
            let (s, c) = p.yaw.sin_cos();
            t.vx * c + t.vy * s
        }
        None => 0.0,
    }
}

/// The fastest along-path speed in a group (what the ego must outrun), m/s.
fn group_speed(path: &LocalPath, group: &[Track]) -> f64 {
    group
        .iter()
        .map(|t| along_speed(path, t).max(0.0))
        .fold(0.0, f64::max)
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
    let s_r = path.project_ego(p.ramp_start[0], p.ramp_start[1])?.s;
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

/// Ego station `t` seconds from now, accelerating at 1.5 m/s^2 up to `v_max`.
fn ego_station(ego: &EgoOnPath, v_max: f64, t: f64) -> f64 {
    let v_max = v_max.max(ego.v);
    let t1 = ((v_max - ego.v) / 1.5).min(t);
    ego.s + ego.v * t1 + 0.75 * t1 * t1 + v_max * (t - t1)
}

/// A pass of a moving group over its whole duration: the offset with the shifted stretch
/// stretched by how far the group moves meanwhile, the station where it ends, how long it
/// takes (s) and the speed it is driven at.
fn moving_plan(p: &Pass, path: &LocalPath, ego: &EgoOnPath) -> Option<(Offset, f64, f64, f64)> {
    let (o, out_end) = pass_offset(p, path, ego)?;
    let v_pass = p.speed_cap().min(ego.v_go).max(p.v_obs + 1.0);
    let lag = (v_pass - ego.v).max(0.0) / 3.0;
    let t_pass = (out_end - ego.s) / (v_pass - p.v_obs) + lag;
    let drift = p.v_obs * t_pass;
    let mut k = o.knots;
    for kn in k.iter_mut().skip(2) {
        kn.0 += drift;
    }
    Some((Offset { knots: k }, out_end + drift, t_pass, v_pass))
}

/// Is a moving pass safe, in space and time: standing actors off the shifted stretch,
/// and every moving one (at constant speed along its lane) never near the ego's planned
/// position at the same time. `behind_too`: count actors behind the ego (when pulling
/// out; once out, a follower in the ego's lane is no longer in its way).
fn moving_gap_is_safe(c: &Ctx, p: &Pass, behind_too: bool) -> bool {
    let ego = c.ego;
    let Some((cand, s_end, t_pass, v_pass)) = moving_plan(p, c.path, ego) else {
        return false;
    };
    let ignore = p.ids();
    let t_h = (t_pass + 2.0).min(15.0);
    for tr in c.tracks {
        if ignore.contains(&tr.id) {
            continue;
        }
        let m = super::hazards::margin(tr.class) + 0.3;
        let Some(b) = on_path(c.path, tr.x, tr.y, tr.yaw, tr.hx, tr.hy) else {
            continue;
        };
        if !behind_too && b.s < ego.s {
            continue;
        }
        if tr.speed() < MOVING_MPS {
            let inside = clearance(&b, ego, &cand) < m
                && b.s + b.half_lon > ego.s - ego.half_length
                && b.s - b.half_lon < s_end + 10.0
                && cand.at(b.s).abs() > 0.3;
            if inside {
                return false;
            }
            continue;
        }
        let v_b = along_speed(c.path, tr);
        let mut samples = vec![super::predict::Sample {
            t: 0.0,
            x: tr.x,
            y: tr.y,
            yaw: tr.yaw,
        }];
        let branches = predict(tr, c.graph, c.signals, t_h, 0.5);
        for branch in branches {
            samples.extend(branch);
        }
        for smp in samples {
            let Some(b) = on_path(c.path, smp.x, smp.y, smp.yaw, tr.hx, tr.hy) else {
                continue;
            };
            let s_e = ego_station(ego, v_pass, smp.t);
            let v_e = if smp.t > (v_pass - ego.v).max(0.0) / 1.5 {
                v_pass
            } else {
                ego.v + 1.5 * smp.t
            };
            let l_e = cand.at(s_e);
            if l_e.abs() < 0.3 && cand.at(b.s).abs() < 0.3 {
                // Neither in the passing lane: not this manoeuvre's business.
                continue;
            }
            let lat = (b.l - l_e).abs() - b.half_lat - ego.half_width;
            let room = ego.half_length + b.half_lon + PASS_ROOM_M + PASS_ROOM_S * (v_b - v_e).abs();
            if lat < m && (b.s - s_e).abs() < room {
                return false;
            }
        }
    }
    true
}

/// Should a moving pass under way be given up: the ego is not yet beside the group and
/// the gap is no longer safe (traffic that appeared since).
pub fn moving_pass_unsafe(c: &Ctx, p: &Pass) -> bool {
    let Some((s_a, _, _, _)) = span(c.path, &p.obstacles) else {
        return false;
    };
    p.moving() && c.ego.front() < s_a - 1.0 && !moving_gap_is_safe(c, p, false)
}

/// Plans a pass around the obstacle `first` (a track index) and whatever stands close
/// after it; `None` when no side is drivable or the gap is unsafe now.
pub fn plan_pass(c: &Ctx, first: usize, now_xy: [f64; 2]) -> Option<Pass> {
    let ego = c.ego;
    // Group the standing obstacles in a row.
    let mut group = vec![c.tracks[first].clone()];
    let (_, mut end, _, _) = span(c.path, &group)?;
    // A moving first obstacle groups with the slow movers around it.
    let v_first = along_speed(c.path, &c.tracks[first]).max(0.0);
    let joins = |t: &Track| {
        if v_first < MOVING_MPS {
            t.speed() < MOVING_MPS
        } else {
            t.speed() < MOVING_MPS || along_speed(c.path, t) < v_first + 1.5
        }
    };
    let mut cands: Vec<(f64, &Track)> = c
        .tracks
        .iter()
        .filter(|t| t.id != c.tracks[first].id && joins(t))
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
    // How far a moving group gets while the ego goes by (roughly): the lanes must allow
    // the pass that much further on, and no queue may stand there.
    let v_obs = group_speed(c.path, &group);
    let drift = if v_obs >= MOVING_MPS {
        let v_pass = PASS_SPEED_MPS
            .max(v_obs + PASS_SPEED_OVER_MPS)
            .min(ego.v_go)
            .max(v_obs + 1.0);
        let t = (s_b - ego.s + 2.0 * ego.half_length + 15.0) / (v_pass - v_obs);
        (v_obs * t).min(80.0)
    } else {
        0.0
    };
    let zone = (s_a - 12.0, s_b + 12.0 + drift);
    // A queue (something standing just past the group in our lane) is not an obstacle;
    // past a moving group, only what is not faster than the group (the ego could not get
    // back into its lane) makes one.
    let queue = c.tracks.iter().find(|t| {
        !group.iter().any(|g| g.id == t.id)
            && (v_obs < MOVING_MPS || along_speed(c.path, t) < v_obs + 2.0)
            && on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy).is_some_and(|b| {
                clearance(&b, ego, &Offset::zero()) < 0.3
                    && b.s - b.half_lon > s_b
                    && b.s - b.half_lon < s_b + 15.0 + drift
            })
    });
    if let Some(q) = queue {
        if super::debug_on() {
            eprintln!(
                "expert plan_pass: a queue past the group ({:?} {} at {:.1}, {:.1}, {:.1} m/s; group {:?})",
                q.class,
                q.id,
                q.x,
                q.y,
                q.speed(),
                group.iter().map(|g| g.id).collect::<Vec<_>>()
            );
        }
        return None;
    }
    // A slow car is passed only through a lane of its own direction (overtaking on a
    // multi-lane road); slow two-wheelers and standing obstacles through either.
    let car_moving = v_obs >= MOVING_MPS && group.iter().any(|g| g.class == ActorClass::Vehicle);
    let mut options: Vec<f64> = Vec::new();
    if let Some((r, same)) = room(c, zone.0, zone.1, true) {
        let need = need_left;
        if need <= r && (same || !car_moving) {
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
        if need_right <= r && (same || !car_moving) {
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
            v_obs,
        };
        let safe = if p.moving() {
            moving_gap_is_safe(c, &p, true)
        } else {
            let (cand, out_end) = pass_offset(&p, c.path, ego)?;
            gap_is_safe(c, &cand, ego.s - ego.half_length, out_end, &ids)
        };
        if safe {
            return Some(p);
        }
    }
    if super::debug_on() {
        eprintln!(
            "expert plan_pass: no safe side (room left {:?} right {:?}, need {need_left:.2} / {need_right:.2}, zone {zone:.1?}, drift {drift:.1})",
            room(c, zone.0, zone.1, true),
            room(c, zone.0, zone.1, false)
        );
    }
    None
}

/// A nudge within the own lane past a standing obstacle that stands outside the ego's lane
/// and only sticks into it (Town07: a car parked askew in a tapered parking bay just before
/// a junction, its nose 0.5 m into the lane; no pass is planned that close to a junction,
/// and the ego waited behind it until blocked): the shift that gives the usual margin,
/// when the lane has room for it and the shifted corridor is free. `None` otherwise.
pub fn plan_nudge(c: &Ctx, first: usize, now_xy: [f64; 2]) -> Option<Pass> {
    let t = &c.tracks[first];
    let b = on_path(c.path, t.x, t.y, t.yaw, t.hx, t.hy)?;
    let half_lane = 0.5 * c.path.pts[c.path.index_at(b.s)].lane_width;
    if b.l.abs() <= half_lane {
        return None;
    }
    let hw = c.ego.half_width;
    let need = hw + margin(t.class) + 0.1 - (b.l.abs() - b.half_lat);
    if need <= 0.0 || need > half_lane - hw - 0.1 {
        return None;
    }
    let p = Pass {
        obstacles: vec![t.clone()],
        shift: -b.l.signum() * need,
        ramp_start: now_xy,
        v_obs: 0.0,
    };
    let (cand, out_end) = pass_offset(&p, c.path, c.ego)?;
    gap_is_safe(c, &cand, c.ego.s - c.ego.half_length, out_end, &[t.id]).then_some(p)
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
            Lateral::Pass(p) => {
                // A moving group moves on: its current states set the profile.
                p.refresh(c.path, c.tracks);
                match pass_offset(p, c.path, ego) {
                    Some((o, end)) if ego.s < end => o,
                    _ => {
                        *self = Lateral::Return;
                        back
                    }
                }
            }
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
