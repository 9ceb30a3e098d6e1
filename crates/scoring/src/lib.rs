//! Leaderboard 2.0 scoring (in progress).
