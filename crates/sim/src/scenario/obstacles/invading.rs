//! InvadingTurn: on a bend, oncoming cars (one every 40 m) drive shifted towards the ego
//! lane, pushed by cones along the outer edge of their own lane; the ego must keep right.
//!
//! As scenario_runner: the flow runs from the opposite lane `distance + 30` m ahead to the
//! opposite lane beside the trigger, shifted left of its travel by
//! `offset + sink_lane_width / 2 − 0.7` metres (`offset` in metres, default 0.25: with a
//! ~1 m half-wide car that puts its left side about `offset + 0.3` m over the centre line).
//! Cones stand every 5 m over half of `distance` on the opposite lane, 0.8 × lane_width / 2
//! right of its centre. The scenario ends when the ego is past the flow's source point.

use super::super::support::{param_f64, param_non_negative, trigger_waypoint};
use super::super::{Scenario, ScenarioCtx, ScenarioError, Status};
use super::common::{ego_in_front_of, next_or_err, prop_extent};
use super::flow::ActorFlow;
use priboot_map::{Transform, Waypoint};
use priboot_routes::ScenarioConfig;

/// Gap between flow cars, metres (`_flow_frequency`).
const FLOW_GAP_M: f64 = 40.0;
/// The source lies this much beyond `distance` (`_source_dist`).
const SOURCE_EXTRA_M: f64 = 30.0;
/// `_offset_constant`: "ideally half the vehicle width".
const OFFSET_CONSTANT_M: f64 = 0.7;
/// End when the ego is past the source point and within this distance of it.
const CHECK_DISTANCE_M: f64 = 50.0;
const CONE_STEP_M: f64 = 5.0;

#[derive(Clone, Debug)]
pub struct Params {
    pub distance_m: f64,
    pub offset_m: f64,
}

impl Params {
    pub fn from_config(cfg: &ScenarioConfig) -> Result<Params, ScenarioError> {
        Ok(Params {
            distance_m: param_non_negative(cfg, "distance", 100.0)?,
            offset_m: param_f64(cfg, "offset", 0.25)?,
        })
    }
}

pub struct InvadingTurn {
    p: Params,
    source: Option<Waypoint>,
    sink_offset_m: f64,
    /// Flow length source → sink, metres.
    flow_length_m: f64,
    end: Transform,
    flow: Option<ActorFlow>,
}

impl InvadingTurn {
    pub fn new(p: Params) -> InvadingTurn {
        InvadingTurn {
            p,
            source: None,
            sink_offset_m: 0.0,
            flow_length_m: 0.0,
            end: Transform::default(),
            flow: None,
        }
    }

    /// Lateral shift of the flow cars (+ right of their travel), metres.
    pub fn flow_offset_m(&self) -> f64 {
        self.sink_offset_m
    }
}

impl Scenario for InvadingTurn {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config.clone();
        let map = ctx.world.map();
        let reference = trigger_waypoint(map, &cfg)?;
        let forward = next_or_err(
            map,
            &cfg,
            &reference,
            self.p.distance_m + SOURCE_EXTRA_M,
            "the flow source",
        )?;
        let source = map
            .left_lane(&forward)
            .ok_or_else(|| ScenarioError::setup(&cfg, "no opposite lane at the flow source"))?;
        let sink = map
            .left_lane(&reference)
            .ok_or_else(|| ScenarioError::setup(&cfg, "no opposite lane at the flow sink"))?;
        // Negative: to the left of the flow's travel, i.e. into the ego lane.
        self.sink_offset_m = -(self.p.offset_m + sink.lane_width / 2.0 - OFFSET_CONSTANT_M);
        self.flow_length_m = self.p.distance_m + SOURCE_EXTRA_M + 20.0;
        self.end = forward.transform;
        self.source = Some(source);
        // Cones along the outer edge of the opposite lane.
        let mut wp = next_or_err(map, &cfg, &source, 10.0, "the cones")?;
        let mut placed = 0.0;
        let mut poses = Vec::new();
        while placed < 0.5 * self.p.distance_m {
            let Some(n) = super::super::support::ahead(map, &wp, CONE_STEP_M) else {
                break;
            };
            wp = n;
            poses.push(super::super::support::offset_pose(
                &wp,
                0.8 * wp.lane_width / 2.0,
            ));
            placed += CONE_STEP_M;
        }
        let ext = prop_extent("static.prop.constructioncone");
        for p in poses {
            // Not blocking: they stand beside the flow's shifted path.
            ctx.world
                .spawn_scripted(ctx.id, "static.prop.constructioncone", ext, p, false);
        }
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if self.flow.is_none() {
            if let Some(src) = self.source {
                let cfg = ctx.config.clone();
                let gap = (FLOW_GAP_M, FLOW_GAP_M);
                self.flow =
                    ActorFlow::new(ctx, &cfg, &src, self.flow_length_m, gap, self.sink_offset_m)
                        .ok();
                // Without a drivable lane there is nothing to wait for.
                if self.flow.is_none() {
                    return Status::Done;
                }
            }
        }
        if let Some(f) = self.flow.as_mut() {
            f.tick(ctx);
        }
        let l = self.end.location;
        let near = super::super::support::ego_distance(ctx, l.x, l.y) < CHECK_DISTANCE_M;
        if near && ego_in_front_of(ctx, &self.end) {
            return Status::Done;
        }
        Status::Running
    }

    fn blocking(&self) -> bool {
        true
    }

    fn phase(&self) -> &str {
        "invading flow"
    }
}
