//! Errors of the map loader: every one names the file, and for XML the element and line.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum MapError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: malformed XML: {message}")]
    Xml { file: String, message: String },
    /// A problem with one element: `line` is 1-based in the source text.
    #[error("{file}:{line}: <{element}>: {message}")]
    Element {
        file: String,
        line: u32,
        element: String,
        message: String,
    },
}
