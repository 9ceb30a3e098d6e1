//! Set-up shared by the PRIBOOT agent's closed-loop tests: the first Bench2Drive route on
//! Town01, planned densely, and a run configuration with the world emptied of traffic.

use priboot_routes::{read_route_file, DenseRoute, RoutePlanner};
use priboot_sim::{MapContext, RunConfig, WorldConfig};
use std::path::Path;
use std::sync::Arc;

pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// Town01's map context and the dense route of the first Bench2Drive route there.
pub fn town01_route() -> (Arc<MapContext>, DenseRoute) {
    let file = read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml")))
        .expect("route file");
    let route = file
        .routes
        .iter()
        .find(|r| r.town == "Town01")
        .expect("a Town01 route");
    let map = priboot_map::Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("map");
    let ctx = Arc::new(MapContext::new(Arc::new(map)));
    let dense = RoutePlanner::new(&*ctx.map)
        .plan(&route.keypoints)
        .expect("plan");
    (ctx, dense)
}

/// No vehicles, walkers or props; stop after `max_ticks` (the BEV is drawn every tick, and the
/// tests run in debug builds).
pub fn empty_world(max_ticks: u64) -> RunConfig {
    RunConfig {
        world: WorldConfig {
            vehicles: 0,
            walkers: 0,
            props: 0,
            ..WorldConfig::default()
        },
        max_ticks,
        ..RunConfig::default()
    }
}
