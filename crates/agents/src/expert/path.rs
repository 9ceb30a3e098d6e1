//! The ego's local path: the remaining route as a polyline with arc length, heading,
//! curvature and lane width, and the projection of points onto it (station, lateral).

use priboot_routes::RoutePoint;

/// One point of the local path.
#[derive(Clone, Copy, Debug)]
pub struct PathPoint {
    pub x: f64,
    pub y: f64,
    /// Arc length from the first point, metres.
    pub s: f64,
    /// Heading, radians (CARLA frame).
    pub yaw: f64,
    /// Signed curvature, 1/m (positive turning right, as CARLA's yaw grows).
    pub kappa: f64,
    pub lane_width: f64,
    pub in_junction: bool,
    /// Index into the route slice the path was built from.
    pub route_index: usize,
}

/// A point projected onto the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length along the path, metres.
    pub s: f64,
    /// Signed lateral offset, positive to the right of travel, metres.
    pub l: f64,
    /// Path heading there, radians.
    pub yaw: f64,
}

/// The route ahead as a polyline.
#[derive(Clone, Debug, Default)]
pub struct LocalPath {
    pub pts: Vec<PathPoint>,
    /// Station of the route's last point when the path reaches it (the path goes on
    /// straight beyond it, so the ego can drive past the end).
    pub route_end_s: Option<f64>,
}

/// The path goes on straight this far beyond the route's end, metres.
const END_EXTENSION_M: f64 = 15.0;
/// The ego's station is looked for over the stretch starting this close to the path
/// start (the route head), metres.
pub const EGO_WINDOW_M: f64 = 30.0;

/// `a - b` wrapped to [-pi, pi).
pub fn wrap_pi(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

impl LocalPath {
    /// The first `max_len_m` metres of `route` (points closer than 0.2 m merged).
    pub fn from_route(route: &[RoutePoint], max_len_m: f64) -> LocalPath {
        let mut pts: Vec<PathPoint> = Vec::new();
        for (i, p) in route.iter().enumerate() {
            let l = p.location();
            let s = match pts.last() {
                Some(q) => {
                    let d = (l.x - q.x).hypot(l.y - q.y);
                    if d < 0.2 {
                        continue;
                    }
                    q.s + d
                }
                None => 0.0,
            };
            pts.push(PathPoint {
                x: l.x,
                y: l.y,
                s,
                yaw: p.waypoint.transform.rotation.yaw.to_radians(),
                kappa: 0.0,
                lane_width: p.waypoint.lane_width,
                in_junction: p.waypoint.is_junction,
                route_index: i,
            });
            if s > max_len_m {
                break;
            }
        }
        let mut route_end_s = None;
        if let (Some(last), Some(rp)) = (pts.last().copied(), route.last()) {
            if last.route_index + 1 == route.len() {
                route_end_s = Some(last.s);
                let yaw = rp.waypoint.transform.rotation.yaw.to_radians();
                pts.push(PathPoint {
                    x: last.x + END_EXTENSION_M * yaw.cos(),
                    y: last.y + END_EXTENSION_M * yaw.sin(),
                    s: last.s + END_EXTENSION_M,
                    ..last
                });
            }
        }
        let mut path = LocalPath { pts, route_end_s };
        path.derive_geometry();
        path
    }

    /// A path through world points (x, y), with the given lane width (for scripted
    /// motions and tests).
    pub fn from_points(points: &[[f64; 2]], lane_width: f64) -> LocalPath {
        let mut pts: Vec<PathPoint> = Vec::new();
        for (i, q) in points.iter().enumerate() {
            let s = match pts.last() {
                Some(p) => {
                    let d = (q[0] - p.x).hypot(q[1] - p.y);
                    if d < 0.05 {
                        continue;
                    }
                    p.s + d
                }
                None => 0.0,
            };
            pts.push(PathPoint {
                x: q[0],
                y: q[1],
                s,
                yaw: 0.0,
                kappa: 0.0,
                lane_width,
                in_junction: false,
                route_index: i,
            });
        }
        let mut path = LocalPath {
            pts,
            route_end_s: None,
        };
        path.derive_geometry();
        path
    }

    /// Headings from the chords (the route's own yaw can lag at lane changes) and a
    /// curvature smoothed over about +-3 m.
    fn derive_geometry(&mut self) {
        let n = self.pts.len();
        if n < 2 {
            return;
        }
        for i in 0..n {
            let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
            let (p, q) = (self.pts[a], self.pts[b]);
            self.pts[i].yaw = (q.y - p.y).atan2(q.x - p.x);
        }
        for i in 0..n {
            let mut j0 = i;
            while j0 > 0 && self.pts[i].s - self.pts[j0].s < 3.0 {
                j0 -= 1;
            }
            let mut j1 = i;
            while j1 + 1 < n && self.pts[j1].s - self.pts[i].s < 3.0 {
                j1 += 1;
            }
            let ds = self.pts[j1].s - self.pts[j0].s;
            self.pts[i].kappa = if ds > 0.5 {
                wrap_pi(self.pts[j1].yaw - self.pts[j0].yaw) / ds
            } else {
                0.0
            };
        }
    }

    pub fn is_empty(&self) -> bool {
        self.pts.len() < 2
    }

    pub fn length(&self) -> f64 {
        self.pts.last().map_or(0.0, |p| p.s)
    }

    /// Nearest point on the path to (x, y); points beyond the ends project onto the
    /// extended end segments.
    pub fn project(&self, x: f64, y: f64) -> Option<Projection> {
        self.project_upto(x, y, f64::INFINITY)
    }

    /// The ego (or a point it has driven over) on the path: [`LocalPath::project`] over
    /// the segments that start within `EGO_WINDOW_M` of the path start. The path starts at
    /// the route head, the first route point the ego has not passed, so the ego is near
    /// station 0. Where the route loops back to the lane the ego drives (around a block),
    /// a later stretch may be as near or nearer: the extension of the last segment of a
    /// path cut at its length limit, on that lane behind the ego, runs right through the
    /// ego (Town04 dataset route 12: the station jumped 175 m ahead and the ego drove
    /// straight on through its right turn).
    pub fn project_ego(&self, x: f64, y: f64) -> Option<Projection> {
        self.project_upto(x, y, EGO_WINDOW_M)
    }

    /// Nearest point over the segments that start at or before station `s_max`.
    fn project_upto(&self, x: f64, y: f64, s_max: f64) -> Option<Projection> {
        let n = self.pts.len();
        if n < 2 {
            return None;
        }
        let mut best: Option<(f64, Projection)> = None;
        for i in 0..n - 1 {
            let (a, b) = (&self.pts[i], &self.pts[i + 1]);
            if a.s > s_max {
                break;
            }
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            let len2 = (dx * dx + dy * dy).max(1e-12);
            let mut t = ((x - a.x) * dx + (y - a.y) * dy) / len2;
            let lo = if i == 0 { f64::NEG_INFINITY } else { 0.0 };
            let hi = if i + 2 == n { f64::INFINITY } else { 1.0 };
            t = t.clamp(lo, hi);
            let (px, py) = (a.x + t * dx, a.y + t * dy);
            let d2 = (x - px).powi(2) + (y - py).powi(2);
            if best.as_ref().is_none_or(|(b2, _)| d2 < *b2) {
                let len = len2.sqrt();
                // Left-handed frame: a positive cross product is to the right of travel.
                let cross = (dx * (y - a.y) - dy * (x - a.x)) / len;
                best = Some((
                    d2,
                    Projection {
                        s: a.s + t * len,
                        l: cross,
                        yaw: dy.atan2(dx),
                    },
                ));
            }
        }
        best.map(|(_, p)| p)
    }

    /// Index of the last point at or before station `s`.
    pub fn index_at(&self, s: f64) -> usize {
        match self
            .pts
            .binary_search_by(|p| p.s.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        }
        .min(self.pts.len().saturating_sub(1))
    }

    /// Position and heading at station `s` (clamped to the path), shifted `offset` metres to
    /// the right of travel.
    pub fn pose_at(&self, s: f64, offset: f64) -> ([f64; 2], f64) {
        if self.pts.is_empty() {
            return ([0.0, 0.0], 0.0);
        }
        if self.pts.len() == 1 {
            let p = self.pts[0];
            return ([p.x, p.y], p.yaw);
        }
        let i = self.index_at(s).min(self.pts.len() - 2);
        let (a, b) = (&self.pts[i], &self.pts[i + 1]);
        let seg = (b.s - a.s).max(1e-9);
        let t = ((s - a.s) / seg).clamp(0.0, 1.0);
        let yaw = (b.y - a.y).atan2(b.x - a.x);
        let (sn, cs) = yaw.sin_cos();
        let (x, y) = (a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t);
        // Right of travel in CARLA's frame: (-sin, cos).
        ([x - sn * offset, y + cs * offset], yaw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(n: usize) -> LocalPath {
        let pts = (0..n)
            .map(|i| PathPoint {
                x: i as f64,
                y: 0.0,
                s: i as f64,
                yaw: 0.0,
                kappa: 0.0,
                lane_width: 3.5,
                in_junction: false,
                route_index: i,
            })
            .collect();
        LocalPath {
            pts,
            route_end_s: None,
        }
    }

    #[test]
    fn projection_gives_station_and_right_positive_lateral() {
        let p = straight(10);
        let q = p.project(3.5, 1.0).unwrap();
        assert!(
            (q.s - 3.5).abs() < 1e-9 && (q.l - 1.0).abs() < 1e-9,
            "{q:?}"
        );
        let q = p.project(-2.0, -0.5).unwrap();
        assert!(
            (q.s + 2.0).abs() < 1e-9 && (q.l + 0.5).abs() < 1e-9,
            "{q:?}"
        );
        let (xy, _) = p.pose_at(4.0, 2.0);
        assert!((xy[0] - 4.0).abs() < 1e-9 && (xy[1] - 2.0).abs() < 1e-9);
    }

    #[test]
    fn the_ego_stays_at_the_start_of_a_path_that_loops_back_through_it() {
        // East along y = 0.03, round a block, and back east along y = 0 (the lane the
        // ego is on), the path ending 10 m behind the ego.
        let mut pts: Vec<[f64; 2]> = (0..=20).map(|i| [i as f64, 0.03]).collect();
        pts.extend((1..=20).map(|i| [20.0, i as f64]));
        pts.extend((1..=40).map(|i| [20.0 - i as f64, 20.0]));
        pts.extend((1..=20).map(|i| [-20.0, 20.0 - i as f64]));
        pts.extend((1..=10).map(|i| [-20.0 + i as f64, 0.0]));
        let p = LocalPath::from_points(&pts, 3.5);
        // The last segment's extension runs through (-0.5, 0): nearer than the start.
        let far = p.project(-0.5, 0.0).unwrap();
        assert!(far.s > p.length(), "{far:?}");
        let q = p.project_ego(-0.5, 0.0).unwrap();
        assert!(
            (q.s + 0.5).abs() < 1e-9 && (q.l + 0.03).abs() < 1e-9,
            "{q:?}"
        );
    }
}
