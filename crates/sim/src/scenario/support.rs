//! Shared helpers of the scenario families: parameters with defaults, map waypoints as
//! scenario_runner uses them, lane-path positions for scenario vehicles, distances and
//! times to the ego.

use super::{ScenarioCtx, ScenarioError};
use crate::lanes::LaneGraph;
use priboot_map::{LaneType, Location, Map, Transform, Waypoint};
use priboot_routes::{ParamValue, RoutePoint, ScenarioConfig};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Ordinary cars among the drivable blueprints (CARLA's `base_type: car`, what
/// scenario_runner asks for with `attribute_filter={'base_type': 'car'}`): parked, blocking,
/// cut-in and flow vehicles. (The lane obstacles draw from their own list, in another order.)
pub const CARS: [&str; 6] = [
    "vehicle.tesla.model3",
    "vehicle.audi.a2",
    "vehicle.toyota.prius",
    "vehicle.nissan.patrol_2021",
    "vehicle.mercedes.coupe_2020",
    "vehicle.lincoln.mkz_2020",
];

/// One of [`CARS`], seeded.
pub fn pick_car(rng: &mut ChaCha8Rng) -> &'static str {
    CARS[rng.gen_range(0..CARS.len())]
}

/// Index of the route point nearest (2-D) to `loc`.
pub fn nearest_route_index(route: &[RoutePoint], loc: &Location) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, p) in route.iter().enumerate() {
        let l = p.location();
        let d = (l.x - loc.x).hypot(l.y - loc.y);
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// A numeric parameter (`<name value="…"/>`), or `default` when absent.
pub fn param_f64(cfg: &ScenarioConfig, name: &str, default: f64) -> Result<f64, ScenarioError> {
    match cfg.param(name) {
        None => Ok(default),
        Some(v) => v
            .as_f64()
            .ok_or_else(|| ScenarioError::bad_parameter(cfg, name, format!("not a number: {v:?}"))),
    }
}

/// As [`param_f64`], for a parameter that must not be negative (a distance).
pub fn param_non_negative(
    cfg: &ScenarioConfig,
    name: &str,
    default: f64,
) -> Result<f64, ScenarioError> {
    let v = param_f64(cfg, name, default)?;
    if v.is_nan() || v < 0.0 {
        return Err(ScenarioError::bad_parameter(cfg, name, "must be >= 0"));
    }
    Ok(v)
}

/// A `from`/`to` interval parameter (`<frequency from="20" to="100"/>`), or `default`.
pub fn param_interval(
    cfg: &ScenarioConfig,
    name: &str,
    default: (f64, f64),
) -> Result<(f64, f64), ScenarioError> {
    match cfg.param(name) {
        None => Ok(default),
        Some(v) => v.as_interval().ok_or_else(|| {
            ScenarioError::bad_parameter(cfg, name, format!("expected from/to: {v:?}"))
        }),
    }
}

/// A location parameter (`<start_actor_flow x y z/>`), required.
pub fn param_location(cfg: &ScenarioConfig, name: &str) -> Result<Location, ScenarioError> {
    cfg.param(name)
        .and_then(ParamValue::as_location)
        .ok_or_else(|| ScenarioError::bad_parameter(cfg, name, "missing or not x/y/z"))
}

/// Which side a scenario acts on (`<direction value="left|right"/>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 for right, −1 for left (lateral offsets are + to the right of travel).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => -1.0,
            Side::Right => 1.0,
        }
    }
}

/// The `direction` parameter, or `default`.
pub fn param_side(cfg: &ScenarioConfig, default: Side) -> Result<Side, ScenarioError> {
    match cfg.param("direction").and_then(ParamValue::as_str) {
        None => Ok(default),
        Some("left") => Ok(Side::Left),
        Some("right") => Ok(Side::Right),
        Some(other) => Err(ScenarioError::bad_parameter(
            cfg,
            "direction",
            format!("expected left or right, got {other:?}"),
        )),
    }
}

/// The driving-lane waypoint at the trigger point (`get_waypoint(trigger.location)`).
pub fn trigger_waypoint(map: &Map, cfg: &ScenarioConfig) -> Result<Waypoint, ScenarioError> {
    map.get_waypoint(cfg.trigger.location, true, LaneType::DRIVING)
        .ok_or_else(|| ScenarioError::setup(cfg, "no driving lane at the trigger point"))
}

/// The first waypoint `distance` metres ahead along the lane (`wp.next(distance)[0]`).
pub fn ahead(map: &Map, wp: &Waypoint, distance: f64) -> Option<Waypoint> {
    if distance <= 0.0 {
        return Some(*wp);
    }
    map.next(wp, distance).into_iter().next()
}

/// The first waypoint `distance` metres behind along the lane.
pub fn behind(map: &Map, wp: &Waypoint, distance: f64) -> Option<Waypoint> {
    if distance <= 0.0 {
        return Some(*wp);
    }
    map.previous(wp, distance).into_iter().next()
}

/// The waypoint's pose shifted `lateral_m` to the right of its lane (left if negative), as
/// (x, y, z, yaw).
pub fn offset_pose(wp: &Waypoint, lateral_m: f64) -> [f64; 4] {
    offset_transform(&wp.transform, lateral_m)
}

/// A transform's pose shifted `lateral_m` to its right, as (x, y, z, yaw).
pub fn offset_transform(t: &Transform, lateral_m: f64) -> [f64; 4] {
    let (s, c) = t.rotation.yaw.to_radians().sin_cos();
    // Right of travel in CARLA's left-handed frame is (-sin, cos).
    [
        t.location.x - s * lateral_m,
        t.location.y + c * lateral_m,
        t.location.z,
        t.rotation.yaw,
    ]
}

/// The lane path and arc length of a waypoint (for vehicles the traffic model drives).
pub fn lane_position(graph: &LaneGraph, wp: &Waypoint) -> Option<(u32, f64)> {
    let path = graph.path_of_lane(wp.lane_index)?;
    Some((path, graph.path(path).d_at_road_s(wp.s)))
}

/// Straight-line distance from the ego to (x, y), metres.
pub fn ego_distance(ctx: &ScenarioCtx<'_>, x: f64, y: f64) -> f64 {
    let e = ctx.world.ego();
    (e.x - x).hypot(e.y - y)
}

/// scenario_runner's `InTimeToArrivalToLocation` or `InTriggerDistanceToLocation`: true when
/// the ego would reach (x, y) within `time_s` at its current speed, or is within `dist_m`.
pub fn ego_within(ctx: &ScenarioCtx<'_>, x: f64, y: f64, time_s: f64, dist_m: f64) -> bool {
    let d = ego_distance(ctx, x, y);
    let v = ctx.world.ego().speed_mps.max(0.0);
    d < dist_m || (v > 0.1 && d / v < time_s)
}

/// Route distance (metres, along the dense route) the ego has driven since the trigger
/// point; negative before it.
pub fn route_progress_since_trigger(ctx: &ScenarioCtx<'_>) -> f64 {
    let (a, b) = (ctx.trigger_index, ctx.route_index);
    let (lo, hi, sign) = if b >= a { (a, b, 1.0) } else { (b, a, -1.0) };
    let mut d = 0.0;
    for i in lo..hi.min(ctx.route.len().saturating_sub(1)) {
        let (p, q) = (ctx.route[i].location(), ctx.route[i + 1].location());
        d += (q.x - p.x).hypot(q.y - p.y);
    }
    sign * d
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_routes::{Param, TriggerPoint};

    fn cfg(params: Vec<Param>) -> ScenarioConfig {
        ScenarioConfig {
            name: "Accident_1".into(),
            scenario_type: "Accident".into(),
            trigger: TriggerPoint {
                location: Location::new(0.0, 0.0, 0.0),
                yaw_deg: 0.0,
            },
            params,
            line: 3,
        }
    }

    #[test]
    fn parameters_default_and_errors_name_the_scenario() {
        let c = cfg(vec![]);
        assert_eq!(param_f64(&c, "distance", 120.0).unwrap(), 120.0);
        assert_eq!(param_side(&c, Side::Right).unwrap(), Side::Right);
        let c = cfg(vec![Param {
            name: "direction".into(),
            value: ParamValue::Text("up".into()),
            attributes: vec![("value".into(), "up".into())],
            line: 4,
        }]);
        let e = param_side(&c, Side::Right).unwrap_err().to_string();
        assert!(e.contains("Accident_1") && e.contains("direction"), "{e}");
    }

    #[test]
    fn offset_pose_goes_right_of_travel() {
        // Facing +x: right of travel is +y in CARLA's frame.
        let t = Transform::default();
        let p = offset_transform(&t, 1.5);
        assert!((p[1] - 1.5).abs() < 1e-12 && p[0].abs() < 1e-12);
    }
}
