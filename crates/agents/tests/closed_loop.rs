//! End-to-end: route file → planner → world → agent → criteria → results JSON.

use priboot_agents::{Autopilot, StandStill};
use priboot_routes::{read_route_file, RouteFile, RoutePlanner};
use priboot_sim::{evaluate, run_route, Agent, EvalOptions, MapContext, RunConfig, WorldConfig};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn bench2drive() -> RouteFile {
    read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml"))).expect("route file")
}

fn town01() -> Arc<MapContext> {
    let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("map");
    Arc::new(MapContext::new(Arc::new(map)))
}

fn empty_world() -> RunConfig {
    RunConfig {
        world: WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
        ..RunConfig::default()
    }
}

fn drive(agent: &mut dyn Agent, cfg: &RunConfig) -> priboot_sim::RouteRun {
    let file = bench2drive();
    let route = file
        .routes
        .iter()
        .find(|r| r.town == "Town01")
        .expect("a Town01 route");
    let ctx = town01();
    let dense = RoutePlanner::new(&*ctx.map)
        .plan(&route.keypoints)
        .expect("plan");
    run_route(
        &ctx,
        &dense,
        &format!("RouteScenario_{}_rep0", route.id),
        0,
        agent,
        cfg,
    )
    .expect("run")
}

#[test]
fn route_follower_on_an_empty_town01_route_is_perfect() {
    let run = drive(&mut Autopilot::new(), &empty_world());
    assert_eq!(run.record.status, "Perfect", "{:#?}", run.record);
    assert_eq!(run.record.scores.score_route, 100.0);
    assert_eq!(run.record.scores.score_composed, 100.0);
    assert!(run.record.meta.route_length > 100.0);
}

#[test]
fn an_agent_that_stands_still_gets_blocked() {
    let run = drive(&mut StandStill, &empty_world());
    assert_eq!(
        run.record.status, "Failed - Agent got blocked",
        "{:#?}",
        run.record
    );
    assert_eq!(run.record.infractions.vehicle_blocked.len(), 1);
    assert!(run.record.scores.score_route < 5.0);
    // LB2.0 blocks after 180 s below 0.1 m/s.
    assert!(
        (run.record.meta.duration_game - 180.0).abs() < 1.0,
        "{}",
        run.record.meta.duration_game
    );
}

fn opts(out: PathBuf, jobs: usize, subset: &str) -> EvalOptions {
    EvalOptions {
        maps_dir: PathBuf::from(format!("{DATA}/maps")),
        jobs,
        repetitions: 1,
        subset: Some(priboot_sim::parse_subset(subset).unwrap()),
        skip_missing_maps: false,
        seed: 7,
        run: RunConfig {
            world: WorldConfig {
                vehicles: 15,
                walkers: 10,
                ..WorldConfig::default()
            },
            ..RunConfig::default()
        },
        output: out,
        resume: false,
        replay_dir: None,
        replay_gif: false,
        log_dir: None,
    }
}

/// The results JSON with every `duration_system` zeroed (the only non-deterministic field).
fn normalised(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    fn zero(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m.iter_mut() {
                    if k == "duration_system" {
                        *x = serde_json::json!(0.0);
                    } else {
                        zero(x);
                    }
                }
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(zero),
            _ => {}
        }
    }
    zero(&mut v);
    v
}

#[test]
fn same_seed_gives_the_same_results_for_any_job_count_and_score_reproduces_them() {
    let file = bench2drive();
    let ids: Vec<&str> = file
        .routes
        .iter()
        .filter(|r| r.town == "Town01")
        .map(|r| r.id.as_str())
        .take(2)
        .collect();
    let subset = ids.join(",");
    let dir = std::env::temp_dir().join(format!("priboot-sim-det-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let factory = || -> Box<dyn Agent> { Box::new(Autopilot::new()) };
    let a = dir.join("a.json");
    let b = dir.join("b.json");
    let out_a = evaluate(&file, &opts(a.clone(), 1, &subset), &factory, |_, _, _| {}).unwrap();
    evaluate(&file, &opts(b.clone(), 2, &subset), &factory, |_, _, _| {}).unwrap();
    assert_eq!(normalised(&a), normalised(&b));
    assert_eq!(out_a.results.checkpoint.records.len(), 2);
    assert_eq!(out_a.results.checkpoint.progress, Some([2, 2]));
    // Records are in the file's order whatever finished first.
    let rid: Vec<&str> = out_a
        .results
        .checkpoint
        .records
        .iter()
        .map(|r| r.route_id.as_str())
        .collect();
    assert_eq!(
        rid,
        ids.iter()
            .map(|i| format!("RouteScenario_{i}_rep0"))
            .collect::<Vec<_>>()
    );

    // `priboot score` (load + merge + rescore) reproduces the written global record.
    let loaded = priboot_scoring::load_results(&a).unwrap();
    let written = loaded.results.checkpoint.global_record.clone().unwrap();
    let eval = priboot_scoring::merge(vec![loaded], false).unwrap();
    let (_, g) = eval.score(priboot_scoring::ScoringRules::default());
    let again = g.global_record();
    assert_eq!(again.scores_mean, written.scores_mean);
    assert_eq!(again.infractions, written.infractions);
    assert_eq!(again.status, written.status);

    // Resume: a run over both routes keeps the recorded one and runs only the other.
    let c = dir.join("c.json");
    evaluate(&file, &opts(c.clone(), 1, ids[0]), &factory, |_, _, _| {}).unwrap();
    let mut o = opts(c.clone(), 1, &subset);
    o.resume = true;
    let mut ran = Vec::new();
    let out_c = evaluate(&file, &o, &factory, |d, _, _| ran.push(d.route_id.clone())).unwrap();
    assert_eq!(out_c.resumed, 1);
    assert_eq!(ran, vec![format!("RouteScenario_{}_rep0", ids[1])]);
    assert_eq!(normalised(&c), normalised(&a));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scenarios_are_reported_as_skipped_by_name() {
    let file = bench2drive();
    let route = file
        .routes
        .iter()
        .find(|r| r.town == "Town01" && !r.scenarios.is_empty())
        .unwrap();
    let dir = std::env::temp_dir().join(format!("priboot-sim-skip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut o = opts(dir.join("s.json"), 1, &route.id);
    o.run.world = empty_world().world;
    let factory = || -> Box<dyn Agent> { Box::new(Autopilot::new()) };
    let out = evaluate(&file, &o, &factory, |_, _, _| {}).unwrap();
    let names: Vec<&str> = out
        .skipped_scenarios
        .iter()
        .map(|(_, sk)| sk.name.as_str())
        .collect();
    // Every instance whose type is not implemented is reported, by name.
    for s in &route.scenarios {
        if !priboot_sim::scenario::is_implemented(&s.scenario_type) {
            assert!(names.contains(&s.name.as_str()), "{} not reported", s.name);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn evaluation_with_a_log_dir_writes_one_readable_driving_log_per_route() {
    let file = bench2drive();
    let route = file.routes.iter().find(|r| r.town == "Town01").unwrap();
    let dir = std::env::temp_dir().join(format!("priboot-sim-logs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut o = opts(dir.join("r.json"), 1, &route.id);
    o.run.world = empty_world().world;
    o.log_dir = Some(dir.clone());
    let factory = || -> Box<dyn Agent> { Box::new(Autopilot::new()) };
    let out = evaluate(&file, &o, &factory, |_, _, _| {}).unwrap();
    assert_eq!(out.logs.len(), 1);
    let written = out.logs[0].as_ref().expect("log written").clone();
    let record = &out.results.checkpoint.records[0];
    let mut reader = priboot_drivelog::DriveLogReader::open(&written.path).expect("readable");
    assert_eq!(reader.header().route_id, route.id);
    assert_eq!(reader.header().agent, "autopilot");
    let mut frames = 0u64;
    let mut events = 0u64;
    let mut last_time = -1.0;
    while let Some(f) = reader.next_frame().expect("frame") {
        // Frames are the observations, one per tick, in order.
        assert!(f.snapshot.time_s > last_time);
        last_time = f.snapshot.time_s;
        assert!(!f.snapshot.route.is_empty());
        events += f
            .events
            .iter()
            .filter(|e| !e.kind.starts_with("scenario_"))
            .count() as u64;
        frames += 1;
    }
    assert_eq!(frames, written.frames);
    // One tick per 0.05 s of game time.
    assert_eq!(frames, (record.meta.duration_game / 0.05).round() as u64);
    assert_eq!(events, record.num_infractions);
    let _ = std::fs::remove_dir_all(&dir);
}
