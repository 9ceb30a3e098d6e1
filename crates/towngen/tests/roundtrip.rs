//! The generated town read back by priboot-map: it loads, its lane graph is strongly connected
//! with no dead end, waypoints cover every road, junction flags and lane-change permissions are
//! what the generator meant. Plus determinism. Small towns only, so this stays fast in debug.

use priboot_map::{LaneChange, LaneType, Map, Waypoint};
use priboot_towngen::{generate_town, generate_town_with_summary, TownSpec, TownSummary};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

/// The 500 m towns of seeds 1 and 2, generated and loaded once for all tests.
fn town(seed: u64) -> &'static (TownSummary, Map) {
    static TOWNS: [OnceLock<(TownSummary, Map)>; 2] = [OnceLock::new(), OnceLock::new()];
    TOWNS[(seed - 1) as usize].get_or_init(|| {
        let (text, sum) =
            generate_town_with_summary(&TownSpec::new(500.0, seed)).expect("generates");
        let map =
            Map::from_xodr_str("towngen", &text).expect("priboot-map loads the generated town");
        assert!(
            map.warnings().is_empty(),
            "loader warnings: {:?}",
            &map.warnings()[..map.warnings().len().min(5)]
        );
        (sum, map)
    })
}

#[test]
fn same_seed_gives_identical_bytes_and_other_seeds_differ() {
    let a = generate_town(&TownSpec::new(600.0, 7)).unwrap();
    let b = generate_town(&TownSpec::new(600.0, 7)).unwrap();
    assert!(a == b, "same spec, different text");
    let c = generate_town(&TownSpec::new(600.0, 8)).unwrap();
    assert_ne!(a, c);
    let d = generate_town(&TownSpec::new(900.0, 7)).unwrap();
    assert_ne!(a, d);
}

#[test]
fn many_seeds_and_sizes_generate_without_geometry_errors() {
    let mut variety = BTreeSet::new();
    for seed in 0..24 {
        let size = 300.0 + 100.0 * (seed % 8) as f64;
        let (_, s) = generate_town_with_summary(&TownSpec::new(size, seed)).unwrap();
        assert_eq!(s.signalised_junctions + s.stop_junctions, s.junctions);
        assert!(s.junctions >= 1 && s.streets >= 4 && s.driving_lane_km > 0.0);
        variety.insert((s.signalised_junctions > 0, s.stop_junctions > 0));
    }
    assert!(
        variety.contains(&(true, true)),
        "no town mixes signals and stop signs"
    );
}

fn strongly_connected(n: usize, edges: &[(usize, usize)]) -> (usize, usize) {
    let reach = |fwd: bool| {
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in edges {
            if fwd {
                adj[a].push(b)
            } else {
                adj[b].push(a)
            }
        }
        let mut seen = vec![false; n];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(v) = stack.pop() {
            for &w in &adj[v] {
                if !seen[w] {
                    seen[w] = true;
                    stack.push(w);
                }
            }
        }
        seen.iter().filter(|&&s| s).count()
    };
    (reach(true), reach(false))
}

fn by_lane(map: &Map) -> BTreeMap<u32, Vec<Waypoint>> {
    let mut out: BTreeMap<u32, Vec<Waypoint>> = BTreeMap::new();
    for w in map.generate_waypoints(2.0) {
        out.entry(w.lane_index).or_default().push(w);
    }
    out
}

#[test]
fn lane_graph_is_strongly_connected_without_dead_ends() {
    for seed in [1, 2] {
        let (_, map) = town(seed);
        let topo = map.topology();
        let mut edges = Vec::new();
        let mut lanes = BTreeSet::new();
        for (a, b) in &topo {
            assert_ne!(
                a.lane_index, b.lane_index,
                "seed {seed}: dead end at road {} lane {}",
                a.road_id, a.lane_id
            );
            lanes.insert(a.lane_index);
            lanes.insert(b.lane_index);
            edges.push((a.lane_index as usize, b.lane_index as usize));
        }
        // Permitted lane changes to a same-direction driving lane of the same road.
        for ws in by_lane(map).values() {
            let w = ws[ws.len() / 2];
            for (ok, other) in [
                (w.lane_change.allows_right(), map.right_lane(&w)),
                (w.lane_change.allows_left(), map.left_lane(&w)),
            ] {
                if let Some(o) = other
                    .filter(|o| ok && o.lane_type == LaneType::DRIVING && o.lane_id * w.lane_id > 0)
                {
                    edges.push((w.lane_index as usize, o.lane_index as usize));
                }
            }
        }
        let driving = map
            .lanes()
            .iter()
            .filter(|l| l.lane_type == LaneType::DRIVING)
            .count();
        assert_eq!(
            lanes.len(),
            driving,
            "seed {seed}: driving lanes missing from the topology"
        );
        // Renumber densely from lane 0 of the topology.
        let index: BTreeMap<usize, usize> = lanes
            .iter()
            .enumerate()
            .map(|(i, &l)| (l as usize, i))
            .collect();
        let dense: Vec<(usize, usize)> = edges.iter().map(|(a, b)| (index[a], index[b])).collect();
        let (fwd, bwd) = strongly_connected(lanes.len(), &dense);
        assert_eq!(
            (fwd, bwd),
            (lanes.len(), lanes.len()),
            "seed {seed}: not strongly connected"
        );
    }
}

#[test]
fn waypoints_cover_every_road_and_junction_flags_match_the_file() {
    let (sum, map) = town(2);
    let odr = map.opendrive();
    assert_eq!(odr.roads.len(), sum.roads);
    assert_eq!(odr.junctions.len(), sum.junctions);
    let wps = map.generate_waypoints(2.0);
    let seen: BTreeSet<u32> = wps.iter().map(|w| w.road_id).collect();
    assert_eq!(
        seen.len(),
        sum.roads - sum.walkway_roads,
        "every road but the walkways has a driving lane, so waypoints"
    );
    assert!(
        sum.walkway_roads > 0,
        "the test town should have T-junctions"
    );
    let junction_of: BTreeMap<u32, i64> = odr
        .roads
        .iter()
        .map(|r| (r.id, r.junction as i64))
        .collect();
    for w in &wps {
        let j = junction_of[&w.road_id];
        assert_eq!(w.is_junction, j >= 0, "road {}", w.road_id);
        if w.is_junction {
            assert_eq!(w.junction_id as i64, j);
        }
    }
    assert!(wps.iter().any(|w| w.is_junction) && wps.iter().any(|w| !w.is_junction));
}

#[test]
fn lane_changes_only_between_same_direction_lanes() {
    let (_, map) = town(1);
    let mut multi = 0;
    for ws in by_lane(map).values() {
        let w = ws[ws.len() / 2];
        if w.is_junction {
            assert_eq!(
                w.lane_change,
                LaneChange::None,
                "no lane changes inside junctions"
            );
            continue;
        }
        let lanes_this_way = map
            .lanes()
            .iter()
            .filter(|l| {
                l.road_id == w.road_id
                    && l.lane_type == LaneType::DRIVING
                    && l.lane_id * w.lane_id > 0
            })
            .count() as i32;
        let k = w.lane_id.abs();
        let want = match (lanes_this_way, k) {
            (1, _) => LaneChange::None,
            (_, 1) => LaneChange::Right,
            (n, k) if k == n => LaneChange::Left,
            _ => LaneChange::Both,
        };
        multi += (lanes_this_way > 1) as usize;
        assert_eq!(
            w.lane_change, want,
            "road {} lane {} of {lanes_this_way}",
            w.road_id, w.lane_id
        );
    }
    assert!(multi > 0, "the test town should have multi-lane streets");
}

#[test]
fn every_connecting_road_of_a_controlled_approach_is_governed_by_its_light_or_stop_sign() {
    use priboot_map::SignalKind;
    let (sum, map) = town(1);
    let odr = map.opendrive();
    let signalised: BTreeSet<i32> = odr
        .junctions
        .iter()
        .filter(|j| !j.controllers.is_empty())
        .map(|j| j.id)
        .collect();
    assert_eq!(signalised.len(), sum.signalised_junctions);
    let (mut lights, mut stops) = (0, 0);
    for road in odr.roads.iter().filter(|r| r.junction >= 0) {
        let start = map
            .waypoint_xodr(road.id, -1, 0.0)
            .expect("junction roads have a lane -1");
        if start.lane_type != LaneType::DRIVING {
            continue; // a walkway (curb + sidewalk only)
        }
        let governing: Vec<_> = map
            .signals_for_lane(&start)
            .into_iter()
            .filter(|(s, ahead)| s.is_reference && (0.0..=1.0).contains(ahead))
            .collect();
        if signalised.contains(&road.junction) {
            assert!(
                governing
                    .iter()
                    .any(|(s, _)| s.kind == SignalKind::TrafficLight),
                "road {} of signalised junction {} has no light at its entry",
                road.id,
                road.junction
            );
            lights += 1;
        } else if governing.iter().any(|(s, _)| s.kind == SignalKind::Stop) {
            stops += 1;
        }
    }
    assert!(lights > 0 && stops > 0, "lights {lights}, stops {stops}");
    // Speed signs: km/h values read back as m/s, governing their direction's driving lanes.
    let speeds: Vec<_> = map
        .signals()
        .iter()
        .filter(|s| s.kind == SignalKind::SpeedLimit)
        .collect();
    assert_eq!(speeds.len(), sum.speed_signs);
    for s in speeds {
        let kmh = s.speed_limit_mps.expect("speed sign value") * 3.6;
        assert!(
            [30.0, 40.0, 50.0, 60.0]
                .iter()
                .any(|v| (v - kmh).abs() < 1e-9),
            "{kmh} km/h"
        );
        assert!(!s.lanes.is_empty() && s.lanes.iter().all(|&l| (l < 0) == (s.lanes[0] < 0)));
    }
}
