//! Resampling to 20 Hz: poses between two recorder frames are interpolated (positions
//! linearly, angles along the shorter way round); velocities are the recorded ones,
//! interpolated, or derived from the two poses where the file has none.

use super::keyframe::{KeyActor, KeyFrame};
use priboot_snapshot::{ActorState, Pose, Vec3};

/// Faster than this between two recorder frames is a teleport (respawn, scenario setup),
/// not motion: no interpolation across it, and no velocity derived from it.
pub const TELEPORT_MPS: f64 = 40.0;

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn lerp3(a: Vec3, b: Vec3, t: f64) -> Vec3 {
    Vec3::new(lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t))
}

/// Angle between `a` and `b` (degrees) along the shorter way round, at fraction `t`.
pub fn lerp_angle_deg(a: f64, b: f64, t: f64) -> f64 {
    let d = (b - a + 180.0).rem_euclid(360.0) - 180.0;
    a + d * t
}

fn state(
    k: &KeyActor,
    location: Vec3,
    yaw: f64,
    pitch: f64,
    roll: f64,
    velocity: Vec3,
) -> ActorState {
    ActorState {
        id: k.id,
        class: k.class,
        type_id: k.type_id.clone(),
        pose: Pose {
            location,
            yaw_deg: yaw,
            pitch_deg: pitch,
            roll_deg: roll,
        },
        extent: k.extent,
        velocity,
    }
}

/// One actor at fraction `t` between its pose in `a` (if it existed then) and in `b`,
/// `dt` seconds apart. Also says whether the velocity was derived.
pub fn actor_at(a: Option<&KeyActor>, b: &KeyActor, t: f64, dt: f64) -> (ActorState, bool) {
    let Some(a) = a else {
        return (
            state(
                b,
                b.location,
                b.yaw_deg,
                b.pitch_deg,
                b.roll_deg,
                b.velocity.unwrap_or_default(),
            ),
            b.velocity.is_none(),
        );
    };
    let d = Vec3::new(
        b.location.x - a.location.x,
        b.location.y - a.location.y,
        b.location.z - a.location.z,
    );
    let dist = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let teleport = dt <= 0.0 || dist > TELEPORT_MPS * dt;
    if teleport {
        let k = if t < 0.5 { a } else { b };
        return (
            state(
                k,
                k.location,
                k.yaw_deg,
                k.pitch_deg,
                k.roll_deg,
                k.velocity.unwrap_or_default(),
            ),
            k.velocity.is_none(),
        );
    }
    let (velocity, derived) = match (a.velocity, b.velocity) {
        (Some(va), Some(vb)) => (lerp3(va, vb, t), false),
        (_, Some(v)) | (Some(v), _) => (v, false),
        (None, None) => (Vec3::new(d.x / dt, d.y / dt, d.z / dt), true),
    };
    (
        state(
            b,
            lerp3(a.location, b.location, t),
            lerp_angle_deg(a.yaw_deg, b.yaw_deg, t),
            lerp_angle_deg(a.pitch_deg, b.pitch_deg, t),
            lerp_angle_deg(a.roll_deg, b.roll_deg, t),
            velocity,
        ),
        derived,
    )
}

/// The actors of `b` at fraction `t` after `a` (both sorted by id); actors gone in `b` are
/// gone. Returns the actors and how many velocities were derived.
pub fn actors_at(a: &KeyFrame, b: &KeyFrame, t: f64) -> (Vec<ActorState>, usize) {
    let dt = b.time_s - a.time_s;
    let mut out = Vec::with_capacity(b.actors.len());
    let mut derived = 0;
    let mut i = 0;
    for kb in &b.actors {
        while i < a.actors.len() && a.actors[i].id < kb.id {
            i += 1;
        }
        let ka = a.actors.get(i).filter(|k| k.id == kb.id);
        let (s, d) = actor_at(ka, kb, t, dt);
        derived += d as usize;
        out.push(s);
    }
    (out, derived)
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_snapshot::ActorClass;

    fn ka(x: f64, yaw: f64, v: Option<Vec3>) -> KeyActor {
        KeyActor {
            id: 5,
            class: ActorClass::Vehicle,
            type_id: "vehicle.audi.a2".into(),
            location: Vec3::new(x, 2.0, 0.0),
            yaw_deg: yaw,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            extent: Vec3::new(2.0, 1.0, 0.7),
            velocity: v,
        }
    }

    #[test]
    fn angles_take_the_short_way() {
        assert!((lerp_angle_deg(170.0, -170.0, 0.5) - 180.0).abs() < 1e-9);
        assert!((lerp_angle_deg(-170.0, 170.0, 0.25) - (-175.0)).abs() < 1e-9);
        assert!((lerp_angle_deg(10.0, 30.0, 0.5) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn poses_interpolate_and_velocities_are_derived_without_kinematics() {
        let (s, derived) = actor_at(Some(&ka(0.0, 0.0, None)), &ka(1.0, 10.0, None), 0.25, 0.1);
        assert!(derived);
        assert!((s.pose.location.x - 0.25).abs() < 1e-12);
        assert!((s.pose.yaw_deg - 2.5).abs() < 1e-12);
        assert!((s.velocity.x - 10.0).abs() < 1e-9 && s.velocity.y.abs() < 1e-12);
        // Recorded velocities win.
        let v = Some(Vec3::new(3.0, 0.0, 0.0));
        let (s, derived) = actor_at(Some(&ka(0.0, 0.0, v)), &ka(1.0, 0.0, v), 0.5, 0.1);
        assert!(!derived && s.velocity.x == 3.0);
    }

    #[test]
    fn teleports_are_not_interpolated() {
        let (s, _) = actor_at(Some(&ka(0.0, 0.0, None)), &ka(500.0, 0.0, None), 0.3, 0.05);
        assert_eq!(s.pose.location.x, 0.0);
        assert_eq!(s.velocity.x, 0.0);
        let (s, _) = actor_at(Some(&ka(0.0, 0.0, None)), &ka(500.0, 0.0, None), 0.7, 0.05);
        assert_eq!(s.pose.location.x, 500.0);
    }
}
