//! The red-light override's input (facts §5.5): whether the ego stands in a traffic light's
//! zone and that light's colour, as the authors' modified `RunningRedLightTest` reports it.
//! A light's zone: its trigger-volume centre within 5 m of the ego, and the lane under the
//! ego's tail (ego − (extent.x + 1 m) along the heading) is one of the light's approach
//! lanes (same road and lane id), facing the same way. The first such light counts.

use priboot_map::{LaneType, Location};
use priboot_sim::signals::TrafficLightState;
use priboot_sim::World;

/// Zone radius around the trigger-volume centre, metres.
pub const ZONE_DISTANCE_M: f64 = 5.0;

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

/// The zone test on plain data: `ego` = (x, y, z, yaw_deg); `tail_lane` = (road, lane) of
/// the driving-lane waypoint under the ego's tail.
pub fn zone_of(
    lights: &[LightArea],
    ego: [f64; 4],
    tail_lane: Option<(u32, i32)>,
) -> Option<LightZone> {
    let (s, c) = ego[3].to_radians().sin_cos();
    let (road, lane) = tail_lane?;
    lights
        .iter()
        .filter(|l| {
            let d = (l.centre[0] - ego[0]).powi(2)
                + (l.centre[1] - ego[1]).powi(2)
                + (l.centre[2] - ego[2]).powi(2);
            d.sqrt() <= ZONE_DISTANCE_M
        })
        .find(|l| {
            l.lanes.iter().any(|&(r, ln, yaw)| {
                let (ls, lc) = yaw.to_radians().sin_cos();
                r == road && ln == lane && c * lc + s * ls > 0.0
            })
        })
        .map(|l| LightZone {
            light_id: l.id,
            color: LightColor::of(l.state),
        })
}

/// The zone of the ego in `world` now.
pub fn light_zone(world: &World) -> Option<LightZone> {
    let e = world.ego();
    let lights = &world.signals().lights;
    let near = |c: &[f64; 3]| {
        ((c[0] - e.x).powi(2) + (c[1] - e.y).powi(2) + (c[2] - e.z).powi(2)).sqrt()
            <= ZONE_DISTANCE_M
    };
    // The map query only when some light is near (almost never, per tick).
    if !lights.iter().any(|l| near(&l.trigger_center)) {
        return None;
    }
    let graph = world.graph();
    let areas: Vec<LightArea> = lights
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
    let back = world.ego_params().extent[0] + 1.0;
    let (s, c) = e.yaw_deg.to_radians().sin_cos();
    let tail = Location::new(e.x - back * c, e.y - back * s, e.z);
    let tail_lane = world
        .map()
        .get_waypoint(tail, true, LaneType::DRIVING)
        .map(|w| (w.road_id, w.lane_id));
    zone_of(&areas, [e.x, e.y, e.z, e.yaw_deg], tail_lane)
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
        let z = zone_of(&red, [7.0, 0.0, 0.0, 0.0], Some((3, -1)));
        assert_eq!(
            z,
            Some(LightZone {
                light_id: 7,
                color: LightColor::Red
            })
        );
        assert_eq!(
            zone_of(&red, [4.0, 0.0, 0.0, 0.0], Some((3, -1))),
            None,
            "6 m away"
        );
        assert_eq!(
            zone_of(&red, [7.0, 0.0, 0.0, 0.0], Some((3, 1))),
            None,
            "other lane"
        );
        assert_eq!(
            zone_of(&red, [7.0, 0.0, 0.0, 180.0], Some((3, -1))),
            None,
            "reversed"
        );
        assert_eq!(zone_of(&red, [7.0, 0.0, 0.0, 0.0], None), None, "off road");
    }

    #[test]
    fn green_off_and_unknown_read_green() {
        for (s, c) in [
            (TrafficLightState::Yellow, LightColor::Yellow),
            (TrafficLightState::Green, LightColor::Green),
            (TrafficLightState::Off, LightColor::Green),
            (TrafficLightState::Unknown, LightColor::Green),
        ] {
            let z = zone_of(&[area(s)], [7.0, 0.0, 0.0, 0.0], Some((3, -1))).unwrap();
            assert_eq!(z.color, c);
        }
    }
}
