//! Background vehicles: lane following by arc length along the lane polylines, IDM car
//! following, stopping at red / yellow lights and stop signs, yielding inside junctions.

use crate::blueprints::VEHICLES;
use crate::geom::Obb;
use crate::lanes::LaneGraph;
use crate::signals::{Signals, TrafficLightState};
use priboot_map::LaneType;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// IDM parameters (Treiber's defaults, city traffic).
const IDM_A: f64 = 2.0;
const IDM_B: f64 = 3.0;
const IDM_T: f64 = 1.0;
const IDM_S0: f64 = 2.0;
/// Hardest braking a background vehicle uses, m/s^2.
const MAX_DECEL: f64 = 8.0;
/// Speed limit assumed where the map gives none (CARLA's town default), m/s.
pub const DEFAULT_SPEED_LIMIT_MPS: f64 = 30.0 / 3.6;
/// Time a vehicle waits at a stop sign after coming to rest, seconds.
const STOP_WAIT_S: f64 = 1.0;
/// Paths planned ahead of the current one.
const PLAN_LEN: usize = 3;
/// Occupant id of the ego in the lane occupancy lists.
pub const EGO_SLOT: u32 = u32::MAX;

/// One background vehicle.
#[derive(Clone, Debug)]
pub struct Vehicle {
    pub id: u64,
    /// Index into `blueprints::VEHICLES`.
    pub blueprint: usize,
    pub path: u32,
    pub d: f64,
    pub seg: usize,
    pub speed_mps: f64,
    /// Desired speed relative to the speed limit.
    pub speed_factor: f64,
    /// Upcoming paths.
    pub plan: Vec<u32>,
    /// Pose: x, y, z, yaw (degrees).
    pub pose: [f64; 4],
    stop_wait_s: f64,
    /// Seconds standing behind a scenario actor (a parked or crashed car in its lane).
    pub(crate) blocked_by_scenario_s: f64,
    /// Seconds below the Traffic Manager's stopped speed (its ALSM idle time).
    pub(crate) idle_s: f64,
    /// What limited the last step (for diagnostics).
    pub reason: Reason,
    /// Approach path whose stop sign this vehicle has already honoured.
    stopped_for: Option<u32>,
    /// Set for vehicles a scenario drives: its overrides of the traffic rules.
    pub script: Option<VehicleScript>,
}

/// How a scenario drives one of its vehicles through the traffic model (scenario_runner's
/// `WaypointFollower` / `ActorFlow` actors, `StopVehicle`, `HandBrakeVehicle`).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleScript {
    /// Index of the owning scenario (for bookkeeping; never read by the traffic model).
    pub owner: u32,
    /// Cruise speed, m/s, replacing the lane speed limit × speed factor.
    pub target_speed_mps: Option<f64>,
    /// Brake to a standstill (at up to `MAX_DECEL`) and stay there.
    pub hold: bool,
    /// Drive through red lights and stop signs (emergency vehicles running a red light).
    pub ignore_signals: bool,
    /// Never yield inside junctions (`OppositeVehicleTakingPriority`).
    pub ignore_junctions: bool,
    /// Ignore the ego and pedestrians (flows that do not react, as `ActorFlow` with
    /// `add_initial_route` off).
    pub ignore_ego: bool,
    /// Lateral shift of the drawn pose from the lane centre, metres, + to the right
    /// (`InvadingTurn` flows that cut the ego lane).
    pub lateral_offset_m: f64,
    /// Keep the given plan, do not extend it at random: the vehicle is removed at its end.
    pub fixed_plan: bool,
    /// A background vehicle the scenario took over: given back (not removed) at cleanup.
    pub taken_over: bool,
    /// Hold `target_speed_mps` exactly, whatever is ahead (CARLA's
    /// `enable_constant_velocity`, used by `ActorFlow` until a flow vehicle collides).
    pub constant_speed: bool,
}

impl VehicleScript {
    /// A scenario vehicle that otherwise drives like traffic.
    pub fn new(owner: u32) -> VehicleScript {
        VehicleScript {
            owner,
            target_speed_mps: None,
            hold: false,
            ignore_signals: false,
            ignore_junctions: false,
            ignore_ego: false,
            lateral_offset_m: 0.0,
            fixed_plan: false,
            taken_over: false,
            constant_speed: false,
        }
    }
}

impl Vehicle {
    pub fn half_length(&self) -> f64 {
        VEHICLES[self.blueprint].extent[0]
    }
    pub fn obb(&self) -> Obb {
        let e = VEHICLES[self.blueprint].extent;
        Obb::new(self.pose[0], self.pose[1], self.pose[3], e[0], e[1])
    }
}

/// The constraint that set a vehicle's acceleration in its last step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    Free,
    Leader(u32),
    RedLight,
    StopSign,
    Yield,
    ExitFull,
    Walker,
    Ego,
    /// A scenario holds it (hard braking, parked).
    Held,
}

/// Who occupies a lane path, at which arc length.
#[derive(Clone, Copy, Debug)]
pub struct Occupant {
    pub d: f64,
    pub half_length: f64,
    pub speed_mps: f64,
    pub who: u32,
}

/// Per-path occupancy, rebuilt each tick (only touched paths are cleared).
#[derive(Debug, Default)]
pub struct Occupancy {
    lists: Vec<Vec<Occupant>>,
    touched: Vec<u32>,
}

impl Occupancy {
    pub fn new(n_paths: usize) -> Occupancy {
        Occupancy {
            lists: vec![Vec::new(); n_paths],
            touched: Vec::new(),
        }
    }
    pub fn clear(&mut self) {
        for &p in &self.touched {
            self.lists[p as usize].clear();
        }
        self.touched.clear();
    }
    pub fn push(&mut self, path: u32, o: Occupant) {
        let l = &mut self.lists[path as usize];
        if l.is_empty() {
            self.touched.push(path);
        }
        l.push(o);
    }
    pub fn on(&self, path: u32) -> &[Occupant] {
        &self.lists[path as usize]
    }
}

/// What the traffic update needs to know about the ego.
#[derive(Clone, Copy, Debug)]
pub struct EgoView {
    pub obb: Obb,
    pub speed_mps: f64,
}

/// Pedestrians on the carriageway, as obstacles for the vehicles.
#[derive(Clone, Copy, Debug)]
pub struct CrossingWalker {
    pub x: f64,
    pub y: f64,
}

/// The junction-conflict cache: do two junction lane paths cross or merge?
#[derive(Debug, Default)]
pub struct Conflicts {
    cache: HashMap<(u32, u32), bool>,
}

impl Conflicts {
    pub fn get(&mut self, graph: &LaneGraph, a: u32, b: u32) -> bool {
        if a == b {
            return false;
        }
        let key = (a.min(b), a.max(b));
        *self
            .cache
            .entry(key)
            .or_insert_with(|| paths_conflict(graph, key.0, key.1))
    }
}

/// Centre lines closer than this are one lane for car following, metres: two cars side by
/// side need about a car's width (the widest background car is 2.8 m wide, most ~2.1 m).
const FORK_CLEARANCE_M: f64 = 2.2;

/// Lanes that leave the same lane end side by side (connectors forking inside a junction:
/// straight on and a turn from one entry lane): near the fork they overlap, so a car on one
/// is a leader for a car on the other until it has left the shared stretch.
#[derive(Debug, Default)]
pub struct Forks {
    /// Per path: (sibling path, shared length: arc length from the start over which the two
    /// centre lines stay within `FORK_CLEARANCE_M`).
    siblings: Vec<Vec<(u32, f64)>>,
}

impl Forks {
    pub fn build(graph: &LaneGraph) -> Forks {
        let mut siblings: Vec<Vec<(u32, f64)>> = vec![Vec::new(); graph.paths.len()];
        for p in &graph.paths {
            let nexts: Vec<u32> = p
                .next
                .iter()
                .copied()
                .filter(|&q| graph.paths[q as usize].lane_type == LaneType::DRIVING)
                .collect();
            for &a in &nexts {
                for &b in &nexts {
                    if a == b || siblings[a as usize].iter().any(|s| s.0 == b) {
                        continue;
                    }
                    let shared = shared_length(&graph.paths[a as usize], &graph.paths[b as usize]);
                    if shared > 0.0 {
                        siblings[a as usize].push((b, shared));
                    }
                }
            }
        }
        Forks { siblings }
    }

    /// The paths forking off beside `path`, with their shared lengths.
    pub fn of(&self, path: u32) -> &[(u32, f64)] {
        self.siblings
            .get(path as usize)
            .map_or(&[], |v| v.as_slice())
    }
}

/// Arc length along `a` from its start over which `b`'s centre line stays within
/// `FORK_CLEARANCE_M` of it (0 when they do not start together).
fn shared_length(a: &crate::lanes::LanePath, b: &crate::lanes::LanePath) -> f64 {
    let (Some(sa), Some(sb)) = (a.points.first(), b.points.first()) else {
        return 0.0;
    };
    if (sa[0] - sb[0]).hypot(sa[1] - sb[1]) > 0.5 {
        return 0.0;
    }
    // Walk `a` in steps of at most 0.5 m; stop where `b` is farther than the clearance.
    let mut shared = 0.0;
    let mut d = 0.0;
    while d <= a.length {
        let (pt, _, _) = a.pose_at(d, 0);
        if distance_to_polyline(&b.points, pt) > FORK_CLEARANCE_M {
            break;
        }
        shared = d;
        d += 0.5;
    }
    shared
}

fn distance_to_polyline(points: &[[f64; 3]], p: [f64; 3]) -> f64 {
    let mut best = f64::INFINITY;
    for w in points.windows(2) {
        let (ax, ay) = (w[0][0], w[0][1]);
        let (dx, dy) = (w[1][0] - ax, w[1][1] - ay);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((p[0] - ax) * dx + (p[1] - ay) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((ax + t * dx - p[0]).hypot(ay + t * dy - p[1]));
    }
    if points.len() == 1 {
        best = (points[0][0] - p[0]).hypot(points[0][1] - p[1]);
    }
    best
}

/// Two lane polylines conflict if they intersect anywhere except at a shared start (lanes
/// that fork from the same lane touch there without crossing).
fn paths_conflict(graph: &LaneGraph, a: u32, b: u32) -> bool {
    let (pa, pb) = (&graph.paths[a as usize], &graph.paths[b as usize]);
    let sa = pa.points[0];
    let sb = pb.points[0];
    let same_start = (sa[0] - sb[0]).hypot(sa[1] - sb[1]) < 0.5;
    for i in 0..pa.points.len() - 1 {
        for j in 0..pb.points.len() - 1 {
            if let Some(p) = seg_intersection(
                pa.points[i],
                pa.points[i + 1],
                pb.points[j],
                pb.points[j + 1],
            ) {
                if same_start && (p[0] - sa[0]).hypot(p[1] - sa[1]) < 1.5 {
                    continue;
                }
                return true;
            }
        }
    }
    // Lanes that end at the same point merge: a conflict too.
    let (ea, eb) = (
        pa.points[pa.points.len() - 1],
        pb.points[pb.points.len() - 1],
    );
    (ea[0] - eb[0]).hypot(ea[1] - eb[1]) < 0.5
}

fn seg_intersection(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<[f64; 2]> {
    let (r0, r1) = (b[0] - a[0], b[1] - a[1]);
    let (s0, s1) = (d[0] - c[0], d[1] - c[1]);
    let den = r0 * s1 - r1 * s0;
    if den.abs() < 1e-12 {
        return None;
    }
    let (qx, qy) = (c[0] - a[0], c[1] - a[1]);
    let t = (qx * s1 - qy * s0) / den;
    let u = (qx * r1 - qy * r0) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then(|| [a[0] + t * r0, a[1] + t * r1])
}

/// IDM acceleration towards an obstacle `gap` metres ahead (bumper to bumper) moving at
/// `v_lead`.
fn idm(v: f64, v0: f64, gap: Option<(f64, f64)>) -> f64 {
    let free = 1.0 - (v / v0.max(0.1)).powi(4);
    let inter = match gap {
        Some((g, vl)) => {
            let s_star =
                IDM_S0 + (v * IDM_T + v * (v - vl) / (2.0 * (IDM_A * IDM_B).sqrt())).max(0.0);
            (s_star / g.max(0.1)).powi(2)
        }
        None => 0.0,
    };
    (IDM_A * (free - inter)).clamp(-MAX_DECEL, IDM_A)
}

/// Extends a vehicle's plan with seeded random choices among driving successors.
pub fn extend_plan(graph: &LaneGraph, v: &mut Vehicle, rng: &mut ChaCha8Rng) {
    if v.script.as_ref().is_some_and(|s| s.fixed_plan) {
        return;
    }
    while v.plan.len() < PLAN_LEN {
        let last = *v.plan.last().unwrap_or(&v.path);
        let nexts = &graph.paths[last as usize].next;
        let n = nexts
            .iter()
            .filter(|&&q| graph.paths[q as usize].lane_type == LaneType::DRIVING)
            .count();
        if n == 0 {
            break;
        }
        let k = rng.gen_range(0..n);
        let q = *nexts
            .iter()
            .filter(|&&q| graph.paths[q as usize].lane_type == LaneType::DRIVING)
            .nth(k)
            .unwrap_or(&nexts[0]);
        v.plan.push(q);
    }
}

pub fn new_vehicle(
    graph: &LaneGraph,
    id: u64,
    blueprint: usize,
    path: u32,
    d: f64,
    rng: &mut ChaCha8Rng,
) -> Vehicle {
    let p = &graph.paths[path as usize];
    let (pt, yaw, seg) = p.pose_at(d, 0);
    let mut v = Vehicle {
        id,
        blueprint,
        path,
        d,
        seg,
        speed_mps: 0.0,
        speed_factor: VEHICLES[blueprint].speed_factor * rng.gen_range(0.9..1.1),
        plan: Vec::with_capacity(PLAN_LEN + 1),
        pose: [pt[0], pt[1], pt[2], yaw],
        stop_wait_s: 0.0,
        blocked_by_scenario_s: 0.0,
        idle_s: 0.0,
        reason: Reason::Free,
        stopped_for: None,
        script: None,
    };
    extend_plan(graph, &mut v, rng);
    v
}

/// Everything one vehicle update reads besides the vehicle itself.
pub struct TrafficCtx<'a> {
    pub graph: &'a LaneGraph,
    /// Forking lanes of `graph` (see [`Forks`]).
    pub forks: &'a Forks,
    pub signals: &'a Signals,
    pub ego: Option<EgoView>,
    pub walkers: &'a [CrossingWalker],
    pub dt: f64,
}

/// Outcome of a vehicle update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Advance {
    Moved,
    /// Reached a dead end: respawn it.
    DeadEnd,
}

/// Updates vehicle `me` (index `idx`) by one step: IDM against the nearest constraint ahead.
pub fn update_vehicle(
    ctx: &TrafficCtx,
    occ: &mut Occupancy,
    conflicts: &mut Conflicts,
    me: &mut Vehicle,
    idx: u32,
    rng: &mut ChaCha8Rng,
) -> Advance {
    let g = ctx.graph;
    let v = me.speed_mps;
    let hl = me.half_length();
    let cur = &g.paths[me.path as usize];
    let limit = cur.speed_limit_mps.unwrap_or(DEFAULT_SPEED_LIMIT_MPS);
    let script = me.script.clone();
    let sc = script.as_ref();
    let v0 = sc
        .and_then(|s| s.target_speed_mps)
        .unwrap_or(limit * me.speed_factor);
    let obey_signals = !sc.is_some_and(|s| s.ignore_signals);
    let obey_junctions = !sc.is_some_and(|s| s.ignore_junctions);
    let watch_ego = !sc.is_some_and(|s| s.ignore_ego);
    let look = (v * 4.0 + 15.0).max(30.0);
    let mut acc = idm(v, v0, None);
    let mut reason = Reason::Free;
    let mut constrain = |gap: f64, vl: f64, why: Reason| {
        let a = idm(v, v0, Some((gap, vl)));
        if a < acc {
            acc = a;
            reason = why;
        }
    };

    // Walk the current path and the plan: leaders, stop lines, junction conflicts.
    let mut base = -me.d; // arc distance from me to the start of the path being scanned
    let mut path = me.path;
    let mut k = 0usize;
    let mut found_leader = false;
    loop {
        if !found_leader {
            let mut best: Option<Occupant> = None;
            let mut consider = |o: &Occupant| {
                if o.who == idx || (o.who == EGO_SLOT && !watch_ego) {
                    return;
                }
                let ahead = base + o.d;
                if ahead > 0.0 && best.is_none_or(|b| base + b.d > ahead) {
                    best = Some(*o);
                }
            };
            occ.on(path).iter().for_each(&mut consider);
            // Whoever is on a lane forking off beside this one, still with its rear on the
            // shared stretch, is in this lane too (both start at the same point, so arc
            // lengths compare directly).
            for &(sib, shared) in ctx.forks.of(path) {
                occ.on(sib)
                    .iter()
                    .filter(|o| o.d - o.half_length < shared)
                    .for_each(&mut consider);
            }
            if let Some(o) = best {
                constrain(
                    base + o.d - o.half_length - hl,
                    o.speed_mps,
                    Reason::Leader(o.who),
                );
                found_leader = true;
            }
        }
        let plen = g.paths[path as usize].length;
        let Some(&next) = me.plan.get(k) else { break };
        let entry = base + plen; // distance to the start of `next`
        if entry - hl > look {
            break;
        }
        let from_outside = !g.paths[path as usize].is_junction();
        if from_outside && g.paths[next as usize].is_junction() {
            let to_line = entry - hl - 0.5;
            if let Some(li) = ctx.signals.light_of_approach[path as usize].filter(|_| obey_signals)
            {
                let must_stop = match ctx.signals.lights[li as usize].state {
                    TrafficLightState::Red => true,
                    // Stop on yellow only if it can be done comfortably.
                    TrafficLightState::Yellow => to_line > v * v / (2.0 * 3.5),
                    _ => false,
                };
                if must_stop && to_line > -0.5 {
                    constrain(to_line.max(0.1), 0.0, Reason::RedLight);
                }
            }
            if obey_signals
                && ctx.signals.stop_of_approach[path as usize].is_some()
                && me.stopped_for != Some(path)
            {
                constrain((to_line + 0.5).max(0.1), 0.0, Reason::StopSign);
                if to_line < 4.0 && v < 0.1 {
                    me.stop_wait_s += ctx.dt;
                    if me.stop_wait_s >= STOP_WAIT_S {
                        me.stopped_for = Some(path);
                        me.stop_wait_s = 0.0;
                    }
                }
            }
            // Yield to whoever is inside the junction on a conflicting lane.
            if to_line < 10.0 && obey_junctions {
                let j = g.paths[next as usize].junction_id;
                // Don't block the box: enter only with room on the lane after the junction.
                let exit_full = me.plan.get(k + 1).is_some_and(|&exit| {
                    occ.on(exit).iter().any(|o| {
                        o.who != idx && o.d - o.half_length < 2.0 * hl + 2.0 && o.speed_mps < 1.0
                    })
                });
                if exit_full {
                    constrain(to_line.max(0.1), 0.0, Reason::ExitFull);
                } else if junction_blocked(g, occ, conflicts, next, j, idx) {
                    constrain(to_line.max(0.1), 0.0, Reason::Yield);
                } else if let Some(ego) = ctx.ego.filter(|e| watch_ego && e.speed_mps > 0.5) {
                    // Nor enter while the ego drives across the connector (it is not on the
                    // occupancy lists when it crosses lanes): once inside, the car would
                    // hold in front of the ego and each would wait for the other. (An ego
                    // standing with its nose over the connectors must not stop the cross
                    // traffic it may be waiting for; a car it holds gives up, see world.)
                    let hw = VEHICLES[me.blueprint].extent[1];
                    if ego_across_path(g, next, &ego.obb, hl, hw) {
                        constrain(to_line.max(0.1), 0.0, Reason::Yield);
                    }
                }
            }
        }
        base = entry;
        path = next;
        k += 1;
    }
    // Pedestrians on the road ahead, in a 2.5 m-wide corridor.
    let (s, c) = me.pose[3].to_radians().sin_cos();
    for w in ctx.walkers.iter().filter(|_| watch_ego) {
        let (dx, dy) = (w.x - me.pose[0], w.y - me.pose[1]);
        let fwd = c * dx + s * dy;
        let lat = -s * dx + c * dy;
        if fwd > 0.0 && fwd < look && lat.abs() < 2.5 {
            constrain(fwd - hl - 1.0, 0.0, Reason::Walker);
        }
    }

    if let Some(target) = sc
        .filter(|s| s.constant_speed)
        .and_then(|s| s.target_speed_mps)
    {
        acc = (target - v) / ctx.dt;
        reason = Reason::Free;
    }
    if sc.is_some_and(|s| s.hold) {
        acc = -MAX_DECEL;
        reason = Reason::Held;
    }
    me.reason = reason;
    // Integrate.
    let v_new = (v + acc * ctx.dt).max(0.0);
    let step = 0.5 * (v + v_new) * ctx.dt;
    // Saved only near the ego, where the move may have to be undone.
    let near_ego = ctx
        .ego
        .is_some_and(|e| (e.obb.cx - me.pose[0]).hypot(e.obb.cy - me.pose[1]) < 20.0);
    let old = near_ego.then(|| (me.path, me.d, me.seg, me.pose, me.plan.clone()));
    me.d += step;
    me.speed_mps = v_new;
    while me.d > g.paths[me.path as usize].length {
        if me.plan.is_empty() {
            return Advance::DeadEnd;
        }
        me.d -= g.paths[me.path as usize].length;
        me.path = me.plan.remove(0);
        me.seg = 0;
        extend_plan(g, me, rng);
        occ.push(
            me.path,
            Occupant {
                d: me.d,
                half_length: hl,
                speed_mps: v_new,
                who: idx,
            },
        );
    }
    let p = &g.paths[me.path as usize];
    let (pt, yaw, seg) = p.pose_at(me.d, me.seg);
    me.seg = seg;
    me.pose = [pt[0], pt[1], pt[2], yaw];
    if let Some(off) = sc.map(|s| s.lateral_offset_m).filter(|o| *o != 0.0) {
        // Right of travel in CARLA's left-handed frame is (-sin, cos).
        let (s, c) = yaw.to_radians().sin_cos();
        me.pose[0] -= s * off;
        me.pose[1] += c * off;
    }
    // Never drive into the ego: hold position instead (the ego is a solid body).
    // (Only when the ego is ahead: an ego touching its rear must not freeze it.)
    if let (Some(ego), Some(old), true) = (ctx.ego, old, watch_ego) {
        let (s, c) = me.pose[3].to_radians().sin_cos();
        let ahead = c * (ego.obb.cx - me.pose[0]) + s * (ego.obb.cy - me.pose[1]) > 0.0;
        if ahead && me.obb().overlaps(&ego.obb) {
            me.path = old.0;
            me.d = old.1;
            me.seg = old.2;
            me.pose = old.3;
            me.plan = old.4;
            me.speed_mps = 0.0;
            me.reason = Reason::Ego;
        }
    }
    Advance::Moved
}

/// Whether a vehicle of half length `hl` and half width `hw` driving along `path` would
/// touch the ego somewhere on it while the ego crosses it (an ego driving along the path is
/// a leader instead, handled by the occupancy lists).
fn ego_across_path(g: &LaneGraph, path: u32, ego: &Obb, hl: f64, hw: f64) -> bool {
    let p = &g.paths[path as usize];
    let Some(first) = p.points.first() else {
        return false;
    };
    // Broad phase: the whole path lies within its length of its start.
    let reach = p.length + hl + ego.radius();
    if (first[0] - ego.cx).powi(2) + (first[1] - ego.cy).powi(2) > reach * reach {
        return false;
    }
    let cos45 = std::f64::consts::FRAC_1_SQRT_2;
    for (i, pt) in p.points.iter().enumerate() {
        let seg = i.min(p.seg_yaw_deg.len().saturating_sub(1));
        let Some(&yaw) = p.seg_yaw_deg.get(seg) else {
            return false;
        };
        let body = Obb::new(pt[0], pt[1], yaw, hl, hw);
        if body.overlaps(ego) {
            let along = body.c * ego.c + body.s * ego.s;
            return along < cos45;
        }
    }
    false
}

fn junction_blocked(
    g: &LaneGraph,
    occ: &Occupancy,
    conflicts: &mut Conflicts,
    target: u32,
    junction: i32,
    me: u32,
) -> bool {
    // Only occupied paths can block: scan those.
    for &p in occ.touched.iter() {
        let pp = &g.paths[p as usize];
        if pp.junction_id != junction || p == target {
            continue;
        }
        if occ.on(p).iter().any(|o| o.who != me) && conflicts.get(g, target, p) {
            return true;
        }
    }
    false
}
