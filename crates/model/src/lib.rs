//! The PRIBOOT network on libtorch (tch 0.24 / torch 2.11): config, EfficientNet-B0 and
//! -Lite0 backbones that load torchvision / PyPI ImageNet weights, checkpoints
//! (safetensors + JSON config), ImageNet preprocessing, training (one step, and whole runs
//! with resume: `run`), waypoint drawing, and the driving-time forward (`inference`: BN
//! folded, no autograd, buffers reused).
//! This is the only crate in the workspace that links libtorch.
pub mod adam;
pub mod backbone;
pub mod batch;
pub mod cache;
pub mod config;
pub mod cuda;
pub mod draw;
pub mod error;
pub mod inference;
pub mod measurements;
pub mod model;
pub mod net;
pub mod plot;
pub mod preprocess;
pub mod run;
pub mod train;
pub mod weights;

pub use backbone::Layout;
pub use batch::{BatchSource, HostBatch, VecSource};
pub use config::{BackboneKind, ModelConfig};
pub use error::{ModelError, Result};
pub use inference::{Inference, StepOutput};
pub use measurements::{Measurements, RoadCommand};
pub use model::Model;
pub use net::{parse_device, Prediction, PribootNet};
pub use run::{train_run, RunOptions, RunState, TrainRunConfig, TrainSummary};
pub use train::{Batch, TrainConfig, Trainer};

/// Re-exported so callers use the exact tch this crate was built with.
pub use tch;

/// Sets libtorch's intra-op thread count (the shared CI machine wants 2).
pub fn set_threads(n: i32) {
    tch::set_num_threads(n);
}
