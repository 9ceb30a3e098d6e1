//! Seeded placement of Leaderboard 2.0 scenario instances along a dense route, on any map:
//! what makes generated long routes look like the Leaderboard's (a scenario every few hundred
//! metres, each where its setting exists: a two-way road for the `TwoWays` obstacles, a
//! same-direction lane for lane-change obstacles and cut-ins, a signalised junction with a
//! left turn for `SignalizedJunctionLeftTurn`, …).
//!
//! Each instance's trigger point is a dense route point (so `is_scenario_at_route` keeps it)
//! and it carries no parameters: the scenario defaults apply. Types whose parameters name
//! other places (the highway actor flows' `start_actor_flow`/`end_actor_flow`,
//! `HighwayCutIn`'s `other_actor_location`, `CrossingBicycleFlow`) and `ParkingExit` (the
//! route must start in a parking lane) are not placed.

use crate::dense::{DenseRoute, RoadOption};
use crate::model::{ScenarioConfig, TriggerPoint};
use priboot_map::{LaneType, Map, SignalKind, Waypoint};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How to place scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementSpec {
    pub seed: u64,
    /// Route distance between consecutive triggers, metres: drawn uniformly in this range
    /// (and never less than the previous scenario's own extent).
    pub gap_m: (f64, f64),
    /// Only these types (all placeable ones when empty).
    pub types: Vec<String>,
}

impl Default for PlacementSpec {
    fn default() -> Self {
        PlacementSpec {
            seed: 1,
            gap_m: (150.0, 400.0),
            types: Vec::new(),
        }
    }
}

/// What a scenario type needs around its trigger point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Setting {
    /// A lane section without junctions ahead for `clear_m` metres.
    Straight { clear_m: u32 },
    /// As `Straight`, plus a driving lane beside the ego's going the same way.
    SameDirectionLane { clear_m: u32 },
    /// As `Straight`, plus the opposite direction's lane on the left.
    OppositeLane { clear_m: u32 },
    /// A junction within 150 m that the route crosses with this kind of manoeuvre (the
    /// trigger is put 25 m before it).
    Junction { turn: Turn, lights: Lights },
    /// A curve of at least 30° within 100 m, with an opposite lane.
    CurveWithOppositeLane,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    Left,
    Right,
    Straight,
    LeftOrRight,
    Any,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Lights {
    Signalised,
    Unsignalised,
    Either,
}

/// The placeable types, their setting and the route length they occupy after the trigger.
const PLACEABLE: &[(&str, Setting, f64)] = &[
    (
        "Accident",
        Setting::SameDirectionLane { clear_m: 200 },
        220.0,
    ),
    (
        "AccidentTwoWays",
        Setting::OppositeLane { clear_m: 200 },
        220.0,
    ),
    (
        "ConstructionObstacle",
        Setting::SameDirectionLane { clear_m: 180 },
        200.0,
    ),
    (
        "ConstructionObstacleTwoWays",
        Setting::OppositeLane { clear_m: 180 },
        200.0,
    ),
    (
        "ParkedObstacle",
        Setting::SameDirectionLane { clear_m: 180 },
        200.0,
    ),
    (
        "ParkedObstacleTwoWays",
        Setting::OppositeLane { clear_m: 180 },
        200.0,
    ),
    (
        "HazardAtSideLane",
        Setting::SameDirectionLane { clear_m: 180 },
        200.0,
    ),
    (
        "HazardAtSideLaneTwoWays",
        Setting::OppositeLane { clear_m: 180 },
        200.0,
    ),
    (
        "VehicleOpensDoorTwoWays",
        Setting::OppositeLane { clear_m: 100 },
        120.0,
    ),
    ("InvadingTurn", Setting::CurveWithOppositeLane, 150.0),
    ("ControlLoss", Setting::Straight { clear_m: 90 }, 100.0),
    ("HardBreakRoute", Setting::Straight { clear_m: 60 }, 80.0),
    (
        "DynamicObjectCrossing",
        Setting::Straight { clear_m: 40 },
        60.0,
    ),
    (
        "ParkingCrossingPedestrian",
        Setting::Straight { clear_m: 40 },
        60.0,
    ),
    (
        "StaticCutIn",
        Setting::SameDirectionLane { clear_m: 150 },
        160.0,
    ),
    ("ParkingCutIn", Setting::Straight { clear_m: 60 }, 80.0),
    (
        "YieldToEmergencyVehicle",
        Setting::SameDirectionLane { clear_m: 250 },
        260.0,
    ),
    (
        "SignalizedJunctionLeftTurn",
        Setting::Junction {
            turn: Turn::Left,
            lights: Lights::Signalised,
        },
        80.0,
    ),
    (
        "SignalizedJunctionRightTurn",
        Setting::Junction {
            turn: Turn::Right,
            lights: Lights::Signalised,
        },
        80.0,
    ),
    (
        "NonSignalizedJunctionLeftTurn",
        Setting::Junction {
            turn: Turn::Left,
            lights: Lights::Unsignalised,
        },
        80.0,
    ),
    (
        "NonSignalizedJunctionRightTurn",
        Setting::Junction {
            turn: Turn::Right,
            lights: Lights::Unsignalised,
        },
        80.0,
    ),
    (
        "OppositeVehicleRunningRedLight",
        Setting::Junction {
            turn: Turn::Straight,
            lights: Lights::Signalised,
        },
        80.0,
    ),
    (
        "OppositeVehicleTakingPriority",
        Setting::Junction {
            turn: Turn::Straight,
            lights: Lights::Unsignalised,
        },
        80.0,
    ),
    (
        "PriorityAtJunction",
        Setting::Junction {
            turn: Turn::Any,
            lights: Lights::Signalised,
        },
        80.0,
    ),
    (
        "BlockedIntersection",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
        },
        80.0,
    ),
    (
        "VehicleTurningRoute",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
        },
        80.0,
    ),
    (
        "VehicleTurningRoutePedestrian",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
        },
        80.0,
    ),
    (
        "PedestrianCrossing",
        Setting::Junction {
            turn: Turn::Any,
            lights: Lights::Either,
        },
        80.0,
    ),
];

/// The scenario types [`place_scenarios`] can place.
pub fn placeable_types() -> Vec<&'static str> {
    PLACEABLE.iter().map(|p| p.0).collect()
}

/// Facts about the route around one point, computed once per candidate.
struct Around {
    /// Route metres to the next junction point (infinite when none).
    to_junction_m: f64,
    /// Index of that junction point.
    junction_index: Option<usize>,
    same_direction_lane: bool,
    opposite_lane: bool,
}

/// Scenario instances along `route`, named `<Type>_<n>` in route order.
pub fn place_scenarios(map: &Map, route: &DenseRoute, spec: &PlacementSpec) -> Vec<ScenarioConfig> {
    let pts = &route.points;
    if pts.len() < 2 {
        return Vec::new();
    }
    let mut cum = vec![0.0; pts.len()];
    for i in 1..pts.len() {
        let (a, b) = (pts[i - 1].location(), pts[i].location());
        cum[i] = cum[i - 1] + (b.x - a.x).hypot(b.y - a.y);
    }
    let candidates: Vec<&(&str, Setting, f64)> = PLACEABLE
        .iter()
        .filter(|p| spec.types.is_empty() || spec.types.iter().any(|t| t == p.0))
        .collect();
    let lights: Vec<[f64; 2]> = map
        .signals()
        .iter()
        .filter(|s| s.kind == SignalKind::TrafficLight)
        .map(|s| [s.transform.location.x, s.transform.location.y])
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let (lo, hi) = (
        spec.gap_m.0.max(1.0),
        spec.gap_m.1.max(spec.gap_m.0.max(1.0)),
    );
    let mut out = Vec::new();
    let mut counts: std::collections::BTreeMap<&str, u32> = Default::default();
    // The first trigger leaves the ego some road to get going.
    let mut at_m = 60.0 + rng.gen_range(0.0..=(hi - lo));
    let end_m = cum[cum.len() - 1] - 40.0;
    while at_m < end_m {
        let i = cum.partition_point(|&c| c < at_m).min(pts.len() - 1);
        let around = around(map, route, &cum, i);
        let fits: Vec<(&str, f64, usize)> = candidates
            .iter()
            .filter_map(|&&(name, setting, extent)| {
                fits(map, route, &cum, i, &around, setting, &lights).map(|t| (name, extent, t))
            })
            .collect();
        if fits.is_empty() {
            at_m += 20.0;
            continue;
        }
        let (name, extent, trigger) = fits[rng.gen_range(0..fits.len())];
        let n = counts.entry(name).or_insert(0);
        *n += 1;
        let t = &pts[trigger].waypoint.transform;
        out.push(ScenarioConfig {
            name: format!("{name}_{n}"),
            scenario_type: name.to_string(),
            trigger: TriggerPoint {
                location: mm(t.location),
                yaw_deg: (t.rotation.yaw * 1000.0).round() / 1000.0,
            },
            params: Vec::new(),
            line: 0,
        });
        at_m = cum[trigger] + extent.max(rng.gen_range(lo..=hi));
    }
    out
}

fn mm(l: priboot_map::Location) -> priboot_map::Location {
    let r = |v: f64| (v * 1000.0).round() / 1000.0;
    priboot_map::Location::new(r(l.x), r(l.y), r(l.z))
}

fn around(map: &Map, route: &DenseRoute, cum: &[f64], i: usize) -> Around {
    let pts = &route.points;
    let junction_index = (i..pts.len()).find(|&j| pts[j].waypoint.is_junction);
    let to_junction_m = junction_index.map_or(f64::INFINITY, |j| cum[j] - cum[i]);
    let wp = &pts[i].waypoint;
    let same = |o: Option<Waypoint>| {
        o.is_some_and(|n| {
            n.lane_type == LaneType::DRIVING && n.lane_id.signum() == wp.lane_id.signum()
        })
    };
    let same_direction_lane = same(map.left_lane(wp)) || same(map.right_lane(wp));
    let opposite_lane = map.left_lane(wp).is_some_and(|n| {
        n.lane_type == LaneType::DRIVING && n.lane_id.signum() != wp.lane_id.signum()
    });
    Around {
        to_junction_m,
        junction_index,
        same_direction_lane,
        opposite_lane,
    }
}

/// The trigger index for `setting` at candidate `i`, if the setting is there.
fn fits(
    map: &Map,
    route: &DenseRoute,
    cum: &[f64],
    i: usize,
    a: &Around,
    setting: Setting,
    lights: &[[f64; 2]],
) -> Option<usize> {
    let pts = &route.points;
    let wp = &pts[i].waypoint;
    if wp.is_junction {
        return None;
    }
    let clear = |m: u32| a.to_junction_m >= m as f64 && cum[cum.len() - 1] - cum[i] >= m as f64;
    match setting {
        Setting::Straight { clear_m } => clear(clear_m).then_some(i),
        Setting::SameDirectionLane { clear_m } => {
            (clear(clear_m) && a.same_direction_lane).then_some(i)
        }
        Setting::OppositeLane { clear_m } => (clear(clear_m) && a.opposite_lane).then_some(i),
        Setting::CurveWithOppositeLane => {
            if !a.opposite_lane || !clear(100) {
                return None;
            }
            let j = cum
                .partition_point(|&c| c < cum[i] + 100.0)
                .min(pts.len() - 1);
            let yaw = |k: usize| pts[k].waypoint.transform.rotation.yaw;
            let turn = (yaw(j) - yaw(i) + 540.0).rem_euclid(360.0) - 180.0;
            (turn.abs() >= 30.0).then_some(i)
        }
        Setting::Junction { turn, lights: want } => {
            // The next junction within 150 m; the trigger goes 25 m before its entry (inside
            // the 15-35 m window), so junction scenarios are not left to chance.
            let j = a.junction_index?;
            if a.to_junction_m > 150.0 {
                return None;
            }
            let t = cum[..j].partition_point(|&c| c < cum[j] - 25.0).max(i);
            if !(15.0..=35.0).contains(&(cum[j] - cum[t])) || pts[t].waypoint.is_junction {
                return None;
            }
            // The manoeuvre: the road option of the points inside the junction.
            let option = pts[j..]
                .iter()
                .take_while(|p| p.waypoint.is_junction)
                .map(|p| p.option)
                .find(|o| {
                    matches!(
                        o,
                        RoadOption::Left | RoadOption::Right | RoadOption::Straight
                    )
                })
                .unwrap_or(RoadOption::LaneFollow);
            let turn_ok = match turn {
                Turn::Left => option == RoadOption::Left,
                Turn::Right => option == RoadOption::Right,
                Turn::Straight => option == RoadOption::Straight,
                Turn::LeftOrRight => matches!(option, RoadOption::Left | RoadOption::Right),
                Turn::Any => true,
            };
            if !turn_ok {
                return None;
            }
            let entry = pts[j].location();
            let signalised = lights
                .iter()
                .any(|l| (l[0] - entry.x).hypot(l[1] - entry.y) < 30.0);
            let lights_ok = match want {
                Lights::Signalised => signalised,
                Lights::Unsignalised => !signalised,
                Lights::Either => true,
            };
            let _ = map;
            lights_ok.then_some(t)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_placeable_type_is_in_the_catalogue() {
        for t in placeable_types() {
            assert!(
                crate::scenario_type(t).is_some(),
                "{t} not in the catalogue"
            );
        }
    }
}
