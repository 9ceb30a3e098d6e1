//! Scripted drives on real CARLA towns (OpenDRIVE from ../shared/data/maps): a route that
//! finishes Perfect, one that ends blocked, red lights and stop signs found through the
//! map's signals, and the nearest-lane query against CARLA's own answers.

use priboot_criteria::criteria::red_light::prepare_light;
use priboot_criteria::geom::carla_distance;
use priboot_criteria::*;
use priboot_map::{LaneType, Location, Map, Rotation, Transform, Waypoint};
use priboot_scoring::{score_route, ScoringRules};
use std::sync::OnceLock;

fn data(rel: &str) -> String {
    format!("{}/../../../shared/data/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn town(name: &str) -> &'static Map {
    static T01: OnceLock<Map> = OnceLock::new();
    static T02: OnceLock<Map> = OnceLock::new();
    static T10: OnceLock<Map> = OnceLock::new();
    let cell = match name {
        "Town01" => &T01,
        "Town02" => &T02,
        "Town10HD" => &T10,
        _ => panic!("no cache for {name}"),
    };
    cell.get_or_init(|| Map::from_file(data(&format!("maps/{name}.xodr"))).unwrap())
}

/// A dense route: `back` m before `wp` then `ahead` m after it, every metre along the lane
/// (first successor at forks), as waypoint transforms.
fn route_through(map: &Map, wp: &Waypoint, back: f64, ahead: f64) -> Vec<Transform> {
    let start = map.previous(wp, back).into_iter().next().unwrap_or(*wp);
    let mut out = vec![start.transform];
    let mut cur = start;
    let n = (back + ahead).round() as usize;
    for _ in 0..n {
        match map.next(&cur, 1.0).into_iter().next() {
            Some(w) => {
                out.push(w.transform);
                cur = w;
            }
            None => break,
        }
    }
    out
}

/// Pose at arc length `s` along the route polyline, facing along the segment.
fn pose_at(route: &[Transform], s: f64) -> Transform {
    let mut acc = 0.0;
    for w in route.windows(2) {
        let (a, b) = (w[0].location, w[1].location);
        let d = a.distance(&b);
        if acc + d >= s && d > 0.0 {
            let f = (s - acc) / d;
            return Transform {
                location: Location::new(
                    a.x + f * (b.x - a.x),
                    a.y + f * (b.y - a.y),
                    a.z + f * (b.z - a.z),
                ),
                rotation: Rotation {
                    pitch: 0.0,
                    yaw: (b.y - a.y).atan2(b.x - a.x).to_degrees(),
                    roll: 0.0,
                },
            };
        }
        acc += d;
    }
    // Past the end: straight on along the last segment.
    let (a, b) = (
        route[route.len() - 2].location,
        route[route.len() - 1].location,
    );
    let d = a.distance(&b).max(1e-9);
    let f = (s - acc) / d;
    Transform {
        location: Location::new(b.x + f * (b.x - a.x), b.y + f * (b.y - a.y), b.z),
        rotation: Rotation {
            pitch: 0.0,
            yaw: (b.y - a.y).atan2(b.x - a.x).to_degrees(),
            roll: 0.0,
        },
    }
}

struct Outcome {
    t: f64,
    ended: Option<EndReason>,
    events: Vec<Infraction>,
    zone_ticks: u32,
}

impl Outcome {
    /// The events of one kind.
    fn of_kind(&self, kind: priboot_scoring::InfractionKind) -> Vec<&Infraction> {
        self.events.iter().filter(|e| e.kind == kind).collect()
    }
}

/// Drives the route with speed `v(s)` (m/s at arc length s) and all lights in `state`.
fn drive<N: RoadNetwork>(
    r: &mut RouteCriteria<N>,
    route: &[Transform],
    max_t: f64,
    light_state: LightState,
    v: impl Fn(f64, f64) -> f64,
) -> Outcome {
    let states: Vec<(u64, LightState)> = r
        .traffic_lights()
        .iter()
        .map(|l| (l.id, light_state))
        .collect();
    let (mut t, mut s) = (0.0, 0.0);
    let mut out = Outcome {
        t: 0.0,
        ended: None,
        events: Vec::new(),
        zone_ticks: 0,
    };
    while t < max_t {
        t += LB_FIXED_DELTA_S;
        let speed = v(s, t);
        s += speed * LB_FIXED_DELTA_S;
        let pose = pose_at(route, s);
        let f = pose.forward();
        let mut input = TickInput::ego(t, pose, Location::new(speed * f.x, speed * f.y, 0.0));
        input.traffic_lights = &states;
        let o = r.tick(&input);
        out.events.extend(o.events);
        out.zone_ticks += o.active_stop_zone.is_some() as u32;
        if o.ended.is_some() {
            out.ended = o.ended;
            break;
        }
    }
    out.t = t;
    out
}

/// Drives the route at 8 m/s (0.4 m a tick), `lateral_m` to the right of it (left if
/// negative) over the arc lengths `beside`, sending `hooks` in the first tick, until the
/// route ends. Returns the game time.
fn drive_beside<N: RoadNetwork>(
    r: &mut RouteCriteria<N>,
    route: &[Transform],
    beside: std::ops::Range<f64>,
    lateral_m: f64,
    hooks: &[ScenarioHook],
) -> f64 {
    let (mut t, mut s) = (0.0, 0.0);
    let mut first = true;
    loop {
        t += 0.05;
        s += 0.4;
        let mut pose = pose_at(route, s);
        if beside.contains(&s) {
            // Right of travel is (-sin, cos): CARLA's frame is left-handed.
            let (sy, cy) = pose.rotation.yaw.to_radians().sin_cos();
            pose.location.x -= lateral_m * sy;
            pose.location.y += lateral_m * cy;
        }
        let f = pose.forward();
        let mut input = TickInput::ego(t, pose, Location::new(8.0 * f.x, 8.0 * f.y, 0.0));
        if first {
            input.hooks = hooks;
            first = false;
        }
        if r.tick(&input).ended.is_some() {
            return t;
        }
        assert!(t < 100.0);
    }
}

/// A driving waypoint on a plain road of Town01, away from junctions, with 400 m ahead.
fn town01_start(map: &Map) -> Waypoint {
    map.waypoint_xodr(8, -1, 5.0)
        .expect("Town01 road 8 lane -1")
}

#[test]
fn town01_scripted_route_finishes_perfect() {
    let map = town("Town01");
    let route = route_through(map, &town01_start(map), 0.0, 400.0);
    assert!(route.len() > 300);
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    let o = drive(&mut r, &route, 200.0, LightState::Green, |_, _| 8.0);
    assert_eq!(o.ended, Some(EndReason::Completed));
    assert!(o.events.is_empty(), "{:#?}", o.events);
    // The Leaderboard's length: the first point lifted 0.5 m, single-precision segments.
    let mut lifted = route.clone();
    lifted[0].location.z += EGO_SPAWN_LIFT_M;
    let expected_len: f64 = lifted
        .windows(2)
        .map(|w| carla_distance(&w[0].location, &w[1].location))
        .sum();
    let rec = r.finish(RunMeta::new("RouteScenario_0_rep0", 0, o.t, 3.5));
    assert_eq!(rec.status, "Perfect");
    assert_eq!(rec.num_infractions, 0);
    assert_eq!(
        rec.meta.route_length,
        priboot_scoring::messages::round_to(expected_len, 3)
    );
    let json = serde_json::to_string(&rec).unwrap();
    let keys = [
        "\"index\"",
        "\"route_id\"",
        "\"status\"",
        "\"num_infractions\"",
        "\"infractions\"",
        "\"scores\"",
        "\"meta\"",
    ];
    let at: Vec<usize> = keys.iter().map(|k| json.find(k).unwrap()).collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "key order: {json}");
    assert!(
        json.contains(r#""scores":{"score_route":100,"score_penalty":1.0,"score_composed":100.0}"#)
    );
    let rescored = score_route(&rec, &ScoringRules::default());
    assert_eq!(rescored.driving_score, 100.0);
}

#[test]
fn town01_standing_still_is_blocked() {
    let map = town("Town01");
    let route = route_through(map, &town01_start(map), 0.0, 400.0);
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::PRIBOOT).unwrap();
    let o = drive(&mut r, &route, 400.0, LightState::Green, |s, _| {
        if s < 100.0 {
            8.0
        } else {
            0.0
        }
    });
    assert_eq!(o.ended, Some(EndReason::AgentBlocked));
    assert_eq!(o.events.len(), 1);
    let rec = r.finish(RunMeta::new("RouteScenario_7_rep1", 4, o.t, 20.0));
    assert_eq!(rec.status, "Failed - Agent got blocked");
    assert_eq!(rec.num_infractions, 1);
    assert_eq!(rec.infractions.vehicle_blocked.len(), 1);
    assert!(rec.infractions.vehicle_blocked[0].starts_with("Agent got blocked at (x="));
    assert!(
        rec.scores.score_route > 20.0 && rec.scores.score_route < 30.0,
        "{}",
        rec.scores.score_route
    );
    assert_eq!(rec.scores.score_penalty, 1.0);
    assert_eq!(rec.scores.score_composed, rec.scores.score_route);
    // The Leaderboard layout, whole.
    let json = serde_json::to_string(&rec).unwrap();
    assert!(json.starts_with(r#"{"index":4,"route_id":"RouteScenario_7_rep1","status":"Failed - Agent got blocked","num_infractions":1,"infractions":{"collisions_layout":[],"#), "{json}");
    assert!(json.contains(r#""route_dev":[],"vehicle_blocked":["Agent got blocked at (x="#));
    assert!(
        json.ends_with(&format!(
            r#""meta":{{"route_length":{},"duration_game":{},"duration_system":20.0}}}}"#,
            priboot_scoring::messages::python_float_repr(rec.meta.route_length),
            priboot_scoring::messages::python_float_repr(rec.meta.duration_game)
        )),
        "{json}"
    );
}

/// A Town01 light, its stop waypoint, and a route through it.
fn town01_light_route() -> (&'static Map, TrafficLightSpec, Waypoint, Vec<Transform>) {
    let map = town("Town01");
    let net = MapNetwork::new(map);
    let lights = signals_from_map(map).traffic_lights;
    let light = lights.into_iter().find(|l| l.id == 362).expect("light 362");
    let prepared = prepare_light(&light, &net);
    assert!(!prepared.stop_waypoints.is_empty());
    let stop_wp = prepared.stop_waypoints[0];
    assert!(!stop_wp.is_junction);
    let route = route_through(map, &stop_wp, 40.0, 40.0);
    (map, light, stop_wp, route)
}

#[test]
fn town01_running_a_red_light_is_caught_once() {
    let (map, light, _, route) = town01_light_route();
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    let o = drive(&mut r, &route, 60.0, LightState::Red, |_, _| 8.0);
    let red = o.of_kind(priboot_scoring::InfractionKind::RedLight);
    assert_eq!(red.len(), 1, "{:#?}", o.events);
    assert!(red[0]
        .message
        .starts_with(&format!("Agent ran a red light {} at (x=", light.id)));
    assert_eq!(o.ended, Some(EndReason::Completed));
    let rec = r.finish(RunMeta::new("RouteScenario_1_rep0", 1, o.t, 1.0));
    assert_eq!(rec.status, "Completed");
    assert_eq!(rec.scores.score_penalty, 0.7);
    // Green: nothing.
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    let o = drive(&mut r, &route, 60.0, LightState::Green, |_, _| 8.0);
    assert!(o.events.is_empty(), "{:#?}", o.events);
}

#[test]
fn town01_waiting_at_a_red_light_is_fine() {
    let (map, _, _, route) = town01_light_route();
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    // The stop waypoint is 40 m along the route: halt 2 m before it, for 20 s.
    let o = drive(&mut r, &route, 20.0, LightState::Red, |s, _| {
        if s < 38.0 {
            6.0
        } else {
            0.0
        }
    });
    assert!(o.events.is_empty(), "{:#?}", o.events);
    assert_eq!(o.ended, None);
    assert!(r.route_completion() > 40.0 && r.route_completion() < 50.0);
}

/// A Town10HD stop sign and a route through its lane.
fn town10_stop_route() -> (&'static Map, StopSignSpec, Vec<Transform>, f64) {
    let map = town("Town10HD");
    let net = MapNetwork::new(map);
    let stop = signals_from_map(map)
        .stop_signs
        .into_iter()
        .next()
        .expect("a stop sign");
    let wp = net
        .waypoint(&stop.trigger_centre(), LaneType::DRIVING)
        .unwrap();
    assert!(wp.location().distance(&stop.trigger_centre()) < 0.5);
    let route = route_through(map, &wp, 40.0, 40.0);
    (map, stop, route, 40.0)
}

#[test]
fn town10hd_rolling_through_a_stop_fails() {
    let (map, stop, route, _) = town10_stop_route();
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    let o = drive(&mut r, &route, 60.0, LightState::Green, |_, _| 6.0);
    let stops = o.of_kind(priboot_scoring::InfractionKind::StopSign);
    assert_eq!(stops.len(), 1, "{:#?}", o.events);
    assert!(stops[0]
        .message
        .starts_with(&format!("Agent ran a stop with id={} at (x=", stop.id)));
    assert!(o.zone_ticks > 0, "the BEV's stop zone was shown");
}

#[test]
fn town10hd_stopping_at_the_line_passes() {
    let (map, _, route, at) = town10_stop_route();
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    // Brake to a halt at the box centre for 1 s, then go on.
    let o = drive(&mut r, &route, 60.0, LightState::Green, |s, t| {
        if (at - 0.5..at).contains(&s) && t < 30.0 {
            if s > at - 0.4 {
                0.0
            } else {
                1.0
            }
        } else {
            6.0
        }
    });
    let stops = o.of_kind(priboot_scoring::InfractionKind::StopSign);
    assert!(stops.is_empty(), "{:#?}", o.events);
    assert!(o.zone_ticks > 0);
}

/// The outside-lanes decision with our nearest-lane query against CARLA's own answers for
/// 4000 seeded points on Town01 and Town02 (`carla_reference/*_queries.csv`).
#[test]
fn nearest_lane_matches_carla_for_the_outside_lanes_decision() {
    let dir = std::env::var("PRIBOOT_CARLA_REF_DIR").unwrap_or_else(|_| data("carla_reference"));
    for name in ["Town01", "Town02"] {
        let map = town(name);
        let net = MapNetwork::new(map);
        let text = std::fs::read_to_string(format!("{dir}/{name}_queries.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
        let (qx, qy, qz) = (col("qx"), col("qy"), col("qz"));
        let (dr, dl, dx, dy, dz, dw) = (
            col("drv_road_id"),
            col("drv_lane_id"),
            col("drv_x"),
            col("drv_y"),
            col("drv_z"),
            col("drv_lane_width"),
        );
        let (px, py, pz, pw) = (
            col("park_x"),
            col("park_y"),
            col("park_z"),
            col("park_lane_width"),
        );
        let (mut n, mut same_lane, mut same_decision) = (0, 0, 0);
        for line in lines {
            let c: Vec<&str> = line.split(',').collect();
            let f = |i: usize| c[i].parse::<f64>().ok();
            let q = Location::new(f(qx).unwrap(), f(qy).unwrap(), f(qz).unwrap());
            let carla_drv = Location::new(f(dx).unwrap(), f(dy).unwrap(), f(dz).unwrap());
            let carla_park = f(px).map(|x| {
                (
                    Location::new(x, f(py).unwrap(), f(pz).unwrap()),
                    f(pw).unwrap(),
                )
            });
            let carla_outside = {
                let d = (q.distance(&carla_drv), f(dw).unwrap());
                let chosen = match carla_park {
                    Some((p, w)) if d.0 >= q.distance(&p) => (q.distance(&p), w),
                    _ => d,
                };
                chosen.0 > chosen.1 / 2.0 + 0.5
            };
            let ours_d = net.waypoint(&q, LaneType::DRIVING).unwrap();
            let ours_p = net.waypoint(&q, LaneType::PARKING);
            let ours_outside =
                priboot_criteria::criteria::outside_route_lanes::is_outside_driving_lanes(
                    &q,
                    Some(&ours_d),
                    ours_p.as_ref(),
                );
            n += 1;
            same_lane += (ours_d.road_id as i64 == c[dr].parse::<i64>().unwrap()
                && ours_d.lane_id as i64 == c[dl].parse::<i64>().unwrap())
                as u32;
            same_decision += (ours_outside == carla_outside) as u32;
        }
        let lane_rate = same_lane as f64 / n as f64;
        let decision_rate = same_decision as f64 / n as f64;
        println!("{name}: {n} points, same road/lane {lane_rate:.4}, same outside decision {decision_rate:.4}");
        assert!(lane_rate > 0.995, "{name}: {lane_rate}");
        assert!(decision_rate > 0.995, "{name}: {decision_rate}");
    }
}

#[test]
fn every_town_signal_gets_a_volume_before_its_junction() {
    for (name, lights, stops) in [("Town01", 36, 0), ("Town10HD", 17, 3)] {
        let map = town(name);
        let net = MapNetwork::new(map);
        let s = signals_from_map(map);
        assert_eq!(
            (s.traffic_lights.len(), s.stop_signs.len()),
            (lights, stops),
            "{name}: {:?}",
            s.skipped
        );
        for l in &s.traffic_lights {
            let p = prepare_light(l, &net);
            assert!(!p.stop_waypoints.is_empty(), "{name} light {}", l.id);
            for wp in &p.stop_waypoints {
                assert!(!wp.is_junction, "{name} light {}", l.id);
                // The stop line is at the junction entry: the next 0.5 m is in the junction.
                assert!(
                    net.next(wp, 0.5).is_none_or(|n| n.is_junction),
                    "{name} light {}",
                    l.id
                );
                assert!(wp.location().distance(&p.centre) < 15.0);
            }
        }
        for st in &s.stop_signs {
            let wp = net
                .waypoint(&st.trigger_centre(), LaneType::DRIVING)
                .unwrap();
            assert!(
                !wp.is_junction && wp.location().distance(&st.trigger_centre()) < 0.5,
                "{name} stop {}",
                st.id
            );
        }
    }
}

#[test]
fn garbage_input_neither_panics_nor_invents_events() {
    let map = town("Town01");
    let route = route_through(map, &town01_start(map), 0.0, 100.0);
    let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
    let nan = f64::NAN;
    let bad = Transform {
        location: Location::new(nan, f64::INFINITY, nan),
        rotation: Rotation {
            pitch: nan,
            yaw: nan,
            roll: 0.0,
        },
    };
    for k in 1..50 {
        let mut input = TickInput::ego(0.05 * k as f64, bad, Location::new(nan, nan, nan));
        input.ego_speed_limit_kmh = nan;
        let out = r.tick(&input);
        assert!(out
            .events
            .iter()
            .all(|e| e.kind != priboot_scoring::InfractionKind::RouteDeviation));
    }
    assert!(RouteCriteria::new(map, &route[..1], CriteriaConfig::LB20).is_err());
    let rec = r.finish(RunMeta::new("RouteScenario_0_rep0", 0, 2.5, 0.1));
    assert!(rec.status.starts_with("Failed"));
}

/// `meta.route_length` of real Bench2Drive routes: planned with `priboot-routes`, measured by
/// the criteria (first point lifted 0.5 m, single-precision segment lengths), against what
/// CARLA's Leaderboard recorded in the results files.
#[test]
fn route_length_matches_the_recorded_bench2drive_lengths() {
    use priboot_routes::{read_route_file, RoutePlanner};
    let mut recorded = std::collections::BTreeMap::new();
    for f in [
        "b2d_pdm_lite_eval_bench2drive220_0.json",
        "b2d_tfpp_eval_bench2drive220_0.json",
        "b2dzoo_VAD_merged.json",
    ] {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(data(&format!("results/{f}"))).unwrap())
                .unwrap();
        for rec in v["_checkpoint"]["records"].as_array().unwrap() {
            let id = rec["route_id"]
                .as_str()
                .unwrap()
                .trim_start_matches("RouteScenario_")
                .split("_rep")
                .next()
                .unwrap()
                .to_string();
            recorded.insert(id, rec["meta"]["route_length"].as_f64().unwrap());
        }
    }
    let file = read_route_file(std::path::Path::new(&data("routes/bench2drive220.xml"))).unwrap();
    let (mut n, mut exact) = (0, 0);
    for name in ["Town01", "Town02", "Town10HD"] {
        let map = town(name);
        let planner = RoutePlanner::new(map);
        for route in file.routes.iter().filter(|r| r.town == name) {
            let dense = planner.plan(&route.keypoints).unwrap();
            let transforms: Vec<Transform> =
                dense.points.iter().map(|p| p.waypoint.transform).collect();
            let r = RouteCriteria::new(map, &transforms, CriteriaConfig::BENCH2DRIVE).unwrap();
            let want = recorded[&route.id];
            let got = r.route_length_m();
            println!("route {} {name}: {got:.3} vs recorded {want:.3}", route.id);
            assert!(
                (got - want).abs() <= 0.0015,
                "route {}: {got} vs {want}",
                route.id
            );
            n += 1;
            exact += (got == want) as u32;
        }
    }
    println!("{exact} of {n} exact");
    assert!(n >= 12 && exact * 10 >= n * 9, "{exact} of {n}");
}

/// Overtaking through the opposite lane of a real two-way road counts as outside the route
/// lanes (the lane-yaw jump toggles the wrong-lane state), unless a scenario switched the
/// wrong-direction test off.
#[test]
fn town01_driving_in_the_opposite_lane_is_counted() {
    let map = town("Town01");
    let route = route_through(map, &town01_start(map), 0.0, 400.0);
    // Route points whose lane has an opposite-direction lane on its left, away from junctions.
    let net = MapNetwork::new(map);
    let ok: Vec<bool> = route
        .iter()
        .map(|t| {
            let wp = net.waypoint(&t.location, LaneType::DRIVING).unwrap();
            !wp.is_junction
                && map
                    .left_lane(&wp)
                    .is_some_and(|l| l.lane_type == LaneType::DRIVING && l.lane_id * wp.lane_id < 0)
        })
        .collect();
    let a = (0..ok.len() - 60)
        .find(|&i| ok[i..i + 60].iter().all(|&b| b))
        .expect("60 m of two-way road");
    let (from, to) = (a as f64 + 10.0, a as f64 + 50.0);
    for (switch, want_m) in [(None, 40.0), (Some(false), 0.0)] {
        let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
        let hooks: Vec<ScenarioHook> = switch
            .map(ScenarioHook::SwitchWrongDirectionTest)
            .into_iter()
            .collect();
        // 4 m to the driver's left.
        let t = drive_beside(&mut r, &route, from..to, -4.0, &hooks);
        let got = r.outside_route_lanes().map(|(m, _)| m).unwrap_or(0.0);
        assert!(
            (got - want_m).abs() <= 1.5,
            "switch {switch:?}: {got} m, want {want_m}"
        );
        let rec = r.finish(RunMeta::new("RouteScenario_2_rep0", 2, t, 1.0));
        assert_eq!(
            rec.status,
            if want_m > 0.0 { "Completed" } else { "Perfect" }
        );
    }
}

/// Leaving the road to the right counts as outside the route lanes, unless a scenario
/// (ParkingExit) switched that part of the test off.
#[test]
fn town01_leaving_the_road_is_counted_unless_switched_off() {
    let map = town("Town01");
    let route = route_through(map, &town01_start(map), 0.0, 300.0);
    let (from, to) = (100.0, 140.0);
    let mut got_m = Vec::new();
    for switch in [None, Some(false)] {
        let mut r = RouteCriteria::new(map, &route, CriteriaConfig::LB20).unwrap();
        let hooks: Vec<ScenarioHook> = switch
            .map(ScenarioHook::SwitchOutsideRouteLanesTest)
            .into_iter()
            .collect();
        // 8 m to the driver's right: off the road.
        drive_beside(&mut r, &route, from..to, 8.0, &hooks);
        got_m.push(r.outside_route_lanes().map(|(m, _)| m).unwrap_or(0.0));
    }
    assert!(got_m[0] > 20.0, "judged: {} m outside", got_m[0]);
    assert_eq!(got_m[1], 0.0, "switched off");
}
