//! One module per Leaderboard 2.0 criterion (scenario_runner `atomic_criteria.py`,
//! branch leaderboard-2.0, and `timer.py` for the route timeout).

pub mod actor_blocked;
pub mod collision;
pub mod in_route;
pub mod min_speed;
pub mod outside_route_lanes;
pub mod red_light;
pub mod route_completion;
pub mod route_timeout;
pub mod scenario_timeout;
pub mod stop_sign;
pub mod yield_emergency;
