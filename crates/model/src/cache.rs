//! Caches of the frozen backbone prefix's activations for the training run (issue #8: CPU
//! training is dominated by the frozen stages, which compute the same thing for the same
//! input every time).
//!
//! - [`ValCache`]: the validation source has no augmentation and fixed samples and the
//!   prefix fixed weights, so its activations are the same every epoch. The first pass
//!   keeps them (f32, on the host); later passes run only the layers after the prefix and
//!   do not read the source again. Same operations on the same tensors: the same losses.
//! - [`TrainCache`]: `TrainRunConfig::cached_prefix_samples` augmented training samples
//!   drawn once, their prefix activations and targets kept (f32, host), and every epoch
//!   a seeded shuffle of them. Each cached sample keeps the one augmentation it was drawn
//!   with; in exchange an epoch costs only the trainable layers.
use crate::batch::BatchSource;
use crate::error::{ModelError, Result};
use crate::model::Model;
use crate::train::Batch;
use indicatif::ProgressBar;
use serde::Serialize;
use std::time::Instant;
use tch::{Device, Kind, Tensor};

/// Host memory the caches may take together: 3/4 of what the kernel reports available
/// (`MemAvailable` in /proc/meminfo) when the run starts, or 64 GiB where that cannot be
/// read.
pub fn cache_budget_bytes() -> u64 {
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find_map(|l| l.strip_prefix("MemAvailable:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map(|kb| kb.saturating_mul(1024));
    match available {
        Some(b) => b / 4 * 3,
        None => 64 << 30,
    }
}

/// Bytes of one tensor's data.
fn tensor_bytes(t: &Tensor) -> u64 {
    (t.numel() * t.kind().elt_size_in_bytes()) as u64
}

/// Bytes of a cached part (activations and targets).
fn batch_bytes(b: &Batch) -> u64 {
    tensor_bytes(&b.image)
        + tensor_bytes(&b.vm)
        + tensor_bytes(&b.waypoints)
        + tensor_bytes(&b.speed)
}

/// A cached part on `device`: the activations (in `image`'s place) and the targets.
fn batch_to(b: &Batch, device: Device) -> Batch {
    Batch {
        image: b.image.to_device(device),
        vm: b.vm.to_device(device),
        waypoints: b.waypoints.to_device(device),
        speed: b.speed.to_device(device),
    }
}

/// Samples `start..start + n` of a batch (views, no copy).
pub(crate) fn narrow_batch(b: &Batch, start: usize, n: usize) -> Batch {
    let (s, n) = (start as i64, n as i64);
    Batch {
        image: b.image.narrow(0, s, n),
        vm: b.vm.narrow(0, s, n),
        waypoints: b.waypoints.narrow(0, s, n),
        speed: b.speed.narrow(0, s, n),
    }
}

/// The validation pass's cache of prefix activations.
#[derive(Debug)]
pub(crate) enum ValCache {
    /// Not used (nothing frozen, `cache_validation` off, or over the memory budget).
    Off,
    /// The next pass fills it, keeping at most `budget` bytes.
    Empty { budget: u64 },
    /// Every chunk the first pass evaluated, in order; `image` holds the activations.
    Ready(Vec<Batch>),
}

/// What [`TrainCache::build`] made (`prefix_cache.json` in the run folder).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainCacheInfo {
    pub samples: usize,
    /// Activations of one sample after the frozen prefix: [C, H, W].
    pub activation_shape: Vec<i64>,
    /// Activations (f32) + measurements + waypoint and speed targets.
    pub bytes_per_sample: u64,
    pub bytes: u64,
    /// The memory budget it was checked against (see [`cache_budget_bytes`]).
    pub budget_bytes: u64,
    /// Epochs of the training source read to fill it (more than 1 when it holds more
    /// samples than one epoch gives: the later epochs' draws are fresh augmentations).
    pub source_epochs: u64,
    /// Wall time of reading the source and running the prefix (the cost it replaces).
    pub seconds: f64,
}

/// `samples` training samples' prefix activations and targets on the host.
#[derive(Debug)]
pub(crate) struct TrainCache {
    /// [N, C, H, W] activations, [N, measurements], [N, waypoints, 2], [N, 1].
    all: Batch,
    pub(crate) len: usize,
}

impl TrainCache {
    /// Draws `cfg.cached_prefix_samples` samples from `train` (epochs 0, 1, … of the
    /// source, in its order: its own seed and augmentation), runs the frozen prefix over
    /// them once and keeps the activations with the targets. Deterministic for a
    /// deterministic source, so a resumed run rebuilds the same cache. Fails before
    /// reading any data when the cache would take more than `budget` bytes.
    pub(crate) fn build(
        cfg: &crate::run::TrainRunConfig,
        model: &Model,
        train: &mut impl BatchSource,
        bar: &ProgressBar,
        budget: u64,
    ) -> Result<(TrainCache, TrainCacheInfo)> {
        let started = Instant::now();
        let want = cfg.cached_prefix_samples;
        let m = &cfg.model;
        let device = model.device();
        let not_frozen = || {
            ModelError::InvalidConfig(
                "cached_prefix_samples needs frozen backbone stages (freeze_backbone_stages >= 1)"
                    .into(),
            )
        };
        // The activation shape, from one zero image.
        let probe = Tensor::zeros(
            [1, m.in_channels, m.crop_size, m.crop_size],
            (Kind::Float, device),
        );
        let probe_vm = Tensor::zeros([1, m.measurements], (Kind::Float, device));
        let shape = model
            .net
            .prefix_activations(&probe, &probe_vm)?
            .ok_or_else(not_frozen)?
            .size()[1..]
            .to_vec();
        let act_numel: i64 = shape.iter().product();
        let targets = m.measurements + m.num_waypoints * 2 + 1;
        let bytes_per_sample = ((act_numel + targets) * 4) as u64;
        let bytes = (want as u128) * (bytes_per_sample as u128);
        if bytes > budget as u128 {
            return Err(ModelError::InvalidConfig(format!(
                "cached_prefix_samples = {want} would take {:.2} GB of memory ({bytes_per_sample} bytes \
                 per sample: activations {shape:?} in f32 and the targets), more than the {:.2} GB \
                 the caches may use (3/4 of the memory available); lower cached_prefix_samples",
                bytes as f64 / 1e9,
                budget as f64 / 1e9
            )));
        }
        let bytes = bytes as u64;
        let n = want as i64;
        let host = (Kind::Float, Device::Cpu);
        let mut dims = vec![n];
        dims.extend_from_slice(&shape);
        let all = Batch {
            image: Tensor::empty(dims.as_slice(), host),
            vm: Tensor::empty([n, m.measurements], host),
            waypoints: Tensor::empty([n, m.num_waypoints, 2], host),
            speed: Tensor::empty([n, 1], host),
        };
        bar.set_prefix("cache");
        bar.set_length(want as u64);
        bar.set_position(0);
        let mut filled = 0usize;
        let mut epoch = 0u64;
        while filled < want {
            train.reset(epoch);
            let mut any = false;
            while filled < want {
                let Some(hb) = train.next_batch()? else {
                    break;
                };
                hb.validate(m)?;
                any = true;
                let take = hb.len.min(want - filled);
                let chunk = if cfg.micro_batch == 0 {
                    take
                } else {
                    cfg.micro_batch.min(take)
                };
                let mut start = 0;
                while start < take {
                    let k = chunk.min(take - start);
                    let part = if k == hb.len {
                        hb.to_device(m, device)?
                    } else {
                        hb.slice(start, k).to_device(m, device)?
                    };
                    let acts = model
                        .net
                        .prefix_activations(&part.image, &part.vm)?
                        .ok_or_else(not_frozen)?;
                    let dst = narrow_batch(&all, filled, k);
                    tch::no_grad(|| {
                        let mut d = dst;
                        d.image.copy_(&acts);
                        d.vm.copy_(&part.vm);
                        d.waypoints.copy_(&part.waypoints);
                        d.speed.copy_(&part.speed);
                    });
                    filled += k;
                    start += k;
                    bar.inc(k as u64);
                }
            }
            if !any {
                return Err(ModelError::Data(format!(
                    "the training source gave no batch in epoch {} while filling the prefix cache",
                    epoch + 1
                )));
            }
            epoch += 1;
        }
        let info = TrainCacheInfo {
            samples: want,
            activation_shape: shape,
            bytes_per_sample,
            bytes,
            budget_bytes: budget,
            source_epochs: epoch,
            seconds: started.elapsed().as_secs_f64(),
        };
        Ok((TrainCache { all, len: want }, info))
    }

    /// The samples `idx` (cache rows) as one batch on `device`.
    pub(crate) fn batch(&self, idx: &[usize], device: Device) -> Batch {
        let rows: Vec<i64> = idx.iter().map(|&i| i as i64).collect();
        let rows = Tensor::from_slice(&rows);
        let pick = |t: &Tensor| t.index_select(0, &rows).to_device(device);
        Batch {
            image: pick(&self.all.image),
            vm: pick(&self.all.vm),
            waypoints: pick(&self.all.waypoints),
            speed: pick(&self.all.speed),
        }
    }
}

/// The order of the cache's rows in `epoch`: a Fisher–Yates shuffle driven by splitmix64
/// seeded from (seed, epoch), so it depends on nothing else (resume sees the same order).
pub(crate) fn epoch_order(seed: u64, epoch: u64, n: usize) -> Vec<usize> {
    let mut state = seed ^ 0x5EED_CAC4_E000_0000 ^ epoch.wrapping_mul(0xD1B5_4A32_D192_ED03);
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    order
}

/// Collects the chunks of the validation pass that fills a [`ValCache`].
#[derive(Debug)]
pub(crate) struct ValKeeper {
    budget: u64,
    used: u64,
    kept: Vec<Batch>,
    over: bool,
}

impl ValKeeper {
    pub(crate) fn new(budget: u64) -> Self {
        ValKeeper {
            budget,
            used: 0,
            kept: Vec::new(),
            over: false,
        }
    }

    /// Keeps one evaluated chunk (its prefix activations and targets, moved to the host);
    /// gives up (everything kept freed) once the budget would be exceeded.
    pub(crate) fn keep(&mut self, acts: &Tensor, part: &Batch) {
        if self.over {
            return;
        }
        let b = Batch {
            image: acts.to_device(Device::Cpu),
            vm: part.vm.to_device(Device::Cpu),
            waypoints: part.waypoints.to_device(Device::Cpu),
            speed: part.speed.to_device(Device::Cpu),
        };
        self.used += batch_bytes(&b);
        if self.used > self.budget {
            self.over = true;
            self.kept = Vec::new();
        } else {
            self.kept.push(b);
        }
    }

    /// The cache for the next passes: `Ready`, or `Off` when over the budget.
    pub(crate) fn finish(self) -> ValCache {
        if self.over {
            ValCache::Off
        } else {
            ValCache::Ready(self.kept)
        }
    }
}

/// The kept chunks on `device`, one at a time.
pub(crate) fn parts_on(parts: &[Batch], device: Device) -> impl Iterator<Item = Batch> + '_ {
    parts.iter().map(move |b| batch_to(b, device))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epoch_orders_are_permutations_that_depend_on_seed_and_epoch() {
        let a = epoch_order(3, 0, 100);
        let mut sorted = a.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<_>>());
        assert_eq!(a, epoch_order(3, 0, 100));
        assert_ne!(a, epoch_order(3, 1, 100));
        assert_ne!(a, epoch_order(4, 0, 100));
        assert!(epoch_order(0, 0, 0).is_empty());
        assert_eq!(epoch_order(0, 5, 1), vec![0]);
    }

    #[test]
    fn the_budget_is_positive() {
        assert!(cache_budget_bytes() > 0);
    }
}
