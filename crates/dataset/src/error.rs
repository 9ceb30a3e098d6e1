//! Errors of the dataset: each names the log file and, where there is one, the frame.

use priboot_drivelog::DriveLogError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum DatasetError {
    /// A folder or file that cannot be listed or opened.
    #[error("{path}: {detail}")]
    Io { path: String, detail: String },
    /// No `.pdl` file where logs were expected.
    #[error("{path}: no driving logs (.pdl) found")]
    NoLogs { path: String },
    /// The log itself is damaged (truncated, bad checksum, undecodable frame): the drivelog
    /// error names the file, byte offset, block and frame.
    #[error("{0}")]
    Log(#[from] DriveLogError),
    /// A frame whose content the dataset cannot use.
    #[error("{file}: frame #{frame}: {detail}")]
    Frame {
        file: String,
        frame: u64,
        detail: String,
    },
    /// Something about a whole log (its header).
    #[error("{file}: {detail}")]
    Header { file: String, detail: String },
    /// A log changed on disk after it was indexed (its block no longer reads as it did).
    #[error("{file}: frame #{frame}: the log changed since it was opened: {detail}")]
    Changed {
        file: String,
        frame: u64,
        detail: String,
    },
    /// The map of a log's town is missing or does not load.
    #[error("map {town} (needed by {file}): {detail}")]
    Map {
        town: String,
        file: String,
        detail: String,
    },
    /// A split or loader setting that cannot work (names the setting).
    #[error("{0}")]
    Config(String),
    /// An error met by one loader worker and reported to every batch that needed the
    /// same block.
    #[error(transparent)]
    Shared(std::sync::Arc<DatasetError>),
}

pub type Result<T, E = DatasetError> = std::result::Result<T, E>;

impl DatasetError {
    /// The same error, for a second consumer of a shared result.
    pub(crate) fn shared(e: &std::sync::Arc<DatasetError>) -> DatasetError {
        DatasetError::Shared(std::sync::Arc::clone(e))
    }
}
