//! Reading results files: JSON with field paths in errors, then checks serde cannot express.

use crate::error::ScoringError;
use crate::messages;
use crate::results::{ResultsFile, RouteRecord};
use std::path::{Path, PathBuf};

/// Which tool wrote a results file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// CARLA Leaderboard 2.0's own statistics manager.
    Leaderboard,
    /// Bench2Drive's copy of it (records carry `scenario_name`, `save_name`, `town_name`).
    Bench2Drive,
    /// Bench2Drive's merge tool: records only, plus `driving score`, `success rate`, `eval num`.
    Bench2DriveMerged,
}

impl Layout {
    pub fn name(self) -> &'static str {
        match self {
            Layout::Leaderboard => "leaderboard",
            Layout::Bench2Drive => "bench2drive",
            Layout::Bench2DriveMerged => "bench2drive-merged",
        }
    }
}

/// A results file read from disk and checked.
#[derive(Debug, Clone)]
pub struct LoadedResults {
    pub path: PathBuf,
    pub layout: Layout,
    pub results: ResultsFile,
}

impl LoadedResults {
    /// Routes the evaluation planned (`progress[1]`); the record count when the file has no progress.
    pub fn planned_routes(&self) -> u64 {
        let records = self.results.checkpoint.records.len() as u64;
        match self.results.checkpoint.progress {
            Some([_, total]) => total.max(records),
            None => records,
        }
    }
}

pub fn load_results(path: &Path) -> Result<LoadedResults, ScoringError> {
    let bytes = std::fs::read(path).map_err(|source| ScoringError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_results(path, &bytes)
}

/// Parses and checks results JSON; `path` only labels errors.
pub fn parse_results(path: &Path, bytes: &[u8]) -> Result<LoadedResults, ScoringError> {
    let file = path.to_path_buf();
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let results: ResultsFile = match serde_path_to_error::deserialize(&mut de) {
        Ok(r) => r,
        Err(err) => {
            let field = err.path().to_string();
            let inner = err.into_inner();
            return Err(match inner.classify() {
                serde_json::error::Category::Eof => ScoringError::Truncated {
                    file,
                    line: inner.line(),
                    column: inner.column(),
                },
                serde_json::error::Category::Syntax | serde_json::error::Category::Io => {
                    ScoringError::NotJson {
                        file,
                        message: inner.to_string(),
                    }
                }
                serde_json::error::Category::Data => ScoringError::BadField {
                    file,
                    field,
                    message: inner.to_string(),
                },
            });
        }
    };
    de.end().map_err(|e| ScoringError::NotJson {
        file: file.clone(),
        message: e.to_string(),
    })?;
    for (i, record) in results.checkpoint.records.iter().enumerate() {
        check_record(&file, i, record)?;
    }
    let layout = detect_layout(&results);
    Ok(LoadedResults {
        path: file,
        layout,
        results,
    })
}

fn detect_layout(results: &ResultsFile) -> Layout {
    let b2d_records = results
        .checkpoint
        .records
        .iter()
        .any(|r| r.save_name.is_some() || r.scenario_name.is_some() || r.town_name.is_some());
    if results.b2d_eval_num.is_some() || results.b2d_driving_score.is_some() {
        Layout::Bench2DriveMerged
    } else if b2d_records {
        Layout::Bench2Drive
    } else {
        Layout::Leaderboard
    }
}

/// Values serde accepts but the scorer cannot: negative lengths, RC outside [0, 100],
/// infinities, and percentage messages it cannot read.
fn check_record(file: &Path, i: usize, r: &RouteRecord) -> Result<(), ScoringError> {
    let bad = |field: String, message: String| ScoringError::BadField {
        file: file.to_path_buf(),
        field: format!("_checkpoint.records[{i}].{field}"),
        message: format!("{message} (route {})", r.route_id),
    };
    let checks = [
        ("meta.route_length", r.meta.route_length),
        ("meta.duration_game", r.meta.duration_game),
        ("meta.duration_system", r.meta.duration_system),
    ];
    for (field, v) in checks {
        if !v.is_finite() || v < 0.0 {
            return Err(bad(
                field.into(),
                format!("must be a finite number >= 0, got {v}"),
            ));
        }
    }
    let rc = r.scores.score_route;
    if !rc.is_finite() || !(0.0..=100.0).contains(&rc) {
        return Err(bad(
            "scores.score_route".into(),
            format!("route completion must be in [0, 100], got {rc}"),
        ));
    }
    for (j, m) in r.infractions.min_speed_infractions.iter().enumerate() {
        if messages::parse_min_speed(m).is_none() {
            return Err(bad(
                format!("infractions.min_speed_infractions[{j}]"),
                format!("cannot read the percentage in {m:?}"),
            ));
        }
    }
    for (j, m) in r.infractions.outside_route_lanes.iter().enumerate() {
        if messages::parse_outside_route_lanes(m).is_none() {
            return Err(bad(
                format!("infractions.outside_route_lanes[{j}]"),
                format!("cannot read metres and percentage in {m:?}"),
            ));
        }
    }
    Ok(())
}
