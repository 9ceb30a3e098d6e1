//! `PribootAgent`: the original's `ILAgent.run_step` (facts §5.3), in its order.

use super::controller::{ControllerConfig, WaypointController};
use super::debug::{Rule, StepDebug};
use super::hazard::{decide, hazard_distances, SafetyConfig};
use super::light::{light_zone, LightColor, LightZone};
use super::measurements::measurement_vector;
use super::policy::{
    BevInput, PolicyError, PolicyInput, PolicyOutput, WaypointPolicy, NUM_WAYPOINTS,
};
use priboot_bev::RgbImage;
use priboot_routes::RoutePoint;
use priboot_sim::{Agent, BevView, Control, Observation};
use priboot_snapshot::WorldSnapshot;
use std::time::Instant;

/// The agent's rule parameters (defaults: the original's config and code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PribootConfig {
    pub controller: ControllerConfig,
    pub safety: SafetyConfig,
    /// Creep once stopped for more than this many ticks (`stuck_threshold`, 200 = 10 s).
    pub stuck_threshold_ticks: u32,
    /// Length of the straight creeping line, metres (`x_creep`).
    pub creep_length_m: f64,
    /// Below this speed the ego counts as stopped for the stuck counter, m/s.
    pub stopped_mps: f64,
    /// At or above this speed the stuck counter resets, m/s (`velocity_creep`).
    pub creep_release_mps: f64,
    /// Keep every tick's [`StepDebug`] (the last one is always kept).
    pub keep_log: bool,
}

impl Default for PribootConfig {
    fn default() -> Self {
        PribootConfig {
            controller: ControllerConfig::default(),
            safety: SafetyConfig::default(),
            stuck_threshold_ticks: 200,
            creep_length_m: 2.5,
            stopped_mps: 0.1,
            creep_release_mps: 1.0,
            keep_log: true,
        }
    }
}

/// What one step reads, taken out of the observation (so the rules run without a world).
pub struct StepInputs<'a> {
    pub speed_mps: f64,
    pub measurements: [f32; 11],
    pub bev: Option<&'a RgbImage>,
    /// The 14×224×224 mask tensor (for policies reading [`PolicyInput::Masks`]).
    pub masks: Option<&'a [f32]>,
    pub snapshot: &'a WorldSnapshot,
    pub light: Option<LightZone>,
}

/// The PRIBOOT agent around a waypoint policy.
pub struct PribootAgent<P: WaypointPolicy> {
    policy: P,
    cfg: PribootConfig,
    controller: WaypointController,
    stuck_ticks: u32,
    tick: u64,
    last: Option<StepDebug>,
    log: Vec<StepDebug>,
    error: Option<PolicyError>,
}

impl<P: WaypointPolicy> PribootAgent<P> {
    pub fn new(policy: P) -> Self {
        Self::with_config(policy, PribootConfig::default())
    }

    pub fn with_config(policy: P, cfg: PribootConfig) -> Self {
        PribootAgent {
            policy,
            controller: WaypointController::new(cfg.controller),
            cfg,
            stuck_ticks: 0,
            tick: 0,
            last: None,
            log: Vec::new(),
            error: None,
        }
    }

    pub fn config(&self) -> &PribootConfig {
        &self.cfg
    }
    pub fn policy(&self) -> &P {
        &self.policy
    }
    pub fn policy_mut(&mut self) -> &mut P {
        &mut self.policy
    }
    /// The last tick's record.
    pub fn last_debug(&self) -> Option<&StepDebug> {
        self.last.as_ref()
    }
    /// Every tick of the current route (with `keep_log`).
    pub fn debug_log(&self) -> &[StepDebug] {
        &self.log
    }
    /// Takes the route's records, leaving the log empty.
    pub fn take_debug_log(&mut self) -> Vec<StepDebug> {
        std::mem::take(&mut self.log)
    }
    /// The first policy failure of the current route, if any (those ticks braked).
    pub fn policy_error(&self) -> Option<&PolicyError> {
        self.error.as_ref()
    }

    /// Starts a route: fresh PIDs (the original re-creates the agent per route), counters
    /// and log.
    pub fn reset(&mut self) {
        self.controller = WaypointController::new(self.cfg.controller);
        self.stuck_ticks = 0;
        self.tick = 0;
        self.last = None;
        self.log.clear();
        self.error = None;
    }

    fn predict(&mut self, input: &StepInputs<'_>) -> Result<PolicyOutput, PolicyError> {
        let bev = BevInput {
            rgb: input.bev,
            masks: input.masks,
        };
        match self.policy.input() {
            PolicyInput::Rgb if bev.rgb.is_none() => {
                return Err(PolicyError("the observation carries no BEV".into()))
            }
            PolicyInput::Masks if bev.masks.is_none() => {
                return Err(PolicyError("the observation carries no BEV masks".into()))
            }
            _ => {}
        }
        let out = self.policy.predict(&bev, &input.measurements)?;
        if out.waypoints.iter().flatten().any(|v| !v.is_finite()) {
            return Err(PolicyError(format!(
                "non-finite waypoints {:?}",
                out.waypoints
            )));
        }
        Ok(out)
    }

    /// One tick of the rules on already extracted inputs.
    pub fn step_with(&mut self, input: &StepInputs<'_>) -> Control {
        let started = Instant::now();
        let cfg = self.cfg;
        let v = input.speed_mps;
        // 2–3: hazards, brake distances and slow-down bands.
        let safety = decide(&cfg.safety, hazard_distances(input.snapshot, v), v);
        let mut emergency_hazard = safety.emergency;
        // 4: the network.
        let t0 = Instant::now();
        let predicted = self.predict(input);
        let policy_ms = t0.elapsed().as_secs_f64() * 1e3;
        let (net_wps, net_speed, failed) = match predicted {
            Ok(o) => (
                o.waypoints.map(|p| [p[0] as f64, p[1] as f64]),
                o.speed as f64,
                false,
            ),
            Err(e) => {
                self.error.get_or_insert(e);
                ([[0.0; 2]; NUM_WAYPOINTS], 0.0, true)
            }
        };
        // 5: stuck check; 6: the light override.
        let mut is_stuck = false;
        let mut light_brake: Option<LightColor> = None;
        if self.stuck_ticks > cfg.stuck_threshold_ticks {
            match input.light {
                Some(z) if z.color == LightColor::Green => is_stuck = true,
                Some(z) => light_brake = Some(z.color),
                None => is_stuck = true,
            }
        }
        if let Some(z) = input.light {
            if z.color != LightColor::Green {
                light_brake = Some(z.color);
            }
        }
        if light_brake.is_some() {
            is_stuck = false;
        }
        // 7: creeping replaces the waypoints with a short straight line.
        let waypoints = if is_stuck {
            let n = NUM_WAYPOINTS as f64 - 1.0;
            std::array::from_fn(|i| [cfg.creep_length_m * i as f64 / n, 0.0])
        } else {
            net_wps
        };
        // 8: the counter after the check.
        let stuck_at_check = self.stuck_ticks;
        if v < cfg.stopped_mps {
            self.stuck_ticks = self.stuck_ticks.saturating_add(1);
        } else if v >= cfg.creep_release_mps {
            self.stuck_ticks = 0;
        }
        // 9: PID (both PIDs stepped every tick).
        let pid = self.controller.step(&waypoints, v);
        // 10: post-processing.
        let mut steer = pid.steer;
        let mut throttle = pid.throttle;
        let mut brake = pid.brake;
        if brake < 0.05 {
            brake = 0.0;
        }
        if throttle > brake {
            brake = 0.0;
        }
        if safety.slow_down && !is_stuck {
            throttle *= safety.multiplier;
        }
        steer = steer.clamp(-1.0, 1.0);
        throttle = throttle.clamp(0.0, 1.0);
        brake = brake.clamp(0.0, 1.0);
        // 11: emergency (hazards are ignored while creeping; a red light never is).
        if is_stuck {
            emergency_hazard = None;
        }
        let emergency = emergency_hazard.is_some() || light_brake.is_some() || failed;
        if emergency {
            throttle = 0.0;
            brake = 1.0;
            steer = 0.0;
        }
        // 12.
        if brake > 0.5 {
            throttle = 0.0;
        }
        let rule = if failed {
            Rule::PolicyError
        } else if let Some(c) = light_brake {
            Rule::Light(c)
        } else if let Some(h) = emergency_hazard {
            Rule::Emergency(h)
        } else if is_stuck {
            Rule::Creep
        } else if safety.slow_down && safety.multiplier < 1.0 {
            Rule::SlowDown
        } else if pid.brake_rule {
            Rule::PidBrake
        } else {
            Rule::Drive
        };
        let control = Control {
            throttle,
            steer,
            brake,
            hand_brake: false,
            reverse: false,
        };
        let rec = StepDebug {
            tick: self.tick,
            measurements: input.measurements,
            network_waypoints: net_wps,
            network_speed: net_speed,
            waypoints,
            aim: pid.aim,
            desired_speed_mps: pid.desired_speed_mps,
            speed_mps: v,
            rule,
            hazards: safety.distances,
            slow_down_multiplier: if safety.slow_down {
                safety.multiplier
            } else {
                1.0
            },
            light: input.light,
            stuck_ticks: stuck_at_check,
            creeping: is_stuck,
            control,
            policy_ms,
            // Heuristics, light test and controller: the step without the policy.
            control_ms: started.elapsed().as_secs_f64() * 1e3 - policy_ms,
        };
        if cfg.keep_log {
            self.log.push(rec.clone());
        }
        self.last = Some(rec);
        self.tick += 1;
        control
    }
}

impl<P: WaypointPolicy> Agent for PribootAgent<P> {
    fn name(&self) -> &str {
        "priboot"
    }

    fn setup(&mut self, _route: &[RoutePoint]) {
        self.reset();
    }

    fn wants_bev(&self) -> bool {
        true
    }

    /// The network sees what it was trained on: the 224×224 view drawn directly.
    fn wants_network_bev(&self) -> bool {
        true
    }

    /// The RGB view, or the masks when the policy was trained on them.
    fn bev_view(&self) -> BevView {
        match self.policy.input() {
            PolicyInput::Rgb => BevView::NetworkRgb,
            PolicyInput::Masks => BevView::NetworkMasks,
        }
    }

    fn run_step(&mut self, obs: &Observation<'_>) -> Control {
        let input = StepInputs {
            speed_mps: obs.speed_mps,
            measurements: measurement_vector(obs),
            bev: obs.bev,
            masks: obs.masks,
            snapshot: obs.snapshot,
            light: light_zone(obs.world),
        };
        self.step_with(&input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::priboot::hazard::HazardClass;
    use crate::priboot::policy::ConstantPolicy;
    use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3};

    fn actor(id: u64, type_id: &str, x: f64, y: f64, yaw: f64, speed: f64) -> ActorState {
        let (s, c) = yaw.to_radians().sin_cos();
        ActorState {
            id,
            class: ActorClass::from_type_id(type_id).unwrap_or(ActorClass::StaticProp),
            type_id: type_id.into(),
            pose: Pose::flat(x, y, yaw),
            extent: Vec3::new(1.0, 1.0, 1.0),
            velocity: Vec3::new(speed * c, speed * s, 0.0),
        }
    }

    fn snap(actors: Vec<ActorState>) -> WorldSnapshot {
        WorldSnapshot {
            frame: 0,
            time_s: 0.0,
            ego: actor(1, "vehicle.lincoln.mkz_2020", 0.0, 0.0, 0.0, 0.0),
            actors,
            traffic_lights: vec![],
            stop_zone: None,
            route: vec![],
        }
    }

    struct Run {
        agent: PribootAgent<ConstantPolicy>,
        bev: RgbImage,
        snap: WorldSnapshot,
    }

    impl Run {
        fn new(policy: ConstantPolicy) -> Run {
            Run {
                agent: PribootAgent::new(policy),
                bev: RgbImage::new(8, 10),
                snap: snap(vec![]),
            }
        }
        fn step(&mut self, speed_mps: f64, light: Option<LightZone>) -> Control {
            let input = StepInputs {
                speed_mps,
                measurements: [0.0; 11],
                bev: Some(&self.bev),
                masks: None,
                snapshot: &self.snap,
                light,
            };
            self.agent.step_with(&input)
        }
        fn rule(&self) -> Rule {
            self.agent.last_debug().unwrap().rule
        }
    }

    fn red() -> Option<LightZone> {
        Some(LightZone {
            light_id: 3,
            color: LightColor::Red,
        })
    }
    fn green() -> Option<LightZone> {
        Some(LightZone {
            light_id: 3,
            color: LightColor::Green,
        })
    }

    #[test]
    fn drives_on_network_waypoints() {
        let mut r = Run::new(ConstantPolicy::straight(4.0));
        let c = r.step(2.0, None);
        assert!(
            c.throttle > 0.0 && c.brake == 0.0 && c.steer == 0.0,
            "{c:?}"
        );
        assert_eq!(r.rule(), Rule::Drive);
        let d = r.agent.last_debug().unwrap();
        assert!((d.desired_speed_mps - 4.0).abs() < 1e-6);
        assert_eq!(d.aim, [3.0, 0.0]);
    }

    #[test]
    fn creeping_starts_after_more_than_200_stopped_ticks_and_ends_at_1_mps() {
        // The network says stop (all waypoints at the ego): brake until stuck.
        let mut r = Run::new(ConstantPolicy::straight(0.0));
        for tick in 0..=200 {
            let c = r.step(0.0, None);
            assert_eq!(r.rule(), Rule::PidBrake, "tick {tick}");
            assert!(c.brake == 1.0 && c.throttle == 0.0);
        }
        // Tick 201: the counter read 201 > 200 at the check.
        let c = r.step(0.0, None);
        assert_eq!(r.rule(), Rule::Creep);
        let d = r.agent.last_debug().unwrap().clone();
        assert_eq!(d.stuck_ticks, 201);
        assert!((d.waypoints[3][0] - 2.5).abs() < 1e-12 && d.waypoints[1][1] == 0.0);
        assert!((d.desired_speed_mps - 5.0 / 3.0).abs() < 1e-9);
        assert!(c.throttle > 0.0 && c.brake == 0.0, "{c:?}");
        // Crawling at 0.5 m/s keeps creeping; 1 m/s ends it.
        r.step(0.5, None);
        assert_eq!(r.rule(), Rule::Creep);
        r.step(1.0, None);
        assert_eq!(
            r.rule(),
            Rule::Creep,
            "the reset happens after this tick's check"
        );
        r.step(0.0, None);
        assert_eq!(r.rule(), Rule::PidBrake);
    }

    #[test]
    fn creeping_ignores_hazards_but_not_a_red_light() {
        let mut r = Run::new(ConstantPolicy::straight(0.0));
        r.snap = snap(vec![actor(
            9,
            "walker.pedestrian.0001",
            3.0,
            0.0,
            90.0,
            0.0,
        )]);
        for _ in 0..=200 {
            r.step(0.0, None);
            assert_eq!(r.rule(), Rule::Emergency(HazardClass::Pedestrian));
        }
        let c = r.step(0.0, None);
        assert_eq!(r.rule(), Rule::Creep, "hazards ignored while creeping");
        assert!(c.throttle > 0.0);
        let c = r.step(0.0, red());
        assert_eq!(r.rule(), Rule::Light(LightColor::Red));
        assert!(!r.agent.last_debug().unwrap().creeping);
        assert!(c.brake == 1.0 && c.throttle == 0.0 && c.steer == 0.0);
        // In a green light's zone the stuck ego is pushed on.
        r.step(0.0, green());
        assert_eq!(r.rule(), Rule::Creep);
    }

    #[test]
    fn red_and_yellow_light_zones_brake_green_does_not() {
        let mut r = Run::new(ConstantPolicy::straight(6.0));
        let c = r.step(5.0, red());
        assert!(c.brake == 1.0 && c.throttle == 0.0 && c.steer == 0.0);
        let yellow = Some(LightZone {
            light_id: 3,
            color: LightColor::Yellow,
        });
        r.step(5.0, yellow);
        assert_eq!(r.rule(), Rule::Light(LightColor::Yellow));
        let c = r.step(5.0, green());
        assert_eq!(r.rule(), Rule::Drive);
        assert!(c.brake == 0.0 && c.throttle > 0.0);
    }

    #[test]
    fn slow_down_band_scales_the_throttle() {
        let full = {
            let mut r = Run::new(ConstantPolicy::straight(6.0));
            r.step(5.5, None).throttle
        };
        let mut r = Run::new(ConstantPolicy::straight(6.0));
        // A car 11 m ahead at 5.5 m/s: vehicle band, multiplier 0.75.
        r.snap = snap(vec![actor(5, "vehicle.audi.a2", 11.0, 0.0, 0.0, 2.0)]);
        let slowed = r.step(5.5, None).throttle;
        assert_eq!(r.rule(), Rule::SlowDown);
        assert!(
            full > 0.0 && (slowed - 0.75 * full).abs() < 1e-9,
            "{slowed} vs {full}"
        );
        // Below 3 m/s the band does not apply.
        let mut r = Run::new(ConstantPolicy::straight(6.0));
        r.snap = snap(vec![actor(5, "vehicle.audi.a2", 11.0, 0.0, 0.0, 2.0)]);
        r.step(2.0, None);
        assert_eq!(r.rule(), Rule::Drive);
        // Inside 7 m: emergency brake.
        let mut r = Run::new(ConstantPolicy::straight(6.0));
        r.snap = snap(vec![actor(5, "vehicle.audi.a2", 6.0, 0.0, 0.0, 2.0)]);
        let c = r.step(5.5, None);
        assert_eq!(r.rule(), Rule::Emergency(HazardClass::Vehicle));
        assert!(c.brake == 1.0 && c.throttle == 0.0);
    }

    #[test]
    fn policy_failure_brakes_and_is_kept() {
        let mut r = Run::new(ConstantPolicy(PolicyOutput {
            waypoints: [[f32::NAN, 0.0]; 4],
            speed: 0.0,
        }));
        let c = r.step(3.0, None);
        assert_eq!(r.rule(), Rule::PolicyError);
        assert!(c.brake == 1.0 && c.throttle == 0.0);
        assert!(r.agent.policy_error().unwrap().0.contains("non-finite"));
        r.agent.reset();
        assert!(r.agent.policy_error().is_none() && r.agent.debug_log().is_empty());
    }
}
