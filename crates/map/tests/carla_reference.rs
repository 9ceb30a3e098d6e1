//! Against CARLA's own answers (`make_carla_reference.py` CSVs) for every town whose
//! reference files exist: `PRIBOOT_CARLA_REF_DIR`, else ../shared/data/carla_reference.

use std::collections::HashMap;
use std::path::PathBuf;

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
        self.recs.iter().map(|rec| Row { rec, hdr: &self.hdr })
    }
}

fn read_csv(path: &PathBuf) -> Table {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let hdr = rd.headers().unwrap().iter().enumerate().map(|(i, h)| (h.to_string(), i)).collect();
    Table { hdr, recs: rd.records().map(|r| r.unwrap()).collect() }
}

fn f(r: &Row, k: &str) -> f64 {
    r.g(k).parse().unwrap_or_else(|_| panic!("{k}: {:?}", r.g(k)))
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
        let map = Map::from_file(&map_path).unwrap();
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
            let d = (l.x - f(r, "x")).hypot(l.y - f(r, "y")).hypot(l.z - f(r, "z"));
            pos.push(d);
            yaw.push(ang_diff(w.transform.rotation.yaw, f(r, "yaw")));
            pitch.push(ang_diff(w.transform.rotation.pitch, f(r, "pitch")));
            width.push((w.lane_width - f(r, "lane_width")).abs());
            let s = same_attrs(&w, r, "");
            for i in 0..4 {
                same[i] += s[i] as usize;
            }
            let sec_ok = w.section_id.to_string() == r.g("section_id");
            if (d > 0.05 || ang_diff(w.transform.rotation.yaw, f(r, "yaw")) > 0.05 || !s.iter().all(|&b| b) || !sec_ok) && shown < 8 {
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
        assert!(pp99 <= 0.01 && pmax <= 0.05, "{town}: position p99 {pp99} max {pmax}");
        assert!(yp99 <= 0.05, "{town}: yaw p99 {yp99}");
        assert!(wmax <= 0.001, "{town}: width max {wmax}");
        for k in 0..4 {
            assert!(frac(k) >= 0.999, "{town}: attribute {k} same on {}", frac(k));
        }
        assert_eq!(none_mismatch, 0, "{town}: existence differs");
    }
}
