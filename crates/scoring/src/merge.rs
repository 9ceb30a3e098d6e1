//! One evaluation from one or more results files (shards), merged like the Leaderboard's tool.

use crate::error::ScoringError;
use crate::load::{Layout, LoadedResults};
use crate::results::{Checkpoint, ResultsFile, RouteRecord};
use crate::score::{self, GlobalScore, RouteScore, ScoringRules};
use std::collections::HashMap;
use std::path::PathBuf;

/// The records of an evaluation and how many routes it planned.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub files: Vec<PathBuf>,
    pub layouts: Vec<Layout>,
    pub records: Vec<RouteRecord>,
    pub planned_routes: u64,
    /// Records dropped by `dedupe` (same `route_id` in an earlier file).
    pub duplicates_dropped: usize,
    /// `sensors` of the first file that lists them.
    pub sensors: Option<Vec<String>>,
}

/// `(route number, repetition)` of `RouteScenario_<id>_rep<k>`, for the Leaderboard's sort order.
pub fn route_sort_key(route_id: &str) -> (Option<i64>, Option<i64>, String) {
    let rest = route_id.strip_prefix("RouteScenario_").unwrap_or(route_id);
    let (id, rep) = match rest.rsplit_once("_rep") {
        Some((id, rep)) => (id.parse().ok(), rep.parse().ok()),
        None => (rest.parse().ok(), None),
    };
    (id, rep, route_id.to_string())
}

/// Merges shards. One file keeps its record order (so sums match the file bit for bit); several
/// files are sorted by (route, repetition). The same `route_id` twice is an error unless `dedupe`.
pub fn merge(files: Vec<LoadedResults>, dedupe: bool) -> Result<Evaluation, ScoringError> {
    if files.is_empty() {
        return Err(ScoringError::NoFiles);
    }
    for f in &files {
        if f.results.checkpoint.records.is_empty() {
            return Err(ScoringError::NoRecords {
                file: f.path.clone(),
            });
        }
    }
    let mut seen: HashMap<String, PathBuf> = HashMap::new();
    let mut records = Vec::new();
    let mut duplicates_dropped = 0;
    let mut planned_routes = 0;
    let sensors = files.iter().find_map(|f| f.results.sensors.clone());
    let several = files.len() > 1;
    for f in &files {
        planned_routes += f.planned_routes();
        for r in &f.results.checkpoint.records {
            if let Some(first) = seen.get(&r.route_id) {
                if !dedupe {
                    return Err(ScoringError::DuplicateRoute {
                        route_id: r.route_id.clone(),
                        first: first.clone(),
                        second: f.path.clone(),
                    });
                }
                duplicates_dropped += 1;
                continue;
            }
            seen.insert(r.route_id.clone(), f.path.clone());
            records.push(r.clone());
        }
    }
    if several {
        records.sort_by_cached_key(|r| route_sort_key(&r.route_id));
        // A dropped duplicate was planned once, not twice.
        planned_routes = planned_routes.saturating_sub(duplicates_dropped as u64);
    }
    Ok(Evaluation {
        files: files.iter().map(|f| f.path.clone()).collect(),
        layouts: files.iter().map(|f| f.layout).collect(),
        records,
        planned_routes,
        duplicates_dropped,
        sensors,
    })
}

impl Evaluation {
    /// The preset matching the files' writer: Bench2Drive's scorer for its layouts, else LB2.0.
    pub fn detected_preset(&self) -> crate::PenaltyPreset {
        if self
            .layouts
            .iter()
            .all(|l| matches!(l, Layout::Bench2Drive | Layout::Bench2DriveMerged))
        {
            crate::PenaltyPreset::Bench2Drive
        } else {
            crate::PenaltyPreset::Lb20
        }
    }

    pub fn score(&self, rules: ScoringRules) -> (Vec<RouteScore>, GlobalScore) {
        let routes: Vec<RouteScore> = self
            .records
            .iter()
            .map(|r| score::score_route(r, &rules))
            .collect();
        let global = score::score_global(&routes, self.planned_routes, rules);
        (routes, global)
    }

    /// A results file in the Leaderboard's layout with every score recomputed under `rules`.
    pub fn to_results_file(&self, rules: ScoringRules) -> ResultsFile {
        let (routes, global) = self.score(rules);
        let records = self
            .records
            .iter()
            .zip(&routes)
            .map(|(record, s)| {
                let mut r = record.clone();
                r.scores.score_penalty = s.infraction_penalty;
                r.scores.score_composed = s.driving_score;
                r.num_infractions = r.infractions.total();
                r
            })
            .collect::<Vec<_>>();
        let status = score::entry_status(&routes);
        ResultsFile {
            checkpoint: Checkpoint {
                global_record: Some(global.global_record()),
                progress: Some([records.len() as u64, global.planned_routes]),
                records,
            },
            entry_status: Some(status.to_string()),
            eligible: Some(status == "Finished"),
            sensors: Some(self.sensors.clone().unwrap_or_default()),
            values: Some(global.values()),
            labels: Some(score::LABELS.iter().map(|s| s.to_string()).collect()),
            b2d_driving_score: None,
            b2d_success_rate: None,
            b2d_eval_num: None,
        }
    }
}

/// Writes a results file the way the Leaderboard does (JSON, indent 4).
pub fn write_results(path: &std::path::Path, results: &ResultsFile) -> Result<(), ScoringError> {
    let mut buf = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b"    ");
    let mut ser = serde_json::Serializer::with_formatter(&mut buf, fmt);
    serde::Serialize::serialize(results, &mut ser).map_err(|e| ScoringError::Write {
        file: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    std::fs::write(path, buf).map_err(|source| ScoringError::Write {
        file: path.to_path_buf(),
        source,
    })
}
