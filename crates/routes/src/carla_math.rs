//! CARLA's `carla.Location` holds single-precision floats and computes distances in single
//! precision. The planner compares such distances with the sampling resolution, and samples
//! land exactly 1 m from a lane end often enough that the last bit decides whether a point is
//! in the route, so the comparisons use the same arithmetic.

use priboot_map::Location;

/// `carla.Location.distance`: both points as f32, difference, squared length and square root
/// in f32.
pub(crate) fn carla_distance(a: &Location, b: &Location) -> f64 {
    let dx = b.x as f32 - a.x as f32;
    let dy = b.y as f32 - a.y as f32;
    let dz = b.z as f32 - a.z as f32;
    (dx * dx + dy * dy + dz * dz).sqrt() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_precision_decides_the_knife_edge() {
        // Two points 1 m apart in exact arithmetic whose f32 images are not.
        let a = Location::new(92.398483, 187.329697, 0.0);
        let b = Location::new(92.398323, 186.329681, 0.0);
        let d = carla_distance(&a, &b);
        assert!(d > 1.0 && d < 1.00002, "{d}");
        assert_eq!(carla_distance(&a, &a), 0.0);
    }
}
