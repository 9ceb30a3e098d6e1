//! Seeded random routes on any map, written in the Leaderboard 2.0 layout: the routes of the
//! generated default town, and train/validation routes on any town.
//!
//! A route is a random drive along the lane graph (a random successor at every junction) from a
//! random driving-lane start; keypoints are dropped every `keypoint_spacing_m` outside junctions,
//! as the Leaderboard's files space theirs. Each candidate is re-planned with the
//! [`RoutePlanner`], so every written route is one the evaluator can interpolate, and kept only
//! if its dense length reaches 90 % of the target.

use crate::model::{Route, RouteFile, WeatherKeyframe};
use crate::placement::{place_scenarios, PlacementSpec};
use crate::planner::RoutePlanner;
use priboot_map::{LaneType, Map, Waypoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteGenSpec {
    pub count: usize,
    /// Target dense length of each route, metres.
    pub length_m: f64,
    pub seed: u64,
    /// Distance driven between consecutive keypoints, metres.
    pub keypoint_spacing_m: f64,
    /// First route id; routes are numbered from it.
    pub first_id: u64,
    /// Place scenario instances along each route (LB2.0-style long routes); none when `None`.
    pub scenarios: Option<PlacementSpec>,
}

impl Default for RouteGenSpec {
    fn default() -> Self {
        RouteGenSpec {
            count: 10,
            length_m: 2000.0,
            seed: 1,
            keypoint_spacing_m: 80.0,
            first_id: 0,
            scenarios: None,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RouteGenError {
    #[error("route length must be at least 50 m, got {0} m")]
    TooShort(f64),
    #[error("route length must be at most 100 km, got {0} m")]
    TooLong(f64),
    #[error("keypoint spacing must be between 10 m and the route length, got {0} m")]
    BadSpacing(f64),
    #[error("map `{0}` has no driving lanes to start a route on")]
    NoDrivingLanes(String),
    #[error(
        "could only make {made} of {wanted} routes of {length_m} m on map `{map}` in {tries} tries \
         (the town may be too small for routes this long)"
    )]
    NotEnough {
        made: usize,
        wanted: usize,
        length_m: f64,
        map: String,
        tries: usize,
    },
}

const STEP_M: f64 = 2.0;
const TRIES_PER_ROUTE: usize = 60;

/// Generates `spec.count` routes on `map` (the file's `town` attribute is the map's name).
pub fn generate_routes(map: &Map, spec: &RouteGenSpec) -> Result<RouteFile, RouteGenError> {
    if !spec.length_m.is_finite() || spec.length_m < 50.0 {
        return Err(RouteGenError::TooShort(spec.length_m));
    }
    if spec.length_m > 100_000.0 {
        return Err(RouteGenError::TooLong(spec.length_m));
    }
    if !(10.0..=spec.length_m).contains(&spec.keypoint_spacing_m) {
        return Err(RouteGenError::BadSpacing(spec.keypoint_spacing_m));
    }
    let starts: Vec<Waypoint> = map
        .generate_waypoints(STEP_M)
        .into_iter()
        .filter(|w| w.lane_type == LaneType::DRIVING && !w.is_junction)
        .collect();
    if starts.is_empty() {
        return Err(RouteGenError::NoDrivingLanes(map.name().to_string()));
    }
    let planner = RoutePlanner::new(map);
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let mut routes = Vec::with_capacity(spec.count);
    let max_tries = TRIES_PER_ROUTE * spec.count.max(1);
    let mut tries = 0;
    while routes.len() < spec.count && tries < max_tries {
        tries += 1;
        let start = starts[rng.gen_range(0..starts.len())];
        let Some(keypoints) = random_drive(map, start, spec, &mut rng) else {
            continue;
        };
        let Ok(dense) = planner.plan(&keypoints) else {
            continue;
        };
        if dense.length_m() < 0.9 * spec.length_m {
            continue;
        }
        let scenarios = spec.scenarios.as_ref().map_or_else(Vec::new, |p| {
            // Each route its own stream, so route k's scenarios do not depend on the others.
            let placement = PlacementSpec {
                seed: p.seed ^ (spec.first_id + routes.len() as u64).wrapping_mul(0x9E37_79B9),
                ..p.clone()
            };
            place_scenarios(map, &dense, &placement)
        });
        routes.push(Route {
            id: (spec.first_id + routes.len() as u64).to_string(),
            town: map.name().to_string(),
            road_id: None,
            weathers: default_weathers(),
            keypoints,
            scenarios,
            line: 0,
        });
    }
    if routes.len() < spec.count {
        return Err(RouteGenError::NotEnough {
            made: routes.len(),
            wanted: spec.count,
            length_m: spec.length_m,
            map: map.name().to_string(),
            tries,
        });
    }
    Ok(RouteFile { routes })
}

/// Keypoints of one random drive of about `spec.length_m`, or `None` at a dead end or a loop
/// back onto the start lane (which the planner would shortcut).
fn random_drive(
    map: &Map,
    start: Waypoint,
    spec: &RouteGenSpec,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<priboot_map::Location>> {
    let mut keypoints = vec![start.location()];
    let mut wp = start;
    let mut driven = 0.0;
    let mut since_keypoint = 0.0;
    // A little past the target, so that the planned route (which cuts nothing) still reaches it.
    let target = spec.length_m * 1.02;
    while driven < target {
        let next = map.next(&wp, STEP_M);
        if next.is_empty() {
            return None;
        }
        let chosen = next[rng.gen_range(0..next.len())];
        driven += STEP_M;
        since_keypoint += STEP_M;
        wp = chosen;
        if since_keypoint >= spec.keypoint_spacing_m && !wp.is_junction {
            keypoints.push(wp.location());
            since_keypoint = 0.0;
        }
    }
    if wp.is_junction {
        // End on a lane, not inside a junction: drive on to the junction's exit.
        for _ in 0..100 {
            let next = map.next(&wp, STEP_M);
            let first = *next.first()?;
            wp = first;
            if !wp.is_junction {
                break;
            }
        }
    }
    if keypoints.last().map(|k| k.distance(&wp.location()) > 1.0) == Some(true) {
        keypoints.push(wp.location());
    }
    // Millimetres, as route files print them (shortest-repr XML stays readable).
    let mm = |v: f64| (v * 1000.0).round() / 1000.0;
    let keypoints: Vec<_> = keypoints
        .into_iter()
        .map(|k| priboot_map::Location::new(mm(k.x), mm(k.y), mm(k.z)))
        .collect();
    (keypoints.len() >= 2).then_some(keypoints)
}

/// One clear-noon weather for the whole route, as many Leaderboard routes have.
fn default_weathers() -> Vec<WeatherKeyframe> {
    let noon = |pct: f64| WeatherKeyframe {
        route_percentage: pct,
        cloudiness: Some(5.0),
        precipitation: Some(0.0),
        precipitation_deposits: Some(0.0),
        wind_intensity: Some(10.0),
        sun_azimuth_angle: Some(-1.0),
        sun_altitude_angle: Some(45.0),
        fog_density: Some(2.0),
        wetness: Some(0.0),
        ..Default::default()
    };
    vec![noon(0.0), noon(100.0)]
}
