//! A file summary like CARLA's `show_recorder_file_info`: frames, duration, actors with their
//! lifetimes, the hero, collisions and packet totals. Built frame by frame; its size grows with
//! the number of actors and collisions, not with the number of frames.

use crate::error::LogError;
use crate::frame::{Frame, PacketCounts};
use crate::reader::{Header, LogReader};
use crate::types::*;
use crate::version::{VersionEvidence, VersionGuess};
use std::collections::BTreeMap;
use std::path::Path;

/// A move longer than this within one frame counts as a teleport, not driving (100+ m/s at
/// CARLA's usual 0.05–0.1 s steps).
pub const TELEPORT_M: f32 = 10.0;

/// One actor over the whole recording.
#[derive(Debug, Clone, PartialEq)]
pub struct ActorRecord {
    pub id: u32,
    pub kind: ActorKind,
    pub blueprint: String,
    pub attributes: Vec<Attribute>,
    pub spawn_frame: u64,
    pub spawn_elapsed_s: f64,
    /// Frame id and seconds of the deletion; `None` if alive at the end.
    pub destroyed: Option<(u64, f64)>,
    /// Frames in which the actor was alive, and in which it had a position record.
    pub frames_alive: u64,
    pub frames_with_position: u64,
    pub first_location_m: Vec3,
    pub last_location_m: Vec3,
    /// Path length from consecutive positions, leaving out teleports.
    pub distance_m: f64,
    /// Steps longer than [`TELEPORT_M`] in one frame (scenario set-ups move actors to
    /// z = −500 m and back), left out of `distance_m`.
    pub teleports: u32,
    pub max_speed_mps: Option<f32>,
}

impl ActorRecord {
    pub fn role_name(&self) -> Option<&str> {
        self.attributes
            .iter()
            .find(|a| a.id == "role_name")
            .map(|a| a.value.as_str())
    }
    pub fn is_hero(&self) -> bool {
        self.role_name() == Some("hero")
    }
}

/// A collision and when it happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionRecord {
    pub frame_id: u64,
    pub elapsed_s: f64,
    pub collision: Collision,
}

/// Summary of a recorder file.
#[derive(Debug, Clone)]
pub struct LogSummary {
    pub header: Header,
    pub frames: u64,
    pub first_frame_id: Option<u64>,
    pub last_frame_id: Option<u64>,
    /// Simulation seconds of the last frame.
    pub duration_s: f64,
    /// Bytes of the complete frames plus the header.
    pub bytes: u64,
    /// Actors in order of spawn.
    pub actors: Vec<ActorRecord>,
    pub collisions: Vec<CollisionRecord>,
    pub packet_counts: PacketCounts,
    /// Kinematics or bounding boxes were recorded (CARLA's `additional_data`).
    pub additional_data: bool,
    pub skipped_packets: u64,
    version: VersionEvidence,
    alive: BTreeMap<u32, usize>,
}

impl LogSummary {
    pub fn new(header: Header) -> Self {
        LogSummary {
            bytes: header.byte_len,
            header,
            frames: 0,
            first_frame_id: None,
            last_frame_id: None,
            duration_s: 0.0,
            actors: Vec::new(),
            collisions: Vec::new(),
            packet_counts: PacketCounts::default(),
            additional_data: false,
            skipped_packets: 0,
            version: VersionEvidence::default(),
            alive: BTreeMap::new(),
        }
    }

    pub fn observe(&mut self, frame: &Frame) {
        self.frames += 1;
        self.first_frame_id.get_or_insert(frame.id);
        self.last_frame_id = Some(frame.id);
        self.duration_s = frame.elapsed_s;
        self.bytes += frame.byte_len;
        self.packet_counts.add(&frame.packet_counts);
        self.version.observe(frame);
        self.skipped_packets += frame.skipped.len() as u64;
        self.additional_data |= !frame.kinematics.is_empty() || !frame.bounding_boxes.is_empty();

        for add in &frame.actors_added {
            self.alive.insert(add.actor_id, self.actors.len());
            self.actors.push(ActorRecord {
                id: add.actor_id,
                kind: add.kind,
                blueprint: add.blueprint.clone(),
                attributes: add.attributes.clone(),
                spawn_frame: frame.id,
                spawn_elapsed_s: frame.elapsed_s,
                destroyed: None,
                frames_alive: 0,
                frames_with_position: 0,
                first_location_m: add.location_m,
                last_location_m: add.location_m,
                distance_m: 0.0,
                teleports: 0,
                max_speed_mps: None,
            });
        }
        for id in &frame.actors_deleted {
            if let Some(i) = self.alive.remove(id) {
                if let Some(a) = self.actors.get_mut(i) {
                    a.destroyed = Some((frame.id, frame.elapsed_s));
                }
            }
        }
        for &i in self.alive.values() {
            if let Some(a) = self.actors.get_mut(i) {
                a.frames_alive += 1;
            }
        }
        for p in &frame.positions {
            let Some(a) = self
                .alive
                .get(&p.actor_id)
                .and_then(|&i| self.actors.get_mut(i))
            else {
                continue;
            };
            if a.frames_with_position > 0 {
                let d = Vec3 {
                    x: p.location_m.x - a.last_location_m.x,
                    y: p.location_m.y - a.last_location_m.y,
                    z: p.location_m.z - a.last_location_m.z,
                };
                let step = d.norm();
                if step > TELEPORT_M {
                    a.teleports += 1;
                } else {
                    a.distance_m += f64::from(step);
                }
            } else {
                a.first_location_m = p.location_m;
            }
            a.last_location_m = p.location_m;
            a.frames_with_position += 1;
        }
        for k in &frame.kinematics {
            let Some(a) = self
                .alive
                .get(&k.actor_id)
                .and_then(|&i| self.actors.get_mut(i))
            else {
                continue;
            };
            let s = k.velocity_mps.norm();
            if s.is_finite() {
                a.max_speed_mps = Some(a.max_speed_mps.map_or(s, |m| m.max(s)));
            }
        }
        self.collisions
            .extend(frame.collisions.iter().map(|c| CollisionRecord {
                frame_id: frame.id,
                elapsed_s: frame.elapsed_s,
                collision: *c,
            }));
    }

    /// Which releases the file looks like.
    pub fn version(&self) -> VersionGuess {
        self.version.guess()
    }

    /// The first actor with `role_name = hero`.
    pub fn hero(&self) -> Option<&ActorRecord> {
        self.actors.iter().find(|a| a.is_hero())
    }

    /// The latest actor spawned with this id.
    pub fn actor(&self, id: u32) -> Option<&ActorRecord> {
        self.actors.iter().rev().find(|a| a.id == id)
    }

    /// Reads a whole file. With `allow_truncated`, damage ends the read instead of failing
    /// it: the summary covers the complete frames before it and the error comes back beside.
    pub fn read_file(
        path: impl AsRef<Path>,
        allow_truncated: bool,
        mut on_frame: impl FnMut(&Frame),
    ) -> Result<(LogSummary, Option<LogError>), LogError> {
        let mut reader = LogReader::open(path)?;
        let mut summary = LogSummary::new(reader.header().clone());
        let mut frame = Frame::default();
        loop {
            match reader.read_frame(&mut frame) {
                Ok(true) => {
                    summary.observe(&frame);
                    on_frame(&frame);
                }
                Ok(false) => return Ok((summary, None)),
                Err(e) if allow_truncated => return Ok((summary, Some(e))),
                Err(e) => return Err(e),
            }
        }
    }
}

/// `YYYY-MM-DD HH:MM:SS` (UTC) of seconds since 1970.
pub fn format_utc(unix_s: i64) -> String {
    let days = unix_s.div_euclid(86_400);
    let secs = unix_s.rem_euclid(86_400);
    // Civil date from day count (proleptic Gregorian), after Howard Hinnant's published method.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}
