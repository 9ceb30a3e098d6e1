//! Benchmark: load the six town maps, build each planning graph, and plan all 35 Bench2Drive
//! routes in them, timing each stage (plain std timing, no harness).
//!
//! cargo bench -p priboot-routes --bench plan_bench2drive
//!
//! With PRIBOOT_DENSE_DUMP=<dir>, also writes route_<id>.csv per route (x,y,z,yaw,road,
//! section,lane,s,option) for a point-by-point comparison with scripts/grp_reference.py.

use priboot_map::Map;
use priboot_routes::{read_route_file, RoutePlanner};
use std::path::PathBuf;
use std::time::Instant;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/"
    ))
    .join(rel)
}

fn main() {
    let dump = std::env::var_os("PRIBOOT_DENSE_DUMP").map(PathBuf::from);
    let file = read_route_file(&data("routes/bench2drive220.xml")).expect("route file");
    let (mut t_load, mut t_graph, mut t_plan) = (0.0, 0.0, 0.0);
    let mut n = 0;
    let mut total_m = 0.0;
    println!(
        "{:<9} {:>8} {:>9} {:>9} {:>7}",
        "town", "load_ms", "graph_ms", "plan_ms", "routes"
    );
    for town in ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"] {
        let t0 = Instant::now();
        let map = Map::from_file(data("maps").join(format!("{town}.xodr"))).expect("map");
        let t1 = Instant::now();
        let planner = RoutePlanner::new(&map);
        let t2 = Instant::now();
        let mut k = 0;
        for r in file.routes.iter().filter(|r| r.town == town) {
            let d = planner.plan(&r.keypoints).expect("plan");
            total_m += d.leaderboard_route_length_m();
            k += 1;
            if let Some(dir) = &dump {
                std::fs::create_dir_all(dir).expect("dump dir");
                let mut s = String::from("x,y,z,yaw,road_id,section_id,lane_id,s,option\n");
                for p in &d.points {
                    let w = &p.waypoint;
                    let l = w.transform.location;
                    s.push_str(&format!(
                        "{:.6},{:.6},{:.6},{:.6},{},{},{},{:.6},{}\n",
                        l.x,
                        l.y,
                        l.z,
                        w.transform.rotation.yaw,
                        w.road_id,
                        w.section_id,
                        w.lane_id,
                        w.s,
                        p.option.name()
                    ));
                }
                std::fs::write(dir.join(format!("route_{}.csv", r.id)), s).expect("dump");
            }
        }
        let t3 = Instant::now();
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        println!(
            "{town:<9} {:>8.1} {:>9.1} {:>9.1} {k:>7}",
            ms(t0, t1),
            ms(t1, t2),
            ms(t2, t3)
        );
        t_load += ms(t0, t1);
        t_graph += ms(t1, t2);
        t_plan += ms(t2, t3);
        n += k;
    }
    println!(
        "{:<9} {t_load:>8.1} {t_graph:>9.1} {t_plan:>9.1} {n:>7}   ({total_m:.3} m of dense route)",
        "total"
    );
}
