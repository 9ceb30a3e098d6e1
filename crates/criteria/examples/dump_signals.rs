//! Prints a town's traffic-light / stop-sign actors and the red-light stop waypoints the
//! criteria derive for them, one JSON object per line, for `scripts/stop_waypoints_reference.py`
//! (which replays scenario_runner's algorithm on CARLA's own map).
//!
//! `cargo run -p priboot-criteria --example dump_signals -- ../shared/data/maps/Town01.xodr`

use priboot_criteria::criteria::red_light::prepare_light;
use priboot_criteria::{signals_from_map, MapNetwork};
use priboot_map::Map;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: dump_signals <Town.xodr>");
        std::process::exit(2);
    };
    let map = match Map::from_file(&path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let net = MapNetwork::new(&map);
    let s = signals_from_map(&map);
    for (kind, list) in [("light", &s.traffic_lights), ("stop", &s.stop_signs)] {
        for a in list.iter() {
            let t = &a.transform;
            let mut wps = String::new();
            if kind == "light" {
                let p = prepare_light(a, &net);
                let v: Vec<String> = p
                    .stop_waypoints
                    .iter()
                    .map(|w| format!("[{}, {}, {:.4}]", w.road_id, w.lane_id, w.s))
                    .collect();
                wps = v.join(", ");
            }
            println!(
                "{{\"kind\": \"{kind}\", \"id\": {}, \"loc\": [{}, {}, {}], \"yaw\": {}, \"trigger\": [{}, {}, {}], \"extent\": [{}, {}, {}], \"stop_waypoints\": [{wps}]}}",
                a.id,
                t.location.x,
                t.location.y,
                t.location.z,
                t.rotation.yaw,
                a.trigger.location.x,
                a.trigger.location.y,
                a.trigger.location.z,
                a.trigger.extent.x,
                a.trigger.extent.y,
                a.trigger.extent.z
            );
        }
    }
}
