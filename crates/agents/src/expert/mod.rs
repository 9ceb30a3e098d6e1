//! `expert`: a privileged demonstrator. It reads the current state of every actor in the
//! world snapshot (pose, box, velocity, class), the light states, the stop signs and the
//! map, never another actor's plan, and drives the route:
//!
//! - lateral: pure pursuit on the dense route (lookahead grows with speed), shifted by the
//!   lateral plan ([`maneuver`]: passing blocked lanes, moving aside for emergency
//!   vehicles, merging back);
//! - longitudinal: the speed limit capped by the route curvature (lateral acceleration
//!   <= 2.2 m/s^2, braking ahead of bends), then every stop constraint ([`hazards`]: leaders
//!   in the corridor, actors predicted to enter it; [`signals`]: red / yellow lights,
//!   stop signs) as the speed from which the ego can still stop comfortably, with harder
//!   braking when a gap closes too fast.

pub mod control;
pub mod hazards;
pub mod maneuver;
pub mod offset;
pub mod path;
pub mod predict;
pub mod signals;

use hazards::{EgoOnPath, Stop, Why, COMFORT_DECEL};
use maneuver::Lateral;
use path::LocalPath;
use predict::{Track, MOVING_MPS};
use priboot_routes::RoutePoint;
use priboot_sim::geom::Obb;
use priboot_sim::{Agent, Control, Observation};
use priboot_snapshot::ActorClass;
use std::collections::BTreeMap;

/// Path built ahead of the route head, metres.
const PATH_LEN_M: f64 = 150.0;
/// Lateral acceleration allowed in bends, m/s^2.
const LAT_ACCEL: f64 = 2.8;
/// Deceleration planned ahead of bends, m/s^2.
const CURVE_DECEL: f64 = 2.0;
/// Props lower than this (half height, metres) are flat: driven over.
const FLAT_PROP_M: f64 = 0.15;
/// Highest acceleration asked for, m/s^2.
const MAX_ACCEL: f64 = 3.0;
/// Gain from speed error to acceleration, 1/s.
const SPEED_GAIN: f64 = 1.5;
/// An actor standing this long in the lane counts as an obstacle to pass, seconds.
const BLOCKER_STILL_S: f64 = 2.0;
/// Followed this long, a slow mover (see `maneuver::SLOW_SHARE`) is passed: a bicycle, a
/// car (which may be about to turn or park), seconds.
const SLOW_BIKE_S: f64 = 3.0;
const SLOW_CAR_S: f64 = 6.0;
/// Stopped this long, the ego creeps past standing actors it does not touch, seconds.
const CREEP_AFTER_S: f64 = 8.0;
/// An emergency vehicle standing this long is not coming: stop making room for it, s.
const EV_STILL_S: f64 = 3.0;
/// Stopped this long nose to nose with a standing actor that is not queued ahead in the
/// ego's direction, the ego backs off to give it room, seconds.
const BACK_OFF_AFTER_S: f64 = 12.0;
/// How far the ego backs off, metres, and how often per blocking actor.
const BACK_OFF_M: f64 = 3.0;
const BACK_OFF_MAX: u32 = 2;

/// `PRIBOOT_EXPERT_DEBUG` set: the expert prints its decision twice a second (stderr).
pub(crate) fn debug_on() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("PRIBOOT_EXPERT_DEBUG").is_some())
}

/// What the expert decided last tick (for tests and debugging).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decision {
    pub target_speed_mps: f64,
    /// The constraint that set the target speed, if one did.
    pub limited_by: Option<Why>,
    /// Lateral offset of the path at the ego, metres (positive right).
    pub offset_m: f64,
    pub passing: bool,
    pub aside: bool,
    /// Backing off (reverse gear) to untie a stand-off.
    pub backing: bool,
}

/// The privileged demonstrator.
#[derive(Debug, Default)]
pub struct Expert {
    lateral: Lateral,
    stop_signs: signals::StopSignMemory,
    /// Game time since which each actor has been standing.
    still_since: BTreeMap<u64, f64>,
    /// Game time since which each actor has been moving slower than a mover worth passing.
    slow_since: BTreeMap<u64, f64>,
    /// Backing off now: where it started (x, y) and when.
    back_off: Option<([f64; 2], f64)>,
    /// Back-offs done per blocking actor.
    back_offs: BTreeMap<u64, u32>,
    pub last: Decision,
}

impl Expert {
    pub fn new() -> Expert {
        Expert::default()
    }
}

/// Speed allowed now by the bends ahead: each path point's curvature speed, reachable by
/// braking at `CURVE_DECEL` from here.
fn curve_speed(path: &LocalPath, front: f64, v_limit: f64) -> f64 {
    let mut v = v_limit;
    for p in &path.pts {
        if p.s < front - 3.0 {
            continue;
        }
        let d = (p.s - front).max(0.0);
        if d > 80.0 {
            break;
        }
        let vc = (LAT_ACCEL / p.kappa.abs().max(1e-4)).sqrt();
        v = v.min((vc * vc + 2.0 * CURVE_DECEL * d).sqrt());
    }
    v.max(2.0)
}

/// The first actor in the ego's box stretched forward by 1 m + 0.5 s of travel.
fn about_to_hit(tracks: &[Track], ego: [f64; 3], v: f64, hl: f64, hw: f64) -> Option<u64> {
    let ext = 1.0 + 0.5 * v;
    let (s, c) = ego[2].to_radians().sin_cos();
    let sweep = Obb::new(
        ego[0] + 0.5 * ext * c,
        ego[1] + 0.5 * ext * s,
        ego[2],
        hl + 0.5 * ext,
        hw + 0.15,
    );
    tracks
        .iter()
        .find(|t| {
            let (dx, dy) = (t.x - ego[0], t.y - ego[1]);
            // Only what is ahead of the ego centre: a follower touching the rear is not ours.
            c * dx + s * dy > 0.0
                && Obb::new(t.x, t.y, t.yaw.to_degrees(), t.hx, t.hy).overlaps(&sweep)
        })
        .map(|t| t.id)
}

/// The movers being passed that are off the shifted corridor now: the hazard scan leaves
/// them out (their predicted paths stay in the lane the ego has left, and cross the
/// corridor's return ramp behind the ego).
fn passed_aside<'a>(
    lateral: &Lateral,
    path: &'a LocalPath,
    ego: &'a EgoOnPath,
    offset: &'a offset::Offset,
) -> impl Fn(&Track) -> bool + 'a {
    let ids = match lateral {
        Lateral::Pass(p) if p.moving() => p.ids(),
        _ => Vec::new(),
    };
    move |t: &Track| {
        ids.contains(&t.id)
            && hazards::on_path(path, t.x, t.y, t.yaw, t.hx, t.hy)
                .is_none_or(|b| hazards::clearance(&b, ego, offset) >= hazards::margin(t.class))
    }
}

/// Is the strip `d` metres behind the ego's rear bumper free of every track?
fn rear_clear(tracks: &[Track], ego: [f64; 3], hl: f64, hw: f64, d: f64) -> bool {
    let (s, c) = ego[2].to_radians().sin_cos();
    let back = hl + 0.5 * d;
    let strip = Obb::new(
        ego[0] - back * c,
        ego[1] - back * s,
        ego[2],
        0.5 * d,
        hw + 0.3,
    );
    !tracks
        .iter()
        .any(|t| Obb::new(t.x, t.y, t.yaw.to_degrees(), t.hx, t.hy).overlaps(&strip))
}

impl Agent for Expert {
    fn name(&self) -> &str {
        "expert"
    }

    fn setup(&mut self, _route: &[RoutePoint]) {
        *self = Expert::new();
    }

    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let world = obs.world;
        let params = world.ego_params();
        let e = obs.ego;
        let path = LocalPath::from_route(obs.route, PATH_LEN_M);
        let Some(pr) = path.project_ego(e.x, e.y) else {
            return Control::brake(1.0);
        };
        if path.is_empty() {
            return Control::brake(1.0);
        }
        let v = e.speed_mps.max(0.0);
        let (hl, hw) = (params.extent[0], params.extent[1]);
        let v_limit = (obs.speed_limit_kmh / 3.6).max(3.0);
        let v_curve = curve_speed(&path, pr.s + hl, v_limit);
        let mut ego = EgoOnPath {
            s: pr.s,
            l: pr.l,
            v,
            half_length: hl,
            half_width: hw,
            v_go: v_curve,
        };
        // Flat props (debris patches) are driven over, as the world's collision sensor
        // lets them be: no obstacle.
        let tracks: Vec<Track> = obs
            .snapshot
            .actors
            .iter()
            .filter(|a| {
                let prop = matches!(a.class, ActorClass::Construction | ActorClass::StaticProp);
                !(prop && a.extent.z < FLAT_PROP_M)
            })
            .map(Track::from_actor)
            .collect();
        let now = obs.time_s;
        self.still_since
            .retain(|id, _| tracks.iter().any(|t| t.id == *id));
        self.slow_since
            .retain(|id, _| tracks.iter().any(|t| t.id == *id));
        let slow_cap = (maneuver::SLOW_SHARE * v_limit).min(maneuver::SLOW_MAX_MPS);
        for t in &tracks {
            if t.speed() < MOVING_MPS {
                self.still_since.entry(t.id).or_insert(now);
            } else {
                self.still_since.remove(&t.id);
            }
            // Slow while moving: a car starting from a queue is not a slow mover.
            if t.speed() >= MOVING_MPS && t.speed() < slow_cap {
                self.slow_since.entry(t.id).or_insert(now);
            } else {
                self.slow_since.remove(&t.id);
            }
        }

        let mut dbg_note = String::new();
        // Lateral plan.
        let ctx = maneuver::Ctx {
            path: &path,
            route: obs.route,
            map: world.map(),
            graph: world.graph(),
            signals: world.signals(),
            ego: &ego,
            tracks: &tracks,
        };
        let mut offset = self.lateral.offset(&ctx, now);
        // An emergency vehicle that stands (queued behind, or waiting itself) will not pass: the ego stops
        // hugging the edge, and may pass obstacles again.
        if let Lateral::Aside { ev, .. } = self.lateral {
            let standing = self
                .still_since
                .get(&ev)
                .is_some_and(|&t0| now - t0 >= EV_STILL_S);
            if standing {
                self.lateral = Lateral::Return;
                offset = self.lateral.offset(&ctx, now);
            }
        }
        // A moving pass not yet beside the group is given up when traffic turns up.
        if let Lateral::Pass(p) = &self.lateral {
            if maneuver::moving_pass_unsafe(&ctx, p) {
                self.lateral = Lateral::Return;
                offset = self.lateral.offset(&ctx, now);
            }
        }
        if !matches!(self.lateral, Lateral::Aside { .. } | Lateral::Pass(_)) {
            if let Some(ev) = maneuver::emergency_behind(&ctx, &offset) {
                let shift = maneuver::aside_shift(&ctx, ev);
                self.lateral = Lateral::Aside {
                    shift,
                    ev,
                    clear_since: None,
                };
                offset = self.lateral.offset(&ctx, now);
            }
        }

        // Longitudinal constraints (the movers being passed only where they are in the
        // shifted corridor now).
        let scan = |lateral: &Lateral, offset: &offset::Offset| {
            hazards::scan(
                &path,
                &ego,
                offset,
                &tracks,
                world.graph(),
                world.signals(),
                &passed_aside(lateral, &path, &ego, offset),
            )
        };
        let mut haz = scan(&self.lateral, &offset);
        let mut stops = signals::signal_stops(
            &path,
            ego.front(),
            hl,
            v,
            now,
            world.signals(),
            world.graph(),
            obs.snapshot.stop_zone.as_ref(),
            &mut self.stop_signs,
        );
        // A standing obstacle in the lane: pass it when a side is free and the gap safe.
        if matches!(self.lateral, Lateral::Lane | Lateral::Return) {
            if let Some((i, gap)) = haz.leader {
                let t = &tracks[i];
                let still = self
                    .still_since
                    .get(&t.id)
                    .is_some_and(|&t0| now - t0 >= BLOCKER_STILL_S);
                // A slow mover in the lane (a bicycle, slow traffic alone), followed a
                // while: passed like a standing obstacle, over a longer stretch.
                let v_along = maneuver::along_speed(&path, t);
                let heading_along = path
                    .project(t.x, t.y)
                    .is_some_and(|p| path::wrap_pi(t.yaw - p.yaw).abs() < 0.5);
                let slow_for = if t.class == ActorClass::Vehicle {
                    SLOW_CAR_S
                } else {
                    SLOW_BIKE_S
                };
                let slow_mover = t.is_vehicle_like()
                    && t.speed() >= MOVING_MPS
                    && v_along > 0.0
                    && heading_along
                    && self
                        .slow_since
                        .get(&t.id)
                        .is_some_and(|&t0| now - t0 >= slow_for);
                // Room a moving group needs beyond the gap: it moves on meanwhile.
                let extra = if slow_mover { 8.0 * v_along } else { 0.0 };
                let blocker = t.class != priboot_snapshot::ActorClass::Pedestrian
                    && ((t.speed() < MOVING_MPS && (t.is_static_prop() || still)) || slow_mover)
                    && gap < 35.0
                    // Pulling out needs room, unless the ego stands (it then steers out
                    // at walking pace, the corridor check keeping it clear).
                    && (gap > 4.0 || (v < 0.5 && gap > 1.5))
                    && stops.is_empty()
                    // Not where the route ends before the obstacle does (nothing to
                    // pass to).
                    && path
                        .route_end_s
                        .is_none_or(|end| end - ego.front() > gap + 2.0 * t.hx + 1.0)
                    && !path.pts.iter().any(|p| {
                        p.in_junction
                            && p.s > ego.front()
                            && p.s < ego.front() + gap + 20.0 + extra
                    });
                if debug_on() {
                    dbg_note = format!(
                        "leader {} {:?} at ({:.1}, {:.1}) yaw {:.0} gap {gap:.1} v {v_along:.1} slow {slow_mover} blocker {blocker} still {still} stops {}",
                        t.id,
                        t.class,
                        t.x,
                        t.y,
                        t.yaw.to_degrees(),
                        stops.len()
                    );
                }
                if blocker {
                    if let Some(p) = maneuver::plan_pass(&ctx, i, [e.x, e.y]) {
                        self.lateral = Lateral::Pass(p);
                        offset = self.lateral.offset(&ctx, now);
                        haz = scan(&self.lateral, &offset);
                    } else if !slow_mover {
                        // Wait far enough back to have room to pull out later (a mover is
                        // followed as usual).
                        for s in haz.stops.iter_mut() {
                            if s.why == Why::Leader(t.id) {
                                s.s0 = s.s0.max(7.0);
                            }
                        }
                    }
                } else if t.speed() < MOVING_MPS
                    && (t.is_static_prop() || still)
                    && gap < 20.0
                    && t.class != ActorClass::Pedestrian
                {
                    // Not to be passed (a junction ahead, a queue, a light), but standing
                    // outside the lane and only sticking into it: nudge by within the lane.
                    if let Some(p) = maneuver::plan_nudge(&ctx, i, [e.x, e.y]) {
                        if debug_on() {
                            eprintln!("expert nudge past {} by {:.2} m", t.id, p.shift);
                        }
                        self.lateral = Lateral::Pass(p);
                        offset = self.lateral.offset(&ctx, now);
                        haz = scan(&self.lateral, &offset);
                    }
                }
            }
        }
        stops.append(&mut haz.stops);
        // Last line of defence: anything in the box the ego sweeps in the next half second
        // along its actual heading.
        if let Some(id) = about_to_hit(&tracks, [e.x, e.y, e.yaw_deg], v, hl, hw) {
            stops.push(Stop {
                gap: 0.0,
                v_lead: 0.0,
                s0: 0.0,
                headway_s: 0.0,
                why: Why::Leader(id),
            });
        }
        // Deadlock breaker: traffic that stands because moving would touch the ego waits for
        // it. After a while, creep past a standing actor the ego does not quite touch.
        if obs.block_time_s > CREEP_AFTER_S {
            for st in stops.iter_mut() {
                let Why::Leader(id) = st.why else { continue };
                let Some(t) = tracks.iter().find(|t| t.id == id) else {
                    continue;
                };
                if st.gap < 2.0 && t.speed() < MOVING_MPS {
                    // Either along the heading or along the path (where the steering
                    // takes it), the first half metre must be clear.
                    let path_yaw = path.pose_at(ego.s, offset.at(ego.s)).1.to_degrees();
                    let clear = |yaw: f64| {
                        about_to_hit(
                            std::slice::from_ref(t),
                            [e.x, e.y, yaw],
                            0.0,
                            hl - 0.4,
                            hw - 0.1,
                        )
                        .is_none()
                    };
                    if clear(e.yaw_deg) || clear(path_yaw) {
                        *st = Stop {
                            gap: 3.0,
                            v_lead: 0.0,
                            s0: 2.5,
                            headway_s: 0.0,
                            why: st.why,
                        };
                    }
                }
            }
        }
        // The end of the route: stop with the centre 3 m past the last point (the
        // Leaderboard counts the route complete once the last points are passed).
        if let Some(end) = path.route_end_s {
            stops.push(Stop {
                gap: end + 3.0 - ego.s,
                v_lead: 0.0,
                s0: 0.0,
                headway_s: 0.0,
                why: Why::EndOfRoute,
            });
        }

        // Target speed and acceleration.
        let mut v_target = v_curve;
        if let Lateral::Pass(p) = &self.lateral {
            v_target = v_target.min(p.speed_cap());
        }
        if matches!(self.lateral, Lateral::Aside { .. }) && offset.at(ego.s + 5.0) > 0.0 {
            // Hugging the lane edge: slow, so the emergency vehicle gets by.
            v_target = v_target.min(4.0);
        }
        if let Some(cap) = self.stop_signs.speed_cap_mps {
            v_target = v_target.min(cap);
        }
        ego.v_go = v_target;
        let mut limited_by = None;
        let mut accel_cap = f64::INFINITY;
        for s in &stops {
            let a = s.allowed_speed();
            if a < v_target {
                v_target = a;
                limited_by = Some(s.why);
            }
            let r = s.required_accel(v);
            if r < -COMFORT_DECEL {
                accel_cap = accel_cap.min(r);
            }
        }
        // Back-off: stopped nose to nose with a standing actor that is not queued ahead in
        // the ego's direction (a car turning across, an oncoming car that waits because the
        // ego stands in its way), neither can go forward: reverse a few metres to give it
        // room, at most twice per actor.
        if self.back_off.is_none() && obs.block_time_s > BACK_OFF_AFTER_S {
            if let Some(Why::Leader(id)) = limited_by {
                let gap = stops
                    .iter()
                    .filter(|s| s.why == Why::Leader(id))
                    .map(|s| s.gap)
                    .fold(f64::INFINITY, f64::min);
                let done = self.back_offs.get(&id).copied().unwrap_or(0);
                let across = tracks.iter().find(|t| t.id == id).is_some_and(|t| {
                    t.speed() < MOVING_MPS
                        && path::wrap_pi(t.yaw - e.yaw_deg.to_radians()).abs() > 35f64.to_radians()
                });
                if across
                    && gap < 8.0
                    && done < BACK_OFF_MAX
                    && rear_clear(&tracks, [e.x, e.y, e.yaw_deg], hl, hw, BACK_OFF_M + 1.5)
                {
                    self.back_offs.insert(id, done + 1);
                    self.back_off = Some(([e.x, e.y], now));
                    // Met while passing (oncoming traffic that waits for the ego to leave
                    // its lane): give the pass up and merge back once backed off.
                    if matches!(self.lateral, Lateral::Pass(_)) {
                        self.lateral = Lateral::Return;
                    }
                }
            }
        }
        if let Some((p0, t0)) = self.back_off {
            let moved = (e.x - p0[0]).hypot(e.y - p0[1]);
            if moved >= BACK_OFF_M
                || now - t0 > 8.0
                || !rear_clear(&tracks, [e.x, e.y, e.yaw_deg], hl, hw, 1.0)
            {
                self.back_off = None;
            } else {
                // Straight back at walking pace (`speed_mps` is negative in reverse).
                let throttle = if -e.speed_mps < 1.0 { 0.3 } else { 0.0 };
                self.last = Decision {
                    target_speed_mps: 0.0,
                    limited_by,
                    offset_m: offset.at(ego.s),
                    passing: matches!(self.lateral, Lateral::Pass(_)),
                    aside: matches!(self.lateral, Lateral::Aside { .. }),
                    backing: true,
                };
                return Control {
                    throttle,
                    steer: 0.0,
                    brake: 0.0,
                    hand_brake: false,
                    reverse: true,
                };
            }
        }
        let mut accel = (SPEED_GAIN * (v_target - v)).clamp(-params.max_brake_mps2, MAX_ACCEL);
        accel = accel.min(accel_cap.max(-params.max_brake_mps2));
        // Hold (full brake) once stopping is all that is left, or when a stop is due now.
        let due_now = stops.iter().any(|s| s.gap - s.s0 <= 0.1 && s.v_lead == 0.0);
        let hold = v_target < 0.05 && (v < 0.5 || due_now);
        let (throttle, brake) = control::longitudinal(params, v, accel, hold);

        // Steering: pure pursuit on the shifted path.
        let look = (2.5 + 0.55 * v).clamp(3.0, 15.0);
        let s_t = ego.s + look;
        let (target, _) = path.pose_at(s_t, offset.at(s_t));
        let steer = control::pure_pursuit(params, [e.x, e.y, e.yaw_deg.to_radians()], target);

        self.last = Decision {
            target_speed_mps: v_target,
            limited_by,
            offset_m: offset.at(ego.s),
            passing: matches!(self.lateral, Lateral::Pass(_)),
            aside: matches!(self.lateral, Lateral::Aside { .. }),
            backing: false,
        };
        if debug_on() && (now * 20.0).round() as i64 % 10 == 0 {
            eprintln!(
                "expert t {now:.1} at ({:.1}, {:.1}) s {:.1} l {:.2} v {v:.1} target {v_target:.1} by {limited_by:?} lat {} {dbg_note}",
                e.x,
                e.y,
                ego.s,
                ego.l,
                match &self.lateral {
                    Lateral::Lane => "lane",
                    Lateral::Pass(p) if p.moving() => "pass-moving",
                    Lateral::Pass(_) => "pass",
                    Lateral::Aside { .. } => "aside",
                    Lateral::Return => "return",
                }
            );
        }
        Control {
            throttle,
            steer,
            brake,
            hand_brake: false,
            reverse: false,
        }
    }
}
