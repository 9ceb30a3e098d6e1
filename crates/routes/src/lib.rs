//! Route files (Leaderboard 2.0 / Bench2Drive XML) and route planning (in progress).
