//! ControlLoss: three debris props lie on the ego lane 14, 48 and 74 m past the trigger;
//! while the ego is within 2 m of one, Gaussian noise is added to the control it applies
//! (facts §8.3), with the signs of the throttle and steer means drawn per prop. As in
//! scenario_runner's sequence, the props act in order (the second only after the ego was
//! at the first); the scenario ends once the ego drove 110 m from the trigger. The noise keeps the pre-fix upstream clamp of this LB2.0 copy: steer is
//! clamped to [0, 1] (so a left steer is lost on a noisy tick) and throttle to [−1, 1]
//! (the simulator then clamps it to [0, 1] as CARLA's server does).

use crate::scenario::support::{ahead, ego_distance, trigger_waypoint};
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
/// The scenario ends once the ego drove this far since the trigger, metres.
pub const END_DISTANCE_M: f64 = 110.0;
/// scenario_runner's leaderboard copy spawns `dirtdebris01` for all three props.
const DEBRIS_TYPE: &str = "static.prop.dirtdebris01";
/// Flat patch of dirt, half sizes (our estimate of the props' footprint).
const DEBRIS_EXTENT: [f64; 3] = [1.0, 1.0, 0.05];

struct Debris {
    x: f64,
    y: f64,
    /// Signs of the throttle and steer noise means for this prop.
    throttle_sign: f64,
    steer_sign: f64,
}

pub struct ControlLoss {
    debris: Vec<Debris>,
    /// The prop whose noise zone is next (or current), and whether the ego is inside it.
    next: usize,
    inside: bool,
    noisy_ticks: u32,
    driven_m: f64,
    last_ego: Option<[f64; 2]>,
}

pub fn build() -> Result<Box<dyn Scenario>, ScenarioError> {
    Ok(Box::new(ControlLoss {
        debris: Vec::new(),
        next: 0,
        inside: false,
        noisy_ticks: 0,
        driven_m: 0.0,
        last_ego: None,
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
            let kind = DEBRIS_TYPE;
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
        let e = *ctx.world.ego();
        if let Some(l) = self.last_ego {
            self.driven_m += (e.x - l[0]).hypot(e.y - l[1]);
        }
        self.last_ego = Some([e.x, e.y]);
        if let Some(d) = self.debris.get(self.next) {
            let within = ego_distance(ctx, d.x, d.y) < NOISE_RADIUS_M;
            if self.inside && !within {
                // Left this prop's zone: wait for the next one.
                self.inside = false;
                self.next += 1;
            } else if within {
                self.inside = true;
                let dt = normal(ctx.rng, d.throttle_sign * THROTTLE_MEAN, THROTTLE_STD);
                let dsteer = normal(ctx.rng, d.steer_sign * STEER_MEAN, STEER_STD);
                let c = &mut *ctx.control;
                // The clamp quirk of this scenario_runner copy (facts §8.3).
                c.throttle = (c.throttle + dt).clamp(-1.0, 1.0);
                c.steer = (c.steer + dsteer).clamp(0.0, 1.0);
                self.noisy_ticks += 1;
            }
        }
        if self.driven_m >= END_DISTANCE_M {
            Status::Done
        } else {
            Status::Running
        }
    }

    fn phase(&self) -> &str {
        "debris"
    }
}
