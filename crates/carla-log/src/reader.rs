//! The streaming reader: header, then one frame at a time from any `BufRead`, with one reused
//! payload buffer, so memory does not grow with the file.

use crate::decode::decode;
use crate::error::{LogError, Place, Problem};
use crate::frame::Frame;
use crate::packet::{packet_label, PacketId};
use crate::types::SkippedPacket;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

/// The magic string every recorder file carries after the version.
pub const MAGIC: &str = "CARLA_RECORDER";

/// The info header at the start of a recorder file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Format version field (1 in every CARLA release from 0.9.4 to 0.9.15: it does not tell
    /// releases apart; see [`crate::version`] for that).
    pub format_version: u16,
    /// Recording start, seconds since 1970-01-01 UTC.
    pub date_unix_s: i64,
    /// Map name as recorded, e.g. `Town01`.
    pub map: String,
    /// Size of the header in bytes (where the first frame starts).
    pub byte_len: u64,
}

/// Reads a recorder file frame by frame.
pub struct LogReader<R> {
    src: R,
    pos: u64,
    file_len: Option<u64>,
    header: Header,
    frames_read: u64,
    buf: Vec<u8>,
    stopped: bool,
}

impl LogReader<BufReader<File>> {
    /// Opens a file; its length bounds every size field read from it.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let file = File::open(path.as_ref()).map_err(|error| LogError::Open { error })?;
        let len = file
            .metadata()
            .map_err(|error| LogError::Open { error })?
            .len();
        LogReader::with_len(BufReader::with_capacity(1 << 16, file), Some(len))
    }
}

impl<R: BufRead> LogReader<R> {
    /// Reads the header from a stream of unknown length.
    pub fn new(src: R) -> Result<Self, LogError> {
        LogReader::with_len(src, None)
    }

    /// Reads the header; `len` (total bytes of the stream, if known) lets size fields be
    /// checked against what is left before anything is read.
    pub fn with_len(src: R, len: Option<u64>) -> Result<Self, LogError> {
        let mut r = LogReader {
            src,
            pos: 0,
            file_len: len,
            header: Header {
                format_version: 0,
                date_unix_s: 0,
                map: String::new(),
                byte_len: 0,
            },
            frames_read: 0,
            buf: Vec::new(),
            stopped: false,
        };
        r.read_header()?;
        Ok(r)
    }

    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Bytes consumed so far.
    pub fn position(&self) -> u64 {
        self.pos
    }

    /// Complete frames read so far.
    pub fn frames_read(&self) -> u64 {
        self.frames_read
    }

    /// Total length of the stream, when known.
    pub fn file_len(&self) -> Option<u64> {
        self.file_len
    }

    /// Reads the next frame into `frame` (cleared first, allocations kept). `Ok(false)` at the
    /// clean end of the file. After an error the reader stops: later calls return `Ok(false)`,
    /// and every frame returned before the error is complete and valid.
    pub fn read_frame(&mut self, frame: &mut Frame) -> Result<bool, LogError> {
        if self.stopped {
            return Ok(false);
        }
        let result = self.read_frame_inner(frame);
        if !matches!(result, Ok(true)) {
            self.stopped = true;
        }
        result
    }

    /// An iterator of owned frames; it ends after the first error.
    pub fn frames(self) -> Frames<R> {
        Frames { reader: self }
    }

    fn read_frame_inner(&mut self, frame: &mut Frame) -> Result<bool, LogError> {
        frame.clear();
        let index = self.frames_read;
        let start = self.pos;
        frame.index = index;
        frame.offset = start;
        let mut place = Place::Frame { index, id: None };

        let Some((id, size)) = self.packet_header(place, false)? else {
            return Ok(false);
        };
        if id != PacketId::FrameStart as u8 {
            return Err(self.format(start, place, Problem::ExpectedFrameStart { id }));
        }
        self.payload(size, id, start, place)?;
        let mut c = crate::bytes::Cursor::new(&self.buf);
        let (Some(frame_id), Some(delta), Some(elapsed), 0) =
            (c.u64(), c.f64(), c.f64(), c.remaining())
        else {
            return Err(self.format(
                start,
                place,
                Problem::BadPayload {
                    packet: packet_label(id),
                    detail: format!("expected 24 bytes, packet has {size}"),
                },
            ));
        };
        frame.id = frame_id;
        frame.delta_s = delta;
        frame.elapsed_s = elapsed;
        frame.packet_counts.bump(id);
        place = Place::Frame {
            index,
            id: Some(frame_id),
        };

        loop {
            let offset = self.pos;
            let Some((id, size)) = self.packet_header(place, true)? else {
                return Err(self.truncated(offset, place, "a frame (no frame-end packet)", 5, 0));
            };
            if id == PacketId::FrameStart as u8 {
                return Err(self.format(offset, place, Problem::NestedFrameStart));
            }
            let known = PacketId::from_u8(id);
            // Fast path: decode straight from the read buffer when the whole payload is there.
            let size_us = size as usize;
            let fast = match (known, self.src.fill_buf()) {
                (Some(k), Ok(avail)) => avail.get(..size_us).map(|p| decode(k, p, frame)),
                _ => None,
            };
            let result = match fast {
                Some(r) => {
                    self.src.consume(size_us);
                    self.pos += u64::from(size);
                    r
                }
                None => {
                    self.payload(size, id, offset, place)?;
                    match known {
                        Some(k) => decode(k, &self.buf, frame),
                        None => Ok(false),
                    }
                }
            };
            frame.packet_counts.bump(id);
            let decoded = result.map_err(|bad| {
                self.format(
                    offset + 5 + bad.at as u64,
                    place,
                    Problem::BadPayload {
                        packet: packet_label(id),
                        detail: bad.detail,
                    },
                )
            })?;
            if !decoded {
                frame.skipped.push(SkippedPacket { id, offset, size });
            }
            if id == PacketId::FrameEnd as u8 {
                break;
            }
        }
        frame.byte_len = self.pos - start;
        self.frames_read += 1;
        Ok(true)
    }

    fn format(&self, offset: u64, place: Place, problem: Problem) -> LogError {
        LogError::Format {
            offset,
            place,
            problem,
        }
    }

    /// Reads up to `out.len()` bytes; returns how many arrived before the end.
    fn read_full(&mut self, out: &mut [u8]) -> Result<usize, LogError> {
        let mut got = 0;
        while got < out.len() {
            let Some(rest) = out.get_mut(got..) else {
                break;
            };
            match self.src.read(rest) {
                Ok(0) => break,
                Ok(n) => got += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(error) => {
                    return Err(LogError::Io {
                        offset: self.pos + got as u64,
                        error,
                    })
                }
            }
        }
        self.pos += got as u64;
        Ok(got)
    }

    fn exact<const N: usize>(&mut self, what: &str, place: Place) -> Result<[u8; N], LogError> {
        let start = self.pos;
        let mut b = [0u8; N];
        let got = self.read_full(&mut b)?;
        if got < N {
            return Err(self.truncated(start, place, what, N as u64, got as u64));
        }
        Ok(b)
    }

    fn truncated(
        &self,
        offset: u64,
        place: Place,
        what: &str,
        needed: u64,
        available: u64,
    ) -> LogError {
        self.format(
            offset,
            place,
            Problem::Truncated {
                what: what.to_owned(),
                needed,
                available,
            },
        )
    }

    /// Packet id and size. `None` only for a clean end of file outside a frame.
    fn packet_header(&mut self, place: Place, inside: bool) -> Result<Option<(u8, u32)>, LogError> {
        let start = self.pos;
        let mut b = [0u8; 5];
        let got = self.read_full(&mut b)?;
        if got == 0 && !inside {
            return Ok(None);
        }
        if got < 5 {
            let what = if got == 0 {
                "a frame (no frame-end packet)"
            } else {
                "a packet header"
            };
            return Err(self.truncated(start, place, what, 5, got as u64));
        }
        let [id, s0, s1, s2, s3] = b;
        Ok(Some((id, u32::from_le_bytes([s0, s1, s2, s3]))))
    }

    /// Reads `size` payload bytes into the reused buffer. The size is checked against the bytes
    /// left (when the length is known) before any allocation; with an unknown length the buffer
    /// only grows as bytes actually arrive.
    fn payload(
        &mut self,
        size: u32,
        id: u8,
        packet_offset: u64,
        place: Place,
    ) -> Result<(), LogError> {
        let size64 = u64::from(size);
        // Built only on error: this runs for every packet.
        let what = || format!("a {} packet", packet_label(id));
        if let Some(len) = self.file_len {
            let left = len.saturating_sub(self.pos);
            if size64 > left {
                return Err(self.truncated(packet_offset, place, &what(), size64, left));
            }
            let mut buf = std::mem::take(&mut self.buf);
            buf.resize(size as usize, 0);
            let got = self.read_full(&mut buf);
            self.buf = buf;
            let got = got?;
            if got < size as usize {
                return Err(self.truncated(packet_offset, place, &what(), size64, got as u64));
            }
        } else {
            self.buf.clear();
            let read = (&mut self.src).take(size64).read_to_end(&mut self.buf);
            let got = self.buf.len() as u64;
            self.pos += got;
            if let Err(error) = read {
                return Err(LogError::Io {
                    offset: self.pos,
                    error,
                });
            }
            if got < size64 {
                return Err(self.truncated(packet_offset, place, &what(), size64, got));
            }
        }
        Ok(())
    }

    fn header_string(&mut self, what: &str) -> Result<String, LogError> {
        let start = self.pos;
        let len = u16::from_le_bytes(self.exact::<2>(what, Place::Header)?);
        let mut raw = vec![0u8; len as usize];
        let got = self.read_full(&mut raw)?;
        if got < raw.len() {
            return Err(self.truncated(start, Place::Header, what, len as u64 + 2, got as u64 + 2));
        }
        String::from_utf8(raw).map_err(|_| {
            self.format(
                start,
                Place::Header,
                Problem::InvalidUtf8 {
                    what: what.to_owned(),
                },
            )
        })
    }

    fn read_header(&mut self) -> Result<(), LogError> {
        let version = u16::from_le_bytes(self.exact::<2>("the format version", Place::Header)?);
        let magic_at = self.pos;
        // Check the magic's length before reading it, so another kind of file fails fast.
        let magic_len = u16::from_le_bytes(self.exact::<2>("the magic string", Place::Header)?);
        if magic_len as usize != MAGIC.len() {
            return Err(self.format(
                magic_at,
                Place::Header,
                Problem::BadMagic {
                    found: format!(
                        "a {magic_len}-byte string where the 14-byte \"{MAGIC}\" belongs"
                    ),
                },
            ));
        }
        let raw = self.exact::<14>("the magic string", Place::Header)?;
        if raw != *MAGIC.as_bytes() {
            let found = format!("magic string {:?}", String::from_utf8_lossy(&raw));
            return Err(self.format(magic_at, Place::Header, Problem::BadMagic { found }));
        }
        let date = i64::from_le_bytes(self.exact::<8>("the date", Place::Header)?);
        let map = self.header_string("the map name")?;
        self.header = Header {
            format_version: version,
            date_unix_s: date,
            map,
            byte_len: self.pos,
        };
        Ok(())
    }
}

/// Iterator of owned frames (see [`LogReader::frames`]).
pub struct Frames<R> {
    reader: LogReader<R>,
}

impl<R: BufRead> Frames<R> {
    pub fn reader(&self) -> &LogReader<R> {
        &self.reader
    }
}

impl<R: BufRead> Iterator for Frames<R> {
    type Item = Result<Frame, LogError>;
    fn next(&mut self) -> Option<Self::Item> {
        let mut frame = Frame::default();
        match self.reader.read_frame(&mut frame) {
            Ok(true) => Some(Ok(frame)),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    }
}
