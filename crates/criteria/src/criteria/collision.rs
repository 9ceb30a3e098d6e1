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
