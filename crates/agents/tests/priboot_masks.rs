//! The "w/ masks" wiring without torch: a policy that reads the BEV masks makes the PRIBOOT
//! agent ask for `BevView::NetworkMasks`, and the runner's observation then carries the
//! 14×224×224 mask tensor (and no RGB view), drawn at the ego each tick.

use priboot_agents::priboot::{
    BevInput, PolicyError, PolicyInput, PolicyOutput, PribootAgent, TargetPointPolicy,
    WaypointPolicy,
};
use priboot_bev::{Layer, LAYER_COUNT, NET};
use priboot_sim::{run_route, Agent, BevView};

mod common;

/// Drives like `TargetPointPolicy` and records what each tick's input held.
struct MaskProbe {
    drive: TargetPointPolicy,
    /// Per tick: (RGB given, mask values, road-layer coverage sum, coverage in [0, 1]).
    seen: Vec<(bool, usize, f64, bool)>,
}

impl WaypointPolicy for MaskProbe {
    fn input(&self) -> PolicyInput {
        PolicyInput::Masks
    }
    fn predict(&mut self, bev: &BevInput<'_>, m: &[f32; 11]) -> Result<PolicyOutput, PolicyError> {
        let masks = bev.masks.unwrap_or(&[]);
        let n = NET * NET;
        let road = Layer::Road.index();
        let road_sum = masks
            .get(road * n..(road + 1) * n)
            .map_or(0.0, |p| p.iter().map(|&v| v as f64).sum());
        let in_range = masks.iter().all(|v| (0.0..=1.0).contains(v));
        self.seen
            .push((bev.rgb.is_some(), masks.len(), road_sum, in_range));
        self.drive.predict(bev, m)
    }
}

#[test]
fn the_observation_carries_masks_when_the_policy_reads_them() {
    let (ctx, dense) = common::town01_route();
    let cfg = common::empty_world(40);
    // The RGB agent gets the RGB view, as before.
    let rgb_agent = PribootAgent::new(TargetPointPolicy { speed_mps: 4.0 });
    assert_eq!(rgb_agent.bev_view(), BevView::NetworkRgb);

    let mut agent = PribootAgent::new(MaskProbe {
        drive: TargetPointPolicy { speed_mps: 4.0 },
        seen: Vec::new(),
    });
    assert!(agent.wants_bev());
    assert_eq!(agent.bev_view(), BevView::NetworkMasks);
    let run = run_route(&ctx, &dense, "RouteScenario_0_rep0", 0, &mut agent, &cfg).expect("run");
    assert!(agent.policy_error().is_none(), "{:?}", agent.policy_error());
    let seen = &agent.policy().seen;
    assert_eq!(seen.len() as u64, run.ticks);
    for &(rgb, len, road, in_range) in seen {
        assert!(!rgb, "the masks view comes without the RGB view");
        assert_eq!(len, LAYER_COUNT * NET * NET);
        // The ego starts on a road: a good part of the 224×224 view is road.
        assert!(road > 0.05 * (NET * NET) as f64, "road coverage {road}");
        assert!(in_range);
    }
    // And it drove on them.
    assert!(agent.debug_log().last().unwrap().speed_mps > 1.0);
}
