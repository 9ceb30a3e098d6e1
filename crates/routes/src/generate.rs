//! Seeded random routes on any map, written in the Leaderboard 2.0 layout: the routes of the
//! generated default town, and train/validation routes on any town.
//!
//! A route is a random drive along the lane graph (a random successor at every junction, never
//! a lane change) from a random driving-lane start; keypoints are dropped every
//! `keypoint_spacing_m` outside junctions, as the Leaderboard's files space theirs, and the
//! route is kept only if its dense length reaches 90 % of the target.
//!
//! The written route must be the drive, because the evaluator re-plans it with CARLA's
//! GlobalRoutePlanner ([`RoutePlanner`]) and that planner does not follow a drive on its own:
//! its lane changes cost nothing, so between two keypoints it takes the shortest junction
//! connector and changes lanes on either side of the junction to reach it and to get back to
//! the next keypoint's lane. On Town04/Town06 (left turns from several lanes) that gave dense
//! routes with three lane changes in 16 m, which no driver follows. So each leg (keypoint to
//! keypoint) is planned as it is driven and kept only if the plan has no lane change and stays
//! on the lanes the leg drove; a leg that fails is re-driven with new random choices, and
//! after `LEG_TRIES` failures the drive backs up one keypoint (the lane that forces the detour
//! may have been chosen a leg earlier). Pinning keypoints instead cannot work outside junctions
//! (a zero-cost lane change is available at every lane's entry) and inside junctions would rest
//! on projections among overlapping connectors and split a turn's RoadOption. Everything draws
//! from the one seeded stream, so the routes stay deterministic.

use crate::dense::RoadOption;
use crate::model::{Route, RouteFile, WeatherKeyframe};
use crate::placement::{place_scenarios, PlacementSpec};
use crate::planner::RoutePlanner;
use priboot_map::{LaneType, Location, Map, Waypoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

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
/// Re-drives of one leg before the drive backs up a keypoint.
const LEG_TRIES: usize = 6;
/// Legs driven (kept or not) per candidate drive before it is given up.
const LEG_BUDGET_PER_DRIVE: usize = 400;
/// Planned points in a row allowed off the lanes a leg drove (1 m apart).
const MAX_OFF_DRIVE_POINTS: usize = 2;
/// A leg that drives farther than this (junction lanes looping) counts as a dead end.
const MAX_LEG_M: f64 = 1000.0;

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
        let Some(keypoints) = random_drive(map, &planner, start, spec, &mut rng) else {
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

/// A keypoint of the drive being built: where it is, and how far the drive had come.
struct DriveKeypoint {
    waypoint: Waypoint,
    /// As written to the file (millimetres), so that legs are planned from what is written.
    location: Location,
    driven_m: f64,
    /// Legs from here that the planner did not follow.
    failed_legs: usize,
}

/// Keypoints of one random drive of about `spec.length_m` whose every leg the planner follows,
/// or `None` when the drive gets stuck (dead ends, or no leg the planner follows).
fn random_drive(
    map: &Map,
    planner: &RoutePlanner<'_, Map>,
    start: Waypoint,
    spec: &RouteGenSpec,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<Location>> {
    // A little past the target, so that the planned route (which cuts nothing) still reaches it.
    let target = spec.length_m * 1.02;
    let mut drive = vec![DriveKeypoint {
        waypoint: start,
        location: written(start.location()),
        driven_m: 0.0,
        failed_legs: 0,
    }];
    let mut budget = LEG_BUDGET_PER_DRIVE;
    while drive.last()?.driven_m < target {
        if budget == 0 {
            return None;
        }
        budget -= 1;
        let from = drive.last()?;
        let leg = random_leg(map, from, spec.keypoint_spacing_m, target, rng)
            .filter(|leg| planner_follows(planner, from.location, leg));
        match leg {
            Some(leg) => drive.push(leg.end),
            None => {
                let from = drive.last_mut()?;
                from.failed_legs += 1;
                if from.failed_legs >= LEG_TRIES {
                    // The start itself is never given up here: a new start is a new candidate.
                    if drive.len() == 1 {
                        return None;
                    }
                    drive.pop();
                }
            }
        }
    }
    (drive.len() >= 2).then(|| drive.into_iter().map(|k| k.location).collect())
}

/// One leg of the drive from `from`: the lanes it drove and the keypoint it ends at (outside a
/// junction, after `spacing_m` or at the drive's target), or `None` at a dead end.
struct Leg {
    lanes: HashSet<(u32, u32, i32)>,
    end: DriveKeypoint,
}

fn random_leg(
    map: &Map,
    from: &DriveKeypoint,
    spacing_m: f64,
    target_m: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Leg> {
    let mut wp = from.waypoint;
    let mut lanes = HashSet::from([lane_of(&wp)]);
    let mut driven = from.driven_m;
    let mut since_keypoint = 0.0;
    while wp.is_junction || (since_keypoint < spacing_m && driven < target_m) {
        let next = map.next(&wp, STEP_M);
        if next.is_empty() || since_keypoint > MAX_LEG_M {
            return None;
        }
        wp = next[rng.gen_range(0..next.len())];
        lanes.insert(lane_of(&wp));
        driven += STEP_M;
        since_keypoint += STEP_M;
    }
    Some(Leg {
        lanes,
        end: DriveKeypoint {
            waypoint: wp,
            location: written(wp.location()),
            driven_m: driven,
            failed_legs: 0,
        },
    })
}

/// Whether the planner, from `from` to the leg's end, follows the leg: no lane change, and no
/// more than `MAX_OFF_DRIVE_POINTS` points in a row on a lane the leg did not drive (single
/// points where two lanes meet can carry the other lane's id; a different junction connector
/// is metres long). The dense points of one keypoint pair do not depend on the pairs before
/// it, so legs that pass one by one make a route that passes as a whole.
fn planner_follows(planner: &RoutePlanner<'_, Map>, from: Location, leg: &Leg) -> bool {
    let Ok(dense) = planner.trace_route(from, leg.end.location) else {
        return false;
    };
    let mut off_drive = 0;
    for p in &dense.points {
        if matches!(
            p.option,
            RoadOption::ChangeLaneLeft | RoadOption::ChangeLaneRight
        ) {
            return false;
        }
        off_drive = if leg.lanes.contains(&lane_of(&p.waypoint)) {
            0
        } else {
            off_drive + 1
        };
        if off_drive > MAX_OFF_DRIVE_POINTS {
            return false;
        }
    }
    true
}

fn lane_of(w: &Waypoint) -> (u32, u32, i32) {
    (w.road_id, w.section_id, w.lane_id)
}

/// Millimetres, as route files print them (shortest-repr XML stays readable).
fn written(k: Location) -> Location {
    let mm = |v: f64| (v * 1000.0).round() / 1000.0;
    Location::new(mm(k.x), mm(k.y), mm(k.z))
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
