//! CSV rows with the exact columns and number formatting of the CARLA reference files
//! (`make_carla_reference.py`): `%.6f` floats, CARLA's enum names.

use crate::types::Waypoint;

/// The 17 waypoint columns, in order.
pub const WAYPOINT_FIELDS: [&str; 17] = [
    "road_id",
    "section_id",
    "lane_id",
    "s",
    "x",
    "y",
    "z",
    "yaw",
    "pitch",
    "roll",
    "lane_width",
    "is_junction",
    "junction_id",
    "lane_type",
    "lane_change",
    "left_marking",
    "right_marking",
];

/// Header fields with a prefix, e.g. `drv_road_id`.
pub fn prefixed(prefix: &str) -> Vec<String> {
    WAYPOINT_FIELDS
        .iter()
        .map(|f| format!("{prefix}{f}"))
        .collect()
}

/// Formats like Python's `"%.6f"` (no negative zero fix-up: Python prints -0.000000 too).
pub fn f6(v: f64) -> String {
    format!("{v:.6}")
}

/// A transform component as CARLA prints it: `carla.Location`/`Rotation` hold `float`.
fn f6_32(v: f64) -> String {
    f6(v as f32 as f64)
}

/// Line ending of the reference files (Python's csv module writes CRLF).
pub const EOL: &str = "\r\n";

/// The 17 cells of one waypoint; 17 empty cells for `None`.
pub fn waypoint_cells(wp: Option<&Waypoint>) -> Vec<String> {
    let Some(w) = wp else {
        return vec![String::new(); WAYPOINT_FIELDS.len()];
    };
    let t = &w.transform;
    vec![
        w.road_id.to_string(),
        w.section_id.to_string(),
        w.lane_id.to_string(),
        f6(w.s),
        f6_32(t.location.x),
        f6_32(t.location.y),
        f6_32(t.location.z),
        f6_32(t.rotation.yaw),
        f6_32(t.rotation.pitch),
        f6_32(t.rotation.roll),
        f6(w.lane_width),
        (w.is_junction as u8).to_string(),
        w.junction_id.to_string(),
        w.lane_type.name().to_string(),
        w.lane_change.name().to_string(),
        w.left_marking.name().to_string(),
        w.right_marking.name().to_string(),
    ]
}
