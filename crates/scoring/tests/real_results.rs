//! The scorer against real leaderboard output (written by Bench2Drive's copy of the LB2.0 scorer).

use priboot_scoring::{load_results, merge, PenaltyPreset, ScoringRules, DEFAULT_LAMBDA};
use std::path::PathBuf;

fn results_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/results"
    ))
}

const EVAL_FILES: [&str; 2] = [
    "b2d_pdm_lite_eval_bench2drive220_0.json",
    "b2d_tfpp_eval_bench2drive220_0.json",
];
const MERGED_FILE: &str = "b2dzoo_VAD_merged.json";

fn b2d_rules() -> ScoringRules {
    ScoringRules {
        preset: PenaltyPreset::Bench2Drive,
        lambda: DEFAULT_LAMBDA,
    }
}

#[test]
fn recomputed_global_record_equals_the_files_own_exactly() {
    for name in EVAL_FILES {
        let loaded = load_results(&results_dir().join(name)).unwrap();
        let expected = loaded.results.checkpoint.global_record.clone().unwrap();
        let expected_values = loaded.results.values.clone().unwrap();
        let eval = merge(vec![loaded], false).unwrap();
        assert_eq!(eval.detected_preset(), PenaltyPreset::Bench2Drive);
        let (_, global) = eval.score(b2d_rules());
        // Bit-for-bit: every mean, std dev, per-km rate, sum, status and exception.
        assert_eq!(global.global_record(), expected, "{name}");
        assert_eq!(global.values(), expected_values, "{name}");
        assert_eq!(global.penalty_mismatches, 0, "{name}");
    }
}

#[test]
fn every_route_penalty_recomputes_within_5e_5() {
    let mut checked = 0;
    for name in EVAL_FILES.iter().chain([&MERGED_FILE]) {
        let loaded = load_results(&results_dir().join(name)).unwrap();
        for record in &loaded.results.checkpoint.records {
            let s = priboot_scoring::score_route(record, &b2d_rules());
            let err = (s.recomputed_penalty - record.scores.score_penalty).abs();
            assert!(err <= 5e-5, "{name} {}: {err}", record.route_id);
            checked += 1;
        }
    }
    assert_eq!(checked, 55 + 28 + 213);
}

#[test]
fn merged_bench2drive_file_scores_like_its_own_summary() {
    let loaded = load_results(&results_dir().join(MERGED_FILE)).unwrap();
    assert_eq!(loaded.layout, priboot_scoring::Layout::Bench2DriveMerged);
    let summary = loaded.results.b2d_driving_score.unwrap();
    let mut eval = merge(vec![loaded], false).unwrap();
    assert_eq!(eval.planned_routes, 213);
    // Bench2Drive divides by its 220 planned routes and does not round.
    eval.planned_routes = 220;
    let (routes, global) = eval.score(b2d_rules());
    assert_eq!(routes.len(), 213);
    assert!((global.driving_score.mean - summary).abs() < 1e-6);
    assert!(global.infraction_rate_score.mean <= global.route_completion.mean);
    assert_eq!(global.status, "Failed");
}

#[test]
fn lb20_penalises_the_slow_checkpoints_that_bench2drive_ignores() {
    let loaded = load_results(&results_dir().join(EVAL_FILES[0])).unwrap();
    let eval = merge(vec![loaded], false).unwrap();
    let (_, b2d) = eval.score(b2d_rules());
    let (_, lb20) = eval.score(ScoringRules::default());
    assert!(lb20.infraction_penalty.mean < b2d.infraction_penalty.mean);
    assert!(lb20.driving_score.mean < b2d.driving_score.mean);
    assert!(lb20.penalty_mismatches > 0);
}

#[test]
fn shards_merge_and_duplicates_are_refused_or_dropped() {
    let a = load_results(&results_dir().join(EVAL_FILES[0])).unwrap();
    let b = load_results(&results_dir().join(EVAL_FILES[1])).unwrap();
    let err = merge(vec![a.clone(), b.clone()], false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("RouteScenario_1711_rep0"), "{err}");
    assert!(err.contains("--dedupe"), "{err}");
    let eval = merge(vec![a, b], true).unwrap();
    assert_eq!(eval.records.len() + eval.duplicates_dropped, 55 + 28);
    assert_eq!(eval.planned_routes, eval.records.len() as u64);
    let keys: Vec<_> = eval
        .records
        .iter()
        .map(|r| priboot_scoring::merge::route_sort_key(&r.route_id))
        .collect();
    assert!(keys.windows(2).all(|w| w[0] <= w[1]), "sorted by route id");
}

#[test]
fn written_results_read_back_identically() {
    let loaded = load_results(&results_dir().join(EVAL_FILES[1])).unwrap();
    let eval = merge(vec![loaded.clone()], false).unwrap();
    let written = eval.to_results_file(b2d_rules());
    // Recomputed under the file's own rules, the global record is the file's.
    assert_eq!(
        written.checkpoint.global_record,
        loaded.results.checkpoint.global_record
    );
    let dir = std::env::temp_dir().join(format!("priboot-scoring-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("out.json");
    priboot_scoring::write_results(&path, &written).unwrap();
    let back = load_results(&path).unwrap();
    assert_eq!(back.results, written);
    // Completed routes read `"score_route": 100`, as the Leaderboard writes them.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"score_route\": 100,"),
        "integer RC for completed routes"
    );
    std::fs::remove_dir_all(&dir).ok();
}
