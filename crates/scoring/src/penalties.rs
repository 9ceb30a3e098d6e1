//! Infraction penalties: the one table of Leaderboard coefficients, per preset.
//!
//! Every event is reduced to a *severity*: the fraction of the score that this one event alone
//! removes. LB2.0's infraction penalty is the product of (1 − severity) over events, and IRS uses
//! the same severities as its (1 − p_i), so DS and IRS can never disagree about what an event costs.

use crate::infraction::InfractionKind;
use std::fmt;
use std::str::FromStr;

/// One scored event of a route: its kind and, for percentage events, the percentage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub kind: InfractionKind,
    /// Min speed: ego speed as % of traffic's. Outside route lanes: % of the completed route.
    pub percentage: Option<f64>,
}

/// Which penalty rules to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PenaltyPreset {
    /// Leaderboard 2.0 (the rules PRIBOOT was evaluated with).
    Lb20,
    /// Bench2Drive's copy of LB2.0: identical, except that the min-speed penalty is off.
    Bench2Drive,
    /// Leaderboard 2.1: IP = (1 − off-road share) / (1 + Σ weights).
    Lb21,
}

impl PenaltyPreset {
    pub const ALL: [PenaltyPreset; 3] = [
        PenaltyPreset::Lb20,
        PenaltyPreset::Bench2Drive,
        PenaltyPreset::Lb21,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PenaltyPreset::Lb20 => "lb2.0",
            PenaltyPreset::Bench2Drive => "bench2drive",
            PenaltyPreset::Lb21 => "lb2.1",
        }
    }

    /// LB2.0's multiplicative coefficient for a fixed-penalty kind (`None`: no fixed factor).
    pub fn lb20_coefficient(kind: InfractionKind) -> Option<f64> {
        use InfractionKind::*;
        match kind {
            CollisionPedestrian => Some(0.50),
            CollisionVehicle => Some(0.60),
            CollisionLayout => Some(0.65),
            RedLight => Some(0.70),
            StopSign => Some(0.80),
            ScenarioTimeout => Some(0.70),
            YieldToEmergencyVehicle => Some(0.70),
            _ => None,
        }
    }

    /// LB2.1's additive weight for a fixed-penalty kind.
    pub fn lb21_weight(kind: InfractionKind) -> Option<f64> {
        use InfractionKind::*;
        match kind {
            CollisionPedestrian => Some(1.0),
            CollisionVehicle => Some(0.7),
            CollisionLayout => Some(0.6),
            RedLight => Some(0.4),
            StopSign => Some(0.25),
            ScenarioTimeout => Some(0.4),
            YieldToEmergencyVehicle => Some(0.4),
            _ => None,
        }
    }

    /// LB2.1 weight of an event (0 for off-road, which divides nothing but scales the numerator).
    fn lb21_event_weight(event: &Event) -> f64 {
        match event.kind {
            InfractionKind::MinSpeed => 0.4 * slowness(event),
            kind => Self::lb21_weight(kind).unwrap_or(0.0),
        }
    }

    /// Fraction of the score this event alone removes, in [0, 1].
    ///
    /// Min-speed events above 100 % (Bench2Drive logs every checkpoint) cost nothing: LB2.0
    /// only creates the event below 100 %. Route-ending events cost nothing here; they end the
    /// route, which RC already reflects.
    pub fn severity(self, event: &Event) -> f64 {
        use InfractionKind::*;
        if event.kind.ends_route() {
            return 0.0;
        }
        match (self, event.kind) {
            (_, OutsideRouteLanes) => (event.percentage.unwrap_or(0.0) / 100.0).clamp(0.0, 1.0),
            (PenaltyPreset::Bench2Drive, MinSpeed) => 0.0,
            (PenaltyPreset::Lb20, MinSpeed) => 0.3 * slowness(event),
            (PenaltyPreset::Lb21, _) => {
                let w = Self::lb21_event_weight(event);
                w / (1.0 + w)
            }
            (_, kind) => 1.0 - Self::lb20_coefficient(kind).unwrap_or(1.0),
        }
    }

    /// The route's infraction penalty (IP) from its events, unrounded.
    pub fn infraction_penalty(self, events: &[Event]) -> f64 {
        match self {
            PenaltyPreset::Lb20 | PenaltyPreset::Bench2Drive => {
                events.iter().map(|e| 1.0 - self.severity(e)).product()
            }
            PenaltyPreset::Lb21 => {
                let off_road: f64 = events
                    .iter()
                    .filter(|e| e.kind == InfractionKind::OutsideRouteLanes)
                    .map(|e| 1.0 - self.severity(e))
                    .product();
                let weights: f64 = events
                    .iter()
                    .filter(|e| e.kind != InfractionKind::OutsideRouteLanes && !e.kind.ends_route())
                    .map(Self::lb21_event_weight)
                    .sum();
                off_road / (1.0 + weights)
            }
        }
    }
}

/// 1 − p/100 for a min-speed event, never negative.
fn slowness(event: &Event) -> f64 {
    (1.0 - event.percentage.unwrap_or(100.0) / 100.0).max(0.0)
}

impl fmt::Display for PenaltyPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PenaltyPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PenaltyPreset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!("unknown penalty preset `{s}` (expected lb2.0, bench2drive or lb2.1)")
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use InfractionKind::*;

    fn ev(kind: InfractionKind) -> Event {
        Event {
            kind,
            percentage: None,
        }
    }
    fn pct(kind: InfractionKind, p: f64) -> Event {
        Event {
            kind,
            percentage: Some(p),
        }
    }

    #[test]
    fn lb20_factors_match_the_leaderboard() {
        let p = PenaltyPreset::Lb20;
        assert!((p.infraction_penalty(&[ev(CollisionPedestrian)]) - 0.5).abs() < 1e-12);
        assert!((p.infraction_penalty(&[ev(CollisionVehicle), ev(RedLight)]) - 0.42).abs() < 1e-12);
        // Public PDM-Lite result: yield (0.7) and one min-speed event at 79.63 %.
        let ip = p.infraction_penalty(&[ev(YieldToEmergencyVehicle), pct(MinSpeed, 79.63)]);
        assert!((ip - 0.657223).abs() < 1e-6, "{ip}");
        // Off-road 6.12 % of the completed route.
        assert!((p.infraction_penalty(&[pct(OutsideRouteLanes, 6.12)]) - 0.9388).abs() < 1e-12);
        // Route-ending events carry no factor.
        assert_eq!(
            p.infraction_penalty(&[ev(RouteTimeout), ev(AgentBlocked), ev(RouteDeviation)]),
            1.0
        );
        // A min-speed checkpoint above traffic's speed costs nothing.
        assert_eq!(p.infraction_penalty(&[pct(MinSpeed, 132.0)]), 1.0);
    }

    #[test]
    fn bench2drive_ignores_min_speed_only() {
        let p = PenaltyPreset::Bench2Drive;
        assert_eq!(p.infraction_penalty(&[pct(MinSpeed, 10.0)]), 1.0);
        assert!((p.infraction_penalty(&[ev(StopSign)]) - 0.8).abs() < 1e-12);
    }

    #[test]
    fn lb21_divides_by_one_plus_weights() {
        let p = PenaltyPreset::Lb21;
        let ip = p.infraction_penalty(&[
            ev(CollisionPedestrian),
            ev(StopSign),
            pct(OutsideRouteLanes, 10.0),
        ]);
        assert!((ip - 0.9 / 2.25).abs() < 1e-12, "{ip}");
        let ip = p.infraction_penalty(&[pct(MinSpeed, 50.0)]);
        assert!((ip - 1.0 / 1.2).abs() < 1e-12);
        // A single event's severity is what the event alone removes.
        assert!((p.severity(&ev(CollisionPedestrian)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn presets_parse_by_name() {
        for p in PenaltyPreset::ALL {
            assert_eq!(p.name().parse::<PenaltyPreset>(), Ok(p));
        }
        assert!("lb3".parse::<PenaltyPreset>().is_err());
    }
}
