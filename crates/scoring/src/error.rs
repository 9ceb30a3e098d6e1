//! Errors a user can act on: each names the file and, where it can, the field.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ScoringError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: the file is truncated (JSON ends early at line {line}, column {column})")]
    Truncated {
        file: PathBuf,
        line: usize,
        column: usize,
    },
    #[error("{file}: not valid JSON: {message}")]
    NotJson { file: PathBuf, message: String },
    #[error("{file}: field `{field}`: {message}")]
    BadField {
        file: PathBuf,
        field: String,
        message: String,
    },
    #[error("{file}: no route records in `_checkpoint.records`: nothing to score")]
    NoRecords { file: PathBuf },
    #[error(
        "route `{route_id}` appears in both {first} and {second} (pass --dedupe to keep the first)"
    )]
    DuplicateRoute {
        route_id: String,
        first: PathBuf,
        second: PathBuf,
    },
    #[error("nothing to score: no files given")]
    NoFiles,
    #[error("{file}: cannot write: {source}")]
    Write {
        file: PathBuf,
        source: std::io::Error,
    },
}
