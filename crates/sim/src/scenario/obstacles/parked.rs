//! Parked cars along the route, as LB2.0's `RouteScenario` places them: parking slots within
//! 100 m of the route (route points sampled every 10) are filled with a car once the ego is
//! within 450 m (`PARKED_VEHICLES_INIT_THRESHOLD` = `INIT_THRESHOLD` − 50), except slots
//! within 10 m of a position a scenario parks its own car in.
//!
//! LB2.0 reads the slots from a per-town list (Town12/13). Our maps have none, so slots come
//! from the map's Parking lanes: every [`SLOT_SPACING_M`] along each non-junction Parking
//! lane, from a seeded start offset, heading with the lane.

use super::common::{random_car, vehicle_extent, CARS};
use crate::world::World;
use priboot_map::{LaneType, Location, Map};
use priboot_routes::{RoutePoint, ScenarioConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Owner id of the parked cars (no scenario: scenario ids are route-file indices).
pub const PARKED_OWNER: u32 = u32::MAX - 2;
/// A slot is kept if some sampled route point is nearer than this, metres.
pub const MAX_ROUTE_DISTANCE_M: f64 = 100.0;
/// Route points sampled for that test: every this many.
pub const ROUTE_STEP: usize = 10;
/// Slots are filled when the ego is nearer than this, metres.
pub const SPAWN_DISTANCE_M: f64 = 450.0;
/// Slots this close to a scenario's own parking position stay free, metres.
pub const SCENARIO_CLEARANCE_M: f64 = 10.0;
/// Distance between slots along a Parking lane, metres.
pub const SLOT_SPACING_M: f64 = 6.0;

/// One parking slot: pose (x, y, z, yaw).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    pub pose: [f64; 4],
}

/// Every slot of a map: along each Parking lane outside junctions, every 6 m.
pub fn map_slots(map: &Map, seed: u64) -> Vec<Slot> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9A4C_ED00);
    let mut out = Vec::new();
    for (k, li) in map.lanes().iter().enumerate() {
        if li.lane_type != LaneType::PARKING || li.junction_id >= 0 {
            continue;
        }
        let len = li.s1 - li.s0;
        if len < SLOT_SPACING_M {
            continue;
        }
        // A car's half length of margin at both ends, and a seeded phase.
        let margin = 2.5;
        let phase = rng.gen_range(0.0..SLOT_SPACING_M.min(len - 2.0 * margin).max(0.1));
        let mut s = li.s0 + margin + phase;
        while s <= li.s1 - margin {
            let t = map.waypoint_on_lane(k as u32, s).transform;
            let l = t.location;
            out.push(Slot {
                pose: [l.x, l.y, l.z, t.rotation.yaw],
            });
            s += SLOT_SPACING_M;
        }
    }
    out
}

/// Positions where scenarios of `configs` park their own cars (LB2.0's
/// `get_parking_slots`): VehicleOpensDoorTwoWays' car exactly; for ParkingExit,
/// ParkingCutIn and ParkingCrossingPedestrian (other families), the side lane from 20 m
/// behind to 40 m ahead of the trigger, every 5 m (their cars stand there).
pub fn scenario_parking_positions(map: &Map, configs: &[ScenarioConfig]) -> Vec<Location> {
    let mut out = Vec::new();
    for cfg in configs {
        match cfg.scenario_type.as_str() {
            "VehicleOpensDoorTwoWays" => {
                if let Some((_, parked)) = super::door::parked_waypoint(map, cfg) {
                    out.push(parked.location());
                }
            }
            "ParkingExit" | "ParkingCutIn" | "ParkingCrossingPedestrian" => {
                let Some(wp) = map.get_waypoint(cfg.trigger.location, true, LaneType::DRIVING)
                else {
                    continue;
                };
                out.push(cfg.trigger.location);
                let mut pts = Vec::new();
                for k in -4i32..=8 {
                    let d = 5.0 * k as f64;
                    let w = if d < 0.0 {
                        super::super::support::behind(map, &wp, -d)
                    } else {
                        super::super::support::ahead(map, &wp, d)
                    };
                    if let Some(w) = w {
                        pts.push(w);
                    }
                }
                for w in pts {
                    out.push(w.location());
                    for side in [map.right_lane(&w), map.left_lane(&w)]
                        .into_iter()
                        .flatten()
                    {
                        out.push(side.location());
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// The parked cars of one route run.
#[derive(Clone, Debug)]
pub struct ParkedVehicles {
    /// Slots near the route not yet filled.
    pending: Vec<Slot>,
    /// Scenario parking positions (kept free).
    occupied: Vec<Location>,
    rng: ChaCha8Rng,
    /// Ids of the cars spawned.
    pub spawned: Vec<u64>,
}

impl ParkedVehicles {
    /// The slots of `map` within [`MAX_ROUTE_DISTANCE_M`] of `route`, minus those near the
    /// parking positions of `scenarios` (the route's scenario instances).
    pub fn new(
        map: &Map,
        route: &[RoutePoint],
        scenarios: &[ScenarioConfig],
        seed: u64,
    ) -> ParkedVehicles {
        let samples: Vec<Location> = route
            .iter()
            .step_by(ROUTE_STEP)
            .map(RoutePoint::location)
            .collect();
        let near_route = |p: &[f64; 4]| {
            samples
                .iter()
                .any(|l| (l.x - p[0]).hypot(l.y - p[1]).hypot(l.z - p[2]) < MAX_ROUTE_DISTANCE_M)
        };
        let pending = map_slots(map, seed)
            .into_iter()
            .filter(|s| near_route(&s.pose))
            .collect();
        ParkedVehicles {
            pending,
            occupied: scenario_parking_positions(map, scenarios),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x9A4C_ED01),
            spawned: Vec::new(),
        }
    }

    /// Slots still waiting for the ego to come near.
    pub fn pending(&self) -> &[Slot] {
        &self.pending
    }

    /// Adds a parking position to keep free (a scenario built later).
    pub fn occupy(&mut self, at: Location) {
        self.occupied.push(at);
    }

    /// Fills the free slots within [`SPAWN_DISTANCE_M`] of the ego (call every tick, or
    /// every few: LB2.0 does it on each tick). Returns how many cars were spawned.
    pub fn update(&mut self, world: &mut World) -> usize {
        let (ex, ey) = (world.ego().x, world.ego().y);
        let mut n = 0;
        let mut k = 0;
        while k < self.pending.len() {
            let p = self.pending[k].pose;
            if (p[0] - ex).hypot(p[1] - ey) >= SPAWN_DISTANCE_M {
                k += 1;
                continue;
            }
            let slot = self.pending.swap_remove(k);
            let free = self
                .occupied
                .iter()
                .all(|o| (o.x - p[0]).hypot(o.y - p[1]).hypot(o.z - p[2]) >= SCENARIO_CLEARANCE_M);
            if !free {
                continue; // LB2.0 keeps such a slot for later; a scenario owns it for good
            }
            let car = random_car(&mut self.rng);
            let id = world.spawn_scripted(PARKED_OWNER, car, vehicle_extent(car), slot.pose, false);
            self.spawned.push(id);
            n += 1;
        }
        n
    }
}

/// The blueprints parked cars are drawn from.
pub fn parked_blueprints() -> &'static [&'static str] {
    &CARS
}
