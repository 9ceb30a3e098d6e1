//! The lights of the flow scenarios at signalised junctions (scenario_runner's
//! `_green_light_delay` sequence): at the start each light of the junction is frozen in its
//! `initial` state (the ego's red, the flow's green), [`GREEN_LIGHT_DELAY_S`] later in its
//! `flow` state; at the end they all run again.

use crate::scenario::ScenarioCtx;
use crate::signals::TrafficLightState;

/// Seconds the ego's light stays red at the start (`_green_light_delay`).
pub const GREEN_LIGHT_DELAY_S: f64 = 5.0;

/// (light index, state) pairs.
pub type LightStates = [(usize, TrafficLightState)];

/// One tick of the sequence; `stage` counts its steps (0 before the start, 1 initial states
/// frozen, 2 flow states frozen).
pub fn step(ctx: &mut ScenarioCtx<'_>, stage: &mut u8, initial: &LightStates, flow: &LightStates) {
    if *stage == 0 {
        freeze(ctx, initial);
        *stage = 1;
    }
    if *stage == 1 && ctx.elapsed_s() >= GREEN_LIGHT_DELAY_S {
        freeze(ctx, flow);
        *stage = 2;
    }
}

/// At the end: the lights of `initial` (all the sequence froze) run again.
pub fn release(ctx: &mut ScenarioCtx<'_>, initial: &LightStates) {
    for &(i, _) in initial {
        ctx.world.signals_mut().unfreeze(i);
    }
}

fn freeze(ctx: &mut ScenarioCtx<'_>, states: &LightStates) {
    for &(i, s) in states {
        ctx.world.signals_mut().freeze(i, s);
    }
}
