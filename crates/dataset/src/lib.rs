//! Training samples for PRIBOOT, computed on the fly from driving logs (`.pdl`).
//!
//! A sample is one logged frame seen from an ego pose that may be shifted (pose
//! augmentation): the BEV network input drawn at that pose (RGB or the 14 masks), the
//! 11-value measurement vector, and the targets, which stay the demonstrator's own future:
//! its positions 0.5, 1, 1.5 and 2 s later and its speed, expressed in the shifted ego
//! frame, so that from a shifted pose they lead back to the demonstrator's path.
//! Logs store scenes, not images, so every epoch can draw new shifts.
//!
//! ```no_run
//! use priboot_dataset::{Dataset, Loader, LoaderConfig, Maps, Split};
//! # fn main() -> Result<(), priboot_dataset::DatasetError> {
//! let all = Dataset::open("logs/")?;
//! let (train, val) = all.split(&Split::Fraction { val_fraction: 0.1, seed: 0 })?;
//! let mut maps = Maps::from_dir("maps/");
//! let loader = Loader::new(&train, &mut maps, LoaderConfig::new(256))?;
//! let _val = Loader::new(&val, &mut maps, LoaderConfig::validation(256))?;
//! for epoch in 0..10 {
//!     for batch in loader.epoch(epoch) {
//!         let batch = batch?; // images [B,3,224,224], measurements [B,11], waypoints [B,4,2], speed [B]
//!         # let _ = batch;
//!     }
//! }
//! # Ok(()) }
//! ```
//!
//! Opening indexes each log once (every frame decoded, damage found then); a sample later
//! decodes only its own 20-frame block, once per epoch. See `docs/dataset.md`.

mod augment;
mod blocks;
mod dataset;
mod error;
mod index;
mod loader;
mod maps;
pub mod measurements;
mod sample;
pub mod view;

pub use augment::{shift_snapshot, AugmentConfig, PoseShift};
pub use dataset::{Dataset, OpenOptions, Split, Stats};
pub use error::{DatasetError, Result};
pub use index::{BlockSpan, FrameInfo, LogIndex, Skipped, WAYPOINTS, WAYPOINT_SPACING_S};
pub use loader::{Batch, Epoch, Loader, LoaderConfig};
pub use maps::Maps;
pub use measurements::{Measurements, RoadCommand, MEASUREMENTS};
pub use sample::{build_sample, BevInput, Sample, SampleId, SampleRenderer, Targets};
