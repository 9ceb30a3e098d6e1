//! The bar: every Bench2Drive route of the six towns we have maps for, planned on our map
//! engine, has the dense-route length CARLA recorded for it (`meta.route_length` in the real
//! results files) within 0.5 m. Run with `--nocapture` to see the per-route errors.

use priboot_map::Map;
use priboot_routes::{read_route_file, RoutePlanner};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/"
    ))
    .join(rel)
}

const TOWNS: [&str; 6] = ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"];
const TOLERANCE_M: f64 = 0.5;

/// route id -> CARLA's recorded route_length, from every results file (they agree).
fn recorded_lengths() -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for f in [
        "b2d_pdm_lite_eval_bench2drive220_0.json",
        "b2d_tfpp_eval_bench2drive220_0.json",
        "b2dzoo_VAD_merged.json",
    ] {
        let text = std::fs::read_to_string(data("results").join(f)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        for rec in v["_checkpoint"]["records"].as_array().unwrap() {
            let rid = rec["route_id"].as_str().unwrap();
            let id = rid
                .strip_prefix("RouteScenario_")
                .and_then(|r| r.split("_rep").next())
                .unwrap()
                .to_string();
            let len = rec["meta"]["route_length"].as_f64().unwrap();
            if let Some(old) = out.insert(id.clone(), len) {
                assert_eq!(old, len, "route {id}: results files disagree");
            }
        }
    }
    out
}

#[test]
fn bench2drive_six_town_route_lengths_match_carla() {
    let recorded = recorded_lengths();
    let file = read_route_file(&data("routes/bench2drive220.xml")).unwrap();
    let mut errors = Vec::new();
    let mut failures = Vec::new();
    for town in TOWNS {
        let map = Map::from_file(data("maps").join(format!("{town}.xodr"))).unwrap();
        let planner = RoutePlanner::new(&map);
        for route in file.routes.iter().filter(|r| r.town == town) {
            let want = *recorded
                .get(&route.id)
                .unwrap_or_else(|| panic!("route {} has no record", route.id));
            match planner.plan(&route.keypoints) {
                Ok(dense) => {
                    let got = dense.leaderboard_route_length_m();
                    let err = got - want;
                    eprintln!(
                        "route {:>5} {town:<8} points {:>4} length {got:9.3} carla {want:9.3} error {err:+.3}",
                        route.id,
                        dense.len()
                    );
                    errors.push(err);
                    // Bench2Drive routes are cut around their one scenario: LB keeps it.
                    if dense.scenarios_on_route(route).len() != route.scenarios.len() {
                        failures.push(format!(
                            "route {}: scenario dropped by is_scenario_at_route",
                            route.id
                        ));
                    }
                    if err.abs() > TOLERANCE_M {
                        failures.push(format!("route {}: {got:.3} vs {want:.3}", route.id));
                    }
                }
                Err(e) => failures.push(format!("route {}: {e}", route.id)),
            }
        }
    }
    let n = errors.len().max(1) as f64;
    eprintln!(
        "{} routes, max |error| {:.3} m, mean error {:+.3} m",
        errors.len(),
        errors.iter().fold(0.0f64, |m, e| m.max(e.abs())),
        errors.iter().sum::<f64>() / n
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Tighter than the bar: the plain geometric length (without the Leaderboard's 0.5 m lift of
    // the first point) is 0.06-0.14 m short on every route and would fail this.
    let mean_abs = errors.iter().map(|e| e.abs()).sum::<f64>() / n;
    assert!(mean_abs < 0.02, "mean |error| {mean_abs:.3} m");
    assert_eq!(errors.len(), 35, "the six towns hold 35 Bench2Drive routes");
}
