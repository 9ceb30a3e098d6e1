//! The generated network as plain OpenDRIVE records, ready to be written.

use crate::geom::{Pose, Prim};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Contact {
    Start,
    End,
}

impl Contact {
    pub fn as_str(self) -> &'static str {
        match self {
            Contact::Start => "start",
            Contact::End => "end",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LinkTo {
    Road { id: u64, contact: Contact },
    Junction(u64),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LaneType {
    Driving,
    Parking,
    Shoulder,
    Sidewalk,
}

impl LaneType {
    pub fn as_str(self) -> &'static str {
        match self {
            LaneType::Driving => "driving",
            LaneType::Parking => "parking",
            LaneType::Shoulder => "shoulder",
            LaneType::Sidewalk => "sidewalk",
        }
    }
}

/// A lane's outer road mark (OpenDRIVE `roadMark`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mark {
    pub kind: &'static str,
    pub color: &'static str,
    pub width: f64,
    pub lane_change: &'static str,
}

impl Mark {
    pub const NONE: Mark = Mark {
        kind: "none",
        color: "white",
        width: 0.0,
        lane_change: "none",
    };
    pub const CURB: Mark = Mark {
        kind: "curb",
        color: "white",
        width: 0.152,
        lane_change: "none",
    };
    pub const EDGE: Mark = Mark {
        kind: "solid",
        color: "white",
        width: 0.125,
        lane_change: "none",
    };
    pub const LANE: Mark = Mark {
        kind: "broken",
        color: "white",
        width: 0.125,
        lane_change: "both",
    };
    /// Centre line of a one-lane-per-direction street (CARLA's Town01 style: no overtaking).
    pub const CENTER_SINGLE: Mark = Mark {
        kind: "broken",
        color: "yellow",
        width: 0.125,
        lane_change: "none",
    };
    pub const CENTER_DOUBLE: Mark = Mark {
        kind: "solid solid",
        color: "yellow",
        width: 0.125,
        lane_change: "none",
    };
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Lane {
    pub id: i32,
    pub ty: LaneType,
    /// Width polynomial a + b*ds (cubic terms are zero).
    pub width_a: f64,
    pub width_b: f64,
    pub mark: Mark,
    pub pred: Option<i32>,
    pub succ: Option<i32>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Signal {
    pub id: u64,
    pub name: String,
    pub s: f64,
    pub t: f64,
    pub orientation: &'static str,
    pub dynamic: bool,
    pub kind: &'static str,
    pub value: f64,
    pub unit: Option<&'static str>,
    pub z_offset: f64,
    pub height: f64,
    pub width: f64,
    pub validity: (i32, i32),
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SignalRef {
    pub id: u64,
    pub s: f64,
    pub t: f64,
    pub orientation: &'static str,
    pub validity: (i32, i32),
}

/// Crosswalk object: a rectangle `length` across the road by `width` along it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Crosswalk {
    pub id: u64,
    pub s: f64,
    pub t: f64,
    pub hdg: f64,
    pub length: f64,
    pub width: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Road {
    pub id: u64,
    pub name: String,
    /// Junction id, or -1.
    pub junction: i64,
    pub start: Pose,
    pub prims: Vec<Prim>,
    pub pred: Option<LinkTo>,
    pub succ: Option<LinkTo>,
    pub speed_kmh: u32,
    pub center_mark: Mark,
    /// Constant lane offset (OpenDRIVE `laneOffset` a), metres, positive to the left.
    pub lane_offset: f64,
    /// Left lanes 1, 2, ... (outwards).
    pub left: Vec<Lane>,
    /// Right lanes -1, -2, ... (outwards).
    pub right: Vec<Lane>,
    pub signals: Vec<Signal>,
    pub refs: Vec<SignalRef>,
    pub crosswalks: Vec<Crosswalk>,
}

impl Road {
    pub fn length(&self) -> f64 {
        crate::geom::total_length(&self.prims)
    }

    pub fn lane_mut(&mut self, id: i32) -> Option<&mut Lane> {
        let side = if id > 0 {
            &mut self.left
        } else {
            &mut self.right
        };
        side.iter_mut().find(|l| l.id == id)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Connection {
    pub id: u32,
    pub incoming: u64,
    pub connecting: u64,
    /// (incoming lane, connecting-road lane).
    pub lane_links: Vec<(i32, i32)>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Junction {
    pub id: u64,
    pub connections: Vec<Connection>,
    /// (controller id, sequence).
    pub controllers: Vec<(u64, u32)>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Controller {
    pub id: u64,
    pub sequence: u32,
    pub signal: u64,
}

#[derive(Debug, Default)]
pub(crate) struct Network {
    pub roads: Vec<Road>,
    pub junctions: Vec<Junction>,
    pub controllers: Vec<Controller>,
}
