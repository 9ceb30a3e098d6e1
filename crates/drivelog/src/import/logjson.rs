//! The Leaderboard human agent's `log.json` (log mode of `human_agent.py` / the log agent):
//! `{"records": [{"control": {throttle, steer, brake, hand_brake, reverse, ...},
//! "state": {"transform": {x, y, z, roll, pitch, yaw}, "velocity": {...}, ...}}, ...]}`,
//! one record per agent tick (20 Hz). Its first record is not the recording's first frame
//! (the offset depends on the tools), so records are aligned to the imported frames by the
//! ego's position.

use crate::schema::Control;
use priboot_snapshot::Vec3;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
pub struct LogJson {
    pub records: Vec<LogRecord>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct LogRecord {
    pub control: LogControl,
    #[serde(default)]
    pub state: Option<LogState>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
pub struct LogControl {
    #[serde(default)]
    pub throttle: f64,
    #[serde(default)]
    pub steer: f64,
    #[serde(default)]
    pub brake: f64,
    #[serde(default)]
    pub hand_brake: bool,
    #[serde(default)]
    pub reverse: bool,
}

#[derive(Debug, Clone, Deserialize)]
pub struct LogState {
    pub transform: LogTransform,
}

#[derive(Debug, Clone, Copy, Deserialize)]
pub struct LogTransform {
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub z: f64,
    #[serde(default)]
    pub yaw: f64,
}

impl LogControl {
    pub fn control(&self) -> Control {
        Control {
            steer: self.steer,
            throttle: self.throttle,
            brake: self.brake,
            hand_brake: self.hand_brake,
            reverse: self.reverse,
        }
    }
}

/// How the records line up with the frames: record `i` is frame `i + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    pub offset: i64,
    /// Median 2-D distance between the record poses and the frame poses they align to, metres.
    pub median_error_m: f64,
    /// Record/frame pairs compared.
    pub overlap: usize,
}

/// The offset that makes the record poses best match the frame poses (hero positions at
/// 20 Hz). Offsets with fewer than `min_overlap` pairs are not considered. `None` when no
/// record has a pose or nothing overlaps enough.
pub fn align(records: &[LogRecord], frames: &[Vec3], min_overlap: usize) -> Option<Alignment> {
    let poses: Vec<Option<(f64, f64)>> = records
        .iter()
        .map(|r| r.state.as_ref().map(|s| (s.transform.x, s.transform.y)))
        .collect();
    if poses.iter().all(Option::is_none) || frames.is_empty() {
        return None;
    }
    let (n, m) = (poses.len() as i64, frames.len() as i64);
    let mut best: Option<Alignment> = None;
    let mut dists = Vec::new();
    for offset in (1 - n)..m {
        dists.clear();
        let i0 = (-offset).max(0);
        let i1 = n.min(m - offset);
        for i in i0..i1 {
            if let Some((x, y)) = poses[i as usize] {
                let f = frames[(i + offset) as usize];
                dists.push((f.x - x).hypot(f.y - y));
            }
        }
        if dists.len() < min_overlap.max(1) {
            continue;
        }
        // The median, so a few records from before or after the recording (or a respawn)
        // do not pull the answer.
        let mid = dists.len() / 2;
        let (_, median, _) = dists.select_nth_unstable_by(mid, f64::total_cmp);
        let median = *median;
        if best.is_none_or(|b| median < b.median_error_m) {
            best = Some(Alignment {
                offset,
                median_error_m: median,
                overlap: dists.len(),
            });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(x: f64, y: f64, throttle: f64) -> LogRecord {
        LogRecord {
            control: LogControl {
                throttle,
                steer: 0.0,
                brake: 0.0,
                hand_brake: false,
                reverse: false,
            },
            state: Some(LogState {
                transform: LogTransform {
                    x,
                    y,
                    z: 0.0,
                    yaw: 0.0,
                },
            }),
        }
    }

    #[test]
    fn finds_the_offset_by_pose() {
        // Frames along an L-shaped path; records start 17 frames in, rounded to 0.1 m.
        let frames: Vec<Vec3> = (0..200)
            .map(|k| {
                let s = k as f64 * 0.3;
                if s < 30.0 {
                    Vec3::new(s, 0.0, 0.0)
                } else {
                    Vec3::new(30.0, s - 30.0, 0.0)
                }
            })
            .collect();
        let records: Vec<LogRecord> = frames[17..150]
            .iter()
            .map(|p| {
                rec(
                    (p.x * 10.0).round() / 10.0,
                    (p.y * 10.0).round() / 10.0,
                    0.5,
                )
            })
            .collect();
        let a = align(&records, &frames, 50).unwrap();
        assert_eq!(a.offset, 17);
        assert!(a.median_error_m < 0.05);
        // Records that begin before the recording (negative offset) are found too.
        let early: Vec<LogRecord> = (0..10)
            .map(|_| rec(-50.0, -50.0, 0.0))
            .chain(records.clone())
            .collect();
        assert_eq!(align(&early, &frames, 50).unwrap().offset, 7);
    }

    #[test]
    fn parses_the_leaderboard_layout() {
        let text = r#"{"records": [{"control": {"throttle": 1.0, "steer": -0.1, "brake": 0.0,
            "hand_brake": false, "reverse": false, "manual_gear_shift": false, "gear": 1},
            "state": {"velocity": {"x": 0.0, "y": 0.0, "z": 0.0, "value": 0.0},
            "transform": {"x": 1.5, "y": 2.5, "z": 0.0, "roll": 0.0, "pitch": 0.0, "yaw": 90.0}}},
            {"control": {"throttle": 0.0, "steer": 0.0, "brake": 1.0, "hand_brake": true,
            "reverse": false}}]}"#;
        let l: LogJson = serde_json::from_str(text).unwrap();
        assert_eq!(l.records.len(), 2);
        assert_eq!(l.records[0].control.control().steer, -0.1);
        assert_eq!(l.records[0].state.as_ref().unwrap().transform.yaw, 90.0);
        assert!(l.records[1].state.is_none() && l.records[1].control.hand_brake);
    }
}
