//! Drives one route of a route file with the autopilot and prints its record.
use priboot_routes::{read_route_file, RoutePlanner};
use priboot_sim::{run_route, MapContext, RunConfig};
use std::sync::Arc;
fn main() {
    let mut a = std::env::args().skip(1);
    let file = a.next().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/routes/bench2drive220.xml"
        )
        .into()
    });
    let town = a.next().unwrap_or_else(|| "Town01".into());
    let nth: usize = a.next().map(|s| s.parse().unwrap()).unwrap_or(0);
    let rf = read_route_file(std::path::Path::new(&file)).expect("routes");
    let route = rf
        .routes
        .iter()
        .filter(|r| r.town == town)
        .nth(nth)
        .expect("route");
    let map = Arc::new(
        priboot_map::Map::from_file(format!(
            "{}/../../../shared/data/maps/{town}.xodr",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    );
    let dense = RoutePlanner::new(&*map)
        .plan(&route.keypoints)
        .expect("plan");
    let ctx = Arc::new(MapContext::new(map));
    let mut agent = priboot_agents::Autopilot::new();
    let mut cfg = RunConfig::default();
    if let Ok(v) = std::env::var("VEH") {
        cfg.world.vehicles = v.parse().unwrap();
        cfg.world.walkers = 0;
        cfg.world.props = 0;
    }
    if let Ok(v) = std::env::var("WALK") {
        cfg.world.walkers = v.parse().unwrap();
    }
    let t0 = std::time::Instant::now();
    let run = run_route(
        &ctx,
        &dense,
        &format!("RouteScenario_{}_rep0", route.id),
        0,
        &mut agent,
        &cfg,
    )
    .unwrap();
    println!(
        "route {} len {:.1} ticks {} end {:?} in {:?}",
        route.id,
        dense.leaderboard_route_length_m(),
        run.ticks,
        run.end,
        t0.elapsed()
    );
    println!("{}", serde_json::to_string_pretty(&run.record).unwrap());
}
