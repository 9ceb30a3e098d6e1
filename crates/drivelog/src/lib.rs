//! priboot's driving-log format: one file per driven route, 20 frames a second, each frame
//! the [`WorldSnapshot`](priboot_snapshot::WorldSnapshot) the BEV needs plus the ego's control,
//! measurements and recorded events.
//!
//! A log is a JSON header (town, route id, source, fps, agent, the dense route once with
//! road options) followed by independently zstd-compressed, CRC32-checked blocks of
//! MessagePack frame records, and an end marker. Blocks are read one at a time (streaming);
//! damage is confined to a block, and the frames before it stay readable. The layout is in
//! [`format`] and `docs/drivelog.md`, which also shows how to write a log from CARLA's Python
//! API with `msgpack` and `zstandard`.
//!
//! ```no_run
//! use priboot_drivelog::{DriveLogReader, DriveLogWriter, LogHeader};
//! # fn demo(frames: Vec<priboot_drivelog::DriveFrame>) -> Result<(), priboot_drivelog::DriveLogError> {
//! let mut w = DriveLogWriter::create("route_0.pdl", &LogHeader::new("Town01", "priboot-sim"))?;
//! for f in &frames {
//!     w.write(f)?;
//! }
//! w.finish()?;
//! let mut r = DriveLogReader::open("route_0.pdl")?;
//! while let Some(frame) = r.next_frame()? {
//!     println!("{} {:.2}", frame.snapshot.frame, frame.measurements.speed_mps);
//! }
//! # Ok(()) }
//! ```

pub mod error;
pub mod format;
pub mod import;
pub mod lane_check;
pub mod reader;
pub mod schema;
pub mod synth;
pub mod writer;

pub use error::{DriveLogError, Place, Problem};
pub use reader::{BlockInfo, DriveLogReader};
pub use schema::{
    Control, DriveFrame, Event, LogHeader, Measurements, RoadOption, RoutePoint, FORMAT_VERSION,
};
pub use writer::DriveLogWriter;
