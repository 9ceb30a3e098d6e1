//! Small vector helpers in CARLA's world frame (left-handed, yaw in degrees).

use priboot_map::{Location, Transform};

pub(crate) fn sub(a: &Location, b: &Location) -> Location {
    Location::new(a.x - b.x, a.y - b.y, a.z - b.z)
}

pub(crate) fn dot(a: &Location, b: &Location) -> f64 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// Horizontal speed, as `CarlaDataProvider.get_velocity` reports it (vz ignored).
pub fn horizontal_speed(velocity: &Location) -> f64 {
    velocity.x.hypot(velocity.y)
}

/// `Location.distance` as libcarla computes it: single-precision coordinates and
/// arithmetic, returned to Python as a double. Route lengths summed from these match the
/// Leaderboard's to the last printed decimal more often than a double-precision sum.
pub fn carla_distance(a: &Location, b: &Location) -> f64 {
    let dx = a.x as f32 - b.x as f32;
    let dy = a.y as f32 - b.y as f32;
    let dz = a.z as f32 - b.z as f32;
    (dx * dx + dy * dy + dz * dz).sqrt() as f64
}

/// scenario_runner's `rotate_point`: rotates (x, y) by `yaw_deg` about z.
pub(crate) fn rotate_yaw(x: f64, y: f64, yaw_deg: f64) -> (f64, f64) {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    (c * x - s * y, s * x + c * y)
}

/// `carla.Transform.transform(point)`: local point to world (UE4 rotation order).
pub fn transform_point(t: &Transform, p: &Location) -> Location {
    let (sy, cy) = t.rotation.yaw.to_radians().sin_cos();
    let (sp, cp) = t.rotation.pitch.to_radians().sin_cos();
    let (sr, cr) = t.rotation.roll.to_radians().sin_cos();
    let l = &t.location;
    Location::new(
        p.x * (cp * cy) + p.y * (cy * sp * sr - sy * cr) + p.z * (-cy * sp * cr - sy * sr) + l.x,
        p.x * (cp * sy) + p.y * (sy * sp * sr + cy * cr) + p.z * (-sy * sp * cr + cy * sr) + l.y,
        p.x * sp + p.y * (-cp * sr) + p.z * (cp * cr) + l.z,
    )
}

/// Inverse of [`transform_point`]: world point to the transform's local frame.
pub fn inverse_transform_point(t: &Transform, p: &Location) -> Location {
    // The rotation matrix is orthonormal: its transpose is its inverse.
    let (sy, cy) = t.rotation.yaw.to_radians().sin_cos();
    let (sp, cp) = t.rotation.pitch.to_radians().sin_cos();
    let (sr, cr) = t.rotation.roll.to_radians().sin_cos();
    let d = sub(p, &t.location);
    Location::new(
        d.x * (cp * cy) + d.y * (cp * sy) + d.z * sp,
        d.x * (cy * sp * sr - sy * cr) + d.y * (sy * sp * sr + cy * cr) + d.z * (-cp * sr),
        d.x * (-cy * sp * cr - sy * sr) + d.y * (-sy * sp * cr + cy * sr) + d.z * (cp * cr),
    )
}

fn orient(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

fn on_segment(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> bool {
    p.0 >= a.0.min(b.0) && p.0 <= a.0.max(b.0) && p.1 >= a.1.min(b.1) && p.1 <= a.1.max(b.1)
}

/// Do two closed 2-D segments share a point? (shapely's `intersection` is non-empty,
/// touching and collinear overlap included.)
pub(crate) fn segments_intersect_2d(
    a0: (f64, f64),
    a1: (f64, f64),
    b0: (f64, f64),
    b1: (f64, f64),
) -> bool {
    let d1 = orient(b0, b1, a0);
    let d2 = orient(b0, b1, a1);
    let d3 = orient(a0, a1, b0);
    let d4 = orient(a0, a1, b1);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(b0, b1, a0))
        || (d2 == 0.0 && on_segment(b0, b1, a1))
        || (d3 == 0.0 && on_segment(a0, a1, b0))
        || (d4 == 0.0 && on_segment(a0, a1, b1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_map::Rotation;

    #[test]
    fn transform_round_trips_and_matches_yaw_rotation() {
        let t = Transform {
            location: Location::new(10.0, -5.0, 1.0),
            rotation: Rotation {
                pitch: 3.0,
                yaw: 120.0,
                roll: -2.0,
            },
        };
        let p = Location::new(1.5, -0.5, 2.0);
        let w = transform_point(&t, &p);
        let back = inverse_transform_point(&t, &w);
        assert!(p.distance(&back) < 1e-9, "{back:?}");
        // Yaw only: x axis goes along the forward vector, y to its right.
        let flat = Transform {
            rotation: Rotation {
                pitch: 0.0,
                yaw: 90.0,
                roll: 0.0,
            },
            ..t
        };
        let w = transform_point(&flat, &Location::new(2.0, 1.0, 0.0));
        assert!(
            (w.x - 9.0).abs() < 1e-9 && (w.y - -3.0).abs() < 1e-9,
            "{w:?}"
        );
        let (x, y) = rotate_yaw(2.0, 1.0, 90.0);
        assert!((x - -1.0).abs() < 1e-12 && (y - 2.0).abs() < 1e-12);
    }

    #[test]
    fn segment_intersection_counts_touching() {
        assert!(segments_intersect_2d(
            (0.0, 0.0),
            (2.0, 0.0),
            (1.0, -1.0),
            (1.0, 1.0)
        ));
        assert!(segments_intersect_2d(
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, -1.0),
            (1.0, 1.0)
        ));
        assert!(!segments_intersect_2d(
            (0.0, 0.0),
            (0.9, 0.0),
            (1.0, -1.0),
            (1.0, 1.0)
        ));
        assert!(segments_intersect_2d(
            (0.0, 0.0),
            (2.0, 0.0),
            (1.0, 0.0),
            (3.0, 0.0)
        ));
        assert!(!segments_intersect_2d(
            (0.0, 0.0),
            (2.0, 0.0),
            (0.0, 1.0),
            (2.0, 1.0)
        ));
    }

    #[test]
    fn carla_distance_is_single_precision() {
        let a = Location::new(1000.123456789, 0.0, 0.0);
        let b = Location::new(0.0, 0.0, 0.0);
        let d = carla_distance(&a, &b);
        assert_eq!(d, 1000.123456789f64 as f32 as f64);
        assert!((d - 1000.123456789).abs() > 1e-7);
    }
}
