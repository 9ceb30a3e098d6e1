//! The route of an imported recording: there is no planned route in a recorder file, so
//! the route is the path the hero drove, 1 m apart, with road options from the map
//! (LEFT/RIGHT/STRAIGHT through junctions by the heading change, LANEFOLLOW elsewhere).

use crate::schema::{RoadOption, RoutePoint};
use priboot_map::{LaneType, Location, Map};
use priboot_snapshot::{Pose, Vec3};

/// Route point spacing, metres.
pub const ROUTE_STEP_M: f64 = 1.0;
/// Route points ahead of the ego kept in each snapshot (the BEV draws 150).
pub const ROUTE_AHEAD: usize = 150;
/// The target point is this many route points ahead of the ego's.
pub const TARGET_AHEAD: usize = 10;
/// A junction crossing that turns less than this (degrees) is STRAIGHT.
const STRAIGHT_DEG: f64 = 30.0;

/// Points of `path` resampled every `step` metres along it (first and last kept).
pub fn resample_path(path: &[Vec3], step: f64) -> Vec<Vec3> {
    let mut out = Vec::new();
    let Some(&first) = path.first() else {
        return out;
    };
    out.push(first);
    let mut carry = 0.0; // distance walked since the last emitted point
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.x - a.x).hypot(b.y - a.y);
        if len < 1e-9 {
            continue;
        }
        let mut s = step - carry;
        while s <= len {
            let t = s / len;
            out.push(Vec3::new(
                a.x + (b.x - a.x) * t,
                a.y + (b.y - a.y) * t,
                a.z + (b.z - a.z) * t,
            ));
            s += step;
        }
        carry = len - (s - step);
    }
    let last = *path.last().expect("non-empty");
    if out
        .last()
        .is_some_and(|l| (l.x - last.x).hypot(l.y - last.y) > 1e-6)
    {
        out.push(last);
    }
    out
}

/// Road options of route points: junction runs get the turn they make.
pub fn road_options(map: &Map, points: &[Vec3]) -> Vec<i8> {
    let wps: Vec<_> = points
        .iter()
        .map(|p| map.get_waypoint(Location::new(p.x, p.y, p.z), true, LaneType::DRIVING))
        .collect();
    let mut opts = vec![RoadOption::LaneFollow.value(); points.len()];
    let mut i = 0;
    while i < wps.len() {
        if !wps[i].is_some_and(|w| w.is_junction) {
            i += 1;
            continue;
        }
        let start = i;
        while i < wps.len() && wps[i].is_some_and(|w| w.is_junction) {
            i += 1;
        }
        // Heading of the path before and after the junction run.
        let heading = |a: usize, b: usize| {
            let (p, q) = (points[a], points[b]);
            (q.y - p.y).atan2(q.x - p.x).to_degrees()
        };
        let before = heading(start.saturating_sub(3), start.min(points.len() - 1));
        let after = heading(
            (i.min(points.len() - 1)).saturating_sub(1).max(start),
            (i + 2).min(points.len() - 1),
        );
        let turn = (after - before + 180.0).rem_euclid(360.0) - 180.0;
        // CARLA's yaw grows clockwise seen from above: a right turn increases it.
        let opt = if turn > STRAIGHT_DEG {
            RoadOption::Right
        } else if turn < -STRAIGHT_DEG {
            RoadOption::Left
        } else {
            RoadOption::Straight
        };
        for o in &mut opts[start..i] {
            *o = opt.value();
        }
    }
    opts
}

/// The driven route of a hero path.
pub fn driven_route(map: &Map, hero_path: &[Vec3]) -> Vec<RoutePoint> {
    let pts = resample_path(hero_path, ROUTE_STEP_M);
    let opts = road_options(map, &pts);
    pts.iter()
        .zip(opts)
        .map(|(p, option)| RoutePoint {
            x: p.x,
            y: p.y,
            z: p.z,
            option,
        })
        .collect()
}

/// Follows the ego along the route: the index of the nearest route point, searched a
/// little ahead of the previous answer so loops in the route do not make it jump.
pub struct RouteTracker {
    index: usize,
}

impl RouteTracker {
    const WINDOW: usize = 40;

    pub fn new() -> RouteTracker {
        RouteTracker { index: 0 }
    }

    pub fn update(&mut self, route: &[RoutePoint], ego: Vec3) -> usize {
        if route.is_empty() {
            return 0;
        }
        let end = (self.index + Self::WINDOW).min(route.len());
        let d = |p: &RoutePoint| (p.x - ego.x).hypot(p.y - ego.y);
        let best = (self.index..end)
            .min_by(|&a, &b| d(&route[a]).total_cmp(&d(&route[b])))
            .unwrap_or(self.index);
        self.index = best;
        best
    }
}

impl Default for RouteTracker {
    fn default() -> Self {
        Self::new()
    }
}

/// Target point (ego frame) and its command for the ego at route index `i`.
pub fn target(route: &[RoutePoint], i: usize, ego: &Pose) -> Option<([f64; 2], i8)> {
    let p = route.get((i + TARGET_AHEAD).min(route.len().checked_sub(1)?))?;
    let (x, y) = ego.to_local_2d(p.x, p.y);
    Some(([x, y], p.option))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_the_spacing() {
        let path = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.5, 0.0, 0.0),
            Vec3::new(2.5, 2.0, 0.0),
        ];
        let r = resample_path(&path, 1.0);
        let xs: Vec<(f64, f64)> = r.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(xs.len(), 6, "{xs:?}");
        assert!(
            (xs[3].0 - 2.5).abs() < 1e-12 && (xs[3].1 - 0.5).abs() < 1e-12,
            "{xs:?}"
        );
        assert_eq!(xs[5], (2.5, 2.0));
    }
}
