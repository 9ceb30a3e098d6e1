//! A pedestrian stepping out from behind something at the roadside, `distance` ahead of the
//! trigger point: `DynamicObjectCrossing` (behind a prop on the sidewalk) and
//! `ParkingCrossingPedestrian` (from behind a parked car).
//!
//! As scenario_runner's `object_crash_vehicle.py` (leaderboard-2.0): the blocker stands from
//! setup on; at the trigger the walker appears beside it; it starts when the ego would reach
//! the collision point (the driving-lane point level with the walker) within the reaction
//! time or is within 6 m of it, crosses at 2 m/s, is removed with the blocker after the
//! crossing, and the scenario ends once the ego has driven 40 m more. Not blocking. At the
//! trigger, background traffic on the route up to `distance` + 10 m (+ 15 m for the
//! parking version) is removed (`LeaveSpaceInFront`).

use super::sequence::{CrossingPlan, CrossingSequence};
use super::sides::{blocker_extent, pick_car, pick_walker, towards_sidewalk, WALKER};
use crate::scenario::junctions::geometry::clear_route_ahead;
use crate::scenario::support::{ahead, param_f64, param_side, trigger_waypoint, Side};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use priboot_map::{LaneType, Waypoint};
use priboot_routes::ScenarioConfig;

/// Walker speed, m/s.
const WALKER_SPEED_MPS: f64 = 2.0;
/// ParkingCrossingPedestrian's walk (one lane, one direction road), m.
const PARKING_WALK_M: f64 = 8.0;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// DynamicObjectCrossing: a prop (or vehicle) on the sidewalk.
    Prop,
    /// ParkingCrossingPedestrian: a parked car one lane to the side.
    Parked,
}

/// Everything placed at setup.
#[derive(Clone, Debug)]
struct Layout {
    walker_pose: [f64; 4],
    plan: CrossingPlan,
}

pub struct SideCrossing {
    kind: Kind,
    distance_m: f64,
    side: Side,
    angle_deg: f64,
    blocker_model: String,
    reaction_s: f64,
    layout: Option<Layout>,
    blocker: Option<u64>,
    walker: Option<u64>,
    sequence: CrossingSequence,
}

/// `crossing_angle`, checked as scenario_runner does (|angle| <= 90).
fn crossing_angle(cfg: &ScenarioConfig) -> Result<f64, ScenarioError> {
    let a = param_f64(cfg, "crossing_angle", 0.0)?;
    if a.abs() > 90.0 {
        return Err(ScenarioError::bad_parameter(
            cfg,
            "crossing_angle",
            format!("must be within -90..90 degrees for the walker to cross, got {a}"),
        ));
    }
    Ok(a)
}

impl SideCrossing {
    pub fn dynamic_object(cfg: &ScenarioConfig) -> Result<SideCrossing, ScenarioError> {
        let angle = crossing_angle(cfg)?;
        let model = match cfg.param("blocker_model") {
            None => "static.prop.vendingmachine".to_string(),
            Some(v) => v.as_str().map(str::to_string).ok_or_else(|| {
                ScenarioError::bad_parameter(cfg, "blocker_model", format!("not text: {v:?}"))
            })?,
        };
        Ok(SideCrossing {
            kind: Kind::Prop,
            distance_m: param_f64(cfg, "distance", 12.0)?,
            side: param_side(cfg, Side::Right)?,
            angle_deg: angle,
            blocker_model: model,
            reaction_s: 2.1 + 0.1 * (angle / 5.0).floor(),
            layout: None,
            blocker: None,
            walker: None,
            sequence: CrossingSequence::default(),
        })
    }

    pub fn parking(cfg: &ScenarioConfig) -> Result<SideCrossing, ScenarioError> {
        let angle = crossing_angle(cfg)?;
        Ok(SideCrossing {
            kind: Kind::Parked,
            distance_m: param_f64(cfg, "distance", 12.0)?,
            side: param_side(cfg, Side::Right)?,
            angle_deg: angle,
            blocker_model: String::new(),
            reaction_s: 2.15 + 0.1 * (angle / 5.0).floor(),
            layout: None,
            blocker: None,
            walker: None,
            sequence: CrossingSequence::default(),
        })
    }

    /// Heading of a walker crossing from `side` towards the road, turned by the crossing
    /// angle (scenario_runner: lane yaw + 270 − angle on the right, mirrored on the left).
    fn walker_heading(&self, lane_yaw: f64) -> f64 {
        lane_yaw - self.side.sign() * (90.0 + self.angle_deg)
    }

    /// The walker standing at `w` facing `heading`, to walk `walk_m` across `collision`.
    fn layout_at(&self, w: [f64; 3], heading: f64, walk_m: f64, collision: [f64; 3]) -> Layout {
        Layout {
            walker_pose: [w[0], w[1], w[2], heading],
            plan: CrossingPlan {
                collision: [collision[0], collision[1]],
                reaction_s: self.reaction_s,
                heading_deg: heading,
                speed_mps: WALKER_SPEED_MPS,
                walk_m,
            },
        }
    }
}

/// `p` moved `lateral_m` to the right of heading `yaw` (left if negative).
fn shifted(p: [f64; 3], yaw: f64, lateral_m: f64) -> [f64; 3] {
    let (s, c) = yaw.to_radians().sin_cos();
    [p[0] - s * lateral_m, p[1] + c * lateral_m, p[2]]
}

/// `p` moved `metres` along heading `yaw`.
fn forward(p: [f64; 3], yaw: f64, metres: f64) -> [f64; 3] {
    let (s, c) = yaw.to_radians().sin_cos();
    [p[0] + c * metres, p[1] + s * metres, p[2]]
}

fn loc3(wp: &Waypoint) -> [f64; 3] {
    let l = wp.location();
    [l.x, l.y, l.z]
}

impl Scenario for SideCrossing {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config;
        let map = ctx.world.map();
        let start = trigger_waypoint(map, cfg)?;
        let sign = self.side.sign();
        let (blocker_id, blocker_ext, blocker_pose, layout) = match self.kind {
            Kind::Prop => {
                let collision = ahead(map, &start, self.distance_m).ok_or_else(|| {
                    ScenarioError::setup(cfg, "no lane `distance` ahead of the trigger")
                })?;
                let yaw = collision.transform.rotation.yaw;
                let side_wp = towards_sidewalk(map, &collision, self.side);
                // Off a sidewalk, step 1.5 m further out (scenario_runner's `k`).
                let on_sidewalk = side_wp.lane_type == LaneType::SIDEWALK;
                let base = if on_sidewalk {
                    loc3(&side_wp)
                } else {
                    shifted(loc3(&side_wp), yaw, sign * 1.5)
                };
                let model = self.blocker_model.clone();
                let ext = blocker_extent(&model);
                let blocker_yaw = if model.starts_with("vehicle.") {
                    yaw
                } else {
                    yaw + sign * 90.0
                };
                // The walker waits just past the blocker, hidden from the approaching ego.
                let w = forward(base, yaw, ext[0] + 0.5);
                let w = if on_sidewalk {
                    w
                } else {
                    shifted(w, yaw, sign * -0.3)
                };
                let c = loc3(&collision);
                let walk = 2.0 * (w[0] - c[0]).hypot(w[1] - c[1]);
                let heading = self.walker_heading(yaw);
                (
                    model,
                    ext,
                    [base[0], base[1], base[2], blocker_yaw],
                    self.layout_at(w, heading, walk, c),
                )
            }
            Kind::Parked => {
                let blocker_wp = ahead(map, &start, self.distance_m).ok_or_else(|| {
                    ScenarioError::setup(cfg, "no lane `distance` ahead of the trigger")
                })?;
                let yaw = blocker_wp.transform.rotation.yaw;
                let (model, ext) = pick_car(ctx.rng);
                let b = shifted(loc3(&blocker_wp), yaw, sign * blocker_wp.lane_width);
                let walker_wp = ahead(map, &blocker_wp, ext[0] + 0.5).ok_or_else(|| {
                    ScenarioError::setup(cfg, "no lane past the parked car for the walker")
                })?;
                let wyaw = walker_wp.transform.rotation.yaw;
                let w = shifted(loc3(&walker_wp), wyaw, sign * walker_wp.lane_width);
                let heading = self.walker_heading(wyaw);
                let c = loc3(&walker_wp);
                (
                    model.to_string(),
                    ext,
                    [b[0], b[1], b[2], yaw],
                    self.layout_at(w, heading, PARKING_WALK_M, c),
                )
            }
        };
        let id = ctx
            .world
            .spawn_scripted(ctx.id, &blocker_id, blocker_ext, blocker_pose, true);
        self.blocker = Some(id);
        self.layout = Some(layout);
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let Some(layout) = self.layout.clone() else {
            return Status::Done;
        };
        if self.walker.is_none() {
            // LeaveSpaceInFront: distance + 10 m (DynamicObjectCrossing), + 15 m (parking).
            let extra = match self.kind {
                Kind::Prop => 10.0,
                Kind::Parked => 15.0,
            };
            let ahead_m = self.distance_m + extra;
            clear_route_ahead(ctx.world, ctx.route, ctx.route_index, ahead_m);
            let w = ctx.world.spawn_scripted(
                ctx.id,
                pick_walker(ctx.rng),
                WALKER,
                layout.walker_pose,
                true,
            );
            self.walker = Some(w);
        }
        self.sequence
            .tick(ctx, &layout.plan, self.walker, self.blocker)
    }

    fn blocking(&self) -> bool {
        false
    }

    fn phase(&self) -> &str {
        self.sequence.phase()
    }
}
