//! Diagnostic for the map engine: the map answers the route planner depends on, priboot-map
//! against CARLA. Reads the `<Town>_grp_replay.json` records written by
//! scripts/grp_replay_dump.py (every next(1.0), get_waypoint, left/right lane and lane-change
//! answer CARLA's map gave the GlobalRoutePlanner) from `PRIBOOT_GRP_REF_DIR`, asks priboot-map
//! the same questions and prints where the answers differ.
//!
//! PRIBOOT_GRP_REF_DIR=<dir> cargo run --release -p priboot-routes --example compare_map_answers

use priboot_map::{LaneType, Location, Map, Waypoint};
use serde_json::Value;

fn key(v: &Value) -> (u32, u32, i32, f64, [f64; 3]) {
    let a = v.as_array().unwrap();
    (
        a[0].as_u64().unwrap() as u32,
        a[1].as_u64().unwrap() as u32,
        a[2].as_i64().unwrap() as i32,
        a[3].as_f64().unwrap(),
        [
            a[4].as_f64().unwrap(),
            a[5].as_f64().unwrap(),
            a[6].as_f64().unwrap(),
        ],
    )
}
fn ours_key(w: &Waypoint) -> (u32, u32, i32, f64, [f64; 3]) {
    let l = w.transform.location;
    (w.road_id, w.section_id, w.lane_id, w.s, [l.x, l.y, l.z])
}
fn same(a: &(u32, u32, i32, f64, [f64; 3]), b: &(u32, u32, i32, f64, [f64; 3])) -> (bool, f64) {
    let d =
        ((a.4[0] - b.4[0]).powi(2) + (a.4[1] - b.4[1]).powi(2) + (a.4[2] - b.4[2]).powi(2)).sqrt();
    ((a.0, a.1, a.2) == (b.0, b.1, b.2), d)
}

fn main() {
    let Some(dir) = std::env::var_os("PRIBOOT_GRP_REF_DIR").map(std::path::PathBuf::from) else {
        eprintln!("set PRIBOOT_GRP_REF_DIR to the folder of <Town>_grp_replay.json files");
        std::process::exit(2);
    };
    let maps = std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps"
    ));
    for town in ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"] {
        let Ok(text) = std::fs::read_to_string(dir.join(format!("{town}_grp_replay.json"))) else {
            continue;
        };
        let map = Map::from_file(maps.join(format!("{town}.xodr"))).expect("map");
        let v: Value = serde_json::from_str(&text).expect("replay JSON");
        // next(1.0)
        let (mut n, mut id_diff, mut count_diff, mut far, mut maxd) = (0, 0, 0, 0, 0.0f64);
        let mut ex_id = None;
        let mut ex_count = None;
        for p in v["next"].as_array().unwrap() {
            let q = key(&p[0]);
            let Some(wq) = map.waypoint_xodr(q.0, q.2, q.3) else {
                continue;
            };
            let ours: Vec<_> = map.next(&wq, 1.0).iter().map(ours_key).collect();
            let carla: Vec<_> = p[1].as_array().unwrap().iter().map(key).collect();
            n += 1;
            if ours.len() != carla.len() {
                count_diff += 1;
                if ex_count.is_none() {
                    ex_count = Some((q, ours.clone(), carla.clone()));
                }
                continue;
            }
            for (a, b) in ours.iter().zip(&carla) {
                let (ids, d) = same(a, b);
                if !ids {
                    id_diff += 1;
                    if ex_id.is_none() {
                        ex_id = Some((q, *a, *b));
                    }
                }
                if d > 1e-3 {
                    far += 1;
                }
                maxd = maxd.max(d);
            }
        }
        println!("{town} next(1.0): {n} queries, result count differs {count_diff}, lane ids differ {id_diff}, position > 1 mm {far}, max position diff {maxd:.2e}");
        if let Some(e) = ex_id {
            println!(
                "   e.g. ids: query {:?}\n     ours {:?}\n     carla {:?}",
                e.0, e.1, e.2
            );
        }
        if let Some(e) = ex_count {
            println!(
                "   e.g. count: query {:?}\n     ours {:?}\n     carla {:?}",
                e.0, e.1, e.2
            );
        }
        // get_waypoint
        let (mut n, mut id_diff, mut maxd, mut ds) = (0, 0, 0.0f64, vec![]);
        let mut ex = None;
        for p in v["get_waypoint"].as_array().unwrap() {
            let l = &p[0];
            let loc = Location::new(
                l[0].as_f64().unwrap(),
                l[1].as_f64().unwrap(),
                l[2].as_f64().unwrap(),
            );
            let ours = map
                .get_waypoint(loc, true, LaneType::DRIVING)
                .map(|w| ours_key(&w));
            let carla = if p[1].is_null() {
                None
            } else {
                Some(key(&p[1]))
            };
            n += 1;
            match (ours, carla) {
                (Some(a), Some(b)) => {
                    let (ids, d) = same(&a, &b);
                    if !ids {
                        id_diff += 1;
                        if ex.is_none() {
                            ex = Some((loc, a, b));
                        }
                    } else {
                        maxd = maxd.max(d);
                        ds.push(d);
                    }
                }
                (a, b) => {
                    if a.is_some() != b.is_some() {
                        id_diff += 1;
                    }
                }
            }
        }
        ds.sort_by(f64::total_cmp);
        let p99 = ds.get(ds.len() * 99 / 100).copied().unwrap_or(0.0);
        println!("{town} get_waypoint: {n} queries, lane differs {id_diff}, same lane: max position diff {maxd:.3} m, p99 {p99:.3} m");
        if let Some(e) = ex {
            println!(
                "   e.g. query {:?}\n     ours {:?}\n     carla {:?}",
                e.0, e.1, e.2
            );
        }
        // left / right
        for side in ["left", "right"] {
            let (mut n, mut diff) = (0, 0);
            for p in v[side].as_array().unwrap() {
                let q = key(&p[0]);
                let Some(wq) = map.waypoint_xodr(q.0, q.2, q.3) else {
                    continue;
                };
                let o = if side == "left" {
                    map.left_lane(&wq)
                } else {
                    map.right_lane(&wq)
                };
                let a = o.map(|w| {
                    (
                        w.road_id,
                        w.section_id,
                        w.lane_id,
                        w.lane_type == LaneType::DRIVING,
                    )
                });
                let b = if p[1].is_null() {
                    None
                } else {
                    let k = key(&p[1]);
                    Some((k.0, k.1, k.2, p[1][11].as_bool().unwrap()))
                };
                n += 1;
                if a != b {
                    diff += 1;
                }
            }
            println!("{town} {side}_lane: {n} queries, {diff} differ");
        }
        // lane change bits of queried waypoints
        let (mut n, mut diff) = (0, 0);
        let mut ex = None;
        for p in v["next"].as_array().unwrap() {
            let q = key(&p[0]);
            let Some(wq) = map.waypoint_xodr(q.0, q.2, q.3) else {
                continue;
            };
            n += 1;
            let carla_bits = p[0][12].as_u64().unwrap() as u8;
            let ours =
                (wq.lane_change.allows_right() as u8) | ((wq.lane_change.allows_left() as u8) << 1);
            if ours != carla_bits {
                diff += 1;
                if ex.is_none() {
                    ex = Some((q, ours, carla_bits));
                }
            }
        }
        println!("{town} lane_change (marking-based, as the GRP reads it): {n} waypoints, {diff} differ {:?}", ex);
    }
}
