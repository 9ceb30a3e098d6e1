//! Errors of the reader. Every format error names the byte offset and the place in the file
//! (header, or which frame), so a damaged file can be located and the frames before it kept.

use std::fmt;
use thiserror::Error;

/// Where in the file a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// The info header at the start of the file.
    Header,
    /// Inside a frame: `index` counts frames from 0 in file order; `id` is CARLA's frame id
    /// (from the frame-start packet, when that packet was read).
    Frame { index: u64, id: Option<u64> },
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Header => write!(f, "header"),
            Place::Frame {
                index,
                id: Some(id),
            } => write!(f, "frame #{index} (CARLA frame {id})"),
            Place::Frame { index, id: None } => write!(f, "frame #{index}"),
        }
    }
}

/// What is wrong with the bytes.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Problem {
    /// The file ends in the middle of something.
    #[error("file ends inside {what}: {needed} bytes needed, {available} left")]
    Truncated {
        what: String,
        needed: u64,
        available: u64,
    },
    /// The magic string is not "CARLA_RECORDER"; `found` says what is there instead.
    #[error("not a CARLA recorder file: {found}")]
    BadMagic { found: String },
    /// A string's bytes are not UTF-8.
    #[error("{what} is not valid UTF-8")]
    InvalidUtf8 { what: String },
    /// A packet's payload does not match the record layout of its id.
    #[error("{packet} packet: {detail}")]
    BadPayload { packet: String, detail: String },
    /// A packet other than frame start where a frame must begin.
    #[error("packet id {id} where a frame-start packet was expected")]
    ExpectedFrameStart { id: u8 },
    /// A frame-start packet before the previous frame ended.
    #[error("frame-start packet inside a frame (missing frame end)")]
    NestedFrameStart,
}

/// An error of the reader.
#[derive(Debug, Error)]
pub enum LogError {
    /// The file's bytes are damaged or not a recorder file.
    #[error("byte {offset}, {place}: {problem}")]
    Format {
        offset: u64,
        place: Place,
        problem: Problem,
    },
    /// The file could not be opened.
    #[error("cannot open: {error}")]
    Open { error: std::io::Error },
    /// The operating system failed to read.
    #[error("byte {offset}: read failed: {error}")]
    Io { offset: u64, error: std::io::Error },
}

impl LogError {
    /// Byte offset in the file where the problem was found.
    pub fn offset(&self) -> u64 {
        match self {
            LogError::Format { offset, .. } | LogError::Io { offset, .. } => *offset,
            LogError::Open { .. } => 0,
        }
    }

    /// The place (header or frame), for format errors.
    pub fn place(&self) -> Option<Place> {
        match self {
            LogError::Format { place, .. } => Some(*place),
            LogError::Io { .. } | LogError::Open { .. } => None,
        }
    }

    /// True when the file simply stops early (as opposed to bytes that make no sense).
    pub fn is_truncation(&self) -> bool {
        matches!(
            self,
            LogError::Format {
                problem: Problem::Truncated { .. },
                ..
            }
        )
    }
}
