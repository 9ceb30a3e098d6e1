//! Long random routes (3-5 keypoints, up to 400 m apart, through junctions and lane changes)
//! against the same routes planned on CARLA's own map code by scripts/grp_random_routes.py.
//! A diagnostic, not a test: priboot-map's answers still differ from CARLA's at some lane ends,
//! so these routes are not expected to match yet (see the planner docs). Usage:
//! `scripts/grp_random_routes.py <Town.xodr> DIR 20 7` for each town, then
//! `PRIBOOT_GRP_REF_DIR=DIR cargo run --release -p priboot-routes --example grp_reference_routes`
//! (set `PRIBOOT_GRP_DUMP=DIR2` to also write our dense routes as CSV).

use priboot_map::{Location, Map};
use priboot_routes::RoutePlanner;
use std::path::PathBuf;

struct RefRoute {
    keypoints: Vec<Location>,
    /// (location, option name)
    points: Vec<(Location, String)>,
}

fn read(path: &std::path::Path) -> Vec<RefRoute> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out: Vec<RefRoute> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let idx: usize = f[0].parse().unwrap();
        if out.len() <= idx {
            out.push(RefRoute {
                keypoints: vec![],
                points: vec![],
            });
        }
        let loc = Location::new(
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
        );
        match f[1] {
            "kp" => out[idx].keypoints.push(loc),
            _ => out[idx].points.push((loc, f[9].to_string())),
        }
    }
    out
}

fn main() {
    let Some(dir) = std::env::var_os("PRIBOOT_GRP_REF_DIR").map(PathBuf::from) else {
        eprintln!(
            "PRIBOOT_GRP_REF_DIR not set: nothing to compare (see scripts/grp_random_routes.py)"
        );
        return;
    };
    let mut problems = Vec::new();
    let mut compared = 0;
    for town in ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"] {
        let file = dir.join(format!("{town}_grp_routes.csv"));
        if !file.exists() {
            continue;
        }
        let map = Map::from_file(
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/data/maps"
            ))
            .join(format!("{town}.xodr")),
        )
        .unwrap();
        let planner = RoutePlanner::new(&map);
        for (i, r) in read(&file).iter().enumerate() {
            compared += 1;
            let ours = match planner.plan(&r.keypoints) {
                Ok(d) => d,
                Err(e) => {
                    problems.push(format!("{town} route {i}: {e}"));
                    continue;
                }
            };
            if let Some(d) = std::env::var_os("PRIBOOT_GRP_DUMP") {
                let mut t = String::new();
                for p in &ours.points {
                    let w = &p.waypoint;
                    let l = w.transform.location;
                    t.push_str(&format!(
                        "{:.6},{:.6},{:.6},{},{},{},{:.6},{}\n",
                        l.x,
                        l.y,
                        l.z,
                        w.road_id,
                        w.section_id,
                        w.lane_id,
                        w.s,
                        p.option.name()
                    ));
                }
                std::fs::create_dir_all(&d).unwrap();
                std::fs::write(PathBuf::from(d).join(format!("{town}_{i}.csv")), t).unwrap();
            }
            let n = ours.points.len().min(r.points.len());
            let first_bad = (0..n).find(|&k| {
                ours.points[k].location().distance(&r.points[k].0) > 0.01
                    || ours.points[k].option.name() != r.points[k].1
            });
            if ours.points.len() != r.points.len() || first_bad.is_some() {
                let k = first_bad.unwrap_or(n);
                problems.push(format!(
                    "{town} route {i}: {} points vs CARLA {}, first difference at {k}: ours {:?} carla {:?}",
                    ours.points.len(),
                    r.points.len(),
                    ours.points.get(k).map(|p| (p.location(), p.option.name())),
                    r.points.get(k)
                ));
            }
        }
    }
    for p in &problems {
        println!("{p}");
    }
    println!("{compared} routes compared, {} differ", problems.len());
}
