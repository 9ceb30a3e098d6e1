//! Turns the plan (`layout::Grid`) into OpenDRIVE records: streets, ring corners, junctions with
//! a connecting road per permitted movement, traffic lights / stop signs with their references,
//! speed-limit signs and crosswalks. Every constructed curve is checked to close on its target.

use crate::geom::{angle_diff, end_pose, quarter_turn, s_curve, Pose, Prim};
use crate::layout::{
    street_span, Control, Dir, Grid, CORNER_RADIUS_M, DIRS, JUNCTION_LEAD_M, S_CURVE_FILL,
};
use crate::model::*;
use crate::profile::{Profile, CURB_W};
use crate::spec::TownGenError;
use std::f64::consts::FRAC_PI_2;

/// Counts of what was generated, for the CLI summary and the tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TownSummary {
    pub size_m: f64,
    /// All roads: streets + ring corners + junction connecting roads.
    pub roads: usize,
    pub streets: usize,
    /// Connecting roads for driving (every permitted movement).
    pub connecting_roads: usize,
    /// Junction roads that carry only a curb and sidewalk (the far side of a T-junction).
    pub walkway_roads: usize,
    pub junctions: usize,
    pub signalised_junctions: usize,
    pub stop_junctions: usize,
    pub traffic_lights: usize,
    pub stop_signs: usize,
    pub speed_signs: usize,
    pub crosswalks: usize,
    /// Total length of driving lanes (lane centre lines), km.
    pub driving_lane_km: f64,
    /// Size of the OpenDRIVE text, bytes.
    pub bytes: usize,
}

#[derive(Clone, Copy)]
struct ArmRef {
    road: usize,
    contact: Contact,
}

/// One connecting road's worth of movement out of an arm.
struct Movement {
    exit: Dir,
    turn: Turn,
    /// (incoming lane, outgoing lane) by lane index, 1 = innermost.
    lanes: Vec<(i32, i32)>,
    /// Carries the curb band and sidewalk round the corner (outermost right turn).
    corner: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Turn {
    Straight,
    Right,
    Left,
}

struct Builder<'a> {
    g: &'a Grid,
    net: Network,
    next_id: u64,
    arms: Vec<[Option<ArmRef>; 4]>,
    sum: TownSummary,
}

const CLOSE_TOL_M: f64 = 1e-6;

fn check_close(what: &str, got: Pose, want: Pose) -> Result<(), TownGenError> {
    let d = (got.x - want.x).hypot(got.y - want.y);
    let dh = angle_diff(got.hdg, want.hdg).abs();
    if d > CLOSE_TOL_M || dh > 1e-9 {
        return Err(TownGenError::Geometry(format!(
            "{what}: ends at ({:.6}, {:.6}, {:.9}) instead of ({:.6}, {:.6}, {:.9})",
            got.x, got.y, got.hdg, want.x, want.y, want.hdg
        )));
    }
    Ok(())
}

/// Lanes of one side of a street (ids `sign` * 1, 2, ...), no links yet.
fn street_side(p: &Profile, sign: i32) -> Vec<Lane> {
    let mut lanes = Vec::new();
    let lane = |idx: i32, ty, w, mark| Lane {
        id: sign * idx,
        ty,
        width_a: w,
        width_b: 0.0,
        mark,
        pred: None,
        succ: None,
    };
    for k in 1..=p.lanes as i32 {
        let mark = if k == p.lanes as i32 {
            Mark::EDGE
        } else {
            Mark::LANE
        };
        lanes.push(lane(k, LaneType::Driving, p.lane_w, mark));
    }
    if let Some(k) = p.parking_index() {
        lanes.push(lane(k, LaneType::Parking, p.parking_w, Mark::NONE));
    }
    lanes.push(lane(p.curb_index(), LaneType::Shoulder, CURB_W, Mark::CURB));
    lanes.push(lane(
        p.sidewalk_index(),
        LaneType::Sidewalk,
        p.sidewalk_w,
        Mark::NONE,
    ));
    lanes
}

fn center_mark(p: &Profile) -> Mark {
    if p.lanes == 1 {
        Mark::CENTER_SINGLE
    } else {
        Mark::CENTER_DOUBLE
    }
}

/// Lane id on a street of the `k`-th lane (1 = innermost) carrying traffic *into* the node the
/// street touches with `contact`, and of the one carrying traffic *out of* it.
fn in_lane(contact: Contact, k: i32) -> i32 {
    match contact {
        Contact::End => -k,
        Contact::Start => k,
    }
}
fn out_lane(contact: Contact, k: i32) -> i32 {
    -in_lane(contact, k)
}

/// Length of a lane's centre line: each primitive scaled by (1 - curvature * offset).
fn lane_center_length(prims: &[Prim], offset: f64) -> f64 {
    prims
        .iter()
        .map(|p| p.length() * (1.0 - p.curvature() * offset))
        .sum()
}

fn driving_length(road: &Road) -> f64 {
    let mut total = 0.0;
    for (side, sign) in [(&road.left, 1.0), (&road.right, -1.0)] {
        let mut inner = 0.0;
        for lane in side {
            let w = lane.width_a + 0.5 * lane.width_b * road.length();
            if lane.ty == LaneType::Driving {
                total += lane_center_length(&road.prims, sign * (inner + 0.5 * w));
            }
            inner += w;
        }
    }
    total
}

impl<'a> Builder<'a> {
    fn id(&mut self) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    fn push_road(&mut self, road: Road) -> usize {
        self.net.roads.push(road);
        self.net.roads.len() - 1
    }

    fn street(&mut self, a: usize, along_row: bool) -> Result<(), TownGenError> {
        let g = self.g;
        let (d_start, d_end, b, prof, label) = if along_row {
            (Dir::E, Dir::W, a + 1, g.rows[a / g.nc], "Row")
        } else {
            (Dir::N, Dir::S, a + g.nc, g.cols[a % g.nc], "Column")
        };
        let (sx, sy) = g.mouth(a, d_start);
        let start = Pose::new(sx, sy, d_start.angle());
        let (du, dv) = street_span(g, a, along_row);
        let (prims, _) = s_curve(du, dv, S_CURVE_FILL);
        let (ex, ey) = g.mouth(b, d_end);
        let id = self.id();
        let name = format!(
            "{label} street {}.{}-{}.{}",
            a / g.nc,
            a % g.nc,
            b / g.nc,
            b % g.nc
        );
        check_close(
            &name,
            end_pose(start, &prims),
            Pose::new(ex, ey, d_start.angle()),
        )?;
        let road = Road {
            id,
            name,
            junction: -1,
            start,
            prims,
            pred: None,
            succ: None,
            speed_kmh: prof.speed_kmh,
            center_mark: center_mark(&prof),
            lane_offset: 0.0,
            left: street_side(&prof, 1),
            right: street_side(&prof, -1),
            signals: Vec::new(),
            refs: Vec::new(),
            crosswalks: Vec::new(),
        };
        let idx = self.push_road(road);
        self.arms[a][d_start as usize] = Some(ArmRef {
            road: idx,
            contact: Contact::Start,
        });
        self.arms[b][d_end as usize] = Some(ArmRef {
            road: idx,
            contact: Contact::End,
        });
        self.sum.streets += 1;
        Ok(())
    }

    fn set_street_link(&mut self, arm: ArmRef, link: LinkTo) {
        let road = &mut self.net.roads[arm.road];
        match arm.contact {
            Contact::Start => road.pred = Some(link),
            Contact::End => road.succ = Some(link),
        }
    }

    fn set_street_lane_link(&mut self, arm: ArmRef, lane: i32, other: i32) {
        if let Some(l) = self.net.roads[arm.road].lane_mut(lane) {
            match arm.contact {
                Contact::Start => l.pred = Some(other),
                Contact::End => l.succ = Some(other),
            }
        }
    }

    /// Ring corner: a quarter arc joining the node's two arms as an ordinary road.
    fn corner(&mut self, n: usize) -> Result<(), TownGenError> {
        let g = self.g;
        let present: Vec<Dir> = DIRS.iter().copied().filter(|&d| g.has_arm(n, d)).collect();
        let (x, y) = (present[0], present[1]);
        let (ax, ay) = (self.arms[n][x as usize], self.arms[n][y as usize]);
        let (Some(ax), Some(ay)) = (ax, ay) else {
            return Err(TownGenError::Geometry(format!(
                "corner node {n} lacks a street"
            )));
        };
        let prof = *g.arm_profile(n, x);
        let (mx, my) = g.mouth(n, x);
        let start = Pose::new(mx, my, x.opposite().angle());
        let turn = angle_diff(start.hdg, y.angle());
        let r = CORNER_RADIUS_M;
        let prims = vec![Prim::Arc {
            length: r * FRAC_PI_2,
            curvature: turn.signum() / r,
        }];
        let (ex, ey) = g.mouth(n, y);
        let id = self.id();
        let name = format!("Ring corner {}.{}", n / g.nc, n % g.nc);
        check_close(&name, end_pose(start, &prims), Pose::new(ex, ey, y.angle()))?;
        let mut left = street_side(&prof, 1);
        let mut right = street_side(&prof, -1);
        // The corner leaves X backwards (its left side is X's right side when X starts here)
        // and leaves along Y (same side as Y when Y starts here).
        let flip_x = if ax.contact == Contact::Start { -1 } else { 1 };
        let flip_y = if ay.contact == Contact::Start { 1 } else { -1 };
        for lane in left.iter_mut().chain(right.iter_mut()) {
            lane.pred = Some(lane.id * flip_x);
            lane.succ = Some(lane.id * flip_y);
        }
        let ids: Vec<i32> = left.iter().chain(right.iter()).map(|l| l.id).collect();
        let road = Road {
            id,
            name,
            junction: -1,
            start,
            prims,
            pred: Some(LinkTo::Road {
                id: self.net.roads[ax.road].id,
                contact: ax.contact,
            }),
            succ: Some(LinkTo::Road {
                id: self.net.roads[ay.road].id,
                contact: ay.contact,
            }),
            speed_kmh: prof.speed_kmh,
            center_mark: center_mark(&prof),
            lane_offset: 0.0,
            left: std::mem::take(&mut left),
            right: std::mem::take(&mut right),
            signals: Vec::new(),
            refs: Vec::new(),
            crosswalks: Vec::new(),
        };
        self.push_road(road);
        self.set_street_link(
            ax,
            LinkTo::Road {
                id,
                contact: Contact::Start,
            },
        );
        self.set_street_link(
            ay,
            LinkTo::Road {
                id,
                contact: Contact::End,
            },
        );
        for l in ids {
            self.set_street_lane_link(ax, l * flip_x, l);
            self.set_street_lane_link(ay, l * flip_y, l);
        }
        Ok(())
    }

    /// A junction: one connecting road per (incoming arm, other arm), its connections, the
    /// control signals of each approach and the crosswalks.
    fn junction(&mut self, n: usize) -> Result<(), TownGenError> {
        let g = self.g;
        let jid = self.id();
        let mut junction = Junction {
            id: jid,
            connections: Vec::new(),
            controllers: Vec::new(),
        };
        let present: Vec<Dir> = DIRS.iter().copied().filter(|&d| g.has_arm(n, d)).collect();
        for &d in &present {
            let arm = self.arms[n][d as usize].ok_or_else(|| {
                TownGenError::Geometry(format!("junction node {n} lacks its {d:?} street"))
            })?;
            self.set_street_link(arm, LinkTo::Junction(jid));
        }
        let control = g.control[n];
        let mut sequence = 0;
        for &a in &present {
            let arm_a = self.arms[n][a as usize].expect("checked above");
            let pa = *g.arm_profile(n, a);
            // The approach's control signal, on the street just before the junction.
            let sign_id = match control {
                Control::Signals => Some((self.id(), true)),
                Control::Stop(mask) if mask & (1 << a as u8) != 0 => Some((self.id(), false)),
                _ => None,
            };
            if let Some((sid, light)) = sign_id {
                let street = &mut self.net.roads[arm_a.road];
                let len = street.length();
                let side = pa.half_width() - 0.5 * pa.sidewalk_w;
                let (s, t, orientation) = match arm_a.contact {
                    Contact::End => (len - 0.5, -side, "-"),
                    Contact::Start => (0.5, side, "+"),
                };
                street.signals.push(if light {
                    Signal {
                        id: sid,
                        name: "Signal_3Light_Post01".into(),
                        s,
                        t,
                        orientation,
                        dynamic: true,
                        kind: "1000001",
                        value: -1.0,
                        unit: None,
                        z_offset: 0.0,
                        height: 1.16,
                        width: 0.52,
                        validity: (0, 0),
                    }
                } else {
                    Signal {
                        id: sid,
                        name: "Sign_Stop".into(),
                        s,
                        t,
                        orientation,
                        dynamic: false,
                        kind: "206",
                        value: -1.0,
                        unit: None,
                        z_offset: 2.4,
                        height: 1.0,
                        width: 0.97,
                        validity: (0, 0),
                    }
                });
                if light {
                    let cid = self.id();
                    self.net.controllers.push(Controller {
                        id: cid,
                        sequence,
                        signal: sid,
                    });
                    junction.controllers.push((cid, sequence));
                    sequence += 1;
                    self.sum.traffic_lights += 1;
                } else {
                    self.sum.stop_signs += 1;
                }
            }
            let has_straight = present.contains(&a.opposite());
            for mv in movements(g, n, a, &present) {
                let arm_b = self.arms[n][mv.exit as usize].expect("checked above");
                let conn = self.connecting_road(n, jid, (a, arm_a), arm_b, &mv)?;
                let (turn, lanes) = (mv.turn, &mv.lanes);
                let cidx = self.push_road(conn);
                let road = &mut self.net.roads[cidx];
                let k = road
                    .right
                    .iter()
                    .filter(|l| l.ty == LaneType::Driving)
                    .count() as i32;
                if let Some((sid, _)) = sign_id {
                    road.refs.push(SignalRef {
                        id: sid,
                        s: 0.6,
                        t: 0.0,
                        orientation: "-",
                        validity: (-k, -1),
                    });
                }
                // One crosswalk per arm, on a road whose reference line starts on the street's
                // centre line and runs straight for the lead: the straight road, else the left
                // turn from the innermost lane.
                let carries_crosswalk = if has_straight {
                    turn == Turn::Straight
                } else {
                    turn == Turn::Left && lanes[0].0 == 1
                };
                if g.crosswalks[n] && carries_crosswalk {
                    let cw = self.id();
                    let road = &mut self.net.roads[cidx];
                    road.crosswalks.push(Crosswalk {
                        id: cw,
                        s: 0.5 * JUNCTION_LEAD_M + 0.5,
                        t: 0.0,
                        hdg: FRAC_PI_2,
                        length: 2.0 * pa.roadway_half_width(),
                        width: 3.0,
                    });
                    self.sum.crosswalks += 1;
                }
                let road = &self.net.roads[cidx];
                let lane_links = road
                    .right
                    .iter()
                    .filter_map(|l| l.pred.map(|p| (p, l.id)))
                    .collect();
                junction.connections.push(Connection {
                    id: junction.connections.len() as u32,
                    incoming: self.net.roads[arm_a.road].id,
                    connecting: road.id,
                    lane_links,
                });
                self.sum.connecting_roads += 1;
            }
        }
        if present.len() == 3 {
            self.far_side_walkway(n, jid, &present, &mut junction)?;
        }
        match control {
            Control::Signals => self.sum.signalised_junctions += 1,
            Control::Stop(_) => self.sum.stop_junctions += 1,
            Control::Corner => {}
        }
        self.net.junctions.push(junction);
        Ok(())
    }

    /// At a T-junction the side facing the stem has no corner: a junction road carrying only
    /// the curb strip and sidewalk straight across keeps that sidewalk continuous.
    fn far_side_walkway(
        &mut self,
        n: usize,
        jid: u64,
        present: &[Dir],
        junction: &mut Junction,
    ) -> Result<(), TownGenError> {
        let g = self.g;
        let Some(missing) = DIRS.iter().copied().find(|d| !present.contains(d)) else {
            return Ok(());
        };
        // Enter on the through arm from which the missing arm lies to the right.
        let Some(a) = present.iter().copied().find(|&a| {
            present.contains(&a.opposite())
                && angle_diff(a.opposite().angle(), missing.angle()) < 0.0
        }) else {
            return Err(TownGenError::Geometry(format!(
                "T-junction {jid} has no through street"
            )));
        };
        let b = a.opposite();
        let (arm_a, arm_b) = match (self.arms[n][a as usize], self.arms[n][b as usize]) {
            (Some(x), Some(y)) => (x, y),
            _ => {
                return Err(TownGenError::Geometry(format!(
                    "T-junction {jid} lacks a street"
                )))
            }
        };
        let p = *g.arm_profile(n, a);
        let (mx, my) = g.mouth(n, a);
        let (bx, by) = g.mouth(n, b);
        let start = Pose::new(mx, my, a.opposite().angle());
        let (du, _) = start.to_local(bx, by);
        let prims = vec![Prim::Line { length: du }];
        let name = format!("Junction {jid} walkway {a:?} to {b:?}");
        check_close(&name, end_pose(start, &prims), Pose::new(bx, by, b.angle()))?;
        let (ca, cb) = (arm_a.contact, arm_b.contact);
        let lane = |id, ty, w, idx: i32| Lane {
            id,
            ty,
            width_a: w,
            width_b: 0.0,
            mark: Mark::NONE,
            pred: Some(in_lane(ca, idx)),
            succ: Some(out_lane(cb, idx)),
        };
        let right = vec![
            lane(-1, LaneType::Shoulder, CURB_W, p.curb_index()),
            lane(-2, LaneType::Sidewalk, p.sidewalk_w, p.sidewalk_index()),
        ];
        let id = self.id();
        let lane_links = right
            .iter()
            .filter_map(|l| l.pred.map(|q| (q, l.id)))
            .collect();
        junction.connections.push(Connection {
            id: junction.connections.len() as u32,
            incoming: self.net.roads[arm_a.road].id,
            connecting: id,
            lane_links,
        });
        let road = Road {
            id,
            name,
            junction: jid as i64,
            start,
            prims,
            pred: Some(LinkTo::Road {
                id: self.net.roads[arm_a.road].id,
                contact: ca,
            }),
            succ: Some(LinkTo::Road {
                id: self.net.roads[arm_b.road].id,
                contact: cb,
            }),
            speed_kmh: p.speed_kmh,
            center_mark: Mark::NONE,
            // The curb starts where the street's parking (or outer driving) lane ends.
            lane_offset: -(p.lanes as f64 * p.lane_w + p.parking_w),
            left: Vec::new(),
            right,
            signals: Vec::new(),
            refs: Vec::new(),
            crosswalks: Vec::new(),
        };
        self.push_road(road);
        self.sum.walkway_roads += 1;
        Ok(())
    }

    fn connecting_road(
        &mut self,
        n: usize,
        jid: u64,
        (a, arm_a): (Dir, ArmRef),
        arm_b: ArmRef,
        mv: &Movement,
    ) -> Result<Road, TownGenError> {
        let g = self.g;
        let (b, turn, lanes, corner) = (mv.exit, mv.turn, &mv.lanes, mv.corner);
        let (pa, pb) = (*g.arm_profile(n, a), *g.arm_profile(n, b));
        let (mx, my) = g.mouth(n, a);
        let (bx, by) = g.mouth(n, b);
        // The reference line runs along the inner edge of the first lane carried (the centre
        // line for straight roads and turns from the innermost lane).
        let (k_in, k_out) = lanes[0];
        let o_in = (k_in - 1) as f64 * pa.lane_w;
        let o_out = (k_out - 1) as f64 * pb.lane_w;
        let start = Pose::new(mx, my, a.opposite().angle()).offset_right(o_in);
        let target = Pose::new(bx, by, b.angle()).offset_right(o_out);
        let (du, dv) = start.to_local(target.x, target.y);
        let id = self.id();
        let name = format!("Junction {jid} {a:?}{k_in} to {b:?}{k_out}");
        let prims = match turn {
            Turn::Straight => vec![Prim::Line { length: du }],
            _ => {
                quarter_turn(du, dv, JUNCTION_LEAD_M)
                    .ok_or_else(|| TownGenError::Geometry(format!("{name}: no room for the turn")))?
                    .0
            }
        };
        check_close(&name, end_pose(start, &prims), target)?;
        let len: f64 = prims.iter().map(Prim::length).sum();
        let (ca, cb) = (arm_a.contact, arm_b.contact);
        let lane = |id: i32, ty, w0: f64, w1: f64, pred, succ| Lane {
            id,
            ty,
            width_a: w0,
            width_b: (w1 - w0) / len,
            mark: Mark::NONE,
            pred,
            succ,
        };
        let mut right = Vec::new();
        for (i, &(k_in, k_out)) in lanes.iter().enumerate() {
            let id = -(i as i32 + 1);
            right.push(lane(
                id,
                LaneType::Driving,
                pa.lane_w,
                pb.lane_w,
                Some(in_lane(ca, k_in)),
                Some(out_lane(cb, k_out)),
            ));
        }
        if corner {
            // The corner carries the curb band (parking + curb strip) and the sidewalk round, so
            // the sidewalks of the two streets meet.
            let link_curb = |p: &Profile, lane_id: fn(Contact, i32) -> i32, c| {
                (!p.has_parking()).then(|| lane_id(c, p.curb_index()))
            };
            let base = -(right.len() as i32);
            right.push(lane(
                base - 1,
                LaneType::Shoulder,
                pa.parking_w + CURB_W,
                pb.parking_w + CURB_W,
                link_curb(&pa, in_lane, ca),
                link_curb(&pb, out_lane, cb),
            ));
            right.push(lane(
                base - 2,
                LaneType::Sidewalk,
                pa.sidewalk_w,
                pb.sidewalk_w,
                Some(in_lane(ca, pa.sidewalk_index())),
                Some(out_lane(cb, pb.sidewalk_index())),
            ));
        }
        Ok(Road {
            id,
            name,
            junction: jid as i64,
            start,
            prims,
            pred: Some(LinkTo::Road {
                id: self.net.roads[arm_a.road].id,
                contact: ca,
            }),
            succ: Some(LinkTo::Road {
                id: self.net.roads[arm_b.road].id,
                contact: cb,
            }),
            speed_kmh: pa.speed_kmh.min(pb.speed_kmh),
            center_mark: Mark::NONE,
            lane_offset: 0.0,
            left: Vec::new(),
            right,
            signals: Vec::new(),
            refs: Vec::new(),
            crosswalks: Vec::new(),
        })
    }

    /// Speed-limit signs at the start of each direction of every street.
    fn speed_signs(&mut self, street_count: usize) {
        for idx in 0..street_count {
            let n_left = self.net.roads[idx]
                .left
                .iter()
                .filter(|l| l.ty == LaneType::Driving)
                .count() as i32;
            let (a, b) = (self.id(), self.id());
            let road = &mut self.net.roads[idx];
            let len = road.length();
            let side: f64 = road.left.iter().map(|l| l.width_a).sum::<f64>()
                - 0.5 * road.left.last().map_or(0.0, |l| l.width_a);
            let at = (0.25 * len).min(5.0);
            let v = road.speed_kmh;
            let sign = |id, s, t, orientation, validity| Signal {
                id,
                name: format!("Speed_{v}"),
                s,
                t,
                orientation,
                dynamic: false,
                kind: "274",
                value: v as f64,
                unit: Some("km/h"),
                z_offset: 2.0,
                height: 0.8,
                width: 0.8,
                validity,
            };
            road.signals.push(sign(a, at, -side, "-", (-n_left, -1)));
            road.signals.push(sign(b, len - at, side, "+", (1, n_left)));
            self.sum.speed_signs += 2;
        }
    }
}

/// The movements out of arm `a`: (exit arm, turn, (in lane, out lane) pairs by lane index with
/// 1 = innermost, whether it carries the corner sidewalk). Every incoming lane gets at least one
/// movement, so no lane ends at a junction: with a straight-on arm all lanes go straight, the
/// innermost also turns left and the outermost right; at the stem of a T the inner half turns
/// left and the outer half right, each lane on its own one-lane road.
fn movements(g: &Grid, n: usize, a: Dir, present: &[Dir]) -> Vec<Movement> {
    let na = g.arm_profile(n, a).lanes as i32;
    let h_in = a.opposite().angle();
    let mut out = Vec::new();
    let straight = present.contains(&a.opposite());
    for &b in present {
        if b == a {
            continue;
        }
        let nb = g.arm_profile(n, b).lanes as i32;
        if b == a.opposite() {
            out.push(Movement {
                exit: b,
                turn: Turn::Straight,
                lanes: (1..=na).map(|k| (k, k)).collect(),
                corner: false,
            });
            continue;
        }
        let right = angle_diff(h_in, b.angle()) < 0.0;
        let ks: Vec<i32> = if straight || na == 1 {
            vec![if right { na } else { 1 }]
        } else {
            let split = (na + 1) / 2;
            if right {
                ((split + 1)..=na).collect()
            } else {
                (1..=split).collect()
            }
        };
        for k in ks {
            if right {
                let k_out = (nb - (na - k)).max(1);
                out.push(Movement {
                    exit: b,
                    turn: Turn::Right,
                    lanes: vec![(k, k_out)],
                    corner: k == na && k_out == nb,
                });
            } else {
                out.push(Movement {
                    exit: b,
                    turn: Turn::Left,
                    lanes: vec![(k, k.min(nb))],
                    corner: false,
                });
            }
        }
    }
    out
}

pub(crate) fn build(g: &Grid) -> Result<(Network, TownSummary), TownGenError> {
    let mut b = Builder {
        g,
        net: Network::default(),
        next_id: 1,
        arms: vec![[None; 4]; g.nr * g.nc],
        sum: TownSummary::default(),
    };
    for i in 0..g.nr {
        for j in 0..g.nc - 1 {
            if g.has_arm(g.node(i, j), Dir::E) {
                b.street(g.node(i, j), true)?;
            }
        }
    }
    for i in 0..g.nr - 1 {
        for j in 0..g.nc {
            if g.has_arm(g.node(i, j), Dir::N) {
                b.street(g.node(i, j), false)?;
            }
        }
    }
    let streets = b.net.roads.len();
    b.speed_signs(streets);
    for n in 0..g.nr * g.nc {
        if g.control[n] == Control::Corner {
            b.corner(n)?;
        } else {
            b.junction(n)?;
        }
    }
    b.sum.roads = b.net.roads.len();
    b.sum.junctions = b.net.junctions.len();
    b.sum.driving_lane_km = b.net.roads.iter().map(driving_length).sum::<f64>() / 1000.0;
    Ok((b.net, b.sum))
}
