//! A whole training run (issue #8 part 1): epochs over a [`BatchSource`], Adam with L2
//! weight decay, gradient-norm clipping, gradient accumulation, validation each epoch,
//! early stopping on the validation loss, checkpoints (`last/` every epoch, `best/`, and
//! optionally every k-th epoch), resume, and the curves as CSV and PNG.
//!
//! Layout of `out_dir`:
//! - `train_config.json`: the exact [`TrainRunConfig`] (also copied into each checkpoint);
//! - `last/`, `best/`, `epoch_NNNN/`: `config.json` + `model.safetensors` (a checkpoint
//!   `Model::load` opens) + `train_config.json`; `last/` also holds `optimizer.safetensors`
//!   and `state.json` (epoch, step, best, history), what `--resume` continues from;
//! - `curves.csv`, `curves.png`: losses per epoch (and each validation pass's seconds);
//! - `prefix_cache.json`: what the training cache held (`cached_prefix_samples` > 0).
//!
//! Resume is exact: the model's dropout / stochastic-depth RNG is reseeded from
//! (seed, optimiser step) before every step, the optimiser moments are saved, and sources
//! are reset per epoch. A resumed run therefore ends with the same weights as an
//! uninterrupted one (same device and thread count). The frozen-prefix caches
//! (`crate::cache`) are rebuilt on resume from the same sources, so this holds with them.
//!
//! With frozen backbone stages, validation runs on cached prefix activations from the
//! second pass on (`cache_validation`, a pure speed-up), and `cached_prefix_samples`
//! trains on a fixed cache of augmented samples instead of reading the source each epoch.
use crate::adam::{Adam, AdamConfig};
use crate::backbone::{frozen_var_prefixes, Layout};
use crate::batch::BatchSource;
use crate::cache::{
    cache_budget_bytes, epoch_order, narrow_batch, parts_on, TrainCache, ValCache, ValKeeper,
};
use crate::config::ModelConfig;
use crate::error::{ModelError, Result};
use crate::model::{checkpoint_files, Model, BACKBONE_PREFIX};
use crate::net::Prediction;
use crate::plot::write_curves_png;
use crate::train::weighted_loss;
use crate::train::Batch;
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;
use tch::{Device, Kind, Tensor};

pub const TRAIN_CONFIG_FILE: &str = "train_config.json";
pub const STATE_FILE: &str = "state.json";
pub const OPTIMIZER_FILE: &str = "optimizer.safetensors";
pub const CURVES_CSV: &str = "curves.csv";
pub const CURVES_PNG: &str = "curves.png";
/// What the training cache held (`cached_prefix_samples` > 0): [`crate::cache::TrainCacheInfo`].
pub const PREFIX_CACHE_FILE: &str = "prefix_cache.json";

/// Everything a run is made from (defaults: the reading of the original recipe,
/// facts §6). Saved verbatim as `train_config.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainRunConfig {
    pub model: ModelConfig,
    /// Pretrained backbone weights (torchvision B0 / Lite0 ImageNet); none: from scratch.
    pub backbone_weights: Option<PathBuf>,
    /// Start from this checkpoint's weights instead (overrides `backbone_weights`).
    pub init_checkpoint: Option<PathBuf>,
    /// Maximum epochs (500).
    pub epochs: u64,
    /// Samples per optimiser step (256); the data source is asked for batches this big.
    pub batch_size: usize,
    /// Gradient accumulation: forward/backward in chunks of this many samples (0 = the
    /// whole batch at once). BatchNorm then sees chunk statistics.
    pub micro_batch: usize,
    pub lr: f64,
    /// L2 penalty on the gradients (PyTorch Adam's `weight_decay`, 1e-7).
    pub weight_decay: f64,
    /// Global gradient-norm clip (100).
    pub max_grad_norm: f64,
    /// Stop after this many epochs without a better validation loss (30; 0 = never).
    pub patience: u64,
    /// Waypoint loss weights go linearly from `waypoint_weights.0` (first point) to `.1`.
    pub waypoint_weights: (f64, f64),
    /// Weight of the speed head's L1 (0.05).
    pub speed_weight: f64,
    /// Seed of the initialisation and of the per-step dropout RNG.
    pub seed: u64,
    /// Also keep `epoch_NNNN/` every this many epochs (0 = only `last/` and `best/`).
    pub keep_every: u64,
    /// End an epoch after this many training samples (0 = every sample, the original
    /// recipe). The loader shuffles per epoch, so short epochs see different samples: a
    /// validation curve with several points in the time of one full pass.
    pub samples_per_epoch: usize,
    /// Validate on every k-th batch of the validation source (1 = all of it, the original
    /// recipe). Validation batches come in route and frame order, so a stride still covers
    /// every validation route evenly, at 1/k of the cost.
    pub val_batch_stride: usize,
    /// Validation on cached frozen-prefix activations (on by default; only acts when
    /// backbone stages are frozen). The first validation pass keeps the folded prefix's
    /// activations of the samples it evaluates (f32, host memory: Lite0 with stages 0-6
    /// frozen 37.7 kB a sample) and later passes run only the layers after the prefix,
    /// without reading the validation source again: the same operations on the same
    /// tensors, so the same losses, and no BEV drawing. It needs a validation source that
    /// gives the same batches every epoch, as the dataset's validation loader does (no
    /// augmentation, no shuffling); switch it off for one that does not. Over the memory
    /// budget (3/4 of the available memory, less the training cache) it falls back to
    /// uncached passes. A pure speed-up: it may change on `--resume`.
    pub cache_validation: bool,
    /// Train on a fixed cache of this many training samples (0 = off, the original
    /// recipe). Needs frozen backbone stages: the samples are drawn once from the training
    /// source (its epochs 0, 1, … in its own shuffled order, with its seeded augmentation:
    /// each cached sample is one augmented draw), the frozen prefix runs over them once,
    /// and every epoch is a seeded shuffle of the cache (`samples_per_epoch` still ends it
    /// early) through the trainable layers only. The trade-off: a cached sample keeps one
    /// augmentation for the whole run instead of a fresh one per epoch, and the run sees
    /// only these samples; in exchange an epoch costs a fraction of an uncached one. Held
    /// in host memory in f32 (Lite0, stages 0-6 frozen: 37.7 kB a sample; more than 3/4 of
    /// the available memory is refused). A resumed run rebuilds it from the source.
    pub cached_prefix_samples: usize,
}

impl Default for TrainRunConfig {
    fn default() -> Self {
        TrainRunConfig {
            model: ModelConfig::default(),
            backbone_weights: None,
            init_checkpoint: None,
            epochs: 500,
            batch_size: 256,
            micro_batch: 0,
            lr: 1e-4,
            weight_decay: 1e-7,
            max_grad_norm: 100.0,
            patience: 30,
            waypoint_weights: (1.0, 0.5),
            speed_weight: 0.05,
            seed: 0,
            keep_every: 0,
            samples_per_epoch: 0,
            val_batch_stride: 1,
            cache_validation: true,
            cached_prefix_samples: 0,
        }
    }
}

impl TrainRunConfig {
    pub fn validate(&self) -> Result<()> {
        self.model.validate()?;
        let bad = |m: &str| Err(ModelError::InvalidConfig(m.to_string()));
        if self.batch_size == 0 {
            return bad("batch_size must be > 0");
        }
        if self.val_batch_stride == 0 {
            return bad("val_batch_stride must be > 0");
        }
        if self.cached_prefix_samples > 0 && self.model.freeze_backbone_stages < 1 {
            return bad(
                "cached_prefix_samples needs frozen backbone stages (model.freeze_backbone_stages >= 1): \
                 the cache holds the frozen prefix's activations",
            );
        }
        if !self.lr.is_finite() || self.lr <= 0.0 {
            return bad("lr must be a positive number");
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.weight_decay < 0.0 || !positive(self.max_grad_norm) || self.speed_weight < 0.0 {
            return bad("weight_decay and speed_weight must be >= 0, max_grad_norm > 0");
        }
        Ok(())
    }

    pub fn from_json_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::io(path, e))?;
        let cfg: TrainRunConfig = serde_json::from_str(&text).map_err(|e| ModelError::Config {
            path: path.into(),
            message: e.to_string(),
        })?;
        cfg.validate().map_err(|e| ModelError::Config {
            path: path.into(),
            message: e.to_string(),
        })?;
        Ok(cfg)
    }

    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a TrainRunConfig always serialises")
    }

    fn same_run_as(&self, other: &TrainRunConfig) -> bool {
        let strip = |c: &TrainRunConfig| TrainRunConfig {
            epochs: 0,
            patience: 0,
            keep_every: 0,
            cache_validation: true,
            ..c.clone()
        };
        strip(self) == strip(other)
    }
}

/// How to run (not part of the saved config).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    pub device: Device,
    /// Continue from `out_dir/last/` (its config must match; epochs, patience, keep_every
    /// and cache_validation may change).
    pub resume: bool,
    /// Draw a progress bar on stderr.
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            device: Device::Cpu,
            resume: false,
            progress: false,
        }
    }
}

/// One epoch's numbers (a row of `curves.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    /// 1-based.
    pub epoch: u64,
    /// Optimiser steps after this epoch.
    pub step: i64,
    pub train_loss: f64,
    pub train_waypoint_l1: f64,
    pub train_speed_l1: f64,
    pub val_loss: f64,
    pub val_waypoint_l1: f64,
    pub val_speed_l1: f64,
    pub train_samples: u64,
    pub train_seconds: f64,
    pub samples_per_s: f64,
    /// Mean global gradient norm before clipping.
    pub grad_norm: f64,
    /// Wall time of the epoch's validation pass (0 in runs made before it was recorded).
    #[serde(default)]
    pub val_seconds: f64,
}

/// What `last/state.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct RunState {
    pub epochs_done: u64,
    pub step: i64,
    pub best_val_loss: Option<f64>,
    pub best_epoch: Option<u64>,
    pub epochs_since_best: u64,
    pub stopped_early: bool,
    pub history: Vec<EpochRecord>,
}

impl RunState {
    /// Books one epoch's validation loss: a strictly lower loss is the new best; after
    /// `patience` epochs (> 0) without one the run stops. Returns whether it improved.
    pub fn record_validation(&mut self, epoch: u64, val_loss: f64, patience: u64) -> bool {
        let improved = self.best_val_loss.is_none_or(|b| val_loss < b);
        if improved {
            self.best_val_loss = Some(val_loss);
            self.best_epoch = Some(epoch);
            self.epochs_since_best = 0;
        } else {
            self.epochs_since_best += 1;
        }
        if patience > 0 && self.epochs_since_best >= patience {
            self.stopped_early = true;
        }
        improved
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSummary {
    pub state: RunState,
    pub out_dir: PathBuf,
}

fn run_err(path: &Path, message: impl Into<String>) -> ModelError {
    ModelError::Run {
        path: path.into(),
        message: message.into(),
    }
}

/// Per-step seed: splitmix64 of (seed, step), so dropout masks depend on nothing else.
fn step_seed(seed: u64, step: i64) -> i64 {
    let mut z = seed ^ (step as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) as i64 & i64::MAX
}

/// Trains `cfg.model` on `train`, validating on `val` after every epoch, into `out_dir`.
pub fn train_run(
    cfg: &TrainRunConfig,
    mut train: impl BatchSource,
    mut val: impl BatchSource,
    out_dir: &Path,
    opts: &RunOptions,
) -> Result<TrainSummary> {
    cfg.validate()?;
    let last_dir = out_dir.join("last");
    let (model, mut adam, mut state) = if opts.resume {
        resume(cfg, out_dir, opts.device)?
    } else {
        if last_dir.join(STATE_FILE).exists() {
            return Err(run_err(
                out_dir,
                "already holds a run (last/state.json); pass --resume or choose another output",
            ));
        }
        std::fs::create_dir_all(out_dir).map_err(|e| ModelError::io(out_dir, e))?;
        tch::manual_seed(cfg.seed as i64);
        let mut model = Model::new(&cfg.model, opts.device)?;
        if let Some(ck) = &cfg.init_checkpoint {
            let (_, w) = checkpoint_files(ck)?;
            model.load_state_dict(&w)?;
        } else if let Some(w) = &cfg.backbone_weights {
            model.load_backbone(w)?;
        }
        freeze_backbone(&mut model);
        let adam = Adam::new(&model.vs, adam_config(cfg));
        (model, adam, RunState::default())
    };
    write_text(
        &out_dir.join(TRAIN_CONFIG_FILE),
        &(cfg.to_json_pretty() + "\n"),
    )?;

    let bar = if opts.progress {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "epoch {prefix} [{bar:30}] {pos}/{len} samples {msg} ({elapsed}, eta {eta})",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );

    let to_do = state.epochs_done < cfg.epochs && !state.stopped_early;
    let mut budget = cache_budget_bytes();
    let cache = if cfg.cached_prefix_samples > 0 && to_do {
        let (cache, info) = TrainCache::build(cfg, &model, &mut train, &bar, budget)?;
        budget = budget.saturating_sub(info.bytes);
        let json = serde_json::to_string_pretty(&info).expect("the cache info always serialises");
        write_text(&out_dir.join(PREFIX_CACHE_FILE), &(json + "\n"))?;
        bar.println(format!(
            "cached the frozen prefix of {} training samples ({:.2} GB) in {:.1} s",
            info.samples,
            info.bytes as f64 / 1e9,
            info.seconds
        ));
        Some(cache)
    } else {
        None
    };
    let mut val_cache = if cfg.cache_validation && model.net.has_frozen_prefix() {
        ValCache::Empty { budget }
    } else {
        ValCache::Off
    };
    let epoch_len = match &cache {
        Some(c) => c.len,
        None => train.len_hint().unwrap_or(0),
    };
    let cap = if cfg.samples_per_epoch > 0 {
        cfg.samples_per_epoch
    } else {
        usize::MAX
    };

    while state.epochs_done < cfg.epochs && !state.stopped_early {
        let epoch = state.epochs_done; // 0-based for the sources
        bar.set_prefix(format!("{}/{}", epoch + 1, cfg.epochs));
        bar.set_length(epoch_len.min(cap) as u64);
        bar.set_position(0);
        let data = match &cache {
            Some(c) => TrainData::Cache(c),
            None => TrainData::Source(&mut train),
        };
        let rec = run_epoch(
            cfg,
            &model,
            &mut adam,
            data,
            &mut val,
            &mut val_cache,
            &mut state,
            &bar,
        )?;
        state.epochs_done += 1;
        let improved = state.record_validation(rec.epoch, rec.val_loss, cfg.patience);
        bar.println(format!(
            "epoch {:>4}  train {:.5}  val {:.5}{}  {:.1} samples/s",
            rec.epoch,
            rec.train_loss,
            rec.val_loss,
            if improved { " (best)" } else { "" },
            rec.samples_per_s
        ));
        state.history.push(rec);
        if improved {
            save_checkpoint(&out_dir.join("best"), cfg, &model, None)?;
        }
        if cfg.keep_every > 0 && state.epochs_done % cfg.keep_every == 0 {
            let d = out_dir.join(format!("epoch_{:04}", state.epochs_done));
            save_checkpoint(&d, cfg, &model, None)?;
        }
        save_checkpoint(&last_dir, cfg, &model, Some((&adam, &state)))?;
        write_curves(out_dir, &state)?;
    }
    bar.finish_and_clear();
    Ok(TrainSummary {
        state,
        out_dir: out_dir.to_path_buf(),
    })
}

/// Takes the variables of the backbone stages frozen by `freeze_backbone_stages` out of
/// training (`requires_grad` off, so [`Adam`] never holds them) and has the backbone run
/// them as a BN-folded, channels-last copy (`Backbone::fold_frozen`: the same activations,
/// about twice as fast on CPU); returns how many tensors were frozen.
pub fn freeze_backbone(model: &mut Model) -> usize {
    let prefixes: Vec<String> = frozen_var_prefixes(model.config())
        .into_iter()
        .map(|p| format!("{BACKBONE_PREFIX}{p}"))
        .collect();
    let mut n = 0;
    for (name, t) in model.vs.variables() {
        if prefixes.iter().any(|p| name.starts_with(p.as_str())) {
            let _ = t.set_requires_grad(false);
            n += 1;
        }
    }
    model.net.fold_frozen_backbone(Layout::ChannelsLast);
    n
}

fn adam_config(cfg: &TrainRunConfig) -> AdamConfig {
    AdamConfig {
        lr: cfg.lr,
        weight_decay: cfg.weight_decay,
        ..AdamConfig::default()
    }
}

fn resume(cfg: &TrainRunConfig, out_dir: &Path, device: Device) -> Result<(Model, Adam, RunState)> {
    let last = out_dir.join("last");
    let state_path = last.join(STATE_FILE);
    let text = std::fs::read_to_string(&state_path).map_err(|e| ModelError::io(&state_path, e))?;
    let state: RunState = serde_json::from_str(&text).map_err(|e| ModelError::Config {
        path: state_path.clone(),
        message: e.to_string(),
    })?;
    let saved = TrainRunConfig::from_json_file(&last.join(TRAIN_CONFIG_FILE))?;
    if !saved.same_run_as(cfg) {
        return Err(run_err(
            out_dir,
            "the config differs from the run's (only epochs, patience and keep_every may change on --resume)",
        ));
    }
    let mut model = Model::load(&last, device)?;
    freeze_backbone(&mut model);
    let mut adam = Adam::new(&model.vs, adam_config(cfg));
    adam.load(&last.join(OPTIMIZER_FILE), state.step)?;
    let mut state = state;
    // A larger patience may revive a run that stopped early.
    state.stopped_early = cfg.patience > 0 && state.epochs_since_best >= cfg.patience;
    Ok((model, adam, state))
}

#[derive(Default)]
struct Sums {
    loss: f64,
    wp: f64,
    speed: f64,
    samples: u64,
}

impl Sums {
    fn add(&mut self, n: usize, loss: f64, wp: f64, speed: f64) {
        let n64 = n as f64;
        self.loss += loss * n64;
        self.wp += wp * n64;
        self.speed += speed * n64;
        self.samples += n as u64;
    }
    fn mean(&self) -> (f64, f64, f64) {
        let n = self.samples.max(1) as f64;
        (self.loss / n, self.wp / n, self.speed / n)
    }
}

/// Where an epoch's training batches come from.
enum TrainData<'a, S> {
    /// The training source, read afresh.
    Source(&'a mut S),
    /// The frozen-prefix cache (`cached_prefix_samples`).
    Cache(&'a TrainCache),
}

/// One step's losses (batch means) and gradient norm before clipping.
struct StepOut {
    loss: f64,
    wp: f64,
    speed: f64,
    grad_norm: f64,
}

/// One optimiser step over a batch of `len` samples: `forward(start, n)` gives the
/// prediction (training mode) and the targets of samples `start..start + n`, called per
/// gradient-accumulation chunk.
fn train_step(
    cfg: &TrainRunConfig,
    adam: &mut Adam,
    len: usize,
    epoch: u64,
    mut forward: impl FnMut(usize, usize) -> Result<(Prediction, Batch)>,
) -> Result<StepOut> {
    tch::manual_seed(step_seed(cfg.seed, adam.step));
    adam.zero_grad();
    let chunk = if cfg.micro_batch == 0 {
        len
    } else {
        cfg.micro_batch.min(len)
    };
    let (mut l_sum, mut wp_sum, mut sp_sum) = (0.0, 0.0, 0.0);
    let mut start = 0;
    while start < len {
        let n = chunk.min(len - start);
        let (pred, part) = forward(start, n)?;
        let terms = weighted_loss(&pred, &part, cfg.waypoint_weights, cfg.speed_weight);
        let share = n as f64 / len as f64;
        (&terms.total * share).backward();
        l_sum += terms.total.double_value(&[]) * share;
        wp_sum += terms.waypoints.double_value(&[]) * share;
        sp_sum += terms.speed.double_value(&[]) * share;
        start += n;
    }
    if !l_sum.is_finite() {
        return Err(ModelError::Data(format!(
            "the training loss became {l_sum} at step {} (epoch {})",
            adam.step + 1,
            epoch + 1
        )));
    }
    let grad_norm = adam.clip_grad_norm(cfg.max_grad_norm);
    adam.step();
    Ok(StepOut {
        loss: l_sum,
        wp: wp_sum,
        speed: sp_sum,
        grad_norm,
    })
}

/// An epoch's running totals.
struct EpochSums<'a> {
    cfg: &'a TrainRunConfig,
    bar: &'a ProgressBar,
    started: Instant,
    sums: Sums,
    grad_norms: f64,
    steps: u64,
}

impl EpochSums<'_> {
    /// Books a step over `len` samples; true once `samples_per_epoch` is reached.
    fn add(&mut self, len: usize, s: StepOut) -> bool {
        self.grad_norms += s.grad_norm;
        self.steps += 1;
        self.sums.add(len, s.loss, s.wp, s.speed);
        self.bar.inc(len as u64);
        let secs = self.started.elapsed().as_secs_f64();
        self.bar.set_message(format!(
            "loss {:.4}  {:.1} samples/s",
            self.sums.mean().0,
            self.sums.samples as f64 / secs.max(1e-9)
        ));
        self.cfg.samples_per_epoch > 0 && self.sums.samples >= self.cfg.samples_per_epoch as u64
    }
}

#[allow(clippy::too_many_arguments)]
fn run_epoch<S: BatchSource>(
    cfg: &TrainRunConfig,
    model: &Model,
    adam: &mut Adam,
    data: TrainData<'_, S>,
    val: &mut impl BatchSource,
    val_cache: &mut ValCache,
    state: &mut RunState,
    bar: &ProgressBar,
) -> Result<EpochRecord> {
    let epoch = state.epochs_done;
    let device = model.device();
    let mut acc = EpochSums {
        cfg,
        bar,
        started: Instant::now(),
        sums: Sums::default(),
        grad_norms: 0.0,
        steps: 0,
    };
    match data {
        TrainData::Cache(cache) => {
            let order = epoch_order(cfg.seed, epoch, cache.len);
            for rows in order.chunks(cfg.batch_size) {
                let batch = cache.batch(rows, device);
                let len = rows.len();
                let out = train_step(cfg, adam, len, epoch, |start, n| {
                    let part = narrow_batch(&batch, start, n);
                    let pred = model
                        .net
                        .forward_after_prefix(&part.image, &part.vm, true)?;
                    Ok((pred, part))
                })?;
                if acc.add(len, out) {
                    break;
                }
            }
        }
        TrainData::Source(train) => {
            train.reset(epoch);
            while let Some(host) = train.next_batch()? {
                if host.len > cfg.batch_size {
                    return Err(ModelError::Data(format!(
                        "a training batch has {} samples, more than batch_size {}",
                        host.len, cfg.batch_size
                    )));
                }
                host.validate(&cfg.model)?;
                let out = train_step(cfg, adam, host.len, epoch, |start, n| {
                    let part = if n == host.len {
                        host.to_device(&cfg.model, device)?
                    } else {
                        host.slice(start, n).to_device(&cfg.model, device)?
                    };
                    let pred = model.net.forward_t(&part.image, &part.vm, true)?;
                    Ok((pred, part))
                })?;
                if acc.add(host.len, out) {
                    break;
                }
            }
        }
    }
    let sums = &acc.sums;
    if sums.samples == 0 {
        return Err(ModelError::Data(format!(
            "the training source gave no batch in epoch {}",
            epoch + 1
        )));
    }
    let train_seconds = acc.started.elapsed().as_secs_f64();
    let val_started = Instant::now();
    let (vl, vwp, vsp) = validate_in_run(cfg, model, val, epoch, val_cache)?;
    let val_seconds = val_started.elapsed().as_secs_f64();
    let (tl, twp, tsp) = sums.mean();
    state.step = adam.step;
    Ok(EpochRecord {
        epoch: epoch + 1,
        step: adam.step,
        train_loss: tl,
        train_waypoint_l1: twp,
        train_speed_l1: tsp,
        val_loss: vl,
        val_waypoint_l1: vwp,
        val_speed_l1: vsp,
        train_samples: sums.samples,
        train_seconds,
        samples_per_s: sums.samples as f64 / train_seconds.max(1e-9),
        grad_norm: acc.grad_norms / acc.steps.max(1) as f64,
        val_seconds,
    })
}

/// Mean validation losses (eval mode, no gradients), weighted by batch size.
pub fn validate(
    cfg: &TrainRunConfig,
    model: &Model,
    val: &mut impl BatchSource,
    epoch: u64,
) -> Result<(f64, f64, f64)> {
    validate_pass(cfg, model, val, epoch, None)
}

/// The run's validation: [`validate`], or on the cached prefix activations (`cache`:
/// filled by the first pass, used by the later ones).
fn validate_in_run(
    cfg: &TrainRunConfig,
    model: &Model,
    val: &mut impl BatchSource,
    epoch: u64,
    cache: &mut ValCache,
) -> Result<(f64, f64, f64)> {
    match cache {
        ValCache::Off => validate(cfg, model, val, epoch),
        ValCache::Empty { budget } => {
            let mut keeper = ValKeeper::new(*budget);
            let out = validate_pass(cfg, model, val, epoch, Some(&mut keeper))?;
            *cache = keeper.finish();
            Ok(out)
        }
        ValCache::Ready(parts) => {
            let mut sums = Sums::default();
            for part in parts_on(parts, model.device()) {
                let pred =
                    tch::no_grad(|| model.net.forward_after_prefix(&part.image, &part.vm, false))?;
                let t = weighted_loss(&pred, &part, cfg.waypoint_weights, cfg.speed_weight);
                sums.add(
                    part.vm.size()[0] as usize,
                    t.total.double_value(&[]),
                    t.waypoints.double_value(&[]),
                    t.speed.double_value(&[]),
                );
            }
            if sums.samples == 0 {
                return Err(ModelError::Data(
                    "the validation cache is empty (early stopping needs validation data)".into(),
                ));
            }
            Ok(sums.mean())
        }
    }
}

/// One pass over the validation source; with `keep`, the network runs as frozen prefix +
/// the rest (the same operations as `forward_t`) and each chunk's prefix activations are
/// handed to it.
fn validate_pass(
    cfg: &TrainRunConfig,
    model: &Model,
    val: &mut impl BatchSource,
    epoch: u64,
    mut keep: Option<&mut ValKeeper>,
) -> Result<(f64, f64, f64)> {
    let device = model.device();
    let mut sums = Sums::default();
    val.reset(epoch);
    let mut index = 0usize;
    while let Some(host) = val.next_batch()? {
        index += 1;
        if (index - 1) % cfg.val_batch_stride != 0 {
            continue;
        }
        let chunk = if cfg.micro_batch == 0 {
            host.len
        } else {
            cfg.micro_batch.min(host.len)
        };
        let mut start = 0;
        while start < host.len {
            let n = chunk.min(host.len - start);
            let part = if n == host.len {
                host.to_device(&cfg.model, device)?
            } else {
                host.slice(start, n).to_device(&cfg.model, device)?
            };
            let pred = match keep.as_deref_mut() {
                None => model.predict(&part.image, &part.vm)?,
                Some(keeper) => {
                    let acts = model
                        .net
                        .prefix_activations(&part.image, &part.vm)?
                        .ok_or_else(|| {
                            ModelError::Input("validation cache without a frozen prefix".into())
                        })?;
                    let pred =
                        tch::no_grad(|| model.net.forward_after_prefix(&acts, &part.vm, false))?;
                    keeper.keep(&acts, &part);
                    pred
                }
            };
            let t = weighted_loss(&pred, &part, cfg.waypoint_weights, cfg.speed_weight);
            sums.add(
                n,
                t.total.double_value(&[]),
                t.waypoints.double_value(&[]),
                t.speed.double_value(&[]),
            );
            start += n;
        }
    }
    if sums.samples == 0 {
        return Err(ModelError::Data(
            "the validation source gave no batch (early stopping needs validation data)".into(),
        ));
    }
    Ok(sums.mean())
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| ModelError::io(path, e))
}

/// Writes a checkpoint into `dir` atomically (a sibling temp dir renamed into place).
fn save_checkpoint(
    dir: &Path,
    cfg: &TrainRunConfig,
    model: &Model,
    resume_state: Option<(&Adam, &RunState)>,
) -> Result<()> {
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("ckpt");
    let parent = dir.parent().unwrap_or(Path::new("."));
    let tmp = parent.join(format!(".{name}.tmp"));
    let old = parent.join(format!(".{name}.old"));
    for d in [&tmp, &old] {
        if d.exists() {
            std::fs::remove_dir_all(d).map_err(|e| ModelError::io(d, e))?;
        }
    }
    model.save(&tmp)?;
    write_text(&tmp.join(TRAIN_CONFIG_FILE), &(cfg.to_json_pretty() + "\n"))?;
    if let Some((adam, state)) = resume_state {
        adam.save(&tmp.join(OPTIMIZER_FILE))?;
        let json = serde_json::to_string_pretty(state).expect("a RunState always serialises");
        write_text(&tmp.join(STATE_FILE), &(json + "\n"))?;
    }
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| ModelError::io(dir, e))?;
    }
    std::fs::rename(&tmp, dir).map_err(|e| ModelError::io(dir, e))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(|e| ModelError::io(&old, e))?;
    }
    Ok(())
}

fn write_curves(out_dir: &Path, state: &RunState) -> Result<()> {
    let mut csv = String::from(
        "epoch,step,train_loss,train_waypoint_l1,train_speed_l1,val_loss,val_waypoint_l1,val_speed_l1,train_samples,train_seconds,samples_per_s,grad_norm,val_seconds\n",
    );
    for r in &state.history {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{:.3},{:.2},{},{:.3}\n",
            r.epoch,
            r.step,
            r.train_loss,
            r.train_waypoint_l1,
            r.train_speed_l1,
            r.val_loss,
            r.val_waypoint_l1,
            r.val_speed_l1,
            r.train_samples,
            r.train_seconds,
            r.samples_per_s,
            r.grad_norm,
            r.val_seconds
        ));
    }
    write_text(&out_dir.join(CURVES_CSV), &csv)?;
    let pts: Vec<(u64, f64, f64)> = state
        .history
        .iter()
        .map(|r| (r.epoch, r.train_loss, r.val_loss))
        .collect();
    write_curves_png(&out_dir.join(CURVES_PNG), &pts, state.best_epoch)
}

/// Every trainable and buffer tensor of `model` by name (for comparing runs).
pub fn named_weights(model: &Model) -> Vec<(String, Tensor)> {
    let mut v: Vec<(String, Tensor)> = model
        .vs
        .variables()
        .into_iter()
        .map(|(k, t)| (k, t.to_kind(Kind::Float).to_device(Device::Cpu)))
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn early_stopping_after_patience_epochs_without_a_better_loss() {
        let mut s = RunState::default();
        let losses = [1.0, 0.8, 0.9, 0.8, 0.85, 0.7, 0.71, 0.72, 0.73];
        let mut stopped_at = None;
        for (i, &l) in losses.iter().enumerate() {
            s.record_validation(i as u64 + 1, l, 3);
            if s.stopped_early {
                stopped_at = Some(i + 1);
                break;
            }
        }
        // 0.8 at epoch 2; 0.9, 0.8 (not strictly lower), 0.85 → stop after epoch 5.
        assert_eq!(stopped_at, Some(5));
        assert_eq!((s.best_epoch, s.best_val_loss), (Some(2), Some(0.8)));
        let mut s = RunState::default();
        for (i, &l) in losses.iter().enumerate() {
            s.record_validation(i as u64 + 1, l, 0);
        }
        assert!(!s.stopped_early, "patience 0 never stops");
        assert_eq!(s.best_epoch, Some(6));
    }

    #[test]
    fn step_seeds_differ_per_step_and_seed() {
        assert_ne!(step_seed(0, 1), step_seed(0, 2));
        assert_ne!(step_seed(0, 1), step_seed(1, 1));
        assert!(step_seed(7, 123) >= 0);
    }
}
