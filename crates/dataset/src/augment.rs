//! Pose augmentation: the sample is seen from an ego moved sideways, forwards or turned,
//! while the targets stay the demonstrator's (world-fixed) future positions, so they lead
//! back to its path: the recovery PRIBOOT cannot learn from clean demonstrations alone.
//!
//! Ranges (`docs/dataset.md` gives the reasoning): the original's config says `aug_prob
//! 0.5, aug_dx 5, aug_dy 1, aug_r 10` without units; read in CARLA's ego frame (x forward,
//! y right) as metres and degrees: up to ±5 m along the heading, ±1 m sideways, ±10° of
//! yaw, each drawn uniformly and each applied with probability 0.5.

use crate::index::LogIndex;
use priboot_snapshot::{Pose, Vec3, WorldSnapshot};
use rand::Rng;

/// How shifts are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AugmentConfig {
    /// Probability of each of the three components, independently (0.5).
    pub probability: f64,
    /// Lateral shift range, metres: uniform in [−r, r] (1.0).
    pub lateral_m: f64,
    /// Longitudinal shift range, metres (5.0).
    pub longitudinal_m: f64,
    /// Yaw rotation range, degrees (10.0).
    pub yaw_deg: f64,
}

impl Default for AugmentConfig {
    fn default() -> Self {
        AugmentConfig {
            probability: 0.5,
            lateral_m: 1.0,
            longitudinal_m: 5.0,
            yaw_deg: 10.0,
        }
    }
}

/// A change of the ego's pose, in its own frame: `longitudinal_m` forward, `lateral_m` to
/// the right, then `yaw_deg` clockwise seen from above (CARLA's yaw direction).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PoseShift {
    pub longitudinal_m: f64,
    pub lateral_m: f64,
    pub yaw_deg: f64,
}

impl PoseShift {
    pub const NONE: PoseShift = PoseShift {
        longitudinal_m: 0.0,
        lateral_m: 0.0,
        yaw_deg: 0.0,
    };

    /// Draws a shift. Always consumes the same random values, whichever components apply.
    pub fn draw<R: Rng>(cfg: &AugmentConfig, rng: &mut R) -> PoseShift {
        let mut one = |range: f64| {
            let on = rng.gen_bool(cfg.probability.clamp(0.0, 1.0));
            let u: f64 = rng.gen_range(-1.0..=1.0);
            if on {
                u * range
            } else {
                0.0
            }
        };
        let lateral_m = one(cfg.lateral_m);
        let longitudinal_m = one(cfg.longitudinal_m);
        let yaw_deg = one(cfg.yaw_deg);
        PoseShift {
            longitudinal_m,
            lateral_m,
            yaw_deg,
        }
    }

    pub fn is_none(&self) -> bool {
        *self == PoseShift::NONE
    }

    /// The shifted pose. With no shift the pose comes back bit for bit.
    pub fn apply(&self, pose: &Pose) -> Pose {
        if self.is_none() {
            return *pose;
        }
        let (x, y) = pose.to_world_2d(self.longitudinal_m, self.lateral_m);
        Pose {
            location: Vec3::new(x, y, pose.location.z),
            yaw_deg: pose.yaw_deg + self.yaw_deg,
            ..*pose
        }
    }
}

/// Turns a world-frame ground vector by `deg` (CARLA's yaw sense).
fn rotate(v: Vec3, deg: f64) -> Vec3 {
    let (s, c) = deg.to_radians().sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// Moves the ego of `snap` (frame position `pos` of `log`) by `shift`: the ego box, its
/// velocity arrow (turned with it) and the route, which is cut again where the moved ego
/// stands (as the agent wrapper cuts it), so neither a gap nor a tail behind the ego tells
/// the network that the pose was moved.
pub fn shift_snapshot(snap: &mut WorldSnapshot, log: &LogIndex, pos: usize, shift: &PoseShift) {
    if shift.is_none() {
        return;
    }
    snap.ego.pose = shift.apply(&snap.ego.pose);
    snap.ego.velocity = rotate(snap.ego.velocity, shift.yaw_deg);
    let info = &log.frames[pos];
    if let Some(start) = info.route_start {
        let route = &log.header.route;
        let head = recut(route, start as usize, &snap.ego.pose.location);
        let end = (head + info.route_len as usize).min(route.len());
        snap.route.clear();
        snap.route
            .extend(route[head..end].iter().map(|p| p.location()));
    }
}

/// The route head for an ego at `ego`, starting from the logged head `start`: forward
/// while the ego is past the segment (dot(ego − p_i, p_{i+1} − p_i) > 0, the wrapper's
/// test), backward while it is not yet past the previous one. Bounded by the largest
/// shift (a few metres at 1 m spacing).
fn recut(route: &[priboot_drivelog::RoutePoint], start: usize, ego: &Vec3) -> usize {
    const MAX_MOVE: usize = 30;
    let past = |i: usize| {
        let (a, b) = (&route[i], &route[i + 1]);
        (ego.x - a.x) * (b.x - a.x) + (ego.y - a.y) * (b.y - a.y) + (ego.z - a.z) * (b.z - a.z)
            > 0.0
    };
    let mut h = start.min(route.len().saturating_sub(1));
    let mut moved = 0;
    while moved < MAX_MOVE && h + 1 < route.len() && past(h) {
        h += 1;
        moved += 1;
    }
    if moved == 0 {
        while moved < MAX_MOVE && h > 0 && !past(h - 1) {
            h -= 1;
            moved += 1;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn shift_moves_in_the_ego_frame() {
        // Heading +y (yaw 90): forward is +y, right is −x in CARLA's left-handed frame.
        let p = Pose::flat(10.0, 20.0, 90.0);
        let s = PoseShift {
            longitudinal_m: 2.0,
            lateral_m: 1.0,
            yaw_deg: 5.0,
        };
        let q = s.apply(&p);
        assert!((q.location.x - 9.0).abs() < 1e-12, "{q:?}");
        assert!((q.location.y - 22.0).abs() < 1e-12, "{q:?}");
        assert_eq!(q.yaw_deg, 95.0);
        // The old ego position is behind and to the left of the new one.
        let (x, y) = q.to_local_2d(10.0, 20.0);
        assert!(x < 0.0 && y < 0.0, "({x}, {y})");
        assert_eq!(PoseShift::NONE.apply(&p), p);
    }

    #[test]
    fn draws_follow_probability_and_ranges() {
        let cfg = AugmentConfig::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let n = 4000;
        let (mut lat, mut lon, mut yaw) = (0, 0, 0);
        for _ in 0..n {
            let s = PoseShift::draw(&cfg, &mut rng);
            assert!(s.lateral_m.abs() <= 1.0 && s.longitudinal_m.abs() <= 5.0);
            assert!(s.yaw_deg.abs() <= 10.0);
            lat += (s.lateral_m != 0.0) as usize;
            lon += (s.longitudinal_m != 0.0) as usize;
            yaw += (s.yaw_deg != 0.0) as usize;
        }
        for k in [lat, lon, yaw] {
            let f = k as f64 / n as f64;
            assert!((f - 0.5).abs() < 0.04, "applied in {f} of draws");
        }
    }
}
