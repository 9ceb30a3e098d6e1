//! The parsed OpenDRIVE model, read-only, as in the file: OpenDRIVE frame (y left, radians),
//! s along each road's reference line. Use [`crate::Map`] for CARLA-frame answers; this raw
//! data is for renderers and simulators that need every record.

use crate::types::{LaneMarkingColor, LaneMarkingType, LaneType};

/// Cubic `a + b*ds + c*ds^2 + d*ds^3` with `ds = s - s0`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cubic {
    /// Start of validity (for lane widths and road marks: the offset from the section start).
    pub s0: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

impl Cubic {
    #[inline]
    pub fn eval(&self, s: f64) -> f64 {
        let ds = s - self.s0;
        self.a + ds * (self.b + ds * (self.c + ds * self.d))
    }
    #[inline]
    pub fn deriv(&self, s: f64) -> f64 {
        let ds = s - self.s0;
        self.b + ds * (2.0 * self.c + ds * 3.0 * self.d)
    }
    pub fn is_zero_above_linear(&self) -> bool {
        self.c == 0.0 && self.d == 0.0
    }
}

/// Index of the record valid at `s` in records sorted by `s0`: the last one with `s0 <= s`,
/// or the first one when `s` lies before all of them.
#[inline]
pub fn record_at<T>(records: &[T], s: f64, s0: impl Fn(&T) -> f64) -> Option<usize> {
    if records.is_empty() {
        return None;
    }
    let n = records.partition_point(|r| s0(r) <= s);
    Some(n.saturating_sub(1))
}

#[derive(Clone, Debug, PartialEq)]
pub enum ParamRange {
    ArcLength,
    Normalized,
}

/// One reference-line primitive of the plan view.
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryKind {
    Line,
    Arc {
        curvature: f64,
    },
    Spiral {
        curv_start: f64,
        curv_end: f64,
    },
    /// Cubic v(u) in the local frame, u along the start heading.
    Poly3 {
        a: f64,
        b: f64,
        c: f64,
        d: f64,
    },
    ParamPoly3 {
        u: [f64; 4],
        v: [f64; 4],
        range: ParamRange,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub s: f64,
    pub x: f64,
    pub y: f64,
    /// Start heading, radians, OpenDRIVE frame.
    pub hdg: f64,
    pub length: f64,
    pub kind: GeometryKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactPoint {
    Start,
    End,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementType {
    Road,
    Junction,
}

/// `<predecessor>`/`<successor>` of a road.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadLink {
    pub element_type: ElementType,
    pub element_id: i64,
    pub contact_point: Option<ContactPoint>,
    pub line: u32,
}

/// `<type>` record of a road, with its speed limit converted to m/s.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadType {
    pub s: f64,
    pub kind: String,
    pub speed_limit_mps: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RoadMark {
    /// Offset from the lane section start.
    pub s_offset: f64,
    pub kind: LaneMarkingType,
    pub color: LaneMarkingColor,
    /// The raw `laneChange` attribute ("increase", "decrease", "both", "none"), lower case;
    /// empty when absent.
    pub lane_change: String,
    pub width: f64,
    pub material: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Lane {
    pub id: i32,
    pub lane_type: LaneType,
    /// The raw `type` attribute, for types CARLA does not know.
    pub type_name: String,
    pub level: bool,
    pub predecessors: Vec<i32>,
    pub successors: Vec<i32>,
    /// Widths, `s0` = sOffset from the section start.
    pub widths: Vec<Cubic>,
    pub road_marks: Vec<RoadMark>,
    /// `<speed sOffset max unit>` records: (sOffset, m/s).
    pub speeds: Vec<(f64, f64)>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LaneSection {
    pub s: f64,
    /// End s (next section's start, or the road length).
    pub s_end: f64,
    pub single_side: bool,
    /// All lanes including the centre lane 0, sorted by id ascending.
    pub lanes: Vec<Lane>,
}

/// (fromLane, toLane) inclusive range.
pub type Validity = (i32, i32);

#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    pub id: String,
    pub name: String,
    pub s: f64,
    pub t: f64,
    pub z_offset: f64,
    pub h_offset: f64,
    pub pitch: f64,
    pub roll: f64,
    pub dynamic: bool,
    /// "+" (valid for lanes driving along s, i.e. right lanes), "-" or "none".
    pub orientation: String,
    pub country: String,
    /// OpenDRIVE `type`: "1000001" traffic light, "206" stop, "274" speed limit, ...
    pub kind: String,
    pub subtype: String,
    pub value: Option<f64>,
    pub unit: String,
    pub height: f64,
    pub width: f64,
    pub validity: Vec<Validity>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SignalReference {
    pub id: String,
    pub s: f64,
    pub t: f64,
    pub orientation: String,
    pub validity: Vec<Validity>,
    pub line: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerLocal {
    pub u: f64,
    pub v: f64,
    pub z: f64,
    pub height: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerRoad {
    pub s: f64,
    pub t: f64,
    pub dz: f64,
    pub height: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub id: String,
    pub name: String,
    /// OpenDRIVE `type`, e.g. "crosswalk".
    pub kind: String,
    pub s: f64,
    pub t: f64,
    pub z_offset: f64,
    pub hdg: f64,
    pub pitch: f64,
    pub roll: f64,
    pub orientation: String,
    pub length: f64,
    pub width: f64,
    pub height: f64,
    pub radius: f64,
    pub outline_local: Vec<CornerLocal>,
    pub outline_road: Vec<CornerRoad>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Road {
    pub id: u32,
    pub name: String,
    pub length: f64,
    /// Junction id, -1 for ordinary roads.
    pub junction: i32,
    pub predecessor: Option<RoadLink>,
    pub successor: Option<RoadLink>,
    pub types: Vec<RoadType>,
    pub plan_view: Vec<Geometry>,
    pub elevation: Vec<Cubic>,
    pub lane_offsets: Vec<Cubic>,
    pub sections: Vec<LaneSection>,
    pub signals: Vec<Signal>,
    pub signal_references: Vec<SignalReference>,
    pub objects: Vec<Object>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub id: String,
    pub incoming_road: u32,
    pub connecting_road: u32,
    pub contact_point: ContactPoint,
    /// (from lane on the incoming road, to lane on the connecting road).
    pub lane_links: Vec<(i32, i32)>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Junction {
    pub id: i32,
    pub name: String,
    pub connections: Vec<Connection>,
    /// Ids of the controllers (signal groups) of this junction.
    pub controllers: Vec<String>,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub id: String,
    pub name: String,
    /// Signal ids it controls.
    pub signals: Vec<String>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub name: String,
    pub rev_major: u32,
    pub rev_minor: u32,
    pub north: f64,
    pub south: f64,
    pub east: f64,
    pub west: f64,
}

/// The whole file. Roads keep file order; `Map` keeps an id → index table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OpenDrive {
    pub header: Header,
    pub roads: Vec<Road>,
    pub junctions: Vec<Junction>,
    pub controllers: Vec<Controller>,
}
