//! Bad results files: a one-line error naming the file and the field, never a panic.

use priboot_scoring::{merge, parse_results, ScoringError};
use std::path::Path;

const GOOD: &str = r#"{"_checkpoint": {"global_record": {}, "progress": [1, 2], "records": [
 {"index": 0, "route_id": "RouteScenario_7_rep0", "status": "Completed", "num_infractions": 1,
  "infractions": {"collisions_layout": [], "collisions_pedestrian": [], "collisions_vehicle": [],
   "red_light": [], "stop_infraction": [], "outside_route_lanes": [],
   "min_speed_infractions": ["Average speed is 50.0% of the surrounding traffic's one"],
   "yield_emergency_vehicle_infractions": [], "scenario_timeouts": [], "route_dev": [],
   "vehicle_blocked": [], "route_timeout": []},
  "scores": {"score_route": 100, "score_penalty": 0.85, "score_composed": 85.0},
  "meta": {"route_length": 500.0, "duration_game": 60.0, "duration_system": 30.0}}]},
 "entry_status": "Started", "eligible": false, "sensors": [], "values": [], "labels": []}"#;

fn parse(text: &str) -> Result<priboot_scoring::LoadedResults, ScoringError> {
    parse_results(Path::new("run/results.json"), text.as_bytes())
}

fn message(text: &str) -> String {
    let err = parse(text).unwrap_err().to_string();
    assert!(
        err.starts_with("run/results.json: "),
        "names the file: {err}"
    );
    assert!(!err.contains('\n'), "one line: {err}");
    err
}

#[test]
fn the_good_file_parses_and_half_the_plan_counts() {
    let loaded = parse(GOOD).unwrap();
    let eval = merge(vec![loaded], false).unwrap();
    assert_eq!(eval.planned_routes, 2);
    let (_, g) = eval.score(Default::default());
    assert_eq!(
        g.driving_score.mean, 42.5,
        "unfinished planned routes count as 0"
    );
    assert_eq!(g.infraction_penalty.mean, 0.425);
}

#[test]
fn not_json() {
    let e = message("this is not json");
    assert!(e.contains("not valid JSON"), "{e}");
}

#[test]
fn truncated() {
    let e = message(&GOOD[..GOOD.len() / 2]);
    assert!(e.contains("truncated"), "{e}");
}

#[test]
fn missing_key_names_the_path() {
    let e = message(&GOOD.replace(r#""route_length": 500.0, "#, ""));
    assert!(e.contains("_checkpoint.records[0].meta"), "{e}");
    assert!(e.contains("route_length"), "{e}");
}

#[test]
fn negative_length() {
    let e = message(&GOOD.replace("500.0", "-3.0"));
    assert!(e.contains("records[0].meta.route_length"), "{e}");
    assert!(e.contains("-3"), "{e}");
}

#[test]
fn unknown_infraction_key() {
    let e = message(&GOOD.replace(
        r#""route_timeout": []"#,
        r#""route_timeout": [], "flying": []"#,
    ));
    assert!(e.contains("infractions"), "{e}");
    assert!(e.contains("flying"), "{e}");
}

#[test]
fn nan_is_rejected() {
    let e = message(&GOOD.replace("0.85", "NaN"));
    assert!(
        e.contains("not valid JSON") || e.contains("score_penalty"),
        "{e}"
    );
}

#[test]
fn unreadable_percentage() {
    let e = message(&GOOD.replace("50.0%", "lots"));
    assert!(e.contains("min_speed_infractions[0]"), "{e}");
}

#[test]
fn rc_out_of_range() {
    let e = message(&GOOD.replace(r#""score_route": 100"#, r#""score_route": 140"#));
    assert!(e.contains("score_route"), "{e}");
}

#[test]
fn empty_record_list_is_a_clear_message() {
    let empty = r#"{"_checkpoint": {"global_record": {}, "progress": [0, 0], "records": []}}"#;
    let loaded = parse(empty).unwrap();
    let err = merge(vec![loaded], false).unwrap_err().to_string();
    assert!(err.contains("no route records"), "{err}");
    assert!(err.contains("run/results.json"), "{err}");
}

#[test]
fn malformed_global_record_names_its_field() {
    let bad = GOOD.replace(
        r#""global_record": {}"#,
        r#""global_record": {"index": -1}"#,
    );
    let e = message(&bad);
    assert!(e.contains("global_record"), "{e}");
}
