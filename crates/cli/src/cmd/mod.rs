pub mod bev;
pub mod log;
pub mod map;
pub mod routes;
pub mod score;
