//! Flows between two given points (`start_actor_flow` → `end_actor_flow`) on highways and
//! interurban roads, the bicycle flow crossing a junction, and Bench2Drive's
//! SequentialLaneChange. Behaviour and end conditions as scenario_runner's `actor_flow.py`
//! (Bench2Drive's copy), `cross_bicycle_flow.py` and `sequentially_lane_change.py`:
//!
//! | type | flows | initial actors | ends when the ego… |
//! |---|---|---|---|
//! | EnterActorFlow | one per same-direction lane pair of source and sink | yes, junctions too | is within 2 m of a sink lane |
//! | EnterActorFlowV2, MergerIntoSlowTraffic(V2) | source → sink | yes, junctions too | is within 2 m of a sink lane |
//! | HighwayExit | source → sink | yes, junctions too | leaves the flow's first junction |
//! | InterurbanActorFlow | source → sink | no | leaves a junction |
//! | InterurbanAdvancedActorFlow | source → sink, and sink's left lane → source's left lane | no | is in front of the second sink (within 10 m) |
//! | CrossingBicycleFlow | bicycles from `start_actor_flow` through the next junction, 40 m on | yes, not in junctions | leaves a junction |
//! | SequentialLaneChange | none | – | drove 200 m |
//!
//! All are blocking (ScenarioTimeout 240 s).

use super::actor_flow::{ActorFlow, FlowKind, FlowSpec, Initial};
use super::ends::{DriveDistance, End, WaitEndIntersection};
use super::geometry::{
    closest_light, driving_waypoint, junction_ahead, lane_point, plan_between, same_dir_lanes,
    LanePoint,
};
use super::lights;
use crate::scenario::support::{param_f64, param_interval, param_location, trigger_waypoint};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::signals::TrafficLightState;
use priboot_map::{LaneType, Location, Waypoint};
use priboot_routes::ScenarioConfig;

/// Frozen light states: (light index, state).
type LightStates = Vec<(usize, TrafficLightState)>;

/// Which road-flow scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadKind {
    EnterActorFlow,
    EnterActorFlowV2,
    HighwayExit,
    MergerIntoSlowTraffic,
    MergerIntoSlowTrafficV2,
    InterurbanActorFlow,
    InterurbanAdvancedActorFlow,
    CrossingBicycleFlow,
    SequentialLaneChange,
}

/// This module's types.
pub const TYPES: [(&str, RoadKind); 9] = [
    ("EnterActorFlow", RoadKind::EnterActorFlow),
    ("EnterActorFlowV2", RoadKind::EnterActorFlowV2),
    ("HighwayExit", RoadKind::HighwayExit),
    ("MergerIntoSlowTraffic", RoadKind::MergerIntoSlowTraffic),
    ("MergerIntoSlowTrafficV2", RoadKind::MergerIntoSlowTrafficV2),
    ("InterurbanActorFlow", RoadKind::InterurbanActorFlow),
    (
        "InterurbanAdvancedActorFlow",
        RoadKind::InterurbanAdvancedActorFlow,
    ),
    ("CrossingBicycleFlow", RoadKind::CrossingBicycleFlow),
    ("SequentialLaneChange", RoadKind::SequentialLaneChange),
];

/// Sink distance of these flows (`_sink_distance`), metres.
const SINK_DIST_M: f64 = 2.0;
/// How far past the junction exit the bicycles ride (`_end_dist_flow`), metres.
const BICYCLE_END_DIST_M: f64 = 40.0;
/// How far from `start_actor_flow` the bicycles' lane may be (CARLA's check), metres.
const BICYCLE_SOURCE_MAX_M: f64 = 10.0;

/// One road-flow instance.
pub struct RoadFlow {
    kind: RoadKind,
    speed_mps: f64,
    gap_m: (f64, f64),
    start: Option<Location>,
    end_loc: Option<Location>,
    flows: Vec<ActorFlow>,
    end: Option<End>,
    /// Signalized CrossingBicycleFlow: (initial, after the delay) light states.
    lights: Option<(LightStates, LightStates)>,
    lights_phase: u8,
}

impl RoadFlow {
    pub fn from_config(cfg: &ScenarioConfig, kind: RoadKind) -> Result<RoadFlow, ScenarioError> {
        let speed_mps = param_f64(cfg, "flow_speed", 10.0)?;
        let gap_m = param_interval(cfg, "source_dist_interval", (20.0, 50.0))?;
        super::check_flow_params(cfg, speed_mps, gap_m)?;
        let (start, end_loc) = match kind {
            RoadKind::SequentialLaneChange => (None, None),
            RoadKind::CrossingBicycleFlow => (Some(param_location(cfg, "start_actor_flow")?), None),
            _ => (
                Some(param_location(cfg, "start_actor_flow")?),
                Some(param_location(cfg, "end_actor_flow")?),
            ),
        };
        Ok(RoadFlow {
            kind,
            speed_mps,
            gap_m,
            start,
            end_loc,
            flows: Vec::new(),
            end: None,
            lights: None,
            lights_phase: 0,
        })
    }

    /// The flows, once set up.
    pub fn flows(&self) -> &[ActorFlow] {
        &self.flows
    }

    fn spec(
        &self,
        plan: Vec<u32>,
        source: LanePoint,
        sink: LanePoint,
        initial: Initial,
    ) -> FlowSpec {
        FlowSpec {
            plan,
            source,
            sink,
            gap_m: self.gap_m,
            speed_mps: self.speed_mps,
            sink_dist_m: SINK_DIST_M,
            initial,
            kind: FlowKind::Cars,
        }
    }
}

/// Source and sink waypoints → lane points and the plan between them.
fn flow_between(
    cfg: &ScenarioConfig,
    map: &priboot_map::Map,
    graph: &crate::lanes::LaneGraph,
    source: &Waypoint,
    sink: &Waypoint,
) -> Result<(Vec<u32>, LanePoint, LanePoint), ScenarioError> {
    let (Some(a), Some(b)) = (lane_point(graph, source), lane_point(graph, sink)) else {
        return Err(ScenarioError::setup(
            cfg,
            "flow source or sink off the lane graph",
        ));
    };
    let plan = plan_between(map, graph, a, b).ok_or_else(|| {
        ScenarioError::setup(
            cfg,
            format!(
                "no lane path from the flow source (road {} lane {}) to its sink (road {} lane {})",
                source.road_id, source.lane_id, sink.road_id, sink.lane_id
            ),
        )
    })?;
    Ok((plan, a, b))
}

impl Scenario for RoadFlow {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config;
        let map_ctx = ctx.world.context().clone();
        let (map, graph) = (&*map_ctx.map, &map_ctx.graph);
        let wp_at = |loc: Location, what: &str| {
            driving_waypoint(map, loc)
                .ok_or_else(|| ScenarioError::setup(cfg, format!("no driving lane at {what}")))
        };
        let mut flows = Vec::new();
        // Present for every kind that reads them (checked in `from_config`).
        let start = self.start.unwrap_or(Location::new(0.0, 0.0, 0.0));
        let end_loc = self.end_loc.unwrap_or(Location::new(0.0, 0.0, 0.0));
        let end = match self.kind {
            RoadKind::SequentialLaneChange => End::Drive(DriveDistance::new(200.0)),
            RoadKind::EnterActorFlow => {
                let source = wp_at(start, "start_actor_flow")?;
                let sink = wp_at(end_loc, "end_actor_flow")?;
                let sources = same_dir_lanes(map, &source);
                let sinks = same_dir_lanes(map, &sink);
                let mut last_err = None;
                for (i, s) in sources.iter().enumerate().take(sinks.len()) {
                    // Lanes pair in order as CARLA's zip does; a pair our lane graph cannot
                    // join without a lane change falls back to any reachable sink lane.
                    let order = std::iter::once(i).chain((0..sinks.len()).filter(|&k| k != i));
                    let mut found = None;
                    for k in order {
                        match flow_between(cfg, map, graph, s, &sinks[k]) {
                            Ok(f) => {
                                found = Some(f);
                                break;
                            }
                            Err(e) => last_err = last_err.or(Some(e)),
                        }
                    }
                    if let Some((plan, a, b)) = found {
                        flows.push(self.spec(plan, a, b, Initial::Everywhere));
                    }
                }
                if flows.is_empty() {
                    return Err(
                        last_err.unwrap_or_else(|| ScenarioError::setup(cfg, "no flow lane pairs"))
                    );
                }
                End::NearAny {
                    points: sinks
                        .iter()
                        .map(|w| [w.location().x, w.location().y])
                        .collect(),
                    dist_m: SINK_DIST_M,
                }
            }
            RoadKind::EnterActorFlowV2
            | RoadKind::MergerIntoSlowTraffic
            | RoadKind::MergerIntoSlowTrafficV2
            | RoadKind::HighwayExit
            | RoadKind::InterurbanActorFlow => {
                let source = wp_at(start, "start_actor_flow")?;
                let sink = wp_at(end_loc, "end_actor_flow")?;
                let (plan, a, b) = flow_between(cfg, map, graph, &source, &sink)?;
                let initial = if self.kind == RoadKind::InterurbanActorFlow {
                    Initial::None
                } else {
                    Initial::Everywhere
                };
                let first_junction = plan
                    .iter()
                    .map(|&p| graph.path(p).junction_id)
                    .find(|&j| j >= 0);
                flows.push(self.spec(plan, a, b, initial));
                match self.kind {
                    RoadKind::HighwayExit => {
                        End::Junction(WaitEndIntersection::new(first_junction))
                    }
                    RoadKind::InterurbanActorFlow => End::Junction(WaitEndIntersection::new(None)),
                    _ => End::NearAny {
                        points: same_dir_lanes(map, &sink)
                            .iter()
                            .map(|w| [w.location().x, w.location().y])
                            .collect(),
                        dist_m: SINK_DIST_M,
                    },
                }
            }
            RoadKind::InterurbanAdvancedActorFlow => {
                let source1 = wp_at(start, "start_actor_flow")?;
                let sink1 = wp_at(end_loc, "end_actor_flow")?;
                let driving = |w: Option<Waypoint>| w.filter(|w| w.lane_type == LaneType::DRIVING);
                let source2 = driving(map.left_lane(&sink1)).ok_or_else(|| {
                    ScenarioError::setup(cfg, "couldn't find a position for the actor flow")
                })?;
                let sink2 = driving(map.left_lane(&source1)).ok_or_else(|| {
                    ScenarioError::setup(cfg, "couldn't find a position for the actor flow")
                })?;
                let (plan1, a1, b1) = flow_between(cfg, map, graph, &source1, &sink1)?;
                let (plan2, a2, b2) = flow_between(cfg, map, graph, &source2, &sink2)?;
                flows.push(self.spec(plan1, a1, b1, Initial::None));
                flows.push(self.spec(plan2, a2, b2, Initial::None));
                let t = sink2.transform;
                End::InFront {
                    pose: [t.location.x, t.location.y, t.rotation.yaw],
                    dist_m: 10.0,
                }
            }
            RoadKind::CrossingBicycleFlow => {
                // Our towns have no Biking lanes: the bicycles ride the nearest driving lane
                // (CARLA wants a Biking lane within 10 m).
                let source = map
                    .get_waypoint(start, true, LaneType::BIKING)
                    .filter(|w| graph.path_of_lane(w.lane_index).is_some())
                    .or_else(|| driving_waypoint(map, start))
                    .filter(|w| w.location().distance_2d(&start) <= BICYCLE_SOURCE_MAX_M)
                    .ok_or_else(|| {
                        ScenarioError::setup(cfg, "couldn't find a lane at start_actor_flow")
                    })?;
                let (plan, a, b) = bicycle_plan(cfg, map, graph, &source)?;
                let mut spec = self.spec(plan, a, b, Initial::OutsideJunctions);
                spec.kind = FlowKind::Bicycles;
                flows.push(spec);
                let ego_wp = trigger_waypoint(map, cfg)?;
                if let Some(j) = junction_ahead(map, &ego_wp) {
                    let signals = ctx.world.signals();
                    if let Some(ego) = closest_light(signals, j.junction_id, ego_wp.location()) {
                        let mut init = Vec::new();
                        let mut flow = Vec::new();
                        for i in signals.lights_of_junction(j.junction_id) {
                            init.push((i, TrafficLightState::Red));
                            let s = if i == ego {
                                TrafficLightState::Green
                            } else {
                                TrafficLightState::Red
                            };
                            flow.push((i, s));
                        }
                        self.lights = Some((init, flow));
                    }
                }
                End::Junction(WaitEndIntersection::new(None))
            }
        };
        self.flows = flows
            .into_iter()
            .map(|s| ActorFlow::new(graph, s, ctx.rng))
            .collect();
        self.end = Some(end);
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        if let Some((init, flow)) = &self.lights {
            lights::step(ctx, &mut self.lights_phase, init, flow);
        }
        for f in &mut self.flows {
            f.tick(ctx);
        }
        let done = self.end.as_mut().is_none_or(|e| e.update(ctx));
        if done {
            Status::Done
        } else {
            Status::Running
        }
    }

    fn blocking(&self) -> bool {
        true
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if let Some((init, _)) = &self.lights {
            lights::release(ctx, init);
        }
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        match self.kind {
            RoadKind::SequentialLaneChange => "lane changes",
            _ => "flow",
        }
    }
}

/// The bicycles' plan: 2 m steps along the first successor through the next junction and
/// `BICYCLE_END_DIST_M` past its exit, as lane paths.
fn bicycle_plan(
    cfg: &ScenarioConfig,
    map: &priboot_map::Map,
    graph: &crate::lanes::LaneGraph,
    source: &Waypoint,
) -> Result<(Vec<u32>, LanePoint, LanePoint), ScenarioError> {
    let fail = || ScenarioError::setup(cfg, "couldn't find a proper plan for the bicycle flow");
    let a = lane_point(graph, source).ok_or_else(fail)?;
    let mut plan = vec![a.path];
    let mut wp = *source;
    let mut step = 0;
    let mut exit: Option<Location> = None;
    for _ in 0..2000 {
        wp = *map.next(&wp, 2.0).first().ok_or_else(fail)?;
        let p = graph.path_of_lane(wp.lane_index).ok_or_else(fail)?;
        if plan.last() != Some(&p) {
            plan.push(p);
        }
        if step == 0 && wp.is_junction {
            step = 1;
        } else if step == 1 && !wp.is_junction {
            step = 2;
            exit = Some(wp.location());
        } else if step == 2
            && exit.is_some_and(|e| e.distance_2d(&wp.location()) > BICYCLE_END_DIST_M)
        {
            let b = lane_point(graph, &wp).ok_or_else(fail)?;
            return Ok((plan, a, b));
        }
    }
    Err(fail())
}
