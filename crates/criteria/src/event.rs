//! One event a criterion raised, ready for the results record.

use priboot_map::Location;
use priboot_scoring::messages::MessageLocation;
use priboot_scoring::InfractionKind;

#[derive(Debug, Clone, PartialEq)]
pub struct Infraction {
    pub kind: InfractionKind,
    /// The Leaderboard's message, exactly as it would write it.
    pub message: String,
    /// Unrounded percentage for min-speed and outside-route-lanes events (what the
    /// Leaderboard multiplies into IP; the message prints it rounded).
    pub percentage: Option<f64>,
    /// Where it happened (ego, light or sign location as the message prints it).
    pub location: Option<Location>,
    /// Game time of the tick that raised it, seconds.
    pub game_time_s: f64,
}

impl Infraction {
    /// An event with a place and no percentage (collisions, lights, signs, deviation,
    /// blocked, route timeout).
    pub fn located(kind: InfractionKind, message: String, location: Location, t: f64) -> Self {
        Infraction {
            kind,
            message,
            percentage: None,
            location: Some(location),
            game_time_s: t,
        }
    }
}

pub(crate) fn msg_loc(l: &Location) -> MessageLocation {
    MessageLocation {
        x: l.x,
        y: l.y,
        z: l.z,
    }
}
