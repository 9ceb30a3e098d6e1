//! What every scenario test binary needs: the shared data folder, real towns loaded once,
//! the Bench2Drive route file, an empty world and hand-made scenario configs.

#![allow(dead_code)]

use priboot_map::{Location, Waypoint};
use priboot_routes::{read_route_file, Param, ParamValue, RouteFile, ScenarioConfig, TriggerPoint};
use priboot_sim::{MapContext, WorldConfig};
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// A town's map context, loaded once per test binary.
pub fn town(name: &str) -> Arc<MapContext> {
    type Cell = Arc<OnceLock<Arc<MapContext>>>;
    static TOWNS: OnceLock<Mutex<HashMap<String, Cell>>> = OnceLock::new();
    let cell = Arc::clone(
        TOWNS
            .get_or_init(Default::default)
            .lock()
            .unwrap()
            .entry(name.to_string())
            .or_default(),
    );
    // Loaded outside the lock: tests on other towns need not wait for this one.
    Arc::clone(cell.get_or_init(|| {
        let map = priboot_map::Map::from_file(format!("{DATA}/maps/{name}.xodr"))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        Arc::new(MapContext::new(Arc::new(map)))
    }))
}

/// The Bench2Drive route file (bench2drive220.xml), read once.
pub fn bench2drive() -> &'static RouteFile {
    static FILE: OnceLock<RouteFile> = OnceLock::new();
    FILE.get_or_init(|| {
        read_route_file(Path::new(&format!("{DATA}/routes/bench2drive220.xml")))
            .expect("bench2drive220.xml")
    })
}

/// A Bench2Drive scenario instance: its route's town and keypoints, and the first scenario
/// of `scenario_type` on it.
pub fn b2d_instance(
    route_id: &str,
    scenario_type: &str,
) -> (String, Vec<Location>, ScenarioConfig) {
    let r = bench2drive().route(route_id).expect("route id");
    let cfg = r
        .scenarios
        .iter()
        .find(|s| s.scenario_type == scenario_type)
        .expect("scenario")
        .clone();
    (r.town.clone(), r.keypoints.clone(), cfg)
}

/// A world without background vehicles, walkers or props.
pub fn empty_world() -> WorldConfig {
    WorldConfig {
        vehicles: 0,
        walkers: 0,
        props: 0,
        ..WorldConfig::default()
    }
}

/// [`empty_world`] with the given seed.
pub fn seeded_empty_world(seed: u64) -> WorldConfig {
    WorldConfig {
        seed,
        ..empty_world()
    }
}

/// A scenario parameter as the route reader would give it (no XML attributes kept).
pub fn param(name: &str, value: ParamValue) -> Param {
    Param {
        name: name.into(),
        value,
        attributes: Vec::new(),
        line: 0,
    }
}

/// A scenario instance `<scenario_type>_1` triggered at `trigger`, heading `yaw_deg`.
pub fn config(
    scenario_type: &str,
    trigger: Location,
    yaw_deg: f64,
    params: Vec<Param>,
) -> ScenarioConfig {
    ScenarioConfig {
        name: format!("{scenario_type}_1"),
        scenario_type: scenario_type.into(),
        trigger: TriggerPoint {
            location: trigger,
            yaw_deg,
        },
        params,
        line: 0,
    }
}

/// As [`config`], triggered at waypoint `wp` in its lane's direction.
pub fn config_at(scenario_type: &str, wp: &Waypoint, params: Vec<Param>) -> ScenarioConfig {
    config(
        scenario_type,
        wp.location(),
        wp.transform.rotation.yaw,
        params,
    )
}

/// The transform on graph path `path` at `d` metres, turned by `yaw_offset_deg` (an ego or
/// actor spawn placed on a lane).
pub fn pose_on_path(
    ctx: &MapContext,
    path: u32,
    d: f64,
    yaw_offset_deg: f64,
) -> priboot_map::Transform {
    let (pt, yaw, _) = ctx.graph.path(path).pose_at(d, 0);
    priboot_map::Transform {
        location: Location::new(pt[0], pt[1], pt[2]),
        rotation: priboot_map::Rotation {
            pitch: 0.0,
            yaw: yaw + yaw_offset_deg,
            roll: 0.0,
        },
    }
}
