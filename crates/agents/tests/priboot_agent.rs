//! The PRIBOOT agent in closed loop with a torch-free stand-in policy (waypoints towards the
//! target point): the observation wiring (BEV, measurement vector, light zone) and the
//! per-tick debug record.

use priboot_agents::priboot::{PribootAgent, Rule, TargetPointPolicy};
use priboot_sim::{run_route, Agent};

mod common;

#[test]
fn drives_a_town01_route_start_and_records_every_tick() {
    let (ctx, dense) = common::town01_route();
    let cfg = common::empty_world(160);
    let mut agent = PribootAgent::new(TargetPointPolicy { speed_mps: 4.0 });
    assert!(agent.wants_bev());
    let run = run_route(&ctx, &dense, "RouteScenario_0_rep0", 0, &mut agent, &cfg).expect("run");
    let log = agent.debug_log();
    assert_eq!(log.len() as u64, run.ticks);
    assert!(agent.policy_error().is_none(), "{:?}", agent.policy_error());
    // The vector the policy saw: the route's target point about 30 m ahead, LANEFOLLOW-ish
    // one-hot, normalised speed.
    let last = log.last().unwrap();
    let tp = (last.measurements[3], last.measurements[4]);
    assert!(tp.0.hypot(tp.1) > 20.0, "target point {tp:?}");
    assert_eq!(last.measurements[5..].iter().sum::<f32>(), 1.0);
    assert!((last.measurements[0] as f64 * 120.0 / 3.6 - last.speed_mps).abs() < 1e-4);
    // It starts from rest and gets going under the controller.
    assert!(log.iter().any(|r| r.rule == Rule::Drive));
    assert!(last.speed_mps > 2.0, "speed {}", last.speed_mps);
    assert!(
        run.record.scores.score_route > 0.0,
        "{:?}",
        run.record.scores
    );
    // A fresh route starts a fresh log.
    agent.setup(&dense.points);
    assert!(agent.debug_log().is_empty());
}
