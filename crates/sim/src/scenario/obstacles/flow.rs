//! A stream of scenario cars along one lane, from a source to a sink (scenario_runner's
//! `OppositeActorFlow` / `InvadingActorFlow`): a new car leaves the source once the previous
//! one is `gap` metres away (gap drawn from an interval), cars drive through the traffic
//! model with a fixed plan and are removed at the sink. While it runs the flow has its lane
//! to itself (`ChangeOppositeBehavior(active=False)`): background cars on its lanes are
//! removed once they are out of the ego's near sight.

use super::super::{ScenarioCtx, ScenarioError};
use super::common::{lane_run, random_car, LaneRun};
use crate::traffic::VehicleScript;
use priboot_map::Waypoint;
use priboot_routes::ScenarioConfig;
use rand::Rng;

/// One actor flow.
#[derive(Clone, Debug)]
pub struct ActorFlow {
    run: LaneRun,
    /// Source position (x, y), for the spacing test.
    source_xy: [f64; 2],
    gap_m: (f64, f64),
    next_gap_m: f64,
    /// Lateral shift of the cars from the lane centre, metres, + right of their travel.
    lateral_offset_m: f64,
    last: Option<u64>,
    /// Ids of the cars alive.
    pub cars: Vec<u64>,
    /// Cars spawned so far.
    pub spawned: usize,
}

/// Background cars on the flow's lanes nearer than this to the ego are left alone, metres.
const KEEP_NEAR_EGO_M: f64 = 30.0;

impl ActorFlow {
    /// A flow along the lane of `source` (in that lane's own direction) for `length_m`.
    pub fn new(
        ctx: &ScenarioCtx<'_>,
        cfg: &ScenarioConfig,
        source: &Waypoint,
        length_m: f64,
        gap_m: (f64, f64),
        lateral_offset_m: f64,
    ) -> Result<ActorFlow, ScenarioError> {
        let run = lane_run(ctx.world.map(), ctx.world.graph(), source, length_m)
            .ok_or_else(|| ScenarioError::setup(cfg, "actor flow source is not a driving lane"))?;
        let l = source.location();
        let (lo, hi) = (gap_m.0.min(gap_m.1), gap_m.0.max(gap_m.1));
        Ok(ActorFlow {
            run,
            source_xy: [l.x, l.y],
            gap_m: (lo.max(1.0), hi.max(1.0)),
            next_gap_m: lo.max(1.0),
            lateral_offset_m,
            last: None,
            cars: Vec::new(),
            spawned: 0,
        })
    }

    /// Removes background cars from the flow's lanes (out of the ego's near sight).
    fn clear_background(&self, ctx: &mut ScenarioCtx<'_>) {
        let (ex, ey) = (ctx.world.ego().x, ctx.world.ego().y);
        let run = &self.run;
        let doomed: Vec<u64> = ctx
            .world
            .vehicles()
            .iter()
            .filter(|v| v.script.is_none())
            .filter(|v| v.path == run.path || run.plan.contains(&v.path))
            .filter(|v| (v.pose[0] - ex).hypot(v.pose[1] - ey) > KEEP_NEAR_EGO_M)
            .map(|v| v.id)
            .collect();
        for id in doomed {
            ctx.world.remove_actor(id);
        }
    }

    /// Spawns, and removes the cars that reached the sink.
    pub fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) {
        let (end_path, end_d) = (self.run.end_path, self.run.end_d);
        let mut gone = Vec::new();
        self.cars.retain(|&id| match ctx.world.vehicle(id) {
            None => false,
            Some(v) if v.path == end_path && v.d >= end_d => {
                gone.push(id);
                false
            }
            Some(_) => true,
        });
        for id in gone {
            ctx.world.remove_actor(id);
        }
        self.clear_background(ctx);
        let clear = match self.last.and_then(|id| ctx.world.vehicle(id)) {
            None => true,
            Some(v) => {
                let d = (v.pose[0] - self.source_xy[0]).hypot(v.pose[1] - self.source_xy[1]);
                d >= self.next_gap_m
            }
        };
        if !clear {
            return;
        }
        let car = random_car(ctx.rng);
        let mut script = VehicleScript::new(ctx.id);
        script.fixed_plan = true;
        script.lateral_offset_m = self.lateral_offset_m;
        let limit = ctx
            .world
            .graph()
            .path(self.run.path)
            .speed_limit_mps
            .unwrap_or(crate::traffic::DEFAULT_SPEED_LIMIT_MPS);
        if let Some(id) = ctx.world.spawn_scenario_vehicle(
            car,
            self.run.path,
            self.run.d,
            0.8 * limit,
            self.run.plan.clone(),
            script,
        ) {
            self.cars.push(id);
            self.last = Some(id);
            self.spawned += 1;
            self.next_gap_m = if self.gap_m.1 > self.gap_m.0 {
                ctx.rng.gen_range(self.gap_m.0..=self.gap_m.1)
            } else {
                self.gap_m.0
            };
        }
    }
}
