//! The behaviour tree every lane-obstacle scenario shares once triggered: wait until the ego
//! is near the obstacle, idle a few seconds, then (TwoWays) switch the wrong-direction test
//! off and start the opposite flow; end when the ego is past the end point. The manager runs
//! the `ScenarioTimeout` in parallel.

use super::super::{ScenarioCtx, ScenarioError, Status};
use super::common::ego_in_front_of;
use super::flow::ActorFlow;
use priboot_criteria::ScenarioHook;
use priboot_map::{Transform, Waypoint};
use priboot_routes::ScenarioConfig;

/// Seconds between the ego coming near and the side traffic changing (`_wait_duration`).
pub const WAIT_S: f64 = 5.0;
/// The opposite flow's cars appear this far upstream of the obstacle and drive this far.
const FLOW_UPSTREAM_M: f64 = 60.0;
const FLOW_LENGTH_M: f64 = 160.0;

/// Where the opposite flow runs and how dense it is.
#[derive(Clone, Debug)]
pub struct OppositeFlowSpec {
    /// A waypoint of the lane it uses, beside the obstacle.
    pub lane: Waypoint,
    /// How far upstream (in that lane's direction) of `lane` cars appear, metres.
    pub upstream_m: f64,
    /// How far they drive, metres.
    pub length_m: f64,
    /// Gap between consecutive cars, metres (from, to).
    pub gap_m: (f64, f64),
}

impl OppositeFlowSpec {
    /// The flow of a TwoWays obstacle on `lane` (beside the obstacle), cars `gap_m` apart.
    pub fn beside(lane: Waypoint, gap_m: (f64, f64)) -> OppositeFlowSpec {
        OppositeFlowSpec {
            lane,
            upstream_m: FLOW_UPSTREAM_M,
            length_m: FLOW_LENGTH_M,
            gap_m,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    Approach,
    Waiting { until_s: f64 },
    Active,
}

/// The shared behaviour.
#[derive(Clone, Debug)]
pub struct Behaviour {
    /// Where "near" is measured to, and how near.
    near: [f64; 2],
    near_m: f64,
    end: Transform,
    two_ways: bool,
    flow_spec: Option<OppositeFlowSpec>,
    stage: Stage,
    /// The opposite flow, once started.
    pub flow: Option<ActorFlow>,
}

impl Behaviour {
    pub fn new(
        near: &Waypoint,
        near_m: f64,
        end: &Waypoint,
        flow_spec: Option<OppositeFlowSpec>,
    ) -> Behaviour {
        let l = near.location();
        Behaviour {
            near: [l.x, l.y],
            near_m,
            end: end.transform,
            two_ways: flow_spec.is_some(),
            flow_spec,
            stage: Stage::Approach,
            flow: None,
        }
    }

    /// Whether this is a TwoWays variant.
    pub fn two_ways(&self) -> bool {
        self.two_ways
    }

    pub fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if ego_in_front_of(ctx, &self.end) {
            return Status::Done;
        }
        match self.stage {
            Stage::Approach => {
                let d = super::super::support::ego_distance(ctx, self.near[0], self.near[1]);
                if d < self.near_m {
                    self.stage = Stage::Waiting {
                        until_s: ctx.time_s + WAIT_S,
                    };
                }
            }
            Stage::Waiting { until_s } => {
                if ctx.time_s >= until_s {
                    self.stage = Stage::Active;
                    if self.two_ways {
                        ctx.hooks
                            .push(ScenarioHook::SwitchWrongDirectionTest(false));
                        self.start_flow(ctx);
                    }
                }
            }
            Stage::Active => {}
        }
        if let Some(f) = self.flow.as_mut() {
            f.tick(ctx);
        }
        Status::Running
    }

    fn start_flow(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let Some(spec) = self.flow_spec.clone() else {
            return;
        };
        let map = ctx.world.map();
        let source =
            super::super::support::behind(map, &spec.lane, spec.upstream_m).unwrap_or(spec.lane);
        let cfg: ScenarioConfig = ctx.config.clone();
        match ActorFlow::new(ctx, &cfg, &source, spec.length_m, spec.gap_m, 0.0) {
            Ok(f) => self.flow = Some(f),
            // No drivable lane for the flow: the ego still has to pass, without oncoming cars.
            Err(_) => self.flow = None,
        }
    }

    /// At the end (or the scenario timeout): the wrong-direction test back on (TwoWays).
    pub fn finish(&self, ctx: &mut ScenarioCtx<'_>) {
        if self.two_ways {
            ctx.hooks.push(ScenarioHook::SwitchWrongDirectionTest(true));
        }
    }

    pub fn phase(&self) -> &'static str {
        match self.stage {
            Stage::Approach => "approach",
            Stage::Waiting { .. } => "waiting",
            Stage::Active if self.two_ways => "opposite flow",
            Stage::Active => "active",
        }
    }
}

/// `Scenario::tick` of an obstacle scenario run by `behaviour` (done if setup made none).
pub fn tick(behaviour: Option<&mut Behaviour>, ctx: &mut ScenarioCtx<'_>) -> Status {
    match behaviour {
        Some(b) => b.tick(ctx),
        None => Status::Done,
    }
}

/// `Scenario::cleanup` of an obstacle scenario run by `behaviour`: the behaviour finished,
/// the scenario's actors removed.
pub fn cleanup(behaviour: Option<&Behaviour>, ctx: &mut ScenarioCtx<'_>) {
    if let Some(b) = behaviour {
        b.finish(ctx);
    }
    ctx.remove_owned();
}

/// The opposite lane beside `wp` (its left lane), or a setup error (TwoWays variants).
pub fn opposite_lane(
    ctx: &ScenarioCtx<'_>,
    cfg: &ScenarioConfig,
    wp: &Waypoint,
) -> Result<Waypoint, ScenarioError> {
    ctx.world
        .map()
        .left_lane(wp)
        .filter(|l| l.lane_type.intersects(priboot_map::LaneType::DRIVING))
        .ok_or_else(|| ScenarioError::setup(cfg, "no left lane for the opposite traffic"))
}
