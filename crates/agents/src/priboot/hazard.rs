//! PRIBOOT's safety heuristic (facts §5.3–5.4): privileged object lists (the 5 nearest
//! vehicles, pedestrians and construction props within 50 m, by CARLA type id), one hazard
//! test per class, and the brake distances and slow-down bands the agent applies.

use priboot_snapshot::{ActorState, WorldSnapshot};

/// Objects further than this (3-D) are not listed, metres.
pub const DETECTION_RADIUS_M: f64 = 50.0;
/// Only this many nearest objects per class are tested.
pub const MAX_DETECTIONS: usize = 5;
/// Distance reported when a class has no hazard, metres.
pub const NO_HAZARD_M: f64 = 100.0;
/// Type-id substrings of construction props (the BEV's CONSTRUCTIONS layer, facts §2.4).
pub const CONSTRUCTION_IDS: [&str; 6] = [
    "static.prop.container",
    "static.prop.warningaccident",
    "static.prop.warningconstruction",
    "static.prop.constructioncone",
    "static.prop.trafficwarning",
    "static.prop.streetbarrier",
];
/// Bicycle blueprints (by substring), which the vehicle test skips when riding alongside.
pub const BIKE_IDS: [&str; 3] = ["crossbike", "diamondback", "gazelle"];

/// Emergency-brake distances and slow-down bands (the original's `agent.yaml` / agent code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig {
    pub brake_vehicle_m: f64,
    pub brake_pedestrian_m: f64,
    pub brake_construction_m: f64,
    /// Vehicle slow-down band end: multiplier 0.5 at `brake_vehicle_m` → 1.0 here.
    pub slow_vehicle_m: f64,
    /// Pedestrian band end: multiplier 0.1 → 0.6 over (brake, this].
    pub slow_pedestrian_m: f64,
    /// Construction band end: 0.5 → 1.0 over (brake, this].
    pub slow_construction_m: f64,
    /// The bands apply only at or above this ego speed, m/s.
    pub slow_min_speed_mps: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            brake_vehicle_m: 7.0,
            brake_pedestrian_m: 5.5,
            brake_construction_m: 4.0,
            slow_vehicle_m: 15.0,
            slow_pedestrian_m: 12.5,
            slow_construction_m: 5.0,
            slow_min_speed_mps: 3.0,
        }
    }
}

/// One listed object in the ego frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle<'a> {
    pub id: u64,
    pub type_id: &'a str,
    /// Ego frame (x forward, y right), metres.
    pub local: [f64; 2],
    /// Its yaw minus the ego's, in [−180, 180) degrees.
    pub yaw_rel_deg: f64,
    /// Ground speed, m/s.
    pub speed_mps: f64,
}

/// The nearest hazard per class; `NO_HAZARD_M` and `None` where there is none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HazardDistances {
    pub vehicle_m: f64,
    pub pedestrian_m: f64,
    pub construction_m: f64,
    pub vehicle_id: Option<u64>,
    pub pedestrian_id: Option<u64>,
    pub construction_id: Option<u64>,
}

impl Default for HazardDistances {
    fn default() -> Self {
        HazardDistances {
            vehicle_m: NO_HAZARD_M,
            pedestrian_m: NO_HAZARD_M,
            construction_m: NO_HAZARD_M,
            vehicle_id: None,
            pedestrian_id: None,
            construction_id: None,
        }
    }
}

/// Which class forced the emergency brake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HazardClass {
    Vehicle,
    Pedestrian,
    Construction,
}

/// The heuristic's verdict for one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyDecision {
    pub distances: HazardDistances,
    /// The first class (vehicle, pedestrian, construction) inside its brake distance.
    pub emergency: Option<HazardClass>,
    /// Some band was hit (only at speed ≥ `slow_min_speed_mps`).
    pub slow_down: bool,
    /// Throttle multiplier: the minimum over the bands hit, 1 otherwise.
    pub multiplier: f64,
}

/// `(a − b + 180) mod 360 − 180`, degrees.
pub fn relative_yaw_deg(a: f64, b: f64) -> f64 {
    (a - b + 180.0).rem_euclid(360.0) - 180.0
}

fn is_construction(type_id: &str) -> bool {
    CONSTRUCTION_IDS.iter().any(|c| type_id.contains(c))
}

/// The up to 5 nearest actors (3-D distance ≤ 50 m) that `keep` accepts, nearest first.
pub fn nearest<'a>(
    snap: &'a WorldSnapshot,
    keep: impl Fn(&ActorState) -> bool,
) -> Vec<Obstacle<'a>> {
    let ego = &snap.ego;
    let e = ego.pose.location;
    let mut found: Vec<(f64, &ActorState)> = snap
        .actors
        .iter()
        .filter(|a| a.id != ego.id && keep(a))
        .map(|a| {
            let l = a.pose.location;
            let d = ((l.x - e.x).powi(2) + (l.y - e.y).powi(2) + (l.z - e.z).powi(2)).sqrt();
            (d, a)
        })
        .filter(|(d, _)| *d <= DETECTION_RADIUS_M)
        .collect();
    // Ties broken by id so the order never depends on the actor list's order.
    found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
    found
        .into_iter()
        .take(MAX_DETECTIONS)
        .map(|(_, a)| {
            let (x, y) = ego.pose.to_local_2d(a.pose.location.x, a.pose.location.y);
            Obstacle {
                id: a.id,
                type_id: &a.type_id,
                local: [x, y],
                yaw_rel_deg: relative_yaw_deg(a.pose.yaw_deg, ego.pose.yaw_deg),
                speed_mps: a.velocity.norm_2d(),
            }
        })
        .collect()
}

/// `is_within_distance_ahead`: at the ego, or within `max_m` and less than `half_angle_deg`
/// off the heading.
pub fn within_distance_ahead(local: [f64; 2], max_m: f64, half_angle_deg: f64) -> bool {
    let d = local[0].hypot(local[1]);
    if d < 0.001 {
        return true;
    }
    if d > max_m {
        return false;
    }
    local[1].atan2(local[0]).to_degrees().abs() < half_angle_deg
}

/// `challenge_hazard_vehicle2`: the first listed vehicle in the ego's path (horizon
/// max(9.5, 2·v) m), with the original's rejection rules in their order.
pub fn vehicle_hazard(vehicles: &[Obstacle<'_>], ego_speed_mps: f64) -> Option<(u64, f64)> {
    let horizon = 9.5f64.max(2.0 * ego_speed_mps);
    vehicles.iter().find_map(|o| {
        let d = o.local[0].hypot(o.local[1]);
        let angle_to_car = (o.local[0] / (d + 1e-4))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        let heading_diff = o.yaw_rel_deg.abs();
        let bike = BIKE_IDS.iter().any(|b| o.type_id.contains(b));
        let reject = (heading_diff > 60.0 && !(angle_to_car < 15.0 && d < horizon))
            || angle_to_car > 30.0
            || d > horizon
            || (angle_to_car > 5.0 && o.speed_mps < 0.1)
            || (ego_speed_mps < 0.1 && angle_to_car > 5.0)
            || (bike && heading_diff < 45.0);
        (!reject).then_some((o.id, d))
    })
}

/// `lbc_hazard_walker`: the first listed pedestrian within 20 m and 80° of the heading.
pub fn pedestrian_hazard(walkers: &[Obstacle<'_>]) -> Option<(u64, f64)> {
    walkers
        .iter()
        .find(|o| within_distance_ahead(o.local, 20.0, 80.0))
        .map(|o| (o.id, o.local[0].hypot(o.local[1])))
}

/// `lbc_hazard_construction`: the first listed prop within 9.5 m and 10° of the heading
/// that does not face the ego (|relative yaw| ≤ 150°).
pub fn construction_hazard(props: &[Obstacle<'_>]) -> Option<(u64, f64)> {
    props
        .iter()
        .find(|o| o.yaw_rel_deg.abs() <= 150.0 && within_distance_ahead(o.local, 9.5, 10.0))
        .map(|o| (o.id, o.local[0].hypot(o.local[1])))
}

/// The three hazard tests on the snapshot's object lists.
pub fn hazard_distances(snap: &WorldSnapshot, ego_speed_mps: f64) -> HazardDistances {
    let vehicles = nearest(snap, |a| a.type_id.contains("vehicle"));
    let walkers = nearest(snap, |a| a.type_id.contains("walker.pedestrian"));
    let props = nearest(snap, |a| is_construction(&a.type_id));
    let mut h = HazardDistances::default();
    if let Some((id, d)) = vehicle_hazard(&vehicles, ego_speed_mps) {
        h.vehicle_m = d;
        h.vehicle_id = Some(id);
    }
    if let Some((id, d)) = pedestrian_hazard(&walkers) {
        h.pedestrian_m = d;
        h.pedestrian_id = Some(id);
    }
    if let Some((id, d)) = construction_hazard(&props) {
        h.construction_m = d;
        h.construction_id = Some(id);
    }
    h
}

/// Brake distances and slow-down bands applied to `distances`.
pub fn decide(
    cfg: &SafetyConfig,
    distances: HazardDistances,
    ego_speed_mps: f64,
) -> SafetyDecision {
    let h = &distances;
    let emergency = if h.vehicle_m < cfg.brake_vehicle_m {
        Some(HazardClass::Vehicle)
    } else if h.pedestrian_m < cfg.brake_pedestrian_m {
        Some(HazardClass::Pedestrian)
    } else if h.construction_m < cfg.brake_construction_m {
        Some(HazardClass::Construction)
    } else {
        None
    };
    let band = |d: f64, lo: f64, hi: f64, m_lo: f64, m_hi: f64| -> Option<f64> {
        (d > lo && d <= hi).then(|| m_lo + (m_hi - m_lo) * (d - lo) / (hi - lo))
    };
    let mut slow_down = false;
    let mut multiplier = 1.0f64;
    if ego_speed_mps >= cfg.slow_min_speed_mps {
        for m in [
            band(
                h.vehicle_m,
                cfg.brake_vehicle_m,
                cfg.slow_vehicle_m,
                0.5,
                1.0,
            ),
            band(
                h.pedestrian_m,
                cfg.brake_pedestrian_m,
                cfg.slow_pedestrian_m,
                0.1,
                0.6,
            ),
            band(
                h.construction_m,
                cfg.brake_construction_m,
                cfg.slow_construction_m,
                0.5,
                1.0,
            ),
        ]
        .into_iter()
        .flatten()
        {
            slow_down = true;
            multiplier = multiplier.min(m);
        }
    }
    SafetyDecision {
        distances,
        emergency,
        slow_down,
        multiplier,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use priboot_snapshot::{ActorClass, Pose, Vec3};

    fn actor(id: u64, type_id: &str, x: f64, y: f64, yaw: f64, speed: f64) -> ActorState {
        let (s, c) = yaw.to_radians().sin_cos();
        ActorState {
            id,
            class: ActorClass::from_type_id(type_id).unwrap_or(ActorClass::StaticProp),
            type_id: type_id.into(),
            pose: Pose::flat(x, y, yaw),
            extent: Vec3::new(1.0, 1.0, 1.0),
            velocity: Vec3::new(speed * c, speed * s, 0.0),
        }
    }

    /// Ego at the origin facing +x (world frame = ego frame), with `actors`.
    fn snap(actors: Vec<ActorState>) -> WorldSnapshot {
        WorldSnapshot {
            frame: 0,
            time_s: 0.0,
            ego: actor(1, "vehicle.lincoln.mkz_2020", 0.0, 0.0, 0.0, 0.0),
            actors,
            traffic_lights: vec![],
            stop_zone: None,
            route: vec![],
        }
    }

    #[test]
    fn relative_yaw_wraps_into_minus_180_to_180() {
        assert_eq!(relative_yaw_deg(170.0, -170.0), -20.0);
        assert_eq!(relative_yaw_deg(-170.0, 170.0), 20.0);
        assert_eq!(relative_yaw_deg(180.0, 0.0), -180.0);
    }

    #[test]
    fn lists_keep_the_five_nearest_within_50_m_by_type_id() {
        let mut a: Vec<ActorState> = (0..8)
            .map(|i| {
                actor(
                    10 + i,
                    "vehicle.audi.a2",
                    5.0 + 5.0 * i as f64,
                    0.0,
                    0.0,
                    1.0,
                )
            })
            .collect();
        a.push(actor(30, "vehicle.audi.a2", 0.0, 60.0, 0.0, 1.0));
        a.push(actor(31, "walker.pedestrian.0001", 3.0, 0.0, 0.0, 1.0));
        a.push(actor(32, "static.prop.trashcan01", 3.0, 0.0, 0.0, 0.0));
        let s = snap(a);
        let v = nearest(&s, |a| a.type_id.contains("vehicle"));
        assert_eq!(
            v.iter().map(|o| o.id).collect::<Vec<_>>(),
            [10, 11, 12, 13, 14]
        );
        let p = nearest(&s, |a| is_construction(&a.type_id));
        assert!(p.is_empty(), "a trash can is no construction prop");
        // The ego's own id is never listed.
        assert!(v.iter().all(|o| o.id != 1));
    }

    #[test]
    fn vehicle_ahead_in_lane_is_a_hazard_oncoming_beside_is_not() {
        // Slower car 6 m ahead, same heading: hazard at 6 m → emergency.
        let s = snap(vec![actor(5, "vehicle.audi.a2", 6.0, 0.2, 0.0, 1.0)]);
        let h = hazard_distances(&s, 5.0);
        assert_eq!(h.vehicle_id, Some(5));
        assert!((h.vehicle_m - 6.0f64.hypot(0.2)).abs() < 1e-9);
        let d = decide(&SafetyConfig::default(), h, 5.0);
        assert_eq!(d.emergency, Some(HazardClass::Vehicle));
        // Oncoming in the next lane (3.5 m left, heading 180°): rejected (angle > 30° or
        // heading > 60° off the narrow cone).
        let s = snap(vec![actor(6, "vehicle.audi.a2", 6.0, -3.5, 180.0, 8.0)]);
        assert_eq!(hazard_distances(&s, 5.0).vehicle_id, None);
        // Beyond the horizon max(9.5, 2v): 12 m ahead at v = 5 m/s is ignored, at 7 m/s not.
        let s = snap(vec![actor(7, "vehicle.audi.a2", 12.0, 0.0, 0.0, 1.0)]);
        assert_eq!(hazard_distances(&s, 5.0).vehicle_id, None);
        assert_eq!(hazard_distances(&s, 7.0).vehicle_id, Some(7));
        // A bike riding ahead in the same direction is skipped (it is overtaken).
        let s = snap(vec![actor(8, "vehicle.bh.crossbike", 5.0, 0.0, 0.0, 3.0)]);
        assert_eq!(hazard_distances(&s, 5.0).vehicle_id, None);
        // Standing ego and a car 10° off the heading: ignored (rule 5).
        let s = snap(vec![actor(9, "vehicle.audi.a2", 5.0, 0.9, 0.0, 2.0)]);
        assert_eq!(hazard_distances(&s, 0.0).vehicle_id, None);
        assert_eq!(hazard_distances(&s, 2.0).vehicle_id, Some(9));
    }

    #[test]
    fn pedestrian_and_construction_cones() {
        let s = snap(vec![
            actor(20, "walker.pedestrian.0002", 10.0, 10.0, 90.0, 1.0), // 45°, 14.1 m
            actor(21, "static.prop.constructioncone", 3.0, 0.3, 0.0, 0.0), // 5.7°, 3.0 m
            actor(22, "static.prop.constructioncone", 2.0, 1.0, 0.0, 0.0), // 26.6°: outside 10°
        ]);
        let h = hazard_distances(&s, 4.0);
        assert_eq!(h.pedestrian_id, Some(20));
        assert!((h.pedestrian_m - 200f64.sqrt()).abs() < 1e-9);
        assert_eq!(h.construction_id, Some(21));
        // A walker behind the ego (more than 80° off) is no hazard.
        let s = snap(vec![actor(
            23,
            "walker.pedestrian.0002",
            -5.0,
            1.0,
            0.0,
            1.0,
        )]);
        assert_eq!(hazard_distances(&s, 4.0).pedestrian_id, None);
        // A prop turned against the ego (|yaw| > 150°) is skipped.
        let s = snap(vec![actor(
            24,
            "static.prop.streetbarrier",
            3.0,
            0.0,
            170.0,
            0.0,
        )]);
        assert_eq!(hazard_distances(&s, 4.0).construction_id, None);
    }

    #[test]
    fn slow_down_bands_and_brake_distances() {
        let cfg = SafetyConfig::default();
        let at = |v: f64, p: f64, c: f64| HazardDistances {
            vehicle_m: v,
            pedestrian_m: p,
            construction_m: c,
            ..HazardDistances::default()
        };
        let d = decide(&cfg, at(11.0, 100.0, 100.0), 5.0);
        assert!(d.slow_down && d.emergency.is_none());
        assert!((d.multiplier - 0.75).abs() < 1e-12, "vehicle band midpoint");
        let d = decide(&cfg, at(15.0, 100.0, 100.0), 5.0);
        assert!(
            d.slow_down && (d.multiplier - 1.0).abs() < 1e-12,
            "band end inclusive"
        );
        let d = decide(&cfg, at(15.01, 100.0, 100.0), 5.0);
        assert!(!d.slow_down && d.multiplier == 1.0);
        let d = decide(&cfg, at(100.0, 9.0, 100.0), 5.0);
        assert!(
            (d.multiplier - 0.35).abs() < 1e-12,
            "pedestrian: 0.1 + 0.5·3.5/7"
        );
        let d = decide(&cfg, at(100.0, 100.0, 4.5), 5.0);
        assert!((d.multiplier - 0.75).abs() < 1e-12, "construction");
        // The smallest multiplier wins.
        let d = decide(&cfg, at(11.0, 9.0, 100.0), 5.0);
        assert!((d.multiplier - 0.35).abs() < 1e-12);
        // Below 3 m/s no band applies.
        let d = decide(&cfg, at(11.0, 9.0, 4.5), 2.9);
        assert!(!d.slow_down && d.multiplier == 1.0);
        // Brake distances are strict: exactly 7 m is the band's lower end, no brake.
        assert_eq!(decide(&cfg, at(7.0, 100.0, 100.0), 5.0).emergency, None);
        assert_eq!(
            decide(&cfg, at(6.99, 100.0, 100.0), 0.0).emergency,
            Some(HazardClass::Vehicle)
        );
        assert_eq!(
            decide(&cfg, at(100.0, 5.4, 100.0), 0.0).emergency,
            Some(HazardClass::Pedestrian)
        );
        assert_eq!(
            decide(&cfg, at(100.0, 100.0, 3.9), 0.0).emergency,
            Some(HazardClass::Construction)
        );
    }
}
