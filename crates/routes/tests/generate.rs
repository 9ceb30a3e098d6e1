//! Seeded route generation: plannable, long enough, deterministic, and readable back.

use priboot_map::Map;
use priboot_routes::{
    generate_routes, parse_route_file, write_route_file, RouteGenError, RouteGenSpec, RoutePlanner,
};
use std::path::Path;

fn generated_town() -> Map {
    let spec = priboot_towngen::TownSpec::new(1000.0, 3);
    let text = priboot_towngen::generate_town(&spec).unwrap();
    Map::from_xodr_str("Generated", &text).unwrap()
}

#[test]
fn generated_routes_plan_to_their_length_and_read_back() {
    let map = generated_town();
    let spec = RouteGenSpec {
        count: 3,
        length_m: 600.0,
        seed: 11,
        ..Default::default()
    };
    let file = generate_routes(&map, &spec).unwrap();
    assert_eq!(file.routes.len(), 3);
    let planner = RoutePlanner::new(&map);
    for r in &file.routes {
        let dense = planner.plan(&r.keypoints).unwrap();
        assert!(dense.length_m() >= 540.0, "{} m", dense.length_m());
        assert!(r.keypoints.len() >= 3);
        assert_eq!(r.town, "Generated");
    }
    let text = write_route_file(&file);
    let back = parse_route_file(&text, Path::new("generated.xml")).unwrap();
    assert_eq!(back.routes.len(), 3);
    for (a, b) in file.routes.iter().zip(&back.routes) {
        assert_eq!(a.id, b.id);
        assert_eq!(a.keypoints, b.keypoints, "keypoints survive the XML");
        assert_eq!(a.weathers, b.weathers);
    }
}

#[test]
fn same_seed_same_routes_other_seed_other_routes() {
    let map = generated_town();
    let spec = RouteGenSpec {
        count: 2,
        length_m: 400.0,
        seed: 5,
        ..Default::default()
    };
    let a = write_route_file(&generate_routes(&map, &spec).unwrap());
    let b = write_route_file(&generate_routes(&map, &spec).unwrap());
    assert_eq!(a, b);
    let c = write_route_file(&generate_routes(&map, &RouteGenSpec { seed: 6, ..spec }).unwrap());
    assert_ne!(a, c);
}

#[test]
fn real_town_routes_and_bad_specs() {
    let map = Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town01.xodr"
    ))
    .unwrap();
    let file = generate_routes(
        &map,
        &RouteGenSpec {
            count: 2,
            length_m: 1000.0,
            seed: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(file.routes.iter().all(|r| r.town == map.name()));
    let short = RouteGenSpec {
        length_m: 10.0,
        ..Default::default()
    };
    assert_eq!(
        generate_routes(&map, &short).unwrap_err(),
        RouteGenError::TooShort(10.0)
    );
    let bad_spacing = RouteGenSpec {
        keypoint_spacing_m: 1.0,
        ..Default::default()
    };
    assert_eq!(
        generate_routes(&map, &bad_spacing).unwrap_err(),
        RouteGenError::BadSpacing(1.0)
    );
    let too_long = RouteGenSpec {
        length_m: 1e6,
        ..Default::default()
    };
    assert_eq!(
        generate_routes(&map, &too_long).unwrap_err(),
        RouteGenError::TooLong(1e6)
    );
}

#[test]
fn long_routes_get_scenarios_on_the_route_every_few_hundred_metres() {
    let map = Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town04.xodr"
    ))
    .unwrap();
    let spec = RouteGenSpec {
        count: 2,
        length_m: 5000.0,
        seed: 3,
        scenarios: Some(priboot_routes::PlacementSpec::default()),
        ..Default::default()
    };
    let file = generate_routes(&map, &spec).unwrap();
    let planner = RoutePlanner::new(&map);
    let mut kinds = std::collections::BTreeSet::new();
    for r in &file.routes {
        let dense = planner.plan(&r.keypoints).unwrap();
        // Every trigger is kept by the Leaderboard's own filter.
        assert_eq!(dense.scenarios_on_route(r).len(), r.scenarios.len());
        let km = dense.length_m() / 1000.0;
        let per_km = r.scenarios.len() as f64 / km;
        assert!(
            (1.0..=7.0).contains(&per_km),
            "{per_km:.2} scenarios per km"
        );
        for s in &r.scenarios {
            kinds.insert(s.scenario_type.clone());
        }
    }
    assert!(kinds.len() >= 5, "only {kinds:?}");
    // Written and read back, the scenarios survive; the same seed gives the same file.
    let text = write_route_file(&file);
    let back = parse_route_file(&text, Path::new("g.xml")).unwrap();
    for (a, b) in file.routes.iter().zip(&back.routes) {
        assert_eq!(a.scenarios.len(), b.scenarios.len());
        for (x, y) in a.scenarios.iter().zip(&b.scenarios) {
            assert_eq!((&x.name, &x.scenario_type), (&y.name, &y.scenario_type));
            assert_eq!(x.trigger, y.trigger);
        }
    }
    assert_eq!(
        text,
        write_route_file(&generate_routes(&map, &spec).unwrap())
    );
}

#[test]
fn pedestrian_crossings_are_placed_only_where_a_sidewalk_is_right_of_the_crosswalk() {
    // Town04's highways and some junction approaches have no sidewalk: PedestrianCrossing
    // could not set up there (its walkers start on the sidewalk right of the crosswalk).
    let map = Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town04.xodr"
    ))
    .unwrap();
    let spec = RouteGenSpec {
        count: 4,
        length_m: 5000.0,
        seed: 1,
        scenarios: Some(priboot_routes::PlacementSpec {
            types: vec!["PedestrianCrossing".into()],
            ..Default::default()
        }),
        ..Default::default()
    };
    let file = generate_routes(&map, &spec).unwrap();
    let mut placed = 0;
    for r in &file.routes {
        for s in &r.scenarios {
            placed += 1;
            // As the scenario's setup: along the lane to the last point before the junction,
            // then outwards lane by lane.
            let mut wp = map
                .get_waypoint(s.trigger.location, true, priboot_map::LaneType::DRIVING)
                .unwrap();
            for _ in 0..200 {
                match map.next(&wp, 1.0).first() {
                    Some(n) if !n.is_junction => wp = *n,
                    _ => break,
                }
            }
            let mut cur = wp;
            let mut found = false;
            for _ in 0..6 {
                if cur.lane_type == priboot_map::LaneType::SIDEWALK {
                    found = true;
                    break;
                }
                match map.right_lane(&cur) {
                    Some(n) => cur = n,
                    None => break,
                }
            }
            assert!(found, "{} at {:?}: no sidewalk", s.name, s.trigger.location);
        }
    }
    assert!(placed >= 1, "none placed");
}

#[test]
fn scenarios_are_not_placed_where_the_route_comes_back_later() {
    // A scenario's actors stand from its setup on, 500 m before the ego reaches it: on a
    // stretch the route also drives at another time they would block the ego there.
    let map = Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town02.xodr"
    ))
    .unwrap();
    let spec = RouteGenSpec {
        count: 2,
        length_m: 5000.0,
        seed: 1,
        scenarios: Some(priboot_routes::PlacementSpec::default()),
        ..Default::default()
    };
    let file = generate_routes(&map, &spec).unwrap();
    let planner = RoutePlanner::new(&map);
    let mut placed = 0;
    for r in &file.routes {
        let dense = planner.plan(&r.keypoints).unwrap();
        let pts = &dense.points;
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let (a, b) = (w[0].location(), w[1].location());
            cum.push(cum.last().unwrap() + (b.x - a.x).hypot(b.y - a.y));
        }
        for s in &r.scenarios {
            placed += 1;
            let t = s.trigger.location;
            let at = (0..pts.len())
                .min_by(|&a, &b| {
                    let d = |k: usize| {
                        let l = pts[k].location();
                        (l.x - t.x).hypot(l.y - t.y)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            // No route point 80..1000 m before the trigger (while the scenario is built but
            // not yet triggered) passes next to it.
            for (k, p) in pts.iter().enumerate() {
                let l = p.location();
                let before = cum[at] - cum[k];
                if before > 80.0 && before < 1000.0 {
                    assert!(
                        (l.x - t.x).hypot(l.y - t.y) >= 8.0,
                        "{} at {t:?}: the route passed here {before:.0} m before",
                        s.name,
                    );
                }
            }
        }
    }
    assert!(placed >= 10, "only {placed} placed");
}
