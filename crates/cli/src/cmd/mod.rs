pub mod bev;
pub mod eval;
pub mod import;
pub mod log;
pub mod map;
pub mod model;
pub mod routes;
pub mod score;
