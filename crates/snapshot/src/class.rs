//! Actor classes with CARLA's blueprint meaning.

use serde::{Deserialize, Serialize};

/// What an actor is, as far as driving (and the BEV) is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ActorClass {
    /// Cars, vans, trucks, buses.
    Vehicle,
    /// Police cars, ambulances, fire trucks.
    EmergencyVehicle,
    /// Pedal bicycles.
    Bicycle,
    /// Motorbikes and scooters (PRIBOOT's original BEV draws them as vehicles).
    Motorbike,
    Pedestrian,
    /// Cones, barriers, warning signs, containers: construction and accident props.
    Construction,
    /// Any other static prop or mesh (e.g. LB2.0's parked-car meshes).
    StaticProp,
}

const EMERGENCY: [&str; 3] = ["police", "ambulance", "firetruck"];
const CONSTRUCTION: [&str; 6] = [
    "static.prop.container",
    "static.prop.warningaccident",
    "static.prop.warningconstruction",
    "static.prop.constructioncone",
    "static.prop.trafficwarning",
    "static.prop.streetbarrier",
];
const BICYCLES: [&str; 3] = ["crossbike", "diamondback", "gazelle"];
const MOTORBIKES: [&str; 4] = ["harley-davidson", "kawasaki", "vespa", "yamaha"];

impl ActorClass {
    /// Class of a CARLA blueprint id, tested in PRIBOOT's order (emergency, construction,
    /// walker, bike, vehicle). `None` for actors that are not drawn (sensors, lights, signs).
    pub fn from_type_id(type_id: &str) -> Option<ActorClass> {
        let has = |list: &[&str]| list.iter().any(|k| type_id.contains(k));
        if has(&EMERGENCY) {
            Some(ActorClass::EmergencyVehicle)
        } else if has(&CONSTRUCTION) {
            Some(ActorClass::Construction)
        } else if type_id.contains("walker") && !type_id.starts_with("controller") {
            Some(ActorClass::Pedestrian)
        } else if has(&BICYCLES) {
            Some(ActorClass::Bicycle)
        } else if type_id.starts_with("vehicle.") && has(&MOTORBIKES) {
            Some(ActorClass::Motorbike)
        } else if type_id.starts_with("vehicle.") {
            Some(ActorClass::Vehicle)
        } else if type_id.starts_with("static.") {
            Some(ActorClass::StaticProp)
        } else {
            None
        }
    }

    /// Two-wheelers: what the BEV "bike" class means.
    pub fn is_bike(self) -> bool {
        matches!(self, ActorClass::Bicycle | ActorClass::Motorbike)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blueprints_map_to_classes() {
        use ActorClass::*;
        let cases = [
            ("vehicle.lincoln.mkz_2020", Some(Vehicle)),
            ("vehicle.dodge.charger_police_2020", Some(EmergencyVehicle)),
            ("vehicle.ford.ambulance", Some(EmergencyVehicle)),
            ("vehicle.carlamotors.firetruck", Some(EmergencyVehicle)),
            ("vehicle.bh.crossbike", Some(Bicycle)),
            ("vehicle.gazelle.omafiets", Some(Bicycle)),
            ("vehicle.kawasaki.ninja", Some(Motorbike)),
            ("walker.pedestrian.0015", Some(Pedestrian)),
            ("controller.ai.walker", None),
            ("static.prop.constructioncone", Some(Construction)),
            ("static.prop.warningaccident", Some(Construction)),
            ("static.prop.mesh", Some(StaticProp)),
            ("traffic.traffic_light", None),
            ("traffic.stop", None),
            ("sensor.camera.rgb", None),
        ];
        for (id, want) in cases {
            assert_eq!(ActorClass::from_type_id(id), want, "{id}");
        }
    }
}
