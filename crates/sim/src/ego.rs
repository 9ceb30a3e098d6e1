//! The ego car: CARLA-style controls and a kinematic bicycle model with actuator limits.

use serde::{Deserialize, Serialize};

/// `carla.VehicleControl`: steer in [-1, 1] (positive turns right), throttle and brake in
/// [0, 1], hand brake, reverse gear.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Control {
    pub throttle: f64,
    pub steer: f64,
    pub brake: f64,
    pub hand_brake: bool,
    pub reverse: bool,
}

impl Control {
    /// Full stop request: throttle 0, brake 1.
    pub fn brake(brake: f64) -> Control {
        Control {
            brake,
            ..Control::default()
        }
    }

    /// The control clamped to CARLA's ranges (NaN becomes 0), as the server clamps it.
    pub fn clamped(self) -> Control {
        let c = |v: f64, lo: f64, hi: f64| if v.is_finite() { v.clamp(lo, hi) } else { 0.0 };
        Control {
            throttle: c(self.throttle, 0.0, 1.0),
            steer: c(self.steer, -1.0, 1.0),
            brake: c(self.brake, 0.0, 1.0),
            ..self
        }
    }
}

/// Physical parameters of the ego. Defaults: CARLA's `vehicle.lincoln.mkz_2020`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleParams {
    pub type_id: &'static str,
    /// Bounding-box half sizes (CARLA `bounding_box.extent`), metres.
    pub extent: [f64; 3],
    pub wheelbase_m: f64,
    /// Road-wheel angle at steer = 1 (CARLA's default wheel `max_steer_angle`).
    pub max_steer_deg: f64,
    /// Time constant of the steering actuator, seconds.
    pub steer_tau_s: f64,
    /// Acceleration at full throttle from rest, m/s^2.
    pub max_accel_mps2: f64,
    /// Top speed (acceleration fades to 0 there), m/s.
    pub top_speed_mps: f64,
    /// Deceleration at brake = 1, m/s^2.
    pub max_brake_mps2: f64,
    /// Deceleration from the hand brake, m/s^2.
    pub hand_brake_mps2: f64,
    /// Rolling resistance plus engine braking at zero throttle, m/s^2.
    pub coast_decel_mps2: f64,
    /// Aerodynamic drag coefficient: decel = k v^2.
    pub drag_per_m: f64,
}

impl VehicleParams {
    /// `vehicle.lincoln.mkz_2020`, the Leaderboard's ego (extent as CARLA 0.9.1x reports it).
    pub const MKZ_2020: VehicleParams = VehicleParams {
        type_id: "vehicle.lincoln.mkz_2020",
        extent: [2.4508, 1.0641, 0.7553],
        wheelbase_m: 2.85,
        max_steer_deg: 70.0,
        steer_tau_s: 0.1,
        max_accel_mps2: 4.0,
        top_speed_mps: 55.0,
        max_brake_mps2: 9.0,
        hand_brake_mps2: 6.0,
        coast_decel_mps2: 0.25,
        drag_per_m: 0.0004,
    };
}

/// The ego's kinematic state (CARLA frame; yaw in degrees; `speed_mps` signed along the
/// heading, negative in reverse).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoState {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw_deg: f64,
    pub speed_mps: f64,
    /// Current road-wheel angle, degrees (positive right).
    pub steer_angle_deg: f64,
    /// Longitudinal acceleration of the last step, m/s^2.
    pub accel_mps2: f64,
    /// Yaw rate of the last step, deg/s.
    pub yaw_rate_dps: f64,
    /// The control applied last.
    pub control: Control,
}

impl EgoState {
    pub fn at(x: f64, y: f64, z: f64, yaw_deg: f64) -> EgoState {
        EgoState {
            x,
            y,
            z,
            yaw_deg,
            speed_mps: 0.0,
            steer_angle_deg: 0.0,
            accel_mps2: 0.0,
            yaw_rate_dps: 0.0,
            control: Control::default(),
        }
    }

    /// World-frame velocity (vx, vy), m/s.
    pub fn velocity(&self) -> (f64, f64) {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        (self.speed_mps * c, self.speed_mps * s)
    }

    /// One step of the kinematic bicycle (reference point: the box centre, half the
    /// wheelbase to each axle) under `control`, `dt` seconds.
    pub fn step(&mut self, p: &VehicleParams, control: Control, dt: f64) {
        let u = control.clamped();
        // Steering: first-order actuator towards the commanded road-wheel angle.
        let target = u.steer * p.max_steer_deg;
        let k = (dt / p.steer_tau_s.max(dt)).min(1.0);
        self.steer_angle_deg += (target - self.steer_angle_deg) * k;

        // Longitudinal: drive force in the gear's direction, resistances against motion.
        let v = self.speed_mps;
        let dir = if u.reverse { -1.0 } else { 1.0 };
        let fade = (1.0 - v.abs() / p.top_speed_mps).max(0.0);
        let drive = dir * u.throttle * p.max_accel_mps2 * fade;
        let mut resist = p.drag_per_m * v * v + u.brake * p.max_brake_mps2;
        if u.hand_brake {
            resist += p.hand_brake_mps2;
        }
        if u.throttle < 0.05 {
            resist += p.coast_decel_mps2;
        }
        let mut v_new = v + drive * dt;
        // Resistances never reverse the motion.
        let dv = resist * dt;
        if v_new > 0.0 {
            v_new = (v_new - dv).max(0.0);
        } else if v_new < 0.0 {
            v_new = (v_new + dv).min(0.0);
        }
        self.accel_mps2 = (v_new - v) / dt;
        let v_mid = 0.5 * (v + v_new);

        // Lateral: slip angle at the centre, lr = L / 2.
        let delta = self.steer_angle_deg.to_radians();
        let beta = (0.5 * delta.tan()).atan();
        let yaw = self.yaw_deg.to_radians();
        let yaw_rate = v_mid / (0.5 * p.wheelbase_m) * beta.sin();
        let heading = yaw + beta + 0.5 * yaw_rate * dt;
        self.x += v_mid * heading.cos() * dt;
        self.y += v_mid * heading.sin() * dt;
        self.yaw_deg = wrap_deg(self.yaw_deg + yaw_rate.to_degrees() * dt);
        self.yaw_rate_dps = yaw_rate.to_degrees();
        self.speed_mps = v_new;
        self.control = u;
    }
}

/// Yaw wrapped to (-180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.05;

    #[test]
    fn throttle_accelerates_and_brake_stops_without_reversing() {
        let p = VehicleParams::MKZ_2020;
        let mut e = EgoState::at(0.0, 0.0, 0.0, 0.0);
        for _ in 0..100 {
            e.step(
                &p,
                Control {
                    throttle: 1.0,
                    ..Control::default()
                },
                DT,
            );
        }
        assert!(e.speed_mps > 15.0, "{}", e.speed_mps);
        assert!(e.y.abs() < 1e-9 && e.x > 40.0, "{e:?}");
        for _ in 0..100 {
            e.step(&p, Control::brake(1.0), DT);
        }
        assert_eq!(e.speed_mps, 0.0);
    }

    #[test]
    fn positive_steer_turns_right_towards_positive_yaw() {
        let p = VehicleParams::MKZ_2020;
        let mut e = EgoState::at(0.0, 0.0, 0.0, 0.0);
        e.speed_mps = 5.0;
        for _ in 0..20 {
            e.step(
                &p,
                Control {
                    throttle: 0.3,
                    steer: 0.3,
                    ..Control::default()
                },
                DT,
            );
        }
        // Right of +x in CARLA's left-handed frame is +y.
        assert!(e.yaw_deg > 10.0 && e.y > 0.0, "{e:?}");
    }

    #[test]
    fn reverse_gear_drives_backwards() {
        let p = VehicleParams::MKZ_2020;
        let mut e = EgoState::at(0.0, 0.0, 0.0, 0.0);
        for _ in 0..40 {
            e.step(
                &p,
                Control {
                    throttle: 0.5,
                    reverse: true,
                    ..Control::default()
                },
                DT,
            );
        }
        assert!(e.speed_mps < -1.0 && e.x < -1.0);
    }
}
