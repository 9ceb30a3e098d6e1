//! Generated routes are drivable: their dense route follows the sampled drive, so it holds no
//! lane change at all (the drive never changes lane), let alone a chain of them.
//!
//! Town06 is where the planner most often left the drive: its multi-lane roads have a left
//! turn from several lanes, and CARLA's planner (zero-cost lane changes) reaches the keypoint
//! after the junction through the shortest connector plus lane changes on both sides of it.

use priboot_map::Map;
use priboot_routes::{generate_routes, DenseRoute, RoadOption, RouteGenSpec, RoutePlanner};

/// Lane-change points of a dense route: (distance along the route in metres, point index).
fn lane_changes(dense: &DenseRoute) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    let mut along = 0.0;
    for (i, pair) in dense.points.windows(2).enumerate() {
        along += pair[0].location().distance(&pair[1].location());
        let change = matches!(
            pair[1].option,
            RoadOption::ChangeLaneLeft | RoadOption::ChangeLaneRight
        );
        if change && pair[0].waypoint.lane_id != pair[1].waypoint.lane_id {
            out.push((along, i + 1));
        }
    }
    out
}

#[test]
fn town06_routes_have_no_lane_changes() {
    let map = Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town06.xodr"
    ))
    .unwrap();
    // The dataset's settings (scripts/collect_dataset.sh: seed 7, ids from 18), shorter routes
    // to stay fast in a debug build; the old generator planned lane changes in these too.
    let spec = RouteGenSpec {
        count: 6,
        length_m: 1500.0,
        seed: 7,
        first_id: 18,
        ..Default::default()
    };
    let file = generate_routes(&map, &spec).unwrap();
    let planner = RoutePlanner::new(&map);
    let mut found = Vec::new();
    for r in &file.routes {
        let dense = planner.plan(&r.keypoints).unwrap();
        let changes = lane_changes(&dense);
        let chained = changes
            .windows(2)
            .filter(|w| w[1].0 - w[0].0 < 30.0)
            .count();
        if !changes.is_empty() {
            found.push(format!(
                "route {}: {} lane changes ({} within 30 m of the previous), first at point {}",
                r.id,
                changes.len(),
                chained,
                changes[0].1
            ));
        }
    }
    assert!(found.is_empty(), "{}", found.join("; "));
}
