//! Where crossing actors stand: the sidewalk beside a driving lane (scenario_runner walks
//! `get_right_lane()` until a Sidewalk lane), and actor tables for blockers and walkers.

use crate::blueprints::{VEHICLES, WALKER_EXTENT, WALKER_IDS};
use crate::scenario::support::{self, Side};
use priboot_map::{LaneType, Map, Waypoint};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Lanes walked sideways at most (a road has far fewer).
const MAX_LANES: usize = 12;

/// The outermost lane on `side` of `wp`'s road, stopping at the first sidewalk: the sidewalk
/// waypoint, or the last lane found when the road has none. Towards the left the walk crosses
/// the centre line once and then goes outwards on the other carriageway (CARLA's
/// `get_left_lane` would bounce between lanes -1 and +1).
pub fn towards_sidewalk(map: &Map, wp: &Waypoint, side: Side) -> Waypoint {
    let mut cur = *wp;
    let mut crossed = false;
    for _ in 0..MAX_LANES {
        if cur.lane_type == LaneType::SIDEWALK {
            break;
        }
        let next = match (side, crossed) {
            (Side::Right, _) | (Side::Left, true) => map.right_lane(&cur),
            (Side::Left, false) => map.left_lane(&cur),
        };
        let Some(n) = next else { break };
        if side == Side::Left && !crossed && n.lane_id.signum() != cur.lane_id.signum() {
            crossed = true;
        }
        cur = n;
    }
    cur
}

/// Whether `wp` is on the other carriageway from `reference` (its lane runs the other way).
pub fn is_opposite(reference: &Waypoint, wp: &Waypoint) -> bool {
    wp.road_id == reference.road_id && wp.lane_id.signum() != reference.lane_id.signum()
}

/// A seeded pedestrian blueprint id.
pub fn pick_walker(rng: &mut ChaCha8Rng) -> &'static str {
    WALKER_IDS[rng.gen_range(0..WALKER_IDS.len())]
}

/// Walker half sizes.
pub const WALKER: [f64; 3] = WALKER_EXTENT;

/// `vehicle.diamondback.century` half sizes (CARLA 0.9.15 bounding box, rounded).
pub const DIAMONDBACK_EXTENT: [f64; 3] = [0.82, 0.19, 0.56];
pub const DIAMONDBACK: &str = "vehicle.diamondback.century";

/// Half sizes of the blockers the route files name (approximate CARLA bounding boxes: the
/// meshes are not available here), by blueprint id; other vehicles come from [`VEHICLES`],
/// unknown vehicles get a mid-size car's box and unknown props a 1 m cube.
pub fn blocker_extent(type_id: &str) -> [f64; 3] {
    const PROPS: [(&str, [f64; 3]); 9] = [
        ("static.prop.vendingmachine", [0.55, 0.45, 1.0]),
        ("static.prop.container", [1.0, 0.6, 0.7]),
        ("static.prop.advertisement", [0.25, 1.0, 1.5]),
        ("static.prop.foodcart", [1.4, 0.8, 1.3]),
        ("static.prop.haybalelb", [0.7, 0.6, 0.6]),
        ("static.prop.busstoplb", [1.9, 0.8, 1.4]),
        ("static.prop.busstop", [1.9, 0.8, 1.4]),
        // Vehicle blockers of the route files that background traffic never uses.
        ("vehicle.mini.cooper_s", [1.91, 0.97, 0.74]),
        ("vehicle.audi.tt", [2.09, 1.0, 0.69]),
    ];
    if let Some((_, e)) = PROPS.iter().find(|(id, _)| *id == type_id) {
        return *e;
    }
    if let Some(b) = VEHICLES.iter().find(|b| b.type_id == type_id) {
        return b.extent;
    }
    if type_id.starts_with("vehicle.") {
        return [2.3, 1.0, 0.75];
    }
    [0.5, 0.5, 0.5]
}

/// A seeded car blueprint ([`support::CARS`]) with its half sizes.
pub fn pick_car(rng: &mut ChaCha8Rng) -> (&'static str, [f64; 3]) {
    let id = support::pick_car(rng);
    (id, blocker_extent(id))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_blocker_model_of_the_route_files_has_a_real_size() {
        for id in [
            "static.prop.container",
            "static.prop.advertisement",
            "static.prop.foodcart",
            "static.prop.busstoplb",
            "static.prop.haybalelb",
            "static.prop.vendingmachine",
            "vehicle.tesla.model3",
            "vehicle.nissan.patrol_2021",
            "vehicle.mini.cooper_s",
            "vehicle.audi.tt",
        ] {
            assert_ne!(blocker_extent(id), [0.5, 0.5, 0.5], "{id}");
        }
        assert!(blocker_extent("vehicle.audi.tt")[0] > 2.0);
    }
}
