//! previous/next consistency, neighbour lanes and lane-change permission on a real town.

use priboot_map::{LaneChange, LaneType, Map};

fn town01() -> Map {
    Map::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/maps/Town01.xodr"
    ))
    .unwrap()
}

#[test]
fn previous_undoes_next_inside_a_lane() {
    let m = town01();
    let mut checked = 0;
    for w in m.generate_waypoints(5.0) {
        let n = m.next(&w, 2.0);
        if n.len() != 1 || n[0].lane_index != w.lane_index {
            continue;
        }
        let back = m.previous(&n[0], 2.0);
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].lane_index, w.lane_index);
        assert!((back[0].s - w.s).abs() < 1e-9, "{} vs {}", back[0].s, w.s);
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn next_follows_the_driving_direction() {
    let m = town01();
    // Road 0: lane -1 drives along s, lane 1 against it.
    let r = m.waypoint_xodr(0, -1, 10.0).unwrap();
    let l = m.waypoint_xodr(0, 1, 10.0).unwrap();
    assert!((m.next(&r, 3.0)[0].s - 13.0).abs() < 1e-9);
    assert!((m.next(&l, 3.0)[0].s - 7.0).abs() < 1e-9);
    // Past the road's end the walk continues onto the successors (junction roads).
    let far = m.next(&r, 40.0);
    assert!(!far.is_empty() && far.iter().all(|w| w.road_id != 0 && w.is_junction));
}

#[test]
fn neighbour_lanes() {
    let m = town01();
    let w = m.waypoint_xodr(0, -1, 10.0).unwrap();
    let left = m.left_lane(&w).unwrap();
    assert_eq!(left.lane_id, 1, "left of -1 is across the centre line");
    assert_eq!(left.lane_type, LaneType::DRIVING);
    let right = m.right_lane(&w).unwrap();
    assert_eq!((right.lane_id, right.lane_type), (-2, LaneType::SHOULDER));
    assert_eq!(m.left_lane(&left).unwrap().lane_id, -1);
    assert_eq!(m.right_lane(&left).unwrap().lane_id, 2);
    // Outermost lane: nothing further right.
    let side = m.waypoint_xodr(0, -3, 10.0).unwrap();
    assert!(m.right_lane(&side).is_none());
    // Town01's marks all say laneChange="none".
    assert_eq!(w.lane_change, LaneChange::None);
}

#[test]
fn lane_change_from_marks() {
    // A two-lane one-way road: broken line with laneChange="both" between -1 and -2.
    let xodr = r#"<OpenDRIVE><header/>
      <road id="1" length="50" junction="-1">
        <planView><geometry s="0" x="0" y="0" hdg="0" length="50"><line/></geometry></planView>
        <lanes><laneSection s="0">
          <center><lane id="0" type="none"><roadMark sOffset="0" type="solid" laneChange="none"/></lane></center>
          <right>
            <lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/><roadMark sOffset="0" type="broken" laneChange="both"/></lane>
            <lane id="-2" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/><roadMark sOffset="0" type="solid" laneChange="none"/></lane>
          </right>
        </laneSection></lanes>
      </road></OpenDRIVE>"#;
    let m = Map::from_xodr_str("two.xodr", xodr).unwrap();
    let inner = m.waypoint_xodr(1, -1, 5.0).unwrap();
    let outer = m.waypoint_xodr(1, -2, 5.0).unwrap();
    assert_eq!(inner.lane_change, LaneChange::Right);
    assert_eq!(outer.lane_change, LaneChange::Left);
    assert_eq!(inner.left_marking.name(), "Solid");
    assert_eq!(inner.right_marking.name(), "Broken");
    assert_eq!(outer.left_marking.name(), "Broken");
    assert_eq!(m.generate_waypoints(10.0).len(), 10);
    // Both lanes end at s = 50, whose end s in single precision is 50 itself, outside the
    // road: libcarla lists no topology pair for them either (checked with carla.Map).
    assert_eq!(m.topology().len(), 0);
}

/// What `carla.Map` answers for increase/decrease/both/none on the mark between lanes 1|2 and
/// between lanes -1|-2 of a four-lane road (lanes 2, 1, -1, -2).
#[test]
fn lane_change_increase_decrease_like_carla() {
    let cases = [
        ("increase", ["NONE", "NONE", "Right", "Left"]),
        ("decrease", ["Left", "Right", "NONE", "NONE"]),
        ("both", ["Left", "Right", "Right", "Left"]),
        ("none", ["NONE", "NONE", "NONE", "NONE"]),
    ];
    let lane = |id: i32, mark: &str, change: &str| {
        format!(
            r#"<lane id="{id}" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/><roadMark sOffset="0" type="{mark}" laneChange="{change}"/></lane>"#
        )
    };
    for (lc, want) in cases {
        let xodr = format!(
            r#"<OpenDRIVE><header/><road id="1" length="50" junction="-1">
            <planView><geometry s="0" x="0" y="0" hdg="0" length="50"><line/></geometry></planView>
            <lanes><laneSection s="0">
              <left>{}{}</left>
              <center><lane id="0" type="none"><roadMark sOffset="0" type="solid" laneChange="none"/></lane></center>
              <right>{}{}</right>
            </laneSection></lanes></road></OpenDRIVE>"#,
            lane(2, "solid", "none"),
            lane(1, "broken", lc),
            lane(-1, "broken", lc),
            lane(-2, "solid", "none")
        );
        let m = Map::from_xodr_str("lc.xodr", &xodr).unwrap();
        let got: Vec<&str> = [2, 1, -1, -2]
            .iter()
            .map(|&id| m.waypoint_xodr(1, id, 5.0).unwrap().lane_change.name())
            .collect();
        assert_eq!(got, want, "laneChange={lc}");
    }
}
