//! Standing obstacles on the ego lane: Accident (police car + two crashed cars),
//! ParkedObstacle (a badly parked car with its hazard lights on) and ConstructionObstacle
//! (cones, an arrow board, debris), each with a TwoWays variant that sends the ego through
//! the opposite lane.

use super::super::support::{
    param_f64, param_interval, param_non_negative, param_side, trigger_waypoint, Side,
};
use super::super::{Scenario, ScenarioCtx, ScenarioError, Status};
use super::common::{
    displaced, leave_space_in_front, lights, local_pose, move_forward, next_or_err, prop_extent,
    random_car, side_prop_pose, vehicle_extent,
};
use super::phases::{self, opposite_lane, Behaviour, OppositeFlowSpec};
use priboot_map::Waypoint;
use priboot_routes::ScenarioConfig;

/// Which obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Accident,
    Parked,
    Construction,
}

/// Accident: lateral offset of the cars, × lane_width / 2 (`_offset`).
const ACCIDENT_OFFSET: f64 = 0.6;
/// ParkedObstacle: lateral offset of the car, × lane_width / 2.
const PARKED_OFFSET: f64 = 0.7;
/// Accident: police car → first crashed car → second crashed car, metres.
const FIRST_DISTANCE_M: f64 = 10.0;
const SECOND_DISTANCE_M: f64 = 6.0;
/// The behaviour starts when the ego is this close to the obstacle (Accident, Parked).
const NEAR_M: f64 = 50.0;
/// ConstructionObstacle's `_trigger_distance`.
const CONSTRUCTION_NEAR_M: f64 = 30.0;
/// The scenario ends this far past the obstacle (`_end_distance`).
const END_DISTANCE_M: f64 = 50.0;
/// Background vehicles standing where an obstacle goes are cleared within this radius.
const CLEAR_RADIUS_M: f64 = 8.0;

/// Parameters of one instance.
#[derive(Clone, Debug)]
pub struct Params {
    pub kind: Kind,
    pub two_ways: bool,
    pub distance_m: f64,
    pub side: Side,
    /// Cap on background speed while active, km/h (`SetMaxSpeed`; see the report: not
    /// applied, the world has no such cap).
    pub speed_kmh: f64,
    pub frequency_m: (f64, f64),
}

impl Params {
    pub fn from_config(
        cfg: &ScenarioConfig,
        kind: Kind,
        two_ways: bool,
    ) -> Result<Params, ScenarioError> {
        let default_distance = if kind == Kind::Construction {
            100.0
        } else {
            120.0
        };
        Ok(Params {
            kind,
            two_ways,
            distance_m: param_non_negative(cfg, "distance", default_distance)?,
            side: param_side(cfg, Side::Right)?,
            speed_kmh: param_f64(cfg, "speed", 60.0)?,
            frequency_m: param_interval(cfg, "frequency", (20.0, 100.0))?,
        })
    }
}

/// One standing-obstacle instance.
pub struct StaticBlock {
    p: Params,
    behaviour: Option<Behaviour>,
    /// Lane path and arc-length span the obstacle closes (construction: kept free of
    /// background traffic, as `RemoveRoadLane`).
    closed: Option<(u32, f64, f64)>,
    /// `LeaveSpaceInFront` done.
    space_left: bool,
}

impl StaticBlock {
    pub fn new(p: Params) -> StaticBlock {
        StaticBlock {
            p,
            behaviour: None,
            closed: None,
            space_left: false,
        }
    }

    fn spawn_car(
        ctx: &mut ScenarioCtx<'_>,
        type_id: &str,
        pose: [f64; 4],
        light_state: u32,
    ) -> u64 {
        ctx.world
            .clear_background_near(pose[0], pose[1], CLEAR_RADIUS_M);
        let id = ctx
            .world
            .spawn_scripted(ctx.id, type_id, vehicle_extent(type_id), pose, true);
        if let Some(a) = ctx.world.scripted_mut(id) {
            a.light_state = light_state;
        }
        id
    }

    fn spawn_prop(ctx: &mut ScenarioCtx<'_>, type_id: &str, pose: [f64; 4], blocks: bool) -> u64 {
        let id = ctx
            .world
            .spawn_scripted(ctx.id, type_id, prop_extent(type_id), pose, blocks);
        if type_id.contains("debris") {
            if let Some(a) = ctx.world.scripted_mut(id) {
                a.collides = false; // flat: driven over
            }
        }
        id
    }

    /// Accident / ParkedObstacle actors; returns (near point, last obstacle waypoint).
    fn setup_vehicles(
        &mut self,
        ctx: &mut ScenarioCtx<'_>,
        start: &Waypoint,
    ) -> (Waypoint, Waypoint) {
        let side = self.p.side;
        let map = ctx.world.map();
        let prop = side_prop_pose(map, start, side);
        Self::spawn_prop(ctx, "static.prop.warningaccident", prop, false);
        let map = ctx.world.map();
        let first = move_forward(map, start, self.p.distance_m);
        if self.p.kind == Kind::Parked {
            let car = random_car(ctx.rng);
            let lights = lights::LEFT_BLINKER | lights::RIGHT_BLINKER | lights::POSITION;
            Self::spawn_car(ctx, car, displaced(&first, side, PARKED_OFFSET), lights);
            return (first, first);
        }
        let police = lights::SPECIAL1 | lights::SPECIAL2 | lights::POSITION;
        Self::spawn_car(
            ctx,
            "vehicle.dodge.charger_police_2020",
            displaced(&first, side, ACCIDENT_OFFSET),
            police,
        );
        let map = ctx.world.map();
        let crash1 = move_forward(map, &first, FIRST_DISTANCE_M);
        let crash2 = move_forward(map, &crash1, SECOND_DISTANCE_M);
        for wp in [crash1, crash2] {
            let car = random_car(ctx.rng);
            Self::spawn_car(ctx, car, displaced(&wp, side, ACCIDENT_OFFSET), 0);
        }
        // The behaviour waits for the ego near the first crashed car.
        (crash1, crash2)
    }

    /// ConstructionObstacle props (`_create_construction_setup`), relative to the
    /// construction waypoint: the arrow board 5 m before it across the lane, debris 2 m
    /// after, four cones every 2 m along the passing side of the lane and three closing it.
    fn setup_construction(
        &mut self,
        ctx: &mut ScenarioCtx<'_>,
        cfg: &ScenarioConfig,
        start: &Waypoint,
    ) -> Result<(Waypoint, Waypoint), ScenarioError> {
        let side = self.p.side;
        let prop = side_prop_pose(ctx.world.map(), start, side);
        Self::spawn_prop(ctx, "static.prop.warningconstruction", prop, false);
        let wp = next_or_err(
            ctx.world.map(),
            cfg,
            start,
            self.p.distance_m,
            "the construction",
        )?;
        let t = wp.transform;
        let l = t.location;
        ctx.world.clear_background_near(l.x, l.y, 12.0);
        Self::spawn_prop(
            ctx,
            "static.prop.trafficwarning",
            local_pose(&t, -5.0, 0.0, 270.0),
            true,
        );
        Self::spawn_prop(
            ctx,
            "static.prop.dirtdebris02",
            local_pose(&t, 2.0, 0.0, 90.0),
            false,
        );
        // Cones: on the side the ego passes (opposite to `direction`), k = 0.85 w / 2 off.
        let k = 0.85 * start.lane_width / 2.0;
        let s = side.sign();
        for along in [2.0, 4.0, 6.0, 8.0] {
            Self::spawn_prop(
                ctx,
                "static.prop.constructioncone",
                local_pose(&t, along, -s * k, 0.0),
                true,
            );
        }
        for across in [1.0, 2.0, 3.0] {
            Self::spawn_prop(
                ctx,
                "static.prop.constructioncone",
                local_pose(&t, 8.0, -s * k + s * across, 0.0),
                true,
            );
        }
        if let Some((path, d)) = super::super::support::lane_position(ctx.world.graph(), &wp) {
            self.closed = Some((path, d - 60.0, d + 12.0));
        }
        Ok((wp, wp))
    }

    /// `RemoveRoadLane`: background vehicles on the closed stretch vanish (not in the ego's
    /// sight: at least 25 m from it).
    fn keep_lane_closed(&self, ctx: &mut ScenarioCtx<'_>) {
        let Some((path, lo, hi)) = self.closed else {
            return;
        };
        let (ex, ey) = (ctx.world.ego().x, ctx.world.ego().y);
        let doomed: Vec<u64> = ctx
            .world
            .vehicles()
            .iter()
            .filter(|v| {
                v.script.is_none()
                    && v.path == path
                    && v.d >= lo
                    && v.d <= hi
                    && (v.pose[0] - ex).hypot(v.pose[1] - ey) > 25.0
            })
            .map(|v| v.id)
            .collect();
        for id in doomed {
            ctx.world.remove_actor(id);
        }
    }
}

impl Scenario for StaticBlock {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let cfg = ctx.config.clone();
        let start = trigger_waypoint(ctx.world.map(), &cfg)?;
        let (near, last) = match self.p.kind {
            Kind::Construction => self.setup_construction(ctx, &cfg, &start)?,
            _ => self.setup_vehicles(ctx, &start),
        };
        let end = move_forward(ctx.world.map(), &last, END_DISTANCE_M);
        let flow = if self.p.two_ways {
            let lane = opposite_lane(ctx, &cfg, &last)?;
            Some(OppositeFlowSpec::beside(lane, self.p.frequency_m))
        } else {
            None
        };
        let near_m = if self.p.kind == Kind::Construction {
            CONSTRUCTION_NEAR_M
        } else {
            NEAR_M
        };
        self.behaviour = Some(Behaviour::new(&near, near_m, &end, flow));
        self.keep_lane_closed(ctx);
        Ok(())
    }

    fn before_trigger(&mut self, ctx: &mut ScenarioCtx<'_>) {
        self.keep_lane_closed(ctx);
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        self.keep_lane_closed(ctx);
        if !self.space_left {
            self.space_left = true;
            // Construction closes its lane instead (`RemoveRoadLane`).
            let space = match self.p.kind {
                Kind::Accident => self.p.distance_m + FIRST_DISTANCE_M + SECOND_DISTANCE_M + 20.0,
                Kind::Parked => self.p.distance_m + 20.0,
                Kind::Construction => 0.0,
            };
            if space > 0.0 {
                leave_space_in_front(ctx, space);
            }
        }
        phases::tick(self.behaviour.as_mut(), ctx)
    }

    fn blocking(&self) -> bool {
        true
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        phases::cleanup(self.behaviour.as_ref(), ctx);
    }

    fn phase(&self) -> &str {
        self.behaviour.as_ref().map_or("", |b| b.phase())
    }
}
