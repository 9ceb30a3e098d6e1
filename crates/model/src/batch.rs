//! Training data as the dataset crate hands it over: flat f32 buffers per batch, and the
//! [`BatchSource`] trait the training loop pulls them from. This crate does not depend on
//! the dataset crate; the CLI glues the two.
use crate::config::ModelConfig;
use crate::error::{ModelError, Result};
use crate::preprocess::imagenet_preset;
use crate::train::Batch;
use tch::{Device, Tensor};

/// One batch on the host.
#[derive(Debug, Clone, PartialEq)]
pub struct HostBatch {
    /// Samples in the batch.
    pub len: usize,
    pub channels: usize,
    /// Side of the square images. Equal to the model's `crop_size`: network input as
    /// `priboot_bev::BevRenderer::render_network_input` makes it (cropped, ImageNet-
    /// normalised for RGB). Equal to `resize_size`: RGB in [0, 1] (or 0/1 masks), centre-
    /// cropped and normalised here like torchvision's preset.
    pub size: usize,
    /// [len, channels, size, size].
    pub images: Vec<f32>,
    /// [len, 11] measurement vectors (facts §3 order).
    pub measurements: Vec<f32>,
    /// [len, num_waypoints, 2] target waypoints, ego frame (x forward, y right), metres.
    pub waypoints: Vec<f32>,
    /// [len] speed targets (normalised like measurement 0).
    pub speed: Vec<f32>,
}

impl HostBatch {
    /// Checks every buffer length against `len`, `channels`, `size` and the model's config.
    pub fn validate(&self, cfg: &ModelConfig) -> Result<()> {
        let bad = |m: String| Err(ModelError::Data(m));
        if self.len == 0 {
            return bad("empty batch".into());
        }
        if self.channels as i64 != cfg.in_channels {
            return bad(format!(
                "batch has {} image channels, the model takes {}",
                self.channels, cfg.in_channels
            ));
        }
        if self.size as i64 != cfg.crop_size && self.size as i64 != cfg.resize_size {
            return bad(format!(
                "batch images are {0}×{0}; the model takes {1}×{1} network input or {2}×{2} images",
                self.size, cfg.crop_size, cfg.resize_size
            ));
        }
        let n = self.len;
        let wp = cfg.num_waypoints as usize;
        for (name, got, want) in [
            (
                "images",
                self.images.len(),
                n * self.channels * self.size * self.size,
            ),
            (
                "measurements",
                self.measurements.len(),
                n * cfg.measurements as usize,
            ),
            ("waypoints", self.waypoints.len(), n * wp * 2),
            ("speed", self.speed.len(), n),
        ] {
            if got != want {
                return bad(format!(
                    "{name} holds {got} values, {want} expected for {n} samples"
                ));
            }
        }
        Ok(())
    }

    /// Samples `start..start + len` as their own batch (gradient-accumulation chunks).
    pub fn slice(&self, start: usize, len: usize) -> HostBatch {
        let per = |total: usize| total / self.len;
        let cut = |v: &[f32]| v[start * per(v.len())..(start + len) * per(v.len())].to_vec();
        HostBatch {
            len,
            channels: self.channels,
            size: self.size,
            images: cut(&self.images),
            measurements: cut(&self.measurements),
            waypoints: cut(&self.waypoints),
            speed: cut(&self.speed),
        }
    }

    /// The batch as network-ready tensors on `device` (validated first).
    pub fn to_device(&self, cfg: &ModelConfig, device: Device) -> Result<Batch> {
        self.validate(cfg)?;
        let (n, c, s) = (self.len as i64, self.channels as i64, self.size as i64);
        let image = Tensor::from_slice(&self.images)
            .view([n, c, s, s])
            .to_device(device);
        let image = if s == cfg.crop_size {
            image
        } else {
            imagenet_preset(&image, cfg)?
        };
        Ok(Batch {
            image,
            vm: Tensor::from_slice(&self.measurements)
                .view([n, cfg.measurements])
                .to_device(device),
            waypoints: Tensor::from_slice(&self.waypoints)
                .view([n, cfg.num_waypoints, 2])
                .to_device(device),
            speed: Tensor::from_slice(&self.speed)
                .view([n, 1])
                .to_device(device),
        })
    }
}

/// Where the training loop gets its batches.
///
/// `reset(epoch)` starts an epoch; the batches that follow must depend only on the
/// source's own seed and `epoch` (shuffle order, augmentation), so that a resumed run sees
/// the same data as an uninterrupted one.
pub trait BatchSource {
    /// Starts epoch `epoch` (0-based).
    fn reset(&mut self, epoch: u64);
    /// The next batch of the epoch, `None` at its end.
    fn next_batch(&mut self) -> Result<Option<HostBatch>>;
    /// Samples per epoch, when known (for the progress bar).
    fn len_hint(&self) -> Option<usize> {
        None
    }
}

impl<S: BatchSource + ?Sized> BatchSource for &mut S {
    fn reset(&mut self, epoch: u64) {
        (**self).reset(epoch)
    }
    fn next_batch(&mut self) -> Result<Option<HostBatch>> {
        (**self).next_batch()
    }
    fn len_hint(&self) -> Option<usize> {
        (**self).len_hint()
    }
}

impl<S: BatchSource + ?Sized> BatchSource for Box<S> {
    fn reset(&mut self, epoch: u64) {
        (**self).reset(epoch)
    }
    fn next_batch(&mut self) -> Result<Option<HostBatch>> {
        (**self).next_batch()
    }
    fn len_hint(&self) -> Option<usize> {
        (**self).len_hint()
    }
}

/// A fixed set of batches served in order every epoch (tests, benchmarks, small data).
#[derive(Debug, Clone, Default)]
pub struct VecSource {
    pub batches: Vec<HostBatch>,
    next: usize,
}

impl VecSource {
    pub fn new(batches: Vec<HostBatch>) -> Self {
        VecSource { batches, next: 0 }
    }
}

impl BatchSource for VecSource {
    fn reset(&mut self, _epoch: u64) {
        self.next = 0;
    }
    fn next_batch(&mut self) -> Result<Option<HostBatch>> {
        let b = self.batches.get(self.next).cloned();
        self.next += 1;
        Ok(b)
    }
    fn len_hint(&self) -> Option<usize> {
        Some(self.batches.iter().map(|b| b.len).sum())
    }
}

/// Random batches with a fixed seed (synthetic data for tests and speed runs):
/// images uniform in [0, 1) at `size`, plausible measurements and straight-ish targets.
pub fn synthetic_batches(
    cfg: &ModelConfig,
    batches: usize,
    batch_size: usize,
    size: usize,
    seed: u64,
) -> Vec<HostBatch> {
    // A tiny LCG keeps this free of rand and stable across platforms.
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32) / (1u64 << 24) as f32
    };
    let c = cfg.in_channels as usize;
    let m = cfg.measurements as usize;
    let wp = cfg.num_waypoints as usize;
    (0..batches)
        .map(|_| {
            let n = batch_size;
            let images = (0..n * c * size * size).map(|_| next()).collect();
            let mut measurements = vec![0f32; n * m];
            let mut waypoints = vec![0f32; n * wp * 2];
            let mut speed = vec![0f32; n];
            for i in 0..n {
                let v = next() * 0.3;
                let row = &mut measurements[i * m..(i + 1) * m];
                row[0] = v;
                row[1] = 0.25;
                if m >= 11 {
                    row[3] = 30.0;
                    row[4] = (next() - 0.5) * 4.0;
                    row[5 + (i % 6)] = 1.0;
                }
                let lat = (next() - 0.5) * 0.4;
                for k in 0..wp {
                    waypoints[(i * wp + k) * 2] = v * 16.67 * (k + 1) as f32;
                    waypoints[(i * wp + k) * 2 + 1] = lat * (k + 1) as f32;
                }
                speed[i] = v;
            }
            HostBatch {
                len: n,
                channels: c,
                size,
                images,
                measurements,
                waypoints,
                speed,
            }
        })
        .collect()
}
