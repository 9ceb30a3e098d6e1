//! IRS on a route whose numbers were worked out by hand.

use priboot_scoring::results::{InfractionLists, RouteMeta, RouteRecord, RouteScores};
use priboot_scoring::{score_route, PenaltyPreset, ScoringRules};

fn record() -> RouteRecord {
    let mut inf = InfractionLists::default();
    inf.collisions_vehicle
        .push("Agent collided against object with type=vehicle.tesla.model3 and id=7 at (x=1.0, y=2.0, z=0.0)".into());
    inf.red_light
        .push("Agent ran a red light 12 at (x=5.0, y=6.0, z=0.0)".into());
    inf.min_speed_infractions
        .push("Average speed is 50.0% of the surrounding traffic's one".into());
    inf.outside_route_lanes.push(
        "Agent went outside its route lanes for about 100.0 meters (10.0% of the completed route)"
            .into(),
    );
    inf.route_timeout.push("Route timeout.".into());
    RouteRecord {
        index: Some(0),
        route_id: "RouteScenario_3_rep0".into(),
        scenario_name: None,
        weather_id: None,
        save_name: None,
        status: "Failed - Agent timed out".into(),
        num_infractions: 5,
        infractions: inf,
        scores: RouteScores {
            score_route: 80.0,
            score_penalty: 0.0,
            score_composed: 0.0,
        },
        meta: RouteMeta {
            route_length: 2000.0,
            duration_game: 300.0,
            duration_system: 10.0,
        },
        town_name: None,
    }
}

#[test]
fn irs_matches_the_hand_computation() {
    // By hand, λ = 4, L = 2 km, RC = 80:
    //   vehicle:   1 − p = 0.4            → exp(−4 · (1/2) · 0.4)  = exp(−0.8)
    //   red light: 1 − p = 0.3            → exp(−4 · (1/2) · 0.3)  = exp(−0.6)
    //   min speed at 50 %: 0.3 · 0.5 = 0.15 → exp(−4 · (1/2) · 0.15) = exp(−0.3)
    //   off-road 10 %:     0.10           → exp(−4 · (1/2) · 0.10) = exp(−0.2)
    //   route timeout: no factor
    //   IRS = 80 · exp(−1.9) = 80 · 0.1495686192 = 11.965489537
    //   IP  = 0.6 · 0.7 · 0.85 · 0.9 = 0.3213, DS = 25.704
    let s = score_route(&record(), &ScoringRules::default());
    assert_eq!(s.infraction_rate_score, 11.96549);
    assert_eq!(s.infraction_penalty, 0.3213);
    assert_eq!(s.driving_score, 25.704);

    // λ scales the exponent: λ = 2 gives 80 · exp(−0.95) = 30.9393
    let s2 = score_route(
        &record(),
        &ScoringRules {
            preset: PenaltyPreset::Lb20,
            lambda: 2.0,
        },
    );
    assert_eq!(s2.infraction_rate_score, 30.939282);

    // Bench2Drive drops the min-speed factor: 80 · exp(−1.6) = 16.1517
    let s3 = score_route(
        &record(),
        &ScoringRules {
            preset: PenaltyPreset::Bench2Drive,
            lambda: 4.0,
        },
    );
    assert_eq!(s3.infraction_rate_score, 16.151721);
}

#[test]
fn a_clean_route_has_irs_equal_to_rc() {
    let mut r = record();
    r.infractions = InfractionLists::default();
    let s = score_route(&r, &ScoringRules::default());
    assert_eq!(s.infraction_rate_score, 80.0);
    assert_eq!(s.driving_score, 80.0);
}

#[test]
fn empty_sums_are_positive_zero() {
    let mut r = record();
    r.infractions = InfractionLists::default();
    let s = score_route(&r, &ScoringRules::default());
    let g = priboot_scoring::score_global(&[s], 1, ScoringRules::default());
    let rates = serde_json::to_string(&g.global_record().infractions).unwrap();
    assert!(!rates.contains("-0.0"), "{rates}");
    assert!(rates.contains("\"outside_route_lanes\":0.0"), "{rates}");
}
