//! `waypoint.previous(2.0)` against libcarla's own answers: for every waypoint of
//! `generate_waypoints(2.0)` (which matches CARLA's one-to-one, in order), the same set of
//! predecessors — including the junction connector lanes that lead into a road, which a
//! road's own `<predecessor>` record does not name.
//!
//! The answers come from `crates/map/scripts/carla_previous.py` (PyPI `carla` wheel, no
//! server); `.ci/run` writes them as `<Town>_previous_2m.csv` into `PRIBOOT_CARLA_REF_DIR`.

use priboot_map::Map;
use std::collections::BTreeMap;
use std::path::PathBuf;

const TOWNS: [&str; 6] = ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"];

type Key = (u32, i32, i64);

fn reference(path: &PathBuf) -> BTreeMap<usize, Vec<Key>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out: BTreeMap<usize, Vec<Key>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let s: f64 = f[4].parse().unwrap();
        out.entry(f[0].parse().unwrap()).or_default().push((
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
            (s * 100.0).round() as i64,
        ));
    }
    out
}

#[test]
fn previous_matches_carla_on_every_town_with_a_reference() {
    let Some(dir) = std::env::var_os("PRIBOOT_CARLA_REF_DIR").map(PathBuf::from) else {
        eprintln!("PRIBOOT_CARLA_REF_DIR not set: nothing to compare (.ci/run sets it)");
        return;
    };
    let mut towns = 0;
    for town in TOWNS {
        let path = dir.join(format!("{town}_previous_2m.csv"));
        if !path.exists() {
            continue;
        }
        towns += 1;
        let map = Map::from_file(format!(
            "{}/../../../shared/data/maps/{town}.xodr",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let want = reference(&path);
        let wps = map.generate_waypoints(2.0);
        let (mut same, mut total) = (0usize, 0usize);
        let mut first_bad = None;
        for (i, w) in wps.iter().enumerate() {
            let mut ours: Vec<Key> = map
                .previous(w, 2.0)
                .iter()
                .map(|p| (p.road_id, p.lane_id, (p.s * 100.0).round() as i64))
                .collect();
            let mut theirs = want.get(&i).cloned().unwrap_or_default();
            ours.sort();
            theirs.sort();
            // s within 1 cm (rounding of the two sides may straddle a boundary).
            let close = ours.len() == theirs.len()
                && ours
                    .iter()
                    .zip(&theirs)
                    .all(|(a, b)| a.0 == b.0 && a.1 == b.1 && (a.2 - b.2).abs() <= 1);
            total += 1;
            if close {
                same += 1;
            } else if first_bad.is_none() {
                first_bad = Some((i, w.road_id, w.lane_id, w.s, ours, theirs));
            }
        }
        eprintln!("{town}: previous(2) identical on {same} of {total} waypoints");
        assert_eq!(
            same, total,
            "{town}: first difference (index, road, lane, s, ours, CARLA's): {first_bad:?}"
        );
    }
    assert!(towns > 0, "no <Town>_previous_2m.csv in {}", dir.display());
}
