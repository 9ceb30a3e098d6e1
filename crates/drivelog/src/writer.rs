//! The streaming writer: header first, then frames collected into blocks of
//! [`DEFAULT_BLOCK_FRAMES`], each compressed and checksummed on its own, then the end marker.

use crate::error::DriveLogError;
use crate::format::*;
use crate::schema::{route_slice, DriveFrame, FrameRecordRef, LogHeader, FORMAT_VERSION};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Writes a driving log. Call [`DriveLogWriter::finish`] at the end: a log without its end
/// marker reads as truncated.
pub struct DriveLogWriter<W: Write> {
    out: W,
    name: String,
    route: Vec<crate::schema::RoutePoint>,
    block_frames: usize,
    level: i32,
    raw: Vec<u8>,
    in_block: usize,
    frames: u64,
    bytes: u64,
    /// Where the previous frame's route started in the header route (the next one is
    /// usually at or just after it).
    route_hint: u32,
}

impl DriveLogWriter<BufWriter<File>> {
    /// Creates (or truncates) `path` and writes the header.
    pub fn create(path: impl AsRef<Path>, header: &LogHeader) -> Result<Self, DriveLogError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let f = File::create(path).map_err(|error| DriveLogError::Open {
            file: name.clone(),
            error,
        })?;
        DriveLogWriter::new(BufWriter::new(f), header, name)
    }
}

impl<W: Write> DriveLogWriter<W> {
    /// Writes the header to `out`; `name` labels errors (a file name).
    pub fn new(out: W, header: &LogHeader, name: impl Into<String>) -> Result<Self, DriveLogError> {
        let mut w = DriveLogWriter {
            out,
            name: name.into(),
            route: header.route.clone(),
            block_frames: DEFAULT_BLOCK_FRAMES,
            level: DEFAULT_ZSTD_LEVEL,
            raw: Vec::new(),
            in_block: 0,
            frames: 0,
            bytes: 0,
            route_hint: 0,
        };
        let json = serde_json::to_vec(header).map_err(|e| w.err(e.to_string()))?;
        let mut head = Vec::with_capacity(json.len() + 20);
        head.extend_from_slice(MAGIC);
        head.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        head.extend_from_slice(&0u16.to_le_bytes());
        head.extend_from_slice(&(json.len() as u32).to_le_bytes());
        head.extend_from_slice(&json);
        head.extend_from_slice(&crc32fast::hash(&json).to_le_bytes());
        w.put(&head)?;
        Ok(w)
    }

    /// Frames per block (at least 1). Smaller blocks localise damage better and stream with
    /// less delay; larger ones compress a little better.
    pub fn with_block_frames(mut self, n: usize) -> Self {
        self.block_frames = n.max(1);
        self
    }

    /// zstd compression level (1..=22).
    pub fn with_level(mut self, level: i32) -> Self {
        self.level = level;
        self
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Bytes written to the output so far (complete blocks only).
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Appends one frame. Its snapshot's `route` is stored as a reference into the header
    /// route when it is a slice of it, inline otherwise, so reading gives it back exactly.
    pub fn write(&mut self, frame: &DriveFrame) -> Result<(), DriveLogError> {
        let s = &frame.snapshot;
        let slice = self.find_route(&s.route);
        let (route_start, route_len, route_points) = match slice {
            Some((a, n)) => (a, n, None),
            None => (0, 0, Some(&s.route[..])),
        };
        let rec = FrameRecordRef {
            frame: s.frame,
            time_s: s.time_s,
            ego: &s.ego,
            actors: &s.actors,
            traffic_lights: &s.traffic_lights,
            stop_zone: &s.stop_zone,
            route_start,
            route_len,
            route_points,
            control: &frame.control,
            measurements: &frame.measurements,
            events: &frame.events,
        };
        rmp_serde::encode::write_named(&mut self.raw, &rec).map_err(|e| self.err(e.to_string()))?;
        self.in_block += 1;
        self.frames += 1;
        if self.in_block >= self.block_frames {
            self.flush_block()?;
        }
        Ok(())
    }

    /// Writes the last block and the end marker, flushes, and returns the output.
    pub fn finish(mut self) -> Result<W, DriveLogError> {
        self.flush_block()?;
        let total = self.frames.to_le_bytes();
        let mut end = Vec::with_capacity(16);
        end.extend_from_slice(END_TAG);
        end.extend_from_slice(&total);
        end.extend_from_slice(&crc32fast::hash(&total).to_le_bytes());
        self.put(&end)?;
        self.out.flush().map_err(|e| self.err(e.to_string()))?;
        Ok(self.out)
    }

    fn find_route(&mut self, route: &[priboot_snapshot::Vec3]) -> Option<(u32, u32)> {
        let hint = (self.route_hint as usize).min(self.route.len());
        let found = route_slice(&self.route[hint..], route)
            .map(|(a, n)| (a + hint as u32, n))
            .filter(|_| !route.is_empty())
            .or_else(|| route_slice(&self.route, route));
        if let Some((a, n)) = found {
            if n > 0 {
                self.route_hint = a;
            }
        }
        found
    }

    fn flush_block(&mut self) -> Result<(), DriveLogError> {
        if self.in_block == 0 {
            return Ok(());
        }
        let comp =
            zstd::bulk::compress(&self.raw, self.level).map_err(|e| self.err(e.to_string()))?;
        let mut head = Vec::with_capacity(4 + BLOCK_HEAD_LEN);
        head.extend_from_slice(BLOCK_TAG);
        head.extend_from_slice(&(self.in_block as u32).to_le_bytes());
        head.extend_from_slice(&(self.raw.len() as u32).to_le_bytes());
        head.extend_from_slice(&(comp.len() as u32).to_le_bytes());
        head.extend_from_slice(&crc32fast::hash(&comp).to_le_bytes());
        self.put(&head)?;
        self.put(&comp)?;
        self.raw.clear();
        self.in_block = 0;
        Ok(())
    }

    fn put(&mut self, bytes: &[u8]) -> Result<(), DriveLogError> {
        self.out
            .write_all(bytes)
            .map_err(|e| self.err(e.to_string()))?;
        self.bytes += bytes.len() as u64;
        Ok(())
    }

    fn err(&self, detail: String) -> DriveLogError {
        DriveLogError::Write {
            file: self.name.clone(),
            frame: self.frames,
            detail,
        }
    }
}
