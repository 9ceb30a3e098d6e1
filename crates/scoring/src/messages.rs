//! The Leaderboard's infraction message formats. Tools downstream parse these strings, so the
//! writers here reproduce them exactly and the readers accept exactly what they write.

/// A point in CARLA's world frame, metres, as the messages print it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MessageLocation {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Python's `round(v, 3)` printed with `repr`: shortest digits that round-trip.
fn r3(v: f64) -> String {
    let rounded: f64 = format!("{v:.3}").parse().unwrap_or(v);
    python_float_repr(rounded)
}

/// Python prints floats with at least one decimal (`4.0`, not `4`).
pub fn python_float_repr(v: f64) -> String {
    let s = format!("{v}");
    if v.is_finite() && !s.contains('.') && !s.contains('e') {
        format!("{s}.0")
    } else {
        s
    }
}

fn at(loc: MessageLocation) -> String {
    format!("(x={}, y={}, z={})", r3(loc.x), r3(loc.y), r3(loc.z))
}

pub fn collision(type_id: &str, actor_id: u64, loc: MessageLocation) -> String {
    format!(
        "Agent collided against object with type={type_id} and id={actor_id} at {}",
        at(loc)
    )
}

pub fn outside_route_lanes(meters: f64, percentage: f64) -> String {
    format!(
        "Agent went outside its route lanes for about {} meters ({}% of the completed route)",
        r3(meters),
        python_float_repr(round_to(percentage, 2))
    )
}

pub fn min_speed(percentage: f64) -> String {
    format!(
        "Average speed is {}% of the surrounding traffic's one",
        python_float_repr(round_to(percentage, 2))
    )
}

pub fn red_light(light_id: u64, loc: MessageLocation) -> String {
    format!("Agent ran a red light {light_id} at {}", at(loc))
}

pub fn stop_sign(stop_id: u64, loc: MessageLocation) -> String {
    format!("Agent ran a stop with id={stop_id} at {}", at(loc))
}

pub fn route_deviation(loc: MessageLocation) -> String {
    format!("Agent deviated from the route at {}", at(loc))
}

pub fn agent_blocked(loc: MessageLocation) -> String {
    format!("Agent got blocked at {}", at(loc))
}

pub const SCENARIO_TIMEOUT: &str = "Agent timed out a scenario";
pub const YIELD_TO_EMERGENCY_VEHICLE: &str = "Agent failed to yield to an emergency vehicle";
pub const ROUTE_TIMEOUT: &str = "Route timeout.";

/// Rounds like Python's `round(v, digits)` (correctly rounded decimal, ties to even).
pub fn round_to(v: f64, digits: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    format!("{v:.digits$}").parse().unwrap_or(v)
}

/// The percentage of a min-speed message ("Average speed is 70.26% of ...").
pub fn parse_min_speed(message: &str) -> Option<f64> {
    let token = message.split(' ').nth(3)?;
    let value: f64 = token.strip_suffix('%')?.parse().ok()?;
    value.is_finite().then_some(value)
}

/// Metres and percentage of an outside-route-lanes message. The Leaderboard reads the metres
/// from the 9th space-separated token; the percentage follows in parentheses.
pub fn parse_outside_route_lanes(message: &str) -> Option<(f64, f64)> {
    let mut tokens = message.split(' ');
    let meters: f64 = tokens.nth(8)?.parse().ok()?;
    let pct_token = tokens.nth(1)?;
    let pct: f64 = pct_token
        .strip_prefix('(')?
        .strip_suffix('%')?
        .parse()
        .ok()?;
    (meters.is_finite() && pct.is_finite()).then_some((meters, pct))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip_through_the_parsers() {
        assert_eq!(parse_min_speed(&min_speed(70.2649)), Some(70.26));
        assert_eq!(
            min_speed(110.0),
            "Average speed is 110.0% of the surrounding traffic's one"
        );
        let m = outside_route_lanes(4.0, 6.1234);
        assert_eq!(
            m,
            "Agent went outside its route lanes for about 4.0 meters (6.12% of the completed route)"
        );
        assert_eq!(parse_outside_route_lanes(&m), Some((4.0, 6.12)));
        let loc = MessageLocation {
            x: 3130.10549,
            y: -5.0,
            z: 0.0004,
        };
        assert_eq!(
            collision("vehicle.mini.cooper_s_2021", 56246, loc),
            "Agent collided against object with type=vehicle.mini.cooper_s_2021 and id=56246 at (x=3130.105, y=-5.0, z=0.0)"
        );
    }

    #[test]
    fn parsers_reject_foreign_text() {
        assert_eq!(parse_min_speed("Average speed is fast"), None);
        assert_eq!(parse_min_speed("Average speed is NaN% of it"), None);
        assert_eq!(parse_outside_route_lanes("Agent went outside"), None);
    }

    #[test]
    fn rounding_is_pythons() {
        assert_eq!(round_to(0.125, 2), 0.12);
        assert_eq!(round_to(2.675, 2), 2.67); // 2.675 is 2.67499999... in binary
        assert_eq!(round_to(0.5632503, 6), 0.56325);
    }
}
