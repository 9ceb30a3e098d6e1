//! Scenarios that only set the junction's traffic lights, or only wait for the ego to pass:
//! `PriorityAtJunction` (scenario_runner's `green_traffic_light.py`), the Bench2Drive
//! additions `VanillaSignalizedTurnEncounterGreenLight`/`RedLight`,
//! `VanillaNonSignalizedTurn(EncounterStopsign)` and `T_Junction`.
//!
//! Bench2Drive's versions (its scenario_runner fork, `srunner/scenarios/`):
//! - `VanillaSignalizedTurnEncounterGreenLight`: ego light green, the junction's others red
//!   for 5 s; then all red for 5 s; then the freeze ends and so does the scenario (it also
//!   ends once the ego is 10 m past the junction);
//! - `VanillaSignalizedTurnEncounterRedLight`: all red for 5 s; then the ego's light green,
//!   the others red, until the ego is 10 m past the junction;
//! - `VanillaNonSignalizedTurn(EncounterStopsign)`: no actors, no lights: they end 10 m past
//!   the junction (the map's own stop sign does the rest);
//! - `T_Junction`: no actors; ends after the ego drove 200 m; it runs a ScenarioTimeout, so
//!   it is blocking.
//!
//! Frozen lights go back to their junction's cycle at cleanup (as `TrafficLightFreezer`
//! restores them when it terminates).

use super::geometry::{ego_light, index_after, route_junction, RouteJunction};
use crate::scenario::support::route_progress_since_trigger;
use crate::scenario::{Scenario, ScenarioCtx, ScenarioError, Status};
use crate::signals::TrafficLightState;
use priboot_routes::ScenarioConfig;

/// Seconds of each Bench2Drive light phase (`_green_light_delay`).
const VANILLA_PHASE_S: f64 = 5.0;
/// Bench2Drive's `_end_distance` past the junction, m.
const VANILLA_END_M: f64 = 10.0;
/// T_Junction's `DriveDistance`, m.
const T_JUNCTION_DRIVE_M: f64 = 200.0;

/// Which behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    PriorityAtJunction,
    VanillaGreen,
    VanillaRed,
    /// VanillaNonSignalizedTurn and …EncounterStopsign.
    VanillaUnsignalized,
    TJunction,
}

pub struct JunctionLights {
    kind: LightKind,
    junction: Option<RouteJunction>,
    /// Light indices of the junction and which one is the ego's.
    lights: Vec<usize>,
    ego: Option<usize>,
    frozen: bool,
    end_index: usize,
    label: &'static str,
}

impl JunctionLights {
    pub fn new(kind: LightKind) -> JunctionLights {
        JunctionLights {
            kind,
            junction: None,
            lights: Vec::new(),
            ego: None,
            frozen: false,
            end_index: 0,
            label: "waiting",
        }
    }

    /// Freezes the ego's light in `ego` and every other light of the junction in `others`.
    fn freeze(
        &mut self,
        ctx: &mut ScenarioCtx<'_>,
        ego: TrafficLightState,
        others: TrafficLightState,
    ) {
        let signals = ctx.world.signals_mut();
        for &li in &self.lights {
            signals.freeze(li, if Some(li) == self.ego { ego } else { others });
        }
        self.frozen = true;
    }

    fn release(&mut self, ctx: &mut ScenarioCtx<'_>) {
        if self.frozen {
            let signals = ctx.world.signals_mut();
            for &li in &self.lights {
                signals.unfreeze(li);
            }
            self.frozen = false;
        }
    }
}

impl Scenario for JunctionLights {
    fn setup(&mut self, ctx: &mut ScenarioCtx<'_>) -> Result<(), ScenarioError> {
        if self.kind == LightKind::TJunction {
            return Ok(());
        }
        let j = route_junction(ctx.route, ctx.trigger_index)
            .ok_or_else(|| ScenarioError::setup(ctx.config, "no junction on the route ahead"))?;
        self.junction = Some(j);
        self.end_index = index_after(ctx.route, j.exit, VANILLA_END_M);
        let signals = ctx.world.signals();
        self.lights = signals.lights_of_junction(j.junction_id);
        self.ego = ego_light(signals, ctx.world.graph(), ctx.route, &j);
        // scenario_runner raises here too ("No traffic lights found, nothing to do here").
        let signalized = matches!(
            self.kind,
            LightKind::PriorityAtJunction | LightKind::VanillaGreen | LightKind::VanillaRed
        );
        if signalized && self.lights.is_empty() {
            return Err(ScenarioError::setup(
                ctx.config,
                "the junction has no traffic lights",
            ));
        }
        Ok(())
    }

    fn tick(&mut self, ctx: &mut ScenarioCtx<'_>) -> Status {
        use TrafficLightState::{Green, Red};
        let t = ctx.elapsed_s();
        match self.kind {
            LightKind::TJunction => {
                self.label = "driving";
                if route_progress_since_trigger(ctx) >= T_JUNCTION_DRIVE_M {
                    return Status::Done;
                }
                Status::Running
            }
            LightKind::PriorityAtJunction => {
                if !self.frozen {
                    self.freeze(ctx, Green, Red);
                    self.label = "ego green";
                }
                let exit = self.junction.map_or(0, |j| j.exit);
                if ctx.route_index >= exit {
                    Status::Done
                } else {
                    Status::Running
                }
            }
            LightKind::VanillaGreen => {
                if t >= 2.0 * VANILLA_PHASE_S {
                    return Status::Done;
                }
                if t < VANILLA_PHASE_S {
                    self.freeze(ctx, Green, Red);
                    self.label = "ego green";
                } else {
                    self.freeze(ctx, Red, Red);
                    self.label = "all red";
                }
                self.past_end(ctx)
            }
            LightKind::VanillaRed => {
                if t < VANILLA_PHASE_S {
                    self.freeze(ctx, Red, Red);
                    self.label = "all red";
                } else {
                    self.freeze(ctx, Green, Red);
                    self.label = "ego green";
                }
                self.past_end(ctx)
            }
            LightKind::VanillaUnsignalized => {
                self.label = "driving";
                self.past_end(ctx)
            }
        }
    }

    fn blocking(&self) -> bool {
        self.kind == LightKind::TJunction
    }

    fn cleanup(&mut self, ctx: &mut ScenarioCtx<'_>) {
        self.release(ctx);
        ctx.remove_owned();
    }

    fn phase(&self) -> &str {
        self.label
    }
}

impl JunctionLights {
    fn past_end(&self, ctx: &ScenarioCtx<'_>) -> Status {
        if ctx.route_index >= self.end_index {
            Status::Done
        } else {
            Status::Running
        }
    }
}

/// The light scenarios' constructor by type name.
pub fn build(cfg: &ScenarioConfig) -> Option<JunctionLights> {
    let kind = match cfg.scenario_type.as_str() {
        "PriorityAtJunction" => LightKind::PriorityAtJunction,
        "VanillaSignalizedTurnEncounterGreenLight" => LightKind::VanillaGreen,
        "VanillaSignalizedTurnEncounterRedLight" => LightKind::VanillaRed,
        "VanillaNonSignalizedTurn" | "VanillaNonSignalizedTurnEncounterStopsign" => {
            LightKind::VanillaUnsignalized
        }
        "T_Junction" => LightKind::TJunction,
        _ => return None,
    };
    Some(JunctionLights::new(kind))
}
