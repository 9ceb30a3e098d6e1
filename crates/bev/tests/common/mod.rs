//! Synthetic maps and snapshots for the BEV tests.
#![allow(dead_code)]

use priboot_map::Map;
use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3, WorldSnapshot};

/// One straight two-lane road from OpenDRIVE (0,0) along +x, 400 m: lane 1 (left) and lane
/// -1 (right), 3.5 m each; centre line `centre_mark`, outer edges solid.
pub fn straight_road(centre_mark: &str) -> Map {
    let xodr = format!(
        r#"<?xml version="1.0"?>
<OpenDRIVE>
  <header revMajor="1" revMinor="4" name="t"/>
  <road name="r" length="400" id="1" junction="-1">
    <planView><geometry s="0" x="-200" y="0" hdg="0" length="400"><line/></geometry></planView>
    <lanes>
      <laneSection s="0">
        <left>
          <lane id="1" type="driving" level="false">
            <width sOffset="0" a="3.5" b="0" c="0" d="0"/>
            <roadMark sOffset="0" type="solid" color="standard" width="0.15" laneChange="none"/>
          </lane>
        </left>
        <center>
          <lane id="0" type="driving" level="false">
            <roadMark sOffset="0" type="{centre_mark}" color="standard" width="0.15" laneChange="both"/>
          </lane>
        </center>
        <right>
          <lane id="-1" type="driving" level="false">
            <width sOffset="0" a="3.5" b="0" c="0" d="0"/>
            <roadMark sOffset="0" type="solid" color="standard" width="0.15" laneChange="none"/>
          </lane>
        </right>
      </laneSection>
    </lanes>
  </road>
</OpenDRIVE>"#
    );
    Map::from_xodr_str("straight", &xodr).expect("test map parses")
}

pub fn actor(
    id: u64,
    class: ActorClass,
    type_id: &str,
    pose: Pose,
    half: (f64, f64),
    vel: (f64, f64),
) -> ActorState {
    ActorState {
        id,
        class,
        type_id: type_id.into(),
        pose,
        extent: Vec3::new(half.0, half.1, 0.8),
        velocity: Vec3::new(vel.0, vel.1, 0.0),
    }
}

/// A snapshot with the ego at `(x, y, yaw)` (CARLA frame), standing still.
pub fn snapshot(x: f64, y: f64, yaw: f64) -> WorldSnapshot {
    WorldSnapshot {
        frame: 0,
        time_s: 0.0,
        ego: actor(
            0,
            ActorClass::Vehicle,
            "vehicle.lincoln.mkz_2020",
            Pose::flat(x, y, yaw),
            (2.45, 1.05),
            (0.0, 0.0),
        ),
        actors: Vec::new(),
        traffic_lights: Vec::new(),
        stop_zone: None,
        route: Vec::new(),
    }
}

/// An actor placed in the ego's frame (x forward, y right), same heading as the ego.
pub fn actor_at(
    snap: &WorldSnapshot,
    id: u64,
    class: ActorClass,
    type_id: &str,
    fwd: f64,
    right: f64,
    half: (f64, f64),
) -> ActorState {
    let p = &snap.ego.pose;
    let (x, y) = p.to_world_2d(fwd, right);
    actor(
        id,
        class,
        type_id,
        Pose::flat(x, y, p.yaw_deg),
        half,
        (0.0, 0.0),
    )
}
