//! Junction geometry the junction scenarios share: the junction the route crosses next, its
//! approach lanes, the ego's traffic light, straight continuations, line intersections, and
//! distances along the route.

use crate::lanes::{angle_diff_deg, LaneGraph};
use crate::signals::Signals;
use crate::world::World;
use priboot_map::LaneType;
use priboot_routes::RoutePoint;

/// The first junction the route crosses at or after a route index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RouteJunction {
    pub junction_id: i32,
    /// Route index of the first point inside the junction.
    pub entry: usize,
    /// Route index of the first point after it (out of the junction).
    pub exit: usize,
}

/// The next junction on `route` from index `from` (scenario_runner walks `next(1)` from the
/// trigger until `is_junction`; the route is the ego's actual path through it).
pub fn route_junction(route: &[RoutePoint], from: usize) -> Option<RouteJunction> {
    let entry = (from..route.len()).find(|&i| route[i].waypoint.is_junction)?;
    let junction_id = route[entry].waypoint.junction_id;
    let exit = (entry..route.len()).find(|&i| !route[i].waypoint.is_junction)?;
    Some(RouteJunction {
        junction_id,
        entry,
        exit,
    })
}

/// Centre and radius of the area the route crosses junction `j` in (the midpoint of its
/// entry and exit points, half their distance + 5 m).
pub fn junction_area(route: &[RoutePoint], j: &RouteJunction) -> ([f64; 2], f64) {
    let (a, b) = (route[j.entry].location(), route[j.exit].location());
    let r = 0.5 * (b.x - a.x).hypot(b.y - a.y) + 5.0;
    ([0.5 * (a.x + b.x), 0.5 * (a.y + b.y)], r)
}

/// Removes the background vehicles (and walkers) standing on the route from index `from`
/// for `metres`: scenario_runner's `LeaveSpaceInFront` / `clear_ego_entry`, so that the
/// ego meets the scenario without traffic in between.
pub fn clear_route_ahead(world: &mut World, route: &[RoutePoint], from: usize, metres: f64) {
    let to = index_after(route, from, metres);
    for p in route[from.min(to)..=to].iter().step_by(3) {
        let l = p.location();
        world.clear_background_near(l.x, l.y, 3.0);
    }
}

/// Route distance from index `a` to index `b` (0 when b <= a), metres.
pub fn route_distance(route: &[RoutePoint], a: usize, b: usize) -> f64 {
    let hi = b.min(route.len().saturating_sub(1));
    (a..hi)
        .map(|i| {
            let (p, q) = (route[i].location(), route[i + 1].location());
            (q.x - p.x).hypot(q.y - p.y)
        })
        .sum()
}

/// The route index `metres` further along from `from` (the last index if the route ends first).
pub fn index_after(route: &[RoutePoint], from: usize, metres: f64) -> usize {
    let mut d = 0.0;
    for i in from..route.len().saturating_sub(1) {
        if d >= metres {
            return i;
        }
        let (p, q) = (route[i].location(), route[i + 1].location());
        d += (q.x - p.x).hypot(q.y - p.y);
    }
    route.len().saturating_sub(1)
}

/// Lane path of a route point, if the lane graph has its lane.
pub fn path_of(graph: &LaneGraph, p: &RoutePoint) -> Option<u32> {
    graph.path_of_lane(p.waypoint.lane_index)
}

/// Driving lanes that lead into junction `j` (non-junction paths with a successor in it).
pub fn approaches(graph: &LaneGraph, j: i32) -> Vec<u32> {
    (0..graph.paths.len() as u32)
        .filter(|&p| {
            let path = graph.path(p);
            !path.is_junction()
                && path.lane_type == LaneType::DRIVING
                && path.next.iter().any(|&q| graph.path(q).junction_id == j)
        })
        .collect()
}

/// End pose of a lane path: (x, y, z, yaw_deg).
pub fn end_pose(graph: &LaneGraph, p: u32) -> [f64; 4] {
    let path = graph.path(p);
    let (pt, yaw, _) = path.pose_at(path.length, usize::MAX);
    [pt[0], pt[1], pt[2], yaw]
}

/// Start pose of a lane path: (x, y, z, yaw_deg).
pub fn start_pose(graph: &LaneGraph, p: u32) -> [f64; 4] {
    let (pt, yaw, _) = graph.path(p).pose_at(0.0, 0);
    [pt[0], pt[1], pt[2], yaw]
}

/// The junction lane out of approach `p` that goes most nearly straight on, with the lane
/// after it (scenario_runner's `generate_target_waypoint(wp, 0)`).
pub fn straight_through(graph: &LaneGraph, p: u32) -> Option<(u32, u32)> {
    let yaw_in = end_pose(graph, p)[3];
    let best = graph
        .path(p)
        .next
        .iter()
        .copied()
        .filter(|&q| graph.path(q).is_junction() && !graph.path(q).next.is_empty())
        .min_by(|&a, &b| {
            let da = angle_diff_deg(end_pose(graph, a)[3], yaw_in).abs();
            let db = angle_diff_deg(end_pose(graph, b)[3], yaw_in).abs();
            da.total_cmp(&db)
        })?;
    let exit = *graph.path(best).next.first()?;
    Some((best, exit))
}

/// The light of junction `j` governing the route's approach (the route point just before
/// `entry`); else the light of `j` whose trigger volume is nearest to that point
/// (scenario_runner's `get_closest_traffic_light`). `None` if `j` has no lights.
pub fn ego_light(
    signals: &Signals,
    graph: &LaneGraph,
    route: &[RoutePoint],
    junction: &RouteJunction,
) -> Option<usize> {
    let lights = signals.lights_of_junction(junction.junction_id);
    let before = &route[junction.entry.saturating_sub(1)];
    if let Some(p) = path_of(graph, before) {
        if let Some(li) = signals.light_of_approach[p as usize] {
            if lights.contains(&(li as usize)) {
                return Some(li as usize);
            }
        }
    }
    let l = before.location();
    lights.into_iter().min_by(|&a, &b| {
        let (ca, cb) = (
            signals.lights[a].trigger_center,
            signals.lights[b].trigger_center,
        );
        let da = (ca[0] - l.x).hypot(ca[1] - l.y);
        let db = (cb[0] - l.x).hypot(cb[1] - l.y);
        da.total_cmp(&db)
    })
}

/// Where the line through (x1, y1) heading `yaw1` meets the line through (x2, y2) heading
/// `yaw2` (scenario_runner's `get_geometric_linear_intersection`); `None` when parallel.
pub fn line_intersection(a: [f64; 3], yaw1: f64, b: [f64; 3], yaw2: f64) -> Option<[f64; 2]> {
    let (s1, c1) = yaw1.to_radians().sin_cos();
    let (s2, c2) = yaw2.to_radians().sin_cos();
    let den = c1 * s2 - s1 * c2;
    if den.abs() < 1e-6 {
        return None;
    }
    let t = ((b[0] - a[0]) * s2 - (b[1] - a[1]) * c2) / den;
    Some([a[0] + t * c1, a[1] + t * s1])
}

/// Heading of another approach relative to the ego's, as scenario_runner's
/// `filter_junction_wp_direction` sorts entries: traffic from the ego's right drives towards
/// its left (−90° in CARLA's clockwise yaw), from the left +90°, the opposite way ±180°.
pub fn relative_heading_deg(ego_yaw: f64, other_yaw: f64) -> f64 {
    angle_diff_deg(other_yaw, ego_yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perpendicular_lines_meet_where_expected() {
        // Ego going +x from the origin, the other going -y from (10, 5): meet at (10, 0).
        let p = line_intersection([0.0, 0.0, 0.0], 0.0, [10.0, 5.0, 0.0], -90.0).unwrap();
        assert!((p[0] - 10.0).abs() < 1e-9 && p[1].abs() < 1e-9, "{p:?}");
        assert!(line_intersection([0.0, 0.0, 0.0], 0.0, [0.0, 3.0, 0.0], 180.0).is_none());
    }

    #[test]
    fn traffic_from_the_right_heads_minus_ninety() {
        // Ego facing +x: its right is +y; a car there crossing towards -y has yaw -90.
        assert!((relative_heading_deg(0.0, -90.0) + 90.0).abs() < 1e-9);
        assert!((relative_heading_deg(350.0, 80.0) - 90.0).abs() < 1e-9);
    }
}
