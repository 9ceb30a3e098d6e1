//! Against CARLA's own answers (`make_carla_reference.py` CSVs) for every town whose
//! reference files exist: `PRIBOOT_CARLA_REF_DIR`, else ../shared/data/carla_reference.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use priboot_map::{Map, Waypoint};

const TOWNS: [&str; 6] = ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"];

fn shared() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
}

/// (town, map file, reference dir) for every town to check. With the env var set, every
/// town whose map exists must have reference files.
fn towns() -> Vec<(String, PathBuf, PathBuf)> {
    let (dir, strict) = match std::env::var("PRIBOOT_CARLA_REF_DIR") {
        Ok(d) if !d.is_empty() => (PathBuf::from(d), true),
        _ => (shared().join("carla_reference"), false),
    };
    let mut out = Vec::new();
    for t in TOWNS {
        let map = shared().join("maps").join(format!("{t}.xodr"));
        let has = dir.join(format!("{t}_lane_samples_1m.csv")).exists();
        if strict && map.exists() {
            assert!(has, "{t}: no reference files in {}", dir.display());
        }
        let only = std::env::var("PRIBOOT_TEST_TOWN").unwrap_or_default();
        if has && map.exists() && (only.is_empty() || only == t) {
            out.push((t.to_string(), map, dir.clone()));
        }
    }
    assert!(!out.is_empty(), "no CARLA reference towns found");
    out
}

/// Each town is built once per test binary (the tests run in parallel threads).
fn load(path: &Path) -> Arc<Map> {
    type Cell = Arc<OnceLock<Arc<Map>>>;
    static CACHE: OnceLock<Mutex<HashMap<PathBuf, Cell>>> = OnceLock::new();
    let cell = CACHE
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry(path.to_path_buf())
        .or_default()
        .clone();
    cell.get_or_init(|| Arc::new(Map::from_file(path).unwrap()))
        .clone()
}

/// One CSV row with its header's column index (cheap in debug builds).
struct Row<'a> {
    rec: &'a csv::StringRecord,
    hdr: &'a HashMap<String, usize>,
}

impl Row<'_> {
    fn g(&self, k: &str) -> &str {
        &self.rec[self.hdr[k]]
    }
}

struct Table {
    hdr: HashMap<String, usize>,
    recs: Vec<csv::StringRecord>,
}

impl Table {
    fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.recs.iter().map(|rec| Row {
            rec,
            hdr: &self.hdr,
        })
    }
}

fn read_csv(path: &PathBuf) -> Table {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let hdr = rd
        .headers()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, h)| (h.to_string(), i))
        .collect();
    Table {
        hdr,
        recs: rd.records().map(|r| r.unwrap()).collect(),
    }
}

fn f(r: &Row, k: &str) -> f64 {
    r.g(k)
        .parse()
        .unwrap_or_else(|_| panic!("{k}: {:?}", r.g(k)))
}

fn ang_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Categorical fields of a waypoint vs a reference row with a prefix.
fn same_attrs(w: &Waypoint, r: &Row, p: &str) -> [bool; 4] {
    [
        w.lane_type.name() == r.g(&format!("{p}lane_type")),
        (w.is_junction as u8).to_string() == r.g(&format!("{p}is_junction"))
            && w.junction_id.to_string() == r.g(&format!("{p}junction_id")),
        w.left_marking.name() == r.g(&format!("{p}left_marking"))
            && w.right_marking.name() == r.g(&format!("{p}right_marking")),
        w.lane_change.name() == r.g(&format!("{p}lane_change")),
    ]
}

#[test]
fn lane_samples_match_carla() {
    for (town, map_path, dir) in towns() {
        let map = load(&map_path);
        let rows = read_csv(&dir.join(format!("{town}_lane_samples_1m.csv")));
        let (mut pos, mut yaw, mut pitch, mut width) = (vec![], vec![], vec![], vec![]);
        let mut same = [0usize; 4];
        let mut n = 0usize;
        let mut none_mismatch = 0usize;
        let mut shown = 0;
        for r in rows.rows() {
            let r = &r;
            let w = map.waypoint_xodr(
                r.g("q_road_id").parse().unwrap(),
                r.g("q_lane_id").parse().unwrap(),
                f(r, "q_s"),
            );
            let Some(w) = w else {
                if !r.g("road_id").is_empty() {
                    none_mismatch += 1;
                }
                continue;
            };
            if r.g("road_id").is_empty() {
                none_mismatch += 1;
                continue;
            }
            n += 1;
            let l = w.transform.location;
            let d = (l.x - f(r, "x"))
                .hypot(l.y - f(r, "y"))
                .hypot(l.z - f(r, "z"));
            pos.push(d);
            yaw.push(ang_diff(w.transform.rotation.yaw, f(r, "yaw")));
            pitch.push(ang_diff(w.transform.rotation.pitch, f(r, "pitch")));
            width.push((w.lane_width - f(r, "lane_width")).abs());
            let s = same_attrs(&w, r, "");
            for i in 0..4 {
                same[i] += s[i] as usize;
            }
            let sec_ok = w.section_id.to_string() == r.g("section_id");
            if (d > 0.05
                || ang_diff(w.transform.rotation.yaw, f(r, "yaw")) > 0.05
                || !s.iter().all(|&b| b)
                || !sec_ok)
                && shown < 8
            {
                shown += 1;
                eprintln!(
                    "{town} mismatch q=({},{},{}) d={d:.4} ours yaw {:.4} lt {} chg {} lm {} rm {} sec {} | carla yaw {} {} {} {} {} sec {}",
                    r.g("q_road_id"), r.g("q_lane_id"), r.g("q_s"), w.transform.rotation.yaw,
                    w.lane_type.name(), w.lane_change.name(), w.left_marking.name(), w.right_marking.name(), w.section_id,
                    r.g("yaw"), r.g("lane_type"), r.g("lane_change"), r.g("left_marking"), r.g("right_marking"), r.g("section_id")
                );
            }
        }
        let frac = |k: usize| same[k] as f64 / n.max(1) as f64;
        let (pp99, pmax) = (pct(&mut pos, 0.99), pct(&mut pos, 1.0));
        let (yp99, ymax) = (pct(&mut yaw, 0.99), pct(&mut yaw, 1.0));
        let (ptp99, wmax) = (pct(&mut pitch, 0.99), pct(&mut width, 1.0));
        println!(
            "{town}: lane samples n={n} pos p99 {pp99:.4} m max {pmax:.4} m | yaw p99 {yp99:.4} max {ymax:.4} deg | pitch p99 {ptp99:.4} | width max {wmax:.5} m | same type {:.4} junction {:.4} markings {:.4} lane_change {:.4} | none mismatches {none_mismatch}",
            frac(0), frac(1), frac(2), frac(3)
        );
        assert!(
            pp99 <= 0.01 && pmax <= 0.05,
            "{town}: position p99 {pp99} max {pmax}"
        );
        assert!(yp99 <= 0.05, "{town}: yaw p99 {yp99}");
        assert!(wmax <= 0.001, "{town}: width max {wmax}");
        for k in 0..4 {
            assert!(
                frac(k) >= 0.999,
                "{town}: attribute {k} same on {}",
                frac(k)
            );
        }
        assert_eq!(none_mismatch, 0, "{town}: existence differs");
    }
}

/// Identity of a waypoint as CARLA prints it: road, section, lane, s to 6 decimals.
fn key_of(w: &Waypoint) -> String {
    format!("{},{},{},{:.6}", w.road_id, w.section_id, w.lane_id, w.s)
}

fn key_row(r: &Row, p: &str) -> String {
    format!(
        "{},{},{},{}",
        r.g(&format!("{p}road_id")),
        r.g(&format!("{p}section_id")),
        r.g(&format!("{p}lane_id")),
        r.g(&format!("{p}s"))
    )
}

fn dist_row(w: &Waypoint, r: &Row, p: &str) -> f64 {
    let l = w.transform.location;
    (l.x - f(r, &format!("{p}x")))
        .hypot(l.y - f(r, &format!("{p}y")))
        .hypot(l.z - f(r, &format!("{p}z")))
}

#[test]
fn generate_waypoints_and_next_match_carla() {
    for (town, map_path, dir) in towns() {
        let map = load(&map_path);
        let ours = map.generate_waypoints(2.0);
        let by_key: HashMap<String, &Waypoint> = ours.iter().map(|w| (key_of(w), w)).collect();
        let rows = read_csv(&dir.join(format!("{town}_waypoints_2m.csv")));
        let (mut matched, mut worst, mut attrs_same) = (0usize, 0f64, 0usize);
        let mut carla_wps = Vec::new();
        for r in rows.rows() {
            let k = key_row(&r, "");
            if let Some(w) = by_key.get(&k) {
                let d = dist_row(w, &r, "");
                if d <= 0.02 {
                    matched += 1;
                }
                worst = worst.max(d);
                attrs_same += same_attrs(w, &r, "").iter().all(|&b| b) as usize;
            } else if matched < 5 {
                eprintln!("{town}: CARLA waypoint {k} not generated by us");
            }
            carla_wps.push(
                map.waypoint_at(
                    r.g("road_id").parse().unwrap(),
                    r.g("section_id").parse().unwrap(),
                    r.g("lane_id").parse().unwrap(),
                    f(&r, "s"),
                )
                .expect("CARLA waypoint's lane exists"),
            );
        }
        println!(
            "{town}: generate_waypoints(2) ours {} carla {} matched within 2 cm {matched} (worst {worst:.4} m), attributes same {attrs_same}",
            ours.len(),
            rows.recs.len()
        );
        // Same order as CARLA too (its road table's hash order, lanes by id).
        let in_order = ours
            .iter()
            .zip(rows.rows())
            .filter(|(w, r)| key_of(w) == key_row(r, ""))
            .count();
        println!(
            "{town}: generate_waypoints(2) rows in CARLA's order: {in_order} of {}",
            ours.len()
        );
        assert_eq!(ours.len(), rows.recs.len(), "{town}: count");
        assert_eq!(in_order, ours.len(), "{town}: order");
        assert_eq!(matched, rows.recs.len(), "{town}: one-to-one within 2 cm");

        // next(2.0) from each of CARLA's waypoints, compared as sets per source.
        let next_rows = read_csv(&dir.join(format!("{town}_next_2m.csv")));
        let mut expected: HashMap<usize, Vec<String>> = HashMap::new();
        for r in next_rows.rows() {
            expected
                .entry(r.g("src_idx").parse().unwrap())
                .or_default()
                .push(key_row(&r, ""));
        }
        let (mut same, mut worst_next, mut same_order) = (0usize, 0f64, 0usize);
        let next_by_key: HashMap<String, Row> = next_rows
            .rows()
            .map(|r| (format!("{}|{}", r.g("src_idx"), key_row(&r, "")), r))
            .collect();
        for (i, w) in carla_wps.iter().enumerate() {
            let got = map.next(w, 2.0);
            let mut a: Vec<String> = got.iter().map(key_of).collect();
            let mut b = expected.remove(&i).unwrap_or_default();
            same_order += (a == b) as usize;
            a.sort();
            b.sort();
            if a == b {
                same += 1;
                for g in &got {
                    let r = &next_by_key[&format!("{i}|{}", key_of(g))];
                    worst_next = worst_next.max(dist_row(g, r, ""));
                }
            } else if carla_wps.len() - same < 5 + i - same.min(i) && i - same < 5 {
                eprintln!("{town}: next from {} ours {a:?} carla {b:?}", key_of(w));
            }
        }
        let frac = same as f64 / carla_wps.len() as f64;
        println!(
            "{town}: next(2) same set on {frac:.5} of sources ({same_order} of {} in CARLA's order too), worst position {worst_next:.4} m",
            carla_wps.len()
        );
        assert!(frac >= 0.999, "{town}: next sets same on {frac}");
        assert!(worst_next <= 0.02, "{town}: next position {worst_next}");
    }
}

#[test]
fn topology_matches_carla() {
    for (town, map_path, dir) in towns() {
        let map = load(&map_path);
        let rows = read_csv(&dir.join(format!("{town}_topology.csv")));
        let theirs: std::collections::BTreeSet<String> = rows
            .rows()
            .map(|r| format!("{} -> {}", key_row(&r, "entry_"), key_row(&r, "exit_")))
            .collect();
        let topo = map.topology();
        let ours: std::collections::BTreeSet<String> = topo
            .iter()
            .map(|(a, b)| format!("{} -> {}", key_of(a), key_of(b)))
            .collect();
        let missing: Vec<_> = theirs.difference(&ours).take(5).collect();
        let extra: Vec<_> = ours.difference(&theirs).take(5).collect();
        println!(
            "{town}: topology ours {} carla {} missing {missing:?} extra {extra:?}",
            topo.len(),
            rows.recs.len()
        );
        assert!(ours == theirs, "{town}: topology differs");
        let in_order = topo
            .iter()
            .zip(rows.rows())
            .filter(|((a, b), r)| {
                key_of(a) == key_row(r, "entry_") && key_of(b) == key_row(r, "exit_")
            })
            .count();
        println!(
            "{town}: topology pairs in CARLA's order: {in_order} of {}",
            topo.len()
        );
        assert_eq!(in_order, topo.len(), "{town}: topology order");
        assert_eq!(topo.len(), rows.recs.len());
    }
}

#[test]
fn get_waypoint_matches_carla() {
    use priboot_map::{LaneType, Location};
    let kinds: [(&str, bool, LaneType); 4] = [
        ("drv_", true, LaneType::DRIVING),
        ("any_noproj_", false, LaneType::ANY),
        ("side_", true, LaneType::SIDEWALK),
        ("park_", true, LaneType::PARKING),
    ];
    for (town, map_path, dir) in towns() {
        let map = load(&map_path);
        let rows = read_csv(&dir.join(format!("{town}_queries.csv")));
        for (p, project, lt) in kinds {
            let (mut same, mut n, mut resid, mut shown) = (0usize, 0usize, Vec::new(), 0);
            for r in rows.rows() {
                let q = Location::new(f(&r, "qx"), f(&r, "qy"), f(&r, "qz"));
                let got = map.get_waypoint(q, project, lt);
                let want = r.g(&format!("{p}road_id"));
                n += 1;
                let ok = match &got {
                    None => want.is_empty(),
                    Some(w) => {
                        !want.is_empty()
                            && w.road_id.to_string() == want
                            && w.lane_id.to_string() == r.g(&format!("{p}lane_id"))
                    }
                };
                if ok {
                    same += 1;
                    if let Some(w) = &got {
                        let d = dist_row(w, &r, p);
                        if d > 0.1 && shown < 3 && std::env::var("PRIBOOT_TEST_VERBOSE").is_ok() {
                            shown += 1;
                            eprintln!(
                                "{town} {p}: q=({},{},{}) residual {d:.3}: ours {} carla {}",
                                r.g("qx"),
                                r.g("qy"),
                                r.g("qz"),
                                key_of(w),
                                key_row(&r, p)
                            );
                        }
                        resid.push(d);
                    }
                } else if shown < 3 {
                    shown += 1;
                    eprintln!(
                        "{town} {p}: q=({},{},{}) ours {:?} carla {}",
                        r.g("qx"),
                        r.g("qy"),
                        r.g("qz"),
                        got.map(|w| key_of(&w)),
                        if want.is_empty() {
                            "None".to_string()
                        } else {
                            key_row(&r, p)
                        }
                    );
                }
            }
            let frac = same as f64 / n as f64;
            let (p99, max) = (pct(&mut resid, 0.99), pct(&mut resid, 1.0));
            println!(
                "{town}: get_waypoint {p:12} same (road, lane) {frac:.4} of {n}; position vs CARLA when same: p99 {p99:.4} m max {max:.4} m"
            );
            // The bar is on the driving and the any-lane answers; sidewalk and parking
            // answers far from any such lane can hinge on exact ties between coincident
            // lane ends (Town07 parking: two ends 1e-6 m apart), where CARLA picks either.
            let bar = if p == "drv_" || p == "any_noproj_" {
                0.99
            } else {
                0.9
            };
            assert!(frac >= bar, "{town} {p}: same on {frac}");
        }
    }
}
