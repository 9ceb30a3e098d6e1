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
    /// trigger is put 25 m before it), with what the scenario needs there.
    Junction {
        turn: Turn,
        lights: Lights,
        needs: Needs,
    },
    /// As `Straight`, plus a parking or shoulder lane on the right wide enough for a car
    /// (2.2 m): a car parked on a narrow shoulder would stand in the ego lane.
    ParkingSpace { clear_m: u32 },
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

/// What a junction scenario's setup looks for at the junction (else it fails there with a
/// setup error, as scenario_runner's would).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Needs {
    Nothing,
    /// A lane entering the junction from the ego's right, heading to its left (the
    /// OppositeVehicle* adversary's default `direction`).
    EntryFromRight,
    /// A lane entering from the left (the right-turn flows come straight from there).
    EntryFromLeft,
    /// A lane entering from the opposite side (the left-turn flows).
    EntryOpposite,
    /// A sidewalk right of the ego lane just before the junction (PedestrianCrossing).
    SidewalkRight,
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
    ("ParkingCutIn", Setting::ParkingSpace { clear_m: 60 }, 80.0),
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
            needs: Needs::EntryOpposite,
        },
        80.0,
    ),
    (
        "SignalizedJunctionRightTurn",
        Setting::Junction {
            turn: Turn::Right,
            lights: Lights::Signalised,
            needs: Needs::EntryFromLeft,
        },
        80.0,
    ),
    (
        "NonSignalizedJunctionLeftTurn",
        Setting::Junction {
            turn: Turn::Left,
            lights: Lights::Unsignalised,
            needs: Needs::EntryOpposite,
        },
        80.0,
    ),
    (
        "NonSignalizedJunctionRightTurn",
        Setting::Junction {
            turn: Turn::Right,
            lights: Lights::Unsignalised,
            needs: Needs::EntryFromLeft,
        },
        80.0,
    ),
    (
        "OppositeVehicleRunningRedLight",
        Setting::Junction {
            turn: Turn::Straight,
            lights: Lights::Signalised,
            needs: Needs::EntryFromRight,
        },
        80.0,
    ),
    (
        "OppositeVehicleTakingPriority",
        Setting::Junction {
            turn: Turn::Straight,
            lights: Lights::Unsignalised,
            needs: Needs::EntryFromRight,
        },
        80.0,
    ),
    (
        "PriorityAtJunction",
        Setting::Junction {
            turn: Turn::Any,
            lights: Lights::Signalised,
            needs: Needs::Nothing,
        },
        80.0,
    ),
    (
        "BlockedIntersection",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
            needs: Needs::Nothing,
        },
        80.0,
    ),
    (
        "VehicleTurningRoute",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
            needs: Needs::Nothing,
        },
        80.0,
    ),
    (
        "VehicleTurningRoutePedestrian",
        Setting::Junction {
            turn: Turn::LeftOrRight,
            lights: Lights::Either,
            needs: Needs::Nothing,
        },
        80.0,
    ),
    (
        "PedestrianCrossing",
        Setting::Junction {
            turn: Turn::Any,
            lights: Lights::Either,
            needs: Needs::SidewalkRight,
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
    // First waypoint of every driving lane inside a junction, by junction id.
    let mut junction_lanes: std::collections::BTreeMap<i32, Vec<Waypoint>> = Default::default();
    for (_, w) in map.topology() {
        if w.is_junction {
            junction_lanes.entry(w.junction_id).or_default().push(w);
        }
    }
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
    let grid = RouteGrid::new(pts);
    while at_m < end_m {
        let i = cum.partition_point(|&c| c < at_m).min(pts.len() - 1);
        let around = around(map, route, &cum, i);
        let fits: Vec<(&str, f64, usize)> = candidates
            .iter()
            .filter_map(|&&(name, setting, extent)| {
                fits(
                    map,
                    route,
                    &cum,
                    i,
                    &around,
                    setting,
                    &lights,
                    &junction_lanes,
                )
                .map(|t| (name, extent, t))
            })
            .collect();
        if fits.is_empty() {
            at_m += 20.0;
            continue;
        }
        let (name, extent, trigger) = fits[rng.gen_range(0..fits.len())];
        // A scenario's actors stand from its setup (500 m straight-line from the trigger, at
        // most 1000 m of route before it) on: where the route passes the same place in that
        // time, they would block the ego (and the traffic) before its trigger.
        if grid.revisited(
            pts,
            &cum,
            cum[trigger] - REVISIT_BEFORE_M,
            cum[trigger] + extent,
        ) {
            at_m += 20.0;
            continue;
        }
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

/// Route metres before a trigger that belong to its scenario (where its actors may stand).
const REVISIT_BEFORE_M: f64 = 30.0;
/// Route points nearer than this to the scenario's stretch, at another time, are a revisit.
const REVISIT_DISTANCE_M: f64 = 8.0;
/// Route metres before the stretch that are its own approach, not a revisit.
const REVISIT_MARGIN_M: f64 = 50.0;
/// How far back a revisit matters: the simulator builds a scenario at most this many route
/// metres before its trigger (`priboot_sim::scenario::INIT_ROUTE_MAX_M`); later passes come
/// after its actors are gone.
const REVISIT_WINDOW_M: f64 = 1000.0;

/// Route point indices bucketed by 10 m cells, for "does the route come back here?".
struct RouteGrid {
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl RouteGrid {
    const CELL_M: f64 = 10.0;

    fn cell(x: f64, y: f64) -> (i64, i64) {
        (
            (x / Self::CELL_M).floor() as i64,
            (y / Self::CELL_M).floor() as i64,
        )
    }

    fn new(pts: &[crate::dense::RoutePoint]) -> RouteGrid {
        let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
        for (k, p) in pts.iter().enumerate() {
            let l = p.location();
            cells.entry(Self::cell(l.x, l.y)).or_default().push(k);
        }
        RouteGrid { cells }
    }

    /// Whether the route passes within [`REVISIT_DISTANCE_M`] of its stretch
    /// `from_m..to_m` earlier, between [`REVISIT_WINDOW_M`] and [`REVISIT_MARGIN_M`] before it.
    fn revisited(
        &self,
        pts: &[crate::dense::RoutePoint],
        cum: &[f64],
        from_m: f64,
        to_m: f64,
    ) -> bool {
        let a = cum.partition_point(|&c| c < from_m);
        let b = cum.partition_point(|&c| c <= to_m).min(pts.len());
        (a..b).step_by(3).any(|k| {
            let l = pts[k].location();
            let (cx, cy) = Self::cell(l.x, l.y);
            (cx - 1..=cx + 1).any(|x| {
                (cy - 1..=cy + 1).any(|y| {
                    self.cells.get(&(x, y)).is_some_and(|ms| {
                        ms.iter().any(|&m| {
                            let outside = cum[m] < from_m - REVISIT_MARGIN_M
                                && cum[m] > from_m - REVISIT_WINDOW_M;
                            let q = pts[m].location();
                            outside && (q.x - l.x).hypot(q.y - l.y) < REVISIT_DISTANCE_M
                        })
                    })
                })
            })
        })
    }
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
#[allow(clippy::too_many_arguments)]
fn fits(
    map: &Map,
    route: &DenseRoute,
    cum: &[f64],
    i: usize,
    a: &Around,
    setting: Setting,
    lights: &[[f64; 2]],
    junction_lanes: &std::collections::BTreeMap<i32, Vec<Waypoint>>,
) -> Option<usize> {
    let pts = &route.points;
    let wp = &pts[i].waypoint;
    if wp.is_junction {
        return None;
    }
    let clear = |m: u32| a.to_junction_m >= m as f64 && cum[cum.len() - 1] - cum[i] >= m as f64;
    match setting {
        Setting::Straight { clear_m } => clear(clear_m).then_some(i),
        Setting::ParkingSpace { clear_m } => {
            let space = map.right_lane(wp).is_some_and(|r| {
                r.lane_type
                    .intersects(LaneType::PARKING | LaneType::SHOULDER)
                    && r.lane_width >= 2.2
            });
            (clear(clear_m) && space).then_some(i)
        }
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
        Setting::Junction {
            turn,
            lights: want,
            needs,
        } => {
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
            if !lights_ok {
                return None;
            }
            let entry_wp = &pts[j].waypoint;
            let lanes = junction_lanes
                .get(&entry_wp.junction_id)
                .map_or(&[][..], |v| v.as_slice());
            let needs_ok = match needs {
                Needs::Nothing => true,
                Needs::EntryFromRight => has_entry(entry_wp, lanes, EntrySide::Right),
                Needs::EntryFromLeft => has_entry(entry_wp, lanes, EntrySide::Left),
                Needs::EntryOpposite => has_entry(entry_wp, lanes, EntrySide::Opposite),
                Needs::SidewalkRight => sidewalk_right(map, &pts[j - 1].waypoint),
            };
            needs_ok.then_some(t)
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum EntrySide {
    Right,
    Left,
    Opposite,
}

/// Whether junction lanes (`lanes`: their first waypoints) start from `side` of the ego's
/// entry `ego`: heading ~90° to the ego's left (from its right), to its right (from its
/// left) or against it, within 45°, and lying on that side of the ego's path. The same
/// tests as the junction scenarios' approach search and scenario_runner's
/// `filter_junction_wp_direction`.
fn has_entry(ego: &Waypoint, lanes: &[Waypoint], side: EntrySide) -> bool {
    let yaw = ego.transform.rotation.yaw;
    let (s, c) = yaw.to_radians().sin_cos();
    let e = ego.location();
    lanes.iter().any(|w| {
        let rel = (w.transform.rotation.yaw - yaw + 540.0).rem_euclid(360.0) - 180.0;
        let l = w.location();
        // CARLA frame: positive lateral is to the ego's right.
        let lateral = -s * (l.x - e.x) + c * (l.y - e.y);
        match side {
            EntrySide::Right => (rel + 90.0).abs() <= 45.0 && lateral > 0.0,
            EntrySide::Left => (rel - 90.0).abs() <= 45.0 && lateral < 0.0,
            EntrySide::Opposite => rel.abs() >= 135.0,
        }
    })
}

/// Whether walking right from `wp` (outwards, any lane type) reaches a sidewalk, as the
/// crossing scenarios look for one.
fn sidewalk_right(map: &Map, wp: &Waypoint) -> bool {
    let mut cur = *wp;
    for _ in 0..6 {
        if cur.lane_type == LaneType::SIDEWALK {
            return true;
        }
        match map.right_lane(&cur) {
            Some(n) => cur = n,
            None => return false,
        }
    }
    false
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
