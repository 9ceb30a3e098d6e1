//! `RouteCriteria`: every LB2.0 route criterion, ticked together, and the route's record.

use crate::config::CriteriaConfig;
use crate::criteria::actor_blocked::ActorBlockedTest;
use crate::criteria::collision::CollisionTest;
use crate::criteria::in_route::InRouteTest;
use crate::criteria::min_speed::MinimumSpeedRouteTest;
use crate::criteria::outside_route_lanes::OutsideRouteLanesTest;
use crate::criteria::red_light::{prepare_light, zone_light, RunningRedLightTest};
use crate::criteria::route_completion::RouteCompletionTest;
use crate::criteria::route_timeout::RouteTimeout;
use crate::criteria::scenario_timeout::ScenarioTimeoutTest;
use crate::criteria::stop_sign::RunningStopTest;
use crate::criteria::yield_emergency::YieldToEmergencyVehicleTest;
use crate::error::CriteriaError;
use crate::event::{msg_loc, Infraction};
use crate::geom::horizontal_speed;
use crate::input::{LightState, ScenarioHook, TickInput};
use crate::network::{MapNetwork, RoadNetwork};
use crate::route::RoutePath;
use crate::signals::{signals_from_map, MapSignals, StopSignSpec, TrafficLightSpec, TriggerVolume};
use priboot_map::{LaneType, Map, Transform};
use priboot_scoring::messages::{self, round_to};
use priboot_scoring::results::{InfractionLists, RouteMeta, RouteRecord, RouteScores};
use priboot_scoring::{Event, InfractionKind};
use std::collections::HashSet;

/// Why the route ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EndReason {
    /// RouteCompletionTest succeeded (RC 100).
    Completed,
    /// InRouteTest failed.
    RouteDeviation,
    /// ActorBlockedTest failed.
    AgentBlocked,
    /// The route's time budget ran out.
    RouteTimeout,
}

/// The stop sign the BEV draws (tracked by RunningStopTest and not yet respected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopZone {
    pub id: u64,
    pub transform: Transform,
    pub trigger: TriggerVolume,
}

/// PRIBOOT's privileged traffic-light input (its modified RunningRedLightTest): the light
/// whose zone the ego is in and its colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightZone {
    pub id: u64,
    pub state: LightState,
}

/// What one tick decided.
#[derive(Debug, Clone, PartialEq)]
pub struct TickOutcome {
    /// Events raised this tick (the outside-route-lanes event appears once, when created).
    pub events: Vec<Infraction>,
    /// Set on the tick the route ends (and on every call after it).
    pub ended: Option<EndReason>,
    /// Route completion so far, percent (2 decimals; 100 when completed).
    pub route_completion: f64,
    pub active_stop_zone: Option<StopZone>,
    pub traffic_light_zone: Option<LightZone>,
}

/// The evaluator-level failures LB2.0 writes into a record's status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EvaluatorFailure {
    SimulationCrashed,
    SensorsInvalid,
    AgentSetupFailed,
    AgentCrashed,
    /// Any other text (Bench2Drive writes "TickRuntime").
    Other(String),
}

impl EvaluatorFailure {
    pub fn message(&self) -> &str {
        match self {
            EvaluatorFailure::SimulationCrashed => "Simulation crashed",
            EvaluatorFailure::SensorsInvalid => "Agent's sensors were invalid",
            EvaluatorFailure::AgentSetupFailed => "Agent couldn't be set up",
            EvaluatorFailure::AgentCrashed => "Agent crashed",
            EvaluatorFailure::Other(s) => s,
        }
    }
}

/// What the evaluator knows beyond the criteria, for the record.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeta {
    /// `RouteScenario_<id>_rep<k>`.
    pub route_id: String,
    /// Position of the route in the evaluation.
    pub index: i64,
    pub duration_game_s: f64,
    pub duration_system_s: f64,
    pub failure: Option<EvaluatorFailure>,
}

impl RunMeta {
    pub fn new(
        route_id: impl Into<String>,
        index: i64,
        duration_game_s: f64,
        duration_system_s: f64,
    ) -> Self {
        RunMeta {
            route_id: route_id.into(),
            index,
            duration_game_s,
            duration_system_s,
            failure: None,
        }
    }
}

/// The referee of one route.
pub struct RouteCriteria<N: RoadNetwork> {
    net: N,
    route: RoutePath,
    config: CriteriaConfig,
    traffic_lights: Vec<TrafficLightSpec>,
    rc: RouteCompletionTest,
    outside: OutsideRouteLanesTest,
    collision: CollisionTest,
    red: RunningRedLightTest,
    stop: RunningStopTest,
    min_speed: MinimumSpeedRouteTest,
    in_route: InRouteTest,
    blocked: ActorBlockedTest,
    timeout: RouteTimeout,
    yields: Vec<YieldToEmergencyVehicleTest>,
    scenario_timeouts: Vec<ScenarioTimeoutTest>,
    /// Events in the Leaderboard's criteria order, per criterion.
    collision_events: Vec<Infraction>,
    red_events: Vec<Infraction>,
    stop_events: Vec<Infraction>,
    min_speed_events: Vec<Infraction>,
    deviation_events: Vec<Infraction>,
    blocked_events: Vec<Infraction>,
    scenario_events: Vec<Infraction>,
    ended: Option<EndReason>,
    last_time_s: f64,
}

impl<'m> RouteCriteria<MapNetwork<'m>> {
    /// Criteria for `route` (the dense route as planned) on `map`, with traffic lights and
    /// stop signs built from the map's signals ([`signals_from_map`]).
    pub fn new(
        map: &'m Map,
        route: &[Transform],
        config: CriteriaConfig,
    ) -> Result<Self, CriteriaError> {
        let MapSignals {
            traffic_lights,
            stop_signs,
            ..
        } = signals_from_map(map);
        Self::with_network(
            MapNetwork::new(map),
            route,
            config,
            traffic_lights,
            stop_signs,
        )
    }
}

impl<N: RoadNetwork> RouteCriteria<N> {
    /// Criteria over any road network, with the given lights and stop signs. `route` is the
    /// dense route as planned (1 m spacing); like the Leaderboard, the criteria see its first
    /// point lifted 0.5 m (the ego's spawn height), so do not lift it yourself.
    pub fn with_network(
        net: N,
        route: &[Transform],
        config: CriteriaConfig,
        traffic_lights: Vec<TrafficLightSpec>,
        stop_signs: Vec<StopSignSpec>,
    ) -> Result<Self, CriteriaError> {
        let route = RoutePath::leaderboard(route)?;
        for (kind, list) in [
            ("traffic light", &traffic_lights),
            ("stop sign", &stop_signs),
        ] {
            let mut seen = HashSet::new();
            if let Some(a) = list.iter().find(|a| !seen.insert(a.id)) {
                return Err(CriteriaError::DuplicateSignalId { kind, id: a.id });
            }
        }
        let lights = traffic_lights
            .iter()
            .map(|l| prepare_light(l, &net))
            .collect();
        Ok(RouteCriteria {
            rc: RouteCompletionTest::new(),
            outside: OutsideRouteLanesTest::new(),
            collision: CollisionTest::new(),
            red: RunningRedLightTest::new(lights),
            stop: RunningStopTest::new(&stop_signs),
            min_speed: MinimumSpeedRouteTest::new(
                &route,
                config.min_speed_checkpoints,
                config.min_speed_log_all,
            ),
            in_route: InRouteTest::new(config.offroad_max_m),
            blocked: ActorBlockedTest::new(
                config.blocked_min_speed_mps,
                config.blocked_max_time_s,
                config.blocked_switch,
            ),
            timeout: RouteTimeout::new(),
            yields: Vec::new(),
            scenario_timeouts: Vec::new(),
            collision_events: Vec::new(),
            red_events: Vec::new(),
            stop_events: Vec::new(),
            min_speed_events: Vec::new(),
            deviation_events: Vec::new(),
            blocked_events: Vec::new(),
            scenario_events: Vec::new(),
            ended: None,
            last_time_s: 0.0,
            net,
            route,
            config,
            traffic_lights,
        })
    }

    pub fn config(&self) -> &CriteriaConfig {
        &self.config
    }

    pub fn route(&self) -> &RoutePath {
        &self.route
    }

    pub fn network(&self) -> &N {
        &self.net
    }

    /// The traffic lights (ids to report states for), in the order given.
    pub fn traffic_lights(&self) -> &[TrafficLightSpec] {
        &self.traffic_lights
    }

    pub fn stop_signs(&self) -> impl Iterator<Item = &StopSignSpec> {
        self.stop.stops().iter().map(|s| &s.spec)
    }

    /// `meta.route_length`: the dense route's 3-D length, rounded to 3 decimals.
    pub fn route_length_m(&self) -> f64 {
        self.route.lb_route_length()
    }

    pub fn route_completion(&self) -> f64 {
        self.rc.route_completion()
    }

    pub fn ended(&self) -> Option<EndReason> {
        self.ended
    }

    /// (metres, percent of the completed route) driven outside the route lanes so far.
    pub fn outside_route_lanes(&self) -> Option<(f64, f64)> {
        self.outside.event()
    }

    /// Seconds the ego has been below the blocked test's speed (0 while paused).
    pub fn blocked_time_s(&self) -> f64 {
        self.blocked.blocked_time_s(self.last_time_s)
    }

    /// The route's time budget so far, seconds.
    pub fn route_timeout_budget_s(&self) -> f64 {
        self.timeout.budget_s()
    }

    /// One 20 Hz step: feed what the world did, get the events and whether the route ended.
    /// After the route ended, calls change nothing.
    pub fn tick(&mut self, input: &TickInput<'_>) -> TickOutcome {
        let mut events = Vec::new();
        if self.ended.is_some() {
            return self.outcome(events, input);
        }
        let t = input.game_time_s;
        self.last_time_s = t;
        let ego = &input.ego_transform;
        let loc = ego.location;
        let speed = horizontal_speed(&input.ego_velocity);

        // Scenario hooks (blackboard messages: the last one of a tick wins).
        let mut wrong_dir_switch = None;
        let mut outside_switch = None;
        let mut blocked_switch = None;
        for hook in input.hooks {
            match *hook {
                ScenarioHook::SwitchWrongDirectionTest(v) => wrong_dir_switch = Some(v),
                ScenarioHook::SwitchOutsideRouteLanesTest(v) => outside_switch = Some(v),
                ScenarioHook::SwitchActorBlockedTest(v) => blocked_switch = Some(v),
                ScenarioHook::YieldTestStart { scenario } => {
                    if !self.yields.iter().any(|y| y.scenario == scenario) {
                        self.yields.push(YieldToEmergencyVehicleTest::new(scenario));
                    }
                }
                ScenarioHook::EmergencyVehicle {
                    scenario,
                    transform,
                } => {
                    if let Some(y) = self.yields.iter_mut().find(|y| y.scenario == scenario) {
                        y.update(&loc, &transform);
                    }
                }
                ScenarioHook::YieldTestStop { scenario } => {
                    if let Some(i) = self.yields.iter().position(|y| y.scenario == scenario) {
                        if self.yields.remove(i).terminate() {
                            events.push(
                                self.scenario_event(InfractionKind::YieldToEmergencyVehicle, t),
                            );
                        }
                    }
                }
                ScenarioHook::ScenarioTimeoutTestStart { scenario } => {
                    if !self
                        .scenario_timeouts
                        .iter()
                        .any(|s| s.scenario == scenario)
                    {
                        self.scenario_timeouts
                            .push(ScenarioTimeoutTest::new(scenario));
                    }
                }
                ScenarioHook::ScenarioTimeoutFired { scenario } => {
                    if let Some(s) = self
                        .scenario_timeouts
                        .iter_mut()
                        .find(|s| s.scenario == scenario)
                    {
                        s.fire();
                    }
                }
                ScenarioHook::ScenarioTimeoutTestStop { scenario } => {
                    if let Some(i) = self
                        .scenario_timeouts
                        .iter()
                        .position(|s| s.scenario == scenario)
                    {
                        if self.scenario_timeouts.remove(i).terminate() {
                            events.push(self.scenario_event(InfractionKind::ScenarioTimeout, t));
                        }
                    }
                }
            }
        }

        // The collision sensor's callbacks arrive before the criteria tick.
        for c in input.collisions {
            if let Some(kind) = self.collision.on_collision(c, &loc, speed, t) {
                let message = messages::collision(c.other_type_id, c.other_id, msg_loc(&loc));
                let e = Infraction::located(kind, message, loc, t);
                record(&mut self.collision_events, &mut events, e);
            }
        }

        let driving = self.net.waypoint(&loc, LaneType::DRIVING);
        // The parking lane only matters when it is at least as near as the driving one.
        let parking = match &driving {
            Some(d) => {
                self.net
                    .waypoint_within(&loc, LaneType::PARKING, loc.distance(&d.location()))
            }
            None => self.net.waypoint(&loc, LaneType::PARKING),
        };

        // The route criteria, in the Leaderboard's order.
        let completed = self.rc.update(&self.route, &loc);
        if let Some(v) = outside_switch {
            self.outside.set_outside_lanes_active(v);
        }
        let created = self.outside.update(
            &self.route,
            &loc,
            ego.rotation.yaw,
            driving.as_ref(),
            parking.as_ref(),
            wrong_dir_switch,
        );
        if created {
            events.push(self.outside_event(t));
        }
        self.collision.update(&loc, t);
        for li in self
            .red
            .update(ego, input.ego_extent.x, input.traffic_lights, &self.net)
        {
            let light = &self.red.lights()[li].spec;
            let l = light.transform.location;
            let message = messages::red_light(light.id, msg_loc(&l));
            let e = Infraction::located(InfractionKind::RedLight, message, l, t);
            record(&mut self.red_events, &mut events, e);
        }
        if let Some(si) =
            self.stop
                .update(ego, &input.ego_velocity, speed, driving.as_ref(), &self.net)
        {
            let stop = &self.stop.stops()[si].spec;
            let l = stop.transform.location;
            let message = messages::stop_sign(stop.id, msg_loc(&l));
            let e = Infraction::located(InfractionKind::StopSign, message, l, t);
            record(&mut self.stop_events, &mut events, e);
        }
        if let Some(p) =
            self.min_speed
                .update(&self.route, &loc, speed, input.background_speeds_mps)
        {
            record(
                &mut self.min_speed_events,
                &mut events,
                min_speed_event(p, t),
            );
        }
        let mut reasons = Vec::new();
        if self.in_route.update(&self.route, &loc) {
            let message = messages::route_deviation(msg_loc(&loc));
            let e = Infraction::located(InfractionKind::RouteDeviation, message, loc, t);
            record(&mut self.deviation_events, &mut events, e);
            reasons.push(EndReason::RouteDeviation);
        }
        if self.blocked.update(t, speed, blocked_switch) {
            let message = messages::agent_blocked(msg_loc(&loc));
            let e = Infraction::located(InfractionKind::AgentBlocked, message, loc, t);
            record(&mut self.blocked_events, &mut events, e);
            reasons.push(EndReason::AgentBlocked);
        }
        if self
            .timeout
            .update(&self.route, &loc, input.ego_speed_limit_kmh, t)
        {
            let message = messages::ROUTE_TIMEOUT.to_string();
            events.push(Infraction::located(
                InfractionKind::RouteTimeout,
                message,
                loc,
                t,
            ));
            reasons.push(EndReason::RouteTimeout);
        }
        // The status the record will show: completion wins, then the last failure message
        // the Leaderboard would write (timeout first, then deviation, then blocked).
        self.ended = if completed {
            Some(EndReason::Completed)
        } else {
            [
                EndReason::AgentBlocked,
                EndReason::RouteDeviation,
                EndReason::RouteTimeout,
            ]
            .into_iter()
            .find(|r| reasons.contains(r))
        };
        self.outcome(events, input)
    }

    fn outcome(&self, events: Vec<Infraction>, input: &TickInput<'_>) -> TickOutcome {
        TickOutcome {
            events,
            ended: self.ended,
            route_completion: self.rc.route_completion(),
            active_stop_zone: self.stop.active_zone().map(|s| StopZone {
                id: s.id,
                transform: s.transform,
                trigger: s.trigger,
            }),
            traffic_light_zone: if self.ended.is_some() {
                None
            } else {
                self.light_zone(input)
            },
        }
    }

    /// PRIBOOT's `check_tl_state` on the referee's lights ([`zone_light`]).
    fn light_zone(&self, input: &TickInput<'_>) -> Option<LightZone> {
        let ego = &input.ego_transform;
        let light = zone_light(
            self.red.lights(),
            &ego.location,
            &ego.forward(),
            input.ego_extent.x,
            |tail| {
                self.net
                    .waypoint(tail, LaneType::DRIVING)
                    .map(|w| (w.road_id, w.lane_id))
            },
        )?;
        let state = input
            .traffic_lights
            .iter()
            .find(|(id, _)| *id == light.spec.id)
            .map(|(_, s)| *s)
            .unwrap_or(LightState::Unknown);
        let state = match state {
            LightState::Red | LightState::Yellow => state,
            _ => LightState::Green,
        };
        Some(LightZone {
            id: light.spec.id,
            state,
        })
    }

    fn scenario_event(&mut self, kind: InfractionKind, t: f64) -> Infraction {
        let message = match kind {
            InfractionKind::ScenarioTimeout => messages::SCENARIO_TIMEOUT,
            _ => messages::YIELD_TO_EMERGENCY_VEHICLE,
        };
        let e = Infraction {
            kind,
            message: message.to_string(),
            percentage: None,
            location: None,
            game_time_s: t,
        };
        self.scenario_events.push(e.clone());
        e
    }

    fn outside_event(&self, t: f64) -> Infraction {
        let (m, p) = self.outside.event().unwrap_or((0.0, 0.0));
        Infraction {
            kind: InfractionKind::OutsideRouteLanes,
            message: messages::outside_route_lanes(m, p),
            percentage: Some(p),
            location: None,
            game_time_s: t,
        }
    }

    /// Ends the route (terminating every criterion as the Leaderboard does) and writes its
    /// record: infraction lists, scores (through `priboot-scoring`'s penalties), status,
    /// `num_infractions` and meta.
    pub fn finish(mut self, meta: RunMeta) -> RouteRecord {
        let t = self.last_time_s;
        for p in self
            .min_speed
            .terminate(&self.route, self.config.min_speed_final_evaluations)
        {
            let e = min_speed_event(p, t);
            self.min_speed_events.push(e);
        }
        for y in std::mem::take(&mut self.yields) {
            if y.terminate() {
                self.scenario_event(InfractionKind::YieldToEmergencyVehicle, t);
            }
        }
        for s in std::mem::take(&mut self.scenario_timeouts) {
            if s.terminate() {
                self.scenario_event(InfractionKind::ScenarioTimeout, t);
            }
        }
        let mut lists = InfractionLists::default();
        let mut scored: Vec<Event> = Vec::new();
        let mut failure = meta.failure.as_ref().map(|f| f.message().to_string());
        if self.timeout.timed_out() {
            lists
                .route_timeout
                .push(messages::ROUTE_TIMEOUT.to_string());
            failure = Some("Agent timed out".to_string());
        }
        let outside = self.outside.event().map(|_| self.outside_event(t));
        let ordered = outside
            .iter()
            .chain(&self.collision_events)
            .chain(&self.red_events)
            .chain(&self.stop_events)
            .chain(&self.min_speed_events)
            .chain(&self.deviation_events)
            .chain(&self.blocked_events)
            .chain(&self.scenario_events);
        for e in ordered {
            lists.get_mut(e.kind).push(e.message.clone());
            match e.kind {
                InfractionKind::RouteDeviation => {
                    failure = Some("Agent deviated from the route".into())
                }
                InfractionKind::AgentBlocked => failure = Some("Agent got blocked".into()),
                _ => {}
            }
            scored.push(Event {
                kind: e.kind,
                percentage: e.percentage,
            });
        }
        let rc = self.rc.route_completion();
        let ip = self.config.penalty.infraction_penalty(&scored);
        let num_infractions = lists.total();
        let status = if rc >= 100.0 {
            if num_infractions > 0 {
                "Completed"
            } else {
                "Perfect"
            }
            .to_string()
        } else {
            match failure {
                Some(f) => format!("Failed - {f}"),
                None => "Failed".to_string(),
            }
        };
        RouteRecord {
            index: Some(meta.index),
            route_id: meta.route_id,
            scenario_name: None,
            weather_id: None,
            save_name: None,
            status,
            num_infractions,
            infractions: lists,
            scores: RouteScores {
                score_route: round_to(rc, 6),
                score_penalty: round_to(ip, 6),
                score_composed: round_to((rc * ip).max(0.0), 6),
            },
            meta: RouteMeta {
                route_length: self.route.lb_route_length(),
                duration_game: round_to(meta.duration_game_s, 3),
                duration_system: round_to(meta.duration_system_s, 3),
            },
            town_name: None,
        }
    }
}

/// Keeps `e` in its criterion's list and reports it among this tick's events.
fn record(list: &mut Vec<Infraction>, events: &mut Vec<Infraction>, e: Infraction) {
    list.push(e.clone());
    events.push(e);
}

fn min_speed_event(p: f64, t: f64) -> Infraction {
    Infraction {
        kind: InfractionKind::MinSpeed,
        message: messages::min_speed(p),
        percentage: Some(p),
        location: None,
        game_time_s: t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::CollisionEvent;
    use crate::testnet::{pose, StraightRoad};
    use priboot_map::Location;
    use priboot_scoring::{score_route, ScoringRules};

    type Referee = RouteCriteria<StraightRoad>;

    fn referee(config: CriteriaConfig, lights: Vec<TrafficLightSpec>) -> Referee {
        let road = StraightRoad::new();
        let route = road.route(0.0, 300.0);
        RouteCriteria::with_network(road, &route, config, lights, Vec::new()).unwrap()
    }

    struct Drive {
        t: f64,
        x: f64,
        ended: Option<EndReason>,
        events: Vec<Infraction>,
    }

    /// Ticks at 20 Hz with speed `v(x, t)` along lane -1 until the route ends or `max_t`.
    fn drive<'a>(
        r: &mut Referee,
        max_t: f64,
        mut extra: impl FnMut(&mut TickInput<'a>, f64, f64),
        v: impl Fn(f64, f64) -> f64,
    ) -> Drive {
        let mut d = Drive {
            t: 0.0,
            x: 0.0,
            ended: None,
            events: Vec::new(),
        };
        while d.t < max_t {
            d.t += 0.05;
            let speed = v(d.x, d.t);
            d.x += speed * 0.05;
            let mut input =
                TickInput::ego(d.t, pose(d.x, 1.75, 0.0), Location::new(speed, 0.0, 0.0));
            extra(&mut input, d.x, d.t);
            let out = r.tick(&input);
            d.events.extend(out.events);
            if out.ended.is_some() {
                d.ended = out.ended;
                break;
            }
        }
        d
    }

    fn meta(d: &Drive) -> RunMeta {
        RunMeta::new("RouteScenario_3_rep0", 3, d.t, 12.3456)
    }

    #[test]
    fn a_clean_drive_is_perfect_in_the_leaderboard_layout() {
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let d = drive(&mut r, 100.0, |_, _, _| {}, |_, _| 8.0);
        assert_eq!(d.ended, Some(EndReason::Completed));
        assert!(d.events.is_empty());
        let rec = r.finish(meta(&d));
        let json = serde_json::to_string(&rec).unwrap();
        // 299 one-metre segments + the lifted first one, sqrt(1 + 0.5²).
        let expected = concat!(
            r#"{"index":3,"route_id":"RouteScenario_3_rep0","status":"Perfect","num_infractions":0,"#,
            r#""infractions":{"collisions_layout":[],"collisions_pedestrian":[],"collisions_vehicle":[],"#,
            r#""red_light":[],"stop_infraction":[],"outside_route_lanes":[],"min_speed_infractions":[],"#,
            r#""yield_emergency_vehicle_infractions":[],"scenario_timeouts":[],"route_dev":[],"#,
            r#""vehicle_blocked":[],"route_timeout":[]},"#,
            r#""scores":{"score_route":100,"score_penalty":1.0,"score_composed":100.0},"#,
            r#""meta":{"route_length":300.118,"duration_game":"#,
        );
        let expected = format!(
            "{expected}{},\"duration_system\":12.346}}}}",
            messages::python_float_repr(round_to(d.t, 3))
        );
        assert_eq!(json, expected);
        // RC > 99 once point 298 of 300 (99.33 %) is passed, within 10 m of the end:
        // x = 298.0 (+ float dust), tick 745.
        assert!((d.t - 37.25).abs() < 1e-9, "{}", d.t);
    }

    #[test]
    fn standing_still_ends_with_agent_got_blocked() {
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let d = drive(
            &mut r,
            400.0,
            |_, _, _| {},
            |x, _| if x < 100.2 { 8.0 } else { 0.0 },
        );
        assert_eq!(d.ended, Some(EndReason::AgentBlocked));
        // 12.5 s to get there, then strictly more than 180 s standing.
        assert!((d.t - 192.6).abs() < 0.11, "{}", d.t);
        let x = d.x;
        let rec = r.finish(meta(&d));
        assert_eq!(rec.status, "Failed - Agent got blocked");
        assert_eq!(rec.num_infractions, 1);
        assert_eq!(
            rec.infractions.vehicle_blocked,
            vec![format!(
                "Agent got blocked at (x={}, y=1.75, z=0.0)",
                messages::python_float_repr(round_to(x, 3))
            )]
        );
        // Stopped at x = 100.4: point 100 passed; the first point sits 0.5 m up (the ego's
        // spawn lift), so its segment is 1.118 m: 100.118 / 300.118.
        assert_eq!(rec.scores.score_route, 33.36);
        assert_eq!(rec.scores.score_penalty, 1.0);
        assert_eq!(rec.scores.score_composed, 33.36);
    }

    #[test]
    fn penalties_multiply_and_score_like_the_leaderboard() {
        let road = StraightRoad::new();
        let light = road.signal(42, 1.0, Location::new(1.75, 1.0, 1.0));
        let mut r = referee(CriteriaConfig::LB20, vec![light]);
        let states = [(42u64, LightState::Red)];
        let car = [CollisionEvent {
            other_id: 9,
            other_type_id: "vehicle.lincoln.mkz_2020",
        }];
        let walker = [CollisionEvent {
            other_id: 10,
            other_type_id: "walker.pedestrian.0001",
        }];
        let traffic = [10.0];
        let d = drive(
            &mut r,
            100.0,
            |input, x, _| {
                input.traffic_lights = &states;
                input.background_speeds_mps = &traffic;
                if (50.0..50.4).contains(&x) || (51.0..51.4).contains(&x) {
                    input.collisions = &car; // the second hit is the same car: once
                }
                if (120.0..120.4).contains(&x) {
                    input.collisions = &walker;
                }
            },
            |_, _| 8.0,
        );
        assert_eq!(d.ended, Some(EndReason::Completed));
        let rec = r.finish(meta(&d));
        assert_eq!(rec.status, "Completed");
        assert_eq!(rec.infractions.collisions_vehicle.len(), 1);
        assert_eq!(rec.infractions.collisions_pedestrian.len(), 1);
        assert_eq!(rec.infractions.red_light.len(), 1);
        assert!(rec.infractions.red_light[0]
            .starts_with("Agent ran a red light 42 at (x=199.0, y=5.0, z=0.0)"));
        // 3 checkpoints at 80 % + the final one twice.
        assert_eq!(
            rec.infractions.min_speed_infractions,
            vec!["Average speed is 80.0% of the surrounding traffic's one"; 5]
        );
        assert_eq!(rec.num_infractions, 8);
        let ip = 0.6 * 0.5 * 0.7 * (1.0 - 0.3 * 0.2f64).powi(5);
        assert!(
            (rec.scores.score_penalty - round_to(ip, 6)).abs() < 1e-12,
            "{}",
            rec.scores.score_penalty
        );
        let rescored = score_route(&rec, &ScoringRules::default());
        assert_eq!(rescored.recomputed_penalty, rec.scores.score_penalty);
        assert_eq!(rescored.driving_score, rec.scores.score_composed);
        // Bench2Drive: min speed costs nothing.
        let mut r = referee(CriteriaConfig::BENCH2DRIVE, Vec::new());
        let d = drive(
            &mut r,
            100.0,
            |i, _, _| i.background_speeds_mps = &traffic,
            |_, _| 8.0,
        );
        let rec = r.finish(meta(&d));
        assert!(rec.infractions.min_speed_infractions.len() > 5);
        assert_eq!(rec.scores.score_penalty, 1.0);
        assert_eq!(rec.status, "Completed");
    }

    #[test]
    fn off_road_share_multiplies_ip() {
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let mut d = Drive {
            t: 0.0,
            x: 0.0,
            ended: None,
            events: Vec::new(),
        };
        while d.ended.is_none() && d.t < 100.0 {
            d.t += 0.05;
            d.x += 0.4;
            let y = if (100.0..130.0).contains(&d.x) {
                6.5
            } else {
                1.75
            };
            let out = r.tick(&TickInput::ego(
                d.t,
                pose(d.x, y, 0.0),
                Location::new(8.0, 0.0, 0.0),
            ));
            d.events.extend(out.events);
            d.ended = out.ended;
        }
        let (m, p) = r.outside_route_lanes().unwrap();
        assert!((m - 30.0).abs() <= 1.0, "{m}");
        let rec = r.finish(meta(&d));
        assert_eq!(rec.status, "Completed");
        assert_eq!(
            rec.infractions.outside_route_lanes,
            vec![messages::outside_route_lanes(m, p)]
        );
        assert_eq!(rec.scores.score_penalty, round_to(1.0 - p / 100.0, 6));
        assert_eq!(rec.scores.score_route, 100.0, "off-road leaves RC alone");
    }

    #[test]
    fn deviation_and_timeout_and_evaluator_failures_set_the_status() {
        // Deviation: 31 m sideways.
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let mut t = 0.0;
        let mut ended = None;
        for k in 0..400 {
            t += 0.05;
            let x = 0.4 * k as f64;
            let y = if x > 60.0 { 33.0 } else { 1.75 };
            ended = r
                .tick(&TickInput::ego(
                    t,
                    pose(x, y, 0.0),
                    Location::new(8.0, 0.0, 0.0),
                ))
                .ended;
            if ended.is_some() {
                break;
            }
        }
        assert_eq!(ended, Some(EndReason::RouteDeviation));
        let rec = r.finish(RunMeta::new("RouteScenario_1_rep0", 0, t, 1.0));
        assert_eq!(rec.status, "Failed - Agent deviated from the route");
        assert_eq!(rec.infractions.route_dev.len(), 1);
        // Route timeout: creeping at 0.15 m/s (above the blocked speed) never makes it.
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let d = drive(
            &mut r,
            2000.0,
            |i, _, _| i.ego_speed_limit_kmh = 36.0,
            |_, _| 0.15,
        );
        assert_eq!(d.ended, Some(EndReason::RouteTimeout));
        assert!((d.t - 300.0 / 0.85).abs() < 2.0, "{}", d.t);
        let rec = r.finish(meta(&d));
        assert_eq!(rec.status, "Failed - Agent timed out");
        assert_eq!(
            rec.infractions.route_timeout,
            vec!["Route timeout.".to_string()]
        );
        // The agent crashed half-way.
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let d = drive(&mut r, 10.0, |_, _, _| {}, |_, _| 8.0);
        let mut m = meta(&d);
        m.failure = Some(EvaluatorFailure::AgentCrashed);
        assert_eq!(r.finish(m).status, "Failed - Agent crashed");
    }

    #[test]
    fn scenario_hooks_drive_yield_and_scenario_timeout() {
        let ev_behind = |x: f64| Transform {
            location: Location::new(x - 20.0, 1.75, 0.0),
            ..pose(0.0, 0.0, 0.0)
        };
        // The ego stays in front of the EV: failed to yield. A blocking scenario times out.
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let start = [
            ScenarioHook::YieldTestStart { scenario: 1 },
            ScenarioHook::ScenarioTimeoutTestStart { scenario: 2 },
        ];
        let mut hooks = Vec::new();
        let d = drive(
            &mut r,
            100.0,
            |input, x, t| {
                hooks.clear();
                if t < 0.06 {
                    hooks.extend_from_slice(&start);
                }
                hooks.push(ScenarioHook::EmergencyVehicle {
                    scenario: 1,
                    transform: ev_behind(x),
                });
                if (10.0..10.06).contains(&t) {
                    hooks.push(ScenarioHook::YieldTestStop { scenario: 1 });
                    hooks.push(ScenarioHook::ScenarioTimeoutFired { scenario: 2 });
                    hooks.push(ScenarioHook::ScenarioTimeoutTestStop { scenario: 2 });
                }
                // The slice must outlive the tick: leak a copy (tests only).
                input.hooks = Box::leak(hooks.clone().into_boxed_slice());
            },
            |_, _| 8.0,
        );
        let kinds: Vec<_> = d.events.iter().map(|e| e.kind).collect();
        assert_eq!(
            kinds,
            vec![
                InfractionKind::YieldToEmergencyVehicle,
                InfractionKind::ScenarioTimeout
            ]
        );
        let rec = r.finish(meta(&d));
        assert_eq!(
            rec.infractions.yield_emergency_vehicle_infractions,
            vec!["Agent failed to yield to an emergency vehicle"]
        );
        assert_eq!(
            rec.infractions.scenario_timeouts,
            vec!["Agent timed out a scenario"]
        );
        assert_eq!(rec.scores.score_penalty, round_to(0.7 * 0.7, 6));
        // The EV overtook (it is ahead of the ego when the scenario ends) and no timeout.
        let mut r = referee(CriteriaConfig::LB20, Vec::new());
        let d = drive(
            &mut r,
            100.0,
            |input, x, t| {
                let ev = Transform {
                    location: Location::new(x + 20.0, 1.75, 0.0),
                    ..pose(0.0, 0.0, 0.0)
                };
                let h: Vec<ScenarioHook> = if t < 0.06 {
                    start.to_vec()
                } else if t < 10.0 {
                    vec![ScenarioHook::EmergencyVehicle {
                        scenario: 1,
                        transform: ev,
                    }]
                } else {
                    Vec::new()
                };
                input.hooks = Box::leak(h.into_boxed_slice());
            },
            |_, _| 8.0,
        );
        let rec = r.finish(meta(&d));
        // Both criteria were still running at the route's end: terminated without events.
        assert_eq!(rec.status, "Perfect", "{:?}", rec.infractions);
    }

    #[test]
    fn the_active_stop_zone_is_reported_until_the_ego_stops() {
        let road = StraightRoad::new();
        let stop = road.signal(5, 1.5, Location::new(1.75, 1.75, 1.0));
        let route = road.route(0.0, 300.0);
        let mut r = RouteCriteria::with_network(
            road,
            &route,
            CriteriaConfig::PRIBOOT,
            Vec::new(),
            vec![stop],
        )
        .unwrap();
        let (mut t, mut x) = (0.0, 0.0);
        let (mut zone_ticks, mut zone_after_stop, mut stopped_for) = (0, 0, 0);
        loop {
            t += 0.05;
            // Halt for 2 s at x = 197.6 (the box spans 196.4..200.6).
            let v = if (197.6..198.0).contains(&x) && stopped_for < 40 {
                0.0
            } else {
                4.0
            };
            if v == 0.0 {
                stopped_for += 1;
            }
            x += v * 0.05;
            let out = r.tick(&TickInput::ego(
                t,
                pose(x, 1.75, 0.0),
                Location::new(v, 0.0, 0.0),
            ));
            assert!(out.events.is_empty(), "{:?}", out.events);
            if let Some(z) = out.active_stop_zone {
                assert_eq!(z.id, 5);
                zone_ticks += 1;
                if stopped_for > 0 {
                    zone_after_stop += 1;
                }
            }
            if out.ended.is_some() {
                break;
            }
        }
        assert!(stopped_for == 40 && zone_ticks > 0);
        assert_eq!(
            zone_after_stop, 0,
            "the zone disappears on the tick the ego stops"
        );
        assert_eq!(r.finish(RunMeta::new("r", 0, t, 0.0)).status, "Perfect");
    }
}

#[cfg(test)]
mod light_zone_tests {
    use super::*;
    use crate::testnet::{pose, StraightRoad};
    use priboot_map::Location;

    /// The criteria of a straight-road route from x = `start_x`, light 42 at its end.
    fn with_light_42(start_x: f64) -> RouteCriteria<StraightRoad> {
        let road = StraightRoad::new();
        let light = road.signal(42, 1.0, Location::new(1.75, 1.0, 1.0));
        let route = road.route(start_x, 300.0);
        RouteCriteria::with_network(
            road,
            &route,
            CriteriaConfig::PRIBOOT,
            vec![light],
            Vec::new(),
        )
        .unwrap()
    }

    #[test]
    fn the_light_zone_covers_the_lane_just_before_the_stop_line() {
        let mut r = with_light_42(150.0);
        let states = [(42u64, LightState::Yellow)];
        let mut zone_xs = Vec::new();
        let mut x = 150.0;
        let mut t = 0.0;
        while x < 230.0 {
            t += 0.05;
            let mut input = TickInput::ego(t, pose(x, 1.75, 0.0), Location::new(8.0, 0.0, 0.0));
            input.traffic_lights = &states;
            if let Some(z) = r.tick(&input).traffic_light_zone {
                assert_eq!(
                    z,
                    LightZone {
                        id: 42,
                        state: LightState::Yellow
                    }
                );
                zone_xs.push(x);
            }
            x += 0.4;
        }
        // Centre (199, 1.75) within 5 m, and the tail (x − 3.45) still on road 1.
        let (lo, hi) = (zone_xs[0], zone_xs[zone_xs.len() - 1]);
        assert!(
            (lo - 194.0).abs() < 0.41 && (hi - 203.45).abs() < 0.41,
            "{lo}..{hi}"
        );
        // Other lane (driving -x in lane +1 beside the stop line): not in the zone.
        let mut r = with_light_42(190.0);
        let mut input = TickInput::ego(0.05, pose(197.0, -1.75, 180.0), Location::default());
        input.traffic_lights = &states;
        let out = r.tick(&input);
        assert_eq!(out.ended, None);
        assert_eq!(out.traffic_light_zone, None);
        // The same spot in the right lane is in it.
        input.ego_transform = pose(197.0, 1.75, 0.0);
        input.game_time_s = 0.1;
        assert!(r.tick(&input).traffic_light_zone.is_some());
    }
}
