//! The planner logic alone, against CARLA's: a RoadNetwork that answers every query with what
//! CARLA's map answered (recorded by scripts/grp_replay_dump.py while planning seeded random
//! routes) must make our planner produce CARLA's dense routes point for point, RoadOptions
//! included. Differences here are planner bugs, not map-engine differences.
//! Reads `<Town>_grp_replay.json` from `PRIBOOT_GRP_REF_DIR`; without it the test only says so.

use priboot_map::{LaneChange, LaneMarkingType, LaneType, Location, Rotation, Transform, Waypoint};
use priboot_routes::{RoadNetwork, RoutePlanner};
use serde_json::Value;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::PathBuf;

type WpKey = (u32, u32, i32, u64);
type LocKey = (u64, u64, u64);

fn wp_of(v: &Value) -> Option<Waypoint> {
    let a = v.as_array()?;
    let f = |i: usize| a[i].as_f64().unwrap();
    Some(Waypoint {
        road_id: a[0].as_u64().unwrap() as u32,
        section_id: a[1].as_u64().unwrap() as u32,
        lane_id: a[2].as_i64().unwrap() as i32,
        s: f(3),
        transform: Transform {
            location: Location::new(f(4), f(5), f(6)),
            rotation: Rotation {
                pitch: f(7),
                yaw: f(8),
                roll: f(9),
            },
        },
        lane_width: 0.0,
        is_junction: a[10].as_bool().unwrap(),
        junction_id: -1,
        lane_type: if a[11].as_bool().unwrap() {
            LaneType::DRIVING
        } else {
            LaneType::SIDEWALK
        },
        lane_change: LaneChange::from_bits(a[12].as_u64().unwrap() as u8),
        left_marking: LaneMarkingType::None,
        right_marking: LaneMarkingType::None,
        lane_index: 0,
    })
}

fn wkey(w: &Waypoint) -> WpKey {
    (w.road_id, w.section_id, w.lane_id, w.s.to_bits())
}

fn lkey(l: &Location) -> LocKey {
    (l.x.to_bits(), l.y.to_bits(), l.z.to_bits())
}

struct Replay {
    topology: Vec<(Waypoint, Waypoint)>,
    next: HashMap<WpKey, Vec<Waypoint>>,
    left: HashMap<WpKey, Option<Waypoint>>,
    right: HashMap<WpKey, Option<Waypoint>>,
    get: HashMap<LocKey, Option<Waypoint>>,
    misses: RefCell<Vec<String>>,
}

impl Replay {
    fn miss(&self, what: String) {
        self.misses.borrow_mut().push(what);
    }
}

impl RoadNetwork for Replay {
    fn topology(&self) -> Vec<(Waypoint, Waypoint)> {
        self.topology.clone()
    }
    fn next(&self, wp: &Waypoint, d: f64) -> Vec<Waypoint> {
        assert_eq!(d, 1.0);
        self.next.get(&wkey(wp)).cloned().unwrap_or_else(|| {
            self.miss(format!("next of {:?}", wkey(wp)));
            vec![]
        })
    }
    fn driving_waypoint(&self, l: Location) -> Option<Waypoint> {
        self.get.get(&lkey(&l)).copied().unwrap_or_else(|| {
            self.miss(format!("get_waypoint at {l:?}"));
            None
        })
    }
    fn left_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        self.left.get(&wkey(wp)).copied().unwrap_or_else(|| {
            self.miss(format!("left lane of {:?}", wkey(wp)));
            None
        })
    }
    fn right_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        self.right.get(&wkey(wp)).copied().unwrap_or_else(|| {
            self.miss(format!("right lane of {:?}", wkey(wp)));
            None
        })
    }
}

fn load(v: &Value) -> Replay {
    let pairs = |k: &str| v[k].as_array().unwrap().iter();
    Replay {
        topology: pairs("topology")
            .map(|p| (wp_of(&p[0]).unwrap(), wp_of(&p[1]).unwrap()))
            .collect(),
        next: pairs("next")
            .map(|p| {
                let q = wp_of(&p[0]).unwrap();
                let a = p[1]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|w| wp_of(w).unwrap())
                    .collect();
                (wkey(&q), a)
            })
            .collect(),
        left: pairs("left")
            .map(|p| (wkey(&wp_of(&p[0]).unwrap()), wp_of(&p[1])))
            .collect(),
        right: pairs("right")
            .map(|p| (wkey(&wp_of(&p[0]).unwrap()), wp_of(&p[1])))
            .collect(),
        get: pairs("get_waypoint")
            .map(|p| {
                let l = &p[0];
                let loc = Location::new(
                    l[0].as_f64().unwrap(),
                    l[1].as_f64().unwrap(),
                    l[2].as_f64().unwrap(),
                );
                (lkey(&loc), wp_of(&p[1]))
            })
            .collect(),
        misses: RefCell::new(vec![]),
    }
}

#[test]
fn planner_reproduces_carla_routes_from_carla_map_answers() {
    let Some(dir) = std::env::var_os("PRIBOOT_GRP_REF_DIR").map(PathBuf::from) else {
        eprintln!(
            "PRIBOOT_GRP_REF_DIR not set: nothing to replay (see scripts/grp_replay_dump.py)"
        );
        return;
    };
    let mut problems = Vec::new();
    let mut compared = 0;
    for town in ["Town01", "Town02", "Town04", "Town06", "Town07", "Town10HD"] {
        let path = dir.join(format!("{town}_grp_replay.json"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let v: Value = serde_json::from_str(&text).unwrap();
        let net = load(&v);
        let planner = RoutePlanner::new(&net);
        for (i, r) in v["routes"].as_array().unwrap().iter().enumerate() {
            compared += 1;
            let kps: Vec<Location> = r["keypoints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    Location::new(
                        p[0].as_f64().unwrap(),
                        p[1].as_f64().unwrap(),
                        p[2].as_f64().unwrap(),
                    )
                })
                .collect();
            let dense = match planner.plan(&kps) {
                Ok(d) => d,
                Err(e) => {
                    problems.push(format!("{town} route {i}: {e}"));
                    continue;
                }
            };
            let want: Vec<(Location, (u32, u32, i32), String)> = r["dense"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    (
                        Location::new(
                            p[4].as_f64().unwrap(),
                            p[5].as_f64().unwrap(),
                            p[6].as_f64().unwrap(),
                        ),
                        (
                            p[0].as_u64().unwrap() as u32,
                            p[1].as_u64().unwrap() as u32,
                            p[2].as_i64().unwrap() as i32,
                        ),
                        p[7].as_str().unwrap().to_string(),
                    )
                })
                .collect();
            let n = want.len().min(dense.len());
            let bad = (0..n).find(|&k| {
                let p = &dense.points[k];
                let w = &p.waypoint;
                p.location() != want[k].0
                    || (w.road_id, w.section_id, w.lane_id) != want[k].1
                    || p.option.name() != want[k].2
            });
            if bad.is_some() || want.len() != dense.len() {
                let k = bad.unwrap_or(n);
                problems.push(format!(
                    "{town} route {i}: {} points vs CARLA {}, first difference at {k}: ours {:?} carla {:?}",
                    dense.len(),
                    want.len(),
                    dense.points.get(k).map(|p| (p.location(), p.waypoint.road_id, p.waypoint.lane_id, p.option.name())),
                    want.get(k)
                ));
            }
        }
        let misses = net.misses.borrow();
        if !misses.is_empty() {
            problems.push(format!(
                "{town}: the planner asked {} questions CARLA's planner did not, first: {}",
                misses.len(),
                misses[0]
            ));
        }
    }
    eprintln!("{compared} routes replayed, {} problems", problems.len());
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
