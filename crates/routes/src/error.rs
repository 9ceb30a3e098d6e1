//! Errors of route-file parsing. Every variant names the file; XML problems also name the
//! element and its 1-based line, so a user can jump straight to the culprit.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RouteFileError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: malformed XML at line {line}, column {column}: {message}")]
    Xml {
        file: PathBuf,
        line: u32,
        column: u32,
        message: String,
    },
    #[error("{file}: line {line}: <{element}> lacks the required attribute `{attribute}`")]
    MissingAttribute {
        file: PathBuf,
        line: u32,
        element: String,
        attribute: String,
    },
    #[error("{file}: line {line}: <{element} {attribute}=\"{value}\">: not a number")]
    NotANumber {
        file: PathBuf,
        line: u32,
        element: String,
        attribute: String,
        value: String,
    },
    #[error("{file}: line {line}: <{element}>: {message}")]
    Structure {
        file: PathBuf,
        line: u32,
        element: String,
        message: String,
    },
}
