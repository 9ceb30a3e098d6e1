//! What the obstacle scenarios share: waypoint stepping as scenario_runner does it, prop and
//! car blueprints with their boxes, lateral placement, the side warning prop, lane runs for
//! vehicles the traffic model drives, and the "ego in front of" end test.

use super::super::support::{offset_pose, Side};
use super::super::{ScenarioCtx, ScenarioError};
use crate::blueprints::VEHICLES;
use crate::lanes::LaneGraph;
use priboot_map::{LaneType, Map, Transform, Waypoint};
use priboot_routes::ScenarioConfig;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// CARLA `carla.VehicleLightState` bits the obstacle scenarios switch on.
pub mod lights {
    pub const POSITION: u32 = 0x1;
    pub const LEFT_BLINKER: u32 = 0x20;
    pub const RIGHT_BLINKER: u32 = 0x40;
    pub const SPECIAL1: u32 = 0x100;
    pub const SPECIAL2: u32 = 0x200;
}

/// Half sizes (x, y, z) of the props these scenarios place, metres. Approximations of the
/// CARLA assets' bounding boxes (x along the prop's own yaw).
pub const PROP_EXTENTS: [(&str, [f64; 3]); 5] = [
    ("static.prop.warningaccident", [0.35, 0.75, 0.9]),
    ("static.prop.warningconstruction", [0.35, 0.75, 0.9]),
    // The arrow-board trailer stands across the lane (placed at lane yaw + 270°).
    ("static.prop.trafficwarning", [1.3, 0.9, 1.2]),
    ("static.prop.constructioncone", [0.17, 0.17, 0.35]),
    ("static.prop.dirtdebris02", [1.3, 1.0, 0.05]),
];

/// Box of a prop of [`PROP_EXTENTS`] (a 0.5 m cube for anything else).
pub fn prop_extent(type_id: &str) -> [f64; 3] {
    PROP_EXTENTS
        .iter()
        .find(|(t, _)| *t == type_id)
        .map(|(_, e)| *e)
        .unwrap_or([0.25, 0.25, 0.25])
}

/// Box of a vehicle blueprint of [`VEHICLES`] (a mid-size car for anything else).
pub fn vehicle_extent(type_id: &str) -> [f64; 3] {
    VEHICLES
        .iter()
        .find(|b| b.type_id == type_id)
        .map(|b| b.extent)
        .unwrap_or([2.4, 1.05, 0.75])
}

/// The cars CARLA's `'vehicle.*'` with `base_type = car` draws from (generation-2 cars and
/// the common ones): crashed, parked and flow vehicles.
pub const CARS: [&str; 6] = [
    "vehicle.tesla.model3",
    "vehicle.lincoln.mkz_2020",
    "vehicle.mercedes.coupe_2020",
    "vehicle.nissan.patrol_2021",
    "vehicle.toyota.prius",
    "vehicle.audi.a2",
];

/// A seeded pick from [`CARS`].
pub fn random_car(rng: &mut ChaCha8Rng) -> &'static str {
    CARS[rng.gen_range(0..CARS.len())]
}

/// scenario_runner's `_move_waypoint_forward`: 1 m steps along `next(1)[0]`, stopping before
/// a junction (or at a dead end); returns the last waypoint reached.
pub fn move_forward(map: &Map, wp: &Waypoint, distance: f64) -> Waypoint {
    let mut cur = *wp;
    let mut done = 0.0;
    while done < distance {
        match map.next(&cur, 1.0).into_iter().next() {
            Some(n) if !n.is_junction => cur = n,
            _ => break,
        }
        done += 1.0;
    }
    cur
}

/// `wp.next(distance)[0]`, or a setup error naming what was looked for.
pub fn next_or_err(
    map: &Map,
    cfg: &ScenarioConfig,
    wp: &Waypoint,
    distance: f64,
    what: &str,
) -> Result<Waypoint, ScenarioError> {
    super::super::support::ahead(map, wp, distance)
        .ok_or_else(|| ScenarioError::setup(cfg, format!("no lane {distance} m ahead for {what}")))
}

/// A point `along_m` ahead and `lateral_m` right of a transform (straight lines, as CARLA's
/// `location += k * forward_vector`), with the transform's yaw plus `yaw_add_deg`.
pub fn local_pose(t: &Transform, along_m: f64, lateral_m: f64, yaw_add_deg: f64) -> [f64; 4] {
    let (s, c) = t.rotation.yaw.to_radians().sin_cos();
    let l = t.location;
    [
        l.x + c * along_m - s * lateral_m,
        l.y + s * along_m + c * lateral_m,
        l.z,
        t.rotation.yaw + yaw_add_deg,
    ]
}

/// The pose of an obstacle shifted `factor · lane_width / 2` towards `side` (the
/// `_spawn_obstacle` displacement).
pub fn displaced(wp: &Waypoint, side: Side, factor: f64) -> [f64; 4] {
    offset_pose(wp, side.sign() * factor * wp.lane_width / 2.0)
}

/// `_spawn_side_prop`: from `wp`, step to the outermost Driving/Parking lane towards `side`;
/// the prop stands on the lane beyond it, shifted 0.3 × that last lane's width further out,
/// turned 90°. Where there is no lane beyond, it stands just outside the last lane's edge.
pub fn side_prop_pose(map: &Map, wp: &Waypoint, side: Side) -> [f64; 4] {
    let step = |w: &Waypoint| match side {
        Side::Right => map.right_lane(w),
        Side::Left => map.left_lane(w),
    };
    let mut last = *wp;
    let mut beyond = None;
    for _ in 0..16 {
        match step(&last) {
            Some(n)
                if n.lane_type
                    .intersects(LaneType::DRIVING | LaneType::PARKING) =>
            {
                last = n
            }
            other => {
                beyond = other;
                break;
            }
        }
    }
    // Outwards is the lane's right for `Right`; `left_lane` across the centre line flips the
    // travel direction, so measure "outwards" from the original lane's frame.
    let sign = side.sign();
    let out = 0.3 * last.lane_width;
    let mut p = match beyond {
        Some(b) => {
            let base = offset_pose(wp, 0.0);
            let (s, c) = base[3].to_radians().sin_cos();
            let l = b.transform.location;
            [l.x - s * sign * out, l.y + c * sign * out, l.z, base[3]]
        }
        None => {
            let edge = 0.5 * last.lane_width + out;
            let base = offset_pose(wp, 0.0);
            let (s, c) = base[3].to_radians().sin_cos();
            let l = last.transform.location;
            [l.x - s * sign * edge, l.y + c * sign * edge, l.z, base[3]]
        }
    };
    p[3] += 90.0;
    p
}

/// Lane path, arc length and the plan of following paths for a vehicle driven from `wp`
/// along `next()[0]` for `length_m`, plus where that run ends (path, arc length).
#[derive(Clone, Debug, PartialEq)]
pub struct LaneRun {
    pub path: u32,
    pub d: f64,
    pub plan: Vec<u32>,
    pub end_path: u32,
    pub end_d: f64,
}

/// The [`LaneRun`] from `wp` over `length_m` (sampled every 2 m); `None` where the lanes are
/// not in the lane graph.
pub fn lane_run(map: &Map, graph: &LaneGraph, wp: &Waypoint, length_m: f64) -> Option<LaneRun> {
    let (path, d) = super::super::support::lane_position(graph, wp)?;
    let mut plan = Vec::new();
    let mut last = path;
    let (mut end_path, mut end_d) = (path, d);
    let mut cur = *wp;
    let mut done = 0.0;
    while done < length_m {
        let step = 2.0f64.min(length_m - done).max(0.1);
        let Some(n) = map.next(&cur, step).into_iter().next() else {
            break;
        };
        done += step;
        cur = n;
        let Some((p, pd)) = super::super::support::lane_position(graph, &n) else {
            break;
        };
        if p != last {
            // Only links the traffic model can follow.
            if !graph.path(last).next.contains(&p) {
                break;
            }
            plan.push(p);
            last = p;
        }
        end_path = p;
        end_d = pd;
    }
    Some(LaneRun {
        path,
        d,
        plan,
        end_path,
        end_d,
    })
}

/// scenario_runner's `WaitUntilInFrontPosition(ego, transform, check_distance=False)`: the
/// ego is past the plane through `t` perpendicular to its heading.
pub fn ego_in_front_of(ctx: &ScenarioCtx<'_>, t: &Transform) -> bool {
    let e = ctx.world.ego();
    let f = t.forward();
    (e.x - t.location.x) * f.x + (e.y - t.location.y) * f.y > 0.0
}

/// Whether the ego is past a pose (x, y, yaw) in that pose's heading.
pub fn ego_in_front_of_pose(ctx: &ScenarioCtx<'_>, p: [f64; 4]) -> bool {
    let e = ctx.world.ego();
    let (s, c) = p[3].to_radians().sin_cos();
    (e.x - p[0]) * c + (e.y - p[1]) * s > 0.0
}

/// Straight-line distance between a waypoint and the ego, metres.
pub fn ego_distance_to(ctx: &ScenarioCtx<'_>, wp: &Waypoint) -> f64 {
    let l = wp.location();
    super::super::support::ego_distance(ctx, l.x, l.y)
}

/// `LeaveSpaceInFront(space)` at the scenario start: background vehicles on the ego's route
/// within `space_m` ahead of it (centre within 2 m of a route point, heading within 45° of
/// the route) are removed, so that the ego, not a queue of traffic, meets the obstacle.
/// Returns how many were removed.
pub fn leave_space_in_front(ctx: &mut ScenarioCtx<'_>, space_m: f64) -> usize {
    let route = ctx.route;
    let start = ctx.route_index.min(route.len().saturating_sub(1));
    let mut pts: Vec<[f64; 3]> = Vec::new();
    let mut along = 0.0;
    for w in route[start..].windows(2) {
        let (a, b) = (w[0].location(), w[1].location());
        pts.push([a.x, a.y, w[0].waypoint.transform.rotation.yaw]);
        along += a.distance_2d(&b);
        if along > space_m {
            break;
        }
    }
    let doomed: Vec<u64> = ctx
        .world
        .vehicles()
        .iter()
        .filter(|v| v.script.is_none())
        .filter(|v| {
            pts.iter().any(|p| {
                (v.pose[0] - p[0]).hypot(v.pose[1] - p[1]) < 2.0
                    && crate::lanes::angle_diff_deg(v.pose[3], p[2]).abs() < 45.0
            })
        })
        .map(|v| v.id)
        .collect();
    for &id in &doomed {
        ctx.world.remove_actor(id);
    }
    doomed.len()
}
