//! CollisionTest: counts collisions from the ego's collision sensor, filtering repeats.

use crate::input::CollisionEvent;
use priboot_map::Location;
use priboot_scoring::InfractionKind;

/// Two collisions within this distance (of the ego's position at the first) count once.
pub const COLLISION_RADIUS_M: f64 = 5.0;
/// Two collisions with the same actor within this time count once.
pub const MAX_ID_TIME_S: f64 = 5.0;
/// Collisions while the ego is slower than this are not its fault.
pub const EPSILON_MPS: f64 = 0.1;

#[derive(Debug, Clone, Default)]
pub struct CollisionTest {
    last_id: Option<u64>,
    last_time: f64,
    last_location: Option<Location>,
}

/// The infraction kind of a collision with `type_id` (None: no event).
pub fn classify(type_id: &str) -> Option<InfractionKind> {
    if (type_id.contains("static") || type_id.contains("traffic")) && !type_id.contains("sidewalk")
    {
        Some(InfractionKind::CollisionLayout)
    } else if type_id.contains("vehicle") {
        Some(InfractionKind::CollisionVehicle)
    } else if type_id.contains("walker") {
        Some(InfractionKind::CollisionPedestrian)
    } else {
        None
    }
}

impl CollisionTest {
    pub fn new() -> Self {
        Self::default()
    }

    /// The sensor callback: returns the kind of a counted collision.
    pub fn on_collision(
        &mut self,
        event: &CollisionEvent<'_>,
        ego: &Location,
        ego_speed_mps: f64,
        time_s: f64,
    ) -> Option<InfractionKind> {
        if self.last_id == Some(event.other_id) {
            return None;
        }
        if let Some(l) = &self.last_location {
            if ego.distance(l) <= COLLISION_RADIUS_M {
                return None;
            }
        }
        if ego_speed_mps < EPSILON_MPS {
            return None;
        }
        // Valid: remembered even when the type gives no event, as in scenario_runner.
        self.last_time = time_s;
        self.last_location = Some(*ego);
        if event.other_id != 0 {
            self.last_id = Some(event.other_id);
        }
        classify(event.other_type_id)
    }

    /// The per-tick update: forgets the last location / id once far / old enough.
    pub fn update(&mut self, ego: &Location, time_s: f64) {
        if let Some(l) = &self.last_location {
            if ego.distance(l) > COLLISION_RADIUS_M {
                self.last_location = None;
            }
        }
        if self.last_id.is_some() && time_s - self.last_time > MAX_ID_TIME_S {
            self.last_id = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(id: u64, type_id: &str) -> CollisionEvent<'_> {
        CollisionEvent {
            other_id: id,
            other_type_id: type_id,
        }
    }

    /// Ticks at 20 Hz with the ego moving at `speed` along x; collisions at given ticks.
    fn run(speed: f64, hits: &[(u32, u64, &str)], ticks: u32) -> Vec<InfractionKind> {
        let mut test = CollisionTest::new();
        let mut out = Vec::new();
        for k in 0..ticks {
            let t = 0.05 * (k + 1) as f64;
            let ego = Location::new(speed * t, 0.0, 0.0);
            for &(_, id, ty) in hits.iter().filter(|h| h.0 == k) {
                out.extend(test.on_collision(&ev(id, ty), &ego, speed, t));
            }
            test.update(&ego, t);
        }
        out
    }

    #[test]
    fn the_same_actor_within_five_seconds_counts_once() {
        // At 10 m/s the ego is 5 m away after 0.5 s, so only the id rule can merge these.
        let car = "vehicle.tesla.model3";
        let hits = [(0, 7, car), (20, 7, car), (90, 7, car)];
        assert_eq!(
            run(10.0, &hits, 100),
            vec![InfractionKind::CollisionVehicle]
        );
        // More than 5 s later the same car counts again.
        let hits = [(0, 7, car), (120, 7, car)];
        assert_eq!(run(10.0, &hits, 130).len(), 2);
        // A different actor right after counts (ego already > 5 m away).
        let hits = [(0, 7, car), (20, 8, car)];
        assert_eq!(run(10.0, &hits, 30).len(), 2);
    }

    #[test]
    fn within_five_metres_counts_once_even_for_static_objects() {
        let wall = "static.prop.streetbarrier";
        // Static objects have id 0 and are never remembered by id: only distance merges.
        let hits = [(0, 0, wall), (5, 0, wall), (10, 0, wall)];
        // 1 m/s: 0.5 m between hits, all within 5 m of the first.
        assert_eq!(run(1.0, &hits, 20), vec![InfractionKind::CollisionLayout]);
        // At 2 m/s the third hit (tick 60 → 6 m away) counts again.
        let hits = [(0, 0, wall), (30, 0, wall), (60, 0, wall)];
        assert_eq!(run(2.0, &hits, 70).len(), 2);
    }

    #[test]
    fn a_standing_ego_is_never_at_fault() {
        let hits = [(0, 7, "vehicle.audi.a2"), (50, 9, "walker.pedestrian.0001")];
        assert!(run(0.05, &hits, 60).is_empty());
    }

    #[test]
    fn types_map_to_layout_vehicle_pedestrian_or_nothing() {
        use InfractionKind::*;
        assert_eq!(classify("static.prop.mesh"), Some(CollisionLayout));
        assert_eq!(classify("traffic.traffic_light"), Some(CollisionLayout));
        assert_eq!(classify("static.sidewalk"), None);
        assert_eq!(classify("vehicle.bh.crossbike"), Some(CollisionVehicle));
        assert_eq!(
            classify("walker.pedestrian.0004"),
            Some(CollisionPedestrian)
        );
        assert_eq!(classify("sensor.camera.rgb"), None);
        // A counted but untyped collision still blocks the next one at the same place.
        let hits = [(0, 3, "sensor.other"), (1, 4, "vehicle.mini.cooper_s")];
        assert!(run(10.0, &hits, 3).is_empty());
    }
}
