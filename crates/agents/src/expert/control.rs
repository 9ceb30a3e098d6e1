//! Low-level control: pure pursuit for the steering, and the inverse of the simulator's
//! longitudinal model for throttle and brake.

use priboot_sim::VehicleParams;

/// Steering towards `target` (world x, y) from the ego centre (x, y, yaw in radians) with
/// pure pursuit, converted through the centre-referenced kinematic bicycle
/// (beta = atan(tan(delta) / 2), curvature = 2 sin(beta) / wheelbase).
pub fn pure_pursuit(p: &VehicleParams, ego: [f64; 3], target: [f64; 2]) -> f64 {
    let (dx, dy) = (target[0] - ego[0], target[1] - ego[1]);
    let (s, c) = ego[2].sin_cos();
    let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
    let ld2 = (lx * lx + ly * ly).max(1e-6);
    // Curvature of the circle through the centre, tangent to the heading, and the target.
    let kappa = 2.0 * ly / ld2;
    let sin_beta = (kappa * 0.5 * p.wheelbase_m).clamp(-0.99, 0.99);
    let delta = (2.0 * sin_beta.asin().tan()).atan();
    (delta.to_degrees() / p.max_steer_deg).clamp(-1.0, 1.0)
}

/// Throttle / brake that give acceleration `accel` (m/s^2) at speed `v` under the
/// simulator's model (drive = throttle x max accel x fade; drag, coasting and brake
/// resistances). `hold` keeps the car at rest with full brake.
pub fn longitudinal(p: &VehicleParams, v: f64, accel: f64, hold: bool) -> (f64, f64) {
    if hold {
        return (0.0, 1.0);
    }
    let drag = p.drag_per_m * v * v;
    let fade = (1.0 - v.abs() / p.top_speed_mps).max(0.05);
    let throttle = (accel + drag) / (p.max_accel_mps2 * fade);
    if throttle >= 0.05 {
        return (throttle.min(1.0), 0.0);
    }
    // Coasting adds its own deceleration below 5 % throttle.
    let need = -accel - drag - p.coast_decel_mps2;
    if need <= 0.0 {
        // Asked for less deceleration than coasting gives: coast (the nearest we can do).
        return (0.0, 0.0);
    }
    (0.0, (need / p.max_brake_mps2).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_sim::{Control, EgoState};

    #[test]
    fn the_inverse_model_gives_the_asked_acceleration() {
        let p = VehicleParams::MKZ_2020;
        for (v, a) in [(5.0, 1.5), (10.0, -3.0), (8.0, 0.0), (2.0, -6.0)] {
            let (throttle, brake) = longitudinal(&p, v, a, false);
            let mut e = EgoState::at(0.0, 0.0, 0.0, 0.0);
            e.speed_mps = v;
            e.step(
                &p,
                Control {
                    throttle,
                    brake,
                    ..Control::default()
                },
                0.05,
            );
            assert!(
                (e.accel_mps2 - a).abs() < 0.3,
                "v {v} a {a}: {}",
                e.accel_mps2
            );
        }
    }

    #[test]
    fn pure_pursuit_steers_towards_the_target_side() {
        let p = VehicleParams::MKZ_2020;
        assert!(
            pure_pursuit(&p, [0.0, 0.0, 0.0], [8.0, 1.0]) > 0.0,
            "right is +y"
        );
        assert!(pure_pursuit(&p, [0.0, 0.0, 0.0], [8.0, -1.0]) < 0.0);
        assert_eq!(pure_pursuit(&p, [0.0, 0.0, 0.0], [8.0, 0.0]), 0.0);
    }
}
