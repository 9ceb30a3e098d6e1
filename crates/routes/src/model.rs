//! Typed content of a route file (Leaderboard 2.0 / Bench2Drive layout). Coordinates are in
//! CARLA's world frame exactly as written in the XML; nothing is converted.

use crate::Location;

/// A whole route file: its routes in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteFile {
    pub routes: Vec<Route>,
}

impl RouteFile {
    /// The route with this `id` attribute, if any.
    pub fn route(&self, id: &str) -> Option<&Route> {
        self.routes.iter().find(|r| r.id == id)
    }
}

/// One `<route>`: where it runs, under which weather, and which scenarios wait along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// The `id` attribute, kept as text (the Leaderboard names records `RouteScenario_<id>`).
    pub id: String,
    pub town: String,
    /// Bench2Drive's optional `road_id` attribute (the road the route was cut from).
    pub road_id: Option<u32>,
    pub weathers: Vec<WeatherKeyframe>,
    /// The sparse `<waypoints><position/>` list the dense route is planned through.
    pub keypoints: Vec<Location>,
    pub scenarios: Vec<ScenarioConfig>,
    /// 1-based line of the `<route>` element, for messages about it.
    pub line: u32,
}

/// One `<weather>` keyframe: CARLA `WeatherParameters` fields given at a point of the route
/// (the Leaderboard interpolates between keyframes by route completion). Absent fields are `None`
/// and keep CARLA's defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WeatherKeyframe {
    pub route_percentage: f64,
    pub cloudiness: Option<f64>,
    pub precipitation: Option<f64>,
    pub precipitation_deposits: Option<f64>,
    pub wind_intensity: Option<f64>,
    pub sun_azimuth_angle: Option<f64>,
    pub sun_altitude_angle: Option<f64>,
    pub fog_density: Option<f64>,
    pub fog_distance: Option<f64>,
    pub fog_falloff: Option<f64>,
    pub wetness: Option<f64>,
    pub scattering_intensity: Option<f64>,
    pub mie_scattering_scale: Option<f64>,
    pub rayleigh_scattering_scale: Option<f64>,
    pub dust_storm: Option<f64>,
}

impl WeatherKeyframe {
    /// Attribute names accepted besides `route_percentage` (CARLA 0.9.15 `WeatherParameters`).
    pub const FIELDS: [&'static str; 14] = [
        "cloudiness",
        "precipitation",
        "precipitation_deposits",
        "wind_intensity",
        "sun_azimuth_angle",
        "sun_altitude_angle",
        "fog_density",
        "fog_distance",
        "fog_falloff",
        "wetness",
        "scattering_intensity",
        "mie_scattering_scale",
        "rayleigh_scattering_scale",
        "dust_storm",
    ];

    /// Mutable slot of a named field, `None` for unknown names.
    pub(crate) fn slot(&mut self, name: &str) -> Option<&mut Option<f64>> {
        Some(match name {
            "cloudiness" => &mut self.cloudiness,
            "precipitation" => &mut self.precipitation,
            "precipitation_deposits" => &mut self.precipitation_deposits,
            "wind_intensity" => &mut self.wind_intensity,
            "sun_azimuth_angle" => &mut self.sun_azimuth_angle,
            "sun_altitude_angle" => &mut self.sun_altitude_angle,
            "fog_density" => &mut self.fog_density,
            "fog_distance" => &mut self.fog_distance,
            "fog_falloff" => &mut self.fog_falloff,
            "wetness" => &mut self.wetness,
            "scattering_intensity" => &mut self.scattering_intensity,
            "mie_scattering_scale" => &mut self.mie_scattering_scale,
            "rayleigh_scattering_scale" => &mut self.rayleigh_scattering_scale,
            "dust_storm" => &mut self.dust_storm,
            _ => return None,
        })
    }
}

/// Where a scenario triggers: `<trigger_point x y z yaw/>`, CARLA frame, yaw in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriggerPoint {
    pub location: Location,
    pub yaw_deg: f64,
}

/// One `<scenario name type>` with its trigger point and parameters in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioConfig {
    /// Instance name, e.g. "ParkingExit_1".
    pub name: String,
    /// The scenario class named by the XML `type` attribute, e.g. "ParkingExit".
    /// See [`crate::catalogue`] for the known ones.
    pub scenario_type: String,
    pub trigger: TriggerPoint,
    pub params: Vec<Param>,
    pub line: u32,
}

impl ScenarioConfig {
    /// The first parameter with this element name.
    pub fn param(&self, name: &str) -> Option<&ParamValue> {
        self.params
            .iter()
            .find(|p| p.name == name)
            .map(|p| &p.value)
    }
}

/// One parameter element of a scenario, e.g. `<distance value="50"/>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Element name, e.g. "distance", "frequency", "start_actor_flow".
    pub name: String,
    pub value: ParamValue,
    /// Every attribute exactly as written, in file order (the typed value is derived from these).
    pub attributes: Vec<(String, String)>,
    pub line: u32,
}

/// The typed meaning of a parameter element, decided by its attribute set:
/// `value` → integer / number / bool / text; `x y z [yaw]` → location; `from to` → interval.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// `value` that reads as a whole number, e.g. `distance value="50"`.
    Integer(i64),
    /// `value` that reads as a real number, e.g. `offset value="0.4"`.
    Number(f64),
    /// `value="true"` / `value="false"` (any case).
    Bool(bool),
    /// Any other `value`, e.g. `direction value="right"`, `blocker_model value="static.prop.container"`.
    Text(String),
    /// `x y z` and optionally `yaw` (degrees), CARLA frame, e.g. `start_actor_flow`.
    Location {
        location: Location,
        yaw_deg: Option<f64>,
    },
    /// `from to`, e.g. `frequency from="40" to="90"`.
    Interval { from: f64, to: f64 },
    /// An attribute set none of the above fits; see [`Param::attributes`].
    Other,
}

impl ParamValue {
    /// Integer or real value as f64.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            ParamValue::Integer(i) => Some(i as f64),
            ParamValue::Number(x) => Some(x),
            _ => None,
        }
    }
    pub fn as_i64(&self) -> Option<i64> {
        match *self {
            ParamValue::Integer(i) => Some(i),
            _ => None,
        }
    }
    pub fn as_bool(&self) -> Option<bool> {
        match *self {
            ParamValue::Bool(b) => Some(b),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match self {
            ParamValue::Text(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_location(&self) -> Option<Location> {
        match *self {
            ParamValue::Location { location, .. } => Some(location),
            _ => None,
        }
    }
    pub fn as_interval(&self) -> Option<(f64, f64)> {
        match *self {
            ParamValue::Interval { from, to } => Some((from, to)),
            _ => None,
        }
    }
}
