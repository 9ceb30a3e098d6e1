//! Errors of the driving-log reader and writer. Every read error names the file, the byte
//! offset and where in the file it is (header, or which block and frame), so a damaged log
//! can be located; the frames before the damage stay readable.

use std::fmt;
use thiserror::Error;

/// Where in a log a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    Header,
    /// Inside block `block` (from 0), whose first frame is frame #`first_frame` of the log.
    Block {
        block: u64,
        first_frame: u64,
    },
    /// Frame #`frame` of the log (from 0), in block `block`.
    Frame {
        block: u64,
        frame: u64,
    },
    /// The end marker.
    End,
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Header => write!(f, "header"),
            Place::Block { block, first_frame } => {
                write!(f, "block #{block} (from frame #{first_frame})")
            }
            Place::Frame { block, frame } => write!(f, "frame #{frame} (block #{block})"),
            Place::End => write!(f, "end marker"),
        }
    }
}

/// What is wrong.
#[derive(Debug, Error)]
pub enum Problem {
    #[error("not a priboot driving log (magic {found:?})")]
    BadMagic { found: String },
    #[error("format version {found} is not supported (this reader knows {known})")]
    UnsupportedVersion { found: u16, known: u16 },
    #[error("file ends inside {what}: {needed} bytes needed, {available} there")]
    Truncated {
        what: &'static str,
        needed: u64,
        available: u64,
    },
    #[error(
        "file ends without the end marker after {frames} complete frames (writer not finished?)"
    )]
    MissingEnd { frames: u64 },
    #[error("checksum mismatch: stored {stored:#010x}, computed {computed:#010x}")]
    Checksum { stored: u32, computed: u32 },
    #[error("unknown block tag {tag:?}")]
    BadTag { tag: [u8; 4] },
    #[error("{what} of {value} is larger than the limit {limit}")]
    TooLarge {
        what: &'static str,
        value: u64,
        limit: u64,
    },
    #[error("header JSON: {0}")]
    HeaderJson(String),
    #[error("decompression failed: {0}")]
    Decompress(String),
    #[error("frame record: {0}")]
    Record(String),
    #[error("{0}")]
    Invalid(String),
    #[error("read failed: {0}")]
    Io(std::io::Error),
}

/// An error of the reader or writer.
#[derive(Debug, Error)]
pub enum DriveLogError {
    /// The file's bytes are damaged, truncated or not a driving log.
    #[error("{file}: byte {offset}, {place}: {problem}")]
    Format {
        file: String,
        offset: u64,
        place: Place,
        problem: Problem,
    },
    #[error("{file}: cannot open: {error}")]
    Open { file: String, error: std::io::Error },
    /// Writing failed (I/O, or a frame that cannot be encoded).
    #[error("{file}: writing frame #{frame}: {detail}")]
    Write {
        file: String,
        frame: u64,
        detail: String,
    },
}

impl DriveLogError {
    /// The place of a format error.
    pub fn place(&self) -> Option<Place> {
        match self {
            DriveLogError::Format { place, .. } => Some(*place),
            _ => None,
        }
    }

    /// True when the file stops early (as opposed to bytes that make no sense).
    pub fn is_truncation(&self) -> bool {
        matches!(
            self,
            DriveLogError::Format {
                problem: Problem::Truncated { .. } | Problem::MissingEnd { .. },
                ..
            }
        )
    }
}
