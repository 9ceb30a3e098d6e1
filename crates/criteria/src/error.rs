use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum CriteriaError {
    #[error("route has {points} point(s); the criteria need at least 2")]
    RouteTooShort { points: usize },
    #[error("route point {index} has a non-finite coordinate or angle")]
    NonFiniteRoutePoint { index: usize },
    #[error("route has zero length (all points coincide)")]
    ZeroLengthRoute,
    #[error("unknown criteria preset `{0}` (expected lb2.0, priboot or bench2drive)")]
    UnknownPreset(String),
    #[error("duplicate {kind} id {id}")]
    DuplicateSignalId { kind: &'static str, id: u64 },
}
