//! `priboot-criteria`: Leaderboard 2.0's route criteria, the referee of the closed-loop
//! simulator. Work in progress.
