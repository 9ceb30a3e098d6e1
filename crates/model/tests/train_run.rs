//! Training runs on tiny synthetic data: resume gives the same weights as an uninterrupted
//! run, the run's files, the loss, and the optimiser against libtorch's own Adam.
mod common;

use common::{load_weights, without_timing};
use priboot_model::adam::{Adam, AdamConfig};
use priboot_model::batch::synthetic_batches;
use priboot_model::run::{named_weights, validate, RunState, TrainRunConfig};
use priboot_model::train::{waypoint_weights, weighted_loss, Batch};
use priboot_model::{
    train_run, BackboneKind, Model, ModelConfig, ModelError, Prediction, RunOptions, VecSource,
};
use std::path::PathBuf;
use tch::nn::OptimizerConfig;
use tch::{Device, Kind, Tensor};

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir(&format!("train-{name}"))
}

/// Lite0 at 32 px: a real backbone (BatchNorm, dropout, stochastic depth) that runs fast.
fn tiny() -> TrainRunConfig {
    TrainRunConfig {
        model: ModelConfig {
            backbone: BackboneKind::EfficientnetLite0,
            crop_size: 32,
            resize_size: 40,
            ..ModelConfig::default()
        },
        epochs: 4,
        batch_size: 4,
        micro_batch: 2,
        lr: 1e-3,
        patience: 0,
        seed: 3,
        ..TrainRunConfig::default()
    }
}

fn sources(cfg: &TrainRunConfig) -> (VecSource, VecSource) {
    // Training images at resize_size (cropped and normalised by the loop), validation at
    // the crop size (network input as is): both paths of `HostBatch::to_device`.
    let train = synthetic_batches(&cfg.model, 2, 4, 40, 11);
    let val = synthetic_batches(&cfg.model, 1, 3, 32, 12);
    (VecSource::new(train), VecSource::new(val))
}

#[test]
fn resumed_run_ends_with_the_same_weights_as_an_uninterrupted_one() {
    tch::set_num_threads(2);
    let cfg = TrainRunConfig {
        keep_every: 2,
        ..tiny()
    };
    let opts = RunOptions::default();

    let straight = scratch("straight");
    let (t, v) = sources(&cfg);
    let full = train_run(&cfg, t, v, &straight, &opts).unwrap();
    assert_eq!(full.state.epochs_done, 4);
    assert_eq!(full.state.step, 8, "2 batches × 4 epochs");
    check_run_files(&straight, &cfg, &full.state);

    let split = scratch("split");
    let first = TrainRunConfig {
        epochs: 2,
        keep_every: 0,
        ..cfg.clone()
    };
    let (t, v) = sources(&cfg);
    let half = train_run(&first, t, v, &split, &opts).unwrap();
    assert_eq!(half.state.epochs_done, 2);
    // Running again without --resume must not overwrite the run.
    let (t, v) = sources(&cfg);
    let again = train_run(&first, t, v, &split, &opts);
    assert!(matches!(again, Err(ModelError::Run { .. })), "{again:?}");
    // Resuming with a different recipe is refused.
    let other = TrainRunConfig {
        lr: 2e-3,
        ..cfg.clone()
    };
    let (t, v) = sources(&cfg);
    let resume = RunOptions {
        resume: true,
        ..opts
    };
    assert!(train_run(&other, t, v, &split, &resume).is_err());
    let (t, v) = sources(&cfg);
    let resumed = train_run(&cfg, t, v, &split, &resume).unwrap();
    assert_eq!(resumed.state.epochs_done, 4);

    let a = load_weights(&straight.join("last"));
    let b = load_weights(&split.join("last"));
    assert_eq!(a.len(), b.len());
    let mut moved = false;
    for ((na, ta), (nb, tb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(ta.equal(tb), "{na} differs after resume");
        moved |= na.ends_with("weight");
    }
    assert!(moved);
    let (fa, fb) = (without_timing(&full.state), without_timing(&resumed.state));
    assert_eq!(fa, fb, "{fa:#?}\n{fb:#?}");
    // And training changed the weights at all (the comparison above is not vacuous).
    let init = {
        tch::manual_seed(cfg.seed as i64);
        named_weights(&Model::new(&cfg.model, Device::Cpu).unwrap())
    };
    let changed = init
        .iter()
        .zip(&a)
        .filter(|((_, x), (_, y))| !x.equal(y))
        .count();
    assert!(
        changed > a.len() / 2,
        "only {changed} of {} tensors moved",
        a.len()
    );
}

/// The files of a finished run in `out` (config, curves, checkpoints every 2 epochs).
fn check_run_files(out: &std::path::Path, cfg: &TrainRunConfig, s: &RunState) {
    let saved = TrainRunConfig::from_json_file(&out.join("train_config.json")).unwrap();
    assert_eq!(&saved, cfg);
    for d in ["last", "best", "epoch_0002", "epoch_0004"] {
        let m = Model::load(&out.join(d), Device::Cpu).unwrap();
        assert_eq!(m.config(), &cfg.model, "{d}");
        assert!(out.join(d).join("train_config.json").is_file(), "{d}");
    }
    assert!(!out.join("epoch_0001").exists());
    let csv = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[0].starts_with("epoch,step,train_loss"));
    let row: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(row[0], "2");
    let val: f64 = row[5].parse().unwrap();
    assert_eq!(val, s.history[1].val_loss);
    let png = std::fs::read(out.join("curves.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // best/ holds the epoch with the lowest validation loss, and reproduces it.
    let best = s.best_epoch.unwrap();
    let best_loss = s
        .history
        .iter()
        .map(|r| r.val_loss)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(s.history[best as usize - 1].val_loss, best_loss);
    let m = Model::load(&out.join("best"), Device::Cpu).unwrap();
    let (_, mut v) = sources(cfg);
    let (l, _, _) = validate(cfg, &m, &mut v, 0).unwrap();
    assert!((l - best_loss).abs() < 1e-5, "{l} vs {best_loss}");
}

#[test]
fn bad_batches_are_reported() {
    let cfg = tiny();
    let mut b = synthetic_batches(&cfg.model, 1, 2, 32, 1).remove(0);
    b.speed.pop();
    let e = b.validate(&cfg.model).unwrap_err().to_string();
    assert!(e.contains("speed holds 1 values, 2 expected"), "{e}");
    let mut b = synthetic_batches(&cfg.model, 1, 2, 50, 1).remove(0);
    b.size = 50;
    assert!(
        b.validate(&cfg.model).is_err(),
        "50 px is neither crop nor resize size"
    );
}

#[test]
fn weighted_l1_weights_go_from_1_to_half() {
    let w = waypoint_weights(4, 1.0, 0.5);
    let want = [1.0, 5.0 / 6.0, 2.0 / 3.0, 0.5];
    for (a, b) in w.iter().zip(want) {
        assert!((*a as f64 - b).abs() < 1e-6);
    }
    // Error 1 m on every coordinate of point k only: loss = w_k · 2 / 8.
    let gt = Tensor::zeros([1, 4, 2], (Kind::Float, Device::Cpu));
    for k in 0..4 {
        let p = Tensor::zeros([1, 4, 2], (Kind::Float, Device::Cpu));
        let _ = p.narrow(1, k, 1).fill_(1.0);
        let pred = Prediction {
            waypoints: p,
            speed: Tensor::from_slice(&[0.5f32]).view([1, 1]),
        };
        let batch = Batch {
            image: Tensor::zeros([1], (Kind::Float, Device::Cpu)),
            vm: Tensor::zeros([1], (Kind::Float, Device::Cpu)),
            waypoints: gt.shallow_clone(),
            speed: Tensor::from_slice(&[0.1f32]).view([1, 1]),
        };
        let t = weighted_loss(&pred, &batch, (1.0, 0.5), 0.05);
        let wp = t.waypoints.double_value(&[]);
        assert!(
            (wp - want[k as usize] * 2.0 / 8.0).abs() < 1e-6,
            "k {k}: {wp}"
        );
        assert!((t.speed.double_value(&[]) - 0.4).abs() < 1e-6);
        assert!((t.total.double_value(&[]) - (wp + 0.05 * 0.4)).abs() < 1e-6);
    }
}

/// A small two-layer net whose loss has gradients everywhere.
fn toy(vs: &tch::nn::VarStore) -> impl Fn(&Tensor) -> Tensor {
    let l1 = tch::nn::linear(vs.root() / "a", 5, 7, Default::default());
    let l2 = tch::nn::linear(vs.root() / "b", 7, 1, Default::default());
    move |x: &Tensor| x.apply(&l1).tanh().apply(&l2)
}

#[test]
fn adam_matches_libtorch_adam_with_l2_weight_decay() {
    tch::manual_seed(5);
    let x = Tensor::randn([16, 5], (Kind::Float, Device::Cpu));
    let y = Tensor::randn([16, 1], (Kind::Float, Device::Cpu));
    let make = || {
        tch::manual_seed(1);
        let vs = tch::nn::VarStore::new(Device::Cpu);
        let f = toy(&vs);
        (vs, f)
    };
    let (vs_a, fa) = make();
    let (vs_b, fb) = make();
    let cfg = AdamConfig {
        lr: 1e-2,
        weight_decay: 1e-2,
        ..AdamConfig::default()
    };
    let mut ours = Adam::new(&vs_a, cfg);
    let mut theirs = tch::nn::Adam {
        beta1: 0.9,
        beta2: 0.999,
        wd: 1e-2,
        eps: 1e-8,
        amsgrad: false,
    }
    .build(&vs_b, 1e-2)
    .unwrap();
    for _ in 0..5 {
        ours.zero_grad();
        (fa(&x) - &y).square().mean(Kind::Float).backward();
        ours.step();
        theirs.backward_step(&(fb(&x) - &y).square().mean(Kind::Float));
    }
    let mut va: Vec<_> = vs_a.variables().into_iter().collect();
    let mut vb: Vec<_> = vs_b.variables().into_iter().collect();
    va.sort_by(|a, b| a.0.cmp(&b.0));
    vb.sort_by(|a, b| a.0.cmp(&b.0));
    for ((n, a), (_, b)) in va.iter().zip(&vb) {
        let d = (a - b).abs().max().double_value(&[]);
        assert!(d < 1e-6, "{n}: {d}");
    }
    // The moments survive a save / load round trip.
    let dir = scratch("adam");
    let p = dir.join("opt.safetensors");
    ours.save(&p).unwrap();
    let mut again = Adam::new(&vs_a, cfg);
    again.load(&p, ours.step).unwrap();
    assert_eq!(again.step, 5);
}

#[test]
fn gradient_clipping_caps_the_global_norm() {
    tch::manual_seed(2);
    let vs = tch::nn::VarStore::new(Device::Cpu);
    let f = toy(&vs);
    let x = Tensor::randn([8, 5], (Kind::Float, Device::Cpu)) * 100.0;
    let mut adam = Adam::new(&vs, AdamConfig::default());
    adam.zero_grad();
    f(&x).sum(Kind::Float).backward();
    let before = adam.clip_grad_norm(1e-3);
    assert!(before > 1e-3);
    let after = adam.clip_grad_norm(1e9);
    assert!((after - 1e-3).abs() < 1e-6, "{after}");
}

#[test]
fn frozen_backbone_stages_keep_their_weights_and_statistics_while_the_rest_trains() {
    tch::set_num_threads(2);
    // Stem + MBConv stages 1-3 frozen (Lite0 blocks 0-4).
    let cfg = TrainRunConfig {
        model: ModelConfig {
            freeze_backbone_stages: 4,
            ..tiny().model
        },
        epochs: 2,
        ..tiny()
    };
    let dir = scratch("frozen");
    // The initial weights: the same seed builds the same network.
    tch::manual_seed(cfg.seed as i64);
    let init = named_weights(&Model::new(&cfg.model, Device::Cpu).unwrap());
    let (t, v) = sources(&cfg);
    train_run(&cfg, t, v, &dir, &RunOptions::default()).unwrap();
    let after = load_weights(&dir.join("last"));
    assert_eq!(init.len(), after.len());
    let enc = "image_encoder.encoder.";
    let frozen = |n: &str| {
        n.starts_with(&format!("{enc}_conv_stem."))
            || n.starts_with(&format!("{enc}_bn0."))
            || (0..5).any(|i| n.starts_with(&format!("{enc}_blocks.{i}.")))
    };
    let (mut n_frozen, mut moved) = (0, Vec::new());
    for ((name, a), (name_b, b)) in init.iter().zip(&after) {
        assert_eq!(name, name_b);
        let same = a.equal(b);
        if frozen(name) {
            n_frozen += 1;
            // Weights and BatchNorm running statistics alike: BN ran in eval mode.
            assert!(same, "frozen {name} changed");
        } else if !same {
            moved.push(name.clone());
        }
    }
    assert!(n_frozen > 20, "{n_frozen} frozen tensors");
    for must_train in [
        format!("{enc}_blocks.5._project_conv.weight"),
        format!("{enc}_bn1.running_mean"),
        "output_traj.weight".to_string(),
    ] {
        assert!(moved.contains(&must_train), "{must_train} did not train");
    }
    // The optimiser holds only the trainable tensors: a resume must rebuild the freeze.
    let resumed = TrainRunConfig { epochs: 3, ..cfg };
    let (t, v) = sources(&resumed);
    let opts = RunOptions {
        resume: true,
        ..RunOptions::default()
    };
    train_run(&resumed, t, v, &dir, &opts).unwrap();
    let again = load_weights(&dir.join("last"));
    for ((name, a), (_, b)) in init.iter().zip(&again) {
        if frozen(name) {
            assert!(a.equal(b), "frozen {name} changed after resume");
        }
    }
}

#[test]
fn samples_per_epoch_ends_an_epoch_early_and_val_stride_skips_batches() {
    tch::set_num_threads(2);
    let cfg = TrainRunConfig {
        epochs: 2,
        samples_per_epoch: 4,
        val_batch_stride: 2,
        ..tiny()
    };
    let dir = scratch("capped");
    let train = VecSource::new(synthetic_batches(&cfg.model, 3, 4, 40, 11));
    let val = VecSource::new(synthetic_batches(&cfg.model, 3, 3, 32, 12));
    let s = train_run(&cfg, train, val, &dir, &RunOptions::default()).unwrap();
    assert_eq!(s.state.step, 2, "one batch of 4 per epoch, not 3");
    assert!(s.state.history.iter().all(|r| r.train_samples == 4));
    // Stride 2 over 3 validation batches: batches 1 and 3 (the same as the run computed).
    let model = Model::load(&dir.join("last"), Device::Cpu).unwrap();
    let batches = synthetic_batches(&cfg.model, 3, 3, 32, 12);
    let picked = vec![batches[0].clone(), batches[2].clone()];
    let all = TrainRunConfig {
        val_batch_stride: 1,
        ..cfg.clone()
    };
    let strided = validate(&cfg, &model, &mut VecSource::new(batches), 0).unwrap();
    let by_hand = validate(&all, &model, &mut VecSource::new(picked), 0).unwrap();
    assert_eq!(strided, by_hand);
    assert!(TrainRunConfig {
        val_batch_stride: 0,
        ..tiny()
    }
    .validate()
    .is_err());
}
