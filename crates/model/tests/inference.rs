//! The driving-time forward (`inference`): BatchNorm folded into the convolutions must give
//! the eval-mode network's outputs up to float rounding, in both layouts, for both
//! backbones, with non-trivial BN statistics (a fresh BN is nearly the identity, which
//! would hide a wrong fold).
use priboot_model::backbone::Backbone;
use priboot_model::{BackboneKind, Inference, Layout, Model, ModelConfig};
use tch::{nn, Device, Kind, Tensor};

/// Gives every BatchNorm random running statistics and affine parameters.
fn randomise_batch_norms(vs: &nn::VarStore) -> usize {
    let vars = vs.variables();
    let mut n = 0;
    tch::no_grad(|| {
        for (name, t) in &vars {
            let Some(prefix) = name.strip_suffix("running_var") else {
                continue;
            };
            let mut var = t.shallow_clone();
            var.copy_(&(Tensor::rand_like(t) * 1.5 + 0.5));
            let mut mean = vars[&format!("{prefix}running_mean")].shallow_clone();
            mean.copy_(&(Tensor::randn_like(t) * 0.5));
            let mut w = vars[&format!("{prefix}weight")].shallow_clone();
            w.copy_(&(Tensor::rand_like(t) + 0.5));
            let mut b = vars[&format!("{prefix}bias")].shallow_clone();
            b.copy_(&(Tensor::randn_like(t) * 0.2));
            n += 1;
        }
    });
    n
}

/// max |a - b| / max |b|.
fn rel_diff(a: &Tensor, b: &Tensor) -> f64 {
    assert_eq!(a.size(), b.size());
    let d = (a - b).abs().max().double_value(&[]);
    d / b.abs().max().double_value(&[]).max(1e-12)
}

fn check_backbone(kind: BackboneKind, channels: i64, px: i64) {
    tch::manual_seed(3);
    let cfg = ModelConfig {
        in_channels: channels,
        ..ModelConfig::with_backbone(kind)
    };
    let vs = nn::VarStore::new(Device::Cpu);
    let bb = Backbone::new(vs.root(), &cfg);
    assert!(
        randomise_batch_norms(&vs) > 40,
        "{kind:?}: BN layers not found"
    );
    let x = Tensor::randn([2, channels, px, px], (Kind::Float, Device::Cpu));
    let want = tch::no_grad(|| bb.forward_t(&x, false));
    for layout in [Layout::Contiguous, Layout::ChannelsLast] {
        let folded = bb.fold(layout);
        let got = tch::no_grad(|| folded.forward(&x));
        let d = rel_diff(&got, &want);
        assert!(
            d < 1e-5,
            "{kind:?} {layout:?} {channels}ch {px}px: rel diff {d:e}"
        );
        // The copy is detached: no autograd graph even outside no_grad.
        assert!(!folded.forward(&x).requires_grad());
    }
}

#[test]
fn folded_lite0_equals_eval_mode() {
    // 224: the network size (even sides: TF "same" pads right/bottom only when strided);
    // 37: odd sides at every stride-2 layer.
    check_backbone(BackboneKind::EfficientnetLite0, 3, 224);
    check_backbone(BackboneKind::EfficientnetLite0, 14, 37);
}

#[test]
fn folded_b0_equals_eval_mode() {
    check_backbone(BackboneKind::EfficientnetB0, 3, 224);
    check_backbone(BackboneKind::EfficientnetB0, 14, 37);
}

#[test]
fn inference_run_matches_predict() {
    for kind in [
        BackboneKind::EfficientnetLite0,
        BackboneKind::EfficientnetB0,
    ] {
        tch::manual_seed(5);
        let cfg = ModelConfig::with_backbone(kind);
        let model = Model::new(&cfg, Device::Cpu).unwrap();
        randomise_batch_norms(&model.vs);
        let image = Tensor::randn([1, 3, 224, 224], (Kind::Float, Device::Cpu));
        let vm = Tensor::rand([1, 11], (Kind::Float, Device::Cpu)) * 4.0 - 2.0;
        let want = model.predict(&image, &vm).unwrap();
        let mut inf = Inference::new(model, Layout::ChannelsLast);
        let n = inf.image_input().len();
        assert_eq!(n, 3 * 224 * 224);
        image.flatten(0, -1).copy_data(inf.image_input(), n);
        vm.flatten(0, -1).copy_data(inf.measurements_input(), 11);
        let out = inf.run().unwrap();
        let got = Tensor::from_slice(&out.waypoints.concat()).view([1, 4, 2]);
        let d = rel_diff(&got, &want.waypoints);
        assert!(d < 1e-5, "{kind:?}: waypoints rel diff {d:e}");
        let ds = (out.speed as f64 - want.speed.double_value(&[0, 0])).abs();
        assert!(ds < 1e-4, "{kind:?}: speed diff {ds:e}");
        // Same inputs, same outputs (buffers reused, nothing accumulates).
        assert_eq!(inf.run().unwrap(), out);
        // Batched tensors through the folded path agree too.
        let p = inf.predict(&image, &vm).unwrap();
        assert!(rel_diff(&p.waypoints, &want.waypoints) < 1e-5);
    }
}

/// The training-time fold of the frozen stages (`Backbone::fold_frozen`, which the trainer
/// switches on) must give what the layers give, in eval and in training mode, and leave
/// the trainable part in the autograd graph.
fn check_frozen_fold(kind: BackboneKind, stages: i64) {
    tch::manual_seed(5);
    let cfg = ModelConfig {
        freeze_backbone_stages: stages,
        // No randomness in training mode, so the two forwards can be compared.
        classifier_dropout: 0.0,
        stochastic_depth: 0.0,
        ..ModelConfig::with_backbone(kind)
    };
    let vs = nn::VarStore::new(Device::Cpu);
    let layers = Backbone::new(vs.root(), &cfg);
    randomise_batch_norms(&vs);
    let mut vs2 = nn::VarStore::new(Device::Cpu);
    let mut folded = Backbone::new(vs2.root(), &cfg);
    vs2.copy(&vs).expect("same variables");
    folded.fold_frozen(Layout::ChannelsLast);
    // 128 px: the last stages still have 4×4 maps, so training-mode BatchNorm normalises
    // over 64 values a channel (on 2×2 maps it amplifies float rounding tenfold).
    let x = Tensor::randn([4, 3, 128, 128], (Kind::Float, Device::Cpu));
    let eval_want = tch::no_grad(|| layers.forward_t(&x, false));
    let eval_got = tch::no_grad(|| folded.forward_t(&x, false));
    let d = rel_diff(&eval_got, &eval_want);
    assert!(d < 1e-5, "{kind:?} frozen {stages}: eval rel diff {d:e}");
    // Training mode: the trainable layers use batch statistics (the same in both).
    let train_want = layers.forward_t(&x, true);
    let train_got = folded.forward_t(&x, true);
    // Batch-statistics BN after the frozen part magnifies the fold's rounding (up to 7.5e-5
    // measured here); a wrong fold is off by O(1).
    let d = rel_diff(&train_got, &train_want);
    assert!(d < 3e-4, "{kind:?} frozen {stages}: train rel diff {d:e}");
    assert!(train_got.requires_grad(), "the classifier still trains");
}

#[test]
fn folded_frozen_stages_equal_the_layers() {
    for stages in [1, 6, 8, 9] {
        check_frozen_fold(BackboneKind::EfficientnetLite0, stages);
    }
    check_frozen_fold(BackboneKind::EfficientnetB0, 6);
    check_frozen_fold(BackboneKind::EfficientnetB0, 9);
}
