//! HazardAtSideLane(TwoWays): slow bicycles near the right edge of the ego lane, which the
//! ego must follow or overtake (through the opposite lane in the TwoWays variant).
//!
//! As scenario_runner: the bicycles stand with the hand brake on until the scenario starts,
//! then ride `bicycle_drive_distance` metres at `bicycle_speed` km/h with a lateral offset of
//! 0.55 × lane_width / 2 and stop. The side traffic changes 5 s after the ego comes within
//! 50 m of the first bicycle. The scenario ends once the ego is in front of the last bicycle
//! and has driven 50 m more.

use super::super::support::{param_f64, trigger_waypoint};
use super::super::{Scenario, ScenarioCtx, ScenarioError, Status};
use super::common::{lane_run, move_forward, LaneRun};
use super::flow::ActorFlow;
use crate::traffic::VehicleScript;
use priboot_criteria::ScenarioHook;
use priboot_routes::ScenarioConfig;
use rand::Rng;

/// Bicycles spawned. The LB2.0 scenario_runner code spawns two (`bicycle_1`, `bicycle_2`),
/// each a random pick of the three models below.
pub const BICYCLES: usize = 2;
/// Their models.
pub const BICYCLE_MODELS: [&str; 3] = [
    "vehicle.bh.crossbike",
    "vehicle.diamondback.century",
    "vehicle.gazelle.omafiets",
];
/// Gap between consecutive bicycles, metres (`_obstacle_distance`).
const SPACING_M: f64 = 9.0;
/// Lateral offset, × lane_width / 2, to the right.
const OFFSET: f64 = 0.55;
const NEAR_M: f64 = 50.0;
const WAIT_S: f64 = 5.0;
const END_DISTANCE_M: f64 = 50.0;
const FLOW_UPSTREAM_M: f64 = 60.0;
const FLOW_LENGTH_M: f64 = 160.0;

#[derive(Clone, Debug)]
pub struct Params {
    pub two_ways: bool,
    pub distance_m: f64,
    pub speed_kmh: f64,
    pub bicycle_speed_kmh: f64,
    pub bicycle_drive_distance_m: f64,
    /// TwoWays: opposite-lane spawn distance, metres.
    pub frequency_m: f64,
}

impl Params {
    pub fn from_config(cfg: &ScenarioConfig, two_ways: bool) -> Result<Params, ScenarioError> {
        let p = Params {
            two_ways,
            distance_m: param_f64(cfg, "distance", 100.0)?,
            speed_kmh: param_f64(cfg, "speed", 60.0)?,
            bicycle_speed_kmh: param_f64(cfg, "bicycle_speed", 10.0)?,
            bicycle_drive_distance_m: param_f64(cfg, "bicycle_drive_distance", 50.0)?,
            frequency_m: param_f64(cfg, "frequency", 100.0)?,
        };
        for (name, v) in [
            ("distance", p.distance_m),
            ("bicycle_speed", p.bicycle_speed_kmh),
            ("bicycle_drive_distance", p.bicycle_drive_distance_m),
            ("frequency", p.frequency_m),
        ] {
            if v.is_nan() || v < 0.0 {
                return Err(ScenarioError::bad_parameter(cfg, name, "must be >= 0"));
            }
        }
        Ok(p)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Side {
    Approach,
    Waiting { until_s: f64 },
    Active,
}

struct Bicycle {
    id: u64,
    run: LaneRun,
    /// Brake to a stop: the drive distance is done.
    arrived: bool,
}

pub struct HazardAtSideLane {
    p: Params,
    bikes: Vec<Bicycle>,
    side: Side,
    /// Ego odometer since it passed the last bicycle, metres.
    passed_m: Option<f64>,
    last_ego: [f64; 2],
    flow: Option<ActorFlow>,
    /// Opposite lane source for the TwoWays flow.
    flow_source: Option<priboot_map::Waypoint>,
    /// `LeaveSpaceInFront` done.
    space_left: bool,
}

impl HazardAtSideLane {
    pub fn new(p: Params) -> HazardAtSideLane {
        HazardAtSideLane {
            p,
            bikes: Vec::new(),
            side: Side::Approach,
            passed_m: None,
            last_ego: [0.0; 2],
            flow: None,
            flow_source: None,
            space_left: false,
        }
    }

    fn script(&self, ctx: &ScenarioCtx<'_>, offset_m: f64, hold: bool) -> VehicleScript {
        let mut s = VehicleScript::new(ctx.id);
        s.target_speed_mps = Some(self.p.bicycle_speed_kmh / 3.6);
        s.lateral_offset_m = offset_m;
        s.fixed_plan = true;
        s.hold = hold;
        s
    }
}

impl Scenario for HazardAtSideLane {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config.clone();
        let start = trigger_waypoint(ctx.world.map(), &cfg)?;
        let offset_m = OFFSET * start.lane_width / 2.0;
        let mut wp = move_forward(ctx.world.map(), &start, self.p.distance_m);
        for k in 0..BICYCLES {
            if k > 0 {
                wp = move_forward(ctx.world.map(), &wp, SPACING_M);
            }
            // Ride a little past the drive distance in the plan: it stops at the distance.
            let run = lane_run(
                ctx.world.map(),
                ctx.world.graph(),
                &wp,
                self.p.bicycle_drive_distance_m + 10.0,
            )
            .ok_or_else(|| ScenarioError::setup(&cfg, "bicycle lane not in the lane graph"))?;
            let model = BICYCLE_MODELS[ctx.rng.gen_range(0..BICYCLE_MODELS.len())];
            let l = wp.location();
            ctx.world.clear_background_near(l.x, l.y, 8.0);
            let script = self.script(ctx, offset_m, true);
            let id = ctx
                .world
                .spawn_scenario_vehicle(model, run.path, run.d, 0.0, run.plan.clone(), script)
                .ok_or_else(|| ScenarioError::setup(&cfg, "could not spawn a bicycle"))?;
            // Where its drive ends: `bicycle_drive_distance` along the lane.
            let stop = lane_run(
                ctx.world.map(),
                ctx.world.graph(),
                &wp,
                self.p.bicycle_drive_distance_m,
            )
            .unwrap_or_else(|| run.clone());
            self.bikes.push(Bicycle {
                id,
                run: LaneRun {
                    end_path: stop.end_path,
                    end_d: stop.end_d,
                    ..run
                },
                arrived: false,
            });
        }
        if self.p.two_ways {
            let last = ctx
                .world
                .vehicle(self.bikes[self.bikes.len() - 1].id)
                .map(|v| v.pose);
            let lane = last.and_then(|p| {
                ctx.world.map().get_waypoint(
                    priboot_map::Location::new(p[0], p[1], p[2]),
                    true,
                    priboot_map::LaneType::DRIVING,
                )
            });
            self.flow_source = lane
                .and_then(|w| ctx.world.map().left_lane(&w))
                .filter(|w| w.lane_type.intersects(priboot_map::LaneType::DRIVING))
                .and_then(|w| super::super::support::behind(ctx.world.map(), &w, FLOW_UPSTREAM_M));
            if self.flow_source.is_none() {
                return Err(ScenarioError::setup(
                    &cfg,
                    "no left lane for the opposite traffic",
                ));
            }
        }
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if !self.space_left {
            self.space_left = true;
            super::common::leave_space_in_front(ctx, self.p.distance_m + SPACING_M + 20.0);
        }
        // Bicycles: ride, then brake at the end of their drive.
        for b in &mut self.bikes {
            let Some(v) = ctx.world.vehicle(b.id) else {
                continue;
            };
            let at_end = v.path == b.run.end_path && v.d >= b.run.end_d;
            if at_end {
                b.arrived = true;
            }
            let hold = b.arrived;
            if let Some(s) = ctx.world.vehicle_mut(b.id).and_then(|v| v.script.as_mut()) {
                s.hold = hold;
            }
        }
        // Side traffic.
        match self.side {
            Side::Approach => {
                let first = self.bikes.first().and_then(|b| ctx.world.vehicle(b.id));
                let near = first.is_some_and(|v| {
                    super::super::support::ego_distance(ctx, v.pose[0], v.pose[1]) < NEAR_M
                });
                if near {
                    self.side = Side::Waiting {
                        until_s: ctx.time_s + WAIT_S,
                    };
                }
            }
            Side::Waiting { until_s } => {
                if ctx.time_s >= until_s {
                    self.side = Side::Active;
                    if self.p.two_ways {
                        ctx.hooks
                            .push(ScenarioHook::SwitchWrongDirectionTest(false));
                        if let Some(src) = self.flow_source {
                            let cfg = ctx.config.clone();
                            let gap = (self.p.frequency_m, self.p.frequency_m);
                            self.flow =
                                ActorFlow::new(ctx, &cfg, &src, FLOW_LENGTH_M, gap, 0.0).ok();
                        }
                    }
                }
            }
            Side::Active => {}
        }
        if let Some(f) = self.flow.as_mut() {
            f.tick(ctx);
        }
        // End: in front of the last bicycle, then 50 m more.
        let e = ctx.world.ego();
        let (ex, ey) = (e.x, e.y);
        match self.passed_m.as_mut() {
            Some(m) => {
                *m += (ex - self.last_ego[0]).hypot(ey - self.last_ego[1]);
                if *m >= END_DISTANCE_M {
                    return Status::Done;
                }
            }
            None => {
                let last = self.bikes.last().and_then(|b| ctx.world.vehicle(b.id));
                let in_front =
                    last.is_none_or(|v| super::common::ego_in_front_of_pose(ctx, v.pose));
                if in_front {
                    self.passed_m = Some(0.0);
                }
            }
        }
        self.last_ego = [ex, ey];
        Status::Running
    }

    fn blocking(&self) -> bool {
        true
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if self.p.two_ways {
            ctx.hooks.push(ScenarioHook::SwitchWrongDirectionTest(true));
        }
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        match (self.side, self.passed_m.is_some()) {
            (_, true) => "passed",
            (Side::Approach, _) => "riding",
            (Side::Waiting { .. }, _) => "waiting",
            (Side::Active, _) if self.p.two_ways => "opposite flow",
            (Side::Active, _) => "active",
        }
    }
}

/// Bicycle ids of a running instance (for tests and clips).
impl HazardAtSideLane {
    pub fn bicycle_ids(&self) -> Vec<u64> {
        self.bikes.iter().map(|b| b.id).collect()
    }
}
