//! The junction turns with an actor flow: (Non)SignalizedJunctionLeftTurn (flow straight
//! from the opposite direction), (Non)SignalizedJunctionRightTurn (flow straight from the
//! left) and Bench2Drive's (Non)SignalizedJunctionLeftTurnEnterFlow (the opposite flow turns
//! right into the road the ego turns left into, so the ego must merge into it).
//!
//! As scenario_runner: the junction is the first one ahead of the trigger point; the source
//! lies `4·flow_speed` (left turns) or `5·flow_speed` (right turn) metres before the
//! junction on the chosen entry lane (5 m steps, stopping at a previous junction); the sink
//! `2.5·flow_speed` / `3·flow_speed` metres past the flow's exit. Signalized: for the first
//! 5 s the ego's light is red and the source's green (all others red), then both green until
//! the end. Ends when the ego has left the junction and driven 10 m more; blocking.

use super::actor_flow::{ActorFlow, FlowKind, FlowSpec, Initial};
use super::ends::{DriveDistance, End, WaitEndIntersection};
use super::geometry::{
    closest_light, direction_of, driving_waypoint, exit_after_junction, junction_ahead,
    junction_entries, lane_point, plan_between, source_behind, Direction, Entry, Turn,
};
use super::lights;
use crate::scenario::support::{param_f64, param_interval, trigger_waypoint};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::signals::TrafficLightState;
use priboot_map::LaneType;
use priboot_routes::ScenarioConfig;
use rand::Rng;

/// Metres the ego drives past the junction before the scenario ends (`_end_distance`).
const END_DISTANCE_M: f64 = 10.0;

/// Which of the turn scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurnKind {
    /// Ego turns left, flow straight from the opposite direction.
    Left,
    /// Ego turns left, the opposite flow turns right into the ego's exit (Bench2Drive).
    LeftEnterFlow,
    /// Ego turns right, flow straight from the left.
    Right,
}

/// The light states a signalized turn freezes: (light index, state).
#[derive(Clone, Debug, Default)]
pub struct LightPlan {
    pub ego: usize,
    pub source: usize,
    pub initial: Vec<(usize, TrafficLightState)>,
    pub flow: Vec<(usize, TrafficLightState)>,
}

/// One junction-turn instance.
pub struct JunctionTurn {
    kind: TurnKind,
    signalized: bool,
    speed_mps: f64,
    gap_m: (f64, f64),
    flow: Option<ActorFlow>,
    lights: Option<LightPlan>,
    lights_phase: u8,
    end: End,
    /// The junction the ego turns at.
    pub junction_id: i32,
}

impl JunctionTurn {
    pub fn from_config(
        cfg: &ScenarioConfig,
        kind: TurnKind,
        signalized: bool,
    ) -> Result<JunctionTurn, ScenarioError> {
        let speed_mps = param_f64(cfg, "flow_speed", 20.0)?;
        let gap_m = param_interval(cfg, "source_dist_interval", (25.0, 50.0))?;
        super::check_flow_params(cfg, speed_mps, gap_m)?;
        Ok(JunctionTurn {
            kind,
            signalized,
            speed_mps,
            gap_m,
            flow: None,
            lights: None,
            lights_phase: 0,
            end: End::JunctionThenDrive(
                WaitEndIntersection::new(None),
                DriveDistance::new(END_DISTANCE_M),
            ),
            junction_id: -1,
        })
    }

    /// The flow, once set up.
    pub fn flow(&self) -> Option<&ActorFlow> {
        self.flow.as_ref()
    }

    /// The frozen light plan (signalized versions), once set up.
    pub fn light_plan(&self) -> Option<&LightPlan> {
        self.lights.as_ref()
    }
}

impl Scenario for JunctionTurn {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config;
        let map_ctx = ctx.world.context().clone();
        let (map, graph) = (&*map_ctx.map, &map_ctx.graph);
        let ego_wp = trigger_waypoint(map, cfg)?;
        let start = junction_ahead(map, &ego_wp)
            .ok_or_else(|| ScenarioError::setup(cfg, "no junction ahead of the trigger point"))?;
        let junction = start.junction_id;
        self.junction_id = junction;
        let (direction, source_factor, sink_factor, turn, initial) = match self.kind {
            TurnKind::Left => (Direction::Opposite, 4.0, 2.5, Turn::Straight, Initial::None),
            TurnKind::LeftEnterFlow => (Direction::Opposite, 4.0, 2.5, Turn::Right, Initial::None),
            TurnKind::Right => (
                Direction::Left,
                5.0,
                3.0,
                Turn::Straight,
                Initial::OutsideJunctions,
            ),
        };
        let entries: Vec<_> = junction_entries(map, graph, junction)
            .into_iter()
            .filter(|e| {
                direction_of(
                    e.waypoint.transform.rotation.yaw,
                    start.transform.rotation.yaw,
                ) == direction
            })
            .collect();
        if entries.is_empty() {
            return Err(ScenarioError::setup(
                cfg,
                format!("no junction entry lane in the {direction:?} direction"),
            ));
        }
        let mut entry = if self.kind == TurnKind::Right {
            entries[0]
        } else {
            entries[ctx.rng.gen_range(0..entries.len())]
        };
        if self.kind == TurnKind::Right {
            // The rightmost driving lane of that road.
            while let Some(r) = map.right_lane(&entry.waypoint) {
                let Some(path) = graph.path_of_lane(r.lane_index) else {
                    break;
                };
                if r.lane_type != LaneType::DRIVING {
                    break;
                }
                entry = Entry { path, waypoint: r };
            }
        }
        let source_wp = source_behind(map, graph, &entry, source_factor * self.speed_mps, 5.0);
        let sink_exit = driving_waypoint(map, source_wp.location())
            .and_then(|w| exit_after_junction(map, &w, turn))
            .ok_or_else(|| ScenarioError::setup(cfg, "the flow finds no exit"))?;
        let sink_wp = *map
            .next(&sink_exit, sink_factor * self.speed_mps)
            .first()
            .ok_or_else(|| ScenarioError::setup(cfg, "no lane for the flow's sink"))?;
        let (Some(source), Some(sink)) =
            (lane_point(graph, &source_wp), lane_point(graph, &sink_wp))
        else {
            return Err(ScenarioError::setup(
                cfg,
                "source or sink off the lane graph",
            ));
        };
        let plan = plan_between(map, graph, source, sink)
            .ok_or_else(|| ScenarioError::setup(cfg, "no lane path from source to sink"))?;
        if self.signalized {
            let signals = ctx.world.signals();
            let (Some(ego), Some(src)) = (
                closest_light(signals, junction, ego_wp.location()),
                closest_light(signals, junction, source_wp.location()),
            ) else {
                return Err(ScenarioError::setup(
                    cfg,
                    "found no traffic lights, use the non signalized version instead",
                ));
            };
            let mut plan = LightPlan {
                ego,
                source: src,
                ..LightPlan::default()
            };
            for i in signals.lights_of_junction(junction) {
                let (init, flow) = if i == ego {
                    (TrafficLightState::Red, TrafficLightState::Green)
                } else if i == src {
                    (TrafficLightState::Green, TrafficLightState::Green)
                } else {
                    (TrafficLightState::Red, TrafficLightState::Red)
                };
                plan.initial.push((i, init));
                plan.flow.push((i, flow));
            }
            self.lights = Some(plan);
        }
        let spec = FlowSpec {
            plan,
            source,
            sink,
            gap_m: self.gap_m,
            speed_mps: self.speed_mps,
            sink_dist_m: 2.0,
            initial,
            kind: FlowKind::Cars,
        };
        self.flow = Some(ActorFlow::new(graph, spec, ctx.rng));
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if let Some(l) = &self.lights {
            lights::step(ctx, &mut self.lights_phase, &l.initial, &l.flow);
        }
        if let Some(f) = self.flow.as_mut() {
            f.tick(ctx);
        }
        if self.end.update(ctx) {
            Status::Done
        } else {
            Status::Running
        }
    }

    fn blocking(&self) -> bool {
        true
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if let Some(l) = &self.lights {
            lights::release(ctx, &l.initial);
        }
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        match (self.signalized, self.lights_phase) {
            (true, 1) => "ego red, flow green",
            (true, 2) => "both green",
            _ => "flow",
        }
    }
}

/// This module's types: (type name, kind, signalized).
pub const TYPES: [(&str, TurnKind, bool); 6] = [
    ("SignalizedJunctionLeftTurn", TurnKind::Left, true),
    ("NonSignalizedJunctionLeftTurn", TurnKind::Left, false),
    ("SignalizedJunctionRightTurn", TurnKind::Right, true),
    ("NonSignalizedJunctionRightTurn", TurnKind::Right, false),
    (
        "SignalizedJunctionLeftTurnEnterFlow",
        TurnKind::LeftEnterFlow,
        true,
    ),
    (
        "NonSignalizedJunctionLeftTurnEnterFlow",
        TurnKind::LeftEnterFlow,
        false,
    ),
];
