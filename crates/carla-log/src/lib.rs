//! Streaming reader for CARLA recorder files (`.log`, from `client.start_recorder`), for the
//! packet sets of CARLA 0.9.10 through 0.9.15.
//!
//! A file is a header (format version, `"CARLA_RECORDER"`, date, map name) followed by frames;
//! a frame is a run of packets `(u8 id, u32 size, payload)` from frame start to frame end.
//! [`LogReader`] reads one [`Frame`] at a time from any `BufRead` into typed records in CARLA's
//! world frame, metres and degrees; unknown packet ids are skipped by size. Memory depends on
//! the largest frame, not the file length. [`WorldState`] accumulates the actors alive for an
//! importer; [`LogSummary`] gives a `show_recorder_file_info`-like summary.
//!
//! Damaged input is an error naming the byte offset and frame; the frames read before it stay
//! valid. Size fields are checked against the bytes left before anything is allocated.
//!
//! ```no_run
//! use priboot_carla_log::{Frame, LogReader, WorldState};
//! let mut reader = LogReader::open("recording.log")?;
//! let mut world = WorldState::new();
//! let mut frame = Frame::default();
//! while reader.read_frame(&mut frame)? {
//!     world.apply(&frame);
//!     if let Some(hero) = world.hero() {
//!         println!("{:.2}s hero at {:?}", frame.elapsed_s, hero.location_m);
//!     }
//! }
//! # Ok::<(), priboot_carla_log::LogError>(())
//! ```

mod bytes;
mod decode;
pub mod error;
pub mod frame;
pub mod packet;
pub mod reader;
pub mod summary;
pub mod types;
pub mod version;
pub mod world;

pub use error::{LogError, Place, Problem};
pub use frame::{Frame, PacketCounts};
pub use packet::{packet_label, PacketId};
pub use reader::{Frames, Header, LogReader, MAGIC};
pub use summary::{format_utc, ActorRecord, CollisionRecord, LogSummary};
pub use types::*;
pub use version::{VersionEvidence, VersionGuess};
pub use world::{ActorState, WorldState};
