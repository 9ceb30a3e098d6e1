//! The streaming reader: the header on open, then one block at a time, so memory depends on
//! the block size, not the log length. Damage stops reading at the damaged block or frame
//! with an error naming the file, byte offset and frame; every frame returned before it is
//! complete and valid.

use crate::error::{DriveLogError, Place, Problem};
use crate::format::*;
use crate::schema::{DriveFrame, FrameRecord, LogHeader, FORMAT_VERSION};
use priboot_snapshot::WorldSnapshot;
use serde::Deserialize;
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

/// Reads a driving log frame by frame.
pub struct DriveLogReader<R: Read> {
    src: R,
    name: String,
    pos: u64,
    len: Option<u64>,
    header: LogHeader,
    version: u16,
    blocks: u64,
    /// Frames handed out so far.
    frames: u64,
    /// Frames decoded from the current block, not yet handed out.
    queue: VecDeque<FrameRecord>,
    /// An error found while decoding the current block, reported once its good frames are out.
    pending: Option<DriveLogError>,
    done: bool,
    comp: Vec<u8>,
}

/// Where one block sits in a log file: for random access (a data loader sampling frames)
/// without decompressing the blocks before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockInfo {
    /// Position of the block in the log, from 0.
    pub index: u64,
    /// Byte offset of the block tag.
    pub offset: u64,
    /// Index of its first frame in the log.
    pub first_frame: u64,
    pub frames: u32,
}

impl DriveLogReader<BufReader<File>> {
    /// The block table of a log, from the block headers alone (payloads are skipped, not
    /// read or checked), and the frame count. Fails like the reader on a damaged structure.
    pub fn block_index(path: impl AsRef<Path>) -> Result<(Vec<BlockInfo>, u64), DriveLogError> {
        let mut r = DriveLogReader::open(path)?;
        let mut blocks = Vec::new();
        let mut frames = 0u64;
        loop {
            let at = r.pos;
            let place = Place::Block {
                block: blocks.len() as u64,
                first_frame: frames,
            };
            let mut tag = [0u8; 4];
            if r.len == Some(at) {
                return Err(r.fail(at, place, Problem::MissingEnd { frames }));
            }
            r.fill(&mut tag, "a block tag", place)?;
            if &tag == END_TAG {
                return Ok((blocks, frames));
            }
            if &tag != BLOCK_TAG {
                return Err(r.fail(at, place, Problem::BadTag { tag }));
            }
            let mut head = [0u8; BLOCK_HEAD_LEN];
            r.fill(&mut head, "a block header", place)?;
            let count = u32::from_le_bytes(head[0..4].try_into().expect("4 bytes"));
            let comp_len = u32::from_le_bytes(head[8..12].try_into().expect("4 bytes")) as u64;
            r.check_size("a block payload", comp_len, place)?;
            r.src
                .seek_relative(comp_len as i64)
                .map_err(|e| r.fail(at, place, Problem::Io(e)))?;
            r.pos += comp_len;
            blocks.push(BlockInfo {
                index: blocks.len() as u64,
                offset: at,
                first_frame: frames,
                frames: count,
            });
            frames += count as u64;
        }
    }

    /// Opens a log positioned at `block` (from [`Self::block_index`]): the next frame is
    /// frame #`block.first_frame`, and reading goes on to the end from there.
    pub fn open_at(path: impl AsRef<Path>, block: &BlockInfo) -> Result<Self, DriveLogError> {
        let mut r = DriveLogReader::open(path)?;
        r.src
            .seek(SeekFrom::Start(block.offset))
            .map_err(|e| r.fail(block.offset, Place::Header, Problem::Io(e)))?;
        r.pos = block.offset;
        r.frames = block.first_frame;
        r.blocks = block.index;
        Ok(r)
    }

    /// Opens a log and reads its header.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, DriveLogError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let open_err = |error| DriveLogError::Open {
            file: name.clone(),
            error,
        };
        let f = File::open(path).map_err(open_err)?;
        let len = f.metadata().map_err(open_err)?.len();
        DriveLogReader::new(BufReader::with_capacity(1 << 16, f), name, Some(len))
    }
}

impl<R: Read> DriveLogReader<R> {
    /// Reads the header from `src`; `name` labels errors; `len` (the stream's total bytes,
    /// when known) bounds every size field before anything is allocated.
    pub fn new(src: R, name: impl Into<String>, len: Option<u64>) -> Result<Self, DriveLogError> {
        let mut r = DriveLogReader {
            src,
            name: name.into(),
            pos: 0,
            len,
            header: LogHeader::new("", ""),
            version: 0,
            blocks: 0,
            frames: 0,
            queue: VecDeque::new(),
            pending: None,
            done: false,
            comp: Vec::new(),
        };
        r.read_header()?;
        Ok(r)
    }

    pub fn header(&self) -> &LogHeader {
        &self.header
    }

    /// The file's format version.
    pub fn version(&self) -> u16 {
        self.version
    }

    /// Frames returned so far.
    pub fn frames_read(&self) -> u64 {
        self.frames
    }

    /// Bytes consumed so far.
    pub fn position(&self) -> u64 {
        self.pos
    }

    /// The next frame, `Ok(None)` after the end marker. After an error the reader stops
    /// (later calls give `Ok(None)`).
    pub fn next_frame(&mut self) -> Result<Option<DriveFrame>, DriveLogError> {
        loop {
            if let Some(rec) = self.queue.pop_front() {
                self.frames += 1;
                return Ok(Some(self.rebuild(rec)));
            }
            if let Some(e) = self.pending.take() {
                self.done = true;
                return Err(e);
            }
            if self.done {
                return Ok(None);
            }
            if let Err(e) = self.read_block() {
                self.done = true;
                return Err(e);
            }
        }
    }

    /// Reads every remaining frame; stops at the first error.
    pub fn read_all(&mut self) -> Result<Vec<DriveFrame>, DriveLogError> {
        let mut v = Vec::new();
        while let Some(f) = self.next_frame()? {
            v.push(f);
        }
        Ok(v)
    }

    fn rebuild(&self, rec: FrameRecord) -> DriveFrame {
        let route = match rec.route_points {
            Some(points) => points,
            None => {
                // Checked against the header route when the block was decoded.
                let a = rec.route_start as usize;
                let b = a + rec.route_len as usize;
                self.header.route[a..b]
                    .iter()
                    .map(|p| p.location())
                    .collect()
            }
        };
        DriveFrame {
            snapshot: WorldSnapshot {
                frame: rec.frame,
                time_s: rec.time_s,
                ego: rec.ego,
                actors: rec.actors,
                traffic_lights: rec.traffic_lights,
                stop_zone: rec.stop_zone,
                route,
            },
            control: rec.control,
            measurements: rec.measurements,
            events: rec.events,
        }
    }

    fn fail(&self, offset: u64, place: Place, problem: Problem) -> DriveLogError {
        DriveLogError::Format {
            file: self.name.clone(),
            offset,
            place,
            problem,
        }
    }

    /// Fills `buf` completely, or fails with a truncation error naming `what`.
    fn fill(
        &mut self,
        buf: &mut [u8],
        what: &'static str,
        place: Place,
    ) -> Result<(), DriveLogError> {
        let start = self.pos;
        let mut got = 0;
        while got < buf.len() {
            match self.src.read(&mut buf[got..]) {
                Ok(0) => {
                    return Err(self.fail(
                        start,
                        place,
                        Problem::Truncated {
                            what,
                            needed: buf.len() as u64,
                            available: got as u64,
                        },
                    ))
                }
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.fail(start + got as u64, place, Problem::Io(e))),
            }
        }
        self.pos += got as u64;
        Ok(())
    }

    /// Checks a size field against the limit and the bytes left in the file.
    fn check_size(
        &self,
        what: &'static str,
        value: u64,
        place: Place,
    ) -> Result<(), DriveLogError> {
        if value > MAX_SECTION_BYTES {
            return Err(self.fail(
                self.pos,
                place,
                Problem::TooLarge {
                    what,
                    value,
                    limit: MAX_SECTION_BYTES,
                },
            ));
        }
        if let Some(len) = self.len {
            let left = len.saturating_sub(self.pos);
            if value > left {
                return Err(self.fail(
                    self.pos,
                    place,
                    Problem::Truncated {
                        what,
                        needed: value,
                        available: left,
                    },
                ));
            }
        }
        Ok(())
    }

    fn read_header(&mut self) -> Result<(), DriveLogError> {
        let place = Place::Header;
        let mut head = [0u8; 16];
        self.fill(&mut head, "the header", place)?;
        if &head[..8] != MAGIC {
            let found = String::from_utf8_lossy(&head[..8]).into_owned();
            return Err(self.fail(0, place, Problem::BadMagic { found }));
        }
        let version = u16::from_le_bytes([head[8], head[9]]);
        if version != FORMAT_VERSION {
            return Err(self.fail(
                8,
                place,
                Problem::UnsupportedVersion {
                    found: version,
                    known: FORMAT_VERSION,
                },
            ));
        }
        self.version = version;
        let flags = u16::from_le_bytes([head[10], head[11]]);
        if flags != 0 {
            // Reserved in version 1: a reader that does not know a flag must not guess.
            return Err(self.fail(
                10,
                place,
                Problem::Invalid(format!("header flags {flags:#06x} (version 1 has none)")),
            ));
        }
        let json_len = u32::from_le_bytes([head[12], head[13], head[14], head[15]]) as u64;
        self.check_size("the header JSON", json_len + 4, place)?;
        let mut json = vec![0u8; json_len as usize];
        self.fill(&mut json, "the header JSON", place)?;
        let mut crc = [0u8; 4];
        self.fill(&mut crc, "the header checksum", place)?;
        let stored = u32::from_le_bytes(crc);
        let computed = crc32fast::hash(&json);
        if stored != computed {
            return Err(self.fail(16, place, Problem::Checksum { stored, computed }));
        }
        self.header = serde_json::from_slice(&json)
            .map_err(|e| self.fail(16, place, Problem::HeaderJson(e.to_string())))?;
        Ok(())
    }

    /// Reads the next block (or the end marker) into the queue.
    fn read_block(&mut self) -> Result<(), DriveLogError> {
        let at = self.pos;
        let block = self.blocks;
        let first = self.frames;
        let place = Place::Block {
            block,
            first_frame: first,
        };
        let mut tag = [0u8; 4];
        let mut probe = [0u8; 1];
        // A clean end of file here (no byte at all) means the end marker is missing.
        match self.src.read(&mut probe) {
            Ok(0) => return Err(self.fail(at, place, Problem::MissingEnd { frames: first })),
            Ok(_) => {}
            Err(e) => return Err(self.fail(at, place, Problem::Io(e))),
        }
        self.pos += 1;
        tag[0] = probe[0];
        self.fill(&mut tag[1..], "a block tag", place)?;
        if &tag == END_TAG {
            let mut end = [0u8; 12];
            self.fill(&mut end, "the end marker", Place::End)?;
            let total = u64::from_le_bytes(end[..8].try_into().expect("8 bytes"));
            let stored = u32::from_le_bytes(end[8..].try_into().expect("4 bytes"));
            let computed = crc32fast::hash(&end[..8]);
            if stored != computed {
                return Err(self.fail(at, Place::End, Problem::Checksum { stored, computed }));
            }
            if total != self.frames {
                return Err(self.fail(
                    at,
                    Place::End,
                    Problem::Invalid(format!(
                        "end marker counts {total} frames, the blocks held {}",
                        self.frames
                    )),
                ));
            }
            self.done = true;
            return Ok(());
        }
        if &tag != BLOCK_TAG {
            return Err(self.fail(at, place, Problem::BadTag { tag }));
        }
        let mut head = [0u8; BLOCK_HEAD_LEN];
        self.fill(&mut head, "a block header", place)?;
        let word =
            |i: usize| u32::from_le_bytes(head[i..i + 4].try_into().expect("4 bytes")) as u64;
        let (count, raw_len, comp_len, stored) = (word(0), word(4), word(8), word(12) as u32);
        if count == 0 || count > MAX_BLOCK_FRAMES {
            return Err(self.fail(
                at,
                place,
                Problem::Invalid(format!("block of {count} frames")),
            ));
        }
        if raw_len > MAX_SECTION_BYTES {
            return Err(self.fail(
                at,
                place,
                Problem::TooLarge {
                    what: "block raw size",
                    value: raw_len,
                    limit: MAX_SECTION_BYTES,
                },
            ));
        }
        self.check_size("a block payload", comp_len, place)?;
        let mut comp = std::mem::take(&mut self.comp);
        comp.resize(comp_len as usize, 0);
        let filled = self.fill(&mut comp, "a block payload", place);
        self.comp = comp;
        filled?;
        let computed = crc32fast::hash(&self.comp);
        if stored != computed {
            return Err(self.fail(at, place, Problem::Checksum { stored, computed }));
        }
        let raw = zstd::bulk::decompress(&self.comp, raw_len as usize)
            .map_err(|e| self.fail(at, place, Problem::Decompress(e.to_string())))?;
        if raw.len() as u64 != raw_len {
            return Err(self.fail(
                at,
                place,
                Problem::Decompress(format!("{} bytes, the header says {raw_len}", raw.len())),
            ));
        }
        self.blocks += 1;
        // Decoding from the slice (not through `Read`) borrows while parsing: about 30 %
        // faster on 100-actor frames.
        let mut de = rmp_serde::Deserializer::from_read_ref(&raw[..]);
        for k in 0..count {
            let frame_place = Place::Frame {
                block,
                frame: first + k,
            };
            let decoded = FrameRecord::deserialize(&mut de);
            match decoded {
                Ok(rec) => {
                    if let Err(p) = self.check_record(&rec) {
                        self.pending = Some(self.fail(at, frame_place, p));
                        return Ok(());
                    }
                    self.queue.push_back(rec);
                }
                Err(e) => {
                    self.pending = Some(self.fail(at, frame_place, Problem::Record(e.to_string())));
                    return Ok(());
                }
            }
        }
        // The records must fill the block exactly: one more value must hit the end.
        let trailing = match serde::de::IgnoredAny::deserialize(&mut de) {
            Err(rmp_serde::decode::Error::InvalidMarkerRead(e)) => {
                e.kind() != std::io::ErrorKind::UnexpectedEof
            }
            _ => true,
        };
        if trailing {
            self.pending = Some(self.fail(
                at,
                place,
                Problem::Invalid(format!("bytes after the last of its {count} frame records")),
            ));
        }
        Ok(())
    }

    fn check_record(&self, rec: &FrameRecord) -> Result<(), Problem> {
        if rec.route_points.is_none() {
            let end = rec.route_start as u64 + rec.route_len as u64;
            if end > self.header.route.len() as u64 {
                return Err(Problem::Invalid(format!(
                    "route slice {}..{end} outside the header route of {} points",
                    rec.route_start,
                    self.header.route.len()
                )));
            }
        }
        Ok(())
    }
}

/// Iterates the frames of a reader; ends after the first error.
impl<R: Read> Iterator for DriveLogReader<R> {
    type Item = Result<DriveFrame, DriveLogError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_frame().transpose()
    }
}
