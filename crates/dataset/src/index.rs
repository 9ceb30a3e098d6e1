//! One pass over a driving log at open: every frame is decoded (so damage is found now, not
//! mid-epoch) and what the targets need is kept in memory: the ego pose, speed and
//! measurements per frame, where each block starts, and which frames can be samples.
//! A sample later decodes only its own block.

use crate::error::{DatasetError, Result};
use crate::measurements::RoadCommand;
use priboot_drivelog::{DriveFrame, DriveLogReader, LogHeader, RoutePoint};
use priboot_snapshot::Pose;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Waypoint targets per sample.
pub const WAYPOINTS: usize = 4;
/// Time between waypoint targets, seconds (0.5 s: the controller's ×2 speed conversion).
pub const WAYPOINT_SPACING_S: f64 = 0.5;
/// Above this ego speed between two frames, m/s, a jump is a teleport (not driven distance).
const TELEPORT_MPS: f64 = 40.0;

/// What the dataset keeps of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameInfo {
    /// Frame number as logged.
    pub frame: u64,
    pub time_s: f64,
    /// The ego's pose (world frame).
    pub pose: Pose,
    pub speed_mps: f64,
    pub speed_limit_kmh: Option<f64>,
    pub blocked_time_s: f64,
    /// Logged target point, ego frame (x forward, y right), metres.
    pub target_point: Option<[f64; 2]>,
    pub command: RoadCommand,
    /// Where the snapshot's route sits in the header route (`None`: stored inline, or not
    /// a slice), and its length.
    pub route_start: Option<u32>,
    pub route_len: u32,
}

/// One block of the file: where it starts and how many of its frames read back intact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockSpan {
    /// Byte offset of the block tag.
    pub offset: u64,
    /// Position (in the log, from 0) of its first frame.
    pub first: u32,
    /// Frames of it that decoded.
    pub frames: u32,
    /// False when the block is followed by damage inside it (its later frames failed).
    pub clean: bool,
}

/// Frames that are not samples, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Skipped {
    /// The last 2 s of a log (or before a gap in frame numbers): no four future positions.
    pub no_future: u64,
    pub no_speed_limit: u64,
    pub no_target_point: u64,
}

/// A driving log as the dataset sees it.
#[derive(Debug, Clone)]
pub struct LogIndex {
    pub path: PathBuf,
    /// The path as errors print it.
    pub name: String,
    /// A stable key from the file name, mixed into each sample's augmentation seed (so a
    /// sample draws the same shift whether the log is opened alone, in a folder or a split).
    pub key: u64,
    pub header: LogHeader,
    pub frames: Vec<FrameInfo>,
    pub blocks: Vec<BlockSpan>,
    /// Frames between consecutive waypoint targets (10 at 20 Hz).
    pub step: usize,
    /// Positions of the frames that are samples, increasing.
    pub samples: Vec<u32>,
    pub skipped: Skipped,
    /// Recorded event kinds (`collision`, ...) and how often.
    pub events: BTreeMap<String, u64>,
    /// Scenarios that started (`scenario_start` events), by scenario type, counted in the
    /// same pass so that summaries need not decode the log again.
    pub scenario_starts: BTreeMap<String, u64>,
    /// The damage that ended reading early, when the log was opened with
    /// `keep_damaged` (the frames before it are indexed and usable).
    pub damage: Option<String>,
    /// Distance the ego drove, metres (teleports left out).
    pub driven_m: f64,
}

impl LogIndex {
    /// The route's name: its id from the header, else the file stem.
    pub fn route_name(&self) -> String {
        if !self.header.route_id.is_empty() {
            return self.header.route_id.clone();
        }
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.name.clone())
    }

    /// The block holding frame position `pos`.
    pub fn block_of(&self, pos: usize) -> Option<usize> {
        let i = self.blocks.partition_point(|b| b.first as usize <= pos);
        let b = i.checked_sub(1)?;
        let span = &self.blocks[b];
        (pos < span.first as usize + span.frames as usize).then_some(b)
    }

    /// Scenario types the producer recorded in the header (`extra.scenarios` or
    /// `extra.scenario_types`: strings, or objects with a `type` or `name`).
    pub fn scenario_types(&self) -> Vec<String> {
        let mut out = Vec::new();
        for key in ["scenarios", "scenario_types"] {
            if let Some(serde_json::Value::Array(items)) = self.header.extra.get(key) {
                for it in items {
                    let name = match it {
                        serde_json::Value::String(s) => Some(s.clone()),
                        serde_json::Value::Object(o) => o
                            .get("type")
                            .or_else(|| o.get("name"))
                            .and_then(|v| v.as_str())
                            .map(str::to_string),
                        _ => None,
                    };
                    out.extend(name);
                }
            }
        }
        out
    }
}

/// Stable 64-bit FNV-1a of a byte string.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Where `route` sits in the header route, searched from `hint` first (frames advance
/// along the route) and then from the start. Exact float equality: the reader rebuilt the
/// route from the header's points.
fn find_route_start(header: &[RoutePoint], frame: &DriveFrame, hint: usize) -> Option<u32> {
    let route = &frame.snapshot.route;
    let (first, last) = (route.first()?, route.last()?);
    let same = |k: usize, v: &priboot_snapshot::Vec3| {
        header
            .get(k)
            .is_some_and(|p| p.x == v.x && p.y == v.y && p.z == v.z)
    };
    let fits = |k: usize| same(k, first) && same(k + route.len() - 1, last);
    (hint..header.len())
        .chain(0..hint.min(header.len()))
        .find(|&k| fits(k))
        .map(|k| k as u32)
}

/// Reads and indexes one log. With `keep_damaged`, damage ends the log early (recorded in
/// `damage`); without, it is the error.
pub fn index_log(path: &Path, keep_damaged: bool) -> Result<LogIndex> {
    let name = path.display().to_string();
    let mut reader = DriveLogReader::open(path)?;
    let header = reader.header().clone();
    let fps = header.fps;
    let step_f = fps * WAYPOINT_SPACING_S;
    if !(step_f >= 1.0 && (step_f - step_f.round()).abs() < 1e-9) {
        return Err(DatasetError::Header {
            file: name,
            detail: format!(
                "fps {fps}: waypoint targets are {WAYPOINT_SPACING_S} s apart, which needs a whole number of frames (e.g. 20 fps)"
            ),
        });
    }
    let step = step_f.round() as usize;
    let mut frames: Vec<FrameInfo> = Vec::new();
    let mut blocks: Vec<BlockSpan> = Vec::new();
    let mut events = BTreeMap::new();
    let mut scenario_starts = BTreeMap::new();
    let mut damage = None;
    let mut hint = 0usize;
    loop {
        let before = reader.position();
        let next = reader.next_frame();
        let f = match next {
            Ok(Some(f)) => f,
            Ok(None) => break,
            Err(e) => {
                if !keep_damaged {
                    return Err(e.into());
                }
                if let Some(last) = blocks.last_mut() {
                    // Damage inside the block of the frames just read: that block's reader
                    // is left in an error state after its good frames.
                    if reader.position() == before {
                        last.clean = false;
                    }
                }
                damage = Some(e.to_string());
                break;
            }
        };
        let pos = frames.len();
        if reader.position() != before || blocks.is_empty() {
            // Reading this frame pulled a new block, which starts where the reader was.
            blocks.push(BlockSpan {
                offset: before,
                first: pos as u32,
                frames: 0,
                clean: true,
            });
        }
        blocks.last_mut().expect("pushed above").frames += 1;
        let m = &f.measurements;
        let command =
            RoadCommand::from_road_option(m.command).ok_or_else(|| DatasetError::Frame {
                file: name.clone(),
                frame: pos as u64,
                detail: format!("command {} is not a RoadOption value (-1, 1..6)", m.command),
            })?;
        let route_start = find_route_start(&header.route, &f, hint);
        if let Some(s) = route_start {
            hint = s as usize;
        }
        for e in &f.events {
            *events.entry(e.kind.clone()).or_insert(0) += 1;
            if e.kind == "scenario_start" {
                let ty = started_type(&e.detail).unwrap_or(&e.detail);
                *scenario_starts.entry(ty.to_string()).or_insert(0) += 1;
            }
        }
        frames.push(FrameInfo {
            frame: f.snapshot.frame,
            time_s: f.snapshot.time_s,
            pose: f.snapshot.ego.pose,
            speed_mps: m.speed_mps,
            speed_limit_kmh: m.speed_limit_kmh,
            blocked_time_s: m.blocked_time_s,
            target_point: m.target_point,
            command,
            route_start,
            route_len: f.snapshot.route.len() as u32,
        });
    }
    let (samples, skipped) = sample_positions(&frames, step);
    let driven_m = driven_distance(&frames, fps);
    let key = fnv1a(
        path.file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
            .as_bytes(),
    );
    Ok(LogIndex {
        path: path.to_path_buf(),
        name,
        key,
        header,
        frames,
        blocks,
        step,
        samples,
        skipped,
        events,
        scenario_starts,
        damage,
        driven_m,
    })
}

/// Frames with four future positions at `step` spacing (frame numbers consecutive up to
/// the last of them), a speed limit and a target point.
/// Scenario type from a `scenario_start` event's detail, "name (type)" as the recorder
/// writes it.
fn started_type(detail: &str) -> Option<&str> {
    let open = detail.rfind('(')?;
    detail[open + 1..].strip_suffix(')')
}

fn sample_positions(frames: &[FrameInfo], step: usize) -> (Vec<u32>, Skipped) {
    let mut out = Vec::new();
    let mut sk = Skipped::default();
    for (p, f) in frames.iter().enumerate() {
        let future_ok = (1..=WAYPOINTS).all(|k| {
            frames
                .get(p + k * step)
                .is_some_and(|g| g.frame == f.frame + (k * step) as u64)
        });
        if !future_ok {
            sk.no_future += 1;
        } else if f.speed_limit_kmh.is_none() {
            sk.no_speed_limit += 1;
        } else if f.target_point.is_none() {
            sk.no_target_point += 1;
        } else {
            out.push(p as u32);
        }
    }
    (out, sk)
}

fn driven_distance(frames: &[FrameInfo], fps: f64) -> f64 {
    frames
        .windows(2)
        .map(|w| {
            let (a, b) = (&w[0].pose.location, &w[1].pose.location);
            let d = (b.x - a.x).hypot(b.y - a.y);
            let dt = (w[1].frame.saturating_sub(w[0].frame)).max(1) as f64 / fps;
            if d / dt > TELEPORT_MPS {
                0.0
            } else {
                d
            }
        })
        .sum()
}

#[cfg(test)]
mod started_type_tests {
    use super::started_type;

    #[test]
    fn the_type_is_the_last_parenthesised_part() {
        assert_eq!(started_type("Accident_1 (Accident)"), Some("Accident"));
        assert_eq!(
            started_type("Flow (2) (NonSignalizedJunctionLeftTurnEnterFlow)"),
            Some("NonSignalizedJunctionLeftTurnEnterFlow")
        );
        assert_eq!(started_type("no type here"), None);
        assert_eq!(started_type("open (Accident"), None);
    }
}
