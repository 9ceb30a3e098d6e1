//! The actor blueprints the world spawns: CARLA blueprint ids (so that
//! `ActorClass::from_type_id` classifies them) with CARLA's bounding-box half sizes.

/// A vehicle blueprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleBlueprint {
    pub type_id: &'static str,
    /// Half sizes x (length), y (width), z (height), metres.
    pub extent: [f64; 3],
    /// Desired speed relative to the lane's speed limit.
    pub speed_factor: f64,
    /// Spawn weight.
    pub weight: u32,
}

const fn bp(type_id: &'static str, x: f64, y: f64, z: f64, f: f64, w: u32) -> VehicleBlueprint {
    VehicleBlueprint {
        type_id,
        extent: [x, y, z],
        speed_factor: f,
        weight: w,
    }
}

/// Cars, vans, trucks, a bus, emergency vehicles, bicycles and motorbikes.
pub const VEHICLES: [VehicleBlueprint; 17] = [
    bp("vehicle.tesla.model3", 2.40, 1.08, 0.74, 0.85, 10),
    bp("vehicle.audi.a2", 1.85, 0.90, 0.77, 0.85, 8),
    bp("vehicle.toyota.prius", 2.27, 1.01, 0.76, 0.85, 10),
    bp("vehicle.nissan.patrol_2021", 2.78, 1.07, 0.97, 0.85, 8),
    bp("vehicle.mercedes.coupe_2020", 2.34, 1.01, 0.74, 0.9, 8),
    bp("vehicle.lincoln.mkz_2020", 2.45, 1.06, 0.76, 0.85, 8),
    bp("vehicle.mercedes.sprinter", 2.96, 0.99, 1.28, 0.8, 5),
    bp("vehicle.carlamotors.carlacola", 2.60, 1.28, 1.28, 0.75, 3),
    bp("vehicle.carlamotors.european_hgv", 4.50, 1.40, 1.90, 0.7, 2),
    bp("vehicle.mitsubishi.fusorosa", 5.10, 1.70, 1.90, 0.7, 1),
    bp("vehicle.ford.ambulance", 3.18, 1.18, 1.22, 0.9, 1),
    bp(
        "vehicle.dodge.charger_police_2020",
        2.50,
        1.03,
        0.78,
        0.9,
        1,
    ),
    bp("vehicle.carlamotors.firetruck", 4.30, 1.40, 1.90, 0.8, 1),
    bp("vehicle.bh.crossbike", 0.74, 0.43, 0.55, 0.45, 2),
    bp("vehicle.gazelle.omafiets", 0.92, 0.32, 0.55, 0.45, 2),
    bp("vehicle.kawasaki.ninja", 1.02, 0.40, 0.64, 0.9, 2),
    // Scenario-only (weight 0): one of HazardAtSideLane's bicycle models.
    bp("vehicle.diamondback.century", 0.82, 0.19, 0.56, 0.45, 0),
];

/// Pedestrian blueprints (CARLA's walkers share one capsule-sized box).
pub const WALKER_IDS: [&str; 8] = [
    "walker.pedestrian.0001",
    "walker.pedestrian.0002",
    "walker.pedestrian.0005",
    "walker.pedestrian.0008",
    "walker.pedestrian.0012",
    "walker.pedestrian.0015",
    "walker.pedestrian.0021",
    "walker.pedestrian.0030",
];
pub const WALKER_EXTENT: [f64; 3] = [0.25, 0.25, 0.93];

/// Static props placed beside sidewalks.
pub const PROPS: [(&str, [f64; 3]); 4] = [
    ("static.prop.trashcan01", [0.3, 0.3, 0.5]),
    ("static.prop.bench01", [0.9, 0.3, 0.4]),
    ("static.prop.container", [1.0, 0.6, 0.7]),
    ("static.prop.plantpot01", [0.4, 0.4, 0.5]),
];

/// Traffic-light pole box (collisions with it count as layout: 'traffic' in its type id).
pub const LIGHT_POLE_TYPE: &str = "traffic.traffic_light";
pub const LIGHT_POLE_EXTENT: [f64; 3] = [0.25, 0.25, 2.5];
