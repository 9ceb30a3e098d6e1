//! The frozen-prefix caches of the training run (`priboot_model::cache`): the network on
//! cached activations is the network on images; cached validation gives the uncached
//! losses and reads the validation source once; a run on a training cache resumes to the
//! same weights as an uninterrupted one; and the guards.
mod common;

use common::{load_weights, without_timing};
use priboot_model::batch::{synthetic_batches, BatchSource, HostBatch};
use priboot_model::run::{named_weights, TrainRunConfig, PREFIX_CACHE_FILE};
use priboot_model::{
    train_run, BackboneKind, Layout, Model, ModelConfig, ModelError, RunOptions, VecSource,
};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use tch::{Device, Kind, Tensor};

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir(&format!("cache-{name}"))
}

/// Lite0 at 32 px with the stem and MBConv stages 1-3 frozen.
fn tiny(freeze: i64) -> TrainRunConfig {
    TrainRunConfig {
        model: ModelConfig {
            backbone: BackboneKind::EfficientnetLite0,
            crop_size: 32,
            resize_size: 40,
            freeze_backbone_stages: freeze,
            ..ModelConfig::default()
        },
        epochs: 3,
        batch_size: 4,
        micro_batch: 2,
        lr: 1e-3,
        patience: 0,
        seed: 3,
        ..TrainRunConfig::default()
    }
}

/// A source that counts the batches it hands out.
struct Counting {
    inner: VecSource,
    served: Rc<Cell<usize>>,
}

impl BatchSource for Counting {
    fn reset(&mut self, epoch: u64) {
        self.inner.reset(epoch)
    }
    fn next_batch(&mut self) -> priboot_model::Result<Option<HostBatch>> {
        let b = self.inner.next_batch()?;
        if b.is_some() {
            self.served.set(self.served.get() + 1);
        }
        Ok(b)
    }
    fn len_hint(&self) -> Option<usize> {
        self.inner.len_hint()
    }
}

fn counting(batches: Vec<HostBatch>) -> (Counting, Rc<Cell<usize>>) {
    let served = Rc::new(Cell::new(0));
    let s = Counting {
        inner: VecSource::new(batches),
        served: served.clone(),
    };
    (s, served)
}

/// Training batches at resize size (cropped by the loop), validation at crop size: 3
/// batches of 3, so that micro-batches of 2 split them 2 + 1.
fn data(cfg: &TrainRunConfig) -> (Vec<HostBatch>, Vec<HostBatch>) {
    (
        synthetic_batches(&cfg.model, 2, 4, 40, 11),
        synthetic_batches(&cfg.model, 3, 3, 32, 12),
    )
}

fn last_weights(dir: &Path) -> Vec<(String, Tensor)> {
    load_weights(&dir.join("last"))
}

fn assert_same_weights(a: &[(String, Tensor)], b: &[(String, Tensor)]) {
    assert_eq!(a.len(), b.len());
    for ((na, ta), (nb, tb)) in a.iter().zip(b) {
        assert_eq!(na, nb);
        assert!(ta.equal(tb), "{na} differs");
    }
}

#[test]
fn the_network_on_prefix_activations_is_the_network_on_images() {
    tch::set_num_threads(2);
    for (backbone, freeze) in [
        (BackboneKind::EfficientnetLite0, 1),
        (BackboneKind::EfficientnetLite0, 4),
        (BackboneKind::EfficientnetLite0, 7),
        (BackboneKind::EfficientnetLite0, 9),
        (BackboneKind::EfficientnetB0, 6),
        (BackboneKind::EfficientnetB0, 9),
    ] {
        let cfg = ModelConfig {
            backbone,
            crop_size: 64,
            resize_size: 72,
            freeze_backbone_stages: freeze,
            ..ModelConfig::default()
        };
        tch::manual_seed(7);
        let mut model = Model::new(&cfg, Device::Cpu).unwrap();
        let image = Tensor::randn([3, 3, 64, 64], (Kind::Float, Device::Cpu));
        let vm = Tensor::randn([3, 11], (Kind::Float, Device::Cpu));
        assert!(model.net.prefix_activations(&image, &vm).unwrap().is_none());
        model.net.fold_frozen_backbone(Layout::ChannelsLast);
        assert!(model.net.has_frozen_prefix());
        let acts = model.net.prefix_activations(&image, &vm).unwrap().unwrap();
        assert!(!acts.requires_grad());
        for train in [false, true] {
            tch::manual_seed(11);
            let a = model.net.forward_t(&image, &vm, train).unwrap();
            tch::manual_seed(11);
            let b = model.net.forward_after_prefix(&acts, &vm, train).unwrap();
            let what = format!("{backbone:?} freeze {freeze} train {train}");
            assert!(a.waypoints.equal(&b.waypoints), "{what}: waypoints");
            assert!(a.speed.equal(&b.speed), "{what}: speed");
        }
    }
    // Without a folded prefix there is nothing to run after.
    let model = Model::new(&tiny(0).model, Device::Cpu).unwrap();
    let h = Tensor::zeros([1, 40, 4, 4], (Kind::Float, Device::Cpu));
    let vm = Tensor::zeros([1, 11], (Kind::Float, Device::Cpu));
    assert!(model.net.forward_after_prefix(&h, &vm, false).is_err());
}

#[test]
fn cached_validation_gives_the_uncached_losses_and_reads_the_source_once() {
    tch::set_num_threads(2);
    for freeze in [4, 9] {
        let cached = TrainRunConfig {
            val_batch_stride: 2,
            ..tiny(freeze)
        };
        let plain = TrainRunConfig {
            cache_validation: false,
            ..cached.clone()
        };
        let mut runs = Vec::new();
        for (name, cfg) in [("val-cached", &cached), ("val-plain", &plain)] {
            let dir = scratch(&format!("{name}-{freeze}"));
            let (t, v) = data(cfg);
            let (val, served) = counting(v);
            let s = train_run(cfg, VecSource::new(t), val, &dir, &RunOptions::default()).unwrap();
            runs.push((dir, s.state, served.get()));
        }
        let ((dc, sc, served_c), (dp, sp, served_p)) = (&runs[0], &runs[1]);
        // Three epochs over 3 validation batches: the cached run read them once.
        assert_eq!((*served_c, *served_p), (3, 9), "freeze {freeze}");
        for (a, b) in sc.history.iter().zip(&sp.history) {
            for (x, y) in [
                (a.val_loss, b.val_loss),
                (a.val_waypoint_l1, b.val_waypoint_l1),
                (a.val_speed_l1, b.val_speed_l1),
            ] {
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                    "freeze {freeze}, epoch {}: {x} vs {y}",
                    a.epoch
                );
            }
        }
        // Validation does not touch training: the same weights and records.
        assert_eq!(without_timing(sc), without_timing(sp));
        assert_same_weights(&last_weights(dc), &last_weights(dp));
        // The losses moved between epochs, so later passes really ran the trained network.
        assert_ne!(sc.history[0].val_loss, sc.history[2].val_loss);
    }
}

#[test]
fn cached_training_resumes_to_the_weights_of_an_uninterrupted_run() {
    tch::set_num_threads(2);
    // 10 cached samples from a source of 2 × 4 per epoch: all of epoch 0 and 2 of epoch 1;
    // epochs of 4 + 4 + 2 samples.
    let cfg = TrainRunConfig {
        cached_prefix_samples: 10,
        epochs: 4,
        ..tiny(4)
    };
    let opts = RunOptions::default();
    let straight = scratch("cached-straight");
    let (t, v) = data(&cfg);
    let (train, served) = counting(t);
    let full = train_run(&cfg, train, VecSource::new(v), &straight, &opts).unwrap();
    assert_eq!(served.get(), 3, "the source is read only to fill the cache");
    assert_eq!(full.state.step, 12, "3 steps × 4 epochs");
    assert!(full.state.history.iter().all(|r| r.train_samples == 10));
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(straight.join(PREFIX_CACHE_FILE)).unwrap())
            .unwrap();
    assert_eq!(info["samples"], 10);
    assert_eq!(info["source_epochs"], 2);
    assert_eq!(info["activation_shape"], serde_json::json!([40, 4, 4]));
    assert_eq!(info["bytes_per_sample"], (40 * 16 + 11 + 8 + 1) * 4);

    let split = scratch("cached-split");
    let first = TrainRunConfig {
        epochs: 2,
        ..cfg.clone()
    };
    let (t, v) = data(&cfg);
    train_run(&first, VecSource::new(t), VecSource::new(v), &split, &opts).unwrap();
    let (t, v) = data(&cfg);
    let resume = RunOptions {
        resume: true,
        ..opts
    };
    // The cache size is part of the recipe.
    let other = TrainRunConfig {
        cached_prefix_samples: 9,
        ..cfg.clone()
    };
    let (t2, v2) = data(&cfg);
    assert!(train_run(
        &other,
        VecSource::new(t2),
        VecSource::new(v2),
        &split,
        &resume
    )
    .is_err());
    let resumed = train_run(&cfg, VecSource::new(t), VecSource::new(v), &split, &resume).unwrap();
    assert_eq!(without_timing(&full.state), without_timing(&resumed.state));
    let (a, b) = (last_weights(&straight), last_weights(&split));
    assert_same_weights(&a, &b);

    // Frozen tensors kept, the rest trained (so the comparison is not vacuous).
    tch::manual_seed(cfg.seed as i64);
    let init = named_weights(&Model::new(&cfg.model, Device::Cpu).unwrap());
    let enc = "image_encoder.encoder.";
    for ((name, x), (_, y)) in init.iter().zip(&a) {
        let frozen = name.starts_with(&format!("{enc}_conv_stem."))
            || name.starts_with(&format!("{enc}_bn0."))
            || (0..5).any(|i| name.starts_with(&format!("{enc}_blocks.{i}.")));
        if frozen {
            assert!(x.equal(y), "frozen {name} changed");
        }
    }
    for must_train in [
        format!("{enc}_blocks.5._project_conv.weight"),
        format!("{enc}_bn1.running_mean"),
        "output_traj.weight".to_string(),
    ] {
        let (_, x) = init.iter().find(|(n, _)| *n == must_train).unwrap();
        let (_, y) = a.iter().find(|(n, _)| *n == must_train).unwrap();
        assert!(!x.equal(y), "{must_train} did not train");
    }
}

#[test]
fn samples_per_epoch_caps_a_cached_epoch() {
    tch::set_num_threads(2);
    let cfg = TrainRunConfig {
        cached_prefix_samples: 8,
        samples_per_epoch: 4,
        epochs: 2,
        ..tiny(4)
    };
    let dir = scratch("cached-capped");
    let (t, v) = data(&cfg);
    let s = train_run(
        &cfg,
        VecSource::new(t),
        VecSource::new(v),
        &dir,
        &RunOptions::default(),
    )
    .unwrap();
    assert_eq!(s.state.step, 2);
    assert!(s.state.history.iter().all(|r| r.train_samples == 4));
}

#[test]
fn the_cache_options_are_checked() {
    // No frozen stages: nothing to cache.
    let e = TrainRunConfig {
        cached_prefix_samples: 8,
        ..tiny(0)
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("cached_prefix_samples") && e.contains("freeze_backbone_stages"),
        "{e}"
    );
    // An absurd cache is refused before any data is read, naming the option and the bytes.
    let cfg = TrainRunConfig {
        cached_prefix_samples: usize::MAX / 2,
        ..tiny(4)
    };
    let dir = scratch("cached-absurd");
    let (t, v) = data(&cfg);
    let (train, served) = counting(t);
    let r = train_run(&cfg, train, VecSource::new(v), &dir, &RunOptions::default());
    let e = match r {
        Err(e @ ModelError::InvalidConfig(_)) => e.to_string(),
        other => panic!("{other:?}"),
    };
    assert!(
        e.contains("cached_prefix_samples") && e.contains("GB"),
        "{e}"
    );
    assert_eq!(served.get(), 0);
    // Configs written before the options existed load with the defaults.
    let path = dir.join("old.json");
    std::fs::write(&path, r#"{"epochs": 2, "batch_size": 8}"#).unwrap();
    let old = TrainRunConfig::from_json_file(&path).unwrap();
    assert!(old.cache_validation);
    assert_eq!(old.cached_prefix_samples, 0);
}
