//! Signals of the real towns: kinds, governed lanes, stop lines and trigger areas.

use priboot_map::{Map, SignalKind};

fn town(name: &str) -> Map {
    Map::from_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/maps/").to_string()
            + name
            + ".xodr",
    )
    .unwrap()
}

#[test]
fn town10_signals_govern_junction_entries() {
    let m = town("Town10HD");
    let lights: Vec<_> = m
        .signals()
        .iter()
        .filter(|s| s.kind == SignalKind::TrafficLight)
        .collect();
    let placed = lights.iter().filter(|s| !s.is_reference).count();
    assert_eq!(placed, 17, "Town10HD has 17 traffic-light signals");
    assert_eq!(
        m.signals()
            .iter()
            .filter(|s| s.kind == SignalKind::Stop && !s.is_reference)
            .count(),
        3
    );
    // Every reference names a signal of the file and governs at least one lane.
    let refs: Vec<_> = m.signals().iter().filter(|s| s.is_reference).collect();
    assert!(!refs.is_empty());
    for r in &refs {
        assert_ne!(r.kind, SignalKind::Other, "reference {} resolves", r.id);
        assert!(
            !r.lanes.is_empty(),
            "reference {} on road {} governs a lane",
            r.id,
            r.road_id
        );
        let stops = m.stop_waypoints(r);
        assert_eq!(stops.len(), r.lanes.len());
        for w in &stops {
            let area = m.trigger_area(r, w.lane_id, 3.0);
            assert!(
                area.len() >= 4,
                "trigger area of {} lane {}",
                r.id,
                w.lane_id
            );
            // The stop waypoint lies on the area's boundary ring (within a lane width).
            let near = area
                .iter()
                .map(|p| p.distance_2d(&w.location()))
                .fold(f64::MAX, f64::min);
            assert!(near <= w.lane_width, "{near}");
        }
        // signals_for_lane finds it from its own stop waypoint.
        let w = stops[0];
        assert!(m
            .signals_for_lane(&w)
            .iter()
            .any(|(s, d)| s.id == r.id && d.abs() < 0.01));
    }
    println!(
        "Town10HD: {} traffic lights, {} references",
        placed,
        refs.len()
    );
}

#[test]
fn town01_speed_limits_from_road_types() {
    let m = town("Town01");
    let w = m.waypoint_xodr(0, -1, 5.0).unwrap();
    // Road 0: <speed max="25" unit="mph"/>.
    let v = m.speed_limit_mps(&w).unwrap();
    assert!((v - 25.0 * 0.447_04).abs() < 1e-9, "{v}");
}
