//! The Leaderboard 2.0 scenario library: the `<scenario>` instances of a route file acting in
//! the world, as scenario_runner's `leaderboard-2.0` scenarios do (facts §8.3).
//!
//! Lifecycle of one instance, driven by [`ScenarioManager`] (LB2.0's `RouteScenario`):
//! 1. kept only if its trigger point lies on the route (`is_scenario_at_route`, done by the
//!    caller) and its type is implemented ([`build`]); else reported as skipped, by name;
//! 2. **built** (`Scenario::setup`: actors spawned) once the ego is within
//!    [`INIT_THRESHOLD_M`] of the trigger point (`RouteScenario.INIT_THRESHOLD`) and at
//!    most [`INIT_ROUTE_MAX_M`] before it along the route (ours: for routes that revisit);
//! 3. **triggered** when the ego comes within [`TRIGGER_DISTANCE_M`] of the trigger point
//!    (`ScenarioTriggerer` with `DIST_THRESHOLD`), or passes it along the route (our
//!    tolerance: an ego that swerved around an obstacle would otherwise never trigger it);
//! 4. **running**: `Scenario::tick` every tick, before the world steps, until it reports
//!    [`Status::Done`]; blocking scenarios also run LB2.0's `ScenarioTimeout` (240 s), which
//!    ends them with a `ScenarioTimeoutFired` hook;
//! 5. **cleaned up**: `Scenario::cleanup` (default: the actors it owns are removed).
//!
//! Family modules (one per family, each with a `build` that claims its types):
//! [`obstacles`], [`cut_ins`], [`junctions`], [`crossings`], [`flows`].

pub mod crossings;
pub mod cut_ins;
pub mod flows;
pub mod junctions;
pub mod obstacles;
pub mod params;
pub mod support;

use crate::ego::Control;
use crate::world::World;
use priboot_criteria::ScenarioHook;
use priboot_routes::{RoutePoint, ScenarioConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Scenarios are built when the ego is this close (straight line) to their trigger point.
pub const INIT_THRESHOLD_M: f64 = 500.0;
/// ... and at most this far from it along the route ahead. LB2.0 tests the straight line only;
/// its routes do not come back to where they have been, but generated routes on small towns
/// do, and a scenario built for a later pass would stand in the ego's way on an earlier one.
pub const INIT_ROUTE_MAX_M: f64 = 1000.0;
/// A scenario triggers when the ego is this close to its trigger point (LB `DIST_THRESHOLD`).
pub const TRIGGER_DISTANCE_M: f64 = 2.0;
/// LB2.0's `ScenarioTimeout` for blocking scenarios, seconds.
pub const SCENARIO_TIMEOUT_S: f64 = 240.0;

/// What a scenario's tick reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Running,
    Done,
}

/// A scenario could not be set up on this map (e.g. no adjacent lane for the cut-in car):
/// LB2.0 prints "Skipping scenario … due to setup error" and goes on; so do we, and report it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("scenario {name} ({kind}): parameter <{param}>: {problem}")]
    BadParameter {
        name: String,
        kind: String,
        param: String,
        problem: String,
    },
    #[error("scenario {name} ({kind}): setup failed: {problem}")]
    Setup {
        name: String,
        kind: String,
        problem: String,
    },
}

impl ScenarioError {
    pub fn setup(cfg: &ScenarioConfig, problem: impl Into<String>) -> ScenarioError {
        ScenarioError::Setup {
            name: cfg.name.clone(),
            kind: cfg.scenario_type.clone(),
            problem: problem.into(),
        }
    }
    pub fn bad_parameter(
        cfg: &ScenarioConfig,
        param: &str,
        problem: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::BadParameter {
            name: cfg.name.clone(),
            kind: cfg.scenario_type.clone(),
            param: param.to_string(),
            problem: problem.into(),
        }
    }
}

/// What a scenario may touch during setup and each tick.
pub struct ScenarioCtx<'a> {
    pub world: &'a mut World,
    /// The full dense route.
    pub route: &'a [RoutePoint],
    /// The ego's current route head (index into `route`).
    pub route_index: usize,
    /// Route index nearest to the trigger point.
    pub trigger_index: usize,
    pub config: &'a ScenarioConfig,
    /// This scenario's id: owner id of its actors and the `scenario` of its hooks.
    pub id: u32,
    /// Game time now, seconds.
    pub time_s: f64,
    /// Game time the scenario triggered (equal to `time_s` during setup).
    pub triggered_s: f64,
    /// The ego's control about to be applied this tick (`ControlLoss` perturbs it).
    pub control: &'a mut Control,
    /// Messages for the criteria this tick (blackboard switches, EV pose, …).
    pub hooks: &'a mut Vec<ScenarioHook>,
    /// This scenario's own seeded random stream.
    pub rng: &'a mut ChaCha8Rng,
}

impl ScenarioCtx<'_> {
    /// Seconds since the trigger.
    pub fn elapsed_s(&self) -> f64 {
        self.time_s - self.triggered_s
    }

    /// Removes every actor this scenario spawned (scripted actors and scenario vehicles)
    /// and gives back background vehicles it took over.
    pub fn remove_owned(&mut self) {
        let id = self.id;
        let owned: Vec<u64> = self
            .world
            .scripted()
            .iter()
            .filter(|a| a.owner == id)
            .map(|a| a.id)
            .collect();
        for a in owned {
            self.world.remove_actor(a);
        }
        let vehicles: Vec<(u64, bool)> = self
            .world
            .vehicles()
            .iter()
            .filter_map(|v| {
                v.script
                    .as_ref()
                    .filter(|s| s.owner == id)
                    .map(|s| (v.id, s.taken_over))
            })
            .collect();
        for (v, taken_over) in vehicles {
            if taken_over {
                self.world.release_vehicle(v);
            } else {
                self.world.remove_actor(v);
            }
        }
    }
}

/// One scenario instance's behaviour.
pub trait Scenario: Send {
    /// Spawns the actors (LB2.0's `_initialize_actors`), when the ego gets within
    /// [`INIT_THRESHOLD_M`]. An error drops the scenario (reported, the route goes on).
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError>;
    /// One tick after the trigger, before the world steps.
    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status;
    /// One tick between setup and trigger (e.g. keep parked actors in place). Default: none.
    fn before_trigger(&mut self, _ctx: &mut ScenarioCtx<'_>) {}
    /// Whether LB2.0 runs a `ScenarioTimeout` (240 s) + `ScenarioTimeoutTest` for it, and
    /// pauses the agent-blocked test meanwhile.
    fn blocking(&self) -> bool;
    /// After the end (or the scenario timeout): default removes what it owns.
    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        ctx.remove_owned();
    }
    /// A short name of the current phase, for clips and debugging.
    fn phase(&self) -> &str {
        ""
    }
}

/// The implementation for this instance's type, `None` for a type no family implements.
/// A family's `build` returns `Some(Err)` for its type with invalid parameters.
pub fn build(cfg: &ScenarioConfig) -> Option<Result<Box<dyn Scenario>, ScenarioError>> {
    obstacles::build(cfg)
        .or_else(|| cut_ins::build(cfg))
        .or_else(|| junctions::build(cfg))
        .or_else(|| crossings::build(cfg))
        .or_else(|| flows::build(cfg))
}

/// Whether a type is implemented (without parameters, i.e. with the defaults).
pub fn is_implemented(scenario_type: &str) -> bool {
    let cfg = ScenarioConfig {
        name: format!("{scenario_type}_probe"),
        scenario_type: scenario_type.to_string(),
        trigger: priboot_routes::TriggerPoint {
            location: priboot_map::Location::new(0.0, 0.0, 0.0),
            yaw_deg: 0.0,
        },
        params: Vec::new(),
        line: 0,
    };
    build(&cfg).is_some()
}

/// How a scenario instance ended up, for reports and clips.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioOutcome {
    pub name: String,
    pub scenario_type: String,
    /// Game time of setup / trigger / end, when they happened.
    pub built_s: Option<f64>,
    pub triggered_s: Option<f64>,
    pub ended_s: Option<f64>,
    /// Its ScenarioTimeout expired.
    pub timed_out: bool,
    /// Set-up error (the scenario was dropped).
    pub error: Option<String>,
    /// Still running when the ego completed the route (the Leaderboard then stops every
    /// scenario): the ego got through it, its own end condition just lay past the route's end.
    pub route_completed: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Pending,
    Built,
    Running,
    Finished,
}

struct Entry {
    config: ScenarioConfig,
    trigger_index: usize,
    scenario: Box<dyn Scenario>,
    phase: Phase,
    rng: ChaCha8Rng,
    outcome: ScenarioOutcome,
}

/// Scenario instances of one route, ticked by the route runner.
pub struct ScenarioManager {
    entries: Vec<Entry>,
    hooks: Vec<ScenarioHook>,
    /// Route metres from the start to each route point.
    cum_m: Vec<f64>,
}

fn cumulative_m(route: &[RoutePoint]) -> Vec<f64> {
    let mut cum = Vec::with_capacity(route.len());
    let mut acc = 0.0;
    for (i, p) in route.iter().enumerate() {
        if i > 0 {
            acc += p.location().distance(&route[i - 1].location());
        }
        cum.push(acc);
    }
    cum
}

/// A route scenario that will not act, with why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SkippedScenario {
    pub name: String,
    pub scenario_type: String,
    pub reason: String,
}

impl ScenarioManager {
    /// Builds the implementations of `configs` (the route's scenarios already filtered to the
    /// route). Returns the manager and the instances that will not act.
    pub fn new(
        route: &[RoutePoint],
        configs: &[ScenarioConfig],
        seed: u64,
    ) -> (ScenarioManager, Vec<SkippedScenario>) {
        let mut entries = Vec::new();
        let mut skipped = Vec::new();
        for (k, cfg) in configs.iter().enumerate() {
            let scenario = match build(cfg) {
                None => {
                    skipped.push(SkippedScenario {
                        name: cfg.name.clone(),
                        scenario_type: cfg.scenario_type.clone(),
                        reason: "type not implemented".to_string(),
                    });
                    continue;
                }
                Some(Err(e)) => {
                    skipped.push(SkippedScenario {
                        name: cfg.name.clone(),
                        scenario_type: cfg.scenario_type.clone(),
                        reason: e.to_string(),
                    });
                    continue;
                }
                Some(Ok(s)) => s,
            };
            let trigger_index = support::nearest_route_index(route, &cfg.trigger.location);
            // One stream per instance, so adding a scenario does not shift the others.
            let rng = ChaCha8Rng::seed_from_u64(
                seed ^ 0x5CE4_A410_0000_0000 ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            entries.push(Entry {
                outcome: ScenarioOutcome {
                    name: cfg.name.clone(),
                    scenario_type: cfg.scenario_type.clone(),
                    built_s: None,
                    triggered_s: None,
                    ended_s: None,
                    timed_out: false,
                    error: None,
                    route_completed: false,
                },
                config: cfg.clone(),
                trigger_index,
                scenario,
                phase: Phase::Pending,
                rng,
            });
        }
        (
            ScenarioManager {
                entries,
                hooks: Vec::new(),
                cum_m: cumulative_m(route),
            },
            skipped,
        )
    }

    /// A manager with no scenarios.
    pub fn empty() -> ScenarioManager {
        ScenarioManager {
            entries: Vec::new(),
            hooks: Vec::new(),
            cum_m: Vec::new(),
        }
    }

    /// Advances every scenario by one tick, before the world steps. `control` is the agent's
    /// control for this tick (scenarios may perturb it). Returns the hooks for the criteria.
    pub fn tick(
        &mut self,
        world: &mut World,
        route: &[RoutePoint],
        route_index: usize,
        control: &mut Control,
    ) -> &[ScenarioHook] {
        self.hooks.clear();
        let time_s = world.time_s();
        let (ex, ey) = (world.ego().x, world.ego().y);
        for (k, e) in self.entries.iter_mut().enumerate() {
            if e.phase == Phase::Finished {
                continue;
            }
            let t = e.config.trigger.location;
            let dist = (t.x - ex).hypot(t.y - ey);
            if e.phase == Phase::Pending {
                let along = match (self.cum_m.get(e.trigger_index), self.cum_m.get(route_index)) {
                    (Some(t), Some(h)) => t - h,
                    _ => 0.0,
                };
                if dist >= INIT_THRESHOLD_M || along > INIT_ROUTE_MAX_M {
                    continue;
                }
            }
            let id = k as u32;
            let triggered_s = e.outcome.triggered_s.unwrap_or(time_s);
            let mut ctx = ScenarioCtx {
                world: &mut *world,
                route,
                route_index,
                trigger_index: e.trigger_index,
                config: &e.config,
                id,
                time_s,
                triggered_s,
                control: &mut *control,
                hooks: &mut self.hooks,
                rng: &mut e.rng,
            };
            if e.phase == Phase::Pending {
                match e.scenario.setup(&mut ctx) {
                    Ok(()) => {
                        e.phase = Phase::Built;
                        e.outcome.built_s = Some(time_s);
                    }
                    Err(err) => {
                        ctx.remove_owned();
                        e.phase = Phase::Finished;
                        e.outcome.error = Some(err.to_string());
                        continue;
                    }
                }
            }
            if e.phase == Phase::Built {
                let reached = dist < TRIGGER_DISTANCE_M || route_index > e.trigger_index;
                if !reached {
                    e.scenario.before_trigger(&mut ctx);
                    continue;
                }
                e.phase = Phase::Running;
                e.outcome.triggered_s = Some(time_s);
                ctx.triggered_s = time_s;
                if e.scenario.blocking() {
                    ctx.hooks.push(ScenarioHook::SwitchActorBlockedTest(false));
                    ctx.hooks
                        .push(ScenarioHook::ScenarioTimeoutTestStart { scenario: id });
                }
            }
            // Running.
            let blocking = e.scenario.blocking();
            let timed_out = blocking && ctx.elapsed_s() >= SCENARIO_TIMEOUT_S;
            let done = timed_out || e.scenario.tick(&mut ctx) == Status::Done;
            if done {
                if timed_out {
                    ctx.hooks
                        .push(ScenarioHook::ScenarioTimeoutFired { scenario: id });
                    e.outcome.timed_out = true;
                }
                if blocking {
                    ctx.hooks
                        .push(ScenarioHook::ScenarioTimeoutTestStop { scenario: id });
                    ctx.hooks.push(ScenarioHook::SwitchActorBlockedTest(true));
                }
                e.scenario.cleanup(&mut ctx);
                e.phase = Phase::Finished;
                e.outcome.ended_s = Some(time_s);
            }
        }
        &self.hooks
    }

    /// The ego completed the route: marks the scenarios still running (e.g. T_Junction's
    /// 200 m or ControlLoss's 110 m reaching past a short route's end).
    pub fn route_completed(&mut self) {
        for e in &mut self.entries {
            if e.phase == Phase::Running {
                e.outcome.route_completed = true;
            }
        }
    }

    /// Outcomes so far, in route-file order.
    pub fn outcomes(&self) -> Vec<ScenarioOutcome> {
        self.entries.iter().map(|e| e.outcome.clone()).collect()
    }

    /// (name, type, phase label) of every scenario currently running.
    pub fn running(&self) -> Vec<(String, String, String)> {
        self.entries
            .iter()
            .filter(|e| e.phase == Phase::Running)
            .map(|e| {
                (
                    e.config.name.clone(),
                    e.config.scenario_type.clone(),
                    e.scenario.phase().to_string(),
                )
            })
            .collect()
    }
}
