//! ControlLoss: three debris props lie on the ego lane 14, 48 and 74 m past the trigger;
//! while the ego is within 2 m of one, Gaussian noise is added to the control it applies
//! (facts §8.3). The noise keeps the pre-fix upstream clamp of this LB2.0 copy: steer is
//! clamped to [0, 1] (so a left steer is lost on a noisy tick) and throttle to [−1, 1]
//! (the simulator then clamps it to [0, 1] as CARLA's server does).

use crate::scenario::support::{
    ahead, ego_distance, route_progress_since_trigger, trigger_waypoint,
};
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use rand::Rng;
use rand_distr_free::normal;

/// Debris distances along the lane from the trigger, metres.
pub const DEBRIS_DISTANCES_M: [f64; 3] = [14.0, 48.0, 74.0];
/// The ego is perturbed while within this distance of a debris prop, metres.
pub const NOISE_RADIUS_M: f64 = 2.0;
pub const THROTTLE_MEAN: f64 = 0.03;
pub const THROTTLE_STD: f64 = 0.01;
pub const STEER_MEAN: f64 = 0.055;
pub const STEER_STD: f64 = 0.015;
/// The scenario ends this far past the last debris, metres (no effect after the last one).
const END_PAST_LAST_M: f64 = 10.0;
const DEBRIS_TYPES: [&str; 3] = [
    "static.prop.dirtdebris01",
    "static.prop.dirtdebris02",
    "static.prop.dirtdebris03",
];
/// Flat patch of dirt, half sizes (our estimate of the props' footprint).
const DEBRIS_EXTENT: [f64; 3] = [1.0, 1.0, 0.05];

struct Debris {
    id: u64,
    x: f64,
    y: f64,
    /// Signs of the throttle and steer noise means for this prop.
    throttle_sign: f64,
    steer_sign: f64,
}

pub struct ControlLoss {
    debris: Vec<Debris>,
    noisy_ticks: u32,
}

pub fn build() -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(ControlLoss {
        debris: Vec::new(),
        noisy_ticks: 0,
    }))
}

/// Seeded normal draws without an extra crate (Box–Muller on the scenario's stream).
mod rand_distr_free {
    use rand::Rng;
    pub fn normal<R: Rng>(rng: &mut R, mean: f64, std: f64) -> f64 {
        let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
        let u2: f64 = rng.gen::<f64>();
        mean + std * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

impl ControlLoss {
    /// Ticks on which noise was applied so far.
    pub fn noisy_ticks(&self) -> u32 {
        self.noisy_ticks
    }
}

impl Scenario for ControlLoss {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        let map = ctx.world.map();
        let wp = trigger_waypoint(map, ctx.config)?;
        let mut places = Vec::new();
        for d in DEBRIS_DISTANCES_M {
            let p = ahead(map, &wp, d).ok_or_else(|| {
                ScenarioError::setup(ctx.config, format!("no lane {d} m past the trigger"))
            })?;
            places.push(p.transform);
        }
        for t in places {
            let l = t.location;
            let kind = DEBRIS_TYPES[ctx.rng.gen_range(0..DEBRIS_TYPES.len())];
            let id = ctx.world.spawn_scripted(
                ctx.id,
                kind,
                DEBRIS_EXTENT,
                [l.x, l.y, l.z, t.rotation.yaw],
                false,
            );
            if let Some(a) = ctx.world.scripted_mut(id) {
                a.collides = false;
            }
            let sign = |b: bool| if b { 1.0 } else { -1.0 };
            self.debris.push(Debris {
                id,
                x: l.x,
                y: l.y,
                throttle_sign: sign(ctx.rng.gen_bool(0.5)),
                steer_sign: sign(ctx.rng.gen_bool(0.5)),
            });
        }
        Ok(())
    }

    fn blocking(&self) -> bool {
        false
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        let near = self
            .debris
            .iter()
            .find(|d| ego_distance(ctx, d.x, d.y) < NOISE_RADIUS_M)
            .map(|d| (d.throttle_sign, d.steer_sign, d.id));
        if let Some((ts, ss, _)) = near {
            let dt = normal(ctx.rng, ts * THROTTLE_MEAN, THROTTLE_STD);
            let dsteer = normal(ctx.rng, ss * STEER_MEAN, STEER_STD);
            let c = &mut *ctx.control;
            // The clamp quirk of this scenario_runner copy (facts §8.3).
            c.throttle = (c.throttle + dt).clamp(-1.0, 1.0);
            c.steer = (c.steer + dsteer).clamp(0.0, 1.0);
            self.noisy_ticks += 1;
        }
        let last = DEBRIS_DISTANCES_M[DEBRIS_DISTANCES_M.len() - 1];
        if route_progress_since_trigger(ctx) > last + END_PAST_LAST_M {
            Status::Done
        } else {
            Status::Running
        }
    }

    fn phase(&self) -> &str {
        "debris"
    }
}
