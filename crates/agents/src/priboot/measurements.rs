//! The 11-value measurement vector (facts §3), in the same order and normalisation as
//! `priboot-model`'s `Measurements::to_vector` and the dataset's training samples:
//! [speed / 33.33, speed limit (km/h) / 120, block time / 20 s (unclipped), target point
//! x, y (ego frame, metres), one-hot command (LEFT, RIGHT, STRAIGHT, LANEFOLLOW,
//! CHANGELANELEFT, CHANGELANERIGHT)].

use priboot_sim::agent::command_index;
use priboot_sim::Observation;

/// 120 km/h in m/s: the speed normaliser.
pub const MAXIMUM_VELOCITY_MPS: f64 = 120.0 / 3.6;
/// Block-time normaliser, seconds.
pub const MAXIMUM_BLOCK_TIME_S: f64 = 20.0;

/// The vector from its raw quantities; `command` is the one-hot index (`command_index`).
pub fn measurement_vector_from(
    speed_mps: f64,
    speed_limit_kmh: f64,
    block_time_s: f64,
    target_point: [f64; 2],
    command: usize,
) -> [f32; 11] {
    let mut v = [0f32; 11];
    v[0] = (speed_mps / MAXIMUM_VELOCITY_MPS) as f32;
    v[1] = (speed_limit_kmh / 3.6 / MAXIMUM_VELOCITY_MPS) as f32;
    v[2] = (block_time_s / MAXIMUM_BLOCK_TIME_S) as f32;
    v[3] = target_point[0] as f32;
    v[4] = target_point[1] as f32;
    v[5 + command.min(5)] = 1.0;
    v
}

/// The vector the agent feeds the network at this tick (the finite-difference speed).
pub fn measurement_vector(obs: &Observation<'_>) -> [f32; 11] {
    measurement_vector_from(
        obs.speed_mps,
        obs.speed_limit_kmh,
        obs.block_time_s,
        obs.target_point,
        command_index(obs.command),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_like_the_model_crate() {
        let v = measurement_vector_from(10.0, 60.0, 30.0, [28.0, -1.5], 3);
        assert!((v[0] - 0.3).abs() < 1e-6);
        assert!((v[1] - 0.5).abs() < 1e-6);
        assert!((v[2] - 1.5).abs() < 1e-6, "block time is not clipped");
        assert_eq!((v[3], v[4]), (28.0, -1.5));
        assert_eq!(&v[5..], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    }
}
