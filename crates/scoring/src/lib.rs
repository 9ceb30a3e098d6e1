//! Leaderboard 2.0 scoring and the PRIBOOT paper's Infraction Rate Score (IRS).
//!
//! Read results JSON ([`load_results`]), merge shards ([`merge()`]), recompute every route's
//! RC/IP/DS/IRS under a [`PenaltyPreset`] and aggregate them exactly as the Leaderboard's
//! statistics manager does ([`score_global`]); write the Leaderboard's layout back
//! ([`write_results`]) or print the paper's table ([`report`]).
//!
//! IRS decisions (the paper defines IRS = RC · Π_i exp(−λ · (n_i / L) · (1 − p_i)), λ = 4):
//! - L is the route's length in km (`meta.route_length` / 1000), floored at 1 m;
//! - each event is one factor with its own penalty: a min-speed event at p % contributes
//!   1 − p_i = 0.3 · (1 − p/100), the off-road event contributes its fraction p/100;
//! - route-ending events (deviation, blocked, route timeout) have no factor, as in DS;
//! - the global IRS is the mean of per-route IRS over the planned routes, like DS.

pub mod error;
pub mod infraction;
pub mod load;
pub mod merge;
pub mod messages;
pub mod penalties;
pub mod report;
pub mod results;
pub mod score;

pub use error::ScoringError;
pub use infraction::InfractionKind;
pub use load::{load_results, parse_results, Layout, LoadedResults};
pub use merge::{merge, write_results, Evaluation};
pub use penalties::{Event, PenaltyPreset};
pub use report::OutputFormat;
pub use results::ResultsFile;
pub use score::{score_global, score_route, GlobalScore, RouteScore, ScoringRules, DEFAULT_LAMBDA};
