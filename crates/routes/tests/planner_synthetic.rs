//! The planner on tiny hand-made networks of straight lanes, where every answer can be worked
//! out by hand: sampling and end of route, lane-change edges, turn decisions, errors.

use priboot_map::{LaneChange, LaneMarkingType, LaneType, Location, Rotation, Transform, Waypoint};
use priboot_routes::{PlanError, RoadNetwork, RoadOption, RoutePlanner};

/// A lane along a polyline (CARLA frame, z = 0), driven from its first point.
struct Lane {
    road_id: u32,
    lane_id: i32,
    pts: Vec<(f64, f64)>,
    junction: bool,
    successors: Vec<usize>,
    left: Option<usize>,
    right: Option<usize>,
    change: LaneChange,
}

struct Net {
    lanes: Vec<Lane>,
}

fn lane(road_id: u32, lane_id: i32, a: (f64, f64), b: (f64, f64)) -> Lane {
    poly(road_id, lane_id, vec![a, b])
}

fn poly(road_id: u32, lane_id: i32, pts: Vec<(f64, f64)>) -> Lane {
    Lane {
        road_id,
        lane_id,
        pts,
        junction: false,
        successors: vec![],
        left: None,
        right: None,
        change: LaneChange::None,
    }
}

impl Net {
    fn len(&self, k: usize) -> f64 {
        let p = &self.lanes[k].pts;
        p.windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum()
    }
    /// Point and unit direction at distance `s` along lane `k`.
    fn at(&self, k: usize, s: f64) -> ((f64, f64), (f64, f64)) {
        let p = &self.lanes[k].pts;
        let mut rest = s;
        for (i, w) in p.windows(2).enumerate() {
            let n = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            let d = ((w[1].0 - w[0].0) / n, (w[1].1 - w[0].1) / n);
            if rest <= n || i == p.len() - 2 {
                return ((w[0].0 + d.0 * rest, w[0].1 + d.1 * rest), d);
            }
            rest -= n;
        }
        unreachable!()
    }
    fn wp(&self, k: usize, s: f64) -> Waypoint {
        let l = &self.lanes[k];
        let (a, (dx, dy)) = self.at(k, s);
        Waypoint {
            road_id: l.road_id,
            section_id: 0,
            lane_id: l.lane_id,
            s,
            transform: Transform {
                location: Location::new(a.0, a.1, 0.0),
                rotation: Rotation {
                    pitch: 0.0,
                    yaw: dy.atan2(dx).to_degrees(),
                    roll: 0.0,
                },
            },
            lane_width: 3.5,
            is_junction: l.junction,
            junction_id: if l.junction { 1 } else { -1 },
            lane_type: LaneType::DRIVING,
            lane_change: l.change,
            left_marking: LaneMarkingType::Broken,
            right_marking: LaneMarkingType::Broken,
            lane_index: k as u32,
        }
    }
}

impl RoadNetwork for Net {
    fn topology(&self) -> Vec<(Waypoint, Waypoint)> {
        let mut out = vec![];
        for (k, l) in self.lanes.iter().enumerate() {
            if l.successors.is_empty() {
                out.push((self.wp(k, 0.0), self.wp(k, self.len(k))));
            }
            for &n in &l.successors {
                out.push((self.wp(k, 0.0), self.wp(n, 0.0)));
            }
        }
        out
    }
    fn next(&self, wp: &Waypoint, d: f64) -> Vec<Waypoint> {
        let k = wp.lane_index as usize;
        let s = wp.s + d;
        if s <= self.len(k) {
            return vec![self.wp(k, s)];
        }
        let rest = s - self.len(k);
        self.lanes[k]
            .successors
            .iter()
            .flat_map(|&n| self.next(&self.wp(n, 0.0), rest))
            .collect()
    }
    fn driving_waypoint(&self, p: Location) -> Option<Waypoint> {
        let mut best: Option<(f64, Waypoint)> = None;
        // Brute force on a 5 cm grid of s: plenty for these tests.
        for k in 0..self.lanes.len() {
            let steps = (self.len(k) / 0.05).round() as usize;
            for i in 0..=steps {
                let w = self.wp(k, i as f64 * 0.05);
                let d = w.transform.location.distance(&p);
                if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
                    best = Some((d, w));
                }
            }
        }
        best.map(|(_, w)| w)
    }
    fn left_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        self.lanes[wp.lane_index as usize]
            .left
            .map(|k| self.wp(k, wp.s))
    }
    fn right_lane(&self, wp: &Waypoint) -> Option<Waypoint> {
        self.lanes[wp.lane_index as usize]
            .right
            .map(|k| self.wp(k, wp.s))
    }
}

fn loc(x: f64, y: f64) -> Location {
    Location::new(x, y, 0.0)
}

#[test]
fn single_lane_is_sampled_every_metre_and_stops_two_metres_short() {
    let net = Net {
        lanes: vec![lane(1, -1, (0.0, 0.0), (100.0, 0.0))],
    };
    let p = RoutePlanner::new(&net);
    let r = p.plan(&[loc(10.2, 0.3), loc(50.5, 0.0)]).unwrap();
    let xs: Vec<f64> = r.points.iter().map(|q| q.location().x).collect();
    // Starts at the sample closest to the origin (10), stops at the first sample within
    // 2 m of the destination (49: |49 - 50.5| = 1.5).
    assert_eq!(xs.first(), Some(&10.0));
    assert_eq!(xs.last(), Some(&49.0));
    assert_eq!(xs.len(), 40);
    assert!(r.points.iter().all(|q| q.option == RoadOption::LaneFollow));
    assert!((r.length_m() - 39.0).abs() < 1e-9);
    // The Leaderboard's length: first gap from 0.5 m above the first point.
    let lb = 38.0 + (1.0f64 + 0.25).sqrt();
    assert!((r.leaderboard_route_length_m() - (lb * 1000.0).round() / 1000.0).abs() < 1e-12);
}

#[test]
fn consecutive_pairs_repeat_nothing_but_continue() {
    let net = Net {
        lanes: vec![lane(1, -1, (0.0, 0.0), (100.0, 0.0))],
    };
    let p = RoutePlanner::new(&net);
    // Keypoints 2 m apart (Bench2Drive style), 2 cm behind the samples: each pair yields its
    // origin's sample only (the next one is 1.98 m from the destination: stop).
    let kps: Vec<Location> = (0..6).map(|i| loc(9.98 + 2.0 * i as f64, 0.0)).collect();
    let r = p.plan(&kps).unwrap();
    let xs: Vec<f64> = r.points.iter().map(|q| q.location().x).collect();
    assert_eq!(xs, vec![10.0, 12.0, 14.0, 16.0, 18.0]);
    // Exactly 2 m apart: 2.0 is not < 2.0, so each pair also takes the next sample, and the
    // next pair restarts at its own origin.
    let kps: Vec<Location> = (0..4).map(|i| loc(10.0 + 2.0 * i as f64, 0.0)).collect();
    let xs: Vec<f64> = p
        .plan(&kps)
        .unwrap()
        .points
        .iter()
        .map(|q| q.location().x)
        .collect();
    assert_eq!(xs, vec![10.0, 11.0, 12.0, 13.0, 14.0, 15.0]);
}

/// Two same-direction lanes (lane -1 inner, lane -2 outer) with lane change allowed.
fn two_lane_road() -> Net {
    let mut a = lane(1, -1, (0.0, 0.0), (200.0, 0.0));
    let mut b = lane(1, -2, (0.0, 3.5), (200.0, 3.5));
    a.right = Some(1);
    a.change = LaneChange::Right;
    b.left = Some(0);
    b.change = LaneChange::Left;
    Net { lanes: vec![a, b] }
}

#[test]
fn lane_change_edge_is_taken_when_the_destination_is_on_the_neighbour_lane() {
    let net = two_lane_road();
    let p = RoutePlanner::new(&net);
    let r = p.plan(&[loc(20.0, 0.0), loc(150.0, 3.5)]).unwrap();
    let opts: Vec<RoadOption> = r.points.iter().map(|q| q.option).collect();
    // The change happens from the origin: its waypoint, then 5 samples into the target lane.
    assert_eq!(opts[0], RoadOption::ChangeLaneRight);
    assert_eq!(opts[1], RoadOption::ChangeLaneRight);
    assert_eq!(r.points[0].location(), loc(20.0, 0.0));
    assert_eq!(r.points[1].location(), loc(25.0, 3.5));
    assert!(opts[2..].iter().all(|o| *o == RoadOption::LaneFollow));
    let last = r.points.last().unwrap().location();
    assert!(last.distance(&loc(150.0, 3.5)) < 2.0);
    assert!(r
        .points
        .iter()
        .all(|q| q.waypoint.lane_id == -1 || q.location().y == 3.5));
}

#[test]
fn no_lane_change_without_permission() {
    let mut net = two_lane_road();
    net.lanes[0].change = LaneChange::None;
    net.lanes[1].change = LaneChange::None;
    let p = RoutePlanner::new(&net);
    let e = p.plan(&[loc(20.0, 0.0), loc(150.0, 3.5)]).unwrap_err();
    assert!(matches!(e, PlanError::NoPath { from: 0 }), "{e}");
}

/// An approach road going +x into a junction at x = 100, with three connectors (left, straight,
/// right) leaving tangent to it, and an exit road after each. CARLA frame is left-handed: +y
/// is to the driver's right when driving +x.
fn junction() -> Net {
    let mut lanes = vec![lane(1, -1, (0.0, 0.0), (100.0, 0.0))];
    let exits = [
        // (connector end, exit road end)
        ((110.0, -10.0), (110.0, -100.0)), // left: towards -y
        ((120.0, 0.0), (200.0, 0.0)),      // straight
        ((110.0, 10.0), (110.0, 100.0)),   // right: towards +y
    ];
    for (i, (c, e)) in exits.iter().enumerate() {
        let ci = lanes.len();
        let mut conn = poly(10 + i as u32, -1, vec![(100.0, 0.0), (104.0, 0.0), *c]);
        conn.junction = true;
        conn.successors = vec![ci + 1];
        lanes.push(conn);
        lanes.push(lane(20 + i as u32, -1, *c, *e));
        lanes[0].successors.push(ci);
    }
    Net { lanes }
}

#[test]
fn turn_decisions_at_a_junction() {
    let net = junction();
    let p = RoutePlanner::new(&net);
    for (dest, want) in [
        (loc(110.0, -60.0), RoadOption::Left),
        (loc(160.0, 0.0), RoadOption::Straight),
        (loc(110.0, 60.0), RoadOption::Right),
    ] {
        let r = p.plan(&[loc(50.0, 0.0), dest]).unwrap();
        let in_junction: Vec<RoadOption> = r
            .points
            .iter()
            .filter(|q| q.waypoint.is_junction)
            .map(|q| q.option)
            .collect();
        // The first junction point closes the approach edge (its exit waypoint) and keeps
        // LANEFOLLOW; the connector repeats it and carries the turn.
        assert_eq!(in_junction[0], RoadOption::LaneFollow);
        assert!(in_junction.len() > 5);
        assert!(
            in_junction[1..].iter().all(|o| *o == want),
            "{dest:?}: {in_junction:?}"
        );
        let last = r.points.last().unwrap();
        assert_eq!(last.option, RoadOption::LaneFollow);
        assert!(last.location().distance(&dest) < 2.0);
    }
}

#[test]
fn too_few_keypoints_and_unreachable_targets_are_errors() {
    let net = junction();
    let p = RoutePlanner::new(&net);
    assert!(matches!(
        p.plan(&[loc(1.0, 0.0)]),
        Err(PlanError::TooFewKeypoints(1))
    ));
    // Going backwards against the lane direction: no path.
    let e = p.plan(&[loc(150.0, 0.0), loc(50.0, 0.0)]).unwrap_err();
    assert!(matches!(e, PlanError::NoPath { from: 0 }), "{e}");
    assert_eq!(
        e.to_string(),
        "no path from keypoint 0 to keypoint 1 on the road graph"
    );
}

#[test]
fn scenario_at_route_rule() {
    use priboot_routes::TriggerPoint;
    let net = Net {
        lanes: vec![lane(1, -1, (0.0, 0.0), (100.0, 0.0))],
    };
    let r = RoutePlanner::new(&net)
        .plan(&[loc(10.0, 0.0), loc(60.0, 0.0)])
        .unwrap();
    let t = |x: f64, y: f64, z: f64, yaw_deg: f64| TriggerPoint {
        location: Location::new(x, y, z),
        yaw_deg,
    };
    assert!(r.is_scenario_at_route(&t(30.4, 1.9, 0.0, 0.0)));
    assert!(r.is_scenario_at_route(&t(30.0, 0.0, 0.0, 355.0))); // yaw wraps mod 360
    assert!(r.is_scenario_at_route(&t(30.0, 0.0, 0.0, -9.0)));
    assert!(!r.is_scenario_at_route(&t(30.0, 0.0, 0.0, 12.0)));
    assert!(!r.is_scenario_at_route(&t(30.0, 2.1, 0.0, 0.0))); // 2-D distance
    assert!(!r.is_scenario_at_route(&t(30.0, 0.0, 2.5, 0.0))); // trigger 2.5 m above
    assert!(r.is_scenario_at_route(&t(30.0, 0.0, -5.0, 0.0))); // signed dz: below is fine
    assert!(!r.is_scenario_at_route(&t(90.0, 0.0, 0.0, 0.0))); // past the route's end
}

#[test]
fn lane_ends_sharing_a_point_merge_into_one_edge_and_the_last_segment_wins() {
    // The approach lane has three topology segments (one per connector), all ending at the
    // same point, so the Python planner's add_edge overwrites them: the approach edge keeps
    // the exit waypoint of the last successor listed (the right-turn connector, road 12).
    let net = junction();
    let p = RoutePlanner::new(&net);
    let r = p.plan(&[loc(50.0, 0.0), loc(110.0, -60.0)]).unwrap();
    let first_junction = r.points.iter().find(|q| q.waypoint.is_junction).unwrap();
    assert_eq!(first_junction.waypoint.road_id, 12);
    assert_eq!(first_junction.location(), loc(100.0, 0.0));
    // The next point restarts on the left connector (road 10) at the same place.
    let i = r
        .points
        .iter()
        .position(|q| q.waypoint.is_junction)
        .unwrap();
    assert_eq!(r.points[i + 1].waypoint.road_id, 10);
    assert_eq!(r.points[i + 1].location(), loc(100.0, 0.0));
}
