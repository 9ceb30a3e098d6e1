//! Small value types of CARLA's map API, in CARLA's world frame
//! (x = x_odr, y = -y_odr, z up, angles in degrees, left-handed).

use std::fmt;
use std::ops::{BitAnd, BitOr};

/// A point in CARLA's world frame, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Location {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Location {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Location { x, y, z }
    }
    /// Euclidean distance in 3-D.
    pub fn distance(&self, o: &Location) -> f64 {
        ((self.x - o.x).powi(2) + (self.y - o.y).powi(2) + (self.z - o.z).powi(2)).sqrt()
    }
    /// Distance in the ground plane.
    pub fn distance_2d(&self, o: &Location) -> f64 {
        (self.x - o.x).hypot(self.y - o.y)
    }
}

/// CARLA rotation in degrees. Yaw is NOT normalised (CARLA reports e.g. 359.98 or -179.97).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rotation {
    pub pitch: f64,
    pub yaw: f64,
    pub roll: f64,
}

/// Location + rotation, as `carla.Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transform {
    pub location: Location,
    pub rotation: Rotation,
}

impl Transform {
    /// Unit vector the transform faces, CARLA frame (UE4 convention, pitch up positive).
    pub fn forward(&self) -> Location {
        let (p, y) = (
            self.rotation.pitch.to_radians(),
            self.rotation.yaw.to_radians(),
        );
        Location::new(p.cos() * y.cos(), p.cos() * y.sin(), p.sin())
    }
}

/// Lane types as CARLA's bit flags (`carla.LaneType`); combine with `|`, test with `intersects`.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct LaneType(pub u32);

impl LaneType {
    pub const NONE: LaneType = LaneType(1);
    pub const DRIVING: LaneType = LaneType(1 << 1);
    pub const STOP: LaneType = LaneType(1 << 2);
    pub const SHOULDER: LaneType = LaneType(1 << 3);
    pub const BIKING: LaneType = LaneType(1 << 4);
    pub const SIDEWALK: LaneType = LaneType(1 << 5);
    pub const BORDER: LaneType = LaneType(1 << 6);
    pub const RESTRICTED: LaneType = LaneType(1 << 7);
    pub const PARKING: LaneType = LaneType(1 << 8);
    pub const BIDIRECTIONAL: LaneType = LaneType(1 << 9);
    pub const MEDIAN: LaneType = LaneType(1 << 10);
    pub const SPECIAL1: LaneType = LaneType(1 << 11);
    pub const SPECIAL2: LaneType = LaneType(1 << 12);
    pub const SPECIAL3: LaneType = LaneType(1 << 13);
    pub const ROAD_WORKS: LaneType = LaneType(1 << 14);
    pub const TRAM: LaneType = LaneType(1 << 15);
    pub const RAIL: LaneType = LaneType(1 << 16);
    pub const ENTRY: LaneType = LaneType(1 << 17);
    pub const EXIT: LaneType = LaneType(1 << 18);
    pub const OFF_RAMP: LaneType = LaneType(1 << 19);
    pub const ON_RAMP: LaneType = LaneType(1 << 20);
    /// Every type except NONE, as CARLA's `LaneType.Any` (0xFFFFFFFE).
    pub const ANY: LaneType = LaneType(0xFFFF_FFFE);

    const NAMES: [(&'static str, &'static str); 21] = [
        ("NONE", "none"),
        ("Driving", "driving"),
        ("Stop", "stop"),
        ("Shoulder", "shoulder"),
        ("Biking", "biking"),
        ("Sidewalk", "sidewalk"),
        ("Border", "border"),
        ("Restricted", "restricted"),
        ("Parking", "parking"),
        ("Bidirectional", "bidirectional"),
        ("Median", "median"),
        ("Special1", "special1"),
        ("Special2", "special2"),
        ("Special3", "special3"),
        ("RoadWorks", "roadworks"),
        ("Tram", "tram"),
        ("Rail", "rail"),
        ("Entry", "entry"),
        ("Exit", "exit"),
        ("OffRamp", "offramp"),
        ("OnRamp", "onramp"),
    ];

    /// True when the two masks share a bit.
    pub fn intersects(self, other: LaneType) -> bool {
        self.0 & other.0 != 0
    }

    /// From an OpenDRIVE `lane@type` value (case-insensitive). `None` for unknown names.
    pub fn from_xodr(s: &str) -> Option<LaneType> {
        let lower = s.to_ascii_lowercase();
        Self::NAMES
            .iter()
            .position(|(_, x)| *x == lower)
            .map(|i| LaneType(1 << i))
    }

    /// CARLA's Python name (`str(carla.LaneType.X)`), e.g. "Driving"; "Any" for ANY.
    pub fn name(self) -> &'static str {
        if self == Self::ANY {
            return "Any";
        }
        if self.0.is_power_of_two() {
            let i = self.0.trailing_zeros() as usize;
            if i < Self::NAMES.len() {
                return Self::NAMES[i].0;
            }
        }
        "Other"
    }
}

impl BitOr for LaneType {
    type Output = LaneType;
    fn bitor(self, o: LaneType) -> LaneType {
        LaneType(self.0 | o.0)
    }
}

impl BitAnd for LaneType {
    type Output = LaneType;
    fn bitand(self, o: LaneType) -> LaneType {
        LaneType(self.0 & o.0)
    }
}

impl fmt::Debug for LaneType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "LaneType({})", self.name())
    }
}

impl fmt::Display for LaneType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Permitted lane change of a waypoint, as `carla.LaneChange` (bit 0 = Right, bit 1 = Left).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneChange {
    None = 0,
    Right = 1,
    Left = 2,
    Both = 3,
}

impl LaneChange {
    pub fn from_bits(b: u8) -> LaneChange {
        match b & 3 {
            0 => LaneChange::None,
            1 => LaneChange::Right,
            2 => LaneChange::Left,
            _ => LaneChange::Both,
        }
    }
    /// CARLA's Python name: "NONE", "Right", "Left", "Both".
    pub fn name(self) -> &'static str {
        match self {
            LaneChange::None => "NONE",
            LaneChange::Right => "Right",
            LaneChange::Left => "Left",
            LaneChange::Both => "Both",
        }
    }
    pub fn allows_right(self) -> bool {
        (self as u8) & 1 != 0
    }
    pub fn allows_left(self) -> bool {
        (self as u8) & 2 != 0
    }
}

/// Road-mark type, as `carla.LaneMarkingType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneMarkingType {
    Other,
    Broken,
    Solid,
    SolidSolid,
    SolidBroken,
    BrokenSolid,
    BrokenBroken,
    BottsDots,
    Grass,
    Curb,
    None,
}

impl LaneMarkingType {
    /// From an OpenDRIVE `roadMark@type` ("solid", "broken solid", "botts dots", ...).
    /// Unknown values ("custom", "edge") are `Other`, as in CARLA.
    pub fn from_xodr(s: &str) -> LaneMarkingType {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" | "" => LaneMarkingType::None,
            "solid" => LaneMarkingType::Solid,
            "broken" => LaneMarkingType::Broken,
            "solid solid" => LaneMarkingType::SolidSolid,
            "solid broken" => LaneMarkingType::SolidBroken,
            "broken solid" => LaneMarkingType::BrokenSolid,
            "broken broken" => LaneMarkingType::BrokenBroken,
            "botts dots" => LaneMarkingType::BottsDots,
            "grass" => LaneMarkingType::Grass,
            "curb" => LaneMarkingType::Curb,
            _ => LaneMarkingType::Other,
        }
    }
    /// CARLA's Python name, e.g. "Broken", "NONE".
    pub fn name(self) -> &'static str {
        match self {
            LaneMarkingType::Other => "Other",
            LaneMarkingType::Broken => "Broken",
            LaneMarkingType::Solid => "Solid",
            LaneMarkingType::SolidSolid => "SolidSolid",
            LaneMarkingType::SolidBroken => "SolidBroken",
            LaneMarkingType::BrokenSolid => "BrokenSolid",
            LaneMarkingType::BrokenBroken => "BrokenBroken",
            LaneMarkingType::BottsDots => "BottsDots",
            LaneMarkingType::Grass => "Grass",
            LaneMarkingType::Curb => "Curb",
            LaneMarkingType::None => "NONE",
        }
    }
}

/// Road-mark colour, as `carla.LaneMarkingColor`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneMarkingColor {
    Standard,
    Blue,
    Green,
    Red,
    White,
    Yellow,
    Other,
}

impl LaneMarkingColor {
    pub fn from_xodr(s: &str) -> LaneMarkingColor {
        match s.trim().to_ascii_lowercase().as_str() {
            "standard" | "" => LaneMarkingColor::Standard,
            "blue" => LaneMarkingColor::Blue,
            "green" => LaneMarkingColor::Green,
            "red" => LaneMarkingColor::Red,
            "white" => LaneMarkingColor::White,
            "yellow" => LaneMarkingColor::Yellow,
            _ => LaneMarkingColor::Other,
        }
    }
}

/// A CARLA waypoint: a point on a lane centre, with the lane's attributes at that point.
/// Cheap to copy. Get them from [`crate::Map`]; `lane_index` ties it to the map that made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub road_id: u32,
    /// Index of the lane section in its road (0-based, file order), as CARLA's `section_id`.
    pub section_id: u32,
    pub lane_id: i32,
    /// Road reference-line s (both sides of the road), metres.
    pub s: f64,
    pub transform: Transform,
    pub lane_width: f64,
    pub is_junction: bool,
    /// Junction id, -1 outside junctions.
    pub junction_id: i32,
    pub lane_type: LaneType,
    pub lane_change: LaneChange,
    /// Marking on the driver's left (inner border of this lane), NONE when absent.
    pub left_marking: LaneMarkingType,
    /// Marking on the driver's right (outer border of this lane), NONE when absent.
    pub right_marking: LaneMarkingType,
    /// Index of the lane in the map's flat lane table ([`crate::Map::lane`]).
    pub lane_index: u32,
}

impl Waypoint {
    pub fn location(&self) -> Location {
        self.transform.location
    }
}
