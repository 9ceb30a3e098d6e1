//! The red-light override's input (facts §5.5): whether the ego stands in a traffic light's
//! zone and that light's colour, as the authors' modified `RunningRedLightTest` reports it.
//! The rule itself is the referee's ([`zone_light`] in `priboot-criteria`, written once for
//! both): a light's zone is its trigger-volume centre within 5 m of the ego, and the lane
//! under the ego's tail (ego − (extent.x + 1 m) along the heading) one of the light's
//! approach lanes (same road and lane id), facing the same way. The first such light counts.
//! Here it reads the simulator's lights (approach lanes of the lane graph, at their stop
//! points), not the referee's stop waypoints.

use priboot_criteria::criteria::red_light::{zone_light, ZoneLight};
use priboot_map::{LaneType, Location};
use priboot_sim::signals::TrafficLightState;
use priboot_sim::World;

/// Zone radius around the trigger-volume centre, metres.
pub use priboot_criteria::criteria::red_light::ZONE_DISTANCE_M;

/// The zone's colour as the criterion reports it: Green, Off and Unknown all read GREEN.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightColor {
    Red,
    Yellow,
    Green,
}

impl LightColor {
    pub fn of(state: TrafficLightState) -> LightColor {
        match state {
            TrafficLightState::Red => LightColor::Red,
            TrafficLightState::Yellow => LightColor::Yellow,
            _ => LightColor::Green,
        }
    }
}

/// The light zone the ego is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightZone {
    pub light_id: u64,
    pub color: LightColor,
}

/// A light reduced to what the zone test reads.
#[derive(Clone, Debug, PartialEq)]
pub struct LightArea {
    pub id: u64,
    pub centre: [f64; 3],
    /// (road id, lane id, heading in degrees) of each approach lane at its stop line.
    pub lanes: Vec<(u32, i32, f64)>,
    pub state: TrafficLightState,
}

impl ZoneLight for LightArea {
    fn area_centre(&self) -> Location {
        Location::new(self.centre[0], self.centre[1], self.centre[2])
    }

    fn stop_lanes(&self) -> impl Iterator<Item = (u32, i32, Location)> + '_ {
        self.lanes
            .iter()
            .map(|&(road, lane, yaw)| (road, lane, yaw_forward(yaw)))
    }
}

/// The unit vector of a yaw in the ground plane.
fn yaw_forward(yaw_deg: f64) -> Location {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    Location::new(c, s, 0.0)
}

/// The zone test on plain data: `ego` = (x, y, z, yaw_deg); `tail_lane` gives the (road,
/// lane) of the driving-lane waypoint at the tail point.
pub fn zone_of(
    lights: &[LightArea],
    ego: [f64; 4],
    extent_x: f64,
    tail_lane: impl FnOnce(&Location) -> Option<(u32, i32)>,
) -> Option<LightZone> {
    let at = Location::new(ego[0], ego[1], ego[2]);
    zone_light(lights, &at, &yaw_forward(ego[3]), extent_x, tail_lane).map(|l| LightZone {
        light_id: l.id,
        color: LightColor::of(l.state),
    })
}

/// The zone of the ego in `world` now.
pub fn light_zone(world: &World) -> Option<LightZone> {
    let e = world.ego();
    let at = Location::new(e.x, e.y, e.z);
    let near = |c: &[f64; 3]| Location::new(c[0], c[1], c[2]).distance(&at) <= ZONE_DISTANCE_M;
    let graph = world.graph();
    // Only the near lights (almost never any, per tick) are looked up in the lane graph.
    let areas: Vec<LightArea> = world
        .signals()
        .lights
        .iter()
        .filter(|l| near(&l.trigger_center))
        .map(|l| LightArea {
            id: l.id,
            centre: l.trigger_center,
            lanes: l
                .approach_paths
                .iter()
                .zip(&l.stop_points)
                .map(|(&p, sp)| {
                    let path = graph.path(p);
                    (path.road_id, path.lane_id, sp[3])
                })
                .collect(),
            state: l.state,
        })
        .collect();
    zone_of(
        &areas,
        [e.x, e.y, e.z, e.yaw_deg],
        world.ego_params().extent[0],
        |tail| {
            world
                .map()
                .get_waypoint(*tail, true, LaneType::DRIVING)
                .map(|w| (w.road_id, w.lane_id))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(state: TrafficLightState) -> LightArea {
        LightArea {
            id: 7,
            centre: [10.0, 0.0, 0.0],
            lanes: vec![(3, -1, 0.0)],
            state,
        }
    }

    #[test]
    fn in_zone_only_near_on_the_lane_and_facing_it() {
        let red = [area(TrafficLightState::Red)];
        let z = zone_of(&red, [7.0, 0.0, 0.0, 0.0], 2.45, |_| Some((3, -1)));
        assert_eq!(
            z,
            Some(LightZone {
                light_id: 7,
                color: LightColor::Red
            })
        );
        assert_eq!(
            zone_of(&red, [4.0, 0.0, 0.0, 0.0], 2.45, |_| Some((3, -1))),
            None,
            "6 m away"
        );
        assert_eq!(
            zone_of(&red, [7.0, 0.0, 0.0, 0.0], 2.45, |_| Some((3, 1))),
            None,
            "other lane"
        );
        assert_eq!(
            zone_of(&red, [7.0, 0.0, 0.0, 180.0], 2.45, |_| Some((3, -1))),
            None,
            "reversed"
        );
        assert_eq!(
            zone_of(&red, [7.0, 0.0, 0.0, 0.0], 2.45, |_| None),
            None,
            "off road"
        );
    }

    #[test]
    fn the_tail_lane_is_asked_behind_the_ego_only_when_a_light_is_near() {
        let red = [area(TrafficLightState::Red)];
        let mut asked = None;
        zone_of(&red, [10.0, 2.0, 0.5, 90.0], 2.45, |t| {
            asked = Some(*t);
            None
        });
        let t = asked.expect("a light is 2 m away");
        assert!((t.x - 10.0).abs() < 1e-9 && (t.y - (2.0 - 3.45)).abs() < 1e-9 && t.z == 0.5);
        let mut asked = false;
        zone_of(&red, [16.0, 0.0, 0.0, 0.0], 2.45, |_| {
            asked = true;
            Some((3, -1))
        });
        assert!(!asked, "6 m away: no map query");
    }

    #[test]
    fn green_off_and_unknown_read_green() {
        for (s, c) in [
            (TrafficLightState::Yellow, LightColor::Yellow),
            (TrafficLightState::Green, LightColor::Green),
            (TrafficLightState::Off, LightColor::Green),
            (TrafficLightState::Unknown, LightColor::Green),
        ] {
            let z = zone_of(&[area(s)], [7.0, 0.0, 0.0, 0.0], 2.45, |_| Some((3, -1))).unwrap();
            assert_eq!(z.color, c);
        }
    }
}
