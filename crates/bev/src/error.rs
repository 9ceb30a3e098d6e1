use thiserror::Error;

#[derive(Debug, Error)]
pub enum BevError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: cannot write PNG: {message}")]
    Png { file: String, message: String },
}
