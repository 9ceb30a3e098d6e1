//! Debug helper: `cargo run --example probe -- MAP.xodr road lane s` prints a waypoint;
//! `... MAP.xodr x y z` (floats with a dot) prints get_waypoint answers.
use priboot_map::{LaneType, Location, Map};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let map = Map::from_file(&a[0]).unwrap();
    if a[1] == "succ" {
        let w = map
            .waypoint_xodr(a[2].parse().unwrap(), a[3].parse().unwrap(), 0.5)
            .unwrap();
        for s in map.successors(&w) {
            println!("succ {} {} {}", s.road_id, s.section_id, s.lane_id);
        }
        return;
    }
    if a[1] == "chord" {
        let (road, lane, off): (u32, i32, f64) = (
            a[2].parse().unwrap(),
            a[3].parse().unwrap(),
            a[4].parse().unwrap(),
        );
        let mut s = 0.0;
        let mut out = String::new();
        while let Some(w) = map.waypoint_xodr(road, lane, s) {
            let t = w.transform;
            let yaw = t.rotation.yaw.to_radians();
            let q = Location::new(
                t.location.x - off * yaw.sin(),
                t.location.y + off * yaw.cos(),
                t.location.z,
            );
            if let Some(g) = map.get_waypoint(q, true, LaneType::DRIVING) {
                if g.road_id == road && g.lane_id == lane {
                    out += &format!("{:.2}:{:.4} ", w.s, g.s);
                }
            }
            s += 0.05;
        }
        println!("{out}");
        let w = map.waypoint_xodr(road, lane, 0.5).unwrap();
        println!("chords {:?}", map.index_chords(w.lane_index));
        return;
    }
    if a[1].contains('.') {
        let q = Location::new(
            a[1].parse().unwrap(),
            a[2].parse().unwrap(),
            a[3].parse().unwrap(),
        );
        for (n, lt) in [
            ("drv", LaneType::DRIVING),
            ("side", LaneType::SIDEWALK),
            ("park", LaneType::PARKING),
        ] {
            let w = map.get_waypoint(q, true, lt);
            println!(
                "{n}: {:?}",
                w.map(|w| (
                    w.road_id,
                    w.lane_id,
                    w.s,
                    w.transform.location,
                    q.distance(&w.transform.location)
                ))
            );
        }
    } else {
        let w = map.waypoint_xodr(
            a[1].parse().unwrap(),
            a[2].parse().unwrap(),
            a[3].parse().unwrap(),
        );
        println!("{w:?}");
    }
}
